# The physiological scene (dissection_physiological.yaml) on the tube: a dissection that
# has happened, its false lumen open from the start and fed through an entry tear, the
# cardiac cycle at the inlet, a three-element Windkessel at the true lumen's outlet, the
# tissue around the aorta as a spring-dashpot support of the outer surface, and SUPG.
# Units: SI (m, s, Pa, kg/m^3); flow rates are volume fluxes [m^3/s], the Windkessel's
# R [Pa s/m^3] and C [m^3/Pa].
#
# Where the numbers come from:
# - Dimensions: a descending aorta's true lumen of 18 mm diameter, a flap of 1.5 mm, a
#   false lumen of 4 mm all around it and an outer wall of 2 mm; an entry tear through
#   the flap's +x quarter over z in [15, 25] mm; 5 cm of vessel. The false lumen ends
#   blind at the outlet (its end is wall), as one with an entry tear and no re-entry.
# - Inflow: Poiseuille, v_z = 1.2 m/s (1 - r^2/R^2) at g = 1 times the 2D scene's
#   waveform g(t) (mean 0.18): a mean flow of 2.75e-5 m^3/s (1.65 L/min).
# - Windkessel: the mean pressure 12.9 kPa (97 mmHg) over the mean flow is a total
#   resistance of 4.7e8 Pa s/m^3, 6 % of it proximal; C = 4e-9 m^3/Pa gives R_d C = 1.8 s,
#   as in the human aorta (1-2 s). P_c starts at 80 mmHg, and the outlet pressure rises to
#   it over the first 0.1 s.
# - Wall: E = 1.2 MPa, nearly incompressible; the support k_s = 1e6 Pa/m, c_s = 1e4 Pa s/m
#   of the outer surface (Moireau et al. 2012).
# - SUPG: the flow through the entry tear reaches cell Reynolds numbers |v| h / nu of
#   about 10^3 on this mesh; the Galerkin form grows node-to-node oscillations there.
geometry: tube
mesh:
  length: 0.05
  lumen_radius: 0.009
  wall_thickness: 0.0075         # flap + false lumen + outer wall
  flap_thickness: 0.0015
  layer_thickness: 0.004         # the false lumen
  entry_tear: {z_start: 0.015, z_end: 0.025}
  cells:
    quarter: 2
    lumen: 3
    flap: 1
    rupturable_layer: 2
    outer_wall: 2
    along: 10                    # 5 mm along z
  max_growth: 2.0
  refinement: 0
physics:
  fluid:
    density: 1060.0              # kg/m^3, blood
    kinematic_viscosity: 3.5e-6  # m^2/s
    convection_stabilization: SUPG
  solid:
    density: 1200.0              # kg/m^3
    youngs_modulus: 1.2e+6       # Pa
    poisson_ratio: 0.48          # 1
    foundation_damping: 1.0e+6   # Pa s/m^2
  mesh_motion:
    alpha_u: 1.0e-8              # 1
inflow:
  profile: "1.2*(1 - (x^2 + y^2)/0.009^2)"  # v_z [m/s] at g = 1, x, y [m]
  ramp_time: 0.05                # s: the first cycle starts from rest
  waveform:
    period: 1.0                  # s
    harmonics: 16
    table:                       # [t s, g 1]
      - [0.00, 0.00]
      - [0.05, 0.45]
      - [0.10, 0.95]
      - [0.13, 1.00]
      - [0.20, 0.70]
      - [0.28, 0.25]
      - [0.33, -0.05]
      - [0.38, -0.08]
      - [0.45, 0.02]
      - [0.60, 0.03]
      - [0.80, 0.01]
      - [0.95, 0.00]
support:
  stiffness: 1.0e+6              # Pa/m
  damping: 1.0e+4                # Pa s/m
outlet:
  backflow_stabilization: 1.0    # 1
  pressure_ramp_time: 0.1        # s
  windkessel:
    proximal_resistance: 2.8e+7  # Pa s/m^3
    compliance: 4.0e-9           # m^3/Pa
    distal_resistance: 4.4e+8    # Pa s/m^3
    reference_pressure: 0.0      # Pa
    initial_pressure: 1.07e+4    # Pa (80 mmHg)
false_lumen:
  open: true
time:
  end: 1.0                       # s: one cycle
  step: 2.0e-3                   # s
  scheme: shifted Crank-Nicolson
  step_cut_factor: 0.5
  minimum_step: 1.0e-5
output:
  times: [0.13, 0.4, 1.0]        # s: peak systole, diastole, end of the cycle
  probes:                        # m, reference coordinates
    - [0.0, 0.00975, 0.035]      # in the flap (+y side, where u_y is radial)
    - [0.0, 0.0, 0.035]          # true lumen, on the axis
    - [0.0, 0.0125, 0.035]       # false lumen, mid-way across it
  probe_roles: {flap: 0, true_lumen: 1, false_lumen: 2}
