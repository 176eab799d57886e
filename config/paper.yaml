# The paper's study (Theers et al. 2016, Sec. VI): one thing varied at a time around the base
# set beta = 4, bz/bx = 2 at bx = 3 (bz = 6), Ly = 7, no-slip walls, Lx = Lz = 15 bz,
# B1 = 0.05, theta0 = 3 pi/8, run to t U0/sigma = 6 (the paper's figures end at 5-6).
# Meant for a cluster:  snakemake --configfile config/paper.yaml --workflow-profile workflow/profiles/slurm
name: paper
reduced: ""
reference: results/reference/paper   # `snakemake reference` copies its figures here, beside the default's
scene_template: config/scenes/pair_slit.yaml
seeds: 5
engine:
  threads: 8
  cost_ns_per_particle_step: 125  # CPU time of one engine thread on this scene, measured 2026-12-14 on the loaded 2-core VM (docs/records/performance.md)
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
  L_factor: 15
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
