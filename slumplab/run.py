"""The one pipeline: scene -> plan -> engine setup -> run folder -> engine run -> analysis ->
summary.json -> DONE (written last).

Every engine goes through :func:`run_scene`: the plan is made once
(:func:`slumplab.plan.plan_physics`), the engine (:mod:`slumplab.engines`) checks the plan's
effects and derives its setup before any folder exists, the run folder records scene, plan and
setup, the engine writes its inputs and runs its solver, and the analysis of its raw output
(:mod:`analysis`, the same code for every engine) gives the observables of the summary
(:mod:`slumplab.summary`).
"""
from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Callable

import numpy as np

from slumpcore import G, atomic_write_json, atomic_write_text

from . import engines
from .engines import EngineRecord
from .plan import Plan, check_size, describe_estimate, plan_physics
from .rundir import DONE, close_run_folder, open_run_folder
from .scene import Scene
from .summary import build_summary

__all__ = ["run_scene", "check_run", "prepare_run", "finish_run", "measure_column"]


def measure_column(dump: Path, scene: Scene, setup) -> dict:
    """Bulk volume fraction and mean height of a prepared column (the engines' packing search
    measures through this; the measurement is the analysis package's)."""
    from analysis.packing import measure_prepared_column

    s = scene.data
    return measure_prepared_column(dump, L0=s["column"]["length"], W=s["domain"]["thickness"],
                                   d=setup.d_mean, rough=bool(s["base"]["rough"]),
                                   periodic=s["domain"]["sidewalls"] == "periodic")


def check_run(scene: Scene, nprocs: int = 1):
    """Everything decided before a folder is touched: the plan, the engine and its check of the
    plan's effects, the engine's setup, and the size estimate against the machine's limits
    (:func:`slumplab.plan.check_size`).  Returns (engine module, plan, setup, estimate); raises
    :class:`SceneError` or :class:`engines.EngineRefused` on anything that cannot run."""
    plan = plan_physics(scene)
    engine = engines.engine_for(scene, plan)
    engines.check_effects(engine, plan)
    setup = engine.setup(scene, plan)
    est = engine.estimate(scene, setup, nprocs)
    check_size(est, scene)
    return engine, plan, setup, est


def prepare_run(scene: Scene, out: str | Path, force: bool = False, nprocs: int = 1):
    """:func:`check_run`, then (only then) lock and open the folder (:func:`open_run_folder`:
    with ``force`` the finished run is deleted only here, after every check passed) and record
    scene, plan (with the estimate) and setup.  Returns (engine module, plan, setup, run folder);
    the folder stays locked until :func:`slumplab.rundir.close_run_folder`."""
    engine, plan, setup, est = check_run(scene, nprocs)
    run = open_run_folder(out, scene.to_yaml(), force=force)
    try:
        atomic_write_text(run / "scene.yaml", scene.to_yaml())
        atomic_write_json(run / "plan.json", {**plan.to_dict(), "estimate": est})
        atomic_write_json(run / "setup.json", setup.to_dict())
    except BaseException:
        close_run_folder(run)
        raise
    return engine, plan, setup, run


def finish_run(run: Path, summary: dict, wall: float) -> None:
    """Write the summary, then the DONE marker: last, so only a complete run counts as finished."""
    atomic_write_json(run / "summary.json", summary)
    atomic_write_json(run / DONE, {"finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
                                   "wall_time_s": wall})


