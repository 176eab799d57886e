# The paper's geometry on one 2-core machine (issue: "the paper's geometry overnight"): the
# paper's bodies (bx = 3; bz = 6, 9, 12), slit Ly = 7, runs to tU0/sigma = 6 and the paper's
# studies (config/paper.yaml), in the smallest box the box-size study trusts for <cos theta>
# within 0.02, Lx = Lz = 8 bz (docs/records/speed_accuracy.md), instead of the paper's 15 bz.
#   python -m snakemake -n --cores 2 --configfile config/paper_local.yaml    # its cost first
# Two one-thread runs at a time, as the default sweep. Its dry run prints the core-hours and
# the wall time on the --cores given: 260 runs, 197 core-hours, about 4.1 days on 2 cores at
# the engine's measured speed, far beyond one night; config/paper_local_beta_scan.yaml is the
# part that fits one: the bz/bx = 2 beta scan (about 5.4 h).
name: paper (local, 8 bz box)
reduced: >
  The paper's bodies, slit and run length in a box of Lx = Lz = 8 bz instead of 15 bz
  (docs/records/speed_accuracy.md: <cos theta> within 0.02 of the 15 bz box for the reduced pullers).
scene_template: config/scenes/pair_slit.yaml
outputs: results/paper_local
reference: results/reference/paper_local   # `snakemake reference` copies its figures here, beside the default's
seeds: 5
engine:
  threads: 1                      # two one-thread runs at a time on 2 cores
  cost_ns_per_particle_step: 60  # two one-thread runs at a time on 2 cores: 56.4 and 57.4 ns on the bz/bx = 2, beta = 3.5 scene, 2026-12-22 (docs/records/performance.md, "Scheduling the sweep")
  parallel_efficiency: 0.8
  checkpoint_every: 20000
sampling:
  samples_per_time_unit: 20
base:
  aspect: 2
  bx: 3
  beta: 4
  B1: 0.05
  Ly: 7
  walls: slit
  wall_potential: true
  L_factor: 8
  theta0_over_pi: 0.375
  dcm_over_bz: 3
  duration: 6
studies:
  squirmer_type:
    description: Fig. 7, pushers, neutral squirmers and pullers at theta0 = 3pi/8
    product:
      beta: [-4, 0, 4]
  puller_strength_and_aspect_ratio:
    description: Phase diagram over (beta, bz/bx)
    product:
      beta: [-4, 0, 2, 3, 3.5, 4, 5, 6]
      aspect: [2, 3, 4]
  near_critical_beta:
    description: A finer beta scan near the critical beta (paper 3.7, 3.6, 3.4 for bz/bx = 2, 3, 4)
    product:
      beta: [3.25, 3.75]
      aspect: [2, 3, 4]
  slit_width:
    description: Phase diagram over (beta, Ly/bz); Ly = 12 is Ly = 2 bz at bz = 6
    product:
      Ly: [7, 9, 12]
      beta: [3.5, 4, 5, 6]
  slit_width_2bz:
    description: Ly = 2 bz for the other aspect ratios (no fixed point expected)
    points:
      - {aspect: 3, Ly: 18}
      - {aspect: 4, Ly: 24}
  initial_angle:
    description: Fig. 9, theta0 from pi/16 to 7pi/16
    product:
      theta0_over_pi: [0.0625, 0.125, 0.1875, 0.25, 0.3125, 0.375, 0.4375]
  periodic_y:
    description: Walls against periodic y (the wall potential kept)
    product:
      walls: [slit, none]
      beta: [-4, 0, 4]
  spheres:
    description: Spheres (bz = bx = 3) against spheroids (bz/bx = 2)
    product:
      aspect: [1, 2]
      beta: [-4, 0, 4]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
