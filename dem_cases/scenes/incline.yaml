# Steady dense flow down a rough incline, the base scene of `make calibrate` (mu(I), phi(I)):
# 2 mm glass-like beads (the default scene's soft contacts), a layer 20 d deep in a periodic cell
# 20 d long and 4 d wide (about 1,750 flowing grains on about 70 frozen base grains).  The batch
# dem_cases/batches/incline_calibration.yaml sweeps incline.angle_deg.
name: incline
geometry: incline
incline: {angle_deg: 24, depth: 0.04, length: 0.04, width: 0.008}   # [deg], [m]
base: {friction: 0.5, rough: true}               # a random layer of frozen grains (always)
grains: {diameter: 0.002, size_spread: 0.1, density: 2500, young_modulus: 5.0e6,
         poisson_ratio: 0.3, restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
fluid: air
run: {end_time: 12.0,          # longest flow after the tilt before sampling anyway [s]
      sample_time: 2.0,        # steady window dumped [s]
      output_interval: 0.02,   # one frame every ... [s]
      steady_tolerance: 0.02}  # steady: chunk-mean velocity within 2 % of each of the 3 before
fidelity: {timestep_factor: 0.2}
