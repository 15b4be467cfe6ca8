"""The continuum's numerical knobs against their cost (``make continuum-numerics``).

    python -m studies.continuum_numerics [knobs] [ambient] [cost] [figures] [tables]

(default: knobs, cost, figures, tables; ``ambient`` and ``projection`` run only when named;
``make continuum-numerics`` runs knobs, projection, cost, figures, tables)

* ``knobs``: the continuum default scene (continuum_reference/scenes/default.yaml, 1 rank) at the
  reference numerics (Co 0.2, 3 outer x 6 pressure correctors, momentum predictor, p_rgh to 1e-8;
  ``slumplab.engines.continuum.REFERENCE_NUMERICS``), one run with every knob one step finer, and
  each knob relaxed in turn (the ladder :data:`LADDER`) -> docs/data/continuum_numerics.csv:
  runout, height, duration, their errors against the reference, wall time, time steps, p_rgh
  iterations per step, and whether the run passes the 2 % criterion (docs/accuracy-cost.md).
* ``ambient``: the ambient (air) Courant number and, with it, fewer pressure correctors and the
  viscosity cap (:data:`AMBIENT_LADDER`), each against the reference and the default run again in
  the same study run -> docs/data/continuum_ambient_courant.csv (criterion and predictions in
  docs/accuracy-cost.md, written before these runs).
* ``projection``: the incremental projection (1 outer x 1 projection), the p_rgh solver and the
  ambient (void) density (:data:`PROJECTION_LADDER`), against the reference and the old default in
  the same study run -> docs/data/continuum_projection.csv (criterion, default rule and
  predictions in docs/accuracy-cost.md, written before these runs).
* ``cost``: the scene's defaults (``fidelity.*`` of slumplab/scene.py) for the continuum and
  ``make run``'s DEM scene (dem_cases/scenes/default.yaml, 1 rank), one after the other in the
  same study run -> docs/data/continuum_cost.csv (core-seconds, runout, height).
* ``figures``: docs/figures/continuum_numerics.png (error against wall time, per knob);
  ``tables``: the markdown of both tables.

Every run is a run folder under runs/continuum-numerics/ (finished ones are reused; ``--redo``
reruns them, which the wall times of ``cost`` need on a quiet machine).
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

from slumplab.engines.continuum import REFERENCE_NUMERICS, Rheology
from slumplab.run import run_scene
from slumplab.scene import DEFAULTS, parse_yaml, scene_from_dict
from studies._study import DOCS_DATA, DOCS_FIGURES, REPO, RUNS, run_stages

OUT = RUNS / "continuum-numerics"
SCENE = REPO / "continuum_reference" / "scenes" / "default.yaml"
DEM_SCENE = REPO / "dem_cases" / "scenes" / "default.yaml"
TABLE = DOCS_DATA / "continuum_numerics.csv"
AMBIENT_TABLE = DOCS_DATA / "continuum_ambient_courant.csv"
COST = DOCS_DATA / "continuum_cost.csv"
#: the pre-registered criterion (docs/accuracy-cost.md): runout and height within 2 % of the reference
TOLERANCE = 0.02

#: the reference numerics (REFERENCE_NUMERICS, the old default), as fidelity keys
_R = REFERENCE_NUMERICS
REFERENCE = {"courant_number": _R.max_courant, "interface_courant_number": _R.max_alpha_courant,
             "outer_correctors": _R.outer_correctors, "pressure_correctors": _R.pressure_correctors,
             "momentum_predictor": _R.momentum_predictor, "pressure_tolerance": _R.pressure_tolerance,
             "pressure_coupling": _R.pressure_coupling,
             "eta_max_factor": DEFAULTS["fidelity"]["eta_max_factor"],
             "eta_min_factor": Rheology.eta_min_coeff,
             "cells_across_length": DEFAULTS["fidelity"]["cells_across_length"],
             "ambient_courant_number": _R.max_ambient_courant, "max_time_step": _R.max_time_step,
             "pressure_solver": _R.pressure_solver, "ambient_density": _R.ambient_density}
#: every knob one step finer than the reference: its own convergence
FINER = {**REFERENCE, "courant_number": 0.1, "outer_correctors": 4, "pressure_correctors": 8,
         "pressure_tolerance": 1e-10}
#: The knob ladder: (run name, knob, the fidelity keys changed from the reference).  The Courant
#: number first (it sets the number of steps); the other knobs at Co 1, the largest the explicit
#: alpha advection allows, and then at the cheapest combination found.
CO1 = {"courant_number": 1.0}
CO05 = {"courant_number": 0.5}
#: the cheapest setting that passed one knob at a time: Co 1 at the reference correctors (composed
#: after those runs: at Co 1 fewer outer (2) or pressure (1-3) correctors, and p_rgh tolerances of
#: 1e-6 and 1e-5, blew up; no momentum predictor moved the height by 5 %)
CHEAP = dict(CO1)
LADDER: list[tuple[str, str, dict]] = [
    ("reference", "reference", {}),
    ("co0.5", "courant_number", CO05),
    ("co1", "courant_number", CO1),
    ("co1_alpha0.5", "interface_courant_number", {**CO1, "interface_courant_number": 0.5}),
    ("co1_outer2", "outer_correctors", {**CO1, "outer_correctors": 2}),
    ("co1_outer1", "outer_correctors", {**CO1, "outer_correctors": 1}),
    ("co0.5_outer2", "outer_correctors", {**CO05, "outer_correctors": 2}),
    ("co0.5_outer1", "outer_correctors", {**CO05, "outer_correctors": 1}),
    ("co1_corr3", "pressure_correctors", {**CO1, "pressure_correctors": 3}),
    ("co1_corr2", "pressure_correctors", {**CO1, "pressure_correctors": 2}),
    ("co1_corr1", "pressure_correctors", {**CO1, "pressure_correctors": 1}),
    ("co1_nopred", "momentum_predictor", {**CO1, "momentum_predictor": False}),
    ("co1_tol1e-6", "pressure_tolerance", {**CO1, "pressure_tolerance": 1e-6}),
    ("co1_tol1e-5", "pressure_tolerance", {**CO1, "pressure_tolerance": 1e-5}),
    ("co1_tol1e-7", "pressure_tolerance", {**CO1, "pressure_tolerance": 1e-7}),
    ("co1_cap1e2", "eta_max_factor", {**CHEAP, "eta_max_factor": 100.0}),
    ("co1_cap1e2_corr3", "eta_max_factor", {**CHEAP, "eta_max_factor": 100.0, "pressure_correctors": 3}),
    ("co1_cap1e4", "eta_max_factor", {**CHEAP, "eta_max_factor": 10000.0}),
    ("co1_floor0.1", "eta_min_factor", {**CHEAP, "eta_min_factor": 0.1}),
    ("co1_floor10", "eta_min_factor", {**CHEAP, "eta_min_factor": 10.0}),
    ("co1_mesh10", "cells_across_length", {**CHEAP, "cells_across_length": 10}),
    # Co 0.5: are the cap and floor changes that blew up at Co 1 stable here?
    ("co0.5_cap1e2", "eta_max_factor", {**CO05, "eta_max_factor": 100.0}),
    ("co0.5_cap1e4", "eta_max_factor", {**CO05, "eta_max_factor": 10000.0}),
    ("co0.5_floor0.1", "eta_min_factor", {**CO05, "eta_min_factor": 0.1}),
    # the SIMPLEC ("consistent") pressure corrector, at the default Co 0.5: the same fixed point
    # as PISO (3 x 6), and is it stable and accurate with far fewer correctors?
    ("co0.5_simplec", "pressure_coupling", {**CO05, "pressure_coupling": "simplec"}),
    ("co0.5_simplec_1x1", "pressure_coupling", {**CO05, "pressure_coupling": "simplec",
                                                "outer_correctors": 1, "pressure_correctors": 1}),
    ("co0.5_simplec_1x2", "pressure_coupling", {**CO05, "pressure_coupling": "simplec",
                                                "outer_correctors": 1, "pressure_correctors": 2}),
    ("co0.5_simplec_2x1", "pressure_coupling", {**CO05, "pressure_coupling": "simplec",
                                                "outer_correctors": 2, "pressure_correctors": 1}),
    ("co0.5_simplec_2x2", "pressure_coupling", {**CO05, "pressure_coupling": "simplec",
                                                "outer_correctors": 2, "pressure_correctors": 2}),
    ("finer", "all finer", FINER),           # last: about 4x the reference's cost
]


#: The ambient Courant number (pre-registered in docs/accuracy-cost.md before these runs):
#: (run name, the fidelity keys changed from the reference).  The ambient rows cap the step at
#: 2.5 ms, the step the air set in the default run once the pile was at rest: without it the
#: step grew to 5 ms there and the run blew up (hand screening, stated in the doc).
_D = {"courant_number": 0.5}           # the default numerics when the stage was run
_A = {**_D, "max_time_step": 0.0025}
AMBIENT_LADDER: list[tuple[str, dict]] = [
    ("reference", {}),
    ("old_default", _D),
    ("amb2", {**_A, "ambient_courant_number": 2.0}),
    ("amb5", {**_A, "ambient_courant_number": 5.0}),
    ("amb10", {**_A, "ambient_courant_number": 10.0}),
    ("amb5_3x3", {**_A, "ambient_courant_number": 5.0, "pressure_correctors": 3}),
    ("amb10_3x3", {**_A, "ambient_courant_number": 10.0, "pressure_correctors": 3}),
    ("amb5_3x3_step5ms", {**_D, "ambient_courant_number": 5.0, "pressure_correctors": 3}),
    ("amb5_3x3_cap1e2", {**_D, "ambient_courant_number": 5.0, "pressure_correctors": 3,
                         "eta_max_factor": 100.0}),
    ("amb10_3x3_cap1e2", {**_D, "ambient_courant_number": 10.0, "pressure_correctors": 3,
                          "eta_max_factor": 100.0}),
]
#: each candidate's neighbour: the same run at twice the ambient Courant number
AMBIENT_NEIGHBOUR = {"amb5": "amb10", "amb5_3x3": "amb10_3x3", "amb5_3x3_cap1e2": "amb10_3x3_cap1e2"}

#: The incremental projection (pre-registered in docs/accuracy-cost.md before these runs): (run
#: name, the fidelity keys changed from the reference).  The projection is 1 outer x 1
#: projection; "rhoa12" is the ambient (void) phase at 10 x air's density.
_P = {"pressure_coupling": "projection", "outer_correctors": 1, "pressure_correctors": 1}
_G = {**_P, "pressure_solver": "gamg"}
_GA = {**_G, "ambient_density": 12.04}
PROJECTION_LADDER: list[tuple[str, dict]] = [
    ("reference", {}),
    ("old_default", _D),
    ("piso_co0.5_rhoa12", {**_D, "ambient_density": 12.04}),
    ("pj_co0.5", {**_P, "courant_number": 0.5}),
    ("pj_co1", {**_P, "courant_number": 1.0}),
    ("pj_co0.5_gamg", {**_G, "courant_number": 0.5}),
    ("pj_co1_gamg", {**_G, "courant_number": 1.0}),
    ("pj_co0.5_gamg_rhoa12", {**_GA, "courant_number": 0.5}),
    ("pj_co1_gamg_rhoa12", {**_GA, "courant_number": 1.0}),
    ("pj_co0.25_gamg_rhoa12", {**_GA, "courant_number": 0.25}),
    ("pj_co1_gamg_rhoa12_cap1e2", {**_GA, "courant_number": 1.0, "eta_max_factor": 100.0}),
    ("pj_co1_gamg_rhoa12_cap1e4", {**_GA, "courant_number": 1.0, "eta_max_factor": 10000.0}),
    ("pj_co1_gamg_rhoa12_floor0.1", {**_GA, "courant_number": 1.0, "eta_min_factor": 0.1}),
    ("pj_co1_gamg_rhoa12_outer2", {**_GA, "courant_number": 1.0, "outer_correctors": 2}),
    # second stage (registered after the rows above, docs/accuracy-cost.md): the hard-case rows of
    # the candidate the first stage left (Co 1, PCG, air), a round-off perturbation of it (the
    # front's cell-level scatter), and both couplings on 40 cells (information, not the rule)
    ("pj_co1_cap1e2", {**_P, "courant_number": 1.0, "eta_max_factor": 100.0}),
    ("pj_co1_cap1e4", {**_P, "courant_number": 1.0, "eta_max_factor": 10000.0}),
    ("pj_co1_floor0.1", {**_P, "courant_number": 1.0, "eta_min_factor": 0.1}),
    ("pj_co1_tol1e-9", {**_P, "courant_number": 1.0, "pressure_tolerance": 1e-9}),
    ("pj_co1_mesh40", {**_P, "courant_number": 1.0, "cells_across_length": 40}),
    ("old_default_mesh40", {**_D, "cells_across_length": 40}),
]
#: each candidate's neighbour at half its Courant number, and its hard-case rows
PROJECTION_NEIGHBOUR = {"pj_co1": "pj_co0.5", "pj_co1_gamg": "pj_co0.5_gamg",
                        "pj_co1_gamg_rhoa12": "pj_co0.5_gamg_rhoa12",
                        "pj_co0.5_gamg_rhoa12": "pj_co0.25_gamg_rhoa12"}
PROJECTION_HARD = {"pj_co1_gamg_rhoa12": ("pj_co1_gamg_rhoa12_cap1e2", "pj_co1_gamg_rhoa12_cap1e4",
                                          "pj_co1_gamg_rhoa12_floor0.1"),
                   "pj_co1": ("pj_co1_cap1e2", "pj_co1_cap1e4", "pj_co1_floor0.1")}
#: rows that inform but are not candidates (another mesh: their errors are not knob errors; a
#: round-off perturbation)
PROJECTION_INFO = ("pj_co1_mesh40", "old_default_mesh40", "pj_co1_tol1e-9")
PROJECTION_TABLE = DOCS_DATA / "continuum_projection.csv"


def scene_with(fidelity: dict, name: str) -> dict:
    """The continuum default scene with ``fidelity`` keys set."""
    sc = parse_yaml(SCENE.read_text())
    sc["name"] = f"continuum-numerics-{name}"
    sc["fidelity"] = {**sc.get("fidelity", {}), **fidelity}
    return sc


def _solver_counts(folder: Path) -> dict:
    """Time steps and p_rgh iterations per step from the solver log."""
    log = folder / "case" / "log.slumpMuIFoam"
    if not log.is_file():
        return {"time_steps": np.nan, "p_iterations_per_step": np.nan, "solver_cpu_s": np.nan}
    text = log.read_text(errors="replace")
    steps = len(re.findall(r"^Time = ", text, flags=re.M))
    its = [int(m) for m in re.findall(r"Solving for p_rgh.*No Iterations (\d+)", text)]
    # boundedness of the explicit alpha advection, over the whole run
    bounds = re.findall(r"Min\(alpha.granular\) = (\S+)\s+Max\(alpha.granular\) = (\S+)", text)
    # the Courant numbers the steps reached (the write-time adjustment of adjustableRunTime can
    # lengthen a step by up to half past the limit)
    co = [float(c) for c in re.findall(r"^Courant Number mean: \S+ max: (\S+)", text, flags=re.M)]
    amb = [float(c) for c in re.findall(r"^Granular Courant Number max: \S+\s+ambient: (\S+)", text, flags=re.M)]
    gran = [float(c) for c in re.findall(r"^Granular Courant Number max: (\S+)", text, flags=re.M)]
    # OpenFOAM's ExecutionTime is the process's CPU time: on a shared machine it measures the
    # cost far better than the wall time
    cpu = re.findall(r"^ExecutionTime = ([0-9.eE+-]+) s", text, flags=re.M)
    return {"time_steps": steps, "p_iterations_per_step": sum(its) / max(steps, 1),
            "solver_cpu_s": float(cpu[-1]) if cpu else np.nan,
            "alpha_min": min((float(a) for a, _ in bounds), default=np.nan),
            "alpha_max": max((float(b) for _, b in bounds), default=np.nan),
            "courant_max": max(co, default=np.nan), "granular_courant_max": max(gran, default=np.nan),
            "ambient_courant_max": max(amb, default=np.nan),
            "ambient_courant_mean": float(np.mean(amb)) if amb else np.nan}


def _with_kept(d: pd.DataFrame, kept: list[dict]) -> pd.DataFrame:
    """This study run's rows (errors against its own reference) and the committed rows kept from
    another study run (their errors against theirs, unchanged).  Each row names its reference in
    ``reference_run``; when both have one, this run's is ``reference_rerun``."""
    d = d.copy()
    d["reference_run"] = "reference"
    if not kept:
        return d
    k = pd.DataFrame(kept)
    if "reference_run" not in k:
        k["reference_run"] = "reference"
    if (k.run == "reference").any():
        d.loc[d.run == "reference", "run"] = "reference_rerun"
        d["reference_run"] = "reference_rerun"
    return pd.concat([k, d], ignore_index=True)


