# The default scene of `make run`: a quasi-2D column of 2 mm glass beads in air, a = H0/L0 = 2,
# 20 grains across L0, about 4,300 grains in a periodic slab five grains thick, on a rough base
# (on a flat base frictional spheres roll away without resistance and the pile spreads to a monolayer).
name: dry-a2
column: {length: 0.04, height: 0.08}                 # L0, H0 [m]
domain: {length: 0.30, height: 0.10, thickness: 0.01, sidewalls: periodic}
base: {friction: 0.5, rough: true}                  # a layer of glued grains, as in the experiments
grains: {diameter: 0.002, size_spread: 0.1, density: 2500, young_modulus: 5.0e6,
         poisson_ratio: 0.3, restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
packing: {volume_fraction: 0.60}
fluid: air
run: {end_time: 1.5, output_interval: 0.01}
# release_stages 0: the loose preparation's friction released at once, as every committed result
# on this scene and its batches was measured (new scenes default to 6 damped steps, which reach
# looser columns: docs/dry-packing.md)
fidelity: {timestep_factor: 0.2, release_stages: 0}
physics: {}
