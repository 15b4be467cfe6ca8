# A quick, small version of incline_calibration.yaml (`make calibrate-small`): a layer 12 d deep in
# a 10 d x 3 d cell (about 420 flowing grains), 1.5 s sampled, at most 8 s to get steady; under a
# minute per run on one idle core.  The bulk (4 d from base and surface) is only 4 d thick and the
# noise larger: a smoke test of the calibration chain, not the calibration.
name: incline-calibration-small
base: ../scenes/incline.yaml
overrides:
  incline: {depth: 0.024, length: 0.02, width: 0.006}
  run: {end_time: 8.0, sample_time: 1.5}
sweep:
  incline.angle_deg: [22, 24, 26, 28]
