# Scientific settings of the workflow; every length in m, time in s. The case files in
# config/cases/ hold the parameters of each case; workflow/schemas/ says what is allowed.
default_case: dissection
default_sweep: stiffness_viscosity

# The paper's figures (target `paper`): its case at the paper's resolution, every cell
# count doubled, and the times of its Fig. 1 and Fig. 2.
paper:
  base: dissection
  set:
    mesh.refinement: 1
  figure_times: [0.7, 0.9]

sweeps:
  # Wall stiffness against blood viscosity over the first 0.1 s of the paper's case, with
  # the inflow ramped up over 0.05 s. Every combination of the values under `vary` is a
  # case of its own, in results/sweeps/<sweep>/<entry>=<value>_.../; `set` changes the
  # base case for all of them. (Failure speed becomes sweepable with the rupture model.)
  stiffness_viscosity:
    base: dissection
    set:
      time.end: 0.1
      inflow.ramp_time: 0.05
    vary:
      physics.solid.youngs_modulus: [2.0e+5, 4.0e+5, 8.0e+5]
      physics.fluid.kinematic_viscosity: [3.5e-6, 4.5e-6]

# The solver's verification benchmarks (target `benchmarks`), results in results/benchmarks/:
# Turek & Hron (2006) steady cases on a sequence of meshes and transient cases at one
# coarse level, against the published values; the manufactured-solution convergence tables.
benchmarks:
  reference: ../shared/reference/turek_hron_2006.json
  steady: [CSM1, CSM2, CFD1, CFD2, FSI1]
  levels: [0, 1, 2]
  transient: [CSM3, FSI2, FSI3]
  transient_level: 0
  manufactured_solutions: true
