# The default scene (a = 2, periodic 5 d slab: no side walls, whose friction would be a body force
# of the slab-averaged fields) for the momentum balance of `make cg-study` (slumplab.replay).
name: cg-balance
base: ../scenes/default.yaml
sweep:
  aspect_ratio: [2]
