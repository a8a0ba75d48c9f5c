# Scientific settings of the workflow; every length in m, time in s. The case files in
# config/cases/ hold the parameters of each case; workflow/schemas/ says what is allowed.
default_case: dissection
default_sweep: failure_speed_stiffness
# The physiological scene (target `physiological`, make physiological): pulsatile inflow,
# Windkessel outlets, tissue support, a false lumen open through an entry tear.
physiological_case: dissection_physiological
# How a solve on more than one MPI process (a case's parallel.processes) is started,
# {processes} standing for their number: Open MPI's mpirun, oversubscribed so that it also
# starts where the machine has fewer cores than processes. profiles/slurm replaces it with
# srun, which starts them in the job's allocation.
mpi_launcher: "mpirun -np {processes} --oversubscribe"

# The paper's figures (target `paper`): its case at the paper's resolution, every cell
# count doubled, and the times of its Fig. 1 and Fig. 2.
paper:
  base: dissection
  set:
    mesh.refinement: 1
  figure_times: [0.7, 0.9]

sweeps:
  # Speed of the failure front against wall stiffness over the first 0.3 s of the paper's
  # case (default resolution). At the paper's 4.5 mm/s the front reaches no further layer
  # cell centre (2 mm apart) by then; at 20 mm/s it passes three. Every combination of the
  # values under `vary` is a case of its own, in results/sweeps/<sweep>/<entry>=<value>_.../;
  # `set` changes the base case for all of them. About 10 min on a 2-core machine.
  failure_speed_stiffness:
    base: dissection
    set:
      time.end: 0.3
      output.times: [0.3]  # s: the base case's 0.7 and 0.9 s lie past this end
    vary:
      rupture.failure_speed: [0.0045, 0.02]             # m/s
      physics.solid.youngs_modulus: [2.0e+5, 4.0e+5, 8.0e+5]  # Pa

  # The physiological scene's wall stiffness against the size of its entry tear (5, 10 and
  # 20 mm), three cardiac cycles each (the hoop spring E / r^2 follows E). Its heat maps
  # are of the last cycle, t >= 2 s: what the false lumen and the flap do once the run is
  # within a few % of periodic. About 35 min on a 2-core machine (9 runs of 4 min).
  physiological_stiffness_tear:
    base: dissection_physiological
    set:
      time.end: 3.0
      output.times: [3.0]
    vary:
      physics.solid.youngs_modulus: [4.0e+5, 8.0e+5, 1.6e+6]  # Pa
      mesh.entry_tear.x_end: [0.02, 0.025, 0.035]             # m: tears of 5, 10, 20 mm
    figures:
      false_lumen_pressure_mean: {variable: probe_pressure, reduce: mean, probe: 2, since: 2.0}
      true_lumen_pressure_systolic: {variable: probe_pressure, reduce: max, probe: 1, since: 2.0}
      lumen_pressure_difference_largest: {variable: probe_pressure, reduce: max, probe: 1, minus_probe: 2, since: 2.0}
      flap_uy_rms: {variable: probe_uy, reduce: rms, probe: 0, since: 2.0}
      false_lumen_outflow_mean: {variable: outlet_flow_layer_outlet_end, reduce: mean, since: 2.0}

  # The tear grown by the stress (dissection_tear_growth.yaml): the layer's strength against
  # the wall's stiffness, over the first 0.22 s, in which the flap's swing after the inflow's
  # ramp drives the growth. About 10 min on 2 cores (9 runs).
  tear_growth_strength_stiffness:
    base: dissection_tear_growth
    set:
      time.end: 0.22
      output.times: [0.22]
    vary:
      rupture.criteria.0.strength: [500.0, 1000.0, 2000.0]    # Pa
      physics.solid.youngs_modulus: [2.0e+5, 4.0e+5, 8.0e+5]  # Pa
    figures:
      torn_length: {variable: converted_length, reduce: last}
      front_reach: {variable: front_position, reduce: last}
      front_speed_largest: {variable: front_speed, reduce: max}

  # How the grown tear depends on the mesh (conversion-based fracture does): mesh levels
  # 0, 1, 2 (cells of 2, 1, 0.5 mm along the layer; time step 1 ms), each with the local
  # measure and with a nonlocal one over 4 mm, to 0.22 s (on level 0 the growth ends at
  # 0.18 s). The level-0 runs take 1 min each, level 1 12 min, level 2 about 40 min.
  tear_growth_mesh:
    base: dissection_tear_growth
    set:
      time.end: 0.22
      output.times: [0.22]
    vary:
      mesh.refinement: [0, 1, 2]
      rupture.nonlocal_length: [0.0, 0.004]                   # m
    figures:
      torn_length: {variable: converted_length, reduce: last}
      front_reach: {variable: front_position, reduce: last}
      front_speed_largest: {variable: front_speed, reduce: max}