def _skipped(a, name: str, folder: Path, committed: dict, always: tuple) -> tuple[bool, dict | None]:
    """``--only``: whether a ladder skips run ``name`` (not named, not one of the ``always``
    baselines, not finished on this machine), and then its committed row (run elsewhere) or None."""
    finished = (folder / "DONE").is_file() or (folder / "FAILED").is_file()
    if a.only and name not in a.only and name not in always and not finished:
        return True, committed.get(name)
    return False, None


def _committed_rows(table: Path) -> dict[str, dict]:
    """The rows of a committed table by run name: ``--only`` keeps the rows whose run folders
    are not on this machine (they were run in another session)."""
    if not table.is_file():
        return {}
    return {r["run"]: r for r in pd.read_csv(table).to_dict("records")}


def run_one(sc: dict, folder: Path, redo: bool) -> dict:
    """One run folder (reused when finished unless ``redo``); its summary, or for a run the
    solver stopped (the flow blew up) ``{"failed": message}``, remembered in ``FAILED``."""
    from slumplab.backends.openfoam import FoamError

    failed = folder / "FAILED"
    if not redo:
        if (folder / "DONE").is_file():
            return json.loads((folder / "summary.json").read_text())
        if failed.is_file():
            return {"failed": failed.read_text().strip()}
    try:
        return run_scene(scene_from_dict(sc), folder, nprocs=1, force=True)
    except FoamError as exc:
        m = re.search(r"no longer finite \(max \|U\| = ([0-9.eE+-]+) m/s.*?at t = ([0-9.eE+-]+) s", str(exc))
        msg = (f"blew up at t = {float(m.group(2)):.3g} s (max |U| {float(m.group(1)):.3g} m/s)" if m
               else str(exc).splitlines()[0][:200])
        failed.write_text(msg + "\n")
        return {"failed": msg}


