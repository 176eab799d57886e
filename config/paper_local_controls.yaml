# The paper's controls in its geometry on one 2-core machine: do the pullers that hold each
# other in the slit (beta = 4, bz/bx = 2: 5 of 5 pairs captured in
# config/paper_local_beta_scan.yaml) lose their fixed point, as the paper finds (Sec. VI), when
# the walls are removed (periodic y, the wall potential kept), when the bodies are spheres
# (bz = bx = 3) or when the slit is widened to Ly = 2 bz = 12? The paper's bodies, slit and run
# length tU0/sigma = 6 in a box of Lx = Lz = 8 bz (the smallest the box-size study trusts for
# <cos theta> within 0.02), 5 seeds each (10 for periodic y, where 5 left the verdict
# undecided), the base point included so that the figures compare each control with it
# (config/paper_local.yaml: all the paper's studies).
#   python -m snakemake -n --cores 2 --configfile config/paper_local_controls.yaml   # its cost
#   python -m snakemake --cores 2 --configfile config/paper_local_controls.yaml
name: paper controls (local, 8 bz box)
reduced: >
  The paper's bodies, slit and run length in a box of Lx = Lz = 8 bz instead of 15 bz
  (docs/records/speed_accuracy.md: <cos theta> within 0.02 of the 15 bz box for the reduced pullers).
scene_template: config/scenes/pair_slit.yaml
outputs: results/paper_local_controls
reference: results/reference/paper_local_controls   # `snakemake reference` copies its figures here, beside the default's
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
  periodic_y:
    description: >
      Periodic y (the wall potential kept) against the walls of the base point, pullers; 10 seeds,
      where 5 left the verdict undecided (2 of 5 pairs locked in a slow state)
    points:
      - {walls: none}
    seeds: 10
  spheres:
    description: Spheres (bz = bx = 3) against spheroids (bz/bx = 2), pullers
    product:
      aspect: [1, 2]
  slit_width_2bz:
    description: A slit of Ly = 2 bz = 12 against Ly = 7, pullers
    product:
      Ly: [7, 12]
fixed_points:
  late_fraction: 0.34
  capture_distance_over_bx: 0.5
  min_captured_fraction: 0.5
  min_seeds: 5
  drift_margin_cos_theta: 0.05
  drift_margin_over_bx: 0.1
