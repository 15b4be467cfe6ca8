# Coarse-grained fields of the collapsing pile (issue 3, item 5): three aspect ratios of the dry batch
# (aspect_sweep.yaml: the same walled slab, rolling resistance and loose preparation), re-run so that
# their dumps carry the per-grain virial (the damping forces of the contact stress).  `make cg-study`
# runs them (resumable) and coarse-grains each with `make cg`.
name: dem-cg-collapse
base: ../scenes/default.yaml
overrides:
  domain: {thickness: 0.012, sidewalls: frictional, sidewall_friction: 0.25}
  packing: {state: loose}
  run: {output_interval: 0.02}
  grains: {rolling_friction: 0.05}
sweep:
  aspect_ratio: [4, 2, 0.5]
