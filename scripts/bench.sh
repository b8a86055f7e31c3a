#!/usr/bin/env bash
# Builds the C++ benchmarks (Release), installs the optional Python peers (RotorPy, ProgPy,
# TOPP-RA) into .venv, gets ruckig's C++ sources for the C++-vs-C++ planner peer, runs
# every benchmark and writes BENCHMARKS.md.
#   RUCKIG_SRC=<ruckig source tree>  use it; otherwise PyPI's ruckig sdist (the C++
#                                    library's sources, version RUCKIG_VERSION) is fetched
#                                    with pip into build/bench-peers; if neither is
#                                    available the ruckig rows say "peer not available".
#   URBANFLIGHT_BENCH_CALLGRIND=0    skip the callgrind instruction counts.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
.venv/bin/python -m pip install -q rotorpy toppra progpy

ruckig_dir=""
if [[ -n "${RUCKIG_SRC:-}" ]]; then
  if [[ -f "$RUCKIG_SRC/CMakeLists.txt" ]]; then ruckig_dir="$(cd "$RUCKIG_SRC" && pwd)"
  else echo "bench.sh: RUCKIG_SRC=$RUCKIG_SRC has no CMakeLists.txt; ruckig peer not available" >&2; fi
else
  version="${RUCKIG_VERSION:-0.19.4}"
  peers="$PWD/build/bench-peers"
  if [[ ! -f "$peers/ruckig-$version/CMakeLists.txt" ]]; then
    mkdir -p "$peers"
    # --no-binary ruckig: the sdist (C++ sources); its build dependencies stay wheels.
    if .venv/bin/python -m pip download -q --no-binary ruckig --no-deps -d "$peers" "ruckig==$version"; then
      tar -xzf "$peers/ruckig-$version.tar.gz" -C "$peers"
    else
      echo "bench.sh: could not fetch ruckig $version's sdist from PyPI; ruckig peer not available" >&2
    fi
  fi
  [[ -f "$peers/ruckig-$version/CMakeLists.txt" ]] && ruckig_dir="$peers/ruckig-$version"
fi

cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DURBANFLIGHT_BUILD_TESTS=OFF \
  -DURBANFLIGHT_BUILD_BENCHMARKS=ON -DURBANFLIGHT_RUCKIG_DIR="$ruckig_dir" \
  -DPython_EXECUTABLE="$PWD/.venv/bin/python" >/dev/null
cmake --build build/bench -j "${BENCH_JOBS:-2}"
.venv/bin/python benchmarks/run.py
