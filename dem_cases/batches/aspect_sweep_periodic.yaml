# Aspect-ratio sweep of the dry quasi-2D collapse: L0 = 20 grain diameters, a = 0.5 ... 8.
# Each run's domain and end time are sized from the published runout laws (slumplab.batch).
name: dem-aspect-sweep-periodic
base: ../scenes/default.yaml
overrides:
  domain: {thickness: 0.006}          # 3 grains thick periodic slab: 40 % fewer grains than the default
  packing: {state: loose}             # one preparation per run (frictional, rolling-resistant settling)
  run: {output_interval: 0.02}
  grains: {rolling_friction: 0.05}    # CDT rolling resistance: real beads are not perfect spheres
                                      # (Ai et al. 2011, Powder Technol. 206 269); without it spheres
                                      # roll on and runouts sit at the top of the published band
sweep:
  aspect_ratio: [0.5, 1, 1.42, 2, 3.33, 4, 6.26, 8]
