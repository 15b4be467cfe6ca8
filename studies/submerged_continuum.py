"""Rondon et al. 2011's loose and dense collapses at full scale on the submerged continuum
(``make submerged-continuum``; docs/submerged-continuum.md, issue 13).

    python -m studies.submerged_continuum [runs] [tables] [sensitivity] [cfddem_scale] [figures] [consolidation] [correctors] [convergence] [time_step] [--jobs N] [--meshes 20 25 30]

(default: all but consolidation, correctors, convergence and time_step, in that order; the first two have their own target,
``make submerged-consolidation``, about 1.5 h on 2 cores)

* ``runs``: the scenes continuum_reference/scenes/rondon_{loose,dense}.yaml for each closure of
  :data:`CLOSURES` and each mesh (cells across L0), one run folder each under
  runs/submerged-continuum/ (finished ones are reused; a run whose solver stopped is recorded in
  its ``FAILED`` file and reported, not retried).
* ``tables``: docs/data/submerged_continuum_runs.csv (one row per run), the pre-registered
  targets evaluated on the finest mesh of the default closure
  (docs/data/submerged_continuum_targets.csv), and the committed results of that pair:
  docs/data/submerged_continuum_rondon.json (``loose``, ``dense``: their summaries) and
  docs/data/submerged_continuum_{loose,dense}_pore_pressure.csv (t_s, x_m, p_excess_Pa, every
  5 ms).
* ``sensitivity``: closure A on 20 cells across with one parameter at a time at the ends of its
  measured 68 % interval (the closure file's ``ci``) or, for the permeability law and m_v, the
  alternatives of :data:`SENSITIVITY` -> docs/data/submerged_continuum_sensitivity.csv (runout,
  duration, front at 1 and 3 s, basal p_e extremes; each against the base run).  20 across is
  not mesh-converged (the results section of the doc): the table ranks the parameters, it does
  not give converged values.
* ``cfddem_scale``: the continuum on the CFD-DEM pair's own scenes (2 mm grains in the
  0.3212 Pa s liquid, the pair's measured phi0) against the pair's committed summary
  (docs/data/submerged_contrast.json) -> docs/data/submerged_continuum_cfddem_scale.csv.
* ``consolidation``: closure A with and without the skeleton's loading term (coupled 20 and 30
  across, uncoupled 20, 30 and 40) -> docs/data/submerged_continuum_consolidation.csv, and the
  pre-registered default rule of docs/submerged-continuum.md ("Stability on fine meshes").
* ``correctors``: closure A, coupled and uncoupled, at 3 x 12 pressure correctors on 20, 30 and
  40 across -> docs/data/submerged_continuum_correctors.csv, and the pre-registered default rule
  ("The pressure correctors").
* ``convergence``: the dense pile (coupled) on 40, 50 and 60 across at PISO 3 x 12 and 3 x 20 and
  on the projection (``Ap``) -> docs/data/submerged_continuum_convergence.csv, and the criteria of
  "Mesh convergence of the dense pile" and "The projection on the mixture" in
  docs/submerged-continuum.md (about 1.5 h on one core).
* ``time_step``: the dense pile at 40 across on the projection at Co 0.5, 0.25, 0.125 and on PISO
  3 x 20 at Co 0.5, 0.25 -> docs/data/submerged_continuum_time_step.csv (about 40 min on one core).
* ``figures``: docs/figures/submerged_continuum_fronts.png (front against time on every mesh,
  with Rondon's data) and submerged_continuum_maps.png (φ and p_e of the pair at equal times).
"""
from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from slumplab.run import run_scene
from slumplab.scene import parse_yaml, scene_from_dict
from studies._study import DOCS_DATA, DOCS_FIGURES, REPO, RUNS, run_stages

OUT = RUNS / "submerged-continuum"
SCENES = {s: REPO / "continuum_reference" / "scenes" / f"rondon_{s}.yaml" for s in ("loose", "dense")}
DATA = REPO / "docs" / "data" / "rondon2011"
#: closures (docs/submerged-continuum.md): A the file from grains, B the same with Pailha &
#: Pouliquen 2009's K
CLOSURES = {"A": {}, "B": {"K": 4.09}}
#: the consolidation stage (docs/submerged-continuum.md, "Stability on fine meshes"): closure A
#: with the skeleton's loading term dropped (``Au``) on the meshes first registered, against
#: closure A as it is (coupled) on the meshes where that runs
CONSOLIDATION = {"A": (20, 30), "Au": (20, 30, 40)}
#: variants of closure A: (continuum.immersed keys, fidelity keys)
VARIANTS = {"Au": ({"consolidation": "uncoupled"}, {}),
            "A12": ({}, {"pressure_correctors": 12}),
            "Au12": ({"consolidation": "uncoupled"}, {"pressure_correctors": 12}),
            "A20": ({}, {"pressure_correctors": 20}),
            "Ap": ({}, {"pressure_coupling": "projection"})}
#: the time-step check of the two couplings at 40 across (added after Ap's first two runs were
#: 50 % longer in runout than A20's, before its own runs; docs/submerged-continuum.md): variant ->
#: Courant numbers (0.5 is the variant itself, the others are variants "<name>_co<Co>")
TIME_STEP = {"Ap": (0.5, 0.25, 0.125), "A20": (0.5, 0.25)}


def _time_step_variant(variant: str, co: float) -> str:
    return variant if co == 0.5 else f"{variant}_co{co:g}"


