#!/usr/bin/env bash
# The main job: set up (install what is missing, build), then run the compiled-in
# default scenario (paper-5.2). Extra arguments go to `corral sim`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
exec build/bin/corral sim "$@"
