#!/usr/bin/env bash
# CPU time of every translation unit of a cold Release build, heaviest first (docs/build.md,
# "Build time"). Compiles a snapshot of a commit (git archive) in a clean folder,
# without ccache, each unit through scripts/lib/tu_cpu_launcher.sh, which records user+sys of
# the compiler (CPU time, which moves much less with a shared machine's load than wall time).
#   scripts/tu_times.sh python   the library and the extension, as `pip install .` builds them
#   scripts/tu_times.sh tests    the library and the GoogleTest suite, as scripts/test.sh builds them
# Extra arguments go to CMake's configure (e.g. -DURBANFLIGHT_PCH=OFF). UF_TU_REV (default HEAD)
# picks the commit to build, UF_TU_JOBS (default 2) the compile jobs, under nice -n 10. Prints the
# table and writes it to build/tu_times/<what>-<rev>.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-python}"
shift || true
root="$PWD"
PY="$root/.venv/bin/python"
[ -x "$PY" ] || scripts/setup.sh
CMAKE=cmake
[ -x .venv/bin/cmake ] && CMAKE="$root/.venv/bin/cmake"
[ -x /usr/bin/time ] || { echo "tu_times: needs /usr/bin/time (Debian's time)" >&2; exit 1; }
case "$what" in
  python) opts=(-DURBANFLIGHT_BUILD_PYTHON=ON -DURBANFLIGHT_BUILD_TESTS=OFF -DPython_EXECUTABLE="$PY"
                -Dpybind11_DIR="$("$PY" -m pybind11 --cmakedir)") ;;
  tests) opts=(-DURBANFLIGHT_BUILD_PYTHON=OFF -DURBANFLIGHT_BUILD_TESTS=ON -DURBANFLIGHT_WERROR=ON) ;;
  *) echo "usage: scripts/tu_times.sh python|tests [cmake options]" >&2; exit 2 ;;
esac
rev="${UF_TU_REV:-HEAD}"
commit=$(git rev-parse --short "$rev")
out="$root/build/tu_times/$what-$commit"
rm -rf "$out"
mkdir -p "$out/src"
git archive "$commit" | tar -x -C "$out/src"
log="$out/units.log"
: >"$log"
unset CCACHE_DIR CCACHE_BASEDIR || true
export CMAKE_CXX_COMPILER_LAUNCHER="$root/scripts/lib/tu_cpu_launcher.sh;$log"
t0=$SECONDS
nice -n 10 "$CMAKE" -S "$out/src" -B "$out/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DURBANFLIGHT_CCACHE=OFF "${opts[@]}" "$@" >"$out/build.log" 2>&1 || { tail -n 30 "$out/build.log" >&2; exit 1; }
nice -n 10 "$CMAKE" --build "$out/build" -j "${UF_TU_JOBS:-2}" >>"$out/build.log" 2>&1 \
  || { tail -n 30 "$out/build.log" >&2; exit 1; }
table="$root/build/tu_times/$what-$commit.txt"
awk -v wall=$((SECONDS - t0)) -v commit="$commit" '
  { cpu = $1 + $2; obj = $3; sub(/^.*\.dir\//, "", obj); sub(/\.o$/, "", obj); t[obj] = cpu; s += cpu; n++ }
  END {
    printf "# %d units, compiler cpu user+sys %.0f s, wall %d s (commit %s)\n", n, s, wall, commit
    for (k in t) printf "%8.1f  %s\n", t[k], k | "sort -rn"
  }' "$log" >"$table"
cat "$table"
