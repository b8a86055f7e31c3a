#!/usr/bin/env bash
# Install anywhere (docs/build.md, "Install without Debian's Eigen"): builds the sdist, then a
# wheel from that sdist the way `pip install` does on a user's machine (isolated build
# environment, build-system.requires from PyPI) with the system Eigen hidden
# (URBANFLIGHT_EIGEN_SYSTEM=OFF), so Eigen must come from the cmeel-eigen wheel; installs the
# wheel into a fresh venv and flies a short plan with it. It compiles the extension once more
# from scratch (no ccache hits: the sources sit in a fresh temporary folder), so it is not part
# of the default test command: `UF_INSTALL_CHECK=1 scripts/test.sh` runs it, or run it alone.
# Prints the time of each step; the full logs stay in build/install_check/. With --record the
# step times also go into docs/build_times.md.
set -euo pipefail
cd "$(dirname "$0")/.."
record=0
[ "${1:-}" = "--record" ] && record=1
[ -x .venv/bin/python ] || scripts/setup.sh
. scripts/lib/build_progress.sh
root="$PWD"
work="$root/build/install_check"
rm -rf "$work"
mkdir -p "$work/dist"
PY="$root/.venv/bin/python"
# At most two compile jobs (ninja's default is cores + 2), as every build on a shared 2-core machine.
export CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-2}"
t0=$SECONDS

echo "install check: sdist"
"$PY" -c "import sys; from scikit_build_core.build import build_sdist; print(build_sdist(sys.argv[1]))" \
  "$work/dist" >"$work/sdist.log" 2>&1 || { cat "$work/sdist.log"; exit 1; }
sdist=$(ls "$work"/dist/urbanflight-*.tar.gz)
echo "  $(basename "$sdist") ($((SECONDS - t0)) s)"
printf 'sdist %d s\n' "$((SECONDS - t0))" >"$work/timings.txt"
tar -tzf "$sdist" >"$work/sdist.files"
for f in cmake/FindEigenWithFallback.cmake pyproject.toml CMakeLists.txt include src bindings python/urbanflight; do
  grep -q "^urbanflight-[^/]*/$f" "$work/sdist.files" || { echo "install check: the sdist lacks $f" >&2; exit 1; }
done

echo "install check: wheel from the sdist, isolated, system Eigen hidden (compiles the extension)"
t1=$SECONDS
# A fresh venv builds it, as on a user's machine: nothing from .venv leaks into the build.
python3 -m venv "$work/venv"
VPY="$work/venv/bin/python"
uf_build_with_progress "$work/wheel.log" "$VPY" -m pip wheel -v --no-deps -w "$work/dist" "$sdist" \
  -C cmake.define.URBANFLIGHT_EIGEN_SYSTEM=OFF
wheel_s=$((SECONDS - t1))
printf 'venv-and-isolated-wheel-build %d s\n' "$wheel_s" >>"$work/timings.txt"
grep -E "urbanflight: Eigen [0-9.]+ from .*cmeel\.prefix" "$work/wheel.log" \
  || { echo "install check: the build did not take Eigen from cmeel-eigen" >&2; exit 1; }

echo "install check: install the wheel and fly a plan"
t2=$SECONDS
whl=$(ls "$work"/dist/urbanflight-*.whl)
"$VPY" -m pip install -q "$whl" >"$work/install.log" 2>&1 || { tail -n 30 "$work/install.log"; exit 1; }
(cd "$work" && MPLBACKEND=Agg "$VPY" - <<'PYEOF'
import numpy as np
import urbanflight as uf

wp = np.array([[0, 0, 20], [60, 0, 20], [60, 50, 25], [0, 80, 30]], float)
traj = uf.plan(wp)
end = traj.sample(np.array([0.0, traj.duration]))
assert uf.__file__.find("install_check") >= 0, uf.__file__   # the wheel, not the source tree
assert np.allclose(end.position[0], wp[0], atol=1e-6) and np.allclose(end.position[-1], wp[-1], atol=1e-3)
try:
    uf.plan(np.array([[0, 0, 20], [np.nan, 0, 20]]))
    raise SystemExit("a NaN waypoint was accepted")
except uf.InvalidInputError as err:
    print(f"  plan through 4 waypoints: {traj.duration:.2f} s; bad input: {err}")
PYEOF
) || exit 1
printf 'install-wheel-and-plan %d s\n' "$((SECONDS - t2))" >>"$work/timings.txt"
echo "install check: passed (wheel build $wheel_s s, all $((SECONDS - t0)) s)"
if [ "$record" = 1 ]; then
  python3 scripts/lib/record_build_times.py install-check "$work/timings.txt" \
    "scripts/install_check.sh: pip wheel from the sdist, isolated, URBANFLIGHT_EIGEN_SYSTEM=OFF" \
    "the wheel build compiles the library and the extension from scratch with Eigen from cmeel-eigen"
fi
