#!/usr/bin/env bash
# LAMMPS `fix srd` on the engine's "components: SRD" case (64^3 cells, density 10, plain SRD,
# random grid shift, no thermostat), for docs/records/performance.md's comparison with a peer.
#
#   bash benchmarks/peers/lammps_srd.sh [SIDE=64] [STEPS=50]
#
# Installs the PyPI wheels `lammps` and `mpich` into /tmp/lammps-venv (once), then runs 2 and
# 1 MPI ranks and prints ns per particle-step from LAMMPS's own loop time. fix srd needs a
# group of big particles: one sphere of diameter 1 is present, its neighbour lists hold only it.
# LAMMPS's SRD rotates about a random one of the box axes by 90 degrees (Malevanets-Kapral style
# as LAMMPS implements it), not the engine's 130 degrees about a random axis: the cost per
# particle-step is comparable, the fluid is not the paper's.
set -euo pipefail
SIDE=${1:-64}
STEPS=${2:-50}
VENV=/tmp/lammps-venv
HERE="$(cd "$(dirname "$0")" && pwd)"
if [ ! -x "$VENV/bin/lmp" ]; then
  python -m venv "$VENV"
  "$VENV/bin/pip" install -q lammps mpich
fi
export LD_LIBRARY_PATH="$VENV/lib:${LD_LIBRARY_PATH:-}"
for ranks in 2 1; do
  loop=$("$VENV/bin/mpirun" -np "$ranks" "$VENV/bin/lmp" -in "$HERE/lammps_srd.in" -var side "$SIDE" \
         -var steps "$STEPS" -log none | awk '/^Loop time/ {t=$4} END {print t}')
  python -c "n = 10 * $SIDE**3 + 1; print(f'LAMMPS fix srd, {$ranks} rank(s), {n} particles: ' \
             f'{$loop / $STEPS / n * 1e9:.1f} ns per particle-step ({$loop:.2f} s for $STEPS steps)')"
done
