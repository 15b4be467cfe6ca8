"""Engines: one module each, one shape, one registry.

An engine turns a scene and its plan into native solver inputs, runs the solver and reports what
it wrote.  Every engine module provides

* ``NAME`` and ``GEOMETRY`` (the scene geometry it runs) and ``EFFECTS``, the plan effects it
  implements (the plan's included effects must be a subset: :func:`check_effects`);
* ``setup(scene, plan) -> setup``: every number derived from the scene (a dataclass with
  ``to_dict()``), raising :class:`EngineRefused` on anything it cannot run, *before* a run folder
  exists;
* ``describe(setup) -> str``: one log line of what will run;
* ``estimate(scene, setup, nprocs) -> dict``: grains (or cells), steps, dumps, disk bytes and wall
  time, which :func:`slumplab.plan.check_size` holds against the machine's limits;
* ``run(folder, scene, plan, setup, nprocs, log) -> EngineRecord``: writes the inputs into the
  run folder, runs the solver, and says where the raw output is.

Engines never post-process (the pipeline, :mod:`slumplab.run`, hands the raw output to
:mod:`analysis`) and never import :mod:`slumplab.run`.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

__all__ = ["EngineRefused", "EngineRecord", "ENGINES", "engine_for", "check_effects"]


class EngineRefused(RuntimeError):
    """The engine cannot run this scene or plan (the message names the key and the way out)."""


@dataclass
class EngineRecord:
    """What an engine run left in the run folder, for the analysis and the summary.

    Attributes
    ----------
    output : str
        Kind of raw output: ``grains`` (LIGGGHTS dumps of a collapse), ``foam`` (an OpenFOAM
        phase-fraction case) or ``incline`` (the steady window of an incline run).
    raw : Path
        Where it is: the dump folder or the OpenFOAM case.
    timing : dict
        Wall times [s] of the engine's stages (``<stage>_time_s``) and ``solver_time_s``, the
        time inside the solver.
    values : dict
        Numbers the analysis needs that only the engine knows (e.g. the DEM time step, the rest
        threshold, the first dump step).
    summary : dict
        Engine-specific summary keys (added after the shared ones).
    """

    output: str
    raw: Path
    timing: dict = field(default_factory=dict)
    values: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)


#: engine name -> module (imported on first use: an engine's solver need not be built for another)
ENGINES = {"dem": "slumplab.engines.dem", "incline": "slumplab.engines.incline",
           "cfddem": "slumplab.engines.cfddem", "continuum": "slumplab.engines.continuum",
           "immersed_incline": "slumplab.engines.immersed_incline",
           "submerged_continuum": "slumplab.engines.submerged_continuum"}
#: engines the router picks from the scene (never a scene's ``engine:`` value)
ROUTED = ("incline", "immersed_incline", "submerged_continuum")


def engine_for(scene, plan) -> ModuleType:
    """The engine module that runs ``scene`` under ``plan``: incline scenes run the incline
    engine (dry) or, with the plan's engine cfddem, the immersed incline; a continuum collapse
    in a liquid (the plan's closure is immersed) the mixture-Darcy engine; the others the plan's
    engine."""
    name = plan.engine
    if name == "continuum" and plan.closure.get("kind") == "immersed":
        name = "submerged_continuum"
    if scene.geometry == "incline":
        name = {"dem": "incline", "cfddem": "immersed_incline"}.get(plan.engine)
        if name is None:
            raise EngineRefused(f"engine '{plan.engine}' does not run incline scenes (geometry: "
                                "incline); use engine: dem, cfddem or auto")
    return importlib.import_module(ENGINES[name])


def check_effects(engine: ModuleType, plan) -> None:
    """Refuse a plan that includes an effect the engine does not implement, naming the effect,
    its reason and the way out (force it out under ``physics:`` or pick another engine)."""
    missing = [e for e in plan.effects if e not in engine.EFFECTS]
    if missing:
        e = missing[0]
        others = [n for n, mod in ENGINES.items() if n != engine.NAME and n not in ROUTED
                  and e in importlib.import_module(mod).EFFECTS]
        way = f"engine: {' or '.join(others)}" if others else "no engine models it yet"
        raise EngineRefused(
            f"the plan includes {e} ({plan.reasons.get(e, '')}), which engine {engine.NAME} does not "
            f"model: set physics.{e}: false to leave it out, or use {way}")
