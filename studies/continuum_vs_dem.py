"""The dry continuum against its grains, like for like and field by field (``make continuum-vs-dem``).

    python -m studies.continuum_vs_dem [maps] [sweep] [scatter] [figures] [tables] [front_depth] [--aspects A ...]

(default: all but front_depth, in that order)

Like for like: the same grains (the default scene's 2 mm beads, friction 0.5, rolling friction 0,
as in the incline calibration that gave mu(I), docs/data/closure_incline.yaml), the same column
and domain, the same periodic slab (5 d), and the continuum started at the DEM run's *measured*
phi0 and stopped at the DEM run's last time (the continuum's height creeps after arrest, so both
are read at one time).  The continuum's other settings (mesh: 20 cells across L0, regularisation,
solver controls) are those of continuum_reference/scenes/default.yaml and the engine's defaults,
whatever they are when the study runs; nothing numerical is set here.

* ``maps``: the a = 2 pair.  The DEM run is runs/continuum-vs-dem/dem-a_2 (the DEM default scene,
  dem_cases/scenes/default.yaml; a finished copy or link of ``make run`` output is reused, else it
  is run on one rank); the continuum run runs/continuum-vs-dem/continuum-a_2.  At t = 0.05, 0.1,
  0.2, 0.4 s and the last time the DEM dumps are coarse-grained (Gaussian kernel, width 1 d, on the
  continuum's own cell centres, so nothing is interpolated) and compared with the continuum's
  |u|, p (pGranular), gamma_dot and I: relative L2 over the cells that are granular on both sides
  (DEM phi > phi0 / 2, continuum alpha > 1/2), RMS of log10 for gamma_dot and I, the area mismatch
  of the granular regions and of the static zones (|u| < ``STATIC_FRACTION`` sqrt(g H0); their
  areas also at 0.3 and 3 times that threshold), the
  creep rate inside the static zones and the state of the front (median I, p, speed in the last
  ``FRONT_ZONE_D`` grain diameters behind each side's own front) ->
  docs/data/continuum_vs_dem_fields.csv, docs/data/continuum_vs_dem_zones.csv, and the
  coarse-grained DEM fields cached in runs/continuum-vs-dem/dem-a_2-cg.npz.
* ``sweep``: a = 0.5, 1, 2, 4, 6, 8 (``--aspects``): the DEM batch
  dem_cases/batches/aspect_sweep_like_continuum.yaml (runs/dem-like-continuum/a_*, the folders
  ``python -m slumplab batch`` uses; a = 2 is the maps pair) and the continuum on each DEM run's
  column, domain and measured phi0 -> docs/data/continuum_vs_dem_sweep.csv.  One solver at a time,
  one rank each; finished runs are reused.
* ``scatter``: the a = 2, 0.5 and 1 DEM runs again from a second seed (another packing and size draw) ->
  docs/data/continuum_vs_dem_scatter.csv: the run-to-run scale the continuum's misfit is set against.
* ``figures``: docs/figures/continuum_vs_dem_maps_kinematics.png (|u|, gamma_dot),
  continuum_vs_dem_maps_stress.png (p, I), continuum_vs_dem_sweep.png; ``tables``: the markdown of
  docs/validation-continuum.md section 4.
* ``front_depth``: the final front of the finished DEM and projection-continuum runs read at a
  quarter grain, and at about one and two grains of deposit (solid depths FRONT_DEPTHS_D) ->
  docs/data/continuum_vs_dem_front_depth.csv (seconds; it runs nothing).
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from analysis import compare_fields as cf
from analysis import foam
from analysis.closures import read_closure
from analysis.wellposed import well_posed_window
from slumpcore import G
from slumplab.batch import expand_batch
from slumplab.run import run_scene
from slumplab.scene import load_scene, parse_yaml, scene_from_dict
from studies._study import DOCS_DATA, DOCS_FIGURES, REPO, RUNS, run_stages

OUT = RUNS / "continuum-vs-dem"
DEM_SCENE = REPO / "dem_cases" / "scenes" / "default.yaml"
CONTINUUM_SCENE = REPO / "continuum_reference" / "scenes" / "default.yaml"
BATCH = REPO / "dem_cases" / "batches" / "aspect_sweep_like_continuum.yaml"
CLOSURE = REPO / "docs" / "data" / "closure_incline.yaml"
TIMES = (0.05, 0.1, 0.2, 0.4)          # plus the last common time
ASPECTS = ("0.5", "1", "2", "4", "6", "8")
CG_WIDTH_D = 1.0                      # kernel width in grain diameters
STATIC_FRACTION = 1e-3                # static zone: |u| < this x sqrt(g H0)
STATIC_SENSITIVITY = (0.3, 3.0)       # the static areas also at these multiples of the threshold
FRONT_ZONE_D = 5.0                    # the front zone: this many d behind the front
FIELDS = ("speed", "p", "gamma_dot", "I")
LOG_FIELDS = ("gamma_dot", "I")


# ---- runs ---------------------------------------------------------------------------------------
def _finished(folder: Path) -> dict | None:
    return json.loads((folder / "summary.json").read_text()) if (folder / "DONE").is_file() else None


def _run(scene_dict: dict, folder: Path, nprocs: int = 1) -> dict:
    """A run folder's summary: reused when finished, else run (resumed) on ``nprocs`` ranks."""
    return _finished(folder) or run_scene(scene_from_dict(scene_dict), folder, nprocs=nprocs)


