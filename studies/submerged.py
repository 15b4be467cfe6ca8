"""The submerged Rondon collapse (issues 5 and 14): ``make submerged`` (``ladder realisations cost``),
``make submerged-pair`` (``pair figures closure``) and ``make submerged-study`` (the pair's
``coupling sensitivity``).

    python -m studies.submerged [pair] [figures] [closure] [coupling] [sensitivity] [tables] [ladder]
                                [realisations] [cost] [--jobs 2] [--realisations 3] [--realisation-d 0.001]

(default: ``pair figures closure``)

* ``pair``: the loose and the dense pile of ``cfddem_cases/scenes/rondon_{loose,dense}.yaml``
  (2 mm grains, St = 0.066), one rank each, side by side -> runs/submerged/{loose,dense}
* ``figures``: the contrast (``analysis.submerged.contrast``: fronts against the digitised data,
  basal excess pore pressure), the phi and pore-pressure maps (``analysis.submerged_maps``) ->
  runs/submerged/figures, copied to docs/figures/submerged_*.png and docs/data/submerged_*.json
* ``closure``: coarse-grained fields of both runs (``python -m analysis cg``), the immersed
  closure points and the fit of mu(J), phi(J) and the dilatancy K (``python -m analysis.viscous``)
  -> runs/submerged/closure, docs/data/closure_immersed.yaml
* ``coupling``: the bed stabilisation against the coupling interval on the small dense demo
  (cfddem_cases/scenes/submerged_dense.yaml) -> docs/data/cfddem_coupling_interval.csv, and on
  the main pair's loose pile -> docs/data/cfddem_coupling_rondon.csv
* ``sensitivity``: the 1.5 mm pair, the pair at St = 1, the Beetstra drag law on the pair, and
  phi0 = 0.585 (the dense pile's geometry), each with the contrast observables and the wall time
  -> docs/data/submerged_sensitivity.csv
* ``tables``: the markdown tables of docs/submerged.md from the files above
* ``ladder``: the piles in the experiment's liquid with 2, 1.5 and 1 mm grains (issue 14) ->
  runs/submerged/ladder, docs/data/submerged_ladder.{csv,json}, docs/figures/submerged_ladder.png
  and submerged_ladder_fronts.png
* ``realisations``: ``--realisations N`` seeds of both piles on the rung ``--realisation-d`` ->
  docs/data/submerged_{loose,dense}_pore_pressure.csv (means and spread over the realisations),
  docs/data/submerged_realisations.csv
* ``cost``: what ``make submerged`` costs from scratch, from its runs' measured times, scheduled as
  the stages run them -> docs/data/submerged_make_time.json

Every run is a run folder (a finished one is reused, never overwritten); the tables are written
atomically.  ``figures``, ``closure``, ``coupling``, ``sensitivity`` and ``tables`` need the runs of
``pair``; ``ladder`` and ``realisations`` stand alone.  ``--jobs``: runs at once (1 rank each).
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from analysis.submerged import CRITERIA, criteria_checks
from slumpcore import G, atomic_write_text
from slumplab.batch import set_dotted
from slumplab.rundir import OWNER, scene_hash
from slumplab.scene import load_scene
from studies._study import DOCS_DATA, DOCS_FIGURES, REPO, RUNS, run_stages

OUT = RUNS / "submerged"
SCENES = REPO / "cfddem_cases" / "scenes"
FIG = DOCS_FIGURES
DATA = DOCS_DATA
PY = sys.executable


def _scene(name: str) -> dict:
    return yaml.safe_load((SCENES / f"{name}.yaml").read_text())


def _variant(base: str, label: str, **changes) -> Path:
    """Write the scene ``base`` with dotted-key ``changes`` to runs/submerged/scenes/LABEL.yaml
    (named LABEL unless ``changes`` sets ``name``)."""
    d = _scene(base)
    d["name"] = label
    for dotted, v in changes.items():
        set_dotted(d, dotted, v)
    path = OUT / "scenes" / f"{label}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, yaml.safe_dump(d, sort_keys=False))
    return path


def run_all(jobs: list[tuple[Path, Path]], n_parallel: int = 2, runner: list[str] | None = None) -> list[dict]:
    """Run ``(scene, folder)`` pairs, ``n_parallel`` at once, one rank each; finished ones reused.

    Returns one record per job: folder, status ("done", "reused" or the failure), wall time [s].
    """
    runner = runner or [PY, "-m", "slumplab", "run"]

    def one(job):
        scene, folder = job
        if (folder / "DONE").is_file():
            if _same_scene(scene, folder):
                return {"run": folder.name, "status": "reused", "wall_s": np.nan}
            # a finished run of an earlier version of the scene: kept aside, never overwritten
            old = folder.with_name(f"{folder.name}.superseded-{time.strftime('%Y%m%d-%H%M%S')}")
            folder.rename(old)
            print(f"submerged: {folder.name}: the scene changed; the finished run moved to {old.name}",
                  flush=True)
        folder.parent.mkdir(parents=True, exist_ok=True)
        log = folder.parent / f"{folder.name}.log"
        t0 = time.perf_counter()
        with open(log, "w") as fh:
            # no --force: an unfinished folder of the same scene keeps its finished stages
            # (the packing), one of another scene is cleared by slumplab itself
            rc = subprocess.run(runner + [str(scene), "--out", str(folder), "--np", "1"],
                                cwd=REPO, stdout=fh, stderr=subprocess.STDOUT).returncode
        wall = time.perf_counter() - t0
        status = "done" if rc == 0 else f"failed (exit {rc}, see {log.relative_to(REPO)})"
        print(f"submerged: {folder.name}: {status} in {wall:.0f} s", flush=True)
        return {"run": folder.name, "status": status, "wall_s": wall}

    with ThreadPoolExecutor(n_parallel) as ex:
        return list(ex.map(one, jobs))


def _same_scene(scene: Path, folder: Path) -> bool:
    """Whether the finished run in ``folder`` is a run of the scene file ``scene``."""
    owner = folder / OWNER
    return owner.is_file() and owner.read_text().strip() == scene_hash(load_scene(scene).to_yaml())


def _reuse_preparation(source: Path, scene: Path, folder: Path) -> None:
    """Start the run folder of ``scene`` with the finished packing of the run ``source``: the
    engine reuses a finished ``prep/`` of its own folder (``slumplab.engines.column.prepare_column``)."""
    if not (source / "prep" / "prep_done.json").is_file():
        raise SystemExit(f"submerged: {folder.name} needs the finished packing of {source}")
    if folder.exists():
        shutil.rmtree(folder)            # unfinished (the caller checked DONE)
    folder.mkdir(parents=True)
    atomic_write_text(folder / OWNER, scene_hash(load_scene(scene).to_yaml()) + "\n")
    shutil.copytree(source / "prep", folder / "prep")
    for name in ("prepared.restart", "prepared.dump"):
        shutil.copyfile(source / name, folder / name)


def pair(jobs: int) -> None:
    recs = run_all([(SCENES / "rondon_loose.yaml", OUT / "loose"),
                    (SCENES / "rondon_dense.yaml", OUT / "dense")], jobs)
    bad = [r for r in recs if r["status"] not in ("done", "reused")]
    if bad:
        raise SystemExit(f"submerged: {bad}")


def figures() -> None:
    from analysis import submerged, submerged_maps
    out = OUT / "figures"
    out.mkdir(parents=True, exist_ok=True)
    res = submerged.contrast(OUT / "loose", OUT / "dense", out)
    for name in ("fronts_fall.png", "fronts_drain.png", "basal_pressure.png"):
        if (out / name).is_file():
            shutil.copyfile(out / name, FIG / f"submerged_{name}")
    # early, middle and late (nearest written fluid times: every 10 output intervals)
    submerged_maps.maps_pair(OUT / "loose", OUT / "dense", out / "maps.png", times=(0.4, 1.0, 3.0, 12.0))
    shutil.copyfile(out / "maps.png", FIG / "submerged_maps.png")
    text = json.dumps(json.loads((out / "contrast.json").read_text()), indent=1) + "\n"
    atomic_write_text(DATA / "submerged_contrast.json", text.replace(str(REPO) + "/", ""))
    print(json.dumps(res.get("checks", {}), indent=1))


def closure() -> None:
    """Coarse-grained fields (kernel 1.5 d: mu converged, docs/accuracy-cost.md) of both runs,
    the closure points of the sheared dense pile, and the fit.  Points left out: the base layer
    (z <= 2 d), the free surface (P <= 5 % of the column's buoyant weight, where mu = tau/P is
    noise over nothing) and the unsheared (gamma_dot <= 0.3 /s: J there is the kernel's
    velocity noise, a few mm/s over 3 mm)."""
    out = OUT / "closure"
    out.mkdir(parents=True, exist_ok=True)
    tables = []
    d, weight = [], []
    for case in ("loose", "dense"):
        fields = OUT / case / "cg" / "fields.csv"
        if not fields.is_file():
            fields.parent.mkdir(parents=True, exist_ok=True)
            # 31 frames over the flowing part, gate to 0.95 L_inf (the fit bootstraps over blocks
            # of them; a pile at rest gives no closure points)
            from analysis.submerged import run_observables
            obs = run_observables(OUT / case)
            t_flow = obs["t95_s"] if np.isfinite(obs["t95_s"]) else float(obs["front"]["t"].iloc[-1])
            hold = json.loads((OUT / case / "setup.json").read_text())["hold_time"]
            times = [f"{hold + t:.6g}" for t in np.linspace(0.0, t_flow, 31)]
            subprocess.run([PY, "-m", "analysis", "cg", str(OUT / case), "--width", "1.5",
                            "--times", *times, "--out", str(fields)], cwd=REPO, check=True)
        tables.append(str(fields.relative_to(REPO)))   # relative: the closure file names them
        sc = yaml.safe_load((OUT / case / "scene.yaml").read_text())
        d.append(sc["grains"]["diameter"])
        weight.append((sc["grains"]["density"] - sc["fluid"]["density"]) * G * 0.55 * sc["column"]["height"])
    shutil.copyfile(DATA / "closure_incline_invariant.yaml", out / "closure_immersed.yaml")
    # mu_1 held at the dry mu_s of the same grains (the contact friction at J -> 0): the points
    # lie at J > 5e-4, where a free mu_1 trades off against J0 (it runs to 0)
    mu_s = yaml.safe_load((DATA / "closure_incline_invariant.yaml").read_text())["mu_s"]["value"]
    subprocess.run([PY, "-m", "analysis.viscous", *tables, "--closure", str(out / "closure_immersed.yaml"),
                    "--out", str(out), "--z-min", f"{2 * max(d):.6g}", "--p-min", f"{0.05 * min(weight):.6g}",
                    "--gamma-min", "0.3", "--mu-1", f"{mu_s:.6g}", "--contact-only"], cwd=REPO, check=True)
    shutil.copyfile(out / "closure_immersed.yaml", DATA / "closure_immersed.yaml")
    shutil.copyfile(out / "immersed_closure.png", FIG / "submerged_immersed_closure.png")
    shutil.copyfile(out / "immersed_fit.json", DATA / "submerged_immersed_fit.json")


# the sensitivity runs are 3 s (loose) and 6 s (dense) long, compared at those times
_SHORT = {"run.end_time": {"loose": 3.0, "dense": 6.0}, "run.output_interval": {"loose": 0.02, "dense": 0.05}}

# the sensitivity runs take the engine's default fluid step, the Courant limit (140-150 DEM
# steps), not the main pair's 12: they are compared with the pair at that step ("courant")
_CFL = {"fidelity.coupling_interval": None}

SENSITIVITY = {
    # label: (loose scene or None, dense scene or None, changes); the longest runs first
    # (the main pair's scenes at that step, names kept: the pair as first run)
    "courant": ("rondon_loose", "rondon_dense", {**_CFL, "name": {"loose": "rondon-loose", "dense": "rondon-dense"}}),
    "d_1.5mm": ("rondon_loose_d1.5", "rondon_dense_d1.5", {}),
    # St = 0.99 (eta 21.5 mPa s): about the largest St without added mass (slumplab.plan); it brings the
    # viscous number at the fall rate, eta / (P T_fall), to 1.75 x the experiment's (26 x for St kept)
    # (the piles of the main pair, prepared in the main liquid: only the collapse liquid changes)
    "St_1": ("rondon_loose", "rondon_dense", {"fluid.viscosity": 0.0215, "prep_from": "pair", **_CFL,
                                               "run.end_time": {"loose": 3.0, "dense": 6.0}}),
    "Beetstra": ("rondon_loose", "rondon_dense", {"fidelity.drag_law": "Beetstra", **_SHORT, **_CFL}),
    "phi0_0.585": (None, "rondon_dense", {"packing.volume_fraction": 0.585, **_SHORT, **_CFL}),
}


def sensitivity(jobs: int) -> None:
    from analysis import submerged
    jobs_list, rows = [], []
    folders = {}
    for label, (lo, de, changes) in SENSITIVITY.items():
        for case, base in (("loose", lo), ("dense", de)):
            if base is None:
                continue
            # a value given per case ({"loose": .., "dense": ..}) is that case's
            ch = {k: (v[case] if isinstance(v, dict) else v) for k, v in changes.items() if k != "prep_from"}
            scene = _variant(base, f"{label}-{case}", **ch) if ch else SCENES / f"{base}.yaml"
            folder = OUT / "sensitivity" / f"{label}-{case}"
            if changes.get("prep_from") == "pair" and not (folder / "DONE").is_file():
                _reuse_preparation(OUT / case, scene, folder)
            folders[(label, case)] = folder
            jobs_list.append((scene, folder))
    run_all(jobs_list, jobs)
    base_obs = {c: submerged.run_observables(OUT / c) for c in ("loose", "dense")}
    rows.append({"variant": "main pair (2 mm, DiFelice, 12 DEM steps per fluid step)", **_row(base_obs["loose"], "loose"),
                 **_row(base_obs["dense"], "dense")})
    for label in SENSITIVITY:
        r = {"variant": label}
        for case in ("loose", "dense"):
            f = folders.get((label, case))
            if f is not None and (f / "DONE").is_file():
                r.update(_row(submerged.run_observables(f), case))
        rows.append(r)
    table = pd.DataFrame(rows)
    # a variant without its own loose (or dense) run takes that of the pair at the same fluid
    # step ("courant")
    ref = table.index[table["variant"] == "courant"][0] if (table["variant"] == "courant").any() else 0
    for c in [c for c in table.columns if c.startswith(("loose_", "dense_"))]:
        table[c] = table[c].fillna(table.loc[ref, c])
    # dense / loose runout at 3 s (the loose runs' end); the dense runout at 3 s from its front
    table["runout_ratio_at_3s"] = table["dense_runout_at_3s"] / table["loose_runout_at_3s"]
    table["signs_hold"] = (table["loose_p_start_over_weight"] > 0) & (table["dense_p_start_over_weight"] < 0)
    atomic_write_text(DATA / "submerged_sensitivity.csv", table.to_csv(index=False, float_format="%.4g"))
    print(table.to_string())


def _row(obs: dict, case: str) -> dict:
    """Observables of one run for the sensitivity table; runouts also at t = 3 s (loose) and
    6 s (dense), the ends of the shortest runs, so that runs of different lengths compare."""
    summ = json.loads((Path(obs["run"]) / "summary.json").read_text())
    f = obs["front"]
    t, x = f["t"].to_numpy(), f["front_m"].to_numpy()
    at = {f"{case}_runout_at_{tc:g}s": (np.interp(tc, t, x) - obs["L0"]) / obs["L0"]
          for tc in ((3.0,) if case == "loose" else (3.0, 6.0))}
    return {f"{case}_phi0": obs["phi0"], **at,
            f"{case}_runout_end": obs["runout_normalized"], f"{case}_t_end_s": float(t[-1]),
            f"{case}_t95_over_T_fall": obs["t95_over_T_fall"],
            f"{case}_p_start_over_weight": _p_early(Path(obs["run"]), obs),
            f"{case}_wall_s": summ.get("wall_time_s", np.nan)}


def _p_early(run: Path, obs: dict, t1: float = 0.3) -> float:
    """Mean basal excess pressure under the initial column over the first ``t1`` s after the
    gate (about 3 T_fall; the same window for runs of any length), over the buoyant weight."""
    from analysis.submerged import read_basal_pressure
    t, p, xs = read_basal_pressure(run / "basal_pressure.csv")
    sel = (t > 0) & (t <= t1)
    return float(p[sel][:, np.asarray(xs) < obs["L0"]].mean() / obs["weight_Pa"])


def coupling(jobs: int) -> None:
    """The small dense demo at 12 DEM steps per fluid step without stabilisation (the old limit)
    and at 12, 48 and 150 with it (150: the Courant limit)."""
    cases = [("ref_c0_n12", 0.0, 12), ("c1_n12", 1.0, 12), ("c1_n48", 1.0, 48), ("c1_n150", 1.0, 150)]
    jl = [(_variant("submerged_dense", f"coupling-{n}", **{"fidelity.bed_stabilisation": c,
                                                           "fidelity.coupling_interval": k}),
           OUT / "coupling" / n) for n, c, k in cases]
    recs = run_all(jl, jobs)
    ref = _series(OUT / "coupling" / cases[0][0])
    rows = []
    for (n, c, k), rec in zip(cases, recs):
        s = _series(OUT / "coupling" / n)
        summ = json.loads((OUT / "coupling" / n / "summary.json").read_text())
        L0 = 0.04
        front_err = float(np.sqrt(np.mean((np.interp(ref["t"], s["t"], s["front"]) - ref["front"]) ** 2)) / L0)
        pb = _binned(s["p"])
        pr = _binned(ref["p"])
        rows.append({"case": n, "bed_stabilisation": c, "coupling_interval": k,
                     "runout": summ["runout_normalized"],
                     "front_rms_vs_ref_over_L0": front_err,
                     "p_binned_rms_vs_ref_Pa": float(np.sqrt(np.nanmean((pb - pr) ** 2))),
                     "p_jitter_Pa": float(np.sqrt(np.mean(np.diff(s["p"][s["p"][:, 0] > 0, 1]) ** 2))),
                     "wall_time_s": summ["wall_time_s"]})
    table = pd.DataFrame(rows)
    atomic_write_text(DATA / "cfddem_coupling_interval.csv", table.to_csv(index=False, float_format="%.4g"))
    print(table.to_string())
    coupling_rondon(jobs)


def coupling_rondon(jobs: int) -> None:
    """The main pair's loose pile (its packing reused) for 0.6 s at 10 and at 140 (the Courant
    limit) DEM steps per fluid step, both stabilised, against the unstabilised run at its limit
    of 1 step: the stabilisation's added inertia where K_e is at its cap."""
    # reference: no stabilisation at its limit (1 DEM step per fluid step for this liquid)
    cases = [("rondon_n1_unstabilised", 1), ("rondon_n10", 10), ("rondon_n12", 12), ("rondon_n140", 140)]
    jl = []
    for name, n in cases:
        scene = _variant("rondon_loose", f"coupling-{name}", **{"fidelity.coupling_interval": n,
                                                                "run.end_time": 0.6, "run.output_interval": 0.02,
                                                                "fidelity.bed_stabilisation": 0.0 if n == 1 else 1.0})
        folder = OUT / "coupling" / name
        if not (folder / "DONE").is_file():
            _reuse_preparation(OUT / "loose", scene, folder)
        jl.append((scene, folder))
    run_all(jl, jobs)
    rows = []
    for (name, n), (_, folder) in zip(cases, jl):
        s = _series(folder)
        summ = json.loads((folder / "summary.json").read_text())
        sel = lambda a, b: (s["p"][:, 0] > a) & (s["p"][:, 0] <= b)  # noqa: E731
        w = summ["basal_pressure"]["buoyant_column_weight_Pa"]
        rows.append({"case": name, "coupling_interval": n,
                     "front_advance_0.6s_mm": 1e3 * (np.interp(0.6, s["t"], s["front"]) - s["front"][0]),
                     "p1_mean_0_0.1s_over_W": float(s["p"][sel(0, 0.1), 1].mean() / w),
                     "p1_mean_0.3_0.6s_over_W": float(s["p"][sel(0.3, 0.6), 1].mean() / w),
                     "wall_time_s": summ["wall_time_s"]})
    table = pd.DataFrame(rows)
    atomic_write_text(DATA / "cfddem_coupling_rondon.csv", table.to_csv(index=False, float_format="%.4g"))
    print(table.to_string())


