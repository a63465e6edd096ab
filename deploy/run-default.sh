#!/usr/bin/env bash
# The main job: set up (install what is missing, build), then run the compiled-in
# default scenario (paper-5.2) as one process per vehicle. Extra arguments go to
# `corral launch` (e.g. --clock lockstep).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
exec build/bin/corral launch "$@"
