# Rondon, Pouliquen & Aussillous 2011, dense column at full scale (issue 13): 225 um glass beads
# (rho_s 2500 kg/m3) in their water-Ucon mixture (rho_f 1010 kg/m3, eta 12.1 mPa s), L0 = 6 cm,
# H0 = 4.2 cm, phi0 = 0.60, in a tank of liquid 3 cm deeper than the pile.  Run by the
# mixture-Darcy engine (slumplab/engines/submerged_continuum.py; docs/submerged-continuum.md)
# with the immersed closure from grains (slumplab.plan.DEFAULT_IMMERSED_CLOSURE) and the Stokes
# limit of Di Felice's drag as the permeability.
name: rondon-dense-continuum
engine: continuum
column: {length: 0.06, height: 0.042}
domain: {length: 0.27, height: 0.072, thickness: 0.01, sidewalls: periodic}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.000225, size_spread: 0.1, density: 2500.0}
packing: {volume_fraction: 0.60}
fluid: {density: 1010.0, viscosity: 0.0121, name: rondon-liquid}
run: {end_time: 10.0, output_interval: 0.1, stop_at_rest: false}
fidelity: {cells_across_length: 20, drag_law: DiFelice}
