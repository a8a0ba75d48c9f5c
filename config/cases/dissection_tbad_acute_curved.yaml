# The acute type B dissection of dissection_tbad_acute.yaml in a curved vessel: its axis an
# arc of radius 60 mm over the 80 mm (76 degrees), the false lumen along the outer
# curvature. The radius is a choice between the distal arch's tight curvature and the
# descending aorta's gentle one, not a measurement. Each z of the straight case (the tears' ranges, the probes' sections) is
# now an arc length along the axis: the probes are the straight case's, bent (meshing's
# tbad.bend), and each probe section has its own flap normal, the arc's radial direction
# there. Everything else, and every number's source, as in dissection_tbad_acute.yaml:
# the inflow profile is that of the inlet's plane, which the bend leaves where it was, and
# the Windkessels those of the straight case (the lumens' areas are the same).
# Units: SI (m, s, Pa, kg/m^3); flow rates are volume fluxes [m^3/s], the Windkessel's
# R [Pa s/m^3] and C [m^3/Pa].
#
# Where the numbers come from:
# - Dimensions: a descending aorta of 24 mm inner diameter (radius 12 mm) with a 2 mm
#   wall, 8 cm of it; the false lumen over 150 degrees (0.33 of the lumen's area). The
#   acute flap 1 mm thick, the chronic one 2 mm (dissection_tbad_chronic.yaml): a thick
#   flap is a sign of a chronic dissection, a highly mobile one of an acute dissection
#   (Orabi et al. 2018, Int J Cardiovasc Imaging, CT of 105 patients); the thicknesses
#   themselves are choices, not measurements. The entry tear 8 mm across the flap and
#   10 mm along it at z = 15-25 mm, the exit tear 6 x 5 mm at z = 60-65 mm.
# - Flap: E = 0.4 MPa, a third of the wall's: the acute flap as the softer layer (a choice
#   in the range the FSI literature varies it over, not a tissue value). A clamped strip of
#   it, 23 mm wide and 1 mm thick, bends by about 3.5 mm under 200 Pa (1.5 mmHg).
# - Inflow: v_z = 2.989 (1 - r^2/R^2) (x_t - x)/(x_t + R) over the true lumen (x < x_t =
#   2.606 mm, the flap's face; zero on the wall and on the flap) times the 2D scene's
#   waveform g(t) (mean 0.1811): a mean flow of 3.0e-5 m^3/s (1.8 L/min), 1.33 m/s at the
#   true lumen's centre at peak systole. The false lumen's end at the inlet is wall.
# - Windkessels: sized by `python -m postprocess windkessel --case
#   config/cases/dissection_tbad_acute.yaml --mean-pressure 97 --pulse-pressure 40 --mmhg
#   --mean-flow 3.0e-5 --split outlet=0.671,layer_outlet_end=0.329`, the split that of the
#   lumens' areas (2.88e-4 and 1.41e-4 m^2), so the false lumen's share of the flow is set
#   by that split as much as by the tears: total R = 4.31e8 Pa s/m^3 (97 mmHg over the mean
#   flow), 6 % proximal, C = 8.12e-9 m^3/Pa in all for 40 mmHg of pulse pressure (the RCR
#   alone; the walls' compliance lowers it), R_d C = 3.3 s at both. P_c starts at
#   82 mmHg, the periodic solution's, and the outlet pressures rise to it over 0.1 s.
# - Wall: E = 1.2 MPa, nearly incompressible (nu = 0.48), damping and the support
#   k_s = 1e6 Pa/m, c_s = 1e4 Pa s/m of the outer surface as in the 3D scene.
# - Mesh: 756 hexahedra (43,950 DoFs), 2 across the flap and 6 along its width; the first
#   systole (to 0.14 s) took 5.6 s per step on 2 cores (MUMPS), about 45 min per cycle.
geometry: tbad
mesh:
  length: 0.08
  lumen_radius: 0.012
  outer_wall_thickness: 0.002
  flap_thickness: 0.001
  false_lumen_angle: 150.0
  flap_sag: 0.0
  entry_tear: {z_start: 0.015, z_end: 0.025, center: 0.0, width: 0.008}
  reentry_tear: {z_start: 0.06, z_end: 0.065, center: 0.0, width: 0.006}
  cells: {flap: 2, flap_width: 6, true_lumen: 2, false_lumen: 2, outer_wall: 1, along: 8}
  refinement: 0
  bend_radius: 0.06             # m: the axis an arc over 76 degrees, the false lumen outside
physics:
  fluid:
    density: 1060.0              # kg/m^3, blood
    kinematic_viscosity: 3.5e-6  # m^2/s
    convection_stabilization: SUPG
  solid:
    density: 1200.0              # kg/m^3
    youngs_modulus: 1.2e+6       # Pa, the outer wall
    youngs_modulus_by_material:  # Pa
      flap: 4.0e+5
    poisson_ratio: 0.48          # 1
    foundation_damping: 1.0e+6   # Pa s/m^2
  mesh_motion:
    alpha_u: 1.0e-8              # 1
