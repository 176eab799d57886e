# Do the pullers of the 8 bz box hold to tU0/sigma = 12? The bz/bx = 2 scan
# (config/paper_local_beta_scan.yaml, to the paper's tU0/sigma = 6) captures 3, 4 and 5 of 5
# pairs at beta = 3, 3.25 and 3.5, where the paper finds no fixed point below 3.7, and in the
# paper's 15 bz box 3 of 5 pairs at beta = 3 part after tU0/sigma ~ 2-4.5
# (config/paper_local_box_check.yaml). The same pullers in the 8 bz box at beta = 3, 3.25, 3.5
# and 3.75 (just above the paper's critical 3.7, so that the scan has an upper end), run twice as
# long, 5 seeds each: a critical beta at tU0/sigma = 12.
#   python -m snakemake -n --cores 2 --configfile config/paper_local_long_runs_beta_scan.yaml   # its cost
#   python -m snakemake --cores 2 --configfile config/paper_local_long_runs_beta_scan.yaml
# Read it against the scan at 6 (docs/records/phase_diagrams.md, 2026-12-24).
name: long runs at beta = 3 to 3.75 (8 bz box, tU0/sigma = 12)
reduced: >
  The paper's bodies and slit in a box of Lx = Lz = 8 bz instead of 15 bz, four beta (3, 3.25,
  3.5, 3.75), runs of tU0/sigma = 12 instead of the paper's 6, 5 seeds.
scene_template: config/scenes/pair_slit.yaml
outputs: results/paper_local_long_runs_beta_scan
reference: results/reference/paper_local_long_runs_beta_scan   # `snakemake reference` copies its figures and summary here
seeds: 5
engine:
  threads: 1                      # two one-thread runs at a time on 2 cores
  cost_ns_per_particle_step: 60   # as config/paper_local_beta_scan.yaml
  parallel_efficiency: 0.8
  checkpoint_every: 20000
sampling:
  samples_per_time_unit: 20
base:
  aspect: 2
  bx: 3
  beta: 3.5
  B1: 0.05
  Ly: 7
  walls: slit
  wall_potential: true
  L_factor: 8
  theta0_over_pi: 0.375
  dcm_over_bz: 3
  duration: 12
studies:
  long_runs:
    description: the pullers of the bz/bx = 2 scan at beta = 3 to 3.75 in its 8 bz box, run to tU0/sigma = 12
    product:
      beta: [3, 3.25, 3.5, 3.75]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