def dem_runs() -> dict[str, tuple[dict, Path]]:
    """Aspect ratio label -> (DEM scene dict, run folder): the batch's runs and a = 2 (the default)."""
    spec, runs = expand_batch(BATCH)
    out = RUNS / spec["name"]
    table = {name.split("_", 1)[1]: (data, out / name) for name, data in runs.items()}
    table["2"] = (load_scene(DEM_SCENE).data, OUT / "dem-a_2")
    return table


def continuum_like(dem_scene: dict, dem_summary: dict, name: str, cells: int | None = None) -> dict:
    """The continuum default scene on the DEM run's column and domain, from its measured phi0, to
    its last time; everything else (mesh, closure, regularisation) as the continuum default."""
    sc = parse_yaml(CONTINUUM_SCENE.read_text())
    sc["name"] = name
    sc["column"] = dict(dem_scene["column"])
    sc["domain"] = dict(dem_scene["domain"])
    sc["grains"] = dict(dem_scene["grains"])
    sc["packing"] = {"volume_fraction": round(float(dem_summary["initial_volume_fraction"]), 4)}
    t_end = math.ceil(float(dem_summary["simulated_time_s"]) / 0.01 - 1e-6) * 0.01
    sc["run"] = dict(sc["run"], end_time=round(t_end, 2))
    if cells is not None:
        sc["fidelity"] = dict(sc["fidelity"], cells_across_length=int(cells))
    return sc


def _dem_from_table(a: str) -> dict | None:
    """The committed sweep row's DEM values of aspect ratio ``a`` (20-cell row), as the keys of a
    DEM summary that :func:`continuum_like` and :func:`sweep` read, or None."""
    path = DOCS_DATA / "continuum_vs_dem_sweep.csv"
    if not path.is_file():
        return None
    d = pd.read_csv(path)
    r = d[(d.aspect_ratio == float(a)) & (d.cells_across_length == 20)]
    if r.empty:
        return None
    r = r.iloc[0]
    return {"initial_volume_fraction": float(r.phi0), "simulated_time_s": float(r.end_time_s),
            "runout_normalized": float(r.dem_runout), "final_height_normalized": float(r.dem_height),
            "duration_s": float(r.dem_duration_s), "n_particles": int(r.dem_grains),
            "wall_time_s": float(r.dem_wall_s), "mpi_ranks": int(r.dem_ranks)}


def _coupling() -> str:
    """The continuum's pressure coupling in these runs: the continuum default scene's, else the
    engine's default (slumplab.scene.CONTINUUM_FIDELITY)."""
    from slumplab.scene import CONTINUUM_FIDELITY
    fid = parse_yaml(CONTINUUM_SCENE.read_text()).get("fidelity", {})
    return str(fid.get("pressure_coupling", CONTINUUM_FIDELITY["pressure_coupling"]))


def pair(a: str, continuum_ranks: int = 1, cells: int | None = None,
         dem_from_table: bool = False) -> tuple[dict, dict, Path, Path]:
    """Run (or reuse) the DEM and the continuum run of aspect ratio ``a``; their summaries and
    folders.  ``dem_from_table``: when the DEM run folder is not finished, take its values from
    the committed sweep table instead of running it (another mesh for the continuum only)."""
    dem_scene, dem_folder = dem_runs()[a]
    s_dem = (_finished(dem_folder) or (_dem_from_table(a) if dem_from_table else None)
             or _run(dem_scene, dem_folder))
    folder = continuum_folder(a, cells)
    s_con = _run(continuum_like(dem_scene, s_dem, f"continuum-vs-dem-{folder.name[len('continuum-'):]}", cells),
                 folder, nprocs=continuum_ranks)
    return s_dem, s_con, dem_folder, folder


