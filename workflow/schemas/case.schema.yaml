$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  A case file of config/cases/, in SI units. The mesh section's entries are checked by
  meshing/'s own strict parser (python -m meshing GEOMETRY --show-parameters lists them
  with units); the solver checks its parameter file again when it starts.
type: object
additionalProperties: false
$defs:
  positive: {type: number, exclusiveMinimum: 0}
  # a flap's normal nx, ny, nz [1]; common.smk checks its length is 1 (within 1e-6)
  unit_normal: {type: array, minItems: 3, maxItems: 3, items: {type: number}}
  windkessel:
    type: object
    additionalProperties: false
    required: [proximal_resistance, compliance, distal_resistance]
    description: >
      a three-element Windkessel (RCR) beyond the outlet: the outlet pressure
      p_out = P_c + proximal_resistance Q, compliance dP_c/dt = Q - (P_c -
      reference_pressure) / distal_resistance, Q the flux out per unit depth [m^2/s]
      (the channel is 2D), coupled implicitly in the solver's Newton system
    properties:
      proximal_resistance: {type: number, minimum: 0, description: "Pa s/m^2 (per unit depth)"}
      compliance: {$ref: "#/$defs/positive", description: "m^2/Pa (per unit depth)"}
      distal_resistance: {$ref: "#/$defs/positive", description: "Pa s/m^2 (per unit depth)"}
      reference_pressure: {type: number, description: "Pa, where the distal bed drains to (default 0)"}
      initial_pressure: {type: number, description: "Pa, P_c at t = 0 (default reference_pressure)"}
