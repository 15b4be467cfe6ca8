# A tiny collapse for the tests: about 330 grains, a = 1.5, three grains thick, rough base.
name: tiny-collapse
column: {length: 0.016, height: 0.024}
domain: {length: 0.08, height: 0.03, thickness: 0.006, sidewalls: periodic}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.002, size_spread: 0.1, density: 2500, young_modulus: 5.0e6,
         poisson_ratio: 0.3, restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
packing: {state: loose}
fluid: air
run: {end_time: 0.8, output_interval: 0.01}
fidelity: {timestep_factor: 0.2, release_stages: 0}   # one-step release: the tests of other things stay quick
