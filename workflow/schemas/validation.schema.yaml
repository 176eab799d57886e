$schema: "https://json-schema.org/draft/2020-12/schema"
title: Single-body validations (config/validation.yaml)
description: >
  The runs of studies/validate_bodies.py (each the arguments of one command, its name given by
  them) and the figures drawn from them (docs/records/validation_bodies.md).
type: object
additionalProperties: false
required: [runs, figures]
properties:
  runs:
    description: "The arguments of one run each: KIND --OPTION VALUE ... (KIND: equipartition, orientation, swim, flow)."
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, pattern: "^(equipartition|orientation|swim|flow)( |$)"}
  figures:
    description: "Figures by file stem (results/validation_bodies/STEM.png)."
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_.+-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [draw, runs]
      properties:
        draw: {enum: [figure4, figure5, figure6]}
        runs: {type: array, minItems: 1, items: {type: string}}
        args: {type: string, default: ""}
