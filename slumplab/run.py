"""One run: scene -> plan -> engine -> analysis -> summary.json -> DONE (written last)."""
from __future__ import annotations

import importlib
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

__all__ = ["run_scene", "run_incline_scene", "EngineUnavailable", "open_run", "finish_run"]


class EngineUnavailable(RuntimeError):
    """The plan asks for an engine this version does not have."""


# Engines other than dry DEM live in their own modules, each with
# ``run_scene(scene, plan, out, nprocs=1, force=False, log=print) -> dict``.
_ENGINE_MODULES = {"cfddem": "slumplab.cfddem", "continuum": "slumplab.continuum"}


def _engine_runner(plan: Plan) -> Callable | None:
    """None for dry DEM (run here); the engine module's ``run_scene`` otherwise."""
    if plan.engine == "dem":
        return None
    try:
        mod = importlib.import_module(_ENGINE_MODULES[plan.engine])
    except ModuleNotFoundError as exc:
        if exc.name != _ENGINE_MODULES[plan.engine]:
            raise
        mod = None
    if mod is None or not hasattr(mod, "run_scene"):
        raise EngineUnavailable(
            f"engine '{plan.engine}' is not available yet; the plan says: {plan.reasons['engine']}")
    return mod.run_scene


def _check_engine(plan: Plan) -> None:
    _engine_runner(plan)


def open_run(scene: Scene, out, force: bool, make_setup, setup_to_dict=dem.setup_dict,
             plan: Plan | None = None) -> tuple:
    """Plan, check the engine, derive the setup, then (only then) open the folder and record all.

    Shared by every engine: ``make_setup(scene)`` must raise on anything it cannot run, before
    the folder is opened; ``setup_to_dict`` turns its result into ``setup.json``.
    """
    plan = plan if plan is not None else plan_physics(scene)
    _check_engine(plan)
    setup = make_setup(scene)
    run = open_run_folder(out, scene.to_yaml(), force=force)
    atomic_write_text(run / "scene.yaml", scene.to_yaml())
    atomic_write_json(run / "plan.json", plan.to_dict())
    atomic_write_json(run / "setup.json", setup_to_dict(setup))
    return plan, setup, run




def finish_run(run: Path, summary: dict, wall: float) -> None:
    """Write the summary, then the DONE marker: last, so only a complete run counts as finished."""
    atomic_write_json(run / "summary.json", summary)
    atomic_write_json(run / DONE, {"finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
                                   "wall_time_s": wall})


def run_scene(scene: Scene, out: str | Path, nprocs: int = 1, force: bool = False,
              log: Callable[[str], None] = print) -> dict:
    """Run ``scene`` into the run folder ``out`` and return its summary.

    Nothing is written before the scene is validated (it is, being a :class:`Scene`) and the
    engine is known to be available.  An unfinished folder of the same scene is resumed; a
    finished one is refused unless ``force``.
    """
    if scene.geometry == "incline":
        return run_incline_scene(scene, out, nprocs=nprocs, force=force, log=log)
    plan = plan_physics(scene)
    runner = _engine_runner(plan)
    if runner is not None:
        return runner(scene, plan, out, nprocs=nprocs, force=force, log=log)
    t_start = time.perf_counter()
    plan, setup, run = open_run(scene, out, force, dem.dem_setup, plan=plan)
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
    finish_run(run, summary, wall)
    log(f"  done: runout (L-L0)/L0 = {obs['runout_normalized']:.3f}, H/L0 = "
        f"{obs['final_height_normalized']:.3f}, phi0 = {prep['volume_fraction']:.4f}, "
        f"wall {wall:.0f} s -> {run}/summary.json")
    return summary