def continuum_folder(a: str, cells: int | None = None) -> Path:
    """The continuum run folder of aspect ratio ``a`` on ``cells`` across L0 (None: the scene's
    mesh), on the current coupling (the PISO runs keep their untagged folders)."""
    tag = "" if cells is None else f"_c{int(cells)}"      # another mesh than the scene's
    if _coupling() != "piso":
        tag += f"_{_coupling()}"
    return OUT / f"continuum-a_{a}{tag}"


# ---- fields -------------------------------------------------------------------------------------
def continuum_fields(case: Path, t: float) -> tuple[float, np.ndarray, np.ndarray, dict]:
    """The continuum's fields at the write time nearest ``t``: (time, xs, zs, {name: [ix, iz]})."""
    C, _ = foam.read_centres(case)
    tt, folder = min(foam.time_dirs(case), key=lambda tp: abs(tp[0] - t))
    out = {}
    for key, fname in (("alpha", "alpha.granular"), ("U", "U"), ("p", "pGranular"),
                       ("gamma_dot", "gammaDot"), ("I", "I")):
        v = foam.read_field(folder / fname)
        if len(v) == 1 and len(C) > 1:
            v = np.repeat(v, len(C), axis=0)
        xs, zs, out[key] = cf.structured(C, v)
    U = out.pop("U")
    out["speed"] = np.hypot(U[..., 0], U[..., 2])
    return tt, xs, zs, out


def dem_fields(run: Path, times, xs: np.ndarray, zs: np.ndarray) -> dict[float, dict]:
    """Coarse-grained DEM fields on the grid (xs, zs) at the frames nearest ``times``
    (cached in OUT/<run name>-cg.npz): {t: {phi, speed, p, gamma_dot, I: [ix, iz]}}."""
    from analysis.cg import CoarseGrainer
    from analysis.cli_cg import _run_params, _select, _sources
    from analysis.stress import cg_contacts, read_materials, run_timestep

    cache = OUT / f"{run.name}-cg.npz"
    key = np.array([CG_WIDTH_D, *times, len(xs), len(zs)])
    if cache.is_file():
        z = np.load(cache)
        if z["key"].shape == key.shape and np.allclose(z["key"], key):
            return {float(t): {f: z[f"{f}_{k}"] for f in ("phi", "speed", "p", "gamma_dot", "I")}
                    for k, t in enumerate(z["t"])}
    args = argparse.Namespace(source=str(run), contacts=None, thickness=None, diameter=None,
                              density=None, dt=None)
    items, params = _sources(args)
    params.update(_run_params(run))
    dt = run_timestep(run) or params["dt"]
    items = _select(items, list(times), params["dt"])
    mat = run / "materials_run.liggghts"
    materials = read_materials(mat) if mat.is_file() else None
    d = params["diameter"]
    cg = CoarseGrainer(xs, zs, CG_WIDTH_D * d, kernel="gauss", thickness=params["thickness"],
                       diameter=d)
    res, store = {}, {"key": key}
    for k, (step, load, load_c) in enumerate(items):
        df = load().data
        contacts, damping, _ = cg_contacts(df, load_c() if load_c else None, materials, dt)
        cg.compute(df[["x", "y", "z"]].to_numpy(float), df[["vx", "vy", "vz"]].to_numpy(float),
                   df["mass"].to_numpy(float), df["radius"].to_numpy(float), contacts=contacts,
                   density=params["density"], point_stress=damping)
        v = cg.velocity
        f = {"phi": cg.volume_fraction, "speed": np.hypot(v[..., 0], v[..., 2]),
             "p": cg.pressure, "gamma_dot": cg.shear_rate, "I": cg.inertial_number}
        t = step * params["dt"]
        res[t] = {n: np.array(a, dtype=float) for n, a in f.items()}
        for n, a in res[t].items():
            store[f"{n}_{k}"] = a
        print(f"cg: t = {t:.3f} s ({k + 1}/{len(items)})", flush=True)
    store["t"] = np.array(list(res))
    np.savez_compressed(cache, **store)
    return res


