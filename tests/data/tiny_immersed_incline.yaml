# A tiny immersed incline for the tests: about 330 grains of 1 mm, 10 d deep, 10 d long, 3 d wide,
# at 28 degrees under a viscous liquid (eta 0.05 Pa s), drag on each grain's slip.  Measured
# (docs/immersed-closures.md): see the table of runs there.
name: tiny-immersed-incline
geometry: incline
incline: {angle_deg: 28, depth: 0.01, length: 0.01, width: 0.003}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.001, size_spread: 0.1, density: 2500, young_modulus: 5.0e6,
         poisson_ratio: 0.3, restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
fluid: {name: viscous-liquid, density: 1010, viscosity: 0.05}
run: {end_time: 0.8, sample_time: 0.2, output_interval: 0.02}
fidelity: {timestep_factor: 0.2, drag_law: DiFelice}
