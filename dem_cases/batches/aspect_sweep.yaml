# Aspect-ratio sweep of the dry quasi-2D collapse: L0 = 20 grain diameters, a = 0.5 ... 8, in a
# walled slab six grains wide (side-wall friction 0.25, a bead-acrylic value), as in the channel experiments
# the published laws come from.  The periodic-slab version (aspect_sweep_periodic.yaml) runs out
# too far at a >= 4: see docs/validation-dry.md.  Each run's domain and end time are sized from
# the published runout laws (slumplab.batch.sized_for_aspect).  Largest first, to pack the jobs.
name: dem-aspect-sweep
base: ../scenes/default.yaml
overrides:
  domain: {thickness: 0.012, sidewalls: frictional, sidewall_friction: 0.25}
  packing: {state: loose}             # one preparation per run (frictional, rolling-resistant settling)
  run: {output_interval: 0.02}
  grains: {rolling_friction: 0.05}    # CDT rolling resistance: real beads are not perfect spheres
                                      # (Ai et al. 2011, Powder Technol. 206 269)
sweep:
  aspect_ratio: [8, 6.26, 4, 3.33, 2, 1.42, 1, 0.5]
