# The speed-accuracy study (docs/records/speed_accuracy.md): one engine job per setting, each measuring an
# observable against theory and its own cost.
#   python -m snakemake --cores 2 speed_accuracy          the quick grid -> results/speed_accuracy/
#   python -m snakemake --cores 2 speed_accuracy_medium   the large grid's fluid, bodies at 3 % -> results/speed_accuracy/medium/
#   python -m snakemake --cores 2 speed_accuracy_swim_box the swimmer's periodic-box knob -> results/speed_accuracy/swim_box/
#   python -m snakemake --cores 2 speed_accuracy_large    the large grid -> results/speed_accuracy/large/ (not run)
# A setting that appears in both grids is one job (results/speed_accuracy/jobs/), run once.
# Outputs go to the ignored results/speed_accuracy/; the stored jobs and figures are in
# results/reference/speed_accuracy/, which a table reads for each job not run here
# (workflow/rules/speed_accuracy.smk, header).
# Runs are sized from a target statistical error (analysis.speed_accuracy.*_sizing), not by hand.
# Units: MPC units (a = m = kT = 1).

# A setting is recommended when |error| + sigmas x (its statistical error) <= tolerance.
tolerances:
  viscosity_srd: 0.03
  viscosity_srda: null          # no theory: the spread against the finest setting is shown, not judged
  swim_speed: 0.05
  omega_axial_swimming: 0.05
  equipartition_U: 0.05
  equipartition_omega_perp: 0.05
  equipartition_omega_axial: 0.05
sigmas: 1.0
# The cost that ranks settings (Pareto plots, recommendations). Both are in table.csv:
#   core_s_per_time_unit: threads x wall time / simulated time (what a dedicated machine would bill)
#   cpu_s_per_time_unit:  CPU time of the job process / simulated time
# On the shared 2-core machine the wall time mostly measures the other users' load (a job got
# 25-30 % of a core at load average 5), so the CPU time ranks the settings here.
cost: cpu_s_per_time_unit

grids:
  # ~9.5e9 particle-steps, about 17 core-minutes at the engine's ~100 ns per particle-step
  # (one thread): 10-15 minutes on 2 cores
  quick:
    fluid: {angle: 130, kT: 1.0, thermostat: mbs}
    poiseuille:
      box: [16, 10, 8]          # slit Ly = 10 between walls at y = 0 and 10
      density: [5, 10, 20]      # particles per cell
      dt: [0.02, 0.05, 0.1]
      v_max: 0.12               # peak flow speed (Mach 0.093); sets the force
      noise_factor: 1.3         # measured errors were 10-40 % above the slowest-mode estimate
      seed: 1
      collisions:
        srd: {target_error: 0.015}
        # SRD+a's eta is ~0.45 of the plain-SRD formula at the paper's point (18.5 / 41.2);
        # only used to size the force and the run
        srd+a: {target_error: 0.025, viscosity_prior_factor: 0.45}
    swim:
      bx: [2, 3, 4]
      aspect: 2                 # bz / bx
      B1: 0.05
      beta: 0.0
      box_over_bz: 4.125        # cubic periodic box of side ceil(4.125 bz): the smallest the engine
                                # accepts (steric reach 2 (bz + dv) + LJ range <= L/2)
      density: 10
      collision: srd+a
      dt: 0.02
      eta_prior: 18.5           # SRD+a at density 10, 130 deg, dt 0.02 (docs/records/validation_fluid.md)
      target_error: 0.08        # of U0
      discard_time: 20
      seed: 1
    threads:                    # the paper's fluid, once with 1 and once with 2 threads
      setting: {collision: srd+a, density: 10, dt: 0.02}
      target_error: 0.06        # a shorter run (1/6 of the grid point's): only the cost is compared
      threads: [1, 2]

  # What fits a few hours of this machine (~1.0e11 particle-steps, ~2 core-hours at ~60 ns):
  # the large grid's Poiseuille part (dt down to 0.01, 0.5 % / 1 % targets; the same 24 jobs),
  # the swimmer at bx = 2..6 sized for 3 %, and the paper's fluid with 1 and 2 threads at 3 %.
  medium:
    fluid: {angle: 130, kT: 1.0, thermostat: mbs}
    poiseuille:
      box: [16, 10, 8]
      density: [5, 10, 20]
      dt: [0.01, 0.02, 0.05, 0.1]
      v_max: 0.12
      noise_factor: 1.3
      seed: 1
      collisions:
        srd: {target_error: 0.005}
        srd+a: {target_error: 0.01, viscosity_prior_factor: 0.45}
    swim:
      bx: [2, 3, 4, 6]
      aspect: 2
      B1: 0.05
      beta: 0.0
      box_over_bz: [4.125]      # a list: jobs named by their box side, shared with swim_box
      density: 10
      collision: srd+a
      dt: 0.02
      eta_prior: 18.5
      target_error: 0.03
      discard_time: 20
      seed: 1
    threads:
      setting: {collision: srd+a, density: 10, dt: 0.02}
      target_error: 0.03
      threads: [1, 2]

  # The swimmer's periodic box (~3.5e10 particle-steps more): L = 4.125 bz (shared with `medium`)
  # against 6 bz, at bx = 2 and 3.
  swim_box:
    fluid: {angle: 130, kT: 1.0, thermostat: mbs}
    swim:
      bx: [2, 3]
      aspect: 2
      B1: 0.05
      beta: 0.0
      box_over_bz: [4.125, 6]
      density: 10
      collision: srd+a
      dt: 0.02
      eta_prior: 18.5
      target_error: 0.03
      discard_time: 20
      seed: 1

  # Not run (several core-hours): dt down to 0.01, tighter errors, bx = 6 and passive equipartition.
  large:
    fluid: {angle: 130, kT: 1.0, thermostat: mbs}
    poiseuille:
      box: [16, 10, 8]
      density: [5, 10, 20]
      dt: [0.01, 0.02, 0.05, 0.1]
      v_max: 0.12
      noise_factor: 1.3
      seed: 1
      collisions:
        srd: {target_error: 0.005}
        srd+a: {target_error: 0.01, viscosity_prior_factor: 0.45}
    swim:
      bx: [2, 3, 4, 6]
      aspect: 2
      B1: 0.05
      beta: 0.0
      box_over_bz: [4.125, 6]   # box-size knob: the finite-size effect of the periodic images
      density: 10
      collision: srd+a
      dt: 0.02
      eta_prior: 18.5
      target_error: 0.02
      discard_time: 20
      seed: 1
    passive:
      bx: [2, 3, 4]
      aspect: 2
      box_over_bz: 4.125
      density: 10
      collision: srd+a
      dt: 0.02
      target_error: 0.02        # of <Omega_b,z^2> I_z / kT
      discard_time: 10
      seed: 1
    threads:
      setting: {collision: srd+a, density: 10, dt: 0.02}
      target_error: 0.03
      threads: [1, 2]