def _series(run: Path) -> dict:
    ts = pd.read_csv(run / "timeseries.csv")
    p = np.loadtxt(run / "basal_pressure.csv", delimiter=",", skiprows=1)
    return {"t": ts["t"].to_numpy(), "front": ts["front"].to_numpy(), "p": p}


def _binned(p: np.ndarray, width: float = 0.05, end: float = 0.6) -> np.ndarray:
    """Mean excess pressure at the first probe in windows of ``width`` s from the gate to ``end``."""
    edges = np.arange(0.0, end + 1e-9, width)
    idx = np.digitize(p[:, 0], edges)
    return np.array([p[idx == i, 1].mean() if np.any(idx == i) else np.nan for i in range(1, len(edges))])


def tables() -> None:
    """Markdown tables of the contrast, the closure fit and the sensitivity (docs/submerged.md)."""
    c = json.loads((DATA / "submerged_contrast.json").read_text())
    lo, de, da = c["loose"], c["dense"], c["data"]
    fl = {k: pd.read_csv(OUT / k / "timeseries.csv") for k in ("loose", "dense")}

    def at(case, t):
        f = fl[case]
        return (np.interp(t, f["t"], f["front"]) - c[case]["L0"]) / c[case]["L0"]

    def speed(case):
        f = fl[case]
        t, x = f["t"].to_numpy(), f["front"].to_numpy()
        return 1e3 * (x[-1] - np.interp(t[-1] - 1.0, t, x))

    from analysis.submerged import rondon_front
    exp = {k: rondon_front(k) for k in ("loose", "dense")}

    def at_exp(case, t):
        df = exp[case]
        return (np.interp(t, df["t"], df["front_m"]) - df.attrs["L0"]) / df.attrs["L0"]

    def exp_at(t):
        return f"{at_exp('loose', t):.2f} / {at_exp('dense', t):.2f} (ratio {at_exp('dense', t) / at_exp('loose', t):.2f})"

    rows = [("phi0 (measured)", f"{lo['phi0']:.3f}", f"{de['phi0']:.3f}", "", "0.55 / 0.60"),
            ("runout at 1 s", f"{at('loose', 1):.3f}", f"{at('dense', 1):.3f}",
             f"{at('dense', 1) / at('loose', 1):.2f}", exp_at(1.0)),
            ("runout at 3 s", f"{at('loose', 3):.3f}", f"{at('dense', 3):.3f}",
             f"{at('dense', 3) / at('loose', 3):.2f}", exp_at(3.0)),
            ("final runout (L∞ − L0)/L0", f"{lo['runout_normalized']:.3f}", f"{de['runout_normalized']:.3f}",
             f"{c['checks']['runout_ratio']:.2f}", f"{da['loose']['runout_normalized']:.2f} / "
             f"{da['dense']['runout_normalized']:.2f} (ratio {c['checks']['data_runout_ratio']:.2f})"),
            ("time to 0.95 L∞", f"{lo['t95_s']:.2f} s = {lo['t95_over_T_fall']:.0f} T_fall",
             f"{de['t95_s']:.2f} s = {de['t95_over_T_fall']:.0f} T_fall", f"{c['checks']['t95_ratio']:.2f}",
             f"ratio {c['checks']['data_t95_ratio']:.2f}"),
            ("time to 95 % of the runout (L − L0)", f"{lo['t95_runout_s']:.2f} s = {lo['t95_runout_over_T_fall']:.0f} T_fall",
             f"{de['t95_runout_s']:.2f} s = {de['t95_runout_over_T_fall']:.0f} T_fall",
             f"{c['checks']['t95_runout_ratio']:.2f}", f"{da['loose']['t95_runout_s']:.2f} s / "
             f"{da['dense']['t95_runout_s']:.2f} s (ratio {c['checks']['data_t95_runout_ratio']:.2f})"),
            ("front within 1 % of L∞", f"{lo['stop_s']:.2f} s", f"{de['stop_s']:.2f} s",
             f"{c['checks']['stop_ratio']:.2f}", f"ratio {c['checks']['data_stop_ratio']:.2f} (lower bound)"),
            ("stop: front speed below 0.01 L0/s over 2 s",
             f"{lo['stop_creep_s']:.2f} s" + (" (still creeping)" if lo["still_creeping"] else ""),
             f"{'> ' if de['still_creeping'] else ''}{de['stop_creep_s']:.2f} s"
             + (" (still creeping at the end)" if de["still_creeping"] else ""),
             f"{'> ' if c['checks']['stop_creep_ratio_is_lower_bound'] else ''}{c['checks']['stop_creep_ratio']:.2f}",
             "dense data still creeping at 10 s"),
            ("front speed over the last 1 s [mm/s]", f"{speed('loose'):.2f}", f"{speed('dense'):.2f}", "", ""),
            ("basal excess pressure, first %.0f %%, under the column / buoyant weight" % (100 * lo.get("start_fraction", 0.1)),
             f"{lo['start_mean_under_column_Pa'] / lo['weight_Pa']:+.3f}",
             f"{de['start_mean_under_column_Pa'] / de['weight_Pa']:+.3f}", "", "+ / − (abstract)")]
    out = ["| | loose | dense | dense / loose | data (loose / dense) |", "|---|---|---|---|---|"]
    out += [f"| {a} | {b} | {d} | {e} | {f} |" for a, b, d, e, f in rows]
    out.append("")
    yes = {True: "**yes**", False: "no"}
    # a contrast file before issue 14 holds no verdict: judged from its numbers as the ladder's row
    v = c.get("verdict") or next(iter(ladder_table(pair_rows())[1].values()))
    out.append("Criteria (`analysis.submerged.CRITERIA`, section 3): C1 loose %s, C1 dense %s, C2 %s, C3 %s, C4 %s." % (
        yes[v["C1_loose"]], yes[v["C1_dense"]], yes[v["C2_ratio"]], yes[v["C3_t95"]],
        yes[v["C4_signs"]] if "C4_signs" in v else "–"))
    print("\n".join(out) + "\n")
    fit = json.loads((DATA / "submerged_immersed_fit.json").read_text())
    lines = ["| parameter | fit | bootstrap std | 68 % interval | Boyer et al. 2011 / Pailha et al. 2008 |",
             "|---|---|---|---|---|"]
    ref = {"mu_1": "0.32 (held here at the dry μs)", "mu_2": "0.7", "J0": "0.005", "phi_m": "0.585", "K": "≈ 4"}
    for k in ("mu_1", "mu_2", "J0", "phi_m", "K"):
        v = fit[k]
        lines.append(f"| {k} | {v['value']:.4g} | {v['std']:.2g} | [{v['ci'][0]:.4g}, {v['ci'][1]:.4g}] | {ref[k]} |")
    lines.append(f"\n{fit['n_points']} points in {fit['n_blocks']} time blocks, J from {fit['J_range'][0]:.2g} "
                 f"to {fit['J_range'][1]:.2g}; {fit['n_boot']} resamples ({fit['n_failed']} failed).")
    print("\n".join(lines) + "\n")
    t = pd.read_csv(DATA / "submerged_sensitivity.csv")
    cols = [("variant", "{}"), ("loose_phi0", "{:.3f}"), ("dense_phi0", "{:.3f}"), ("loose_runout_at_3s", "{:.3f}"),
            ("dense_runout_at_3s", "{:.3f}"), ("dense_runout_at_6s", "{:.3f}"), ("runout_ratio_at_3s", "{:.2f}"),
            ("loose_p_start_over_weight", "{:+.3f}"), ("dense_p_start_over_weight", "{:+.3f}"),
            ("loose_wall_s", "{:.0f}"), ("dense_wall_s", "{:.0f}")]
    head = ["variant", "φ0 loose", "φ0 dense", "runout loose at 3 s", "runout dense at 3 s", "dense at 6 s",
            "dense/loose at 3 s", "p_e/W loose, 0–0.3 s", "p_e/W dense, 0–0.3 s", "wall loose [s]", "wall dense [s]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in t.iterrows():
        lines.append("| " + " | ".join(f.format(r[c]) if c in r and pd.notna(r[c]) else "–" for c, f in cols) + " |")
    print("\n".join(lines))


# ---- the real-liquid ladder (issue 14, items 1 and 4; docs/submerged.md, section 3) ----------
#: grain sizes of the ladder [m], the largest (cheapest) first
LADDER_D = (2.0e-3, 1.5e-3, 1.0e-3)
#: simulated time after the gate [s]: the times at which the criteria read the data (the data's
#: loose front is at 96 % of its final value by 1.9 s and its dense one at 95 % by 5 s,
#: ../shared/reference/validation-targets.md)
LADDER_END = {"loose": 4.0, "dense": 6.0}      # a literal: the scenes' hashes must not follow an edit elsewhere
#: shorter runs of a rung (changed after the 2 and 1.5 mm runs, docs/submerged.md, section 3): the
#: 1 mm piles run 2 and 2.5 s, since at the registered lengths they would not finish in the
#: session (800 s of wall per simulated second); the larger rungs' piles were at rest within 1 s.
#: Their runouts are still compared with the data at LADDER_END, and each must be at rest at its end
LADDER_END_SHORT = {1.0e-3: {"loose": 2.0, "dense": 2.5}}
#: the dense piles below 2 mm start their packing search at the preparation friction the 2 mm
#: rung's search found (runs/submerged/ladder/d2mm-dense/prep: q = 0.198 for phi0 0.610); a try
#: at 1 mm costs about 9 minutes, and the tolerance still decides
LADDER_DENSE_Q_START = 0.198
def _ladder_label(d: float, case: str) -> str:
    return f"d{1e3 * d:g}mm-{case}"


#: variants of one rung: label -> (d, fidelity changes; None removes a key).  ``grainslip``: the
#: drag on each grain's own slip (the scene default elsewhere), whose kernel viscosity the ladder
#: avoids (docs/submerged.md, section 3; docs/immersed-closures.md, findings 10-11): the size of
#: that choice; ``boyer``: Boyer's suspension viscosity in the liquid (finding 12), the
#: hydrodynamic stress the debiased slip leaves out
LADDER_VARIANTS = {"grainslip": (2.0e-3, {"drag_slip": None, "debias_passes": None}),
                   "boyer": (2.0e-3, {"suspension_viscosity": "boyer"})}


def ladder_jobs(sizes=LADDER_D, realisation: int = 0, variant: str | None = None) -> list[tuple[Path, Path]]:
    """The ladder's (scene, folder) pairs: ``studies.submerged_scaling.scaled_scene(case, d,
    keep="liquid")`` written to runs/submerged/scenes/ladder-LABEL.yaml, run in
    runs/submerged/ladder/LABEL; ``realisation`` k > 0: the same scenes with another seed (other
    insertions and deposits; the base lattice stays), LABEL-sk; ``variant``: a LADDER_VARIANTS entry on its rung,
    LABEL-VARIANT."""
    if variant is not None:
        sizes = (LADDER_VARIANTS[variant][0],)
    jobs = []
    for d in sizes:
        for case in ("loose", "dense"):
            label = (_ladder_label(d, case) + (f"-s{realisation}" if realisation else "")
                     + (f"-{variant}" if variant else ""))
            raw = ladder_scene(d, case, realisation, variant)
            raw["name"] = f"ladder-{label}"
            path = OUT / "scenes" / f"ladder-{label}.yaml"
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, yaml.safe_dump(raw, sort_keys=False))
            jobs.append((path, OUT / "ladder" / label))
    return jobs


