# The dilatancy transient of the immersed incline (issue 12, item 2; docs/immersed-closures.md,
# "Dilatancy"): Rondon's grains and liquid in the calibration cell at 24 deg, tilted at once from a
# loose (q = 1, phi0 0.540) and a dense (q = 0.3, phi0 0.573) deposit, with the grains dumped every
# 0.02 s from the tilt for 1.5 s (the window starts at once).  `make dilatancy-immersed` runs it
# and fits tan psi = K (phi - phi_eq(J)) with python -m analysis.dilatancy.
name: immersed-dilatancy
base: ../scenes/immersed_incline_rondon.yaml
overrides:
  incline: {angle_deg: 24}
  fidelity: {drag_law: DiFeliceBeetstra, drag_slip: debiased, debias_passes: 3,
             suspension_viscosity: boyer}
  run: {end_time: 0.005, sample_time: 1.5, output_interval: 0.02}
cases:
  loose: {incline.preparation_friction: 1.0}
  dense: {incline.preparation_friction: 0.3}
