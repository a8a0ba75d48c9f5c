# The paper's dissection case with an entry tear through the flap (SPEC §4): as
# dissection.yaml (Schussnig, Pacheco, Fries, PAMM 2019, doi 10.1002/pamm.201900100),
# except where the flap opens.
# Units: m.
#
# How the paper's inconsistent numbers are read (stated once, here and in the README):
# - Channel length 0.05 m, outlet (do-nothing) at X = 0.05 m. The text also puts the
#   outlet at X = 0.025 m, which is where the failure zone starts; we take 5 cm.
# - The lumen is where the paper's inflow parabola is positive: its roots are
#   Y = 0.0030 m and Y = 0.0285 m, so the lumen is 0.0255 m wide (the text says 2.5 cm).
# - Each wall is 3 mm thick, so the whole strip is Y in [0, 0.0315] m. The upper wall is
#   the 0.1 mm flap next to the lumen, the 0.1 mm rupturable layer, and 2.8 mm outer wall.
# - Entry tear: the flap is rupturable for X in [0.024, 0.026] m, so that blood can enter
#   the failing layer through it (physiologically, through an entry tear).
geometry: channel  # the mesh family of meshing/
mesh:
  length: 0.05
  lumen_width: 0.0255
  lower_wall_thickness: 0.003
  upper_wall_thickness: 0.003
  flap_thickness: 1.0e-4
  layer_thickness: 1.0e-4
  entry_tear: {x_start: 0.024, x_end: 0.026}
  cells:
    along: 60
    lower_wall: 10
    lumen: 32
    flap: 1
    rupturable_layer: 1
    outer_wall: 10
  max_growth: 1.3
  refinement: 0
