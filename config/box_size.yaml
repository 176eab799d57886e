# The box-size knob for the pair scene: the reduced pair's pullers (beta = 4, which have
# a fixed point) and pushers (beta = -4, which should not) in boxes of side Lx = Lz = 6, 8, 12
# and 15 bz (the paper's), 5 seeds each (the fewest the fixed-point verdicts can decide with), so that the fixed-point <cos theta> and whether a fixed point exists can
# be compared with the largest box.
#   python -m snakemake --cores 2 --configfile config/box_size.yaml
# Outputs go to results/box_size/ (aggregate, figures, summary). The body, slit and B1 = 0.05
# are those of the default sweep before 2026-12-24 (tU0/sigma <= 3; the default now runs
# B1 = 0.15 to 5, config/config.yaml), whose Lx = 6 bz runs were these runs. The dry run
# (-n --cores 2) prints 4.92 core-hours, about 2.3 h on 2 cores, at the config's 160 ns per
# particle-step (3 seeds took 75 min on 2 cores on 2026-12-15).
name: box size (reduced pair scene)
reduced: >
  Reduced pair scene: bx = 2, bz = 4 (paper 3, 6), Lx = Lz = 6, 8, 12, 15 bz (paper 15 bz), Ly = 5
  (paper 7), run to tU0/sigma = 3 (paper 6), 5 seeds (as the paper), pullers and pushers
  (beta = 4, -4) at theta0 = 3pi/8 only; 28 800 to 180 000 fluid particles per run (paper 567 000).
scene_template: config/scenes/pair_slit.yaml
seeds: 5
engine:
  threads: 1                      # two one-thread runs at a time on 2 cores
  cost_ns_per_particle_step: 160  # as config/config.yaml
  parallel_efficiency: 0.8
  checkpoint_every: 0
sampling:
  samples_per_time_unit: 20       # samples per sigma/U0
base:
  aspect: 2
  bx: 2
  beta: 4
  B1: 0.05
  Ly: 5
  walls: slit
  wall_potential: true
  L_factor: 6
  theta0_over_pi: 0.375
  dcm_over_bz: 3
  duration: 3
outputs: results/box_size
reference: results/reference/box_size   # `snakemake reference` copies its figures here, beside the default's
studies:
  box_size:
    description: pullers and pushers in periodic boxes of side Lx = Lz = 6, 8, 12 and 15 bz
    product:
      L_factor: [6, 8, 12, 15]
      beta: [-4, 4]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