def compare(dem: dict, con: dict, phi0: float, H0: float, d: float, xs: np.ndarray) -> tuple[list[dict], dict]:
    """Norms per field and the zone measures of one time (see the module docstring)."""
    g_dem = dem["phi"] > 0.5 * phi0
    g_con = con["alpha"] > 0.5
    both = g_dem & g_con
    rows = []
    for f in FIELDS:
        rows.append({"field": f, "relative_l2": cf.relative_l2(con[f], dem[f], both),
                     "rms_log10": cf.rms_log_difference(con[f], dem[f], both) if f in LOG_FIELDS else np.nan,
                     "dem_median": float(np.nanmedian(np.where(both, dem[f], np.nan))),
                     "continuum_median": float(np.nanmedian(np.where(both, con[f], np.nan))),
                     "n_cells": int(both.sum())})
    u_static = STATIC_FRACTION * math.sqrt(G * H0)
    s_dem = cf.static_mask(dem["speed"], g_dem, u_static)
    s_con = cf.static_mask(con["speed"], g_con, u_static)
    X = np.broadcast_to(xs[:, None], g_dem.shape)
    # each side's front zone: its granular cells within FRONT_ZONE_D d of its farthest granular
    # cell (the DEM's saltating grains ahead of it are too sparse to count as granular)
    tip_dem = float(X[g_dem].max()) if g_dem.any() else np.nan
    tip_con = float(X[g_con].max()) if g_con.any() else np.nan
    fz_dem = g_dem & (X > tip_dem - FRONT_ZONE_D * d)
    fz_con = g_con & (X > tip_con - FRONT_ZONE_D * d)
    lo, hi = well_posed_window(*(read_closure(CLOSURE, require=("mu_s", "mu_2", "I0"))[k]
                                 for k in ("mu_s", "mu_2", "I0")))

    def med(a, m):
        return float(np.nanmedian(a[m])) if m.any() else np.nan

    def share(a, m, cond):
        v = a[m]
        v = v[np.isfinite(v)]
        return float(np.mean(cond(v))) if v.size else np.nan

    zone = {"granular_area_dem_cm2": float(g_dem.sum()) * _cell(xs) * 1e4,
            "granular_area_continuum_cm2": float(g_con.sum()) * _cell(xs) * 1e4,
            "granular_mismatch": cf.region_mismatch(g_con, g_dem),
            "static_threshold_m_s": u_static,
            "static_area_dem_cm2": float(s_dem.sum()) * _cell(xs) * 1e4,
            "static_area_continuum_cm2": float(s_con.sum()) * _cell(xs) * 1e4,
            "static_mismatch": cf.region_mismatch(s_con, s_dem),
            **{f"static_area_{side}_cm2_x{k:g}": float(cf.static_mask(src["speed"], g, k * u_static).sum())
               * _cell(xs) * 1e4 for k in STATIC_SENSITIVITY
               for side, src, g in (("dem", dem, g_dem), ("continuum", con, g_con))},
            "static_gamma_dot_dem": med(dem["gamma_dot"], s_dem),
            "static_gamma_dot_continuum": med(con["gamma_dot"], s_con),
            "static_speed_dem": med(dem["speed"], s_dem),
            "static_speed_continuum": med(con["speed"], s_con),
            "front_I_dem": med(dem["I"], fz_dem), "front_I_continuum": med(con["I"], fz_con),
            "front_p_dem": med(dem["p"], fz_dem), "front_p_continuum": med(con["p"], fz_con),
            "front_speed_dem": med(dem["speed"], fz_dem), "front_speed_continuum": med(con["speed"], fz_con),
            "front_above_window_dem": share(dem["I"], fz_dem, lambda v: v > hi),
            "front_above_window_continuum": share(con["I"], fz_con, lambda v: v > hi),
            "below_window_dem": share(dem["I"], g_dem, lambda v: v < lo),
            "below_window_continuum": share(con["I"], g_con, lambda v: v < lo)}
    return rows, zone


def _cell(xs: np.ndarray) -> float:
    h = float(np.median(np.diff(xs)))
    return h * h


def _front(ts: pd.DataFrame, t: float) -> tuple[float, float, float]:
    """Front, wall height and farthest grain (x_max) of a timeseries at the row nearest ``t``."""
    r = ts.iloc[int(np.argmin(np.abs(ts["t"].to_numpy() - t)))]
    return float(r["front"]), float(r["wall_height"]), float(r.get("x_max", np.nan))


