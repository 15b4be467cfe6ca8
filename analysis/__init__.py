"""slumplab analysis: readers, observables and plots for granular column collapses.

Readers (``analysis.io``) know file formats; kernels (``profile``, ``packing``) work on arrays;
``collapse`` turns a run's dumps into observables for every engine alike; ``incline`` gives the
depth profiles of a steady incline run and ``fit`` the mu(I), phi(I) closures fitted to them.
"""
from .collapse import CollapseHistory, collapse_history, final_observables, time_to_fraction
from .io import Frame, dump_files, iter_frames, read_energy, read_frame
from .packing import volume_fraction_in_box
from .profile import front_position, height_profile, solid_depth, wall_height
from .fit import MuIModel, PhiIModel, bootstrap_fit, mu_of_I, phi_of_I

__all__ = ["CollapseHistory", "collapse_history", "final_observables", "time_to_fraction", "Frame",
           "dump_files", "iter_frames", "read_energy", "read_frame", "volume_fraction_in_box",
           "front_position", "height_profile", "solid_depth", "wall_height",
           "MuIModel", "PhiIModel", "bootstrap_fit", "mu_of_I", "phi_of_I"]
