$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  A case file of config/cases/. The mesh section's entries are checked by meshing/'s own
  strict parser (python -m meshing GEOMETRY --show-parameters lists them with units).
type: object
additionalProperties: false
properties:
  geometry:
    enum: [channel, turek-hron, tube]
    description: the mesh family of meshing/
  mesh:
    type: object
    description: parameters of the geometry (lengths in m)
required: [geometry, mesh]