VARIANTS.update({_time_step_variant(c, co): (VARIANTS[c][0], {**VARIANTS[c][1], "courant_number": co})
                 for c, cos in TIME_STEP.items() for co in cos if co != 0.5})
#: the correctors stage (docs/submerged-continuum.md, "The pressure correctors"): 3 x 12 on the
#: three meshes first registered
CORRECTORS = {"A12": (20, 30, 40), "Au12": (20, 30, 40)}
#: the convergence stage (docs/submerged-continuum.md, "Mesh convergence of the dense pile"): the
#: default (coupled, 3 x 12) dense pile on two meshes past 40 across, with 40 rerun as the same-run
#: baseline; the loose pile reaches the tank's end on every mesh, so it is not refined.  A20 (3 x 20, the key's largest)
#: was added after the 3 x 12 runs: 50 across was flagged and 60 diverged (the doc says so)
#: Ap (the incremental projection, 1 x 1) on 40-80 across was added after both, before its runs
#: ("The projection on the mixture"); its 80-across run was stopped after the time-step check
#: showed the coupling unconverged in its step (the doc says so), so Ap's judged pair is missing
#: A12's 60-across run diverged with shrinking steps and was stopped by hand (its FAILED row is
#: kept where its folder is); it is not rerun, since nothing would stop it
CONVERGENCE = {"A12": (40, 50), "A20": (40, 50, 60), "Ap": (40, 50, 60)}
#: the mesh pair each variant's criterion 1 is judged on (fixed before the runs; the other pairs
#: are reported)
JUDGED_PAIR = {"A12": (50, 60), "A20": (50, 60), "Ap": (60, 80)}
#: flags of that stage, fixed before its runs: a run whose basal p_e extreme exceeds this multiple
#: of the 40-across run's, or whose suspended share exceeds SUSPENDED_FLAG, is not converged in its
#: pressure correctors (the 3 x 6 failure at 40 across reached 15 x and 0.14)
CORRECTOR_FLAG, SUSPENDED_FLAG = 2.0, 0.10
#: 20, 30, 40 were registered first; the dense pile diverges at 40 (docs/submerged-continuum.md)
MESHES = (20, 25, 30)
#: the sensitivity runs: (name, continuum.immersed keys, fidelity keys); the closure's 68 %
#: intervals (docs/data/closure_immersed.yaml, ci) for mu_2, J0, phi_m, K; the Beetstra
#: permeability (Carman A = 180) instead of Di Felice's; m_v a decade either side
SENSITIVITY = (
    ("base", {}, {}),
    ("K_low", {"K": 0.1116}, {}), ("K_high", {"K": 1.2431}, {}),
    ("mu_2_low", {"mu_2": 0.5564}, {}), ("mu_2_high", {"mu_2": 0.5862}, {}),
    ("J0_low", {"J0": 0.001658}, {}), ("J0_high", {"J0": 0.002394}, {}),
    ("phi_c_low", {"phi_c": 0.5928}, {}), ("phi_c_high", {"phi_c": 0.5950}, {}),
    ("permeability_carman", {}, {"drag_law": "Beetstra"}),
    ("m_v_low", {"compressibility": 1e-7}, {}), ("m_v_high", {"compressibility": 1e-5}, {}),
)
SENSITIVITY_MESH = 20
#: Rondon et al. 2011 (the issue's targets)
RONDON_RUNOUT = {"loose": 2.53, "dense": 1.02}
#: front-displacement checkpoints [s] of the targets
CHECKPOINTS = {"loose": (1.0,), "dense": (3.0, 6.0)}
#: probes under the column for the sign target [m]
UNDER = (0.01, 0.02, 0.03)
L0 = 0.06


def _scene(state: str, closure: str, n: int) -> dict:
    raw = parse_yaml(SCENES[state].read_text())
    raw["fidelity"]["cells_across_length"] = n
    keys, fid = (CLOSURES[closure], {}) if closure in CLOSURES else VARIANTS[closure]
    if keys:
        raw["continuum"] = {"immersed": dict(keys)}
    raw["fidelity"].update(fid)
    # the runs of this study before 2026-12-21 were made at 3 x 6, the engine's default then
    # (now 3 x 12); they keep it, so that the tables they fill regenerate as quoted (the
    # projection has its own 1 x 1)
    if raw["fidelity"].get("pressure_coupling") != "projection":
        raw["fidelity"].setdefault("pressure_correctors", 6)
    raw["name"] = f"{raw['name']}-{closure}-n{n}"
    return raw


def _folder(state: str, closure: str, n: int) -> Path:
    return OUT / f"{closure}_{state}_n{n}"


def run_one(state: str, closure: str, n: int) -> dict:
    """One run (reused when finished); ``{"failed": message}`` when the solver stopped."""
    from slumplab.backends.openfoam import FoamError

    folder = _folder(state, closure, n)
    if (folder / "DONE").is_file():
        return json.loads((folder / "summary.json").read_text())
    if (folder / "FAILED").is_file():
        return {"failed": (folder / "FAILED").read_text().strip()}
    try:
        return run_scene(scene_from_dict(_scene(state, closure, n)), folder, nprocs=1, force=True)
    except FoamError as exc:
        msg = str(exc).splitlines()[0][:300]
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "FAILED").write_text(msg + "\n")
        return {"failed": msg}


def _sensitivity_folder(state: str, name: str) -> Path:
    return OUT / "sensitivity" / f"{state}_{name}"


