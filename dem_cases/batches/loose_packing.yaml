# Issue 15: the loosest dry column each grain friction can hold, and what the friction's release
# costs in volume fraction.  The short column of the issue (a = 1.5: L0 3 cm, H0 4.5 cm, 2 mm
# grains +- 15 %, periodic slab 4 grains thick, rough base), prepared loose (friction 1 and
# rolling friction 0.3 while settling), then released to the scene's grain friction mu and
# rolling friction mu_r.  Only the packing is wanted: the collapse is cut at 0.05 s.
# Predictions, written before these runs: docs/dry-packing.md.
name: loose-packing
base: ../scenes/default.yaml
overrides:
  column: {length: 0.03, height: 0.045}
  domain: {length: 0.15, height: 0.06, thickness: 0.008}
  grains: {size_spread: 0.15, friction: 0.4}
  packing: {state: loose}
  run: {end_time: 0.05, output_interval: 0.01}
  fidelity: {release_stages: 6}     # the damped release (the base scene pins 0)
cases:
  mu0.3_r0: {grains.friction: 0.3}
  mu0.4_r0: {grains.friction: 0.4}
  mu0.5_r0: {grains.friction: 0.5}
  mu0.7_r0: {grains.friction: 0.7}
  mu0.4_r0.05: {grains.friction: 0.4, grains.rolling_friction: 0.05}
  mu0.5_r0.05: {grains.friction: 0.5, grains.rolling_friction: 0.05}
  mu0.5_r0.1: {grains.friction: 0.5, grains.rolling_friction: 0.1}
  # the release in one step (the protocol before issue 15) and in twice the default steps
  mu0.4_r0_stages0: {grains.friction: 0.4, fidelity.release_stages: 0}
  mu0.4_r0_stages12: {grains.friction: 0.4, fidelity.release_stages: 12}
  # taller columns of the same grains: a = 4 and 8
  mu0.5_r0.05_a4: {grains.friction: 0.5, grains.rolling_friction: 0.05, column.height: 0.12, domain.height: 0.15}
  mu0.5_r0.05_a8: {grains.friction: 0.5, grains.rolling_friction: 0.05, column.height: 0.24, domain.height: 0.28}
  # contacts 4 times stiffer (E = 20 MPa): the Hertz compaction of the taller column should shrink
  # by 4^(-2/3) (docs/dry-packing.md, prediction 7, written before these two runs)
  mu0.5_r0.05_E4: {grains.friction: 0.5, grains.rolling_friction: 0.05, fidelity.stiffness_factor: 4.0}
  mu0.5_r0.05_a4_E4: {grains.friction: 0.5, grains.rolling_friction: 0.05, column.height: 0.12, domain.height: 0.15, fidelity.stiffness_factor: 4.0}
