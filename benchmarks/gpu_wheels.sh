#!/usr/bin/env bash
# Download, here, the wheels that the bare GPU machine lacks (it has numba, numba-cuda, numpy,
# scipy, xarray, pyyaml, pytest, tqdm, filelock, but no netCDF4 and no jsonschema, and no
# network), for its Python 3.12, into .gpu-wheels/ (ignored by git; carried to the machine:
# `carry: [".gpu-wheels"]`), their own dependencies included in case the machine lacks them.
# Then run benchmarks/gpu_check.sh there.
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip download --no-deps --only-binary=:all: --python-version 3.12 \
    --platform manylinux2014_x86_64 --platform manylinux_2_17_x86_64 --platform manylinux_2_28_x86_64 \
    -d .gpu-wheels netCDF4 cftime certifi jsonschema jsonschema-specifications referencing rpds-py attrs \
    typing-extensions packaging
ls -l .gpu-wheels
