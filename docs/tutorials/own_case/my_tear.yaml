# A case of one's own (tutorial "Your own case"): the paper's channel with the entry tear
# moved upstream, to x in [14, 16] mm, and a wall twice as stiff as the paper's, 0.8 MPa.
# It runs through the inflow's ramp, 0.1 s, in about half a minute on 2 cores.
# Units: m, s, kg/m^3, Pa.
geometry: channel                # the mesh family of meshing/: the 2D layered channel
mesh:
  length: 0.05
  lumen_width: 0.0255
  lower_wall_thickness: 0.003
  upper_wall_thickness: 0.003
  flap_thickness: 1.0e-4
  layer_thickness: 1.0e-4
  entry_tear: {x_start: 0.014, x_end: 0.016}   # m: the flap is open here (was 24-26 mm)
  cells: {along: 25, lower_wall: 5, lumen: 16, flap: 1, rupturable_layer: 1, outer_wall: 5}
  max_growth: 2.0                # 1: size ratio of neighbouring cells
  refinement: 0                  # each level doubles every cell count
physics:
  fluid:
    density: 1000.0              # kg/m^3
    kinematic_viscosity: 3.5e-6  # m^2/s
  solid:
    density: 1200.0              # kg/m^3
    youngs_modulus: 8.0e+5       # Pa: twice the paper's 0.4 MPa
    poisson_ratio: 0.48          # 1
  mesh_motion:
    alpha_u: 1.0e-8              # 1
inflow:
  profile: "-11072.66*y^2 + 348.79*y - 0.95"  # v1 [m/s] of y [m]: the paper's parabola
  ramp_time: 0.1                 # s: smooth start
rupture:                         # phi = x - front_start - failure_speed t <= 0: failed
  materials: [rupturable_layer, entry_tear]
  front_start: 0.025             # m
  failure_speed: 0.0045          # m/s
time:
  end: 0.1                       # s: through the ramp (the paper's run goes to 0.9 s)
  step: 1.0e-3                   # s
output:
  times: [0.05, 0.1]             # s: snapshots for ParaView
  probes:                        # m, reference coordinates
    - [0.025, 0.02855]           # in the flap, where the failure front starts
    - [0.01, 0.01575]            # on the lumen's centre line, upstream
