#!/usr/bin/env bash
# Cold build time of the package (the library and the Python extension, as `pip install .`
# builds them) before and after the build-time work (docs/build.md, "Build time"), measured one
# after the other, each in a fresh folder that holds its own copy of the sources with the build
# folder inside (as a clone with build/ in it, or pip's build/{wheel_tag}):
#   before-cold                the sources of UF_COLD_BASE (default b6a59cc, the last commit
#                              before the precompiled headers and the padded SVDs), its defaults,
#                              no ccache
#   after-cold                 the committed tree (HEAD), its defaults (precompiled headers,
#                              ccache through CMake's launcher) with an empty private cache:
#                              every unit a miss, a cold build
#   after-fresh-folder-warm-ccache  the same in another fresh folder with that cache now filled:
#                              what a new clone, CI or `pip install .` after `git clean` costs;
#                              nothing in the environment sets CCACHE_BASEDIR, CMake's launcher does
# Each compiles with UF_COLD_JOBS (default 2) jobs under nice -n 10. Every build records its wall
# time and its CPU time (user+sys of the configure and build commands and everything they ran,
# from /usr/bin/time): on a shared machine the wall time varies several-fold with the load, the
# CPU time much less. The sources are snapshots (git archive), so edits in the work tree during
# the builds do not reach them. With --record the times go into docs/build_times.md
# (scripts/lib/record_build_times.py). About two and a half cold builds.
set -euo pipefail
cd "$(dirname "$0")/.."
record=0
[ "${1:-}" = "--record" ] && record=1
[ -x .venv/bin/python ] || scripts/setup.sh
root="$PWD"
PY="$root/.venv/bin/python"
CMAKE=cmake
[ -x .venv/bin/cmake ] && CMAKE="$root/.venv/bin/cmake"
command -v ccache >/dev/null || { echo "cold build: needs ccache (scripts/setup.sh installs it)" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "cold build: needs /usr/bin/time (Debian's time) for the CPU times" >&2; exit 1; }
jobs="${UF_COLD_JOBS:-2}"
out="$root/build/cold"
rm -rf "$out"
mkdir -p "$out"
timings="$out/timings.txt"
: >"$timings"
base="${UF_COLD_BASE:-b6a59cc}"
base=$(git rev-parse --short "$base")
commit=$(git rev-parse --short HEAD)
# Nothing from the caller's environment picks the launcher, the cache or its base directory.
unset CMAKE_CXX_COMPILER_LAUNCHER CCACHE_DIR CCACHE_BASEDIR CCACHE_DISABLE CCACHE_SLOPPINESS || true
pybind11_dir=$("$PY" -m pybind11 --cmakedir)
units=$(git ls-tree -r --name-only HEAD src bindings | grep -c '\.cpp$')

build() {  # build NAME REV CCACHE(ON|OFF): sources of REV in build/cold/NAME, built in NAME/build
  local name="$1" rev="$2" cc="$3"
  local t0=$SECONDS rus="$out/$name.rusage" src="$out/$name"
  : >"$rus"
  mkdir -p "$src"
  git archive "$rev" | tar -x -C "$src"
  echo "== cold build: $name (sources of $rev, ccache $cc)"
  # /usr/bin/time appends "user sys" of the command and of every process it waited for (ninja,
  # the compiler driver, cc1plus, ccache) to $rus, one line per command.
  nice -n 10 /usr/bin/time -a -o "$rus" -f "%U %S" "$CMAKE" -S "$src" -B "$src/build" -G Ninja \
    -DCMAKE_BUILD_TYPE=Release -DURBANFLIGHT_BUILD_PYTHON=ON -DURBANFLIGHT_BUILD_TESTS=OFF \
    -DURBANFLIGHT_CCACHE="$cc" -DPython_EXECUTABLE="$PY" \
    -Dpybind11_DIR="$pybind11_dir" >"$out/$name.log" 2>&1 || { tail -n 30 "$out/$name.log" >&2; exit 1; }
  nice -n 10 /usr/bin/time -a -o "$rus" -f "%U %S" "$CMAKE" --build "$src/build" -j "$jobs" \
    >>"$out/$name.log" 2>&1 || { tail -n 30 "$out/$name.log" >&2; exit 1; }
  local dt=$((SECONDS - t0))
  local cpu
  cpu=$(awk '{s += $1 + $2} END {printf "%d", s + 0.5}' "$rus")
  printf '%-32s %5d s  cpu %5d s\n' "$name" "$dt" "$cpu" | tee -a "$timings"
}

build before-cold "$base" OFF
export CCACHE_DIR="$out/ccache"   # empty: the next build misses every unit
ccache -z >/dev/null
build after-cold "$commit" ON
miss=$(ccache -s -v 2>/dev/null | awk -F: '/^ *Misses/{gsub(/ /,"",$2); print $2; exit}')
ccache -z >/dev/null
build after-fresh-folder-warm-ccache "$commit" ON
hits=$(ccache -s -v 2>/dev/null | awk -F: '/^ *Hits/{gsub(/ /,"",$2); print $2; exit}')
echo "result units: $units C++ units (src/ and bindings/) and the precompiled headers; ccache misses in the cold build: ${miss:-?}, hits in the fresh folder: ${hits:-?}" \
  | tee -a "$timings"
if [ "$record" = 1 ]; then
  python3 scripts/lib/record_build_times.py cold-build "$timings" \
    "scripts/cold_build_times.sh: cold build of the library and the extension, before/after the build-time work ($jobs jobs, nice -n 10)" \
    "the three builds run one after the other, each in a fresh folder holding its sources with the build folder inside; 'before' is commit $base (before the precompiled headers and the padded SVDs) without ccache, 'after' commit $commit with its defaults (precompiled headers, ccache through CMake's launcher, which sets the base directory) and an empty private cache, then in another fresh folder with that cache filled; cpu is user+sys of the configure and build commands and all they ran (compiler, ccache), which moves much less with the machine's load than the wall time"
fi