def maps_data() -> tuple[dict, dict, np.ndarray, np.ndarray, list[float], dict]:
    """Both runs of the a = 2 pair, the fields at the compared times and the scene numbers."""
    s_dem, s_con, dem_folder, con_folder = pair("2")
    case = con_folder / "case"
    t_last = min(s_dem["simulated_time_s"], foam.time_dirs(case)[-1][0])
    times = [t for t in TIMES if t < t_last - 0.005] + [float(t_last)]
    xs, zs, _ = cf.structured(foam.read_centres(case)[0], np.zeros(len(foam.read_centres(case)[0])))
    dem = dem_fields(dem_folder, times, xs, zs)
    con = {}
    for t in times:
        tt, _, _, con[t] = continuum_fields(case, t)
    dem_t = sorted(dem)
    pairs = {t: (dem[min(dem_t, key=lambda s: abs(s - t))], con[t]) for t in times}
    sc = yaml.safe_load((dem_folder / "scene.yaml").read_text())
    info = {"L0": sc["column"]["length"], "H0": s_dem["initial_height_m"],
            "d": s_dem["grain_diameter_m"], "phi0": s_dem["initial_volume_fraction"],
            "ts_dem": pd.read_csv(dem_folder / "timeseries.csv"),
            "ts_con": pd.read_csv(con_folder / "timeseries.csv")}
    return pairs, info, xs, zs, times, {"dem": s_dem, "continuum": s_con}


def maps(args: argparse.Namespace) -> None:
    """Norms and zone measures of the a = 2 pair at equal times."""
    OUT.mkdir(parents=True, exist_ok=True)
    pairs, info, xs, zs, times, _ = maps_data()
    rows, zones = [], []
    for t in times:
        dem, con = pairs[t]
        f_d, h_d, x_d = _front(info["ts_dem"], t)
        f_c, h_c, _ = _front(info["ts_con"], t)
        r, z = compare(dem, con, info["phi0"], info["H0"], info["d"], xs)
        L0 = info["L0"]
        rows += [dict(t=round(t, 3), **x) for x in r]
        z.update(front_dem_L0=f_d / L0, front_continuum_L0=f_c / L0, wall_height_dem_L0=h_d / L0,
                 wall_height_continuum_L0=h_c / L0, farthest_grain_ahead_of_front_d=(x_d - f_d) / info["d"])
        zones.append(dict(t=round(t, 3), **z))
        print(pd.DataFrame(r).to_string(index=False), flush=True)
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(DOCS_DATA / "continuum_vs_dem_fields.csv", index=False, float_format="%.4g")
    pd.DataFrame(zones).to_csv(DOCS_DATA / "continuum_vs_dem_zones.csv", index=False, float_format="%.4g")


# ---- sweep --------------------------------------------------------------------------------------
def sweep(args: argparse.Namespace) -> None:
    """DEM and continuum runout, height and duration for each aspect ratio, one run at a time."""
    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    for a in args.aspects:
        s_dem, s_con, _, _ = pair(a, continuum_ranks=args.np, cells=args.cells,
                                  dem_from_table=args.dem_from_table)
        row = {"aspect_ratio": float(a),
               "dem_runout": s_dem["runout_normalized"], "continuum_runout": s_con["runout_normalized"],
               "dem_height": s_dem["final_height_normalized"],
               "continuum_height": s_con["final_height_normalized"],
               "dem_duration_s": s_dem["duration_s"], "continuum_duration_s": s_con["duration_s"],
               "end_time_s": s_con["simulated_time_s"], "phi0": s_dem["initial_volume_fraction"],
               "dem_grains": s_dem["n_particles"], "continuum_cells": s_con["n_cells"],
               "cells_across_length": s_con["cells_across_length"],
               "dem_wall_s": s_dem["wall_time_s"], "dem_ranks": s_dem["mpi_ranks"],
               "continuum_wall_s": s_con["wall_time_s"], "continuum_ranks": s_con["mpi_ranks"],
               "continuum_solver_s": s_con.get("solver_time_s"), "pressure_coupling": _coupling()}
        for q in ("runout", "height", "duration_s"):
            kd, kc = (f"dem_{q}", f"continuum_{q}")
            row[f"{q.replace('_s', '')}_ratio"] = row[kc] / row[kd]
        rows.append(row)
        print(row, flush=True)
        _write_sweep(rows)


def _write_sweep(rows: list[dict]) -> None:
    """The sweep table with ``rows`` replacing the committed rows of the same aspect ratio and
    mesh (a run of some aspect ratios keeps the others' rows, measured in earlier study runs)."""
    out = DOCS_DATA / "continuum_vs_dem_sweep.csv"
    new = pd.DataFrame(rows)
    if out.is_file():
        old = pd.read_csv(out)
        if "pressure_coupling" not in old:                # the rows before the projection: PISO
            old["pressure_coupling"] = "piso"
        old["pressure_coupling"] = old["pressure_coupling"].fillna("piso")
        key = ["aspect_ratio", "cells_across_length", "pressure_coupling"]
        same = old.set_index(key).index.isin(new.set_index(key).index)
        new = pd.concat([old[~same], new], ignore_index=True)
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    new.sort_values(["pressure_coupling", "cells_across_length", "aspect_ratio"],
                    ascending=[True, False, True]).to_csv(
        out, index=False, float_format="%.4g")