def ladder_scene(d: float, case: str, realisation: int = 0, variant: str | None = None) -> dict:
    """The raw scene of one ladder run (see :func:`ladder_jobs`), before its name."""
    from slumplab.engines.column import realisation_seed
    from slumplab.scene import DEFAULTS
    from studies.submerged_scaling import scaled_scene
    raw = scaled_scene(case, d, keep="liquid", end_time=LADDER_END_SHORT.get(d, LADDER_END)[case])
    for k, v in (LADDER_VARIANTS[variant][1] if variant else {}).items():
        if v is None:
            raw["fidelity"].pop(k, None)
        else:
            raw["fidelity"][k] = v
    if case == "dense" and d < max(LADDER_D):
        raw["fidelity"]["preparation_friction_start"] = LADDER_DENSE_Q_START
    if realisation:
        raw["seed"] = realisation_seed(raw.get("seed", DEFAULTS["seed"]), realisation)
    return raw


def _ladder_row(folder: Path, case: str) -> dict:
    """One ladder run's row: its numbers, observables at its end and cost."""
    from analysis.submerged import RONDON_CASES, rondon_front, run_observables, time_scales
    obs = run_observables(folder, start_fraction=CRITERIA["pressure_fraction"])
    summ = json.loads((folder / "summary.json").read_text())
    sc = yaml.safe_load((folder / "scene.yaml").read_text())
    d, eta, H0 = obs["d"], obs["eta_f"], obs["H0"]
    ts = time_scales(H0, obs["rho_s"], obs["rho_f"], eta, d, RONDON_CASES[case]["phi0"])
    f = obs["front"]
    t, x = f["t"].to_numpy(), f["front_m"].to_numpy()
    data = rondon_front(case)
    t_end = float(t[-1])
    # the data at the registered time (a shortened run must be at rest: ``at_rest``)
    x_data = float(np.interp(CRITERIA["data_time_s"][case], data["t"], data["front_m"]))
    setup = json.loads((folder / "setup.json").read_text())
    wall = summ.get("wall_time_s", np.nan)
    return {"case": case, "d_m": d, "eta_Pa_s": eta, "H0_over_d": H0 / d, "stokes": ts["stokes"],
            "J_fall": eta / (obs["weight_Pa"] * ts["T_fall"]), "drain_to_fall": ts["drain_to_fall"],
            "grains": summ.get("n_particles"), "phi0": obs["phi0"], "t_end_s": t_end,
            "runout": (x[-1] - obs["L0"]) / obs["L0"], "data_runout": (x_data - obs["L0"]) / obs["L0"],
            "t95_runout_s": obs["t95_runout_s"], "still_creeping": obs["still_creeping"],
            "at_rest": summ.get("at_rest"),
            "p_start_over_weight": obs.get("start_mean_under_column_Pa", np.nan) / obs["weight_Pa"],
            "p_start_window_s": obs.get("start_window_s", [np.nan, np.nan])[1],
            "coupling_interval": setup.get("coupling_interval"), "bed_stabilisation": setup.get("bed_stabilisation"),
            "grains_lost": summ.get("grains_lost"), "non_finite": summ.get("non_finite"),
            "wall_s": wall, "preparation_s": summ.get("preparation_time_s", np.nan),
            # the coupled collapse's cost per simulated second (the packing is paid once)
            "coupled_per_simulated_s": (summ.get("coupled_time_s", np.nan) / summ.get("simulated_time_s", t_end)
                                        if t_end > 0 else np.nan),
            "settling_speed_m_s": sc["fidelity"].get("settling_speed"),
            **pressure_impulses(folder / "pore_pressure.csv", obs["L0"], obs["weight_Pa"])}


