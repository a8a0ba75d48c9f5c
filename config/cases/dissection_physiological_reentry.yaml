# The physiological scene of dissection_physiological.yaml with a re-entry tear: blood
# enters the false lumen through the entry tear (15-25 mm) and leaves it through a
# re-entry tear of 5 mm at 60-65 mm, back into the true lumen; the false lumen ends blind
# at both ends, and the true lumen's outlet, the only one, takes the whole flow through a
# Windkessel of the total resistance and compliance of the two of dissection_physiological
# (R_p 4.3e5, R_d 7.0e6 Pa s/m^2, C 2.7e-7 m^2/Pa). In 2D the flap between the two tears
# is cut loose from the walls: the hoop spring (physics.solid.hoop_radius) holds it, as the
# rest of the tube holds it in 3D. Everything else, and every number's source, as there.
# Units: SI (m, s, Pa, kg/m^3); the channel is 2D, flows per unit depth [m^2/s].
geometry: channel
mesh:
  length: 0.08
  lumen_width: 0.016              # the true lumen
  lower_wall_thickness: 0.002
  upper_wall_thickness: 0.011     # flap + false lumen + outer wall
  flap_thickness: 0.0015
  layer_thickness: 0.008          # the false lumen
  entry_tear: {x_start: 0.015, x_end: 0.025}
  reentry_tear: {x_start: 0.06, x_end: 0.065}
  cells:                          # 2.5 mm along X
    along: 32
    lower_wall: 2
    lumen: 10
    flap: 2
    rupturable_layer: 6
    outer_wall: 2
  max_growth: 2.0
  refinement: 0
physics:
  fluid:
    density: 1060.0               # kg/m^3, blood
    kinematic_viscosity: 3.5e-6   # m^2/s (3.7 mPa s)
  solid:
    density: 1200.0               # kg/m^3
    youngs_modulus: 8.0e+5        # Pa
    poisson_ratio: 0.48           # 1
    hoop_radius: 0.012            # m: the spring E / r^2 = 5.6e9 Pa/m^2 per volume of wall
    foundation_damping: 1.0e+6    # Pa s/m^2
  mesh_motion:
    alpha_u: 1.0e-8               # 1
inflow:
  profile: "0.9*4*(y - 0.002)*(0.018 - y)/0.016^2"  # v1 [m/s] at g = 1, y [m] across the true lumen
  ramp_time: 0.05                 # s: the first cycle starts from rest
  waveform:
    period: 1.0                   # s
    harmonics: 16
    table:                        # [t s, g 1]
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
  stiffness: 1.0e+6               # Pa/m
  damping: 1.0e+4                 # Pa s/m
outlet:
  backflow_stabilization: 1.0     # 1
  pressure_ramp_time: 0.1         # s
  windkessel:                     # the only outlet: both beds of dissection_physiological
    proximal_resistance: 4.3e+5   # Pa s/m^2
    compliance: 2.7e-7            # m^2/Pa
    distal_resistance: 7.0e+6     # Pa s/m^2
    reference_pressure: 0.0       # Pa
    initial_pressure: 1.07e+4     # Pa (80 mmHg)
false_lumen:
  open: true                      # blind at both ends: it drains through the re-entry tear
time:
  end: 4.0                        # s: four cycles
  step: 2.0e-3                    # s
  scheme: shifted Crank-Nicolson
  step_cut_factor: 0.5
  minimum_step: 1.0e-5
output:
  times: [3.0, 3.13, 3.4, 4.0]    # s: the last cycle's start, peak systole, diastole, end
  probes:                         # m, reference coordinates
    - [0.05, 0.01875]             # in the flap, mid-way along its free part
    - [0.05, 0.010]               # true lumen, centre line
    - [0.05, 0.0235]              # false lumen, centre line
  probe_roles: {flap: 0, true_lumen: 1, false_lumen: 2}
  energy_balance: true            # the energy terms, and each cycle's balance in cycles.csv
