# A type B aortic dissection under physiological loading, beside the paper's case
# (dissection.yaml): a dissection that has happened (the false lumen open from the
# start, fed through an entry tear), a cardiac cycle of 1 s at the inlet, three-element
# Windkessel outlets that set the pressure level (about 80/120 mmHg), the tissue around
# the aorta as a spring-dashpot support of its outer surfaces, and the backflow term.
# Units: SI (m, s, Pa, kg/m^3); the channel is 2D, so flow rates are per unit depth
# [m^2/s] and the Windkessel's R [Pa s/m^2] and C [m^2/Pa] are too.
#
# Where the numbers come from:
# - Dimensions: a descending aorta's true lumen of 16 mm, a false lumen of 8 mm, a flap of
#   1.5 mm, walls of 2 mm (lower) and 1.5 mm (outer wall of the false lumen); an entry
#   tear of 10 mm, 15 mm downstream of the inlet; 8 cm of vessel.
# - Inflow: the centre-line velocity 0.9 m/s at peak systole times a descending-aorta
#   waveform g(t) of one cycle (systole 0-0.35 s, a short reversal at 0.35-0.45 s, a quiet
#   diastole), its mean 0.18: a mean flow of 1.74e-3 m^2/s.
# - Windkessel: the mean pressure 12.9 kPa (97 mmHg) over the mean flow is a total
#   resistance of 7.4e6 Pa s/m^2; the two outlets drain in parallel, the true lumen's
#   taking 2/3 of the flow (1.1e7 Pa s/m^2 in all) and the false lumen's 1/3 (2.2e7),
#   6 % of each proximal. The compliance, 2.7e-7 m^2/Pa in all (0.6 x stroke area /
#   pulse pressure would be 2e-7 for 40 mmHg; the first runs gave 55 mmHg with that), is
#   shared in the same ratio; the time constant R_d C is then 1.9 s at both, as in the
#   human aorta (1-2 s). P_c starts at 80 mmHg (10.7 kPa), the end-diastolic pressure,
#   and every outlet pressure rises to it over the first 0.1 s so that the walls are not
#   loaded at once. The false lumen's share of the flow is then that of the outlets'
#   resistances: the pressures of both lumens differ by less than 1 % of their own.
# - Wall: E = 0.8 MPa (aortic wall and chronic flap, 0.5-1.5 MPa), nearly incompressible.
#   A 2D channel lacks the hoop stiffness of the tube it is a section of: the spring
#   kappa = E / r^2 = 5.6e9 Pa/m^2 per volume of wall (hoop_radius r = 12 mm) gives it
#   back, so that a wall of thickness h holds the pressure p with u = p r^2 / (E h),
#   about 1 mm at 93 mmHg (8 % of r, the aorta's pulsatile strain is 5-10 %), and the
#   flap, cut loose at the entry tear, is held as the tube's flap is in 3D instead of
#   swinging as a 5.5 cm cantilever (which takes 4 mm of deflection per Pa).
#   foundation_damping eta = 1e6 Pa s/m^2 damps the wall (damping ratio
#   eta / (2 sqrt(kappa rho)) = 0.2). The tissue around the aorta is the support
#   k_s = 1e6 Pa/m, c_s = 1e4 Pa s/m of the outer surfaces (Moireau et al. 2012).
# - SUPG: the jet through the entry tear is under-resolved on this mesh (cell Reynolds
#   numbers |v| h / nu of order 10^3). Without it, a softer wall (E = 0.4 MPa) with a 5 mm
#   tear grew v_max from 1.8 to 13 m/s in the systolic deceleration and inverted the mesh
#   at the flap's free end (t = 0.28 s); with it the same case runs through the second
#   systole with v_max <= 1.37 m/s and no step cut.
geometry: channel
mesh:
  length: 0.08
  lumen_width: 0.016              # the true lumen
  lower_wall_thickness: 0.002
  upper_wall_thickness: 0.011     # flap + false lumen + outer wall
  flap_thickness: 0.0015
  layer_thickness: 0.008          # the false lumen
  entry_tear: {x_start: 0.015, x_end: 0.025}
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
    convection_stabilization: SUPG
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
    period: 1.0                   # s (60 per minute)
    table_period: 1.0             # s: the table's cycle, stretched to the period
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
  resistance_scale: 1.0           # 1: on both outlets' R_p and R_d (the peripheral resistance)
  windkessel:                     # the true lumen's
    proximal_resistance: 6.4e+5   # Pa s/m^2
    compliance: 1.8e-7            # m^2/Pa
    distal_resistance: 1.05e+7    # Pa s/m^2
    reference_pressure: 0.0       # Pa
    initial_pressure: 1.07e+4     # Pa (80 mmHg)
false_lumen:
  open: true
  windkessel:                     # the false lumen's own outlet
    proximal_resistance: 1.28e+6  # Pa s/m^2
    compliance: 9.0e-8            # m^2/Pa
    distal_resistance: 2.1e+7     # Pa s/m^2
    reference_pressure: 0.0       # Pa
    initial_pressure: 1.07e+4     # Pa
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
