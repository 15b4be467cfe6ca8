# The full-scale Rondon et al. 2011 pair (issue 14, item 5): the loose and the dense column of
# their 225 um beads in their liquid, about 2.4e5 grains each, as the real-liquid ladder's rung at
# the experiment's grains (studies.submerged.ladder_scene; docs/submerged.md, section 8).  The runs
# go past the criteria's 4 and 6 s, so that a slower pile's time to 95 % of its runout is inside
# them.  Not for the development machine:
#   python -m slumplab slurm cfddem_cases/batches/rondon_full_scale.yaml --ntasks 64
# writes one Slurm job per run (runs/rondon-full-scale/slurm/), with the estimated core-hours.
name: rondon-full-scale
base: ../scenes/rondon_225um.yaml
cases:
  loose: {run.end_time: 6.0}
  dense:
    packing: {volume_fraction: 0.61, protocol: rain}
    column.height: 0.042
    run: {end_time: 20.0, output_interval: 0.05, stop_at_rest: false}
    fidelity: {cell_size: 3.0, smoothing_length: 2.5, bed_stabilisation: 0.0, drag_slip: debiased, debias_passes: 3,
               preparation_friction_start: 0.198, allow_large: true}