def run_scene(scene: Scene, out: str | Path, nprocs: int = 1, force: bool = False,
              log: Callable[[str], None] = print) -> dict:
    """Run ``scene`` into the run folder ``out`` and return its summary.

    Nothing is written before the scene is validated (it is, being a :class:`Scene`), planned
    and accepted by its engine.  An unfinished folder of the same scene is resumed; a finished
    one is refused unless ``force``.
    """
    t_start = time.perf_counter()
    engine, plan, setup, run = prepare_run(scene, out, force, nprocs)
    try:
        log(f"slumplab: {scene.name}: engine {engine.NAME} ({plan.reasons['engine']})")
        log(engine.describe(scene, setup, nprocs))
        for w in plan.closure.get("warnings", []):
            log(f"  WARNING: {w}")
        est = engine.estimate(scene, setup, nprocs)
        log(describe_estimate(est))
        free = shutil.disk_usage(run).free
        if est["disk_bytes"] > free:
            log(f"  WARNING: {run} has {free / 2**30:.3g} GiB free, the dumps may need up to "
                f"{est['disk_bytes'] / 2**30:.3g} GiB (a full disk stops the run; rerun to resume)")
        record = engine.run(run, scene, plan, setup, nprocs, log, measure=measure_column)
        t_an = time.perf_counter()
        observables = _ANALYSES[record.output](run, scene, plan, record, log)
        analysis_time = time.perf_counter() - t_an
        wall = time.perf_counter() - t_start
        summary = build_summary(scene, plan, record, observables, nprocs, wall, analysis_time)
        finish_run(run, summary, wall)
    finally:
        close_run_folder(run)
    log(_done_line(summary, run))
    return summary


def _done_line(s: dict, run: Path) -> str:
    if s["geometry"] == "incline":
        return (f"  done: bulk mu = {s['mu_bulk']:.4f} vs tan theta = {s['tan_theta']:.4f} "
                f"({100 * s['mu_error']:+.2f} %), I = {s['I_bulk']:.3f}, phi = {s['phi_bulk']:.3f}, "
                f"Bagnold R2 = {s['bagnold']['r2']:.3f}"
                + (f", J = {s['J_bulk']:.3g}, liquid's share of the shear {100 * s['fluid_shear_share']:.1f} %, "
                   f"(contact + liquid shear) / (tan theta x buoyant load) = {s['balance_ratio']:.3f}"
                   if "J_bulk" in s else "")
                + f", wall {s['wall_time_s']:.0f} s -> {run}/summary.json")
    return (f"  done: runout (L-L0)/L0 = {s['runout_normalized']:.3f}, H/L0 = "
            f"{s['final_height_normalized']:.3f}, phi0 = {s['initial_volume_fraction']:.4f}, "
            f"wall {s['wall_time_s']:.0f} s -> {run}/summary.json")


# ---- analysis of the raw output, one function per kind --------------------------------------
def _collapse_checks(scene: Scene, hist, obs: dict, record: EngineRecord, log) -> dict:
    """The observables and checks every collapse summary has, from its history."""
    s = scene.data
    ser = hist.series
    ke = ser["ke"].to_numpy()
    mass = ser["mass"].to_numpy()
    ke_rest = record.values["ke_rest_J"]
    rest = ke_rest if ke_rest is not None else 1e-4 * ke.max()
    out = {
        "aspect_ratio": scene.aspect_ratio, "runout_m": obs["runout_m"],
        "runout_normalized": obs["runout_normalized"], "final_height_m": obs["final_height_m"],
        "final_height_normalized": obs["final_height_normalized"], "duration_s": obs["duration_s"],
        "simulated_time_s": float(ser["t"].iloc[-1]), "grain_diameter_m": record.values["d"],
        "mass_relative_change": float(abs(mass[-1] - mass[0]) / mass[0]),
        "kinetic_energy_peak_J": float(ke.max()), "kinetic_energy_final_J": float(ke[-1]),
        # at rest: below the engine's rest energy (grains), or 1e-4 of the peak (the mu(I)
        # fluid creeps)
        "at_rest": bool(ke[-1] < rest),
        # the first output time after the peak at which it was at rest (None: never)
        "time_at_rest_s": _first_rest_time(ser["t"].to_numpy(), ke, rest),
        # how much the deposit still moves at the end: relative change of the front and of the
        # height at the back wall over the last tenth of the run (the mu(I) continuum has no
        # arrest: its deposit relaxes slowly towards the angle mu_s)
        **_end_drift(ser),
        # the front, or any grain (a dilute front the front detection does not count: e = 1,
        # mu = 0), came within the margin of the end wall at some time
        "front_reached_end_wall": bool(max(obs["runout_m"], float(ser["x_max"].max()) if "x_max" in ser
                                           else obs["runout_m"])
                                       > s["domain"]["length"] - record.values["front_margin_m"]),
    }
    if out["front_reached_end_wall"]:
        log("  WARNING: the front reached the end wall: domain.length is too short for this runout")
    if not np.isfinite(out["duration_s"]):
        log("  WARNING: the front never reached 95 % of its final position")
    return out


