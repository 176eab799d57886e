# The paper's Fig. 9 on one 2-core machine: do pullers (beta = 4, bz/bx = 2) reach the
# cooperative fixed point from every initial angle theta0 but the nearly parallel pi/8, as the
# paper finds (Sec. VI)? The paper's bodies, slit and run length tU0/sigma = 6 in a box of
# Lx = Lz = 8 bz (the smallest the box-size study trusts for <cos theta> within 0.02), 5 seeds;
# theta0 = 3pi/8 is the base point of config/paper_local_beta_scan.yaml, whose runs are kept.
# theta0 = pi/16 is left out: its pair, 1 sigma apart and closing at 0.2 U0, would meet only at
# tU0/sigma ~ 5, leaving no late window to judge (config/paper_local.yaml: all the paper's studies).
#   python -m snakemake -n --cores 2 --configfile config/paper_local_initial_angle.yaml   # its cost
#   python -m snakemake --cores 2 --configfile config/paper_local_initial_angle.yaml
name: paper initial angles (local, 8 bz box)
reduced: >
  The paper's bodies, slit and run length in a box of Lx = Lz = 8 bz instead of 15 bz
  (docs/records/speed_accuracy.md: <cos theta> within 0.02 of the 15 bz box for the reduced pullers).
scene_template: config/scenes/pair_slit.yaml
outputs: results/paper_local_initial_angle
reference: results/reference/paper_local_initial_angle   # `snakemake reference` copies its figures here, beside the default's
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
  initial_angle:
    description: >
      Fig. 9, pullers from theta0 = pi/8 (the paper's one angle without capture: nearly parallel
      pairs repel) to 7pi/16
    product:
      theta0_over_pi: [0.125, 0.25, 0.375, 0.4375]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
