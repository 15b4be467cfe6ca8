# Aspect-ratio sweep of the dry collapse like for like with the continuum (issue 16, item 5):
# the default scene's grains (rolling friction 0, as in the incline calibration that gave the
# continuum's mu(I)), its periodic slab 5 d thick and its phi0 = 0.6 preparation; only H0 = a L0,
# the domain and the end time change (slumplab.batch.sized_for_aspect).  The a = 2 point is the
# default scene itself (runs/default), so it is not in the sweep.  Run by
# `python -m studies.continuum_vs_dem sweep` (make continuum-vs-dem), one run at a time, 1 rank.
name: dem-like-continuum
base: ../scenes/default.yaml
sweep:
  aspect_ratio: [0.5, 1, 4, 6, 8]