def _first_rest_time(t: np.ndarray, ke: np.ndarray, rest: float) -> float | None:
    """The first time after the kinetic-energy peak with ke below ``rest``."""
    i0 = int(np.argmax(ke))
    below = np.nonzero(ke[i0:] < rest)[0]
    return float(t[i0 + below[0]]) if below.size else None


def _end_drift(ser) -> dict:
    """Relative change of the front and of the back-wall height over the last tenth of the run."""
    t = ser["t"].to_numpy()
    k = int(np.searchsorted(t, t[-1] - 0.1 * (t[-1] - t[0])))
    out = {}
    for col, key in (("front", "front_change_last_tenth"), ("wall_height", "height_change_last_tenth")):
        if col in ser and k < len(t) - 1 and ser[col].iloc[k] > 0:
            out[key] = float(ser[col].iloc[-1] / ser[col].iloc[k] - 1.0)
        else:
            out[key] = None
    return out


def _write_pore_pressure(run: Path, t: np.ndarray, xs, p: np.ndarray) -> None:
    """``pore_pressure.csv`` (t_s, x_m, p_excess_Pa), long format: one row per time and probe."""
    rows = np.column_stack([np.repeat(t, len(xs)), np.tile(xs, len(t)), p.reshape(-1)])
    np.savetxt(run / "pore_pressure.csv", rows, delimiter=",", header="t_s,x_m,p_excess_Pa",
               comments="", fmt="%.9g")


def _write_profiles(run: Path, hist) -> None:
    """``profiles.csv`` (t_s, x_m, h_m): the deposit's height profile at every written frame."""
    from analysis.collapse import profiles_table
    profiles_table(hist).to_csv(run / "profiles.csv", index=False, float_format="%.6g")


def _analyse_grains(run: Path, scene: Scene, plan: Plan, record: EngineRecord, log) -> dict:
    """A LIGGGHTS collapse (dry or coupled): front, height and energy from the grain dumps."""
    from analysis.collapse import collapse_history, final_observables
    from analysis.plots import save_collapse_figures

    s = scene.data
    v = record.values
    L0, H0, W = s["column"]["length"], s["column"]["height"], s["domain"]["thickness"]
    hist = collapse_history(record.raw, v["dt"], v["d"], W, x_max=s["domain"]["length"],
                            first_step=v["first_step"] or 0)
    obs = final_observables(hist, L0)
    hist.series.to_csv(run / "timeseries.csv", index=False)
    _write_profiles(run, hist)
    save_collapse_figures(hist, L0, H0, run, title=scene.name)
    ser = hist.series
    n0 = int(ser["n"].iloc[0])
    prep = v["preparation"]
    out = {"n_particles": n0, "initial_volume_fraction": prep["volume_fraction"],
           "target_volume_fraction": s["packing"].get("volume_fraction"),
           "packing_state": s["packing"].get("state"), "initial_height_m": prep["height_m"],
           # the deposit before its friction was released, and the profile with height
           "deposit_volume_fraction": prep.get("volume_fraction_deposit"),
           "initial_volume_fraction_layers": prep.get("volume_fraction_layers"),
           "initial_volume_fraction_spread": prep.get("volume_fraction_spread"),
           **_collapse_checks(scene, hist, obs, record, log),
           "grains_lost": n0 - int(ser["n"].iloc[-1])}
    if (run / "energy.txt").is_file():
        from analysis.io import read_energy
        out["energy_file_rows"] = int(len(read_energy(run / "energy.txt")))
    if "case" in v:
        out.update(_analyse_coupling(run, scene, record, prep))
    return out


