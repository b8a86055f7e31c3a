#!/usr/bin/env bash
# Regenerates docs/results.md and the README's results sentence from real runs of the default
# mission (adaptive and baseline, the paper's raw limits, seeds 0-4; about ten seconds after
# setup). Run it after any change that moves those numbers, and commit both files;
# tests/python/test_results.py fails while they are stale.
#   scripts/results.sh            rewrite them
#   scripts/results.sh --check    only compare with a fresh run (exit 1 with a diff when stale)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/python ] || scripts/setup.sh
MPLBACKEND=Agg .venv/bin/python scripts/results.py "$@"
