# A small submerged collapse (loose column, about 1300-1400 grains, 2 mm beads in a 50 mPa s liquid);
# docs/validation-cfddem.md, "The submerged collapse". About 5 min on 2 ranks.
name: submerged-loose
engine: cfddem
seed: 15485863
column: {length: 0.04, height: 0.04}
domain: {length: 0.12, height: 0.06, thickness: 0.006, sidewalls: periodic}
base: {friction: 0.5, rough: false}
grains: {diameter: 0.002, size_spread: 0.1, density: 2500}
packing: {state: loose}
fluid: {density: 1010, viscosity: 0.05, name: viscous-oil}
run: {end_time: 0.6, output_interval: 0.02, stop_at_rest: false}
fidelity: {cell_size: 3.0, drag_law: DiFelice, bed_stabilisation_reaction: none}
