# A tiny incline for the tests: about 330 grains, 10 d deep, 10 d long, 3 d wide, at 25 degrees.
name: tiny-incline
geometry: incline
incline: {angle_deg: 25, depth: 0.02, length: 0.02, width: 0.006}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.002, size_spread: 0.1, density: 2500, young_modulus: 5.0e6,
         poisson_ratio: 0.3, restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
fluid: air
run: {end_time: 0.6, sample_time: 0.1, output_interval: 0.02}
fidelity: {timestep_factor: 0.2}
