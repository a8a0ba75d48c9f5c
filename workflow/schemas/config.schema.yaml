$schema: "https://json-schema.org/draft/2020-12/schema"
description: Scientific settings of the workflow (config/config.yaml). Lengths in m, times in s.
type: object
additionalProperties: false
properties:
  default_case:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: the case of config/cases/ that the default target runs
  default_sweep:
    type: [string, "null"]
    description: the sweep that the target `sweep` runs
  sweeps:
    type: object
    description: parameter sweeps, by name
    additionalProperties:
      type: object
      additionalProperties: false
      required: [base, vary]
      properties:
        base:
          type: string
          description: the case of config/cases/ the sweep starts from
        set:
          type: object
          description: "dotted entries of the case set for every point, e.g. time.end: 0.1"
        vary:
          type: object
          minProperties: 1
          description: "dotted numeric entries of the case and their values; the sweep runs every combination"
          additionalProperties:
            type: array
            minItems: 1
            items: {type: number}
  paper:
    type: object
    additionalProperties: false
    required: [base, figure_times]
    description: the paper's case (run as results/paper/) and the times of its figures
    properties:
      base:
        type: string
        description: the case of config/cases/ it starts from
      set:
        type: object
        description: "dotted entries of the case set for the paper's run, e.g. mesh.refinement: 1"
      figure_times:
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
        description: "s, times of Fig. 1 (pressure) and Fig. 2 (deformed domain)"
required: [default_case]
