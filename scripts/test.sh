#!/usr/bin/env bash
# Every test: the C++ format check (scripts/check_format.sh), the Python lint and format
# check (ruff), GoogleTest units and the install/consume check (ctest), the same
# units under AddressSanitizer + UndefinedBehaviorSanitizer (ctest), and the
# Python tests (pytest). Installs what it needs first (scripts/setup.sh --test).
#   UF_SKIP_SANITIZE=1 scripts/test.sh   skips the sanitizer build (for quick local loops)
#   UF_INSTALL_CHECK=0 scripts/test.sh   skips scripts/install_check.sh (pip install without Debian's
#                                        Eigen; on by default, CI runs it: docs/build.md)
#   UF_CROSS=1 scripts/test.sh           also scripts/cross.sh (aarch64 under qemu, -fno-exceptions)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test
export PATH="$PWD/.venv/bin:$PATH"
jobs=$(nproc 2>/dev/null || echo 2)

# First, as they take seconds: clang-format (.clang-format) and ruff ([tool.ruff] in pyproject.toml).
echo "== C++ format (clang-format) =="
scripts/check_format.sh
echo "== Python lint and format (ruff) =="
py_dirs=(python tests scripts benchmarks)
.venv/bin/ruff check "${py_dirs[@]}"
.venv/bin/ruff format --check "${py_dirs[@]}"

echo "== C++ units (Release, -Wall -Wextra -Wpedantic) =="
cmake -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DURBANFLIGHT_BUILD_TESTS=ON \
  -DURBANFLIGHT_WERROR=ON >/dev/null
cmake --build build/cpp -j "$jobs"
ctest --test-dir build/cpp --output-on-failure -j "$jobs"

if [ "${UF_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== C++ units under ASan + UBSan =="
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DURBANFLIGHT_BUILD_TESTS=ON \
    -DURBANFLIGHT_SANITIZE=ON >/dev/null
  cmake --build build/asan -j "$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan --output-on-failure -j "$jobs"
fi

echo "== Python tests =="
MPLBACKEND=Agg .venv/bin/python -m pytest -q tests/python

# Each compiles the C++ once more from scratch (with --record they write their step times to
# docs/build_times.md; docs/build.md): the install check by default, the cross builds on request.
if [ "${UF_INSTALL_CHECK:-1}" = 1 ]; then
  echo "== Install check: wheel from the sdist without the system Eigen =="
  scripts/install_check.sh
fi
if [ "${UF_CROSS:-0}" = 1 ]; then
  echo "== Flight computers: aarch64 under qemu, -fno-exceptions -fno-rtti =="
  scripts/cross.sh
fi