def run_sensitivity(state: str, name: str, imm: dict, fid: dict) -> dict:
    from slumplab.backends.openfoam import FoamError

    folder = _sensitivity_folder(state, name)
    if (folder / "DONE").is_file():
        return json.loads((folder / "summary.json").read_text())
    raw = _scene(state, "A", SENSITIVITY_MESH)
    raw["name"] += f"-{name}"
    raw["fidelity"].update(fid)
    if imm:
        raw["continuum"] = {"immersed": dict(imm)}
    try:
        return run_scene(scene_from_dict(raw), folder, nprocs=1, force=True)
    except FoamError as exc:
        return {"failed": str(exc).splitlines()[0][:300]}


def stage_sensitivity(a) -> None:
    todo = [(s, n, imm, fid) for n, imm, fid in SENSITIVITY for s in SCENES]
    with ThreadPoolExecutor(max(1, a.jobs)) as ex:
        res = list(ex.map(lambda t: run_sensitivity(*t), todo))
    rows = []
    for (s, n, imm, fid), r in zip(todo, res):
        row = {"state": s, "run": n, "change": json.dumps({**imm, **fid})}
        if "failed" in r:
            rows.append({**row, "failed": r["failed"]})
            continue
        ser = pd.read_csv(_sensitivity_folder(s, n) / "timeseries.csv")
        row.update({"runout": r["runout_normalized"], "duration_s": r["duration_s"],
                    "front_disp_1s_cm": 100 * (np.interp(1.0, ser["t"], ser["front"]) - L0),
                    "front_disp_3s_cm": 100 * (np.interp(3.0, ser["t"], ser["front"]) - L0),
                    "basal_pe_max_Pa": max(r["basal_pressure"]["max_Pa"][:3]),
                    "basal_pe_min_Pa": min(r["basal_pressure"]["min_Pa"][:3]),
                    "suspended_fraction_max": r["suspended_fraction_max"], "failed": ""})
        rows.append(row)
    df = pd.DataFrame(rows)
    for s in SCENES:
        base = df[(df.state == s) & (df.run == "base")].iloc[0]
        for k in ("runout", "duration_s", "front_disp_1s_cm", "front_disp_3s_cm"):
            df.loc[df.state == s, f"{k}_change"] = df.loc[df.state == s, k] / base[k] - 1
    df.to_csv(DOCS_DATA / "submerged_continuum_sensitivity.csv", index=False, float_format="%.4g")
    print(df.to_string(index=False))


CFDDEM_SCENES = {s: REPO / "cfddem_cases" / "scenes" / f"rondon_{s}.yaml" for s in ("loose", "dense")}
CONTRAST = DOCS_DATA / "submerged_contrast.json"


def run_cfddem_scale(state: str) -> dict:
    from slumplab.backends.openfoam import FoamError

    folder = OUT / "cfddem-scale" / state
    if (folder / "DONE").is_file():
        return json.loads((folder / "summary.json").read_text())
    ref = json.loads(CONTRAST.read_text())[state]
    raw = parse_yaml(CFDDEM_SCENES[state].read_text())
    raw.update(engine="continuum", name=raw["name"] + "-continuum")
    raw["packing"] = {"volume_fraction": round(ref["phi0"], 4)}
    raw["fidelity"] = {"cells_across_length": SENSITIVITY_MESH, "drag_law": raw["fidelity"]["drag_law"],
                       "pressure_correctors": 6}    # as quoted (3 x 6, the default before 2026-12-21)
    raw["run"]["output_interval"] = 0.1
    try:
        return run_scene(scene_from_dict(raw), folder, nprocs=1, force=True)
    except FoamError as exc:
        return {"failed": str(exc).splitlines()[0][:300]}


def stage_cfddem_scale(a) -> None:
    ref = json.loads(CONTRAST.read_text())
    with ThreadPoolExecutor(max(1, a.jobs)) as ex:
        res = dict(zip(SCENES, ex.map(run_cfddem_scale, SCENES)))
    rows = []
    for s, r in res.items():
        c = ref[s]
        if "failed" in r:
            rows.append({"state": s, "failed": r["failed"]})
            continue
        pp = pd.read_csv(OUT / "cfddem-scale" / s / "pore_pressure.csv")
        w0, w1 = c["start_window_s"]
        start = float(pp[(pp["x_m"] <= 0.0451) & (pp["t_s"] >= w0) & (pp["t_s"] <= w1)]["p_excess_Pa"].mean())
        row = {"state": s, "runout": r["runout_normalized"], "runout_cfddem": c["runout_normalized"],
               "duration_s": r["duration_s"], "t95_cfddem_s": c["t95_s"],
               "start_pe_Pa": start, "start_pe_cfddem_Pa": c["start_mean_under_column_Pa"],
               "suspended_fraction_max": r["suspended_fraction_max"], "solver_time_s": r["solver_time_s"],
               "failed": ""}
        row["runout_met"] = abs(row["runout"] / row["runout_cfddem"] - 1) <= 0.2
        row["duration_met"] = abs(row["duration_s"] / row["t95_cfddem_s"] - 1) <= 0.3
        ratio = row["start_pe_Pa"] / row["start_pe_cfddem_Pa"]
        row["start_pe_met"] = 0.5 <= ratio <= 2.0
        rows.append(row)
    df = pd.DataFrame(rows)
    df.to_csv(DOCS_DATA / "submerged_continuum_cfddem_scale.csv", index=False, float_format="%.4g")
    print(df.to_string(index=False))