_NAN_ROW = {"runout_normalized": np.nan, "final_height_normalized": np.nan, "duration_s": np.nan,
            "at_rest": False, "kinetic_energy_final_J": np.nan, "kinetic_energy_peak_J": np.nan,
            "wall_time_s": np.nan, "solver_time_s": np.nan}


def knobs(a) -> pd.DataFrame:
    """The ladder, run in order; the table is rewritten after every run (a killed study loses
    nothing that finished), ``--only`` runs a subset of the ladder's names (the other runs that
    have finished stay in the table)."""
    rows, kept = [], []
    committed = _committed_rows(TABLE)
    for name, knob, change in LADDER:
        folder = OUT / name
        skip, row = _skipped(a, name, folder, committed, ("reference",))
        if skip:
            kept += [row] if row else []
            continue
        if a.only and name == "reference" and name in committed:
            kept.append(committed[name])   # the kept rows' reference; this run's is reference_rerun
        fid = {**REFERENCE, **change}
        s = run_one(scene_with(fid, name), folder, a.redo)
        status = s.get("failed", "finished")
        s = {**_NAN_ROW, **s}
        rows.append({"run": name, "knob": knob, **{k: fid[k] for k in REFERENCE}, "status": status,
                     "runout": s["runout_normalized"], "height": s["final_height_normalized"],
                     "duration_s": s["duration_s"], "at_rest": s["at_rest"],
                     "ke_final_over_peak": s["kinetic_energy_final_J"] / s["kinetic_energy_peak_J"],
                     "wall_time_s": s["wall_time_s"], "solver_time_s": s["solver_time_s"],
                     **_solver_counts(folder)})
        print(f"  {name:16s} {status}: runout {s['runout_normalized']:.4f} height "
              f"{s['final_height_normalized']:.4f} wall {s['wall_time_s']:.1f} s", flush=True)
        d = _with_kept(_errors(pd.DataFrame(rows)), kept)
        TABLE.parent.mkdir(parents=True, exist_ok=True)
        d.to_csv(TABLE, index=False)
    print(f"wrote {TABLE}")
    return d


