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
  physiological_case:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: the case of config/cases/ that the target `physiological` runs
  mpi_launcher:
    type: string
    pattern: "\\{processes\\}"
    description: >
      the command that starts a solve on more than one MPI process (a case's
      parallel.processes), {processes} standing for their number (default: Open MPI's
      "mpirun -np {processes} --oversubscribe"; profiles/slurm sets srun's)
  sweeps:
    type: object
    description: parameter sweeps, by name (a folder name, as the workflow's sweep wildcard allows)
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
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
        figures:
          type: object
          description: >
            the heat maps of a sweep over two entries, by name (default: the paper's case's,
            peak pressure, worst det F, false-lumen area, flap RMS, converted cells): a
            quantity of the case's time series, reduced over time
          propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
          additionalProperties:
            type: object
            additionalProperties: false
            required: [variable, reduce]
            properties:
              variable: {type: string, description: "a variable of timeseries.nc, e.g. probe_pressure"}
              reduce: {enum: [last, max, min, mean, rms], description: "over time"}
              probe: {type: integer, minimum: 0, description: "1, the probe's index, for a quantity per probe"}
              minus_probe: {type: integer, minimum: 0, description: "1, the index of the probe whose value is subtracted (a difference between two probes)"}
              since: {type: number, minimum: 0, description: "s; only the time from here on (the last cycle of a pulsatile run)"}
  convergence:
    type: object
    additionalProperties: false
    required: [base, space, time, times, probes]
    description: "the convergence study (target `convergence`): mesh levels at one time step and time steps on one mesh level, sharing one run"
    properties:
      base:
        type: string
        description: the case of config/cases/ it refines
      set:
        type: object
        description: "dotted entries of the case set for every run, e.g. output.probes"
      space:
        type: object
        additionalProperties: false
        required: [refinements, time_step]
        description: the series in space
        properties:
          refinements:
            type: array
            minItems: 3
            items: {type: integer, minimum: 0}
            description: "1, mesh levels (each doubles every cell count), coarse to fine"
          time_step:
            type: number
            exclusiveMinimum: 0
            description: "s, the time step of every run of the series; one of time.time_steps"
      time:
        type: object
        additionalProperties: false
        required: [time_steps, refinement]
        description: the series in time
        properties:
          time_steps:
            type: array
            minItems: 3
            items: {type: number, exclusiveMinimum: 0}
            description: "s, each half the one before"
          refinement:
            type: integer
            minimum: 0
            description: "1, the mesh level of every run of the series; one of space.refinements"
      times:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        description: "s, the output times whose values are compared"
      probes:
        type: object
        additionalProperties: false
        required: [flap]
        description: "indices into the runs' output.probes"
        properties:
          flap: {type: integer, minimum: 0, description: "1, the index of the flap's probe"}
          true_lumen: {type: integer, minimum: 0, description: "1, the index of the probe under the flap in the true lumen"}
          false_lumen: {type: integer, minimum: 0, description: "1, the index of the probe above the flap in the false lumen"}
  stress: &stability_map
    type: object
    additionalProperties: false
    required: [base, time_limit, maps]
    description: the stability map (targets `stress` and `stress_physiological`), stressed variants of a case, each map a sweep over two entries
    properties:
      base:
        type: string
        description: the case of config/cases/ every map starts from
      set:
        type: object
        description: "dotted entries of the case set for every point, e.g. time.end: 0.1"
      time_limit:
        type: number
        exclusiveMinimum: 0
        description: "s of wall time per point; a point still running then ends as 'time limit'"
      maps:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        description: "maps by name, each a sweep over two entries of the case"
        additionalProperties:
          type: object
          additionalProperties: false
          required: [vary]
          properties:
            set:
              type: object
              description: "dotted entries set for this map's points (after stress.set)"
            vary:
              type: object
              minProperties: 2
              maxProperties: 2
              description: "two dotted numeric entries of the case and their values"
              additionalProperties:
                type: array
                minItems: 1
                items: {type: number}
            must_finish:
              type: object
              description: "a varied entry and its least value: every point of the map at or above it must finish, or the target fails (exit 4)"
              additionalProperties: {type: number}
  stress_physiological: *stability_map
  step_cost:
    type: object
    additionalProperties: false
    required: [base, resolutions, variants, judged, target]
    description: the cost of a time step (target `step_cost`), a case at several mesh levels, each run once per set of solver settings
    properties:
      base:
        type: string
        description: the case of config/cases/ every run starts from
      set:
        type: object
        description: "dotted entries of the case set for every run, e.g. time.end: 0.3"
      resolutions:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        description: "mesh levels by name (mesh.refinement of each)"
        additionalProperties: {type: integer, minimum: 0}
      variants:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        description: "solver settings by name: entries 'Subsection/Entry: value' of the solver's parameters, set on the command line of each run"
        additionalProperties:
          type: object
          propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9 _-]*(/[A-Za-z][A-Za-z0-9 _-]*)+$"}
          additionalProperties: {type: [number, string, boolean]}
      judged:
        type: string
        description: the variant whose step is held to the target
      target:
        type: number
        minimum: 1
        description: "1, the largest wall time of a step of the judged variant, in units of its floor (one residual assembly and one back-substitution per Newton iteration)"
      recorded:
        type: object
        description: "per resolution, the judged variant's Newton iterations and Jacobians per step as measured [1]; a run above them by more than count_tolerance misses the target"
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [newton_per_step, jacobians_per_step]
          properties:
            newton_per_step: {type: number, exclusiveMinimum: 0, description: "1, Newton iterations per step"}
            jacobians_per_step: {type: number, minimum: 0, description: "1, Jacobians assembled per step"}
      count_tolerance:
        type: number
        minimum: 0
        default: 0.1
        description: "1, how far above its recorded value a judged run's Newton iterations or Jacobians per step may be"
  scaling:
    type: object
    additionalProperties: false
    required: [level_growth_target, process_growth_target, studies]
    description: how the solver's cost grows (target `scaling`), studies of a case at consecutive mesh levels, each run once per variant (solver settings) and process count, judged by the growth of the linear iterations per Newton iteration
    properties:
      level_growth_target:
        type: number
        exclusiveMinimum: 0
        description: "1, the largest factor by which the linear iterations per Newton iteration may grow from one mesh level to the next (the same variant and processes)"
      process_growth_target:
        type: number
        exclusiveMinimum: 0
        description: "1, the largest factor by which the linear iterations per Newton iteration may grow from 1 process to N (the same level and variant)"
      studies:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        description: "the studies by name (a folder of results/scaling/)"
        additionalProperties:
          type: object
          additionalProperties: false
          required: [base, resolutions, variants]
          properties:
            base:
              type: string
              description: the case of config/cases/ every run starts from
            set:
              type: object
              description: "dotted entries of the case set for every run, e.g. time.end: 0.003"
            start:
              type: number
              exclusiveMinimum: 0
              description: "s, the time the runs start at: each resolution runs from rest to it once (its spin-up, with the case's own solver) and every run starts from that checkpoint (Time/Initial state); a time step of the case before its time.end. Refined by the solver, only the coarsest level spins up and the finer ones start from its state interpolated onto their cells"
            refined_by:
              type: string
              enum: [mesh, solver]
              default: mesh
              description: "how a level is made: 'mesh', Gmsh meshes it (mesh.refinement = the level); 'solver', every level reads the coarsest level's mesh and p4est refines it (Mesh/Global refinements = the level above the coarsest), so the finer levels need no spin-up of their own (with a start, not for a case with failure zones, whose runs start only from a checkpoint on their own mesh)"
            resolutions:
              type: object
              minProperties: 1
              propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
              description: "mesh levels by name (mesh.refinement of each, or the solver's refinements past the coarsest, by refined_by), consecutive"
              additionalProperties: {type: integer, minimum: 0}
            variants:
              type: object
              minProperties: 1
              propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
              description: "runs by name: the MPI process counts each runs on and the solver's entries 'Subsection/Entry: value'"
              additionalProperties:
                type: object
                additionalProperties: false
                properties:
                  processes:
                    type: array
                    minItems: 1
                    uniqueItems: true
                    items: {type: integer, minimum: 1}
                    default: [1]
                    description: "1, the MPI process counts the variant runs on, each once"
                  settings:
                    type: object
                    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9 _-]*(/[A-Za-z][A-Za-z0-9 _-]*)+$"}
                    additionalProperties: {type: [number, string, boolean]}
  scaling_studies:
    type: [string, array]
    items: {type: string}
    description: "the studies of scaling that its target runs, as a list or comma-separated (e.g. --config scaling_studies=paper); all without it"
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
  benchmarks:
    type: object
    additionalProperties: false
    required: [steady, levels, transient, transient_level]
    description: the solver's verification benchmarks
    properties:
      steady:
        type: array
        items: {enum: [CSM1, CSM2, CFD1, CFD2, FSI1]}
      levels:
        type: array
        items: {type: integer, minimum: 0, maximum: 5}
        description: "1, mesh refinement levels of the steady cases"
      transient:
        type: array
        items: {enum: [CSM3, CFD3, FSI2, FSI3]}
      transient_level:
        type: integer
        minimum: 0
        maximum: 5
        description: "1, mesh refinement level of the transient cases"
      transient_levels:
        type: object
        description: per transient case, a level other than transient_level
        propertyNames: {enum: [CSM3, CFD3, FSI2, FSI3]}
        additionalProperties: {type: integer, minimum: 0, maximum: 5}
      continued:
        type: object
        description: >-
          per transient case, the simulated time [s] of a run one level finer that starts
          from the end of the case's own run (its periodic state), on its mesh refined once
        propertyNames: {enum: [CSM3, CFD3, FSI2, FSI3]}
        additionalProperties: {type: number, exclusiveMinimum: 0}
      manufactured_solutions:
        type: boolean
        description: also tabulate the manufactured-solution convergence (space and time)
required: [default_case]