def stage_consolidation(a) -> None:
    """Closure A coupled (20, 30 across) and uncoupled (20, 30, 40) -> one row per run in
    docs/data/submerged_continuum_consolidation.csv, and the pre-registered default rule
    (criterion 4) evaluated on it."""
    todo = [(s, c, n) for c, ns in CONSOLIDATION.items() for n in sorted(ns, reverse=True) for s in SCENES]
    todo.sort(key=lambda t: -t[2])
    with ThreadPoolExecutor(max(1, a.jobs)) as ex:
        res = list(ex.map(lambda t: run_one(*t), todo))
    rows = []
    for (s, c, n), r in zip(todo, res):
        row = {"variant": c, "consolidation": "uncoupled" if c == "Au" else "coupled", "state": s,
               "cells_across_length": n}
        if "failed" in r:
            rows.append({**row, "failed": r["failed"]})
            continue
        ser = _series(s, c, n)
        row.update({"runout": r["runout_normalized"], "duration_s": r["duration_s"],
                    "basal_pe_max_Pa": max(r["basal_pressure"]["max_Pa"][:3]),
                    "basal_pe_min_Pa": min(r["basal_pressure"]["min_Pa"][:3]),
                    "suspended_fraction_max": r["suspended_fraction_max"],
                    "solver_time_s": r["solver_time_s"], "failed": ""})
        for t in (1.0, 3.0, 6.0):
            row[f"front_disp_{t:g}s_cm"] = 100 * (np.interp(t, ser["t"], ser["front"]) - L0)
        rows.append(row)
    df = pd.DataFrame(rows).sort_values(["state", "variant", "cells_across_length"])
    df.to_csv(DOCS_DATA / "submerged_continuum_consolidation.csv", index=False, float_format="%.5g")
    print(df.to_string(index=False))
    # criterion 4: the largest relative change from dropping the loading term, per pile and mesh,
    # against max(10 %, the coupled runs' own change from 20 to 30 across)
    keys = {"loose": ["front_disp_1s_cm", "basal_pe_max_Pa", "basal_pe_min_Pa"],
            "dense": ["front_disp_3s_cm", "front_disp_6s_cm", "basal_pe_max_Pa", "basal_pe_min_Pa"]}
    ok = "failed" in df and not df[(df.variant == "Au") & (df.state == "dense") &
                                   (df.cells_across_length == 40)]["failed"].astype(bool).any()
    print(f"  criterion 3 (dense, 40 across, uncoupled, runs to its end): {'met' if ok else 'NOT met'}")
    get = lambda c, s, n: df[(df.variant == c) & (df.state == s) & (df.cells_across_length == n)].iloc[0]
    for s, ks in keys.items():
        for k in ks:
            mesh = abs(get("A", s, 30)[k] / get("A", s, 20)[k] - 1)
            for n in (20, 30):
                ch = abs(get("Au", s, n)[k] / get("A", s, n)[k] - 1)
                bound = max(0.10, mesh)
                ok &= ch < bound
                print(f"  {s} {k} n{n}: change {ch:.1%} (bound {bound:.1%}: 10 % or the coupled 20->30 "
                      f"change {mesh:.1%}) {'ok' if ch < bound else 'EXCEEDS'}")
    print(f"  default rule (criterion 4): {'uncoupled becomes the default' if ok else 'the default stays coupled'}")


