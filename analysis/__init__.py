"""slumplab analysis: readers, observables, closures and plots for granular column collapses.

Readers (:mod:`analysis.io`, :mod:`analysis.contacts`, :mod:`analysis.foam`) know file formats and
return arrays and plain dicts; kernels (:mod:`analysis.profile`, :mod:`analysis.packing`,
:mod:`analysis.cg`) work on arrays; :mod:`analysis.collapse` turns a run's dumps into observables
for every engine alike, with the front measures of :mod:`analysis.fronts`;
:mod:`analysis.incline` gives the depth profiles of a steady incline run, :mod:`analysis.fit` and
:mod:`analysis.viscous` fit the laws of :mod:`analysis.closures` (which also reads and writes the
closure file); plots take ``ax=None`` (or ``axes=None``) and return what they drew on, and
``save_*`` functions write a run's figures.  It imports :mod:`slumpcore`, never :mod:`slumplab`.

The names below are the main entry points; the submodules hold the rest.  The command line is
``python -m analysis {cg,fit,maps,viscous,submerged,submerged-maps}``.
"""
from .closures import (I_of_mu, bagnold_flux, bagnold_profile, mu_of_I, mu_of_J, phi_of_I,
                       phi_of_J, read_closure, tan_psi_law, write_closure)
from .collapse import CollapseHistory, collapse_history, final_observables
from .fit import MuIModel, PhiIModel, bootstrap_fit
from .fronts import final_front, fraction_of_final, stopping_time, time_to_fraction
from .io import (Frame, dump_files, iter_frames, read_energy, read_frame, read_scene,
                 scene_diameter, scene_fluid)
from .packing import measure_prepared_column, volume_fraction_in_box
from .plots import save_collapse_figures
from .profile import front_position, height_profile, solid_depth, wall_height

__all__ = [
    # readers
    "Frame", "dump_files", "iter_frames", "read_energy", "read_frame", "read_scene",
    "scene_diameter", "scene_fluid",
    # collapse observables and fronts
    "CollapseHistory", "collapse_history", "final_observables", "final_front",
    "fraction_of_final", "stopping_time", "time_to_fraction",
    "front_position", "height_profile", "solid_depth", "wall_height",
    # packing
    "measure_prepared_column", "volume_fraction_in_box",
    # closures: laws, fits, file
    "mu_of_I", "I_of_mu", "phi_of_I", "mu_of_J", "phi_of_J", "tan_psi_law", "bagnold_profile",
    "bagnold_flux", "read_closure", "write_closure", "MuIModel", "PhiIModel", "bootstrap_fit",
    # figures of a run folder
    "save_collapse_figures",
]