def run_incline_scene(scene: Scene, out: str | Path, nprocs: int = 1, force: bool = False,
                      log: Callable[[str], None] = print) -> dict:
    """Run a ``geometry: incline`` scene: steady flow down a rough incline, then its depth profiles.

    Writes into the run folder: the LIGGGHTS inputs (``in.incline``, ``params.liggghts``,
    ``base.liggghts``, ...), ``log.incline``, ``flow.txt`` (mean velocity and kinetic energy after
    the tilt), ``post/`` (grains and contacts of the steady window), ``incline_profiles.csv`` (the
    time-averaged depth profiles), ``incline_blocks.csv`` (the same per time block, for the
    bootstrap of ``python -m analysis fit``), the plots, ``summary.json`` and, last, ``DONE``.
    """
    from analysis.incline import incline_profiles, plot_incline, read_flow
    from analysis.io import iter_frames, dump_files

    t_start = time.perf_counter()
    plan, setup, run = open_run(scene, out, force, dem.incline_setup)
    s = scene.data
    inc = s["incline"]
    d = setup.d_mean
    log(f"slumplab: {scene.name}: incline at {inc['angle_deg']:g} deg, engine {plan.engine} "
        f"({plan.reasons['engine']})")
    log(f"  {setup.n_grains} flowing grains ({inc['depth'] / d:.3g} d deep) on {setup.n_base} frozen "
        f"base grains, cell {inc['length'] / d:.3g} d x {inc['width'] / d:.3g} d, dt = {setup.dt:.3g} s, "
        f"{nprocs} MPI rank(s)")
    eng = dem.run_incline(run, scene, plan, setup, nprocs, log)

    t_an = time.perf_counter()
    files = dump_files(run / "post", "grains_")
    counts, masses = [], []
    for f in (files[0], files[-1]):
        df = next(iter_frames(f)).data
        fl = df[df["type"] == 1]
        counts.append(int(len(fl)))
        masses.append(float(fl["mass"].sum()))
    n_blocks = min(5, len(files))
    prof = incline_profiles(run, n_blocks=n_blocks)
    prof.profile.to_csv(run / "incline_profiles.csv", index=False)
    prof.blocks.to_csv(run / "incline_blocks.csv", index=False)
    flow = read_flow(run / "flow.txt")
    plot_incline(prof, run, flow, title=scene.name)
    analysis_time = time.perf_counter() - t_an
    wall = time.perf_counter() - t_start
    info = prof.info
    t_steady = eng["sample_start_step"] * setup.dt if eng["sample_start_step"] is not None else None
    early = flow[flow["t"] <= 0.25 * flow["t"].max()]
    summary = {
        "scene": scene.name,
        "geometry": "incline",
        "engine": plan.engine,
        "physics": plan.effects,
        "physics_reasons": plan.reasons,
        "physics_excluded": plan.excluded,
        "dimensionless_numbers": plan.numbers,
        "angle_deg": float(inc["angle_deg"]),
        "tan_theta": info["tan_theta"],
        "n_particles": counts[0],
        "n_particles_inserted": setup.n_grains,
        "n_base_grains": setup.n_base,
        "grains_lost": setup.n_grains - counts[-1],
        "mass_relative_change": abs(masses[-1] - masses[0]) / masses[0],
        "steady": eng["steady"],
        # stopped: the layer came to rest (theta below theta_stop(h)); the surface creeps slower
        # than 1 % of sqrt(g d)
        "stopped": bool(float(flow["vx_mean"].iloc[-1]) < 0.01 * (9.81 * d) ** 0.5),
        "steady_after_s": t_steady,
        "steady_tolerance": s["run"]["steady_tolerance"],
        "sample_window_s": setup.sample_steps * setup.dt,
        "n_frames": info["n_frames"],
        "vx_mean_final": float(flow["vx_mean"].iloc[-1]),
        "vx_mean_early": float(early["vx_mean"].mean()) if len(early) else float("nan"),
        "flow_depth_d": info["flow_depth_d"],
        "z_base_m": info["z_base"],
        "surface_m": info["surface"],
        "mu_bulk": info["mu_bulk"],
        "mu_bulk_std": info["mu_bulk_std"],
        "mu_error": info["mu_error"],
        "mu_within_3_percent": bool(abs(info["mu_error"]) < 0.03),
        "mu_inv_bulk": info["mu_inv_bulk"],
        "mu_pairdump_bulk": info["mu_pairdump_bulk"],
        "stress_source": info["stress_source"],
        "I_bulk": info["I_bulk"],
        "phi_bulk": info["phi_bulk"],
        "u_surface": info["u_surface"],
        "weight_ratio": info["weight_ratio"],
        "bagnold": info["bagnold"],
        "bulk_z_m": [info["bulk_z_lo"], info["bulk_z_hi"]],
        "timestep_s": setup.dt,
        "grain_diameter_m": d,
        "mpi_ranks": nprocs,
        "wall_time_s": wall,
        "liggghts_time_s": eng["wall_time_s"],
        "analysis_time_s": analysis_time,
        "completed": True,
    }
    if not eng["steady"]:
        log(f"  WARNING: not steady within run.end_time = {s['run']['end_time']:g} s "
            f"(tolerance {s['run']['steady_tolerance']:g}); sampled anyway")
    finish_run(run, summary, wall)
    log(f"  done: bulk mu = {info['mu_bulk']:.4f} vs tan theta = {info['tan_theta']:.4f} "
        f"({100 * info['mu_error']:+.2f} %), I = {info['I_bulk']:.3f}, phi = {info['phi_bulk']:.3f}, "
        f"Bagnold R2 = {info['bagnold']['r2']:.3f}, wall {wall:.0f} s -> {run}/summary.json")
    return summary
