# Rondon, Pouliquen & Aussillous 2011 at full scale: their 225 um glass beads in their liquid
# (rho_f 1010 kg/m^3, eta 12.1 mPa s), L0 = 6 cm, in a periodic slab 5 d thick. About 3e5 grains:
# a cluster job (python -m slumplab slurm cfddem_cases/batches/rondon_full_scale.yaml --ntasks N,
# README "More cores, more machines"), far too large for the development machine, hence
# fidelity.allow_large.  This is the loose column (H0 = 4.8 cm, sedimented, phi0 measured); the
# batch makes the dense one (H0 = 4.2 cm, rain to phi0 0.61) from it.  Times as in the scaled pair:
# the loose pile stops within about 2 s in the experiment, the dense one creeps past 5 s.
name: rondon-225um
engine: auto
column: {length: 0.06, height: 0.048}
domain: {length: 0.3, height: 0.08, thickness: 0.001125, sidewalls: periodic}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.000225, size_spread: 0.1, density: 2500.0}
packing: {state: loose, protocol: sediment}
fluid: {density: 1010.0, viscosity: 0.0121, name: rondon-liquid}
run: {end_time: 6.0, output_interval: 0.05, stop_at_rest: false}
fidelity: {cell_size: 3.0, smoothing_length: 2.5, drag_law: DiFelice, bed_stabilisation_reaction: none, allow_large: true}