def ambient(a) -> pd.DataFrame:
    """The ambient Courant ladder, with its own reference and default in the same study run
    (runs/continuum-numerics/ambient/); the table is rewritten after every run."""
    rows = []
    committed = _committed_rows(AMBIENT_TABLE)
    for name, change in AMBIENT_LADDER:
        folder = OUT / "ambient" / name
        skip, row = _skipped(a, name, folder, committed, ("reference", "old_default"))
        if skip:
            rows += [row] if row else []
            continue
        fid = {**REFERENCE, **change}
        s = {**_NAN_ROW, **run_one(scene_with(fid, f"ambient-{name}"), folder, a.redo)}
        status = s.get("failed", "finished")
        rows.append({"run": name, **{k: fid[k] for k in REFERENCE}, "status": status,
                     "runout": s["runout_normalized"], "height": s["final_height_normalized"],
                     "duration_s": s["duration_s"], "wall_time_s": s["wall_time_s"],
                     **_solver_counts(folder)})
        print(f"  {name:18s} {status}: runout {s['runout_normalized']:.4f} height "
              f"{s['final_height_normalized']:.4f} CPU {rows[-1]['solver_cpu_s']:.1f} s", flush=True)
        d = _errors(pd.DataFrame(rows))
        if (d.run == "old_default").any():
            d["cpu_ratio_default"] = d["solver_cpu_s"] / d.loc[d.run == "old_default", "solver_cpu_s"].iloc[0]
        else:
            d["cpu_ratio_default"] = np.nan
        ok = dict(zip(d.run, d.passes))
        d["neighbour_passes"] = [ok.get(AMBIENT_NEIGHBOUR.get(r), np.nan) if r in AMBIENT_NEIGHBOUR
                                 else np.nan for r in d.run]
        AMBIENT_TABLE.parent.mkdir(parents=True, exist_ok=True)
        d.to_csv(AMBIENT_TABLE, index=False)
    print(f"wrote {AMBIENT_TABLE}")
    return d


