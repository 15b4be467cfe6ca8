# Accuracy against cost for the DEM fidelity knobs, around the default scene (a = 2) in a
# 4-grain periodic slab.  Each knob is varied alone; its finest value is its reference.
name: dem-accuracy
base: ../scenes/default.yaml
overrides:
  domain: {thickness: 0.008}          # at least 3 grains thick at the coarsest grains (15 across L0)
  packing: {state: loose}
  run: {output_interval: 0.02}
sweep:
  fidelity.timestep_factor: [0.3, 0.2, 0.1]
  fidelity.stiffness_factor: [0.1, 0.3, 1.0, 4.0]
  fidelity.grains_across_length: [15, 20, 28]
  seed: [15485863, 32452843, 49979687, 67867967, 86028121]   # realisation scatter (not a knob)
reference_values:
  fidelity.timestep_factor: 0.1
  fidelity.stiffness_factor: 4.0
  fidelity.grains_across_length: 28