# ---- DEM scatter -----------------------------------------------------------------------------------
SEEDS = (15485863, 32452843)            # the scenes' seed, then another prime
SCATTER_ASPECTS = ("2", "0.5", "1")


def scatter(args: argparse.Namespace) -> None:
    """The DEM runs again from another seed (packing and size draw): how far their runout moves."""
    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    for a in SCATTER_ASPECTS:
        dem_scene, folder = dem_runs()[a]
        for seed in SEEDS:
            if seed == dem_scene["seed"]:
                data, where = dem_scene, folder
            else:
                data = dict(dem_scene, seed=seed, name=f"{dem_scene['name']}-seed2")
                where = OUT / f"dem-a_{a}-seed{seed}"
            s = _run(data, where)
            rows.append({"aspect_ratio": float(a), "seed": data["seed"], "runout": s["runout_normalized"],
                         "height": s["final_height_normalized"], "duration_s": s["duration_s"],
                         "phi0": s["initial_volume_fraction"], "grains": s["n_particles"],
                         "wall_s": s["wall_time_s"], "ranks": s["mpi_ranks"]})
            print(rows[-1], flush=True)
            DOCS_DATA.mkdir(parents=True, exist_ok=True)
            pd.DataFrame(rows).to_csv(DOCS_DATA / "continuum_vs_dem_scatter.csv", index=False,
                                      float_format="%.4g")


# ---- figures and tables -------------------------------------------------------------------------
_STYLE = {"speed": ("|u| [m/s]", True, 1e-5, 1.5), "p": ("p [Pa]", False, 0.0, 800.0),
          "gamma_dot": ("$\\dot\\gamma$ [1/s]", True, 1e-2, 1e2), "I": ("I", True, 1e-4, 1.0)}


def plot_maps(pairs, info, xs, zs, times, fields, axes=None):
    """Rows = times, for each field two columns DEM | continuum, the static zones' boundaries."""
    import matplotlib.pyplot as plt
    from analysis._figures import axes_grid
    fig, axes = axes_grid(axes, len(times), 2 * len(fields), (5.2 * len(fields), 1.3 * len(times) + 0.9),
                          "plot_maps", sharex=True, sharey=True, layout="constrained")
    u_static = STATIC_FRACTION * math.sqrt(G * info["H0"])
    xmax = max(float(np.max(np.broadcast_to(xs[:, None], d["phi"].shape)[d["phi"] > 0.5 * info["phi0"]]))
               for d, _ in pairs.values()) + 0.01
    for r, t in enumerate(times):
        dem, con = pairs[t]
        g_d, g_c = dem["phi"] > 0.5 * info["phi0"], con["alpha"] > 0.5
        for c, f in enumerate(fields):
            label, log, lo, hi = _STYLE[f]
            ax = axes[r, 2 * c:2 * c + 2]
            cf.plot_map_pair(xs, zs, np.where(g_d, dem[f], np.nan), np.where(g_c, con[f], np.nan),
                             cf.static_mask(dem["speed"], g_d, u_static),
                             cf.static_mask(con["speed"], g_c, u_static), log=log, vmin=lo, vmax=hi,
                             labels=(f"DEM {label}", f"continuum {label}") if r == 0 else ("", ""),
                             ax=ax)
            if r == len(times) - 1:
                fig.colorbar(ax[1].collections[0], ax=list(axes[:, 2 * c:2 * c + 2].ravel()), fraction=0.04,
                             pad=0.01, label=label)
        axes[r, 0].set_ylabel(f"t = {t:.2f} s")
    for ax in axes.ravel():
        ax.set_xlim(0, xmax)
        ax.set_ylim(0, info["H0"] * 1.05)
        ax.tick_params(labelsize=6)
    fig.suptitle(f"a = 2: coarse-grained DEM (w = {CG_WIDTH_D:g} d) | continuum mu(I), 20 cells/L0\n"
                 f"white: static-zone boundary |u| < {u_static * 1e3:.2g} mm/s (dashed on the continuum: "
                 f"the DEM's)", fontsize=9)
    return axes