def pressure_impulses(path: Path, L0: float, weight: float) -> dict:
    """The basal excess pressure's time integrals from the gate to the run's end, over the
    buoyant weight [s]: ``column_impulse_s`` (the mean of the probes under the initial column)
    and ``front_impulse_s`` (the probe at 1.5 L0, which the front crosses). Signed, so that the
    probes' step-to-step noise cancels instead of adding up. NaN without the file or the probe."""
    nan = {"column_impulse_s": np.nan, "front_impulse_s": np.nan}
    if not path.is_file():
        return nan
    p = pd.read_csv(path)
    g = p[p["t_s"] >= 0].pivot_table(index="t_s", columns="x_m", values="p_excess_Pa") / weight
    t = g.index.to_numpy()
    under = [x for x in g.columns if x < L0]
    front = [x for x in g.columns if abs(x - 1.5 * L0) < 1e-9]
    if len(t) < 2 or not under:
        return nan
    return {"column_impulse_s": float(np.trapezoid(g[under].mean(axis=1).to_numpy(), t)),
            "front_impulse_s": float(np.trapezoid(g[front[0]].to_numpy(), t)) if front else np.nan}


#: the St-kept pair's label in the ladder's table (section 6 of docs/submerged.md)
PAIR_VARIANT = "St-kept pair, η 0.32 Pa s"