def _height_at(folder: Path, t: float, L0: float) -> float:
    """The back-wall height (the pile's highest point) over L0 at the frame nearest ``t``."""
    ts = pd.read_csv(folder / "timeseries.csv")
    return float(ts["wall_height"].iloc[(ts["t"] - t).abs().argmin()]) / L0


def projection(a) -> pd.DataFrame:
    """The incremental projection ladder with its own reference and old default in the same study
    run (runs/continuum-numerics/projection/); the criterion of docs/accuracy-cost.md: runout at the
    end time and the back-wall height at the reference's first time at rest, each within 2 %.
    The table is rewritten after every run."""
    L0 = float(parse_yaml(SCENE.read_text())["column"]["length"])
    rows, t_rest = [], None
    committed = _committed_rows(PROJECTION_TABLE)
    for name, change in PROJECTION_LADDER:
        folder = OUT / "projection" / name
        skip, row = _skipped(a, name, folder, committed, ("reference", "old_default"))
        if skip:
            rows += [row] if row else []
            continue
        fid = {**REFERENCE, **change}
        s = {**_NAN_ROW, **run_one(scene_with(fid, f"projection-{name}"), folder, a.redo)}
        status = s.get("failed", "finished")
        if name == "reference":
            t_rest = float(s["time_at_rest_s"])
        rows.append({"run": name, **{k: fid[k] for k in REFERENCE},
                     "status": status,
                     "runout": s["runout_normalized"], "height": s["final_height_normalized"],
                     "height_at_rest": _height_at(folder, t_rest, L0) if status == "finished" else np.nan,
                     "t_rest_reference_s": t_rest, "time_at_rest_s": s.get("time_at_rest_s", np.nan),
                     "ke_final_over_peak": s["kinetic_energy_final_J"] / s["kinetic_energy_peak_J"],
                     "duration_s": s["duration_s"], "wall_time_s": s["wall_time_s"],
                     **_solver_counts(folder)})
        print(f"  {name:28s} {status}: runout {s['runout_normalized']:.4f} height at rest "
              f"{rows[-1]['height_at_rest']:.4f} CPU {rows[-1]['solver_cpu_s']:.1f} s", flush=True)
        # rows another process of this stage wrote meanwhile (two --only runs at once) stay
        on_disk = _committed_rows(PROJECTION_TABLE)
        names = {r["run"] for r in rows}
        merged = rows + [r for n, r in on_disk.items() if n not in names]
        order = {n: k for k, (n, _) in enumerate(PROJECTION_LADDER)}
        merged.sort(key=lambda r: order.get(r["run"], len(order)))
        d = _projection_criteria(pd.DataFrame(merged))
        PROJECTION_TABLE.parent.mkdir(parents=True, exist_ok=True)
        d.to_csv(PROJECTION_TABLE, index=False)
    print(f"wrote {PROJECTION_TABLE}")
    return d


