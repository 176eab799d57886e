# One neutral spheroidal squirmer (B1 = 0.05, beta = 0), bz = 6, bx = 3, in a periodic box
# (paper Fig. 5: swim speed against Keller-Wu, Eq. 29, U0 = 0.0413 here; Re ~ 0.14, Pe ~ 60).
# It swims about 0.0413 * 0.02 * 20000 = 16.5 cells along its axis during the run.
box: [36, 36, 36]   # 6 bz: in a smaller periodic box the swimmer is slowed (engine/regimes.py)
walls: none
fluid:
  density: 10
  collision: srd+a
  angle: 130
  dt: 0.02
  kT: 1.0
  thermostat: mbs
run:
  steps: 20000
  seed: 4
  sample_every: 100
bodies:
  - bz: 6
    bx: 3
    B1: 0.05
    beta: 0
    position: [18, 18, 18]
    orientation: [1, 0, 1]
