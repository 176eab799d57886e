#!/usr/bin/env bash
# The GPU engine's check on a bare machine with one NVIDIA GPU (H100 or H200), each step under
# its own timeout (7 min 45 s in all, besides unpacking the wheels and a few imports): the GPU
# tests on the device; `engine bench --device gpu` beside the card's copy bandwidth (periodic
# 64^3 and 128^3, the paper's slit and pair slit); the slit's Poiseuille viscosity on the GPU
# beside the CPU's (benchmarks/gpu_viscosity.py); the paper's pair scene
# (config/scenes/pair_slit.yaml, 567 000 particles) cut to 4000 steps, run by `engine run
# --device gpu` to a netCDF file, with its cost. Prepare the wheels here first (benchmarks/gpu_wheels.sh),
# then, with the device tool: run command "bash benchmarks/gpu_check.sh", carry
# [".gpu-wheels"], timeout_s 590. Everything it prints is also written under $OUT (or
# /tmp/gpu_check), so it comes back as a file too.
set -uo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-/tmp/gpu_check}
mkdir -p "$out"
exec > >(tee "$out/gpu_check.txt") 2>&1
started=$(date +%s)
echo "== $(date -u +%FT%TZ) gpu_check at $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
# the carried wheels unpacked into .gpu-site (a wheel is a zip of its installed files): no pip,
# no write to the system's Python, whatever it allows
python3 -c "import glob, zipfile; [zipfile.ZipFile(w).extractall('.gpu-site') for w in glob.glob('.gpu-wheels/*.whl')]"
export PYTHONPATH=$PWD:$PWD/.gpu-site
python3 -c "import jsonschema, netCDF4, xarray, yaml, scipy, filelock, tqdm" || { echo "!! a dependency is missing"; exit 1; }
python3 - <<'PY'
import numba, numpy
from numba import cuda
print("numba", numba.__version__, "numpy", numpy.__version__, "cuda available:", cuda.is_available())
if cuda.is_available():
    d = cuda.get_current_device()
    print("device", d.name, "compute capability", d.compute_capability)
PY
echo "== $(( $(date +%s) - started )) s: the GPU tests on the device (tests/test_gpu.py)"
NUMBA_ENABLE_CUDASIM=0 timeout 180 python3 -m pytest -q -p no:cacheprovider tests/test_gpu.py
echo "== $(( $(date +%s) - started )) s: engine bench --device gpu"
NUMBA_ENABLE_CUDASIM=0 timeout 150 python3 -m engine bench --device gpu --repeats 2 --steps 50
echo "== $(( $(date +%s) - started )) s: the Poiseuille viscosity on the GPU and on the CPU"
NUMBA_ENABLE_CUDASIM=0 timeout 75 python3 benchmarks/gpu_viscosity.py --threads 16
echo "== $(( $(date +%s) - started )) s: the paper's pair scene, 4000 steps, engine run --device gpu"
python3 - "$out" <<'PY'
import sys, yaml
scene = yaml.safe_load(open("config/scenes/pair_slit.yaml"))
scene["run"].update(steps=4000, sample_every=400)
yaml.safe_dump(scene, open(f"{sys.argv[1]}/pair_short.yaml", "w"))
PY
NUMBA_ENABLE_CUDASIM=0 timeout 60 python3 -m engine run "$out/pair_short.yaml" --out "$out/pair_short.nc" --device gpu \
    --cost "$out/pair_short_cost.json" --quiet && cat "$out/pair_short_cost.json" && python3 - "$out" <<'PY'
import sys, xarray as xr
with xr.open_dataset(f"{sys.argv[1]}/pair_short.nc") as d:
    print("device", d.attrs.get("device"), "temperature", d.temperature.values.round(4))
    print("body positions at the end", d.position.isel(time=-1).values.round(3).tolist())
PY
[ -s "$out/pair_short.nc" ] || echo "!! the pair run failed or ran out of time (no $out/pair_short.nc)"
echo "== $(( $(date +%s) - started )) s: done"