def _projection_criteria(d: pd.DataFrame) -> pd.DataFrame:
    """Errors against the same-run reference, the candidates and the default rule."""
    ref = d.loc[d.run == "reference"].iloc[0]
    for k in ("runout", "height", "height_at_rest", "duration_s"):
        d[f"{k}_error"] = d[k] / ref[k] - 1.0
    d["cpu_ratio_old_default"] = (d["solver_cpu_s"] / d.loc[d.run == "old_default", "solver_cpu_s"].iloc[0]
                                  if (d.run == "old_default").any() else np.nan)
    d["passes"] = ((d["runout_error"].abs() <= TOLERANCE) & (d["height_at_rest_error"].abs() <= TOLERANCE)
                   & (d["status"] == "finished") & ~d["run"].isin(PROJECTION_INFO))
    ok = dict(zip(d.run, d.passes))
    fin = dict(zip(d.run, d.status == "finished"))
    d["neighbour_passes"] = [ok.get(PROJECTION_NEIGHBOUR[r], False) if r in PROJECTION_NEIGHBOUR else np.nan
                             for r in d.run]
    d["hard_cases_finish"] = [all(fin.get(h, False) for h in PROJECTION_HARD[r]) if r in PROJECTION_HARD
                              else np.nan for r in d.run]
    # the rule: the cheapest candidate whose neighbour passes and whose hard-case rows finish;
    # a candidate without registered neighbour or hard-case rows cannot be judged ("unjudged")
    judged = d["passes"] & d["run"].isin(PROJECTION_NEIGHBOUR) & d["run"].isin(PROJECTION_HARD)
    ok_rule = judged & (d["neighbour_passes"] == True) & (d["hard_cases_finish"] == True)  # noqa: E712
    d["rule"] = np.where(~d["passes"], "fails", np.where(~judged, "unjudged",
                                                         np.where(ok_rule, "qualifies", "fails rule")))
    d["rule"] = d["rule"].where(~d["run"].isin(("reference", "old_default", "piso_co0.5_rhoa12")), "baseline")
    hard = {h for hs in PROJECTION_HARD.values() for h in hs}
    d["rule"] = d["rule"].where(~d["run"].isin(hard), "hard case")
    d["rule"] = d["rule"].where(~d["run"].isin(PROJECTION_INFO), "information")
    if ok_rule.any():
        best = d.loc[ok_rule, "solver_cpu_s"].idxmin()
        d.loc[best, "rule"] = "default"
    return d


def _errors(d: pd.DataFrame) -> pd.DataFrame:
    """Errors against the reference, the wall-time and CPU ratios, and the 2 % criterion (the
    mesh row too is against the reference's 20-cell mesh: the 40-cell mesh at the reference
    numerics is section 3 of docs/validation-continuum.md, 1,600 s)."""
    ref = d.loc[d.run == "reference"].iloc[0]
    for k in ("runout", "height", "duration_s"):
        d[f"{k}_error"] = d[k] / ref[k] - 1.0
    d["wall_ratio"] = d["wall_time_s"] / ref["wall_time_s"]
    d["cpu_ratio"] = d["solver_cpu_s"] / ref["solver_cpu_s"]
    d["passes"] = ((d["runout_error"].abs() <= TOLERANCE) & (d["height_error"].abs() <= TOLERANCE)
                   & (d["status"] == "finished"))
    return d


def cost(a) -> pd.DataFrame:
    """The defaults of both engines on the default column, in the same study run."""
    rows = []
    sc = parse_yaml(SCENE.read_text())
    sc["name"] = "continuum-numerics-default"
    s = run_one(sc, OUT / "cost-continuum", a.redo)
    rows.append({"engine": "continuum", "ranks": 1, "wall_time_s": s["wall_time_s"],
                 "core_s": s["wall_time_s"], "runout": s["runout_normalized"],
                 "height": s["final_height_normalized"], "duration_s": s["duration_s"],
                 "simulated_s": s["simulated_time_s"]})
    dem = parse_yaml(DEM_SCENE.read_text())
    s = run_one(dem, OUT / "cost-dem", a.redo)
    rows.append({"engine": "dem", "ranks": 1, "wall_time_s": s["wall_time_s"],
                 "core_s": s["wall_time_s"], "runout": s["runout_normalized"],
                 "height": s["final_height_normalized"], "duration_s": s["duration_s"],
                 "simulated_s": s["simulated_time_s"]})
    d = pd.DataFrame(rows)
    d["core_s_ratio_dem_over_this"] = d.loc[d.engine == "dem", "core_s"].iloc[0] / d["core_s"]
    d.to_csv(COST, index=False)
    print(f"wrote {COST}")
    return d


#: the DEM default column's runout error at its default resolution, 20 grains across L0, against
#: 28 across (docs/dem-resolution.md: 12 %; 21 % against the extrapolated limit): the accuracy the
#: continuum must match for the cost comparison "at equal runout accuracy" (issue 16)
DEM_RUNOUT_ERROR = 0.12
COST_EQUAL = DOCS_DATA / "continuum_cost_equal_accuracy.csv"