# The convergence study (target `convergence`), results in results/convergence/: the paper's
# case on three mesh levels at the default time step, and with three time steps on the
# paper's mesh level (5 runs, the one on level 2 about 50 min on 2 cores; every run resumes
# from its checkpoints), each with two probes more: under the flap in the true lumen and
# above it in the false lumen (the converted layer). Observed orders, Richardson estimates
# and the work-precision figure per quantity.
convergence:
  base: dissection
  set:
    output.probes: [[0.025, 0.02855], [0.01, 0.01575], [0.02, 0.028], [0.02, 0.02865]]  # m
  space: {refinements: [0, 1, 2], time_step: 1.0e-3}        # time_step in s
  time: {time_steps: [2.0e-3, 1.0e-3, 5.0e-4], refinement: 1}  # s
  times: [0.7, 0.9]                      # s
  probes: {flap: 0, true_lumen: 2, false_lumen: 3}

# The stability map (target `stress`), results in results/stress/: the paper's case
# stressed one pair of entries at a time over the ranges where users take it, through the
# ramp and the start-up (0.15 s). Each map is a sweep (results/sweeps/stress_<map>/); every
# point ends as finished, newton failed (at the smallest step), non-finite, mesh inverted
# (where) or time limit, and stress.nc and figures/<map>.png show which.
stress:
  base: dissection
  set:
    time.end: 0.15
    output.times: [0.15]   # s: the base case's 0.7 and 0.9 s lie past this end
  time_limit: 1800         # s of wall time per point
  maps:
    stiffness_speed:
      vary:
        physics.solid.youngs_modulus: [1.0e+4, 1.0e+5, 1.0e+6, 1.0e+7]  # Pa
        rupture.failure_speed: [0.0, 0.01, 0.1, 1.0]                   # m/s
    step_inflow:
      vary:
        time.step: [1.0e-4, 1.0e-3, 1.0e-2]                            # s
        inflow.scale: [0.1, 1.0, 3.0]                                  # 1
    flap_start:
      set:
        mesh.cells.lower_wall: 6   # the thinnest flap grades the walls from 0.05 mm
        mesh.cells.outer_wall: 6
      vary:
        mesh.flap_thickness: [5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4]          # m
        inflow.ramp_time: [0.0, 0.1]                                   # s; 0: impulsive

# The physiological scene's stability map (target `stress_physiological`), results in
# results/stress_physiological/: dissection_physiological.yaml over the wall stiffness
# (0.2-1.6 MPa; the hoop spring E / r^2 follows E) and the entry tear (3, 10, 20 mm from
# x = 15 mm), one map per heart rate (60, 100 and 120 per minute: the waveform's 1 s table
# stretched to the period) and peripheral resistance (both Windkessels' R_p and R_d x0.5
# and x2: mean pressures of about 48 and 190 mmHg), 72 points, each through the first flow
# reversal (0.33-0.45 of a period) and the second systole (to 1.35 periods). Every point
# with E >= 0.3 MPa at a heart rate of at most 100 per minute must finish (must_finish:
# the target fails otherwise). About 75 min on 2 cores (snakemake --set-threads solve=1
# -c2 runs two points at once).
stress_physiological:
  base: dissection_physiological
  time_limit: 1800         # s of wall time per point
  maps:
    hr60_resistance_half:
      set: {inflow.waveform.period: 1.0, time.end: 1.35, output.times: [1.35], outlet.resistance_scale: 0.5}
      vary: &stiffness_tear
        physics.solid.youngs_modulus: [2.0e+5, 4.0e+5, 8.0e+5, 1.6e+6]  # Pa
        mesh.entry_tear.x_end: [0.018, 0.025, 0.035]                   # m: 3, 10, 20 mm
      must_finish: &stiff_walls {physics.solid.youngs_modulus: 3.0e+5}  # Pa
    hr60_resistance_double:
      set: {inflow.waveform.period: 1.0, time.end: 1.35, output.times: [1.35], outlet.resistance_scale: 2.0}
      vary: *stiffness_tear
      must_finish: *stiff_walls
    hr100_resistance_half:
      set: {inflow.waveform.period: 0.6, time.end: 0.81, output.times: [0.81], outlet.resistance_scale: 0.5}
      vary: *stiffness_tear
      must_finish: *stiff_walls
    hr100_resistance_double:
      set: {inflow.waveform.period: 0.6, time.end: 0.81, output.times: [0.81], outlet.resistance_scale: 2.0}
      vary: *stiffness_tear
      must_finish: *stiff_walls
    hr120_resistance_half:
      set: {inflow.waveform.period: 0.5, time.end: 0.676, output.times: [0.676], outlet.resistance_scale: 0.5}
      vary: *stiffness_tear
    hr120_resistance_double:
      set: {inflow.waveform.period: 0.5, time.end: 0.676, output.times: [0.676], outlet.resistance_scale: 2.0}
      vary: *stiffness_tear

