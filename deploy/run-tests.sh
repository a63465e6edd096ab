#!/usr/bin/env bash
# Every test: set up (install what is missing, build), then run the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
cd build
exec ctest --output-on-failure -j "$(nproc 2>/dev/null || echo 2)" --timeout 600 "$@"