def cost_equal_accuracy(a) -> pd.DataFrame:
    """The cost at equal runout accuracy (registered in docs/accuracy-cost.md before the run): the
    continuum default scene on 10 and 20 cells across L0 and the DEM default scene, one after the
    other in this study run, 1 rank each; each continuum run's runout error is against the 40-cell
    projection run of the projection stage (``pj_co1_mesh40``)."""
    fine = pd.read_csv(PROJECTION_TABLE).set_index("run").loc["pj_co1_mesh40", "runout"]
    rows = []
    for cells in (10, 20):
        sc = parse_yaml(SCENE.read_text())
        sc["name"] = f"continuum-numerics-equal-c{cells}"
        sc["fidelity"] = {**sc.get("fidelity", {}), "cells_across_length": cells}
        s = run_one(sc, OUT / f"cost-equal-continuum-c{cells}", a.redo)
        rows.append({"engine": "continuum", "cells_across_length": cells, "core_s": s["wall_time_s"],
                     "solver_cpu_s": s["solver_time_s"], "runout": s["runout_normalized"],
                     "runout_error": s["runout_normalized"] / fine - 1.0})
    s = run_one(parse_yaml(DEM_SCENE.read_text()), OUT / "cost-equal-dem", a.redo)
    rows.append({"engine": "dem", "cells_across_length": np.nan, "core_s": s["wall_time_s"],
                 "solver_cpu_s": np.nan, "runout": s["runout_normalized"], "runout_error": -DEM_RUNOUT_ERROR})
    d = pd.DataFrame(rows)
    d["dem_core_s_over_this"] = d.loc[d.engine == "dem", "core_s"].iloc[0] / d["core_s"]
    d["at_least_dem_accuracy"] = d["runout_error"].abs() <= DEM_RUNOUT_ERROR
    d.to_csv(COST_EQUAL, index=False)
    print(d.to_string())
    print(f"wrote {COST_EQUAL}")
    return d


def figures(a) -> None:
    from analysis._figures import save_figure
    import matplotlib.pyplot as plt

    d = pd.read_csv(TABLE)

    def draw():
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), sharey=True)
        for ax, k, label in ((axes[0], "runout_error", "runout"), (axes[1], "height_error", "height")):
            for knob, g in d[d.status == "finished"].groupby("knob", sort=False):
                ax.plot(g["cpu_ratio"], 100 * g[k].abs().clip(lower=1e-4), "o", label=knob)
                for _, r in g.iterrows():
                    ax.annotate(r["run"], (r["cpu_ratio"], 100 * max(abs(r[k]), 1e-4)),
                                fontsize=6, xytext=(3, 2), textcoords="offset points")
            bad = d[d.status != "finished"]
            ax.plot(bad["cpu_ratio"], np.full(len(bad), 50.0), "kx", label="blew up (CPU until then)")
            for _, r in bad.iterrows():
                ax.annotate(r["run"], (r["cpu_ratio"], 50.0), fontsize=6, rotation=60,
                            xytext=(2, 3), textcoords="offset points")
            if AMBIENT_TABLE.is_file():      # the ambient stage: its own reference, same run
                amb = pd.read_csv(AMBIENT_TABLE)
                amb = amb[(amb.status == "finished") & (amb.run != "reference")]
                ax.plot(amb["cpu_ratio"], 100 * amb[k].abs().clip(lower=1e-4), "s", mfc="none",
                        color="k", label="ambient stage (2026-12-21, its own reference)")
                for _, r in amb.iterrows():
                    ax.annotate(r["run"], (r["cpu_ratio"], 100 * max(abs(r[k]), 1e-4)),
                                fontsize=6, xytext=(3, -7), textcoords="offset points")
            if PROJECTION_TABLE.is_file():   # the projection stage: its own reference, same run
                pj = pd.read_csv(PROJECTION_TABLE)
                pj = pj[(pj.status == "finished") & (pj.run != "reference") & (pj.cells_across_length == 20)]
                ref_cpu = pd.read_csv(PROJECTION_TABLE).set_index("run").loc["reference", "solver_cpu_s"]
                kp = "runout_error" if k == "runout_error" else "height_at_rest_error"
                x = pj["solver_cpu_s"] / ref_cpu
                ax.plot(x, 100 * pj[kp].abs().clip(lower=1e-4), "D", mfc="none", color="C3",
                        label="projection stage (2026-12-21; height: at first rest)")
                for (_, r), xi in zip(pj.iterrows(), x):
                    ax.annotate(r["run"], (xi, 100 * max(abs(r[kp]), 1e-4)), fontsize=5,
                                color="C3", xytext=(3, 3), textcoords="offset points")
            ax.axhline(100 * TOLERANCE, color="k", ls="--", lw=0.8)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("solver CPU time / the reference's in the same study run (1 core)")
            ax.set_title(f"{label}: |error| against the reference")
        axes[0].set_ylabel("|error| [%]")
        axes[1].legend(fontsize=6, loc="lower left")
        return fig

    print("wrote", save_figure(draw, DOCS_FIGURES / "continuum_numerics.png"))