def stage_correctors(a) -> None:
    """Closure A, coupled and uncoupled, at 3 x 12 pressure correctors on 20, 30 and 40 across
    -> docs/data/submerged_continuum_correctors.csv (with the 3 x 6 runs of the consolidation
    stage where they exist), and the pre-registered default rule."""
    todo = sorted(((s, c, n) for c, ns in CORRECTORS.items() for n in ns for s in SCENES), key=lambda t: -t[2])
    with ThreadPoolExecutor(max(1, a.jobs)) as ex:
        list(ex.map(lambda t: run_one(*t), todo))
    rows = []
    for c in ("A", "Au", "A12", "Au12"):
        for n in (20, 30, 40):
            for s in SCENES:
                f = _folder(s, c, n)
                if not ((f / "DONE").is_file() or (f / "FAILED").is_file()):
                    continue
                r = run_one(s, c, n)
                row = {"variant": c, "consolidation": "uncoupled" if c.startswith("Au") else "coupled",
                       "pressure_correctors": 12 if c.endswith("12") else 6, "state": s,
                       "cells_across_length": n}
                if "failed" in r:
                    rows.append({**row, "failed": r["failed"]})
                    continue
                ser = _series(s, c, n)
                row.update({"cell_size_cm": 100 * r["cell_size_m"], "runout": r["runout_normalized"],
                            "runout_rondon": RONDON_RUNOUT[s], "duration_s": r["duration_s"],
                            "basal_pe_max_Pa": max(r["basal_pressure"]["max_Pa"][:3]),
                            "basal_pe_min_Pa": min(r["basal_pressure"]["min_Pa"][:3]),
                            "sign_share": _sign_ok(s, c, n, r["duration_s"])[1],
                            "suspended_fraction_max": r["suspended_fraction_max"],
                            "solver_time_s": r["solver_time_s"], "failed": ""})
                for t in (1.0, 3.0, 6.0):
                    row[f"front_disp_{t:g}s_cm"] = 100 * (np.interp(t, ser["t"], ser["front"]) - L0)
                rows.append(row)
    df = pd.DataFrame(rows)
    df.to_csv(DOCS_DATA / "submerged_continuum_correctors.csv", index=False, float_format="%.5g")
    with pd.option_context("display.width", 250, "display.max_columns", 30):
        print(df.to_string(index=False))
    get = lambda c, s, n: df[(df.variant == c) & (df.state == s) & (df.cells_across_length == n)]
    finished = all(len(get("Au12", s, n)) and not get("Au12", s, n)["failed"].astype(bool).any()
                   for s in SCENES for n in CORRECTORS["Au12"])
    differs = []
    for s, ts in CHECKPOINTS.items():
        a6, a12 = get("Au", s, 30), get("Au12", s, 30)
        if not (len(a6) and len(a12)) or a6["failed"].astype(bool).any() or a12["failed"].astype(bool).any():
            continue
        a6, a12 = a6.iloc[0], a12.iloc[0]
        cell = a12["cell_size_cm"]
        moves = {"runout": abs(a12["runout"] - a6["runout"]) * 100 * L0}
        moves.update({f"front at {t:g} s": abs(a12[f"front_disp_{t:g}s_cm"] - a6[f"front_disp_{t:g}s_cm"]) for t in ts})
        for k, v in moves.items():
            print(f"  {s} 30 across, uncoupled, 3 x 6 -> 3 x 12: {k} moves {v:.2f} cm (one cell {cell:.2f} cm)")
            if v > cell:
                differs.append(f"{s} {k}")
    print(f"  all six uncoupled 3 x 12 runs finished: {finished}; 3 x 6 off by more than a cell at 30 across: "
          f"{', '.join(differs) or 'nowhere'}")
    print(f"  default rule: {'3 x 12 becomes the default for liquid scenes' if finished and differs else '3 x 6 stays'}")
    for s in SCENES:
        for c in ("A12", "Au12"):
            r30, r40 = get(c, s, 30), get(c, s, 40)
            if len(r30) and len(r40) and not (r30["failed"].astype(bool).any() or r40["failed"].astype(bool).any()):
                r30, r40 = r30.iloc[0], r40.iloc[0]
                print(f"  {c} {s}: 30 -> 40 across: runout {r30['runout']:.3f} -> {r40['runout']:.3f}; fronts at 1/3/6 s "
                      + ", ".join(f"{r30[f'front_disp_{t:g}s_cm']:.1f} -> {r40[f'front_disp_{t:g}s_cm']:.1f}" for t in (1, 3, 6)) + " cm")


def stage_convergence(a) -> None:
    """The default dense pile (coupled, 3 x 12; 3 x 20; the projection, Ap) on 40-80 across -> one row per run in
    docs/data/submerged_continuum_convergence.csv, with the 20 and 30 across rows of the
    correctors stage where their folders exist, and the criteria fixed before the runs."""
    todo = sorted(((s, c, n) for c, ns in CONVERGENCE.items() for n in ns for s in ("dense",)),
                  key=lambda t: t[2])
    with ThreadPoolExecutor(max(1, a.jobs)) as ex:
        list(ex.map(lambda t: run_one(*t), todo))
    data = _rondon("dense")
    rows = []
    for c in CONVERGENCE:
        for n in (20, 30, 40, 50, 60, 80):
            f = _folder("dense", c, n)
            if not ((f / "DONE").is_file() or (f / "FAILED").is_file()):
                continue
            r = run_one("dense", c, n)
            row = {"variant": c, "state": "dense", "cells_across_length": n}
            if "failed" in r:
                rows.append({**row, "failed": r["failed"]})
                continue
            row.update({"cell_size_cm": 100 * r["cell_size_m"], **_pile_row(r, c, n, data),
                        "runout_rondon": RONDON_RUNOUT["dense"],
                        "sign_share": _sign_ok("dense", c, n, r["duration_s"])[1],
                        "suspended_fraction_max": r["suspended_fraction_max"]})
            rows.append(row)
    df = pd.DataFrame(rows)
    cols = ["variant", "state", "cells_across_length", "cell_size_cm", "runout", "runout_rondon", "duration_s",
            "basal_pe_max_Pa", "basal_pe_min_Pa", "sign_share", "suspended_fraction_max", "solver_time_s",
            "failed"]
    df = df[cols + [k for k in df.columns if k not in cols]]
    df.to_csv(DOCS_DATA / "submerged_continuum_convergence.csv", index=False, float_format="%.5g")
    with pd.option_context("display.width", 250, "display.max_columns", 30):
        print(df.to_string(index=False))
    for c in CONVERGENCE:
        ok = df[(df.variant == c) & (df["failed"] == "")] if "failed" in df else df.iloc[:0]
        print(f"  {c}:")
        _convergence_criteria({int(r.cells_across_length): r for r in ok.itertuples()}, JUDGED_PAIR[c],
                              coupling="projection" if c == "Ap" else "correctors")
    # Q2 and Q4 of "The projection on the mixture": Ap against A20 on the meshes both ran
    ok = df[df["failed"] == ""] if "failed" in df else df.iloc[:0]
    for n in (40, 50, 60):
        a, b = ok[(ok.variant == "Ap") & (ok.cells_across_length == n)], ok[(ok.variant == "A20") & (ok.cells_across_length == n)]
        if len(a) and len(b):
            a, b = a.iloc[0], b.iloc[0]
            print(f"  Ap against A20 at {n} across: runout {a.runout / b.runout - 1:+.1%}, fronts at 3 / 6 s "
                  f"{a.front_disp_3s_cm / b.front_disp_3s_cm - 1:+.1%} / {a.front_disp_6s_cm / b.front_disp_6s_cm - 1:+.1%}, "
                  f"solver time {a.solver_time_s / b.solver_time_s:.2f} x")


