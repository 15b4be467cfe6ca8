# Rondon, Pouliquen & Aussillous 2011, dense column (phi0 ~ 0.60, L0 = 6 cm, H0 = 4.2 cm), scaled for
# CFD-DEM on 2 cores exactly as rondon_loose.yaml (same grains, same liquid, same tank; see
# docs/submerged.md): d = 1 mm (H0/d = 42 instead of 187), eta = 113.6 mPa s keeps St = 0.066 and
# r = 1.57. Not kept: H0/d and the drainage-to-fall time ratio (3898 instead of 8218): the creep is
# expected about sqrt(4.44) = 2.1 times shorter than in the experiment. About 11,400 grains on 1,200
# base grains. stop_at_rest is off: a creeping pile falls below the kinetic-energy rest threshold.
# PLANNED: not yet run (the cfddem engine is being finished).
name: rondon-dense
engine: auto
seed: 15485863
column: {length: 0.06, height: 0.042}
domain: {length: 0.30, height: 0.08, thickness: 0.004, sidewalls: periodic}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.001, size_spread: 0.1, density: 2500}
packing: {volume_fraction: 0.60}
fluid: {density: 1010, viscosity: 0.1136, name: rondon-liquid-scaled}
run: {end_time: 20.0, output_interval: 0.1, stop_at_rest: false}
fidelity: {cell_size: 3.0, smoothing_length: 2.5, drag_law: DiFelice}
