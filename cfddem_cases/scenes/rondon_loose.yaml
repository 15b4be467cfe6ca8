# Rondon, Pouliquen & Aussillous 2011, loose column (phi0 ~ 0.55, L0 = 6 cm, H0 = 4.8 cm), scaled for
# CFD-DEM on 2 cores (docs/submerged.md): the experiment's geometry, grain and liquid densities and
# phi0; grains 1 mm instead of 225 um (H0/d = 48 instead of 213), the liquid's viscosity raised from
# 12.1 to 113.6 mPa s so that the Stokes number stays St = sqrt(rho_s (rho_s - rho_f) g d^3) /
# (18 sqrt(2) eta) = 0.066 (and r = sqrt(rho_s/rho_f) = 1.57). Not kept: H0/d and the ratio of the
# Darcy drainage time to the fall time (2459 instead of 5185). About 11,900 grains on 1,200 base grains.
# PLANNED: not yet run (the cfddem engine is being finished).
name: rondon-loose
engine: auto                     # physics decides: cfddem with drag, pressure gradient, pore pressure
seed: 15485863
column: {length: 0.06, height: 0.048}
domain: {length: 0.30, height: 0.08, thickness: 0.004, sidewalls: periodic}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.001, size_spread: 0.1, density: 2500}
packing: {volume_fraction: 0.55}  # within fidelity.packing_tolerance (0.01); measured phi0 in summary.json
fluid: {density: 1010, viscosity: 0.1136, name: rondon-liquid-scaled}
run: {end_time: 4.0, output_interval: 0.02, stop_at_rest: false}
fidelity: {cell_size: 3.0, smoothing_length: 2.5, drag_law: DiFelice}
