"""slumpcore: the layer under :mod:`slumplab` and :mod:`analysis`.

It holds what both need and neither owns, each defined once:

* :mod:`slumpcore.constants`: gravity and the named fluids;
* :mod:`slumpcore.formulas`: the physics formulas shared by the planner, the engines, the
  analysis and the studies (drag on a sphere, bed permeability, the time scales of a collapse);
* :mod:`slumpcore.files`: atomic file writes (a file is either absent or complete).

It imports nothing else of the project: ``slumplab`` and ``analysis`` import it, never the
other way round (``tests/unit/test_boundaries.py``).
"""
from .constants import BASAL_PROBES_OVER_L0, FLUIDS, G
from .files import atomic_write_json, atomic_write_text, current_umask
from .formulas import (basal_probes_x, beetstra_drag_coefficient, carman_kozeny_permeability, di_felice_drag_coefficient,
                       drag_blend_weight,
                       di_felice_voidage_exponent, drain_time, ergun_gradient, fall_time,
                       rayleigh_time, schiller_naumann_drag, stokes_number,
                       stokes_settling_speed, terminal_velocity)

__all__ = ["BASAL_PROBES_OVER_L0", "FLUIDS", "G", "basal_probes_x", "atomic_write_json", "atomic_write_text", "current_umask", "beetstra_drag_coefficient", "carman_kozeny_permeability", "di_felice_drag_coefficient", "drag_blend_weight", "di_felice_voidage_exponent",
           "drain_time", "ergun_gradient", "fall_time", "rayleigh_time", "schiller_naumann_drag", "stokes_number",
           "stokes_settling_speed", "terminal_velocity"]
