# A tiny submerged collapse for the tests of the cfddem engine (about 190 grains, a few seconds).
name: tiny-submerged
engine: cfddem
seed: 15485863
column: {length: 0.016, height: 0.014}
domain: {length: 0.048, height: 0.03, thickness: 0.006, sidewalls: periodic}
base: {friction: 0.5, rough: false}
grains: {diameter: 0.002, size_spread: 0.1, density: 2500}
packing: {state: dense}
fluid: {density: 1010, viscosity: 0.05, name: viscous-oil}
run: {end_time: 0.3, output_interval: 0.01, stop_at_rest: false}
fidelity: {cell_size: 3.0, drag_law: DiFelice, bed_stabilisation_reaction: none}
