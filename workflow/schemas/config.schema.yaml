$schema: "https://json-schema.org/draft/2020-12/schema"
title: Sweep configuration of the two-squirmer slit study
description: >
  config/config.yaml (the reduced default sweep) and config/paper.yaml (the paper's study).
  A study varies some grid parameters around `base`; the sweep is the union of all studies
  times `seeds` realisations. Units: MPC units (cells, sqrt(m a^2/kT)); durations in sigma/U0.
type: object
additionalProperties: false
required: [name, scene_template, seeds, engine, sampling, base, studies, fixed_points]
properties:
  name:
    description: A short name of the sweep, shown in the report and the summary.
    type: string
  reduced:
    description: >
      How this sweep departs from the paper's parameters (printed in the summary); empty for
      the paper's study.
    type: string
    default: ""
  outputs:
    description: >
      Folder of the sweep's aggregate, figures and summary (the runs themselves are kept in
      results/runs whatever this says, so that two sweeps share every run they have in common).
    type: string
    pattern: "^[A-Za-z0-9_./-]+$"
    default: results
  reference:
    description: >
      Folder, kept in git, that `snakemake reference` copies this sweep's figures and summary
      into, with the command, date, machine and engine that made them. The default sweep's are
      the README's gallery (results/reference); another sweep's go into a folder of its own,
      so that it never overwrites them.
    type: string
    pattern: "^results/reference(/[A-Za-z0-9_.-]+)*$"
    default: results/reference
  scene_template:
    description: >
      Scene YAML whose fluid and steric.safety_distance every run uses; the sweep sets box,
      walls, run, bodies and steric.walls.
    type: string
  seeds:
    description: Independent realisations per grid point (the paper's study uses at least 5).
    type: integer
    minimum: 1
  engine:
    type: object
    additionalProperties: false
    required: [threads, cost_ns_per_particle_step]
    properties:
      threads:
        description: Threads per engine run (the run rule's `threads:`; passed as --threads).
        type: integer
        minimum: 1
      cost_ns_per_particle_step:
        description: >
          Measured single-thread cost of the engine (`python -m engine bench`), in
          nanoseconds per fluid particle and MPC step; drives the cost and runtime estimates.
        type: number
        exclusiveMinimum: 0
      parallel_efficiency:
        description: Speed-up over threads divided by threads, for runs with threads > 1.
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.8
      device:
        description: >
          Where each run's steps go (`engine run --device`): cpu, or gpu (numba-cuda; each run
          job then asks for one GPU, resources gpu=1, which a local run limits with
          --resources gpu=N and the SLURM plugin turns into a GPU request). Changing it reruns
          the runs (the devices round differently). Set cost_ns_per_particle_step to the
          device's figure for the cost estimates.
        enum: [cpu, gpu]
        default: cpu
      checkpoint_every:
        description: Steps between engine checkpoints (0 = none).
        type: integer
        minimum: 0
        default: 0
      memory_bytes_per_particle:
        description: Memory estimate per fluid particle (cluster jobs' mem_mb).
        type: number
        exclusiveMinimum: 0
        default: 400
      memory_base_mb:
        description: Memory of the engine process without particles (numba, Python).
        type: number
        minimum: 0
        default: 1000
      runtime_safety_factor:
        description: Cluster wall-time limit = estimated run time x this factor.
        type: number
        minimum: 1
        default: 2
  sampling:
    type: object
    additionalProperties: false
    required: [samples_per_time_unit]
    properties:
      samples_per_time_unit:
        description: Samples per sigma/U0 that every run writes (at least); also the resolution of the common time axis tU0/sigma.
        type: number
        exclusiveMinimum: 0
  base:
    description: The base parameter set; every grid parameter is required here.
    $ref: "#/$defs/grid_point"
    required: [aspect, bx, beta, B1, Ly, walls, wall_potential, L_factor, theta0_over_pi, dcm_over_bz, duration]
  studies:
    description: Named studies; each varies a few grid parameters around the base.
    type: object
    minProperties: 1
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        description:
          type: string
        fixed:
          description: Overrides of the base for this study.
          $ref: "#/$defs/grid_point"
        product:
          description: A full product of the listed values.
          $ref: "#/$defs/grid_lists"
        points:
          description: A list of points (each overrides the base and `fixed`).
          type: array
          minItems: 1
          items:
            $ref: "#/$defs/grid_point"
        seeds:
          description: >
            Realisations per grid point of this study, where it needs other than the config's
            `seeds` (more, where a verdict was undecided); a point in several studies gets the
            most of theirs. Seeds 0 to seeds-1, so the runs made with fewer are kept.
          type: integer
          minimum: 1
  fixed_points:
    description: The criterion of a stable cooperative state (docs/pipeline.md).
    type: object
    additionalProperties: false
    properties:
      late_fraction:
        description: The late window is the last late_fraction of the common time axis.
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.34
      capture_distance_over_bx:
        description: A seed is captured if its surface distance stays below this times bx in the late window.
        type: number
        exclusiveMinimum: 0
        default: 0.5
      min_captured_fraction:
        description: >
          A fixed point needs the captured fraction of the seeds above this, with confidence
          (its Wilson interval wholly above); wholly below is "no".
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.5
      min_seeds:
        description: With fewer seeds with data the verdict is "undecided".
        type: integer
        minimum: 2
        default: 5
      drift_margin_cos_theta:
        description: >
          Stationary: the captured seeds' mean drift of <cos theta> between the halves of the
          late window lies within +- this margin (an equivalence test, TOST at 1 - confidence).
        type: number
        exclusiveMinimum: 0
        default: 0.05
      drift_margin_over_bx:
        description: The same for <d_s>, with the margin this times bx.
        type: number
        exclusiveMinimum: 0
        default: 0.1
      confidence:
        description: Confidence of every interval and test of the criterion.
        type: number
        exclusiveMinimum: 0.5
        exclusiveMaximum: 1
        default: 0.95
  speed_accuracy_config:
    description: >
      The grids file of the speed-accuracy study (targets speed_accuracy, speed_accuracy_<grid>;
      docs/records/speed_accuracy.md), relative to the repository or absolute; its own schema is
      workflow/schemas/speed_accuracy.schema.yaml. Another file:
      --config speed_accuracy_config=FILE. The sweep's targets do not read it.
    type: string
    minLength: 1
    default: config/speed_accuracy.yaml
  validation_config:
    description: >
      The runs and figures of the single-body validations (target validation;
      docs/records/validation_bodies.md), relative to the repository or absolute; its own schema is
      workflow/schemas/validation.schema.yaml. Another file: --config validation_config=FILE. The
      sweep's targets do not read it.
    type: string
    minLength: 1
    default: config/validation.yaml
  stability_full:
    description: >
      Whether the stability target (docs/records/stability.md) reruns its long Mach, time-step and
      thermostat sweeps (~3 min on 2 cores) into results/stability/ instead of redrawing their figures from
      the stored CSVs in results/reference/stability/ (or from a rerun's CSVs already in
      results/stability/): --config stability_full=true. The sweep's targets do not read it.
    type: boolean
    default: false
$defs:
  aspect:
    description: bz/bx (1 = sphere).
    type: number
    minimum: 1
  bx:
    description: Minor semi-axis (cells).
    type: number
    exclusiveMinimum: 0
  beta:
    description: B2/B1 (> 0 puller, < 0 pusher).
    type: number
  B1:
    description: Swimming mode (> 0; U0 sets the time unit).
    type: number
    exclusiveMinimum: 0
  Ly:
    description: Slit width (integer cells).
    type: integer
    minimum: 2
  walls:
    enum: [slit, none]
  wall_potential:
    type: boolean
  L_factor:
    description: Lx = Lz = round(L_factor bz).
    type: number
    exclusiveMinimum: 0
  theta0_over_pi:
    description: Initial angle between the axes, in units of pi.
    type: number
    minimum: 0
    exclusiveMaximum: 1
  dcm_over_bz:
    description: Initial centre-of-mass distance in units of bz.
    type: number
    exclusiveMinimum: 0
  duration:
    description: Simulated time in units of sigma/U0.
    type: number
    exclusiveMinimum: 0
  grid_point:
    type: object
    additionalProperties: false
    properties:
      aspect: {$ref: "#/$defs/aspect"}
      bx: {$ref: "#/$defs/bx"}
      beta: {$ref: "#/$defs/beta"}
      B1: {$ref: "#/$defs/B1"}
      Ly: {$ref: "#/$defs/Ly"}
      walls: {$ref: "#/$defs/walls"}
      wall_potential: {$ref: "#/$defs/wall_potential"}
      L_factor: {$ref: "#/$defs/L_factor"}
      theta0_over_pi: {$ref: "#/$defs/theta0_over_pi"}
      dcm_over_bz: {$ref: "#/$defs/dcm_over_bz"}
      duration: {$ref: "#/$defs/duration"}
  grid_lists:
    type: object
    additionalProperties: false
    minProperties: 1
    properties:
      aspect: {type: array, minItems: 1, items: {$ref: "#/$defs/aspect"}}
      bx: {type: array, minItems: 1, items: {$ref: "#/$defs/bx"}}
      beta: {type: array, minItems: 1, items: {$ref: "#/$defs/beta"}}
      B1: {type: array, minItems: 1, items: {$ref: "#/$defs/B1"}}
      Ly: {type: array, minItems: 1, items: {$ref: "#/$defs/Ly"}}
      walls: {type: array, minItems: 1, items: {$ref: "#/$defs/walls"}}
      wall_potential: {type: array, minItems: 1, items: {$ref: "#/$defs/wall_potential"}}
      L_factor: {type: array, minItems: 1, items: {$ref: "#/$defs/L_factor"}}
      theta0_over_pi: {type: array, minItems: 1, items: {$ref: "#/$defs/theta0_over_pi"}}
      dcm_over_bz: {type: array, minItems: 1, items: {$ref: "#/$defs/dcm_over_bz"}}
      duration: {type: array, minItems: 1, items: {$ref: "#/$defs/duration"}}