def figures(args: argparse.Namespace) -> None:
    import matplotlib.pyplot as plt
    from analysis._figures import save_figure
    DOCS_FIGURES.mkdir(parents=True, exist_ok=True)
    if (OUT / "continuum-a_2" / "DONE").is_file():
        pairs, info, xs, zs, times, _ = maps_data()
        for name, fields in (("kinematics", ("speed", "gamma_dot")), ("stress", ("p", "I"))):
            save_figure(lambda: plot_maps(pairs, info, xs, zs, times, fields)[0, 0].figure,
                        DOCS_FIGURES / f"continuum_vs_dem_maps_{name}.png", dpi=110, tight=False)
    sw = DOCS_DATA / "continuum_vs_dem_sweep.csv"
    if sw.is_file():
        d = pd.read_csv(sw)
        if "pressure_coupling" not in d:
            d["pressure_coupling"] = "piso"
        d["pressure_coupling"] = d["pressure_coupling"].fillna("piso")

        def draw():
            fig, ax = plt.subplots(1, 3, figsize=(11, 3.4))
            for k, (q, lab) in enumerate((("runout", "(L∞ − L0) / L0"), ("height", "H∞ / L0"),
                                          ("duration_s", "duration [s]"))):
                dem = d.drop_duplicates("aspect_ratio").sort_values("aspect_ratio")
                ax[k].plot(dem["aspect_ratio"], dem[f"dem_{q}"], "ks-", label="DEM, periodic 5 d slab")
                for j, ((coupling, cells), g) in enumerate(d.groupby(["pressure_coupling", "cells_across_length"])):
                    g = g.sort_values("aspect_ratio")
                    ax[k].plot(g["aspect_ratio"], g[f"continuum_{q}"], "o-" if coupling != "piso" else "o:",
                               mfc="none" if coupling == "piso" else None, color=f"C{j}",
                               label=f"continuum mu(I), {coupling}, {cells:g} cells/L0")
                ax[k].set_xscale("log"); ax[k].set_xlabel("a = H0 / L0"); ax[k].set_ylabel(lab)
                # the aspect ratios themselves as ticks (log minor labels overlap)
                ax[k].set_xticks(sorted(d["aspect_ratio"].unique()))
                ax[k].xaxis.set_major_formatter(plt.FormatStrFormatter("%g"))
                ax[k].xaxis.set_minor_formatter(plt.NullFormatter())
                ax[k].grid(alpha=0.3, which="both")
            ax[0].set_yscale("log"); ax[0].legend(fontsize=7)
            fig.suptitle("like for like: same grains (rolling friction 0), column, slab and phi0", fontsize=9)
            return fig
        save_figure(draw, DOCS_FIGURES / "continuum_vs_dem_sweep.png", dpi=110)


def tables(args: argparse.Namespace) -> None:
    f, z, s = (DOCS_DATA / f"continuum_vs_dem_{n}.csv" for n in ("fields", "zones", "sweep"))
    if f.is_file():
        d = pd.read_csv(f)
        print("| t [s] | " + " | ".join(FIELDS) + " | RMS log10 γ̇ | RMS log10 I | cells |")
        print("|---" * (len(FIELDS) + 4) + "|")
        for t, g in d.groupby("t"):
            g = g.set_index("field")
            print(f"| {t:g} | " + " | ".join(f"{g.loc[k, 'relative_l2']:.2f}" for k in FIELDS)
                  + f" | {g.loc['gamma_dot', 'rms_log10']:.2f} | {g.loc['I', 'rms_log10']:.2f} | "
                  f"{int(g['n_cells'].iloc[0])} |")
    if z.is_file():
        print(pd.read_csv(z).T.to_string())
    if s.is_file():
        d = pd.read_csv(s)
        print("| a | DEM (L∞−L0)/L0 | continuum | ratio | DEM H∞/L0 | continuum | ratio | DEM duration [s] "
              "| continuum | ratio | φ0 | grains | cells | DEM wall [s] | continuum wall [s] |")
        print("|---" * 15 + "|")
        for _, r in d.iterrows():
            coupling = r.get("pressure_coupling") if isinstance(r.get("pressure_coupling"), str) else "piso"
            mesh = f" ({r.cells_across_length:g} cells/L0, {coupling})"
            print(f"| {r.aspect_ratio:g}{mesh} | {r.dem_runout:.2f} | {r.continuum_runout:.2f} | {r.runout_ratio:.2f} | "
                  f"{r.dem_height:.2f} | {r.continuum_height:.2f} | {r.height_ratio:.2f} | "
                  f"{r.dem_duration_s:.2f} | {r.continuum_duration_s:.2f} | {r.duration_ratio:.2f} | "
                  f"{r.phi0:.3f} | {int(r.dem_grains)} | {int(r.continuum_cells)} | "
                  f"{r.dem_wall_s:.0f} ({int(r.dem_ranks)} rank{'s' if r.dem_ranks > 1 else ''}) | "
                  f"{r.continuum_wall_s:.0f}{_ranks(r, 'continuum_ranks')} |")