def _pile_row(r: dict, variant: str, n: int, data: pd.DataFrame) -> dict:
    """The dense pile's figures of one finished run: runout, duration, basal p_e extremes (the
    three probes under the column), solver time and the front displacements against Rondon's."""
    return {"runout": r["runout_normalized"], "duration_s": r["duration_s"],
            "basal_pe_max_Pa": max(r["basal_pressure"]["max_Pa"][:3]),
            "basal_pe_min_Pa": min(r["basal_pressure"]["min_Pa"][:3]),
            "solver_time_s": r["solver_time_s"], "failed": "",
            **_front_displacements(_series("dense", variant, n), data)}


def stage_time_step(a) -> None:
    """The dense pile at 40 across on each coupling at smaller Courant numbers ->
    docs/data/submerged_continuum_time_step.csv (runout, fronts, basal p_e, solver time)."""
    todo = [("dense", _time_step_variant(c, co), 40) for c, cos in TIME_STEP.items() for co in cos]
    with ThreadPoolExecutor(max(1, a.jobs)) as ex:
        list(ex.map(lambda t: run_one(*t), todo))
    data = _rondon("dense")
    rows = []
    for c, cos in TIME_STEP.items():
        for co in cos:
            v = _time_step_variant(c, co)
            r = run_one("dense", v, 40)
            row = {"coupling": "projection" if c.startswith("Ap") else "piso 3 x 20", "courant_number": co}
            rows.append({**row, "failed": r["failed"]} if "failed" in r else {**row, **_pile_row(r, v, 40, data)})
    # the columns in the committed order
    cols = ["coupling", "courant_number", "runout", "duration_s", "basal_pe_min_Pa", "basal_pe_max_Pa",
            "solver_time_s", "failed"]
    df = pd.DataFrame(rows)
    df = df[cols + [k for k in df.columns if k not in cols]]
    df.to_csv(DOCS_DATA / "submerged_continuum_time_step.csv", index=False, float_format="%.5g")
    with pd.option_context("display.width", 250, "display.max_columns", 30):
        print(df.to_string(index=False))


def _convergence_criteria(by_n: dict, judged: tuple[int, int] = (50, 60), coupling: str = "correctors") -> None:
    """Criteria 1 and 2 of "Mesh convergence of the dense pile" on one variant's runs; criterion 1
    is judged on the ``judged`` mesh pair, the other pairs are reported."""
    if 40 in by_n:
        ref = by_n[40]
        for n, r in sorted(by_n.items()):
            if n <= 40:
                continue
            ratio = max(abs(r.basal_pe_min_Pa), abs(r.basal_pe_max_Pa)) / \
                max(abs(ref.basal_pe_min_Pa), abs(ref.basal_pe_max_Pa))
            bad = ratio > CORRECTOR_FLAG or r.suspended_fraction_max > SUSPENDED_FLAG
            print(f"  {n} across: basal p_e extreme {ratio:.2f} x the 40-across run's, suspended "
                  f"{r.suspended_fraction_max:.3f}: {'flagged' if bad else 'not flagged'} ({coupling})")
    for m, n in ((50, 60), (60, 80)):
        if not (m in by_n and n in by_n):
            if (m, n) == judged:
                print(f"  mesh convergence {m} -> {n} (criterion 1): not judged, a run is missing or failed")
            continue
        rm, rn = by_n[m], by_n[n]
        checks = [("runout", rm.runout, rn.runout, 0.03)]
        checks += [(f"front at {t} s", getattr(rm, f"front_disp_{t}s_cm"), getattr(rn, f"front_disp_{t}s_cm"), 0.05)
                   for t in (3, 6)]
        conv = True
        for k, vm, vn, tol in checks:
            ch = vn / vm - 1
            conv &= abs(ch) <= tol
            # first order in the cell size, fitted on the two meshes: f = f_inf + c / n
            inf = (n * vn - m * vm) / (n - m)
            print(f"  {k}: {m} -> {n} across {vm:.4g} -> {vn:.4g} ({ch:+.1%}, bound {tol:.0%}); "
                  f"first-order limit {inf:.4g}")
        print(f"  mesh convergence {m} -> {n} (criterion 1{'' if (m, n) == judged else ', reported'}): "
              f"{'met' if conv else 'NOT met'}")


def stage_runs(a) -> None:
    # the finest meshes first: the longest runs do not wait at the end
    todo = [(s, c, n) for n in sorted(a.meshes, reverse=True) for c in CLOSURES for s in SCENES]
    with ThreadPoolExecutor(max(1, a.jobs)) as ex:
        for (s, c, n), res in zip(todo, ex.map(lambda t: run_one(*t), todo)):
            print(f"  {c} {s} n{n}: " + (f"FAILED {res['failed']}" if "failed" in res else
                  f"runout {res['runout_normalized']:.3f}, duration {res['duration_s']:.3g} s, "
                  f"suspended {res['suspended_fraction_max']:.2f}, solver {res['solver_time_s']:.0f} s"),
                  flush=True)


def _rondon(state: str) -> pd.DataFrame:
    f = {"loose": "loose_L6_H4.8_front.tsv", "dense": "dense_L6_H4.2_front.tsv"}[state]
    return pd.read_csv(DATA / f, sep="\t")


