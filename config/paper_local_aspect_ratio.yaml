# The paper's fixed point for the longer bodies, bz/bx = 3, on one 2-core machine: pullers
# (beta = 4) at the paper's bodies (bx = 3, bz = 9), slit Ly = 7 and run length tU0/sigma = 6,
# in a box of Lx = Lz = 8 bz (the smallest the box-size study trusts for <cos theta> within
# 0.02), 5 seeds, against the same pullers at bz/bx = 2 (the base point of
# config/paper_local_beta_scan.yaml, whose runs are kept). The paper: <cos theta>* = 0.77 and
# 0.84 for bz/bx = 2 and 3. A bz/bx = 3 run costs about 3 bz/bx = 2 runs (a box 1.5^2 as
# large, 1.4 times the steps); bz/bx = 4 (7.1 times) is config/paper_local_aspect4.yaml's.
#   python -m snakemake -n --cores 2 --configfile config/paper_local_aspect_ratio.yaml   # its cost
#   python -m snakemake --cores 2 --configfile config/paper_local_aspect_ratio.yaml
name: paper aspect ratios at beta = 4 (local, 8 bz box)
reduced: >
  The paper's bodies, slit and run length in a box of Lx = Lz = 8 bz instead of 15 bz
  (docs/records/speed_accuracy.md: <cos theta> within 0.02 of the 15 bz box for the reduced pullers).
scene_template: config/scenes/pair_slit.yaml
outputs: results/paper_local_aspect_ratio
reference: results/reference/paper_local_aspect_ratio   # `snakemake reference` copies its figures here, beside the default's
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
  aspect_ratio:
    description: >
      The fixed point of pullers at bz/bx = 3 against bz/bx = 2 (paper <cos theta>* 0.84 and
      0.77, Sec. VI)
    product:
      aspect: [2, 3]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
