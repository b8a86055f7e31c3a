#!/usr/bin/env bash
# Builds for flight computers (docs/build.md, "Flight computers"):
#   scripts/cross.sh            both steps below
#   scripts/cross.sh aarch64    the C++ core and its GoogleTest suite cross-compiled for aarch64
#                               (Debian's g++-aarch64-linux-gnu) with the library built
#                               -fno-exceptions -fno-rtti (URBANFLIGHT_NO_EXCEPTIONS=ON), then the
#                               suite run under qemu-user (qemu-user-static -L /usr/aarch64-linux-gnu)
#   scripts/cross.sh noexcept   the same -fno-exceptions -fno-rtti build on the host, with ctest
#   ... --record                also write the step times into docs/build_times.md
# UF_CROSS_PROPERTY_ROUTES (default 2000): the property tests' seeded routes under qemu.
# Installs the Debian packages it needs (as setup.sh does). CPU-heavy: runs under nice -n 10
# with UF_CROSS_JOBS (default 2) compile jobs. Prints the time of each step and writes them to
# build/cross/timings.txt (the aarch64 test times are under emulation, not on an ARM machine).
set -euo pipefail
cd "$(dirname "$0")/.."
what=all
record=0
for a in "$@"; do
  case "$a" in
    all|aarch64|noexcept) what="$a" ;;
    --record) record=1 ;;
    *) echo "usage: scripts/cross.sh [all|aarch64|noexcept] [--record]" >&2; exit 2 ;;
  esac
done
jobs="${UF_CROSS_JOBS:-2}"
property_routes="${UF_CROSS_PROPERTY_ROUTES:-2000}"
root="$PWD"
out="$root/build/cross"
mkdir -p "$out"
timings="$out/timings-$what.txt"
: >"$timings"

debs=(cmake ninja-build libeigen3-dev libgtest-dev)
[ "$what" != noexcept ] && debs+=(g++-aarch64-linux-gnu qemu-user-static googletest)
missing=()
for d in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$d" 2>/dev/null | grep -q "install ok installed" || missing+=("$d")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  echo "cross: installing Debian packages: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
# The venv's cmake when setup.sh made one (same version as the other builds), else the system's.
CMAKE=cmake; CTEST=ctest
[ -x .venv/bin/cmake ] && CMAKE="$root/.venv/bin/cmake" && CTEST="$root/.venv/bin/ctest"

step() {  # step NAME CMD...: runs it niced, logs to build/cross/NAME.log, records its time
  local name="$1"; shift
  local t0=$SECONDS
  echo "== cross: $name"
  if ! nice -n 10 "$@" >"$out/$name.log" 2>&1; then
    echo "cross: step $name failed; last lines of $out/$name.log:" >&2
    tail -n 40 "$out/$name.log" >&2
    exit 1
  fi
  local dt=$((SECONDS - t0))
  printf '%-24s %5d s\n' "$name" "$dt" | tee -a "$timings"
}

ctest_step() {  # ctest_step NAME CTEST-ARGS...: like step, but the pass/skip/fail counts are
  # recorded as well (a line "result NAME: ..." in the timings file) before a failure stops
  local name="$1"; shift
  local t0=$SECONDS rc=0
  echo "== cross: $name"
  nice -n 10 "$CTEST" "$@" >"$out/$name.log" 2>&1 || rc=$?
  local dt=$((SECONDS - t0))
  printf '%-24s %5d s\n' "$name" "$dt" | tee -a "$timings"
  local total failed skipped
  # ctest's summary: "100% tests passed out of N", or "P% tests passed, F tests failed out of N"
  total=$(sed -nE 's/.*tests (passed|failed) out of ([0-9]+).*/\2/p' "$out/$name.log" | tail -n 1)
  failed=$(sed -nE 's/.* ([0-9]+) tests failed out of.*/\1/p' "$out/$name.log" | tail -n 1)
  failed=${failed:-0}
  skipped=$(grep -c '(Skipped)' "$out/$name.log" || true)
  if [ -n "$total" ]; then
    echo "result $name: $((total - failed - skipped)) passed, $skipped skipped, $failed failed of $total ctest entries" \
      | tee -a "$timings"
  else
    echo "result $name: no ctest summary (exit code $rc)" | tee -a "$timings"
  fi
  if [ "$rc" != 0 ]; then
    grep -E '\(Failed\)|\(Timeout\)|\(SEGFAULT\)|\(Subprocess aborted\)' "$out/$name.log" >&2 || true
    ctest_failed=1
  fi
}
ctest_failed=0