# The cost of a time step (target `step_cost`), results in results/step_cost/: the paper's
# case through its ramp and start-up at the default and the paper's resolution, each run
# once with the solver's settings before the step was tuned (a new symbolic analysis for
# every factorization, OpenBLAS's own threads, iterative refinement of the solves with a
# fresh Jacobian, a Jacobian whenever Newton contracts by less than 10) and once as they are. Per run: the step's wall time, its Newton iterations and
# Jacobians, the time per call of each part, and the floor (one residual assembly and one
# back-substitution per Newton iteration). Each run has the machine to itself (all cores);
# about 15 min on 2 cores. Fails when a step of `judged` costs more than `target` floors.
step_cost:
  base: dissection
  set:
    time.end: 0.3
    output.times: [0.3]    # s: the base case's 0.7 and 0.9 s lie past this end
  resolutions: {default: 0, paper: 1}   # mesh.refinement
  variants:
    before:
      Linear solver/Reuse analysis: false
      Linear solver/BLAS threads: 0
      Linear solver/Iterative refinement: true
      Newton/Reuse contraction: 0.1
    tuned: {}
  judged: tuned
  target: 2.5    # 1: measured 1.94 (default) and 1.69 (paper); 2.5 leaves room for a busy machine
  # More Newton iterations lower the ratio to the floor: the judged runs' counts per step
  # are held to these (measured with the tuned settings), at most count_tolerance above.
  recorded:
    default: {newton_per_step: 5.54, jacobians_per_step: 0.29}
    paper: {newton_per_step: 7.06, jacobians_per_step: 0.26}
  count_tolerance: 0.1   # 1: 10 % more than recorded is a regression

# The solver's verification benchmarks (target `benchmarks`), results in results/benchmarks/:
# Turek & Hron (2006) steady cases on a sequence of meshes and transient cases at one
# coarse level, against the published values (solver/cases/turek_hron/: turek_hron_2006.json,
# featflow_level4.json, targets.json); the manufactured-solution convergence tables.
benchmarks:
  steady: [CSM1, CSM2, CFD1, CFD2, FSI1]
  levels: [0, 1, 2]
  transient: [CSM3, CFD3, FSI2, FSI3]
  transient_level: 0
  # FSI2 and FSI3 need level 1 for their amplitudes (on level 0: FSI2's 4-8 % low, FSI3's
  # 6-27 %); about 1.6 h (FSI2) and 1.85 h (FSI3) on 2 cores. CFD3 sheds no vortices on level
  # 0 within its 10 s (the lift settles at -52 N/m); on level 1 it does from t = 4 s, 1 h
  # measured beside other runs (so an upper bound).
  transient_levels: {CFD3: 1, FSI2: 1, FSI3: 1}
  # FSI3's drag amplitude needs level 2: this carries the end of its level-1 run to level 1
  # refined once and runs 1.2 s more there (6.6 periods of the bar; the summaries use the
  # last third, two of them), instead of 10 s from rest: 1.56 h measured, partly on one thread.
  continued: {FSI3: 1.2}
  manufactured_solutions: true

