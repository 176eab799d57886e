# Two squirmers in a narrow slit (Theers et al. 2016, Sec. VI): the paper's base point,
# bz = 6, bx = 3, B1 = 0.05, beta = 4, Ly = 7, Lx = Lz = 15 bz, theta0 = 3 pi/8, dcm = 3 bz,
# run to t U0/sigma = 6 (U0 = 0.0413218, sigma = 12), initial state of Eqs. 59-60.
#
# The sweep (analysis/sweep.py) takes `fluid` and `steric.safety_distance` from this file for
# every run and sets box, walls, run, bodies and steric.walls from the grid point, so this file
# is also a valid scene on its own:  python -m engine run config/scenes/pair_slit.yaml --out run.nc
box: [90, 7, 90]
walls: slit
fluid: {density: 10, collision: srd+a, angle: 130, dt: 0.02, kT: 1.0, thermostat: mbs, force: [0, 0, 0]}
run: {steps: 87846, seed: 1, sample_every: 726}
bodies:
  - {bz: 6.0, bx: 3.0, B1: 0.05, beta: 4.0, position: [36.0, 3.5, 45.0], orientation: [0.55557023302, 0.0, 0.831469612303]}
  - {bz: 6.0, bx: 3.0, B1: 0.05, beta: 4.0, position: [54.0, 3.5, 45.0], orientation: [-0.55557023302, 0.0, 0.831469612303]}
steric: {safety_distance: 0.05, walls: true}