common=(-G Ninja -DCMAKE_BUILD_TYPE=Release -DURBANFLIGHT_BUILD_TESTS=ON -DURBANFLIGHT_WERROR=ON
        -DURBANFLIGHT_NO_EXCEPTIONS=ON)

if [ "$what" != aarch64 ]; then
  step noexcept-configure "$CMAKE" -S . -B "$out/noexcept" "${common[@]}"
  step noexcept-build "$CMAKE" --build "$out/noexcept" -j "$jobs"
  ctest_step noexcept-ctest --test-dir "$out/noexcept" --output-on-failure -j "$jobs"
fi

if [ "$what" != noexcept ]; then
  tc="$root/cmake/toolchains/aarch64-linux-gnu.cmake"
  gtest="$out/aarch64-gtest"
  step aarch64-gtest-build "$CMAKE" -S /usr/src/googletest -B "$gtest/build" -G Ninja \
    -DCMAKE_TOOLCHAIN_FILE="$tc" -DCMAKE_BUILD_TYPE=Release -DBUILD_GMOCK=OFF \
    -DCMAKE_INSTALL_PREFIX="$gtest/prefix"
  step aarch64-gtest-install "$CMAKE" --build "$gtest/build" -j "$jobs" --target install
  eigen_dir=$(dirname "$(find /usr/share/eigen3 /usr/lib/cmake/eigen3 -name Eigen3Config.cmake 2>/dev/null | head -n 1)")
  gtest_dir=$(dirname "$(find "$gtest/prefix" -name GTestConfig.cmake | head -n 1)")
  step aarch64-configure "$CMAKE" -S . -B "$out/aarch64" "${common[@]}" -DCMAKE_TOOLCHAIN_FILE="$tc" \
    -DEigen3_DIR="$eigen_dir" -DGTest_DIR="$gtest_dir"
  step aarch64-build "$CMAKE" --build "$out/aarch64" -j "$jobs"
  file "$out/aarch64/tests/cpp/urbanflight_tests" | tee -a "$out/aarch64-build.log"
  file "$out/aarch64/tests/cpp/urbanflight_tests" | grep -q "ARM aarch64" \
    || { echo "cross: urbanflight_tests is not an aarch64 executable" >&2; exit 1; }
  # InstallAndConsume builds examples/cpp_consumer with the host toolchain: not for a cross tree.
  # The planner's property tests run UF_CROSS_PROPERTY_ROUTES seeded routes under emulation
  # (default 2000, a tenth of their native count; their moving-start variants a tenth of that):
  # at the native count each takes hours of emulated time on a loaded 2-core machine.
  echo "result property-routes: UF_PROPERTY_ROUTES=$property_routes under qemu (native default 20000)" \
    | tee -a "$timings"
  UF_PROPERTY_ROUTES="$property_routes" \
    ctest_step aarch64-ctest-under-qemu --test-dir "$out/aarch64" --output-on-failure -j "$jobs" \
    -E InstallAndConsume
fi
echo "cross: timings (s) in $timings"
cat "$timings"
if [ "$record" = 1 ]; then
  python3 scripts/lib/record_build_times.py "cross-$what" "$timings" \
    "scripts/cross.sh $what (nice -n 10, $jobs jobs)" \
    "the aarch64 ctest step runs every test under qemu-user emulation on the x86-64 host: emulated times, not an ARM computer's; the fptraps.* entries are skipped there (qemu-user cannot trap floating-point exceptions, docs/fuzzing.md)"
fi
if [ "$ctest_failed" = 1 ]; then
  echo "cross: some ctest entries failed (logs in $out)" >&2
  exit 1
fi
