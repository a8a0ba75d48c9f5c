# The paper's dissection case (dissection.yaml) in 3D: the layered tube of meshing/ with
# an entry tear. Units: SI (m, s, Pa, kg/m^3); flow rates are volume fluxes [m^3/s].
#
# - Tube: a lumen of radius 12.75 mm (the paper's 25.5 mm lumen as a diameter), a wall of
#   3 mm, of which the 0.1 mm flap next to the lumen and the 0.1 mm rupturable layer, 5 cm
#   long (inlet z = 0, outlet z = 0.05 m).
# - Entry tear: the flap's quarter facing +x (-45 to 45 degrees) over z in [20, 25] mm
#   has its own material and fails with the layer, so that the lumen reaches the false
#   lumen there once both have converted.
# - Inflow: Poiseuille, v_z = U (1 - r^2/R^2) with U = 1.8 m/s, the peak of the paper's
#   parabola, rising smoothly over 0.1 s as in the 2D case.
# - Rupture: the paper's front along the axis, phi = z - front_start - failure_speed t.
#   At t = 0 the layer and the tear upstream of 25 mm convert; the front then moves on at
#   4.5 mm/s.
# - Boundaries: the wall's ends fixed (v = u = 0); the outer surface traction free; the
#   outlet do-nothing (p = 0 on average) as in the paper.
# - Resolution: the coarsest the tube's grading allows (8 cells around, 4 across the
#   lumen ring, 10 along): 600 hexahedra. mesh.refinement 1 and 2 are
#   the sizes of the manual's 3D measurements. It runs to 0.2 s, past the ramp.
geometry: tube
mesh:
  length: 0.05
  lumen_radius: 0.01275
  wall_thickness: 0.003
  flap_thickness: 1.0e-4
  layer_thickness: 1.0e-4
  entry_tear: {z_start: 0.02, z_end: 0.025}
  cells:
    quarter: 2
    lumen: 3
    flap: 1
    rupturable_layer: 1
    outer_wall: 2
    along: 10                    # 5 mm along z
  max_growth: 70.0               # 1: from the thin layers' 0.1 mm to the lumen's cells in 3
  refinement: 0
physics:
  fluid:
    density: 1000.0              # kg/m^3
    kinematic_viscosity: 3.5e-6  # m^2/s
  solid:
    density: 1200.0              # kg/m^3, St. Venant-Kirchhoff
    youngs_modulus: 4.0e+5       # Pa
    poisson_ratio: 0.48          # 1
  mesh_motion:
    alpha_u: 1.0e-8              # 1
inflow:
  profile: "1.8*(1 - (x^2 + y^2)/0.01275^2)"  # v_z [m/s] as a function of x, y [m]
  ramp_time: 0.1                 # s
rupture:
  materials: [rupturable_layer, entry_tear]
  front_start: 0.025             # m, along z
  failure_speed: 0.0045          # m/s
time:
  end: 0.2                       # s
  step: 1.0e-3                   # s
  scheme: shifted Crank-Nicolson
  step_cut_factor: 0.5           # 1
  minimum_step: 1.0e-5           # s
output:
  times: [0.1, 0.2]              # s
  probes:                        # m, reference coordinates
    - [0.01280, 0.0, 0.025]      # in the flap, at the tear's downstream edge
    - [0.0, 0.0, 0.01]           # on the axis, upstream
