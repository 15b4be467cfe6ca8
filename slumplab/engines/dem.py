"""The dry-DEM collapse engine: a LIGGGHTS column prepared behind a gate, then its collapse.

Two LIGGGHTS stages run from the templates in ``dem_cases/templates``: ``in.prepare`` (the
column, :mod:`.column`) and ``in.collapse``, which reads the prepared column, removes the gate and
follows the collapse, dumping grains and contacts to ``post/``.
"""
from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Callable

from slumpcore import atomic_write_text

from ..backends.liggghts import run_liggghts
from ..plan import Plan
from ..scene import Scene
from . import EngineRecord, EngineRefused
from .column import (TEMPLATES, DemSetup, Measure, collapse_estimate, column_params, dem_setup,
                     prepare_column, run_materials)

__all__ = ["NAME", "GEOMETRY", "EFFECTS", "setup", "describe", "estimate", "run", "replay_burst"]

NAME = "dem"
GEOMETRY = "collapse"
#: plan effects this engine implements
EFFECTS = ("gravity", "hertz_mindlin_contacts", "base_friction", "rough_base",
           "rolling_resistance", "sidewall_friction")


def setup(scene: Scene, plan: Plan) -> DemSetup:
    """Grain classes, grain count, time step and run lengths (raises before any folder exists)."""
    if scene.geometry != GEOMETRY:
        raise EngineRefused(f"engine {NAME} runs collapse scenes here (geometry: {scene.geometry})")
    return dem_setup(scene)


def describe(scene: Scene, setup: DemSetup, nprocs: int) -> str:
    return (f"  {setup.n_grains} grains, d = {setup.d_mean:.4g} m, dt = {setup.dt:.3g} s "
            f"(Rayleigh {setup.rayleigh_time:.3g} s, Hertz {setup.hertz_time:.3g} s), {nprocs} MPI rank(s)")


def estimate(scene: Scene, setup: DemSetup, nprocs: int) -> dict:
    """Grains, steps, dumps, disk and wall time (:func:`.column.collapse_estimate`)."""
    return collapse_estimate(scene, setup, nprocs)


def run(folder: Path, scene: Scene, plan: Plan, setup: DemSetup, nprocs: int,
        log: Callable[[str], None], measure: Measure) -> EngineRecord:
    """Prepare the column (``prep/``), then run ``in.collapse`` in ``folder``."""
    prep = prepare_column(folder, scene, plan, setup, nprocs, log, measure)
    wall = _run_collapse(folder, scene, plan, setup, nprocs, log)
    return EngineRecord(
        output="grains", raw=folder / "post",
        timing={"preparation_time_s": prep["wall_time_s"], "collapse_time_s": wall,
                "liggghts_time_s": prep["wall_time_s"] + wall,
                "solver_time_s": prep["wall_time_s"] + wall},
        values={"dt": setup.dt, "d": setup.d_mean, "first_step": None, "ke_rest_J": setup.ke_rest,
                "front_margin_m": 2 * setup.d_mean, "preparation": prep},
        summary={"preparation_friction": prep["q"], "preparation_tries": len(prep["tries"]),
                 "timestep_s": setup.dt})


def _run_collapse(run: Path, scene: Scene, plan: Plan, setup: DemSetup, nprocs: int,
                  log: Callable[[str], None]) -> float:
    """Run ``in.collapse`` in ``run``; print progress with an estimate of the time left."""
    atomic_write_text(run / "materials_run.liggghts", run_materials(scene, plan, setup))
    atomic_write_text(run / "params.liggghts", column_params(scene, plan, setup, {"hold_steps": setup.nout,
                                                                             "nprocs": nprocs}))
    for name in ("in.prepare", "in.collapse"):
        shutil.copyfile(TEMPLATES / name, run / name)
    post = run / "post"
    if post.exists():
        shutil.rmtree(post)
    (post / "vtk").mkdir(parents=True)
    t0 = time.perf_counter()
    last = [0.0]

    def progress(step: int, end: int) -> None:
        now = time.perf_counter()
        if now - last[0] < 5 and step < end:
            return
        last[0] = now
        log(progress_line(step, end, setup.dt, now - t0, scene.data["run"]["stop_at_rest"]))

    return run_liggghts(run, "in.collapse", nprocs, "log.collapse", progress)


def progress_line(step: int, end: int, dt: float, elapsed: float, stop_at_rest: bool) -> str:
    """The collapse's progress line; "stops earlier at rest" only when ``run.stop_at_rest``."""
    frac = step / end
    eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
    until = " (stops earlier at rest)" if stop_at_rest else ""
    return (f"  collapse: t = {step * dt:.3f} of {end * dt:.3f} s ({100 * frac:.0f} %), "
            f"elapsed {elapsed:.0f} s, at most {eta:.0f} s left{until}")


def replay_burst(run: Path, step: int, out: Path, nprocs: int = 1) -> Path:
    """Replay the collapse of a finished run folder up to ``step`` + 2 into ``out``.

    The grains and contacts of steps ``step``, ``step`` + 1 and ``step`` + 2 are dumped at full
    precision to ``out/post/burst_{grains,contacts}_<step>.dump`` (the time derivatives of a
    momentum balance: ``analysis.balance``).  The replay starts from the run's own prepared
    restart with its own parameters: a statistically equivalent flow, not the same trajectory
    (the run restarts its integrator every chunk, the replay does not, and the flow is chaotic).
    """
    run, out = Path(run), Path(out)
    for name in ("params.liggghts", "materials_run.liggghts", "prepared.restart"):
        if not (run / name).is_file():
            raise FileNotFoundError(f"{run}: no {name}: not a prepared collapse run folder")
    (out / "post").mkdir(parents=True, exist_ok=True)
    for name in ("params.liggghts", "materials_run.liggghts", "prepared.restart"):
        shutil.copyfile(run / name, out / name)
    shutil.copyfile(TEMPLATES / "in.collapse", out / "in.collapse")
    # index variables defined first win: these override params.liggghts and the template
    atomic_write_text(out / "in.burst", f"variable burst_at index {int(step)}\n"
                      f"variable end_steps index {int(step) + 2}\nvariable stop_at_rest index 0\n"
                      'variable pgrid index "* * *"\n'   # any rank count, whatever the run used
                      "include in.collapse\n")
    run_liggghts(out, "in.burst", nprocs, "log.burst")
    return out / "post"
