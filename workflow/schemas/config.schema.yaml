$schema: "https://json-schema.org/draft/2020-12/schema"
description: Scientific settings of the workflow (config/config.yaml). Lengths in m, times in s.
type: object
additionalProperties: false
properties:
  default_case:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: the case of config/cases/ that the default target runs
required: [default_case]