def _analyse_coupling(run: Path, scene: Scene, record: EngineRecord, prep: dict) -> dict:
    """The coupled case's basal pore pressure and its exchange bookkeeping."""
    from analysis.cfddem import basal_pressure_summary, coupling_balance, read_coupling_log, read_probes

    s = scene.data
    v = record.values
    basal: dict = {"x_m": list(v["probes_x"])}
    pr = read_probes(v["case"])
    if pr is not None:
        weight = (s["grains"]["density"] - v["rho_f"]) * G * s["column"]["height"] * prep["volume_fraction"]
        p = pr[1]
        if v.get("probe_groups"):
            # each probe is the mean over its area's cells (slumplab.engines.cfddem.basal_probe_area)
            p = np.column_stack([p[:, list(g)].mean(axis=1) for g in v["probe_groups"]])
        basal, table = basal_pressure_summary(pr[0], p, v["rho_f"], v["probes_x"], v["hold_time"], weight)
        np.savetxt(run / "basal_pressure.csv", table, delimiter=",",
                   header="t_s," + ",".join(f"p_excess_Pa_x{x:.4g}" for x in v["probes_x"]), comments="")
        _write_pore_pressure(run, table[:, 0], v["probes_x"], table[:, 1:])
    return {"basal_pressure": basal, **coupling_balance(read_coupling_log(v["case"]))}


def _analyse_foam(run: Path, scene: Scene, plan: Plan, record: EngineRecord, log) -> dict:
    """A continuum collapse: the same observables from the granular phase fraction."""
    from analysis import foam
    from analysis.plots import save_collapse_figures

    s = scene.data
    v = record.values
    L0, H0, W = s["column"]["length"], s["column"]["height"], s["domain"]["thickness"]
    vals = foam.solver_log_values(v["solver_log"])
    hist = foam.collapse_history(record.raw, v["rho_bulk"], W, front_threshold=v["front_threshold"])
    obs = foam.final_observables(hist, L0)
    hist.series.to_csv(run / "timeseries.csv", index=False)
    _write_profiles(run, hist)
    save_collapse_figures(hist, L0, H0, run, title=scene.name + " (continuum)")
    window = vals.get("wellPosedModel", [float("nan"), float("nan")])
    rh = v["rheology"]
    if vals.get("warnings"):
        log(f"  note: I left the well-posed window {window[0]:.3g} < I < {window[1]:.3g} "
            f"(Barker et al. 2015) in {100 * (vals.get('illPosedFraction') or 0):.0f} % of the "
            "granular volume-time (static zones sit below it; see case/log.slumpMuIFoam)")
    return {"n_particles": None, "initial_volume_fraction": v["phi"],
            "target_volume_fraction": s["packing"].get("volume_fraction"),
            "packing_state": s["packing"].get("state"),
            "initial_height_m": float(hist.series["wall_height"].iloc[0]),
            **_collapse_checks(scene, hist, obs, record, log), "grains_lost": None,
            "rheology": {"model": vals.get("rheology"), "mu_s": rh["mu_s"], "mu_2": rh["mu_2"],
                         "I0": rh["I0"], "source": rh["source"],
                         "regularisation": rh["regularisation"], "eta_max_Pa_s": rh["eta_max"],
                         "eta_min_Pa_s": vals.get("etaMin"), "phi": v["phi"], "rho_bulk": v["rho_bulk"]},
            "well_posed_window": window, "ill_posed_fraction": vals.get("illPosedFraction"),
            "well_posedness_warnings": vals.get("warnings")}


