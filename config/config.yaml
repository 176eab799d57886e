# The default sweep: a REDUCED version of the paper's phase diagram over (beta, bz/bx) and its
# Fig. 7 (pushers, neutral squirmers and pullers colliding in a slit), meant to run in 30 minutes
# or less on an idle 2-core machine from a fresh checkout (measured: README). Reduced against the
# paper (config/paper.yaml), each choice with what it costs (docs/records/speed_accuracy.md):
# - bodies bx = 2, bz = 3 and 4 (bz/bx = 1.5 and 2) instead of bx = 3, bz = 6, 9, 12: a run costs
#   about bz^3 (box and steps both grow with bz), so bz/bx = 3 at bx = 2 would cost 3.4 times
#   bz/bx = 2; bx = 2 reads the equipartition ratios 4-7 % high against 0-3 % at bx = 3;
# - B1 = 0.15 instead of 0.05: at the paper's B1 the reduced bodies' Peclet numbers would be 20
#   and 28 (the paper's bodies: 63; analysis.theory.peclet_number); at 0.15 they are 61 and 83,
#   and a time unit sigma/U0 takes a third of the steps. Reynolds number rho U0 bz/eta
#   0.19 and 0.28 (paper 0.14; the engine warns above 0.5), surface Mach number below 0.6 (the
#   swim speed holds to 1.6, docs/records/stability.md);
# - box Lx = Lz = 6 bz instead of 15 bz: at B1 = 0.05 the pullers' <cos theta> reads 0.03 high;
# - slit Ly = 5 instead of 7 (the same 0.5 gap beside a body of width 2 bx);
# - run to tU0/sigma = 5 instead of 6; 5 seeds (the fewest with which the fixed-point criterion
#   can say yes or no); theta0 = 3 pi/8 only.
name: default (reduced)
reduced: >
  Reduced sweep: bx = 2, bz = 3 and 4 (paper bx = 3, bz = 6, 9, 12), B1 = 0.15 (paper 0.05; Peclet
  numbers 61 and 83 about the paper's 63), Lx = Lz = 6 bz (paper 15 bz), Ly = 5 (paper 7), run
  to tU0/sigma = 5 (paper 6), 5 seeds (as the paper), theta0 = 3pi/8 only; 16 200 and 28 800
  fluid particles per run (paper 567 000 to 2.3 million).
scene_template: config/scenes/pair_slit.yaml
seeds: 5
engine:
  threads: 1                      # two one-thread runs at a time on 2 cores
  cost_ns_per_particle_step: 100  # wall time per particle-step of a run, two at a time on 2 cores: median 95.6 (bz/bx = 2) and 109 (bz/bx = 1.5) over the 70 runs of this sweep at B1 = 0.1, 2026-12-24 18:49-19:24 (fresh checkout)
  parallel_efficiency: 0.8
  checkpoint_every: 0
sampling:
  samples_per_time_unit: 20       # samples per sigma/U0
base:
  aspect: 2
  bx: 2
  beta: 4
  B1: 0.15
  Ly: 5
  walls: slit
  wall_potential: true
  L_factor: 6
  theta0_over_pi: 0.375
  dcm_over_bz: 3
  duration: 5
studies:
  squirmer_type:
    description: Fig. 7, pushers, neutral squirmers and pullers (points of the diagram below)
    product:
      beta: [-4, 0, 4]
  puller_strength_and_aspect_ratio:
    description: Phase diagram over (beta, bz/bx), five pullers' beta around the critical one
    product:
      beta: [-4, 0, 1, 2, 3, 4, 6]
      aspect: [1.5, 2]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