def _series(state: str, closure: str, n: int) -> pd.DataFrame | None:
    f = _folder(state, closure, n) / "timeseries.csv"
    return pd.read_csv(f) if (_folder(state, closure, n) / "DONE").is_file() else None


def _front_displacements(ser: pd.DataFrame, data: pd.DataFrame) -> dict:
    """The run's front and Rondon's, less L0, at 1, 3 and 6 s [cm]."""
    out = {}
    for t in (1.0, 3.0, 6.0):
        out[f"front_disp_{t:g}s_cm"] = 100 * (np.interp(t, ser["t"], ser["front"]) - L0)
        out[f"front_disp_{t:g}s_rondon_cm"] = 100 * (np.interp(t, data["time_s"], data["front_cm"] / 100) - L0)
    return out


def _sign_ok(state: str, closure: str, n: int, duration: float) -> tuple[bool, float]:
    """Whether p_e under the column has the pile's sign at every step from 0.05 s to the
    duration, and the share of such samples."""
    pp = pd.read_csv(_folder(state, closure, n) / "pore_pressure.csv")
    sel = pp[pp["x_m"].round(6).isin(UNDER) & (pp["t_s"] >= 0.05) & (pp["t_s"] <= duration)]
    sign = 1.0 if state == "loose" else -1.0
    good = (sign * sel["p_excess_Pa"] > 0).to_numpy()
    return bool(good.all()), float(good.mean()) if len(good) else float("nan")


def stage_tables(a) -> None:
    rows = []
    for c in CLOSURES:
        for n in sorted(a.meshes):
            for s in SCENES:
                res = run_one(s, c, n) if (_folder(s, c, n) / "DONE").is_file() else \
                    {"failed": (_folder(s, c, n) / "FAILED").read_text().strip()} \
                    if (_folder(s, c, n) / "FAILED").is_file() else None
                if res is None:
                    continue
                row = {"closure": c, "state": s, "cells_across_length": n}
                if "failed" in res:
                    rows.append({**row, "failed": res["failed"]})
                    continue
                ser = _series(s, c, n)
                data = _rondon(s)
                row.update({
                    "cell_size_mm": 1e3 * res["cell_size_m"], "runout": res["runout_normalized"],
                    "runout_rondon": RONDON_RUNOUT[s], "duration_s": res["duration_s"],
                    "suspension_reach_m": res["suspension_reach_m"],
                    "suspended_fraction_max": res["suspended_fraction_max"],
                    "suspended_fraction_final": res["suspended_fraction_final"],
                    "basal_pe_max_Pa": max(res["basal_pressure"]["max_Pa"][:3]),
                    "basal_pe_min_Pa": min(res["basal_pressure"]["min_Pa"][:3]),
                    "buoyant_weight_Pa": res["basal_pressure"]["buoyant_weight_Pa"],
                    "sign_share": _sign_ok(s, c, n, res["duration_s"])[1],
                    "mass_relative_change": res["mass_relative_change"],
                    "solver_time_s": res["solver_time_s"], "failed": ""})
                row.update(_front_displacements(ser, data))
                rows.append(row)
    df = pd.DataFrame(rows)
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    df.to_csv(DOCS_DATA / "submerged_continuum_runs.csv", index=False, float_format="%.6g")
    print(df.to_string(index=False))
    ok = df[(df["closure"] == "A") & (df["failed"] == "")] if "failed" in df else df.iloc[:0]
    if ok.empty:
        print("  no finished run of closure A: no targets")
        return
    n_best = int(ok["cells_across_length"].max())
    _targets(df, n_best)
    _commit_pair(n_best)


def _targets(df: pd.DataFrame, n: int) -> None:
    """The pre-registered targets (docs/submerged-continuum.md) on closure A at mesh ``n``."""
    r = {s: df[(df.closure == "A") & (df.state == s) & (df.cells_across_length == n)].iloc[0] for s in SCENES}
    out = []
    for s in SCENES:
        err = r[s]["runout"] / RONDON_RUNOUT[s] - 1
        out.append({"target": f"{s} runout within 15 % of {RONDON_RUNOUT[s]}", "value": r[s]["runout"],
                    "error": err, "met": abs(err) <= 0.15})
    ratio = r["loose"]["runout"] / r["dense"]["runout"]
    out.append({"target": "loose/dense runout ratio 2.5 +- 0.4", "value": ratio, "error": ratio - 2.5,
                "met": abs(ratio - 2.5) <= 0.4})
    for s, ts in CHECKPOINTS.items():
        for t in ts:
            got, want = r[s][f"front_disp_{t:g}s_cm"], r[s][f"front_disp_{t:g}s_rondon_cm"]
            out.append({"target": f"{s} front displacement at {t:g} s within 20 % of {want:.2f} cm",
                        "value": got, "error": got / want - 1, "met": abs(got / want - 1) <= 0.2})
    for s in SCENES:
        ok, share = _sign_ok(s, "A", n, r[s]["duration_s"])
        out.append({"target": f"{s}: basal p_e sign under the column right at every step of the flow",
                    "value": share, "error": share - 1, "met": ok})
    dr = r["dense"]["duration_s"] / r["loose"]["duration_s"]
    out.append({"target": "dense duration >= 3 x loose", "value": dr, "error": dr - 3, "met": dr >= 3})
    for s in SCENES:
        out.append({"target": f"{s}: solver within 20 min on the finest mesh", "value": r[s]["solver_time_s"],
                    "error": r[s]["solver_time_s"] / 1200 - 1, "met": r[s]["solver_time_s"] <= 1200})
    t = pd.DataFrame(out)
    t.insert(0, "cells_across_length", n)
    t.to_csv(DOCS_DATA / "submerged_continuum_targets.csv", index=False, float_format="%.4g")
    print(t.to_string(index=False))