properties:
  geometry:
    enum: [channel, turek-hron, tube, tbad]
    description: the mesh family of meshing/
  mesh:
    type: object
    description: parameters of the geometry (lengths in m)
  physics:
    type: object
    additionalProperties: false
    required: [fluid, solid, mesh_motion]
    properties:
      fluid:
        type: object
        additionalProperties: false
        required: [density, kinematic_viscosity]
        properties:
          density: {$ref: "#/$defs/positive", description: "kg/m^3"}
          kinematic_viscosity: {$ref: "#/$defs/positive", description: "m^2/s"}
          convection_stabilization:
            enum: [none, SUPG]
            default: none
            description: >-
              none: the Galerkin form; SUPG: streamline-upwind Petrov-Galerkin (Fluid/Convection
              stabilization), for cell Reynolds numbers |v| h / nu much larger than 1
      solid:
        type: object
        additionalProperties: false
        required: [density, youngs_modulus, poisson_ratio]
        properties:
          density: {$ref: "#/$defs/positive", description: "kg/m^3"}
          youngs_modulus: {$ref: "#/$defs/positive", description: "Pa"}
          youngs_modulus_by_material:
            type: object
            description: "Pa, the Young's modulus of solid materials (by tag name, e.g. flap, entry_tear) that differ from youngs_modulus: a flap softer or stiffer than its wall"
            additionalProperties: {$ref: "#/$defs/positive"}
          poisson_ratio: {type: number, minimum: 0, exclusiveMaximum: 0.5, description: "1"}
          hoop_radius: {$ref: "#/$defs/positive", description: "m, the radius r of the tube the 2D channel is a section of: every wall cell gets the spring -kappa u per volume, kappa = youngs_modulus / r^2, the hoop stiffness the section lacks (default: none)"}
          foundation_damping: {type: number, minimum: 0, description: "Pa s/m^2, a dashpot per volume of every wall cell, -eta du/dt: the wall's viscous damping (default 0)"}
      mesh_motion:
        type: object
        additionalProperties: false
        required: [alpha_u]
        properties:
          alpha_u: {$ref: "#/$defs/positive", description: "1"}
  inflow:
    type: object
    additionalProperties: false
    required: [profile]
    properties:
      profile: {type: string, minLength: 1, description: "v1 [m/s], muparser expression of y [m]"}
      ramp_time: {type: number, minimum: 0, description: "s; 0 for an impulsive start"}
      scale: {$ref: "#/$defs/positive", description: "1; the profile times this (default 1)"}
      waveform:
        type: object
        additionalProperties: false
        required: [period]
        description: >
          a periodic factor g(t) [1] of the profile (after the ramp): the Fourier series
          mean + sum_k cos[k-1] cos(2 pi k t / period) + sin[k-1] sin(2 pi k t / period),
          or the series of `harmonics` terms fitted to a table of one cycle
        properties:
          period: {$ref: "#/$defs/positive", description: "s, the length of one cycle"}
          mean: {type: number, description: "1, the mean of g (default 1)"}
          cos: {type: array, items: {type: number}, description: "1, the cosine coefficients, k = 1, 2, ..."}
          sin: {type: array, items: {type: number}, description: "1, the sine coefficients, k = 1, 2, ..."}
          table:
            type: array
            minItems: 3
            items: {type: array, minItems: 2, maxItems: 2, items: {type: number}}
            description: "[t, g] pairs of one cycle, t [s] increasing in [0, period), g [1]; linear between them, periodic"
          harmonics: {type: integer, minimum: 1, description: "1, terms of the series fitted to a table (default 10)"}
          table_period: {$ref: "#/$defs/positive", description: "s, the cycle the table's times are of (default: period); the table is stretched to period, so that another heart rate (60 / period per minute) keeps the waveform's shape and mean"}
  support:
    type: object
    additionalProperties: false
    description: >
      the tissue around the vessel on the outer surfaces of the walls (outer_top,
      outer_bottom), a spring-dashpot traction sigma n = -stiffness u - damping du/dt per
      reference area (Moireau et al. 2012); in 2D it stands in for a tube's hoop
      stiffness, stiffness ~ E h / r^2
    properties:
      stiffness: {type: number, minimum: 0, description: "Pa/m"}
      damping: {type: number, minimum: 0, description: "Pa s/m"}
  outlet:
    type: object
    additionalProperties: false
    properties:
      backflow_stabilization: {type: number, minimum: 0, description: "1, beta of the backflow term -beta rho/2 (v.n)_- v on the outlet (Esmaily Moghadam et al. 2011); 0: off"}
      windkessel: {$ref: "#/$defs/windkessel"}
      pressure_ramp_time: {type: number, minimum: 0, description: "s; every Windkessel's p_out rises as (1 - cos(pi t / pressure_ramp_time)) / 2 over it, a start from initial_pressure that loads the walls smoothly (default 0: at once)"}
      resistance_scale: {$ref: "#/$defs/positive", description: "1, a factor on the proximal and distal resistances of every Windkessel (the lumen's and the false lumen's outlet), the peripheral resistance of the vascular bed; the compliances stay (default 1)"}
  false_lumen:
    type: object
    additionalProperties: false
    required: [open]
    description: >
      the false lumen of a dissection that has happened: with open true the rupturable
      layer and the entry tear are fluid from t = 0 (without this section, the paper's
      case: solid until the failure front converts them). Its end at the inlet is a
      blind, no-slip end; its end at the outlet is one too, or an outlet of its own with
      a Windkessel. (A second tear would cut the flap between the two loose in 2D.)
    properties:
      open: {const: true}
      windkessel: {$ref: "#/$defs/windkessel"}
  time:
    type: object
    additionalProperties: false
    required: [end, step]
    properties:
      end: {$ref: "#/$defs/positive", description: "s"}
      step: {$ref: "#/$defs/positive", description: "s"}
      scheme: {enum: [shifted Crank-Nicolson, Crank-Nicolson, backward Euler]}
      step_cut_factor:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        description: "1; a step whose Newton solve fails is retried with the step times this"
      minimum_step: {$ref: "#/$defs/positive", description: "s; no step is cut below this"}
      adaptive:
        type: object
        additionalProperties: false
        required: [velocity_tolerance, displacement_tolerance]
        description: >
          Error-controlled steps, step being the first: each step's local error (estimated
          against the quadratic extrapolation of the three levels before it) within the tolerances in every velocity
          and displacement unknown; steps land on the output times, the end and the times
          the failure front reaches a cell centre
        properties:
          velocity_tolerance: {$ref: "#/$defs/positive", description: "m/s"}
          displacement_tolerance: {$ref: "#/$defs/positive", description: "m"}
          maximum_step: {$ref: "#/$defs/positive", description: "s; at least minimum_step"}
          safety_factor:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            description: "1; the next step is this times the size at the tolerance"
          maximum_growth:
            type: number
            exclusiveMinimum: 1
            description: "1; the next step is at most this times the last"
  rupture:
    type: object
    additionalProperties: false
    anyOf:
      - required: [materials]
      - required: [criteria]
    dependentRequired:
      materials: [front_start, failure_speed]
      front_start: [materials]
      failure_speed: [materials]
    description: >
      Tissue failure. Prescribed: a solid cell of `materials` turns into fluid for good
      once phi = x - front_start - failure_speed * t <= 0 at its centre (reference
      coordinates). Computed from the solution: `criteria`, each intact solid cell of
      their materials that shares a face with fluid (the lumen, a tear, converted cells)
      fails at the end of the step in which its failure measure reaches the strength.
      Both may be given (e.g. an initial tear by phi, its growth by stress).
    properties:
      materials:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [lower_wall, flap, rupturable_layer, outer_wall, entry_tear]}
      front_start: {type: number, description: "m, x of the failure front at t = 0"}
      failure_speed: {type: number, minimum: 0, description: "m/s, speed of the failure front along x"}
      criteria:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [materials, measure, strength]
          properties:
            materials:
              type: array
              minItems: 1
              uniqueItems: true
              items: {enum: [lower_wall, flap, rupturable_layer, outer_wall, entry_tear]}
            measure:
              enum: [max_principal_stress, strain_energy_density]
              description: >
                max_principal_stress: the largest eigenvalue of the in-plane Cauchy stress
                [Pa]; strain_energy_density: the St. Venant-Kirchhoff energy per reference
                volume [J/m^3]
            strength:
              $ref: "#/$defs/positive"
              description: "Pa (max_principal_stress) or J/m^3 (strain_energy_density)"
      failure_measure:
        enum: [cell_mean, quadrature_maximum]
        description: "a cell's measure: the mean over its Gauss points, or their largest value"
      nonlocal_length:
        type: number
        minimum: 0
        description: >
          m: a cell's measure is the weighted mean over the intact cells of its criterion
          within this distance (weight (1 - r^2/l^2)^2 |K|); 0: local
      damage_time:
        type: number
        minimum: 0
        description: >
          s: rate-limited failure. A cell's damage grows by dt (index - 1) / damage_time
          while its failure index (measure / strength) exceeds 1 and fails at 1; 0: a cell
          fails in the step its index reaches 1
      max_conversions_per_step:
        type: integer
        minimum: 1
        description: "1; when more cells would fail in one step, the step is repeated smaller"
  newton:
    type: object
    additionalProperties: false
    properties:
      max_iterations: {type: integer, minimum: 1, description: "1, Newton iterations per solve before the step is cut"}
      absolute_tolerance: {$ref: "#/$defs/positive", description: "N/m, the l2 norm of the residual below which Newton has converged (N/m in the 2D momentum rows, m^2/s in the kinematic rows)"}
      relative_tolerance: {$ref: "#/$defs/positive", description: "1, the residual norm relative to its initial value below which Newton has converged"}
      reuse_contraction: {type: number, exclusiveMinimum: 0, maximum: 1, description: "1, the Jacobian is rebuilt after an iteration whose residual contracts by less, |R_new|/|R_old| above this (default 0.3); a 3D case, whose factorisation costs ~50 iterations with an old Jacobian, runs faster with a larger one"}
  output:
    type: object
    additionalProperties: false
    properties:
      times:
        type: array
        items: {type: number, minimum: 0}
        description: "s, snapshot times, in [0, time.end] and on distinct time steps"
      probes:
        type: array
        items: {type: array, items: {type: number}, minItems: 2, maxItems: 3}
        description: "m, probe points in reference coordinates, inside the mesh"
      energy_balance:
        type: boolean
        description: >
          the energy terms in the solver's table (kinetic and elastic energy, dissipation
          rate, inlet and outlet power); a pulsatile case's cycles then include the balance
          of each cycle (default false)
      probe_roles:
        type: object
        additionalProperties: false
        required: [flap, true_lumen, false_lumen]
        description: >
          which probe (index into probes) lies in the flap, on the true lumen's and on the
          false lumen's centre line: with inflow.waveform, the case's outputs then include
          its cycles (cycles.csv, figures/cycles.png)
        properties:
          flap: {type: integer, minimum: 0, description: "1, the index of the flap's probe in output.probes"}
          true_lumen: {type: integer, minimum: 0, description: "1, the index of the true lumen's probe in output.probes"}
          false_lumen: {type: integer, minimum: 0, description: "1, the index of the false lumen's probe in output.probes"}
      flap_normal:
        $ref: "#/$defs/unit_normal"
        description: >-
          1, the flap's unit normal in reference coordinates, pointing into the false lumen
          (tbad: the septum's normal; without it, 3D reads the radial displacement): the
          cycles then read the flap's motion as the displacement along it, u . n
          (flap_un); its length must be 1 within 1e-6, and it is for 3D cases only
      probe_sections:
        type: array
        description: >
          probe sections across the vessel, for the cycles (needs output.flap_normal):
          per section and cycle the flap's u . n, the flap movement index (Minami et al.
          1999) and the TL - FL pressure difference there, n the section's own normal
          where it has one, else flap_normal. The three displacement probes lie, in
          reference coordinates, on one line along n (within 1e-6 m), in the order true
          lumen wall, flap, false lumen wall
        items:
          type: object
          additionalProperties: false
          required: [flap, true_lumen_wall, false_lumen_wall, true_lumen, false_lumen]
          properties:
            flap: {type: integer, minimum: 0, description: "1, the index in output.probes of a probe on the flap's false-lumen face"}
            true_lumen_wall: {type: integer, minimum: 0, description: "1, the index in output.probes of a probe on the outer wall's inner surface across the true lumen, on the line through the flap's probe along the section's normal"}
            false_lumen_wall: {type: integer, minimum: 0, description: "1, the index in output.probes of a probe on the outer wall's inner surface across the false lumen, on that line"}
            true_lumen: {type: integer, minimum: 0, description: "1, the index in output.probes of a pressure probe in the true lumen at the section"}
            false_lumen: {type: integer, minimum: 0, description: "1, the index in output.probes of a pressure probe in the false lumen at the section"}
            normal:
              $ref: "#/$defs/unit_normal"
              description: >-
                1, the flap's unit normal at the section in reference coordinates,
                pointing into the false lumen, where it is not output.flap_normal (a
                curved vessel, bend_radius: the normal turns with the axis); the section's
                u . n, the line of its probes and its FD / AD are then along it (default:
                output.flap_normal); its length must be 1 within 1e-6
  parallel:
    type: object
    additionalProperties: false
    description: >
      how the solve is run; its results are the same on any number of processes, up to
      round-off (tests/test_mpi.py)
    properties:
      processes: {type: integer, minimum: 1, description: "1, MPI processes of the solve, one thread each (default 1: one process, with the rule's threads)"}
required: [geometry, mesh]
