#!/usr/bin/env bash
# The main job: sets up (scripts/setup.sh) and runs the default demo headless,
# writing its results and plots to ./out/demo.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
MPLBACKEND=Agg .venv/bin/urbanflight demo --out out/demo "$@"
