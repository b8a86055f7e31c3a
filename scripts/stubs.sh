#!/usr/bin/env bash
# Regenerates the type stubs of the compiled module (python/urbanflight/_core/*.pyi)
# from the installed package with pybind11-stubgen. Run after changing the bindings;
# tests/python/test_stubs.py checks the stubs against the module with mypy's stubtest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
.venv/bin/python -m pip install -q "pybind11-stubgen>=2.5"
rm -rf python/urbanflight/_core
.venv/bin/pybind11-stubgen urbanflight._core -o python --numpy-array-use-type-var
touch python/urbanflight/py.typed
echo "stubs written to python/urbanflight/_core/"
