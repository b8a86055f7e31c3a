#!/usr/bin/env bash
# The main job: sets up (scripts/setup.sh) and flies the default urban mission
# headless, writing its summary, logs, resolved scenario and figures to
# ./out/mission (docs/mission.md). Extra arguments go to `urbanflight fly`,
# e.g. scripts/run.sh examples/mission.toml --seed 3. The open-loop demo is
# still available as `.venv/bin/urbanflight demo --out out/demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
MPLBACKEND=Agg .venv/bin/urbanflight fly --out out/mission "$@"