def pair_rows(contrast_json: Path = DATA / "submerged_contrast.json") -> list[dict]:
    """The St-kept pair (``pair``) as two rows of the ladder's table, from its contrast file, so
    that the criteria judge it as they judge a rung (issue 14, item 1). Its basal pressure is left
    out (NaN) unless the file's pressure window is the criteria's (files before issue 14 used the
    first 10 %); its runout is the one at the criteria's times, or, in files before issue 14, the
    final one; the columns the file does not hold are NaN. No file: no rows."""
    if not contrast_json.is_file():
        return []
    from analysis.submerged import data_runout, time_scales
    c = json.loads(contrast_json.read_text())
    rows = []
    for case in ("loose", "dense"):
        o = c[case]
        ts = time_scales(o["H0"], o["rho_s"], o["rho_f"], o["eta_f"], o["d"], o["phi0"])
        same_window = o.get("start_fraction") == CRITERIA["pressure_fraction"]
        rows.append({"variant": PAIR_VARIANT, "case": case, "d_m": o["d"], "eta_Pa_s": o["eta_f"],
                     "H0_over_d": o["H0"] / o["d"], "stokes": ts["stokes"], "drain_to_fall": ts["drain_to_fall"],
                     "J_fall": o["eta_f"] / (o["weight_Pa"] * ts["T_fall"]), "phi0": o["phi0"],
                     # files before issue 14 hold the final front only (past 4 and 6 s)
                     "runout": o.get("runout_at_criteria_time", o["runout_normalized"]),
                     "data_runout": data_runout(case),
                     "t95_runout_s": o["t95_runout_s"], "still_creeping": o["still_creeping"],
                     "p_start_over_weight": (o["start_mean_under_column_Pa"] / o["weight_Pa"]
                                             if same_window and "start_mean_under_column_Pa" in o else np.nan)})
    return rows


