# A 2 x 2 sweep over my_tear (tutorial "Your own case"): the tear's length (4 and 2 mm,
# from 12 or 14 mm to 16 mm) against the wall's stiffness (0.4 and 0.8 MPa), each point
# over the inflow's first 50 ms (set), half of my_tear's run, to see the sweep work.
# Given to Snakemake with --configfile, it is merged into config/config.yaml: it adds the
# sweep and makes it the one `snakemake sweep` runs. Every point is a case of its own in
# results/sweeps/my_tear_sweep/<entry>=<value>_.../.
default_sweep: my_tear_sweep
sweeps:
  my_tear_sweep:
    base: my_tear
    set:                                              # every point: the first 50 ms
      time.end: 0.05                                  # s
      output.times: [0.05]                            # s
    vary:
      mesh.entry_tear.x_start: [0.012, 0.014]         # m
      physics.solid.youngs_modulus: [4.0e+5, 8.0e+5]  # Pa
