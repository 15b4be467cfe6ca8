# Issue 15: is the dry runout converged in resolution?  The default column (a = 2, L0 = 4 cm) in
# a periodic slab, loose, at 20, 28 and 40 grains across L0 with the slab a fixed 4 grains thick,
# then at 20 across with slabs 6 and 10 grains thick.  Three insertions of the 20-across column
# give the realisation scatter the differences are judged against.  Criteria and the
# extrapolation: docs/dem-resolution.md (written before these runs).
name: dem-resolution
base: ../scenes/default.yaml
overrides:
  packing: {state: loose}
  run: {output_interval: 0.02}
cases:
  # at d = 1 mm the planner counts the air's drag and pore pressure (pore-pressure ratio above its
  # threshold) and routes the column to CFD-DEM; this is a study of the dry DEM's resolution, so
  # the engine is named and the plan records the air's effects as dropped
  n40_w4: {fidelity.grains_across_length: 40, domain.thickness: 0.004, engine: dem}
  n28_w4: {fidelity.grains_across_length: 28, domain.thickness: 0.0057142857}
  n20_w4: {fidelity.grains_across_length: 20, domain.thickness: 0.008}
  n20_w4_seed2: {fidelity.grains_across_length: 20, domain.thickness: 0.008, seed: 32452843}
  n20_w4_seed3: {fidelity.grains_across_length: 20, domain.thickness: 0.008, seed: 49979687}
  n20_w6: {fidelity.grains_across_length: 20, domain.thickness: 0.012}
  n20_w10: {fidelity.grains_across_length: 20, domain.thickness: 0.020}