def _commit_pair(n: int) -> None:
    """The committed results of closure A on mesh ``n`` (issue 13, deliverable 6)."""
    pair = {}
    for s in SCENES:
        folder = _folder(s, "A", n)
        pair[s] = json.loads((folder / "summary.json").read_text())
        pp = pd.read_csv(folder / "pore_pressure.csv")
        grid = np.arange(0.0, pp["t_s"].max() + 1e-12, 0.005)
        rows = []
        for x, g in pp.groupby("x_m"):
            rows.append(pd.DataFrame({"t_s": grid, "x_m": x, "p_excess_Pa": np.interp(grid, g["t_s"], g["p_excess_Pa"])}))
        pd.concat(rows).sort_values(["t_s", "x_m"]).to_csv(
            DOCS_DATA / f"submerged_continuum_{s}_pore_pressure.csv", index=False, float_format="%.6g")
    (DOCS_DATA / "submerged_continuum_rondon.json").write_text(json.dumps(pair, indent=1, default=str) + "\n")


def stage_figures(a) -> None:
    import matplotlib.pyplot as plt

    DOCS_FIGURES.mkdir(parents=True, exist_ok=True)
    fig, axs = plt.subplots(2, 2, figsize=(11, 7), sharex="col")
    for j, s in enumerate(SCENES):
        data = _rondon(s)
        for i, c in enumerate(CLOSURES):
            ax = axs[i, j]
            ax.plot(data["time_s"], data["front_cm"], "ko", ms=4, label="Rondon et al. 2011")
            for n in sorted(a.meshes):
                ser = _series(s, c, n)
                if ser is None:
                    continue
                ln, = ax.plot(ser["t"], 100 * ser["front"], label=f"{n} across (pile)")
                ax.plot(ser["t"], 100 * ser["front_with_suspension"], ":", color=ln.get_color(),
                        label=f"{n} across (with suspension)")
            ax.set_title(f"{s}, closure {c}" + (" (K 4.09)" if c == "B" else " (file from grains)"), fontsize=9)
            ax.set_ylabel("front [cm]")
            ax.grid(alpha=0.3)
            if i == 1:
                ax.set_xlabel("t [s]")
    axs[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(DOCS_FIGURES / "submerged_continuum_fronts.png", dpi=90)
    plt.close(fig)
    _maps(max(a.meshes))


def _maps(n: int) -> None:
    import matplotlib.pyplot as plt

    from analysis import foam

    times = (0.5, 1.0, 3.0)
    fig, axs = plt.subplots(len(times), 4, figsize=(16, 1.9 * len(times)), squeeze=False)
    for j, s in enumerate(SCENES):
        case = _folder(s, "A", n) / "case"
        if not (_folder(s, "A", n) / "DONE").is_file():
            continue
        C, _ = foam.read_centres(case)
        xs, zs, dx, dz = foam._grid(C)
        ix, iz = np.searchsorted(xs, np.round(C[:, 0], 12)), np.searchsorted(zs, np.round(C[:, 2], 12))
        dirs = dict(foam.time_dirs(case))
        for k, t in enumerate(times):
            folder = dirs[min(dirs, key=lambda u: abs(u - t))]
            for m, (f, cmap) in enumerate((("alpha.solid", "viridis"), ("p_excess", "RdBu_r"))):
                v = foam.read_field(folder / f)
                v = np.full(len(C), v[0]) if len(v) == 1 else v
                M = np.full((len(zs), len(xs)), np.nan)
                M[iz, ix] = v
                lim = (0, 0.62) if m == 0 else (-np.nanmax(abs(M)), np.nanmax(abs(M)))
                ax = axs[k, 2 * j + m]
                im = ax.imshow(M, origin="lower", cmap=cmap, vmin=lim[0], vmax=lim[1],
                               extent=(0, 100 * (xs[-1] + dx / 2), 0, 100 * (zs[-1] + dz / 2)))
                ax.set_title(f"{s}: {'phi' if m == 0 else 'p_e [Pa]'} at t = {t:g} s", fontsize=8)
                fig.colorbar(im, ax=ax, fraction=0.02)
    fig.tight_layout()
    fig.savefig(DOCS_FIGURES / "submerged_continuum_maps.png", dpi=80)
    plt.close(fig)


def _args(p) -> None:
    p.add_argument("--meshes", type=int, nargs="+", default=list(MESHES),
                   help="cells across L0 (default: 20 25 30)")


def main(argv=None) -> int:
    return run_stages(__doc__, {"runs": stage_runs, "tables": stage_tables, "sensitivity": stage_sensitivity,
                                "cfddem_scale": stage_cfddem_scale, "figures": stage_figures,
                                "consolidation": stage_consolidation, "correctors": stage_correctors,
                                "convergence": stage_convergence, "time_step": stage_time_step}, argv, add_arguments=_args,
                      default=("runs", "tables", "sensitivity", "cfddem_scale", "figures"))


if __name__ == "__main__":
    raise SystemExit(main())
