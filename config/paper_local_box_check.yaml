# Is the critical beta of the bz/bx = 2 scan (config/paper_local_beta_scan.yaml: 2.97 [2.52, 3.16],
# against the paper's 3.7) an effect of its 8 bz box? The same pullers in the paper's box
# (Lx = Lz = 15 bz, 90 x 7 x 90), 5 seeds, at beta = 3 (3 of 5 captured in the 8 bz box), 3.25
# (4 of 5), 3.5 and 3.75 (all 5 captured in the 8 bz box; the paper finds no fixed point below 3.7):
# 20 runs, about 7 h on 2 idle cores (two one-thread runs of ≈ 41 min at a time; 872 min of
# engine time measured on 2026-12-24, the machine often shared).
#   python -m snakemake -n --cores 2 --configfile config/paper_local_box_check.yaml   # its cost
#   python -m snakemake --cores 2 --configfile config/paper_local_box_check.yaml
# Read the captured counts against the 8 bz box's (docs/records/phase_diagrams.md, 2026-12-24).
name: paper box check at beta = 3, 3.25, 3.5 and 3.75 (15 bz box)
reduced: >
  The paper's bodies, slit, run length and box (Lx = Lz = 15 bz) at four beta (3, 3.25, 3.5, 3.75),
  5 seeds (the paper's seed count is not stated).
scene_template: config/scenes/pair_slit.yaml
outputs: results/paper_local_box_check
reference: results/reference/paper_local_box_check   # `snakemake reference` copies its figures and summary here
seeds: 5
engine:
  threads: 1                      # two one-thread runs at a time on 2 cores
  cost_ns_per_particle_step: 79   # the median of the 45 runs of the 8 bz beta scan, two at a time (2026-12-23)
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
  L_factor: 15
  theta0_over_pi: 0.375
  dcm_over_bz: 3
  duration: 6
studies:
  box_check:
    description: the pullers of the bz/bx = 2 scan at beta = 3, 3.25, 3.5 and 3.75 in the paper's 15 bz box
    product:
      beta: [3.5, 3, 3.75, 3.25]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
