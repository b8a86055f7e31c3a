#!/usr/bin/env bash
# Cold build time of the package (the library and the Python extension, as `pip install .`
# builds them) before and after the build-time changes (docs/build.md, "Build time"),
# measured on the same sources one after the other, each in a clean build folder:
#   before-lto-on-cold         pybind11's default link-time optimisation of the extension
#                              (what every build did before URBANFLIGHT_PYTHON_LTO), no ccache
#   after-no-lto-cold          today's default (URBANFLIGHT_PYTHON_LTO=OFF), compiled through
#                              ccache with an empty private cache (every unit a miss: a cold build)
#   after-fresh-tree-warm-ccache  the same in another clean folder with that cache now filled:
#                              what a new clone, CI or `pip install .` after `git clean` costs
# Each compiles with UF_COLD_JOBS (default 2) jobs under nice -n 10. Every build records its wall
# time and its CPU time (user+sys of the configure and build commands and everything they ran,
# from /usr/bin/time): on a shared machine the wall time varies several-fold with the load, the
# CPU time much less. The sources are a snapshot of the committed tree (git archive HEAD into
# build/cold/src), so edits in the work tree during the builds do not reach them. With --record
# the times go into docs/build_times.md (scripts/lib/record_build_times.py). About three times a
# cold build.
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
src="$out/src"
commit=$(git rev-parse --short HEAD)
mkdir -p "$src"
git archive HEAD | tar -x -C "$src"
# Nothing from the caller's environment picks the launcher or the cache.
unset CMAKE_CXX_COMPILER_LAUNCHER CCACHE_DIR CCACHE_BASEDIR CCACHE_DISABLE || true
pybind11_dir=$("$PY" -m pybind11 --cmakedir)
units=$(cd "$src" && ls src/*/*.cpp bindings/*.cpp | wc -l)

build() {  # build NAME CCACHE(ON|OFF) LTO(ON|OFF): configure + build in build/cold/NAME
  local name="$1" cc="$2" lto="$3"
  local t0=$SECONDS rus="$out/$name.rusage"
  : >"$rus"
  echo "== cold build: $name (ccache $cc, extension LTO $lto)"
  # /usr/bin/time appends "user sys" of the command and of every process it waited for (ninja,
  # the compiler driver, cc1plus, ccache) to $rus, one line per command.
  nice -n 10 /usr/bin/time -a -o "$rus" -f "%U %S" "$CMAKE" -S "$src" -B "$out/$name" -G Ninja \
    -DCMAKE_BUILD_TYPE=Release -DURBANFLIGHT_BUILD_PYTHON=ON -DURBANFLIGHT_BUILD_TESTS=OFF \
    -DURBANFLIGHT_CCACHE="$cc" -DURBANFLIGHT_PYTHON_LTO="$lto" -DPython_EXECUTABLE="$PY" \
    -Dpybind11_DIR="$pybind11_dir" >"$out/$name.log" 2>&1 || { tail -n 30 "$out/$name.log" >&2; exit 1; }
  nice -n 10 /usr/bin/time -a -o "$rus" -f "%U %S" "$CMAKE" --build "$out/$name" -j "$jobs" \
    >>"$out/$name.log" 2>&1 || { tail -n 30 "$out/$name.log" >&2; exit 1; }
  local dt=$((SECONDS - t0))
  local cpu
  cpu=$(awk '{s += $1 + $2} END {printf "%d", s + 0.5}' "$rus")
  printf '%-32s %5d s  cpu %5d s\n' "$name" "$dt" "$cpu" | tee -a "$timings"
}

build before-lto-on-cold OFF ON
export CCACHE_DIR="$out/ccache"   # empty: the next build misses every unit
# Paths below build/cold hashed relative to each build folder: the concern targets' include
# folders (layered_include/) are inside the build folder, so without a base directory a second
# folder never hits (docs/build.md, "ccache when present").
export CCACHE_BASEDIR="$out"
ccache -z >/dev/null
build after-no-lto-cold ON OFF
miss=$(ccache -s -v 2>/dev/null | awk -F: '/^ *Misses/{gsub(/ /,"",$2); print $2; exit}')
ccache -z >/dev/null
build after-fresh-tree-warm-ccache ON OFF
hits=$(ccache -s -v 2>/dev/null | awk -F: '/^ *Hits/{gsub(/ /,"",$2); print $2; exit}')
echo "result units: $units C++ units (src/ and bindings/); ccache misses in the cold build: ${miss:-?}, hits in the warm one: ${hits:-?}" \
  | tee -a "$timings"
if [ "$record" = 1 ]; then
  python3 scripts/lib/record_build_times.py cold-build "$timings" \
    "scripts/cold_build_times.sh: cold build of the library and the extension, before/after the build changes ($jobs jobs, nice -n 10)" \
    "the three builds run one after the other on the sources of commit $commit in clean folders; 'before' is the extension with link-time optimisation and no ccache (the build before URBANFLIGHT_PYTHON_LTO and URBANFLIGHT_CCACHE); cpu is user+sys of the configure and build commands and all they ran, which moves much less with the machine's load than the wall time"
fi