def _ranks(r: pd.Series, key: str) -> str:
    """`` (N ranks)`` when a row ran on more than one rank (older rows have no such column)."""
    n = r.get(key)
    return f" ({int(n)} ranks)" if n is not None and not pd.isna(n) and n > 1 else ""


#: solid-equivalent depths [d] at which the front is read by the ``front_depth`` stage: the
#: quarter grain of both engines' runout, and a deposit about one and two grains thick at phi 0.6
FRONT_DEPTHS_D = (0.25, 0.6, 1.2)


def front_depth(args: argparse.Namespace) -> None:
    """The final front of every finished DEM and continuum run (the current coupling's folders) of ``--aspects`` read at
    the solid depths FRONT_DEPTHS_D (both engines' rule: a d-wide bin of the DEM, a cell column of
    the continuum, belongs to the deposit when its solid depth reaches the depth) ->
    docs/data/continuum_vs_dem_front_depth.csv (a diagnostic added after the converged-mesh stage,
    docs/validation-continuum.md 4.2)."""
    from analysis.collapse import dump_files, iter_frames
    from analysis.profile import front_position
    rows = []
    for a in args.aspects:
        dem_scene, dem_folder = dem_runs()[a]
        L0 = float(dem_scene["column"]["length"])
        s_dem = _finished(dem_folder)
        if s_dem:
            d = float(s_dem["grain_diameter_m"])
            last = None
            for fr in iter_frames(dump_files(dem_folder / "post")[-1]):     # the final frame
                last = fr
            g = last.data[last.data["type"] == 1]
            x, r = g["x"].to_numpy(), g["radius"].to_numpy()
            W = float(dem_scene["domain"]["thickness"])
            for m in FRONT_DEPTHS_D:
                rows.append({"aspect_ratio": float(a), "engine": "dem", "cells_across_length": np.nan,
                             "solid_depth_d": m,
                             "runout": (front_position(x, r, W, d, min_depth=m) - L0) / L0})
        for cells in (10, 20, 40, 80):
            # the projection runs of the sweep (20 cells: the scene's mesh, an untagged folder)
            folder = continuum_folder(a, None if cells == 20 else cells)
            s_con = _finished(folder)
            if not s_con:
                continue
            d, phi = float(s_con["grain_diameter_m"]), float(s_con["initial_volume_fraction"])
            for m in FRONT_DEPTHS_D:
                h = foam.collapse_history(folder / "case", 1.0, 1.0, front_threshold=m * d / phi, every=10 ** 6)
                rows.append({"aspect_ratio": float(a), "engine": "continuum", "cells_across_length": cells,
                             "solid_depth_d": m, "runout": (float(h.series["front"].iloc[-1]) - L0) / L0})
    df = pd.DataFrame(rows)
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    df.to_csv(DOCS_DATA / "continuum_vs_dem_front_depth.csv", index=False, float_format="%.4g")
    with pd.option_context("display.width", 200):
        print(df.pivot_table(index=["aspect_ratio", "engine", "cells_across_length"], columns="solid_depth_d",
                             values="runout", dropna=False).dropna(how="all").to_string())


STAGES = {"maps": maps, "sweep": sweep, "scatter": scatter, "figures": figures, "tables": tables,
          "front_depth": front_depth}


def _options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--aspects", nargs="+", default=list(ASPECTS),
                   help="aspect ratios of the sweep (default: " + " ".join(ASPECTS) + ")")
    p.add_argument("--cells", type=int, default=None,
                   help="sweep: cells across L0 of the continuum runs (default: the scene's 20)")
    p.add_argument("--dem-from-table", action="store_true",
                   help="sweep: a DEM run not on this machine is read from the committed table")
    p.add_argument("--np", type=int, default=1,
                   help="sweep: MPI ranks of the continuum runs (default 1; the DEM runs on 1)")


def main(argv=None) -> int:
    return run_stages(__doc__, STAGES, argv, add_arguments=_options,
                      default=("maps", "sweep", "scatter", "figures", "tables"))


if __name__ == "__main__":
    raise SystemExit(main())
