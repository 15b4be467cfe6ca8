# One small steady incline (the calibrate-small cell: 12 d deep, 10 d x 3 d, 24 deg) for the
# kernel-width scan of `make cg-study` (docs/accuracy-cost.md): small enough to run in minutes.
name: cg-incline
base: ../scenes/incline.yaml
overrides:
  incline: {depth: 0.024, length: 0.02, width: 0.006}
  run: {end_time: 8.0, sample_time: 1.5}
sweep:
  incline.angle_deg: [24]
