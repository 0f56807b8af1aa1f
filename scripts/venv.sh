#!/usr/bin/env bash
# Create .venv with the Python tools the tests use (fmpy, pytest,
# fmu-manipulation-toolbox, dask.distributed), if it is not there yet.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/pytest ] || ! .venv/bin/python -c "import fmpy, fmu_manipulation_toolbox, dask.distributed" 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet --upgrade pip
  .venv/bin/pip install --quiet -r tests/requirements.txt
fi
