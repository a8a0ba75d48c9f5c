# The paper's case with its entry tear (dissection_entry_tear.yaml; Schussnig, Pacheco,
# Fries, PAMM 2019, doi 10.1002/pamm.201900100), except how the wall fails: not behind
# a prescribed front but where the computed stress makes it. The tear through the flap
# (X in [0.024, 0.026] m) is open from t = 0 (the prescribed indicator phi = x - 0.026 m
# converts it then); from there the rupturable layer fails cell by cell:
# - a cell may fail only if it shares a face with fluid (the tear, converted cells), so
#   the tear grows from where it is and never jumps;
# - its measure is the largest principal Cauchy stress, the cell mean of its Gauss points;
# - its damage d grows by dt (sigma_1 / strength - 1) / damage_time while sigma_1 exceeds
#   the strength, never heals, and the cell fails at d = 1 (rate-limited failure: a cell at
#   twice the strength fails after damage_time).
# The strength of 1 kPa is of the order of the stresses in this scene's layer (the front's
# largest sigma_1 is 4.4 kPa as the flap swings after the inflow's ramp, 0.15-0.25 s, and
# below 0.5 kPa afterwards), not a measured tissue strength: the paper's loads (pressures of
# 10-1000 Pa) are far below physiological ones. What it shows is how the tear grows when
# the solution decides: in a burst while the flap swings, down to the wall's end, instead
# of the paper's steady 4.5 mm/s. Units: m, s, Pa.
geometry: channel  # the mesh family of meshing/
mesh:
  length: 0.05
  lumen_width: 0.0255
  lower_wall_thickness: 0.003
  upper_wall_thickness: 0.003
  flap_thickness: 1.0e-4
  layer_thickness: 1.0e-4
  entry_tear: {x_start: 0.024, x_end: 0.026}
  cells:                         # the default resolution: 700 cells, 13,728 DoFs
    along: 25                    # 2 mm cells along X
    lower_wall: 5
    lumen: 16
    flap: 1
    rupturable_layer: 1
    outer_wall: 5
  max_growth: 2.0                # 1: size ratio of neighbouring cells, from 0.1 mm at the layers
  refinement: 0                  # each level doubles every cell count (the paper target: 1)
physics:
  fluid:
    density: 1000.0              # kg/m^3 (1 g/cm^3)
    kinematic_viscosity: 3.5e-6  # m^2/s
  solid:
    density: 1200.0              # kg/m^3 (1.2 g/cm^3), St. Venant-Kirchhoff
    youngs_modulus: 4.0e+5       # Pa (YAML wants the exponent sign)
    poisson_ratio: 0.48          # 1
  mesh_motion:
    alpha_u: 1.0e-8              # 1, harmonic extension with J^-1 stiffening
inflow:
  profile: "-11072.66*y^2 + 348.79*y - 0.95"  # v1 [m/s] as a function of y [m]
  ramp_time: 0.1                 # s: smooth start (1 - cos(pi t / 0.1 s)) / 2; 0: impulsive
rupture:
  materials: [entry_tear]        # open from t = 0: phi = x - 0.026 m <= 0 in the whole tear
  front_start: 0.026             # m
  failure_speed: 0.0             # m/s
  criteria:
    - materials: [rupturable_layer]
      measure: max_principal_stress
      strength: 1.0e+3           # Pa, of sigma_1
  failure_measure: cell_mean
  nonlocal_length: 0.0           # m
  damage_time: 0.02              # s
  max_conversions_per_step: 4
time:
  end: 0.9                       # s
  step: 1.0e-3                   # s
  scheme: shifted Crank-Nicolson
  step_cut_factor: 0.5           # 1: a failing step is retried with half the step
  minimum_step: 1.0e-5           # s
output:
  times: [0.15, 0.2, 0.7, 0.9]    # s: as the tear grows, and the paper's Fig. 1 and Fig. 2
  probes:                        # m, reference coordinates
    - [0.025, 0.02855]           # in the flap, where the failure front starts
    - [0.01, 0.01575]            # on the lumen's centre line, upstream
