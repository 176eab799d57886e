# The paper's beta scan at bz/bx = 3 on one 2-core machine, over several nights: where does the
# fixed point of the longer bodies appear (paper: critical beta 3.6, against 3.7 at bz/bx = 2)?
# The paper's bodies (bx = 3, bz = 9), slit Ly = 7 and run length tU0/sigma = 6, in a box of
# Lx = Lz = 8 bz = 72, beta = 2, 3, 3.5 and 4, 5 seeds (the runs at beta = 4 are those of
# config/paper_local_aspect_ratio.yaml, kept). A run costs about 0.74 core-hours (3 times one
# at bz/bx = 2): 15 runs to make, 11.1 core-hours, about 5.9 hours on 2 cores by its dry run.
# The engine saves a checkpoint on SIGTERM and every checkpoint_every steps; a stopped sweep
# resumes where it was.
#   python -m snakemake -n --cores 2 --configfile config/paper_local_aspect3_beta_scan.yaml   # its cost
#   python -m snakemake --cores 2 --configfile config/paper_local_aspect3_beta_scan.yaml
name: paper beta scan at bz/bx = 3 (local, 8 bz box)
reduced: >
  The paper's bodies, slit and run length in a box of Lx = Lz = 8 bz instead of 15 bz
  (docs/records/speed_accuracy.md: <cos theta> within 0.02 of the 15 bz box for the reduced pullers).
scene_template: config/scenes/pair_slit.yaml
outputs: results/paper_local_aspect3_beta_scan
reference: results/reference/paper_local_aspect3_beta_scan   # `snakemake reference` copies its figures here, beside the default's
seeds: 5
engine:
  threads: 1                      # two one-thread runs at a time on 2 cores
  cost_ns_per_particle_step: 60  # two one-thread runs at a time on 2 cores: 56.4 and 57.4 ns on the bz/bx = 2, beta = 3.5 scene, 2026-12-22 (docs/records/performance.md, "Scheduling the sweep")
  parallel_efficiency: 0.8
  checkpoint_every: 20000
sampling:
  samples_per_time_unit: 20
base:
  aspect: 3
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
  puller_strength:
    description: >
      The beta scan at bz/bx = 3 around the paper's critical beta 3.6 (Sec. VI), from beta = 2
      (no fixed point at bz/bx = 2) to the fixed point at beta = 4
    product:
      beta: [2, 3, 3.5, 4]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
