# Calibration of mu(I) and phi(I) on steady flows down a rough incline (issue 3, item 4): the base
# scene (20 d deep, 20 d x 4 d periodic cell, about 1,750 flowing grains, the default scene's soft
# contacts) at four angles across the dense-flow window.  `make calibrate` runs it two at a time on
# one rank each (about 3-5 minutes per run on an idle core) and then fits the closures with
# `python -m analysis fit` -> runs/incline-calibration/closure.yaml, mu_of_I.png, phi_of_I.png.
name: incline-calibration
base: ../scenes/incline.yaml
sweep:
  incline.angle_deg: [22, 24, 26, 28]