# How the solver's cost grows (target `scaling`), results in results/scaling/<study>/: each
# study is a case at consecutive mesh levels (mesh.refinement; each doubles every cell count:
# 4 times the cells in 2D, 8 in 3D), each level run once per variant (the solver's entries)
# and process count. Per run: the wall time per step [s], the Newton iterations per step [1],
# the linear (FGMRES) iterations per Newton iteration [1] and the peak memory per DoF [B],
# printed and in results/scaling/scaling.csv. The target fails (exit 4) when the linear
# iterations per Newton iteration grow more than level_growth_target times from one level
# to the next (the same variant and processes) or more than process_growth_target times
# from 1 process to N (the same level and variant). On this 2-core machine 4 and 8
# processes are oversubscribed (config's mpi_launcher): judge their counts, not their times.
# Each run takes the machine (all cores). `--config scaling_studies=paper` runs one study.
scaling:
  level_growth_target: 1.3     # 1: per refinement level
  process_growth_target: 1.2   # 1: from 1 to N processes
  studies:
    # The paper's case (2D) for its first steps, with the conversions of the layer's cells
    # at x <= 25 mm at t = 0.
    paper:
      base: dissection
      set:
        time.end: 0.003        # s: three steps of 1 ms
        output.times: []       # s: the case's 0.7 and 0.9 s lie past this end
      resolutions: {level0: 0, level1: 1, level2: 2, level3: 3}   # 700 to 44,800 cells
      variants:
        fgmres:
          processes: [1, 2, 4, 8]
          settings: {Linear solver/Solver: FGMRES}   # AMG blocks, the wall by MUMPS
    # The 3D case (the paper's on the layered tube) for ten steps of its ramp at two mesh
    # levels (600 and 4,800 cells) with the direct solver (MUMPS) and with FGMRES. Level 1
    # on MUMPS needs about 20 GB (measured on 2 processes: 19 GB for 259,542 DoFs). Level 2
    # (38,400 cells, about 2e6 DoFs) is left out: at level 0's 33 kB per DoF with FGMRES
    # it would need about 65 GB (estimated), more than this 24 GB machine has.
    paper_3d:
      base: dissection_3d
      set:
        time.end: 0.01         # s: ten steps of 1 ms
        output.times: []
      resolutions: {level0: 0, level1: 1}
      variants:
        mumps:
          processes: [1, 2]
        fgmres:
          processes: [2]
          settings: {Linear solver/Solver: FGMRES}
    # The physiological scene (2D) at peak systole of its first cycle, t = 0.13 s (the
    # waveform's g = 1): each level runs from rest to there once with the direct solver
    # (65 steps of 2 ms), and every run starts from that checkpoint for three steps.
    physiological:
      base: dissection_physiological
      start: 0.13              # s: peak systole
      set:
        time.end: 0.136        # s: three steps of 2 ms past the start
        output.times: []       # s: the case's 3-4 s lie past this end
      resolutions: {level0: 0, level1: 1, level2: 2, level3: 3}   # 704 to 45,056 cells
      variants:
        fgmres:
          processes: [1, 2, 4, 8]
          settings: {Linear solver/Solver: FGMRES}
        # the default FGMRES is the least-squares commutator with the Q1 coarse space;
        # SIMPLE, the earlier default, for comparison: more iterations, growing more
        fgmres_simple:
          processes: [1, 2]
          settings: {Linear solver/Solver: FGMRES, Linear solver/Pressure Schur complement: SIMPLE,
                     Linear solver/Pressure coarse space: none}
        # inner solves: GMRES on each AMG block to 1e-4 of its residual, which makes the
        # blocks nearly exact; the outer counts are then those of the block structure (at
        # about twice the default's time per step on level 2)
        fgmres_inner:
          processes: [1, 8]
          settings: {Linear solver/Solver: FGMRES, Linear solver/Inner tolerance: 1e-4,
                     Linear solver/Inner iterations: 100}
    # The physiological scene in 3D (the tube) at peak systole: level 0 (680 hexahedra) runs
    # from rest to there with the direct solver, and p4est refines its mesh for level 1
    # (5,440), which starts from that state interpolated (MUMPS would need about 20 GB to
    # factorise level 1; level 2, about 2.3e6 DoFs, does not fit 24 GB).
    physiological_3d:
      base: dissection_physiological_3d
      start: 0.13              # s: peak systole
      refined_by: solver
      set:
        time.end: 0.134        # s: two steps of 2 ms past the start
        output.times: []       # s: the case's 0.13-1 s lie past this end
      resolutions: {level0: 0, level1: 1}
      variants:
        fgmres:
          processes: [2]
          settings: {Linear solver/Solver: FGMRES}
        fgmres_inner:
          processes: [2]
          settings: {Linear solver/Solver: FGMRES, Linear solver/Inner tolerance: 1e-4,
                     Linear solver/Inner iterations: 100}
