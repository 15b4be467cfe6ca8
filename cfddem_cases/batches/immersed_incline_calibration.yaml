# Calibration of the immersed closures mu(J), phi(J) on steady flows down a rough incline under
# Rondon et al. 2011's liquid with their 225 um grains (issue 12; docs/immersed-closures.md, where
# the acceptance criteria were written before the runs).  `make calibrate-immersed` runs it JOBS
# at a time on one rank each and fits the closures with `python -m analysis fit`
# -> docs/data/closure_immersed_incline.yaml and runs/immersed-incline-calibration/mu_phi_of_J.png.
# The coupling is finding 12's (2026-12-22): the debiased slip with 3 passes, Boyer's hydrodynamic
# viscosity in the bed's liquid, and the scene default's Di Felice-Beetstra blend; the base scene
# keeps the grain slip and Di Felice of the 2026-12-17 runs quoted in the doc.
name: immersed-incline-calibration
base: ../scenes/immersed_incline_rondon.yaml
# The start and times are the drained rerun's (docs/immersed-closures.md): each layer deposited
# near its steady phi (incline.preparation_friction), 2.5 s of flow before the 0.5 s window.
overrides:
  fidelity: {drag_law: DiFeliceBeetstra, drag_slip: debiased, debias_passes: 3,
             suspension_viscosity: boyer}
  run: {end_time: 2.5}
cases:
  angle_deg_20: {incline.angle_deg: 20, incline.preparation_friction: 0.3}
  angle_deg_22: {incline.angle_deg: 22, incline.preparation_friction: 0.3}
  angle_deg_24: {incline.angle_deg: 24, incline.preparation_friction: 0.5}
  angle_deg_27: {incline.angle_deg: 27, incline.preparation_friction: 0.5}
