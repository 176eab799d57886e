# The paper's fixed point for bz/bx = 4 on one 2-core machine: pullers (beta = 4) at the paper's
# bodies (bx = 3, bz = 12), slit Ly = 7 and run length tU0/sigma = 6, in a box of Lx = Lz = 8 bz
# = 96 (the smallest the box-size study trusts for <cos theta> within 0.02), 5 seeds, beside
# bz/bx = 2 and 3 (config/paper_local_aspect_ratio.yaml, whose 10 runs are kept). The paper:
# <cos theta>* = 0.77, 0.84 and 0.88 for bz/bx = 2, 3 and 4 (Sec. VI). A bz/bx = 4 run costs
# 1.69 core-hours by the dry run, 7.1 bz/bx = 2 runs (a box 4 times as large, 1.8 times the
# steps): 5 runs to make, 8.4 core-hours, about 4.5 hours on 2 cores; a stopped sweep resumes
# where it was (the engine checkpoints on SIGTERM and every checkpoint_every steps).
#   python -m snakemake -n --cores 2 --configfile config/paper_local_aspect4.yaml   # its cost
#   python -m snakemake --cores 2 --configfile config/paper_local_aspect4.yaml
name: paper aspect ratios 2-4 at beta = 4 (local, 8 bz box)
reduced: >
  The paper's bodies, slit and run length in a box of Lx = Lz = 8 bz instead of 15 bz
  (docs/records/speed_accuracy.md: <cos theta> within 0.02 of the 15 bz box for the reduced pullers).
scene_template: config/scenes/pair_slit.yaml
outputs: results/paper_local_aspect4
reference: results/reference/paper_local_aspect4   # `snakemake reference` copies its figures here, beside the default's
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
      The fixed point of pullers at bz/bx = 2, 3 and 4 (paper <cos theta>* 0.77, 0.84 and
      0.88, Sec. VI)
    product:
      aspect: [2, 3, 4]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
