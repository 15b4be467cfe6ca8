# Rondon, Pouliquen & Aussillous 2011 at full scale, as the real-liquid ladder's rung at the
# experiment's own grains (docs/submerged.md, sections 3 and 8): their 225 um glass beads in their
# liquid (rho_f 1010 kg/m^3, eta 12.1 mPa s), L0 = 6 cm, in a periodic slab 4 d thick, the drag on
# the debiased slip, no bed stabilisation. It is studies.submerged.ladder_scene(225e-6, "loose")
# with a longer run and fidelity.allow_large (tests/unit/test_submerged.py pins that). About
# 2.4e5 grains: a cluster job (python -m slumplab slurm cfddem_cases/batches/rondon_full_scale.yaml
# --ntasks N, README "More cores, more machines"), far too large for the development machine.
# This is the loose column (H0 = 4.8 cm, sedimented at the beads' own Stokes speed); the batch
# makes the dense one (H0 = 4.2 cm, rained to phi0 0.61) from it.
name: rondon-225um
engine: auto
column: {length: 0.06, height: 0.048}
domain: {length: 0.3, height: 0.08, thickness: 0.0009, sidewalls: periodic}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.000225, size_spread: 0.1, density: 2500.0}
packing: {state: loose, protocol: sediment}
fluid: {density: 1010.0, viscosity: 0.01212, name: rondon-liquid}
run: {end_time: 6.0, output_interval: 0.02, stop_at_rest: false}
fidelity: {cell_size: 3.0, smoothing_length: 2.5, bed_stabilisation: 0.0, drag_slip: debiased, debias_passes: 3,
           settling_speed: 0.003392, allow_large: true}
