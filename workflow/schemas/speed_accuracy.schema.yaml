$schema: "https://json-schema.org/draft/2020-12/schema"
title: Speed-accuracy study (config/speed_accuracy.yaml)
description: >
  Grids of resolution knobs; every point is one engine job that measures an observable against
  theory and its own cost (docs/records/speed_accuracy.md). MPC units. Runs are sized from target
  statistical errors by analysis.speed_accuracy.
type: object
additionalProperties: false
required: [tolerances, grids]
$defs:
  positive: {type: number, exclusiveMinimum: 0}
  fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
  positives:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/positive"}
  collision: {enum: [srd, srd+a]}
  threads:
    type: array
    minItems: 1
    items: {type: integer, minimum: 1}
  body:
    type: object
    additionalProperties: false
    required: [bx, aspect, box_over_bz, density, collision, dt, target_error, discard_time]
    properties:
      bx: {$ref: "#/$defs/positives", description: "minor semi-axes (cells)"}
      aspect: {type: number, minimum: 1, description: "bz / bx"}
      B1: {type: number, description: "squirming amplitude (swim only)"}
      beta: {type: number, description: "B2 / B1 (swim only)"}
      box_over_bz:
        description: cubic periodic box of side ceil(box_over_bz * bz); a list makes a box-size study
        anyOf: [{$ref: "#/$defs/positive"}, {$ref: "#/$defs/positives"}]
      density: {$ref: "#/$defs/positive"}
      collision: {$ref: "#/$defs/collision"}
      dt: {$ref: "#/$defs/positive"}
      eta_prior: {$ref: "#/$defs/positive", description: "expected viscosity, sizes the swim run"}
      target_error: {$ref: "#/$defs/fraction", description: "relative statistical error the run is sized for"}
      noise_factor: {$ref: "#/$defs/positive", default: 1.0}
      discard_time: {type: number, minimum: 0, description: "equilibration dropped (time units)"}
      seed: {type: integer, minimum: 0, default: 1}
      threads: {$ref: "#/$defs/threads"}
  grid:
    type: object
    additionalProperties: false
    required: [fluid]
    properties:
      fluid:
        type: object
        additionalProperties: false
        required: [angle, kT, thermostat]
        properties:
          angle: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 180, description: "rotation angle (degrees)"}
          kT: {$ref: "#/$defs/positive"}
          thermostat: {enum: [mbs, none]}
      poiseuille:
        type: object
        additionalProperties: false
        required: [box, density, dt, v_max, collisions]
        properties:
          box:
            type: array
            minItems: 3
            maxItems: 3
            items: {type: integer, minimum: 4}
          density: {$ref: "#/$defs/positives"}
          dt: {$ref: "#/$defs/positives"}
          v_max: {type: number, exclusiveMinimum: 0, maximum: 0.3, description: "peak flow speed; sets the force"}
          noise_factor: {$ref: "#/$defs/positive", default: 1.3}
          seed: {type: integer, minimum: 0, default: 1}
          threads: {$ref: "#/$defs/threads"}
          collisions:
            type: object
            minProperties: 1
            additionalProperties: false
            patternProperties:
              "^(srd|srd\\+a)$":
                type: object
                additionalProperties: false
                required: [target_error]
                properties:
                  target_error: {$ref: "#/$defs/fraction"}
                  viscosity_prior_factor: {$ref: "#/$defs/positive", default: 1.0}
      swim:
        allOf:
          - {$ref: "#/$defs/body"}
          - {required: [B1, eta_prior]}
      passive: {$ref: "#/$defs/body"}
      threads:
        type: object
        additionalProperties: false
        required: [setting, threads]
        properties:
          setting:
            type: object
            additionalProperties: false
            required: [collision, density, dt]
            properties:
              collision: {$ref: "#/$defs/collision"}
              density: {$ref: "#/$defs/positive"}
              dt: {$ref: "#/$defs/positive"}
          target_error: {$ref: "#/$defs/fraction", description: "sizes these runs (default: the grid point's)"}
          threads: {$ref: "#/$defs/threads"}
properties:
  tolerances:
    description: Relative tolerance per observable (null = no theory, not judged).
    type: object
    additionalProperties:
      anyOf: [{$ref: "#/$defs/positive"}, {type: "null"}]
  sigmas:
    description: A setting meets its tolerance when |error| + sigmas * uncertainty <= tolerance.
    type: number
    minimum: 0
    default: 1.0
  cost:
    description: The cost column that ranks settings (Pareto front, recommendations).
    enum: [core_s_per_time_unit, cpu_s_per_time_unit]
    default: core_s_per_time_unit
  grids:
    type: object
    required: [quick]
    additionalProperties: {$ref: "#/$defs/grid"}
