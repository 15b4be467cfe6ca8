# Aspect-ratio sweep of the dry collapse like for like with the continuum (issue 16, item 5):
# the default scene's grains (rolling friction 0, as in the incline calibration that gave the
# continuum's mu(I)), its periodic slab 5 d thick and its phi0 = 0.6 preparation; only H0 = a L0,
# the domain and the end time change (slumplab.batch.sized_for_aspect).  The a = 2 point is the
# default scene itself (runs/default), so it is not in the sweep.  Run by
# `python -m studies.continuum_vs_dem sweep` (make continuum-vs-dem), one run at a time, 1 rank.
name: dem-like-continuum
base: ../scenes/default.yaml
sweep:
  aspect_ratio: [0.5, 1, 4, 6]
# a = 8: the 0.32 m column cannot be prepared at phi0 = 0.6 (its loosest packing is 0.611, the
# weight on soft contacts; docs/dry-packing.md), so it is prepared as loose as it goes and the
# continuum takes the phi0 it measures, as for every other point (a difference of about 0.01 in
# phi0 from the other points, stated where it is reported)
cases:
  a_8: {aspect_ratio: 8, packing: {state: loose}}