def _analyse_mixture(run: Path, scene: Scene, plan: Plan, record: EngineRecord, log) -> dict:
    """A submerged continuum collapse: the observables from the solid fraction (heights at the
    initial packing phi0), and the basal excess pore pressure at its probes, written as
    ``pore_pressure.csv`` (t_s, x_m, p_excess_Pa; every time step)."""
    from analysis import foam
    from analysis.cfddem import read_probes
    from analysis.plots import save_collapse_figures

    s = scene.data
    v = record.values
    L0, H0, W = s["column"]["length"], s["column"]["height"], s["domain"]["thickness"]
    phi0 = v["phi0"]
    mp = v["mixture"]
    # the pile: cells where the grains touch (phi >= phi_contact), at least one grain high; the
    # suspension that the flow throws off is reported apart (its reach, its share of the grains)
    hist = foam.collapse_history(record.raw, phi0 * v["rho_s"], W, front_threshold=mp["d"],
                                 field="alpha.solid", solid_fraction=phi0,
                                 min_fraction=mp["phi_contact"])
    every = foam.collapse_history(record.raw, phi0 * v["rho_s"], W, front_threshold=v["front_threshold"],
                                  field="alpha.solid", solid_fraction=phi0)
    obs = foam.final_observables(hist, L0)
    ser = hist.series.copy()
    ser["front_with_suspension"] = every.series["front"].to_numpy()
    ser["suspended_fraction"] = 1.0 - ser["mass"].to_numpy() / every.series["mass"].to_numpy()
    ser.to_csv(run / "timeseries.csv", index=False)
    _write_profiles(run, hist)
    save_collapse_figures(hist, L0, H0, run, title=scene.name + " (submerged continuum)")
    basal = _basal_pore_pressure(run, read_probes(record.raw, "p_excess"), v, H0, phi0, log)
    checks = _collapse_checks(scene, hist, obs, record, log)
    m_all = every.series["mass"].to_numpy()      # conservation: every grain, suspended or not
    checks["mass_relative_change"] = float(abs(m_all[-1] - m_all[0]) / m_all[0])
    return {"n_particles": None, "initial_volume_fraction": phi0, "target_volume_fraction": phi0,
            "packing_state": s["packing"].get("state"), "initial_height_m": float(hist.series["wall_height"].iloc[0]),
            **checks, "grains_lost": None,
            "rheology": {"model": "mu(J) + Pailha-Pouliquen dilatancy (slumpMixtureFoam)",
                         **{k: mp[k] for k in ("mu1", "mu2", "J0", "K", "phi_c", "b", "eta_max",
                                               "compressibility", "phi_contact", "permeability")},
                         "source": record.summary.get("closure_source")},
            "front_definition": f"cells with phi >= phi_contact {mp['phi_contact']:g}, deposit at "
                                "least one grain high at phi0",
            "suspension_reach_m": float(ser["front_with_suspension"].max()),
            "suspended_fraction_final": float(ser["suspended_fraction"].iloc[-1]),
            "suspended_fraction_max": float(ser["suspended_fraction"].max()),
            "basal_pressure": basal}


def _basal_pore_pressure(run: Path, probes, v: dict, H0: float, phi0: float, log) -> dict:
    """``pore_pressure.csv`` and the summary of the basal excess pore pressure: at each probe its
    extremes, the times of them and its final value, and the column's buoyant weight."""
    xs = v["probes_x"]
    if probes is None:
        log("  WARNING: no basal pore-pressure probes were written (postProcessing/probes)")
        return {"x_m": xs}
    t, p = probes
    _write_pore_pressure(run, t, xs, p)
    weight = phi0 * (v["rho_s"] - v["rho_f"]) * G * H0
    return {"x_m": xs, "buoyant_weight_Pa": weight,
            "max_Pa": [float(c) for c in p.max(axis=0)], "min_Pa": [float(c) for c in p.min(axis=0)],
            "t_max_s": [float(t[i]) for i in p.argmax(axis=0)],
            "t_min_s": [float(t[i]) for i in p.argmin(axis=0)],
            "final_Pa": [float(c) for c in p[-1]]}


