# The paper's dissection case with an entry tear through the flap: as
# dissection.yaml (Schussnig, Pacheco, Fries, PAMM 2019, doi 10.1002/pamm.201900100),
# except where the flap opens.
# Units: m.
#
# How the paper's inconsistent numbers are read (stated once, here and in the manual, "The paper's case"):
# - Channel length 0.05 m, outlet (do-nothing) at X = 0.05 m. The text also puts the
#   outlet at X = 0.025 m, which is where the failure zone starts; we take 5 cm.
# - The lumen is where the paper's inflow parabola is positive: its roots are
#   Y = 0.0030 m and Y = 0.0285 m, so the lumen is 0.0255 m wide (the text says 2.5 cm).
# - Each wall is 3 mm thick, so the whole strip is Y in [0, 0.0315] m. The upper wall is
#   the 0.1 mm flap next to the lumen, the 0.1 mm rupturable layer, and 2.8 mm outer wall.
# - Entry tear: the flap is rupturable for X in [0.024, 0.026] m, so that blood can enter
#   the failing layer through it (physiologically, through an entry tear).
# - The inflow rises smoothly over its first 0.1 s (inflow.ramp_time), long before the
#   paper's output times 0.7 s and 0.9 s. The paper starts it impulsively. That start sends
#   an 18 kPa pressure spike through the first step, and the flap, 0.1 mm thick, then swings
#   by several times its thickness per step. On the default mesh Newton then fails at
#   t = 11 ms even after six step cuts. inflow.ramp_time: 0 restores the impulsive start.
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
rupture:                         # phi = x - front_start - failure_speed*t <= 0: failed
  materials: [rupturable_layer, entry_tear]
  front_start: 0.025             # m
  failure_speed: 0.0045          # m/s
time:
  end: 0.9                       # s
  step: 1.0e-3                   # s
  scheme: shifted Crank-Nicolson
  step_cut_factor: 0.5           # 1: a failing step is retried with half the step
  minimum_step: 1.0e-5           # s
output:
  times: [0.7, 0.9]              # s: snapshots, the paper's Fig. 1 and Fig. 2
  probes:                        # m, reference coordinates
    - [0.025, 0.02855]           # in the flap, where the failure front starts
    - [0.01, 0.01575]            # on the lumen's centre line, upstream
