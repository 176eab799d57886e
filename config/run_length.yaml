# The run length of the pair scene: do the reduced pair's pushers (beta = -4) separate after
# tU0/sigma = 3, as the paper's do? The default sweep before 2026-12-24 (this body, slit and
# B1 = 0.05) stopped at 3 (paper: 6) and found 2 of 3 pusher pairs still together; it now runs
# B1 = 0.15 to 5 (config/config.yaml). Pushers and pullers (beta = 4) in its 6 bz box, run to
# tU0/sigma = 6, 8 seeds each: enough for the verdict to say no when 1 pair of 8 stays together
# (the Wilson interval of 1/8 ends at 0.47; of 1/5 at 0.62).
#   python -m snakemake --cores 2 --configfile config/run_length.yaml
# Outputs go to results/run_length/; the runs are new (duration is part of a run's name). The
# dry run (-n --cores 2) prints 1.2 core-hours, about 36 min on 2 cores from no runs (5 seeds took
# 12.5 min on 2026-12-18).
name: run length (reduced pair scene)
reduced: >
  Reduced pair scene: bx = 2, bz = 4 (paper 3, 6), Lx = Lz = 6 bz (paper 15 bz), Ly = 5 (paper 7),
  run to tU0/sigma = 6 (as the paper), 8 seeds (paper >= 5), pullers and pushers (beta = 4, -4)
  at theta0 = 3pi/8 only; 28 800 fluid particles per run (paper 567 000).
scene_template: config/scenes/pair_slit.yaml
seeds: 8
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
  duration: 6
outputs: results/run_length
reference: results/reference/run_length   # `snakemake reference` copies its figures here, beside the default's
studies:
  run_length:
    description: pullers and pushers in the default 6 bz box, run to tU0/sigma = 6
    product:
      beta: [-4, 4]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
