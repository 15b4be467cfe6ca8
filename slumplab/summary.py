"""The one summary builder: ``summary.json`` of every run, the shared keys then the engine's.

Shared keys, in this order: what ran and why (``scene``, ``geometry``, ``engine``, ``physics``,
``physics_reasons``, ``physics_excluded``, ``dimensionless_numbers``), the observables the
analysis measured (for a collapse: ``n_particles``, ``initial_volume_fraction``, ...,
``runout_normalized``, ``duration_s``, the checks), the engine's own keys
(:attr:`slumplab.engines.EngineRecord.summary`), the timings (every ``*_time_s`` of the engine,
``solver_time_s`` and the fraction of the wall time spent outside the solver) and
``mpi_ranks``, ``wall_time_s``, ``analysis_time_s``, ``completed``.
"""
from __future__ import annotations

from .engines import EngineRecord
from .plan import Plan
from .scene import Scene

__all__ = ["build_summary"]


def build_summary(scene: Scene, plan: Plan, record: EngineRecord, observables: dict,
                  nprocs: int, wall: float, analysis_time: float) -> dict:
    """The summary of a finished run (see the module docstring for the key order)."""
    head = {"scene": scene.name, "geometry": scene.geometry, "engine": plan.engine,
            "physics": plan.effects, "physics_reasons": plan.reasons,
            "physics_excluded": plan.excluded, "dimensionless_numbers": plan.numbers}
    timing = dict(record.timing)
    solver = timing.get("solver_time_s", 0.0)
    timing["outside_solver_fraction"] = 1.0 - solver / wall if wall > 0 else 0.0
    if "liggghts_time_s" in timing:
        timing["outside_liggghts_fraction"] = 1.0 - timing["liggghts_time_s"] / wall
    return {**head, **observables, **record.summary, **timing, "mpi_ranks": nprocs,
            "wall_time_s": wall, "analysis_time_s": analysis_time, "completed": True}
