# A small periodic box of SRD+a fluid at the paper's MPC parameters (Theers et al. 2016):
# 10 particles per cell, alpha = 130 degrees, h = 0.02, kT = 1, cell-level MBS thermostat.
# Use: equilibrium checks (temperature, momentum conservation, flat velocity profile).
box: [16, 16, 16]
walls: none
fluid:
  density: 10
  collision: srd+a
  angle: 130
  dt: 0.02
  kT: 1.0
  thermostat: mbs
  force: [0.0, 0.0, 0.0]
run:
  steps: 2000
  seed: 1
  sample_every: 100
