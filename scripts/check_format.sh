#!/usr/bin/env bash
# Fails when a C++ file differs from what clang-format makes of it (.clang-format at the top;
# Debian's clang-format, installed by scripts/setup.sh --test). Fix with:
#   git ls-files '*.hpp' '*.cpp' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "check_format: needs clang-format (scripts/setup.sh --test)" >&2; exit 1; }
files=$(git ls-files '*.hpp' '*.cpp' '*.h' 2>/dev/null || find include src bindings tests benchmarks examples \( -name '*.hpp' -o -name '*.cpp' \))
if ! echo "$files" | xargs clang-format --dry-run -Werror 2>/tmp/check_format.$$; then
  grep -E ': error:' /tmp/check_format.$$ | sed -E 's/:[0-9]+:[0-9]+: error:.*//' | sort -u | sed 's/^/  not formatted: /' >&2
  rm -f /tmp/check_format.$$
  echo "check_format: run clang-format -i on the files above ($(clang-format --version))" >&2
  exit 1
fi
rm -f /tmp/check_format.$$
echo "check_format: $(echo "$files" | wc -l) C++ files formatted ($(clang-format --version | sed 's/.*version //'))"