inflow:
  profile: "2.989*(1 - (x^2 + y^2)/0.012^2)*(0.002606 - x)/(0.002606 + 0.012)"  # v_z [m/s] at g = 1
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
  windkessel:                    # the true lumen's
    proximal_resistance: 3.855e+7  # Pa s/m^3
    compliance: 5.448e-9           # m^3/Pa
    distal_resistance: 6.039e+8    # Pa s/m^3
    reference_pressure: 0.0        # Pa
    initial_pressure: 1.094e+4     # Pa (82.1 mmHg)
false_lumen:
  open: true
  windkessel:                    # the false lumen's own outlet
    proximal_resistance: 7.862e+7  # Pa s/m^3
    compliance: 2.671e-9           # m^3/Pa
    distal_resistance: 1.232e+9    # Pa s/m^3
    reference_pressure: 0.0        # Pa
    initial_pressure: 1.094e+4     # Pa
rupture:
  # the tear under physiological loads: a flap cell beside fluid fails (turns fluid, the
  # tear grows) once its largest principal Cauchy stress reaches the media's radial
  # strength, 140 +- 16 kPa (Sommer et al. 2008, J Biomech Eng 130:021007). The largest
  # principal stress bounds the radial (delaminating) one, so an index below 1 means no
  # growth; each cycle's largest index is in the cycle table
  criteria:
    - materials: [flap]
      measure: max_principal_stress
      strength: 1.4e+5           # Pa
  failure_measure: cell_mean
  damage_time: 0.0               # s: a cell fails in the step its index reaches 1
newton:
  # a factorisation takes ~7 s here, an iteration with the old Jacobian ~0.15 s: over the
  # first peak systole (0.10-0.16 s) 0.6 ran 3.66 s per step against 4.29 s with the
  # default 0.3 (0.29 and 0.42 Jacobians per step), with the same states to 3e-9; 0.9 let
  # the iterations stall and cut the step
  reuse_contraction: 0.6         # 1
time:
  end: 2.0                       # s: two cycles
  step: 2.0e-3                   # s
  scheme: shifted Crank-Nicolson
  step_cut_factor: 0.5
  minimum_step: 1.0e-5
output:
  times: [1.13, 1.4, 2.0]        # s: the second cycle's peak systole, diastole, end
  probes:                        # m, reference coordinates: the straight case's, bent
    - [-0.013826042, 0.0, 0.043015496] # 0: the flap's middle at z = 45 mm, between the tears (its mid-line)
    - [-0.018818355, 0.0, 0.038364674] # 1: true lumen, its cross-section's centroid
    - [-0.010910994, 0.0, 0.045731144] # 2: false lumen, its centroid
    - [-0.013467515, 0.0, 0.043349499] # 3: z = 45 mm: the flap's false-lumen face
    - [-0.024886251, 0.0, 0.032711844] # 4: the wall across the true lumen
    - [-0.0073110846, 0.0, 0.049084807] # 5: the wall across the false lumen
    - [0.002714765, 0.0, 0.01055033] # 6: z = 10 mm, upstream of the entry tear: the flap's face
    - [-0.012674986, 0.0, 0.0079613554] # 7
    - [0.011012174, 0.0, 0.011946181] # 8
    - [-0.0044969005, 0.0, 0.009337132] # 9: true lumen
    - [0.0061603494, 0.0, 0.011129972] # 10: false lumen (its blind end toward the inlet)
    - [-0.036955496, 0.0, 0.059273958] # 11: z = 72 mm, downstream of the exit tear: the flap's face
    - [-0.042610451, 0.0, 0.044728556] # 12
    - [-0.033906618, 0.0, 0.067116135] # 13
    - [-0.039605419, 0.0, 0.052457956] # 14: true lumen
    - [-0.035689418, 0.0, 0.062530502] # 15: false lumen
  probe_roles: {flap: 0, true_lumen: 1, false_lumen: 2}
  flap_normal: [0.731688869, 0.0, 0.681638760]  # 1, the flap's normal at z = 45 mm (probe 0), into the false lumen
  probe_sections:                # the flap movement index and TL - FL difference at each
    # each with the flap's normal there [1], the arc's radial direction (cos psi, 0, sin psi)
    # at psi = z / bend_radius
    - {flap: 6, true_lumen_wall: 7, false_lumen_wall: 8, true_lumen: 9, false_lumen: 10,
       normal: [0.986143232, 0.0, 0.165896133]}
    - {flap: 3, true_lumen_wall: 4, false_lumen_wall: 5, true_lumen: 1, false_lumen: 2,
       normal: [0.731688869, 0.0, 0.681638760]}
    - {flap: 11, true_lumen_wall: 12, false_lumen_wall: 13, true_lumen: 14, false_lumen: 15,
       normal: [0.362357754, 0.0, 0.932039086]}
