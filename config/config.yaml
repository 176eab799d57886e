# The default sweep: a REDUCED version of the paper's Fig. 7 (pushers, neutral squirmers and
# pullers colliding in a slit) meant to run in 15 minutes or less on an idle 2-core machine (measured: README).
# Reduced against the paper (config/paper.yaml): bodies bx = 2, bz = 4 instead of 3, 6; box
# Lx = Lz = 6 bz = 24 instead of 15 bz = 90, slit Ly = 5 instead of 7; run to t U0/sigma = 3
# instead of 6; 5 seeds (the fewest with which the fixed-point criterion can say yes or no);
# only beta in {-4, 0, 4} at theta0 = 3 pi/8.
name: default (reduced)
reduced: >
  Reduced sweep: bx = 2, bz = 4 (paper 3, 6), Lx = Lz = 6 bz = 24 (paper 15 bz = 90), Ly = 5
  (paper 7), run to tU0/sigma = 3 (paper 6), 5 seeds (as the paper), beta in {-4, 0, 4} at
  theta0 = 3pi/8 only; 28 800 fluid particles per run (paper 567 000).
scene_template: config/scenes/pair_slit.yaml
seeds: 5
engine:
  threads: 1                      # two one-thread runs at a time on 2 cores
  cost_ns_per_particle_step: 130  # wall time per particle-step of a run, two at a time on 2 cores: median 128 over the 9 runs of 2026-12-17 11:53-12:04 and 94 over the 15 of 2026-12-18 19:43-19:54 (another VM; results/reference/README.md): the slower is kept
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
studies:
  squirmer_type:
    description: Fig. 7, pushers, neutral squirmers and pullers
    product:
      beta: [-4, 0, 4]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
