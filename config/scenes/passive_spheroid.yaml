# One passive prolate spheroid, bz = 6, bx = 3 (aspect ratio 2), in a periodic box of SRD+a
# fluid (paper Sec. V: equipartition, Eqs. 53-54, and orientation correlation, Eq. 55).
# The box side 32 keeps the steric diameter 2 (bz + dv) + LJ range = 12.1 below half the box.
box: [32, 32, 32]
walls: none
fluid:
  density: 10
  collision: srd+a
  angle: 130
  dt: 0.02
  kT: 1.0
  thermostat: mbs
run:
  steps: 10000
  seed: 3
  sample_every: 50
bodies:
  - bz: 6
    bx: 3
    B1: 0
    position: [16, 16, 16]
    orientation: [0, 0, 1]