def ladder_table(rows: list[dict]) -> tuple[pd.DataFrame, dict]:
    """The ladder's runs as a table (one row per run) and its criteria per grain size and at the
    experiment's 225 um by a straight line in d (module constants; docs/submerged.md, section 3)."""
    t = pd.DataFrame(rows)
    if "variant" not in t:
        t["variant"] = ""
    t["variant"] = t["variant"].fillna("")
    t = t.sort_values(["variant", "d_m", "case"], ascending=[True, False, True]).reset_index(drop=True)
    verdict = {}
    for (variant, d), g in t.groupby(["variant", "d_m"], sort=False):
        if set(g["case"]) != {"loose", "dense"}:
            continue
        lo, de = (g[g["case"] == k].iloc[0] for k in ("loose", "dense"))
        rung = f"{1e3 * d:.3g} mm" + (f", {variant}" if variant else "")
        verdict[rung] = criteria_checks(lo["runout"], de["runout"], lo["data_runout"], de["data_runout"],
                                       de["t95_runout_s"] / lo["t95_runout_s"],
                                       lo["p_start_over_weight"], de["p_start_over_weight"])
    main = t[t["variant"] == ""]
    pairs = main.pivot_table(index="d_m", columns="case", values=["runout", "t95_runout_s"]).dropna()
    if len(pairs) >= 3:            # the registered line runs through three rungs or more
        from analysis.submerged import RONDON
        ex = {}
        for name, y in (("loose", pairs[("runout", "loose")]), ("dense", pairs[("runout", "dense")]),
                        ("t95_ratio", pairs[("t95_runout_s", "dense")] / pairs[("t95_runout_s", "loose")])):
            ex[name] = _extrapolate(pairs.index.to_numpy(), y.to_numpy(), RONDON["d"])
        lo_d = main[main["case"] == "loose"]["data_runout"].iloc[0]
        de_d = main[main["case"] == "dense"]["data_runout"].iloc[0]
        verdict["225 um (straight line in d)"] = {
            **criteria_checks(ex["loose"][0], ex["dense"][0], lo_d, de_d, ex["t95_ratio"][0], np.nan, np.nan),
            "loose_uncertainty": ex["loose"][1], "dense_uncertainty": ex["dense"][1],
            "t95_ratio_uncertainty": ex["t95_ratio"][1]}
    return t, verdict


def _extrapolate(d: np.ndarray, y: np.ndarray, d_target: float) -> tuple[float, float]:
    """A straight line in d through the rungs, at ``d_target``, and its uncertainty: the fit's
    standard error there plus the change when the largest rung is dropped (the line through the
    two smallest), the pre-registered measure of how far a line holds.  Needs three rungs."""
    if len(d) < 3:
        raise ValueError(f"the extrapolation needs three rungs or more (got {len(d)})")
    order = np.argsort(d)
    d, y = d[order], y[order]
    p = np.polyfit(d, y, 1)
    val = float(np.polyval(p, d_target))
    res = y - np.polyval(p, d)
    s2 = float(res @ res) / (len(d) - 2)
    x = np.column_stack([d, np.ones_like(d)])
    cov = s2 * np.linalg.inv(x.T @ x)
    v = np.array([d_target, 1.0])
    unc = float(np.sqrt(v @ cov @ v))
    unc += abs(float(np.polyval(np.polyfit(d[:2], y[:2], 1), d_target)) - val)
    return val, unc


def ladder(jobs: int) -> None:
    """Run the ladder (finished runs reused) and write docs/data/submerged_ladder.csv and
    submerged_ladder.json (the criteria per rung and extrapolated), and the figure."""
    todo = ladder_jobs()
    recs = run_all(todo, jobs)
    # the variants start from their rung's own packings: only the varied key differs
    variant_of, extra = {}, []
    for v in LADDER_VARIANTS:
        for scene, folder in ladder_jobs(variant=v):
            source = OUT / "ladder" / folder.name.rsplit("-", 1)[0]
            if not (folder / "DONE").is_file() and (source / "prep" / "prep_done.json").is_file():
                _reuse_preparation(source, scene, folder)
            extra.append((scene, folder))
            variant_of[folder] = v
    todo += extra
    recs += run_all(extra, jobs)
    rows = []
    for (scene, folder), rec in zip(todo, recs):
        case = folder.name.split("-")[1]
        if (folder / "DONE").is_file():
            rows.append({**_ladder_row(folder, case), "variant": variant_of.get(folder, "")})
        else:
            print(f"submerged: ladder {folder.name}: {rec['status']}", flush=True)
    if not rows:
        raise SystemExit("submerged: no ladder run finished")
    table, verdict = ladder_table(rows + pair_rows())
    atomic_write_text(DATA / "submerged_ladder.csv", table.to_csv(index=False, float_format="%.5g"))
    text = json.dumps({"criteria": CRITERIA, "verdict": verdict}, indent=1, default=float) + "\n"
    atomic_write_text(DATA / "submerged_ladder.json", text)
    _ladder_figure(table, verdict)
    print(ladder_markdown(table, verdict))


