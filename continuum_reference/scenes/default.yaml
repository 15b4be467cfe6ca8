# The default scene (dem_cases/scenes/default.yaml: a = 2, L0 = 4 cm of 2 mm glass beads in air)
# run by the mu(I) continuum engine, with mu_s, mu_2, I0 from the DEM incline calibration.
name: continuum-a2
engine: continuum
column: {length: 0.04, height: 0.08}
domain: {length: 0.30, height: 0.10, thickness: 0.01, sidewalls: periodic}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.002, size_spread: 0.1, density: 2500, young_modulus: 5.0e6,
         poisson_ratio: 0.3, restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
packing: {volume_fraction: 0.60}
fluid: air
run: {end_time: 1.0, output_interval: 0.01}
fidelity: {cells_across_length: 20}
continuum: {closure: docs/data/closure_incline.yaml, regularisation: lagree}
