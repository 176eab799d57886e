# Kolmogorov flow: a periodic box (no walls) driven by f_x = A sin(2 pi m y / Ly) on every
# particle. The steady profile is v_x(y) = rho A / (eta k^2) sin(k y), k = 2 pi m / Ly, so the
# viscosity follows without walls: analysis.viscosity.kolmogorov_viscosity(run.nc).
# SRD+a at the paper's parameters (eta ~ 18.4): A = 0.0139 gives an amplitude of ~0.05 (Mach
# 0.04); the shear mode relaxes in tau_k = rho / (eta k^2) ~ 3.5 time units (180 steps), so the
# run's 6000 time units average ~1700 relaxation times: about 0.6 % statistical error on eta
# (docs/records/validation_fluid.md, "Kolmogorov flow").
box: [16, 16, 16]
walls: none
fluid:
  density: 10
  collision: srd+a
  angle: 130
  dt: 0.02
  kT: 1.0
  thermostat: mbs
  kolmogorov: {amplitude: 0.013879, mode: 1}
run:
  steps: 300000
  seed: 1
  sample_every: 50