def ladder_markdown(table: pd.DataFrame, verdict: dict) -> str:
    """The ladder's tables for docs/submerged.md, section 3: one row per run, then the criteria
    per rung and at 225 um."""
    head = ["d [mm]", "pile", "St", "J_fall", "T_drain/T_fall", "H0/d", "grains", "φ0", "DEM steps per fluid step",
            "runout at the end (s)", "data at 4 s / 6 s", "t95 of the runout [s]", "p_e/W, first 20 %",
            "grains lost", "wall [s] (packing)", "coupled wall per simulated s"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    def f(v, spec="{}"):
        return "–" if v is None or (isinstance(v, float) and not np.isfinite(v)) else spec.format(v)

    for _, r in table.iterrows():
        g = r.get
        end = (f"{r['runout']:.3f}" + (f" ({r['t_end_s']:.1f}, {'at rest' if g('at_rest') else 'NOT at rest'})"
                                       if np.isfinite(g("t_end_s", np.nan)) else ""))
        lines.append(f"| {1e3 * r['d_m']:.3g} | {r['case']}{', ' + r['variant'] if r['variant'] else ''} | "
                     f"{r['stokes']:.2f} | {r['J_fall']:.2g} | {r['drain_to_fall']:.0f} | {r['H0_over_d']:.0f} | {f(g('grains'), '{:.0f}')} | "
                     f"{r['phi0']:.3f} | {f(g('coupling_interval'), '{:.0f}')} | {end} | {r['data_runout']:.2f} | "
                     f"{r['t95_runout_s']:.2f} | {f(g('p_start_over_weight'), '{:+.3f}')} | "
                     f"{f(g('grains_lost'), '{:.0f}')} | {f(g('wall_s'), '{:.0f}')} ({f(g('preparation_s'), '{:.0f}')}) | "
                     f"{f(g('coupled_per_simulated_s'), '{:.0f}')} |")
    yes = {True: "**yes**", False: "no"}
    lines += ["", "| rung | loose / data | dense / data | loose/dense | t95 dense/loose | C1 loose | C1 dense "
              "| C2 | C3 | C4 |", "|---|---|---|---|---|---|---|---|---|---|"]
    for rung, v in verdict.items():
        unc = (lambda k: f" ± {v[k]:.2f}" if k in v else "")
        lines.append(f"| {rung} | {v['loose_over_data']:.2f} ({v['loose_runout']:.2f}{unc('loose_uncertainty')}) | "
                     f"{v['dense_over_data']:.2f} ({v['dense_runout']:.2f}{unc('dense_uncertainty')}) | "
                     f"{v['ratio']:.2f} | {v['t95_ratio']:.2f}{unc('t95_ratio_uncertainty')} | "
                     f"{yes[v['C1_loose']]} | {yes[v['C1_dense']]} | {yes[v['C2_ratio']]} | {yes[v['C3_t95']]} | "
                     f"{yes[v['C4_signs']] if 'C4_signs' in v else '–'} |")
    return "\n".join(lines)


def realisations(jobs: int, n: int, d: float) -> None:
    """``n`` realisations of both piles on the ladder's rung ``d`` (the ladder's own run is the
    first): the basal excess pore pressure averaged over them, with its spread, ->
    docs/data/submerged_{loose,dense}_pore_pressure.csv (t_s, x_m, p_excess_Pa, p_excess_std_Pa,
    n_realisations) and the runout's spread -> docs/data/submerged_realisations.csv."""
    todo = ladder_jobs((d,)) + [j for k in range(1, n) for j in ladder_jobs((d,), k)]
    # the loose piles first: they are the long runs (their sedimentation), so two cores stay
    # busy to the end, and a session stopped early keeps whole loose sets, not halves of each
    todo.sort(key=lambda job: "-dense" in job[1].name)
    run_all(todo, jobs)
    rows, series = [], {"loose": [], "dense": []}
    for scene, folder in todo:
        if not (folder / "DONE").is_file():
            print(f"submerged: {folder.name} did not finish; left out", flush=True)
            continue
        case = folder.name.split("-")[1]
        r = _ladder_row(folder, case)
        rows.append({"run": folder.name, **r})
        series[case].append(pd.read_csv(folder / "pore_pressure.csv"))
    if not rows:
        raise SystemExit("submerged: no realisation run finished")
    atomic_write_text(DATA / "submerged_realisations.csv", pd.DataFrame(rows).to_csv(index=False, float_format="%.5g"))
    for case, frames in series.items():
        if frames:
            atomic_write_text(DATA / f"submerged_{case}_pore_pressure.csv",
                              realisation_mean(frames).to_csv(index=False, float_format="%.6g"))
    t = pd.DataFrame(rows)
    _realisations_figure(todo, d)
    print(t.groupby("case")[["runout", "t95_runout_s", "p_start_over_weight"]].agg(["mean", "std", "count"]))


def _realisations_figure(todo: list[tuple[Path, Path]], d: float) -> None:
    """docs/figures/submerged_realisations.png: each finished realisation's front beside the
    data (above) and, below, the basal excess pressure over the buoyant weight at each probe:
    the mean over the realisations (0.01 s windows, then a 0.05 s running mean) with +- one
    standard deviation shaded."""
    import matplotlib.pyplot as plt
    from analysis.submerged import rondon_front
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 6.4), sharex="col")
    for col, case in enumerate(("loose", "dense")):
        done = [f for _, f in todo if f.name.split("-")[1] == case and (f / "DONE").is_file()]
        axf, axq = axes[0, col], axes[1, col]
        df = rondon_front(case)
        L0 = df.attrs["L0"]
        axf.plot(df["t"], (df["front_m"] - L0) / L0, "k*", ms=6, label="Rondon et al. 2011")
        for f in done:
            ts = pd.read_csv(f / "timeseries.csv")
            axf.plot(ts["t"], (ts["front"] - L0) / L0, lw=1, label=f.name)
        axf.set_title(f"{case}, d = {1e3 * d:g} mm: {len(done)} realisations", fontsize=9)
        axf.set_ylabel("(L - L0)/L0")
        axf.legend(fontsize=6.5)
        if done:
            w = json.loads((done[0] / "summary.json").read_text())["basal_pressure"]["buoyant_column_weight_Pa"]
            m = realisation_mean([pd.read_csv(f / "pore_pressure.csv") for f in done])
            for k, (x, g) in enumerate(m.groupby("x_m")):
                mean = g["p_excess_Pa"].rolling(5, center=True, min_periods=1).mean() / w
                std = g["p_excess_std_Pa"].fillna(0).rolling(5, center=True, min_periods=1).mean() / w
                c = plt.cm.viridis(k / max(1, m["x_m"].nunique() - 1))
                axq.plot(g["t_s"], mean, color=c, lw=1, label=f"x = {x / L0:.2f} L0")
                axq.fill_between(g["t_s"], mean - std, mean + std, color=c, alpha=0.2, lw=0)
        axq.axhline(0, color="k", lw=0.6)
        axq.set_ylabel("p_e / buoyant weight")
        axq.set_xlabel("t after the gate [s]")
        axq.set_title("basal excess pressure: mean of the realisations, ± 1 std", fontsize=9)
        axq.legend(fontsize=6.5, ncol=2)
        axq.set_xscale("symlog", linthresh=1.0)      # the piles move within the first second
        axq.set_xlim(left=0)
    fig.tight_layout()
    fig.savefig(FIG / "submerged_realisations.png", dpi=120)
    plt.close(fig)


def realisation_mean(frames: list[pd.DataFrame], dt: float = 0.01) -> pd.DataFrame:
    """The mean and standard deviation over realisations of ``pore_pressure.csv`` tables (t_s,
    x_m, p_excess_Pa), each first averaged over windows of ``dt`` s from the gate (the probes'
    step-to-step noise is grain-scale; docs/submerged.md, section 6.3) and cut to the shortest."""
    binned = []
    for f in frames:
        # complete windows only: a run's last, partial one would carry its noise unaveraged
        f = f[(f["t_s"] >= 0) & (f["t_s"] < np.floor(f["t_s"].max() / dt) * dt)].copy()
        f["t_s"] = (np.floor(f["t_s"] / dt) + 0.5) * dt
        binned.append(f.groupby(["t_s", "x_m"], as_index=False)["p_excess_Pa"].mean())
    t_end = min(b["t_s"].max() for b in binned)
    allr = pd.concat([b[b["t_s"] <= t_end + 1e-12].assign(r=i) for i, b in enumerate(binned)])
    g = allr.groupby(["t_s", "x_m"])["p_excess_Pa"]
    out = pd.DataFrame({"p_excess_Pa": g.mean(), "p_excess_std_Pa": g.std(ddof=1), "n_realisations": g.count()})
    return out.reset_index()


