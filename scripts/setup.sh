#!/usr/bin/env bash
# Installs what urbanflight needs on a Debian machine, then the package itself
# into ./.venv. Idempotent: a second run only rebuilds what changed.
#   scripts/setup.sh            runtime (package + CLI)
#   scripts/setup.sh --test     also the test dependencies (GoogleTest, pytest, scipy, and
#                               dask[distributed] for the Monte Carlo cluster backend, mypy for the stub check,
#                               chromium for the flight.html test, clang-format for scripts/check_format.sh, mcap-protobuf-support to read flight.mcap
#                               back, tomli for the Python < 3.11 TOML path, ruckig as the planner's
#                               time-optimal oracle, ruff for the Python lint and format check)
#   scripts/setup.sh --fuzz     the test dependencies and atheris (scripts/fuzz.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
want_test=0
want_fuzz=0
[ "${1:-}" = "--test" ] && want_test=1
[ "${1:-}" = "--fuzz" ] && want_test=1 && want_fuzz=1

debs=(g++ make libeigen3-dev)
[ "$want_test" = 1 ] && debs+=(libgtest-dev libgmock-dev chromium clang-format)
debs+=(ccache)   # compiler cache, used by CMakeLists.txt when present (URBANFLIGHT_CCACHE)
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || debs+=(python3-venv)
python3 -c 'import sysconfig, os; assert os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h"))' \
  >/dev/null 2>&1 || debs+=(python3-dev)
missing=()
for d in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$d" 2>/dev/null | grep -q "install ok installed" || missing+=("$d")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    SUDO=""
  elif command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
  else
    echo "urbanflight setup: please install these Debian packages as root, then rerun:" >&2
    echo "  apt-get install ${missing[*]}" >&2
    exit 1
  fi
  echo "urbanflight setup: installing Debian packages: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
PY=.venv/bin/python
# Build tools live in the venv, so the build needs no isolation (and no re-download).
echo "urbanflight setup: Python dependencies into .venv"
$PY -m pip install -q "scikit-build-core>=0.10" "pybind11>=2.12" "cmake>=3.18" ninja numpy matplotlib pymap3d tqdm \
  "tomli>=1.1; python_version < '3.11'" "mcap>=1.1" "foxglove-schemas-protobuf>=0.2" "protobuf>=4.21" "plotly>=5.15" \
  "shapely>=2.1" "osmium>=4.0" "pymavlink>=2.4.40"
if [ "$want_test" = 1 ]; then
  # ruff pinned: a newer ruff brings new rules and formatter changes, a lint step that fails on
  # code nobody touched (scripts/test.sh; bump it on purpose, with the fixes it asks for).
  $PY -m pip install -q pytest scipy "dask[distributed]" mypy "mcap-protobuf-support>=0.5" "tomli>=1.1" \
    "ruckig>=0.12" "ruff==0.17.7"
fi
if [ "$want_fuzz" = 1 ]; then
  $PY -m pip install -q "atheris>=2.3"
fi
# The build: what it compiles, ninja's progress and the time it took (the full log is kept).
. scripts/lib/build_progress.sh
ntu=$(ls src/*/*.cpp bindings/*.cpp | wc -l)
if ls build/cp*-*/.ninja_log >/dev/null 2>&1; then  # scikit-build-core: build/{wheel_tag}
  kind="incremental: only what changed since the last build is recompiled"
else
  kind="cold: every unit is compiled, several minutes on a 2-core machine"
fi
if command -v ccache >/dev/null 2>&1; then
  kind="$kind; ccache on (a unit it has seen compiles in well under a second)"
else
  kind="$kind; no ccache (installing it, Debian's ccache, makes rebuilds in a fresh tree fast)"
fi
echo "urbanflight setup: building the C++ library and the Python extension urbanflight._core"
echo "  ($ntu C++ files, Release; $kind)"
uf_build_with_progress build/setup-build.log $PY -m pip install -v --no-build-isolation --no-deps .
