# The full-scale Rondon et al. 2011 pair (issue 14, item 5): the loose and the dense column of
# their 225 um beads in their liquid, about 3e5 grains each.  Not for the development machine:
#   python -m slumplab slurm cfddem_cases/batches/rondon_full_scale.yaml --ntasks 64
# writes one Slurm job per run (runs/rondon-full-scale/slurm/), with the estimated core-hours.
name: rondon-full-scale
base: ../scenes/rondon_225um.yaml
cases:
  loose: {packing: {state: loose, protocol: sediment}, column.height: 0.048, run.end_time: 6.0}
  dense: {packing: {volume_fraction: 0.61, protocol: rain}, column.height: 0.042, run.end_time: 20.0}