def tables(a) -> None:
    d = pd.read_csv(TABLE)
    print("| run | knob | Co | outer × corr | pred. | p tol | cap / floor | cells | runout | err | "
          "H∞/L0 | err | duration [s] | CPU [s] | CPU / ref | wall [s] | steps | p its/step | ≤ 2 % |")
    print("|" + "---|" * 19)
    for _, r in d.iterrows():
        if r.status != "finished":
            # a signal is one short word, not the solver's stack trace
            status = "crashed (floating-point exception)" if "exit -8" in r.status else r.status
            res = f"{status} | — | — | — | —"
        else:
            res = (f"{r.runout:.4f} | {100 * r.runout_error:+.2f} % | {r.height:.4f} | "
                   f"{100 * r.height_error:+.2f} %")
        co = f"{r.courant_number:g}" + ("" if pd.isna(r.interface_courant_number)
                                        else f" / {r.interface_courant_number:g}")
        simplec = " SIMPLEC" if r.get("pressure_coupling") == "simplec" else ""
        print(f"| {r.run} | {r.knob} | {co} | {r.outer_correctors} × {r.pressure_correctors}{simplec} | "
              f"{'yes' if r.momentum_predictor else 'no'} | {r.pressure_tolerance:g} | "
              f"{r.eta_max_factor:g} / {r.eta_min_factor:g} | {r.cells_across_length} | "
              f"{res} | {r.duration_s:.3f} | {r.solver_cpu_s:.1f} | "
              f"{r.cpu_ratio:.3f} | {r.wall_time_s:.1f} | "
              f"{r.time_steps:.0f} | {r.p_iterations_per_step:.0f} | {'yes' if r.passes else 'no'} |")
    if AMBIENT_TABLE.is_file():
        m = pd.read_csv(AMBIENT_TABLE)
        print("\n| run | Co / ambient | outer × corr | cap | step cap [ms] | runout | err | H∞/L0 | err | "
              "CPU [s] | CPU / old default | steps | p its/step | α min / max | Co reached: granular / air | ≤ 2 % |")
        print("|" + "---|" * 16)
        for _, r in m.iterrows():
            amb = "—" if pd.isna(r.ambient_courant_number) else f"{r.ambient_courant_number:g}"
            # null: half the scene's output interval (0.01 s)
            step = f"{1e3 * (0.005 if pd.isna(r.max_time_step) else r.max_time_step):g}"
            res = (f"{r.runout:.4f} | {100 * r.runout_error:+.2f} % | {r.height:.4f} | "
                   f"{100 * r.height_error:+.2f} %") if r.status == "finished" else f"{r.status} | — | — | —"
            print(f"| {r.run} | {r.courant_number:g} / {amb} | {r.outer_correctors} × "
                  f"{r.pressure_correctors} | {r.eta_max_factor:g} | {step} | {res} | "
                  f"{r.solver_cpu_s:.1f} | {r.cpu_ratio_default:.3f} | {r.time_steps:.0f} | "
                  f"{r.p_iterations_per_step:.0f} | {r.alpha_min:.3f} / {r.alpha_max:.3f} | "
                  f"{r.granular_courant_max:.2f} / {r.ambient_courant_max:.2f} | "
                  f"{'yes' if r.passes else 'no'} |")
    if PROJECTION_TABLE.is_file():
        m = pd.read_csv(PROJECTION_TABLE)
        print("\n| run | coupling | Co | p solver | ambient [kg/m³] | cells | runout | err | height at rest | err | "
              "H∞/L0 at 1 s | first at rest [s] | KE end / peak | CPU [s] | CPU / old default | steps | "
              "p its/step | ≤ 2 % both | neighbour | hard cases | rule |")
        print("|" + "---|" * 21)
        for _, r in m.iterrows():
            coupling = ("PISO" if r.pressure_coupling == "piso" else r.pressure_coupling) + \
                f" {r.outer_correctors} × {r.pressure_correctors}"
            amb = 1.204 if pd.isna(r.ambient_density) else r.ambient_density
            if r.status == "finished":
                res = (f"{r.runout:.4f} | {100 * r.runout_error:+.2f} % | {r.height_at_rest:.4f} | "
                       f"{100 * r.height_at_rest_error:+.2f} % | {r.height:.4f} | "
                       f"{'never' if pd.isna(r.time_at_rest_s) else f'{r.time_at_rest_s:.2f}'} | "
                       f"{r.ke_final_over_peak:.1e}")
            else:
                status = "crashed (floating-point exception)" if "exit -8" in r.status else r.status
                res = f"{status.replace('|U|', 'U')} | — | — | — | — | — | —"
            flag = lambda v: "—" if pd.isna(v) else ("yes" if v else "no")
            print(f"| {r.run} | {coupling} | {r.courant_number:g} | {r.pressure_solver} | {amb:g} | "
                  f"{r.cells_across_length} | {res} | {r.solver_cpu_s:.1f} | {r.cpu_ratio_old_default:.2f} | "
                  f"{r.time_steps:.0f} | {r.p_iterations_per_step:.0f} | {'yes' if r.passes else 'no'} | "
                  f"{flag(r.neighbour_passes)} | {flag(r.hard_cases_finish)} | {r.rule} |")
    if COST.is_file():
        c = pd.read_csv(COST)
        print("\n| engine | ranks | wall [s] | core-s | runout | H∞/L0 | DEM core-s / this |")
        print("|---|---|---|---|---|---|---|")
        for _, r in c.iterrows():
            print(f"| {r.engine} | {r.ranks} | {r.wall_time_s:.1f} | {r.core_s:.1f} | {r.runout:.3f} | "
                  f"{r.height:.3f} | {r.core_s_ratio_dem_over_this:.1f} |")


STAGES = {"knobs": knobs, "ambient": ambient, "projection": projection, "cost": cost,
          "cost_equal_accuracy": cost_equal_accuracy,
          "figures": figures, "tables": tables}


def _options(p) -> None:
    p.add_argument("--redo", action="store_true", help="rerun finished run folders")
    p.add_argument("--only", nargs="+", metavar="RUN", help="knobs, ambient, projection: only these "
                   "runs of the ladder (and the reference; ambient, projection: and the old default)")


def main(argv=None) -> int:
    return run_stages(__doc__, STAGES, argv, add_arguments=_options,
                      default=("knobs", "cost", "figures", "tables"))


if __name__ == "__main__":
    raise SystemExit(main())
