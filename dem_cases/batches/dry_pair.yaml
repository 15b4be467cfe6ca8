# Issue 15, item 2: a loose and a dense dry column of the same grains at the same a = 2, three
# insertions each.  The default column with rolling friction 0.05 (the rolling friction of the dry
# aspect sweep; with it the loose preparation reaches about 0.56, docs/dry-packing.md) in a
# periodic slab 4 grains thick.  Criteria, written before these runs: docs/dry-packing.md.
name: dry-pair
base: ../scenes/default.yaml
overrides:
  domain: {thickness: 0.008}
  grains: {rolling_friction: 0.05}
  packing: {state: loose}
  run: {output_interval: 0.02}
  fidelity: {release_stages: 6}     # the damped release (the base scene pins 0)
cases:
  loose_s1: {packing: {state: loose}}
  dense_s1: {packing: {state: dense}}
  loose_s2: {packing: {state: loose}, seed: 32452843}
  dense_s2: {packing: {state: dense}, seed: 32452843}
  loose_s3: {packing: {state: loose}, seed: 49979687}
  dense_s3: {packing: {state: dense}, seed: 49979687}