def _analyse_incline(run: Path, scene: Scene, plan: Plan, record: EngineRecord, log) -> dict:
    """A steady incline flow: the depth profiles of the steady window and their bulk values."""
    from analysis.incline import incline_profiles, read_flow, save_incline_figures
    from analysis.io import dump_files, iter_frames

    s = scene.data
    d = record.values["d"]
    files = dump_files(record.raw, "grains_")
    counts, masses = [], []
    for f in (files[0], files[-1]):
        df = next(iter_frames(f)).data
        fl = df[df["type"] == 1]
        counts.append(int(len(fl)))
        masses.append(float(fl["mass"].sum()))
    immersed = "eta_f" in record.values
    rho_f = record.values["rho_f"] if immersed and plan.includes("buoyancy") else 0.0
    prof = incline_profiles(run, n_blocks=min(5, len(files)), rho_f=rho_f)
    extra = {}
    if immersed:
        from analysis.cfddem import fluid_layers
        from analysis.incline import grain_fluid_shear, immersed_balance
        case = record.values["case"]
        layers = fluid_layers(case, record.summary["cells"], record.values["lid"], record.values["rho_f"],
                              t_from=record.values["sample_start"])
        layers.to_csv(run / "fluid_layers.csv", index=False)
        shares = grain_fluid_shear(run, prof.profile["z"].to_numpy(), rho_f)
        tau_fluid, p_fluid = shares if shares is not None else (None, None)
        extra = immersed_balance(prof, layers, rho_f, record.values["eta_f"], tau_fluid=tau_fluid,
                                 p_fluid=p_fluid)
        extra["fluid_shear_share_note"] = ("the liquid's share of the shear: its forces on the grains "
                                           "above, less buoyancy; mu_bulk is the contacts' alone")
        # the layer's compaction (< 0) or dilation over the window: the flowing grains' mean
        # velocity normal to the base, d(mean z)/dt; a drained steady layer has none
        extra["normal_velocity_m_s"] = prof.info["normal_velocity_m_s"]
        if shares is not None and np.isfinite(extra.get("J_bulk", np.nan)):
            # what part of that share the coupling kernel's own viscosity explains (finding 10)
            from analysis.coupling_kernel import kernel_terms
            extra.update(kernel_terms(run, prof.info["phi_bulk"], extra["J_bulk"], prof.info["mu_bulk"]))
    prof.profile.to_csv(run / "incline_profiles.csv", index=False)
    prof.blocks.to_csv(run / "incline_blocks.csv", index=False)
    flow = read_flow(run / "flow.txt")
    save_incline_figures(prof, run, flow, title=scene.name)
    info = prof.info
    early = flow[flow["t"] <= 0.25 * flow["t"].max()]
    if not record.summary["steady"]:
        log(f"  WARNING: not steady within run.end_time = {s['run']['end_time']:g} s "
            f"(tolerance {s['run']['steady_tolerance']:g}); sampled anyway")
    return {
        "angle_deg": float(s["incline"]["angle_deg"]), "tan_theta": info["tan_theta"],
        "n_particles": counts[0], "grains_lost": record.values["n_inserted"] - counts[-1],
        "mass_relative_change": abs(masses[-1] - masses[0]) / masses[0],
        # stopped: the layer came to rest (theta below theta_stop(h)); the surface creeps slower
        # than 1 % of sqrt(g d)
        "stopped": bool(float(flow["vx_mean"].iloc[-1]) < 0.01 * (G * d) ** 0.5),
        "n_frames": info["n_frames"], "vx_mean_final": float(flow["vx_mean"].iloc[-1]),
        "vx_mean_early": float(early["vx_mean"].mean()) if len(early) else float("nan"),
        "flow_depth_d": info["flow_depth_d"], "z_base_m": info["z_base"], "surface_m": info["surface"],
        "mu_bulk": info["mu_bulk"], "mu_bulk_std": info["mu_bulk_std"], "mu_error": info["mu_error"],
        "mu_within_3_percent": bool(abs(info["mu_error"]) < 0.03),
        "mu_inv_bulk": info["mu_inv_bulk"], "mu_pairdump_bulk": info["mu_pairdump_bulk"],
        "stress_source": info["stress_source"], "I_bulk": info["I_bulk"], "phi_bulk": info["phi_bulk"],
        "u_surface": info["u_surface"], "weight_ratio": info["weight_ratio"], "bagnold": info["bagnold"],
        "bulk_z_m": [info["bulk_z_lo"], info["bulk_z_hi"]], "grain_diameter_m": d, **extra}


_ANALYSES = {"grains": _analyse_grains, "foam": _analyse_foam, "mixture": _analyse_mixture,
             "incline": _analyse_incline}
