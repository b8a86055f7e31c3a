#!/usr/bin/env bash
# Builds the C++ benchmarks (Release), installs the optional peers (ruckig, TOPP-RA, ProgPy,
# RotorPy) into .venv, runs every benchmark and writes BENCHMARKS.md.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
.venv/bin/python -m pip install -q ruckig rotorpy toppra progpy
cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DURBANFLIGHT_BUILD_TESTS=OFF \
  -DURBANFLIGHT_BUILD_BENCHMARKS=ON >/dev/null
cmake --build build/bench -j "$(nproc 2>/dev/null || echo 2)"
.venv/bin/python benchmarks/run.py
