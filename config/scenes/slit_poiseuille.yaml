# Poiseuille flow in a slit: no-slip walls at y = 0 and y = Ly, a constant force g along x.
# Steady profile v_x(y) = rho g y (Ly - y) / (2 eta), rho = 10: with eta ~ 17.8 (SRD+a at the
# paper's parameters) the peak is about rho g Ly^2 / (8 eta) = 0.035, far below the sound speed.
# The momentum diffuses across the slit in ~ Ly^2 rho / eta = 56 time units (2800 steps); the
# run is 400 time units, so the later samples measure the viscosity from the parabola.
box: [20, 10, 10]
walls: slit
fluid:
  density: 10
  collision: srd+a
  angle: 130
  dt: 0.02
  kT: 1.0
  thermostat: mbs
  force: [0.005, 0.0, 0.0]
run:
  steps: 20000
  seed: 2
  sample_every: 200
