"""One run: scene -> plan -> engine -> analysis -> summary.json -> DONE (written last)."""
from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Callable

import numpy as np

from analysis.collapse import collapse_history, final_observables
from analysis.io import read_energy
from analysis.plots import plot_collapse

from . import dem
from .physics import Plan, plan_physics
from .rundir import DONE, atomic_write_json, atomic_write_text, open_run_folder
from .scene import Scene

__all__ = ["run_scene", "EngineUnavailable"]


class EngineUnavailable(RuntimeError):
    """The plan asks for an engine this version does not have."""


def _check_engine(plan: Plan) -> None:
    if plan.engine != "dem":
        raise EngineUnavailable(
            f"engine '{plan.engine}' is not available yet (only dry DEM is); the plan says: "
            f"{plan.reasons['engine']}")


def run_scene(scene: Scene, out: str | Path, nprocs: int = 1, force: bool = False,
              log: Callable[[str], None] = print) -> dict:
    """Run ``scene`` into the run folder ``out`` and return its summary.

    Nothing is written before the scene is validated (it is, being a :class:`Scene`) and the
    engine is known to be available.  An unfinished folder of the same scene is resumed; a
    finished one is refused unless ``force``.
    """
    t_start = time.perf_counter()
    plan = plan_physics(scene)
    _check_engine(plan)
    setup = dem.dem_setup(scene)
    run = open_run_folder(out, scene.to_yaml(), force=force)
    atomic_write_text(run / "scene.yaml", scene.to_yaml())
    atomic_write_json(run / "plan.json", plan.to_dict())
    atomic_write_json(run / "setup.json", dem.setup_dict(setup))
    s = scene.data
    L0, H0, W = s["column"]["length"], s["column"]["height"], s["domain"]["thickness"]
    log(f"slumplab: {scene.name}: engine {plan.engine} ({plan.reasons['engine']})")
    log(f"  {setup.n_grains} grains, d = {setup.d_mean:.4g} m, dt = {setup.dt:.3g} s "
        f"(Rayleigh {setup.rayleigh_time:.3g} s, Hertz {setup.hertz_time:.3g} s), {nprocs} MPI rank(s)")

    prep = dem.prepare_column(run, scene, plan, setup, nprocs, log)
    wall_collapse = dem.run_collapse(run, scene, plan, setup, nprocs, log)

    t_an = time.perf_counter()
    hist = collapse_history(run / "post", setup.dt, setup.d_mean, W, x_max=s["domain"]["length"])
    obs = final_observables(hist, L0)
    hist.series.to_csv(run / "timeseries.csv", index=False)
    plot_collapse(hist, L0, H0, run, title=scene.name)
    energy = read_energy(run / "energy.txt")
    ser = hist.series
    n0 = int(ser["n"].iloc[0])
    ke = ser["ke"].to_numpy()
    analysis_time = time.perf_counter() - t_an
    liggghts_time = prep["wall_time_s"] + wall_collapse
    wall = time.perf_counter() - t_start
    summary = {
        "scene": scene.name,
        "engine": plan.engine,
        "physics": plan.effects,
        "physics_reasons": plan.reasons,
        "physics_excluded": plan.excluded,
        "dimensionless_numbers": plan.numbers,
        "n_particles": n0,
        "initial_volume_fraction": prep["volume_fraction"],
        "target_volume_fraction": s["packing"].get("volume_fraction"),
        "packing_state": s["packing"].get("state"),
        "preparation_friction": prep["q"],
        "preparation_tries": len(prep["tries"]),
        "initial_height_m": prep["height_m"],
        "aspect_ratio": scene.aspect_ratio,
        "runout_m": obs["runout_m"],
        "runout_normalized": obs["runout_normalized"],
        "final_height_m": obs["final_height_m"],
        "final_height_normalized": obs["final_height_normalized"],
        "duration_s": obs["duration_s"],
        "simulated_time_s": float(ser["t"].iloc[-1]),
        "timestep_s": setup.dt,
        "grain_diameter_m": setup.d_mean,
        "grains_lost": n0 - int(ser["n"].iloc[-1]),
        "mass_relative_change": float(abs(ser["mass"].iloc[-1] - ser["mass"].iloc[0]) / ser["mass"].iloc[0]),
        "kinetic_energy_peak_J": float(ke.max()),
        "kinetic_energy_final_J": float(ke[-1]),
        "at_rest": bool(ke[-1] < setup.ke_rest),
        "front_reached_end_wall": bool(obs["runout_m"] > s["domain"]["length"] - 2 * setup.d_mean),
        "energy_file_rows": int(len(energy)),
        "mpi_ranks": nprocs,
        "wall_time_s": wall,
        "liggghts_time_s": liggghts_time,
        "analysis_time_s": analysis_time,
        "outside_liggghts_fraction": 1.0 - liggghts_time / wall,
        "completed": True,
    }
    if summary["front_reached_end_wall"]:
        log("  WARNING: the front reached the end wall: domain.length is too short for this runout")
    if not np.isfinite(summary["duration_s"]):
        log("  WARNING: the front never reached 95 % of its final position")
    atomic_write_json(run / "summary.json", summary)
    atomic_write_json(run / DONE, {"finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
                                   "wall_time_s": wall})
    log(f"  done: runout (L-L0)/L0 = {obs['runout_normalized']:.3f}, H/L0 = "
        f"{obs['final_height_normalized']:.3f}, phi0 = {prep['volume_fraction']:.4f}, "
        f"wall {wall:.0f} s -> {run}/summary.json")
    return summary


def read_summary(run: str | Path) -> dict:
    return json.loads((Path(run) / "summary.json").read_text())
