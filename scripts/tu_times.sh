#!/usr/bin/env bash
# CPU time of every translation unit of a cold Release build, before and after the build-time
# work (docs/build.md, "Build time"), heaviest first:
#   scripts/tu_times.sh [--record] python   the library and the extension, as `pip install .` builds them
#   scripts/tu_times.sh [--record] tests    the library and the GoogleTest suite, as scripts/test.sh does
# For each of UF_TU_BASE (default b6a59cc, the last commit before the precompiled headers and
# the padded SVDs) and UF_TU_HEAD (default HEAD) it compiles a snapshot of the commit (git archive) in a clean folder,
# without ccache, each unit through scripts/lib/tu_cpu_launcher.sh, which records user+sys of the
# compiler: CPU time, which moves much less with a shared machine's load than wall time. A commit
# already measured (build/tu_times/<what>-<commit>/wall) is not built again; remove the folder to
# measure it anew. UF_TU_JOBS (default 2) compile jobs under nice -n 10. Prints both tables;
# --record writes them into docs/build_times.md (section tu-<what>).
set -euo pipefail
cd "$(dirname "$0")/.."
record=0
[ "${1:-}" = "--record" ] && { record=1; shift; }
what="${1:-python}"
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
  *) echo "usage: scripts/tu_times.sh [--record] python|tests" >&2; exit 2 ;;
esac
unset CCACHE_DIR CCACHE_BASEDIR || true

measure() {  # measure COMMIT: compiles it in build/tu_times/<what>-<commit>, writes the table
  local commit="$1"
  local out="$root/build/tu_times/$what-$commit"
  if [ ! -s "$out/wall" ]; then
    rm -rf "$out"
    mkdir -p "$out/src"
    git archive "$commit" | tar -x -C "$out/src"
    local t0=$SECONDS
    : >"$out/units.log"
    echo "== tu_times: $what at $commit (build log: $out/build.log)"
    CMAKE_CXX_COMPILER_LAUNCHER="$root/scripts/lib/tu_cpu_launcher.sh;$out/units.log" nice -n 10 "$CMAKE" \
      -S "$out/src" -B "$out/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DURBANFLIGHT_CCACHE=OFF "${opts[@]}" \
      >"$out/build.log" 2>&1 || { tail -n 30 "$out/build.log" >&2; exit 1; }
    nice -n 10 "$CMAKE" --build "$out/build" -j "${UF_TU_JOBS:-2}" >>"$out/build.log" 2>&1 \
      || { tail -n 30 "$out/build.log" >&2; exit 1; }
    echo $((SECONDS - t0)) >"$out/wall"
  fi
  # Units by source path below the target folder (@<target> for a repeat), a precompiled header
  # as pch:<target>; CMake's own compiler checks (cmTC_*) are not units of the project.
  awk -v wall="$(cat "$out/wall")" -v commit="$commit" '
    $3 ~ /CMakeFiles\/cmTC_/ { next }
    { cpu = $1 + $2; obj = $3; tgt = $3
      sub(/^.*CMakeFiles\//, "", tgt); sub(/\.dir\/.*$/, "", tgt)
      if (obj ~ /cmake_pch\.hxx\.gch$/) obj = "pch:" tgt
      else { sub(/^.*\.dir\//, "", obj); sub(/\.o$/, "", obj) }
      if (obj in t) obj = obj "@" tgt   # the same source in several targets (tests/fuzz replay_main.cpp)
      t[obj] = cpu; s += cpu; n++ }
    END {
      printf "# %d units, compiler cpu user+sys %.0f s, wall %d s (commit %s)\n", n, s, wall, commit
      for (k in t) printf "%8.1f  %s\n", t[k], k | "sort -rn"
    }' "$out/units.log" >"$out.txt"
}

base=$(git rev-parse --short "${UF_TU_BASE:-b6a59cc}")
head=$(git rev-parse --short "${UF_TU_HEAD:-HEAD}")
measure "$base"
measure "$head"
for c in "$base" "$head"; do
  echo "-- $what at $c"
  cat "$root/build/tu_times/$what-$c.txt"
done
if [ "$record" = 1 ]; then
  python3 scripts/lib/record_tu_times.py "$what" "$root/build/tu_times/$what-$base.txt" \
    "$root/build/tu_times/$what-$head.txt"
fi