def _ladder_figure(table: pd.DataFrame, verdict: dict) -> None:
    """docs/figures/submerged_ladder.png: the runout against d for both piles, the data at the
    experiment's d, the straight-line extrapolation with its uncertainty and the St-kept pair's
    final runouts (docs/data/submerged_contrast.json); the basal excess pressure of the first 20 %
    against d.  docs/figures/submerged_ladder_fronts.png: the fronts and the basal pressure under
    the column against time, every rung beside the data."""
    import matplotlib.pyplot as plt
    from analysis.submerged import RONDON, read_basal_pressure, rondon_front
    main = table[table["variant"] == ""]
    ex = verdict.get("225 um (straight line in d)")
    colours = {"loose": "tab:orange", "dense": "tab:blue"}
    pair = DATA / "submerged_contrast.json"
    pair = json.loads(pair.read_text()) if pair.is_file() else None
    fig, (ax, axp, axi) = plt.subplots(1, 3, figsize=(14.0, 3.8))
    for case, colour in colours.items():
        g = main[main["case"] == case]
        ax.plot(1e3 * g["d_m"], g["runout"], "o-", color=colour, label=f"CFD-DEM {case}, the experiment's liquid")
        ax.plot([1e3 * RONDON["d"]], [g["data_runout"].iloc[0]], "*", ms=12, color=colour,
                label=f"Rondon et al. 2011, {case}")
        if ex is not None:
            ax.errorbar([1e3 * RONDON["d"]], [ex[f"{case}_runout"]], yerr=[ex[f"{case}_uncertainty"]],
                        fmt="s", mfc="none", color=colour, capsize=3)
            ax.plot([1e3 * RONDON["d"], 1e3 * g["d_m"].min()], [ex[f"{case}_runout"], g["runout"].iloc[-1]],
                    ":", color=colour, lw=0.8)
        if pair is not None:
            ax.plot([2.0], [pair[case]["runout_normalized"]], "x", ms=8, color=colour,
                    label=f"St-kept pair {case} (η 0.32 Pa s), final")
        axp.plot(1e3 * g["d_m"], g["p_start_over_weight"], "o-", color=colour, label=case)
        if "column_impulse_s" in g:
            axi.plot(1e3 * g["d_m"], g["column_impulse_s"], "o-", color=colour, label=f"{case}, under the column")
            axi.plot(1e3 * g["d_m"], g["front_impulse_s"], "s--", color=colour, mfc="none",
                     label=f"{case}, at 1.5 L0 (the front's path)")
    for a, ylabel, title, zero in (
            (ax, "runout (L - L0)/L0 at the run's end", "runout against grain size (squares: a line in d to 225 µm)",
             False),
            (axp, "basal excess pressure / buoyant weight", "under the column, first 20 % of each collapse", True),
            (axi, "∫ p_e / W dt over the run [s]", "basal excess pressure's impulse", True)):
        if zero:
            a.axhline(0, color="k", lw=0.6)
        a.set_xlabel("grain diameter d [mm]")
        a.set_ylabel(ylabel)
        a.set_title(title, fontsize=9)
        a.set_xlim(0, 2.2)
        a.legend(fontsize=6.5)
    fig.tight_layout()
    fig.savefig(FIG / "submerged_ladder.png", dpi=130)
    plt.close(fig)

    fig, axes = plt.subplots(2, 2, figsize=(10.0, 6.4), sharex="col")
    sizes = sorted(main["d_m"].unique(), reverse=True)
    shades = {d: plt.cm.viridis(0.15 + 0.7 * k / max(1, len(sizes) - 1)) for k, d in enumerate(sizes)}
    for col, case in enumerate(("loose", "dense")):
        axf, axq = axes[0, col], axes[1, col]
        df = rondon_front(case)
        L0 = df.attrs["L0"]
        axf.plot(df["t"], (df["front_m"] - L0) / L0, "k*", ms=6, label="Rondon et al. 2011")
        for _, r in main[main["case"] == case].iterrows():
            run = OUT / "ladder" / _ladder_label(r["d_m"], case)
            ts = pd.read_csv(run / "timeseries.csv")
            axf.plot(ts["t"], (ts["front"] - L0) / L0, color=shades[r["d_m"]], label=f"d = {1e3 * r['d_m']:.3g} mm")
            t, p, xs = read_basal_pressure(run / "basal_pressure.csv")
            keep = t >= 0
            under = np.asarray(xs) < L0
            w = json.loads((run / "summary.json").read_text())["basal_pressure"]["buoyant_column_weight_Pa"]
            n = max(1, int(round(0.05 / max(np.median(np.diff(t[keep])), 1e-12))))
            y = pd.Series(p[keep][:, under].mean(axis=1) / w).rolling(n, center=True, min_periods=1).mean()
            axq.plot(t[keep], y, color=shades[r["d_m"]], label=f"d = {1e3 * r['d_m']:.3g} mm")
        axf.set_title(f"{case}: front", fontsize=9)
        axf.set_ylabel("(L - L0)/L0")
        axf.legend(fontsize=7)
        axq.axhline(0, color="k", lw=0.6)
        axq.set_title(f"{case}: basal excess pressure under the column (0.05 s running mean)", fontsize=9)
        axq.set_ylabel("p_e / buoyant weight")
        axq.set_xlabel("t after the gate [s]")
        axq.set_xscale("symlog", linthresh=0.5)
    fig.tight_layout()
    fig.savefig(FIG / "submerged_ladder_fronts.png", dpi=120)
    plt.close(fig)


def makespan(durations: list[float], workers: int) -> float:
    """The wall time of jobs of these ``durations`` run in this order on ``workers`` workers, each
    job going to the first worker free (as :func:`run_all`'s pool hands them out)."""
    free = [0.0] * max(1, workers)
    for d in durations:
        k = min(range(len(free)), key=free.__getitem__)
        free[k] += d
    return max(free)


def make_time(jobs: int, realisations_n: int = 3, realisation_d: float = min(LADDER_D)) -> dict:
    """What ``make submerged`` costs from scratch, composed from its runs' own measured times
    (each folder's solver and analysis time in summary.json), scheduled as the stages run them
    (the ladder, its variants, then the realisations with the loose piles first) on ``jobs``
    workers -> docs/data/submerged_make_time.json.  The runs shared the cores two at a time,
    as ``--jobs 2`` does."""
    # (jobs, whether their packing is copied from their rung's run: the variants')
    stages = [(ladder_jobs(), False), ([j for v in LADDER_VARIANTS for j in ladder_jobs(variant=v)], True),
              (sorted([j for k in range(1, realisations_n) for j in ladder_jobs((realisation_d,), k)],
                      key=lambda job: "-dense" in job[1].name), False)]
    runs, wall, missing = [], 0.0, []
    for stage, copied_packing in stages:
        costs = []
        for _, folder in stage:
            summary = folder / "summary.json"
            if not (folder / "DONE").is_file() or not summary.is_file():
                missing.append(folder.name)
                continue
            sm = json.loads(summary.read_text())
            # a copied packing keeps its source's preparation time in the summary: not paid again
            c = (float(sm["coupled_time_s"]) if copied_packing else float(sm["solver_time_s"])) \
                + float(sm.get("analysis_time_s", 0.0))
            costs.append(c)
            runs.append({"run": folder.name, "solver_s": sm["solver_time_s"],
                         "preparation_s": sm.get("preparation_time_s"), "cost_s": c})
        wall += makespan(costs, jobs)
    out = {"jobs": jobs, "runs": runs, "missing": missing, "core_hours": sum(r["cost_s"] for r in runs) / 3600,
           "wall_hours": wall / 3600}
    atomic_write_text(DATA / "submerged_make_time.json", json.dumps(out, indent=1) + "\n")
    print(f"make submerged from scratch: {out['wall_hours']:.2f} h on {jobs} workers, "
          f"{out['core_hours']:.2f} core-hours, {len(runs)} runs" + (f"; not finished: {missing}" if missing else ""))
    return out


STAGES = {"pair": lambda a: pair(a.jobs), "figures": lambda a: figures(),
          "closure": lambda a: closure(), "coupling": lambda a: coupling(a.jobs),
          "sensitivity": lambda a: sensitivity(a.jobs), "tables": lambda a: tables(),
          "ladder": lambda a: ladder(a.jobs),
          "realisations": lambda a: realisations(a.jobs, a.realisations, a.realisation_d),
          "cost": lambda a: make_time(a.jobs, a.realisations, a.realisation_d)}


def main(argv: list[str] | None = None) -> int:
    return run_stages(__doc__, STAGES, argv, default=["pair", "figures", "closure"], add_arguments=_options)


def _options(p) -> None:
    p.add_argument("--realisations", type=int, default=3,
                   help="realisations: runs of each pile, the ladder's own included (default 3)")
    p.add_argument("--realisation-d", type=float, default=min(LADDER_D), choices=LADDER_D,
                   help=f"realisations: the rung's grain diameter [m], one of {LADDER_D} (default {min(LADDER_D):g})")


if __name__ == "__main__":
    raise SystemExit(main())
