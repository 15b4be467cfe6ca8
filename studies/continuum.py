"""The continuum reference study (``make continuum-study``): exact check, mesh convergence, DEM.

    python -m studies.continuum [bagnold] [convergence] [convergence_bg] [dem] [hard] [figures] [tables]

(default: all, in that order; about 1.5 h on 2 shared cores)

* ``bagnold``: steady incline flow on 5 ... 80 cells against the Bagnold solution (error of the
  velocity profile and of the flux, wall time) -> runs/continuum-study/bagnold.csv
* ``convergence`` / ``convergence_bg``: the default scene's a = 2 collapse
  (continuum_reference/scenes/default.yaml, domain cut to 0.22 m x 0.085 m, 0.45 s) with 10, 20
  and 40 cells across L0, cap-and-floor / Barker-Gray regularisation -> convergence.csv (runout,
  height, observed order, Richardson estimate, wall time)
* ``dem``: the dry DEM batch's scenes (runs/dem-aspect-sweep/scenes) rerun by the continuum engine
  (same column, domain and measured phi0; mu(I) from docs/data/closure_incline.yaml) -> dem.csv
* ``hard``: an a = 10 column, regularised and not -> hard.csv (finished, or the solver's message)
* ``figures``: docs/figures/continuum_*.png from those tables; ``tables``: their markdown

Every collapse is a run folder under runs/continuum-study/ (finished ones are reused).  Needs the
solver (``make solvers``).
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from analysis import foam
from analysis.closures import bagnold_flux, bagnold_profile, read_closure
from slumpcore import G
from slumplab.engines.continuum import Rheology, run_solver, write_incline_case
from slumplab.run import run_scene
from slumplab.scene import parse_yaml, scene_from_dict
from studies._study import DOCS_DATA, DOCS_FIGURES, REPO, RUNS, run_stages

OUT = RUNS / "continuum-study"
FIG = DOCS_FIGURES
CLOSURE = "docs/data/closure_incline.yaml"
DEM_SWEEP = RUNS / "dem-aspect-sweep"
MESHES = (10, 20, 40)
DEM_PERIODIC = DOCS_DATA / "dem_aspect_sweep_periodic.csv"


def _closure() -> dict:
    """mu_s, mu_2, I0 and phi_max of the incline closure."""
    return read_closure(REPO / CLOSURE, require=("mu_s", "mu_2", "I0", "phi_max"))


def _u_bagnold(z, h: float, angle: float, rh: Rheology):
    """The Bagnold velocity profile of the rheology ``rh`` (:func:`analysis.closures.bagnold_profile`)."""
    return bagnold_profile(z, h, angle, rh.mu_s, rh.mu_2, rh.I0, rh.d, rh.phi)


def _q_bagnold(h: float, angle: float, rh: Rheology) -> float:
    return bagnold_flux(h, angle, rh.mu_s, rh.mu_2, rh.I0, rh.d, rh.phi)


def _with_periodic(d: pd.DataFrame) -> pd.DataFrame:
    """Add the periodic-slab DEM sweep (no side walls) to the continuum-vs-DEM table."""
    if not DEM_PERIODIC.is_file():
        return d
    p = pd.read_csv(DEM_PERIODIC)[["aspect_ratio", "runout_normalized", "final_height_normalized"]]
    p = p.rename(columns={"runout_normalized": "dem_periodic_runout",
                          "final_height_normalized": "dem_periodic_height"})
    return d.merge(p, on="aspect_ratio", how="left")


def _run(scene_dict: dict, name: str) -> dict:
    """One continuum collapse into runs/continuum-study/<name> (reused when finished)."""
    folder = OUT / name
    if (folder / "DONE").is_file():
        return json.loads((folder / "summary.json").read_text())
    return run_scene(scene_from_dict(scene_dict), folder, nprocs=1, force=True)


def bagnold() -> pd.DataFrame:
    """Velocity-profile and flux error of the steady incline against Bagnold, against mesh size."""
    rh0 = _closure()
    rows = []
    for n in (5, 10, 20, 40, 80):
        for angle in (22.0, 26.0):
            h = 0.02
            # the cap rule of the collapse runs: 1000 x the viscosity scale rho sqrt(g h) h
            rho = rh0["phi_max"] * 2500.0
            rh = Rheology(mu_s=rh0["mu_s"], mu_2=rh0["mu_2"], I0=rh0["I0"], d=0.002,
                               rho_s=2500.0, phi=rh0["phi_max"],
                               eta_max=1000.0 * rho * math.sqrt(G * h) * h, source=CLOSURE)
            case = write_incline_case(OUT / "bagnold" / f"n{n}_a{angle:g}", rh, angle, h, n,
                                           end_time=8.0, write_interval=1.0)
            rc, log, wall = run_solver(case)
            z, U = foam.column_profile(case, "U")
            u = U[:, 0]
            ue = _u_bagnold(z, h, angle, rh)
            us = float(_u_bagnold(h, h, angle, rh))
            q = float(np.sum(u) * h / n)
            rows.append({"cells": n, "angle_deg": angle, "profile_error": float(np.max(np.abs(u - ue)) / us),
                         "flux_error": q / _q_bagnold(h, angle, rh) - 1.0,
                         "surface_speed_error": float(u[-1] / _u_bagnold(z[-1], h, angle, rh) - 1),
                         "wall_time_s": wall, "ok": rc == 0})
            print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(OUT / "bagnold.csv", index=False)
    return df


def observed_order(f: list[float], r: float = 2.0) -> tuple[float, float]:
    """Observed order p and Richardson estimate from three meshes refined by ``r`` (coarse first)."""
    f1, f2, f3 = f
    d1, d2 = f2 - f1, f3 - f2
    if d1 == 0 or d2 == 0 or d1 / d2 <= 0:
        return float("nan"), float("nan")
    p = math.log(d1 / d2) / math.log(r)
    return p, f3 + d2 / (r**p - 1.0)


#: The numerics these stages' committed numbers were measured on (docs/validation-continuum.md
#: sections 2-3: PISO, 3 outer x 6 pressure correctors, Co 0.2), pinned so that they regenerate
#: whatever the engine's default (since the projection stage of docs/accuracy-cost.md: the
#: projection at Co 1)
STUDY_NUMERICS = {"courant_number": 0.2, "outer_correctors": 3, "pressure_correctors": 6,
                  "pressure_coupling": "piso"}


def convergence_scene(base: dict, reg: str, n: int) -> dict:
    """The default column in a domain cut to what it needs (runout ~ 0.17 m), until the front has
    reached 95 % of its runout (~0.3 s): the 40-cell mesh is affordable."""
    sc = dict(base, name=f"conv-{reg}-n{n}", domain=dict(base["domain"], length=0.22, height=0.085),
              run=dict(base["run"], end_time=0.45))
    sc["continuum"] = dict(base["continuum"], regularisation=reg)
    sc["fidelity"] = dict(base.get("fidelity", {}), cells_across_length=n, **STUDY_NUMERICS)
    return sc


def convergence(regs=("lagree",)) -> pd.DataFrame:
    """The default scene's a = 2 collapse on the meshes of ``MESHES``, for each regularisation."""
    base = parse_yaml((REPO / "continuum_reference" / "scenes" / "default.yaml").read_text())
    rows = []
    for reg in regs:
        for n in MESHES:
            s = _run(convergence_scene(base, reg, n), f"conv-{reg}-n{n}")
            rows.append({"regularisation": reg, "cells_across_length": n, "cell_size_d": 20 / n,
                         "n_cells": s["n_cells"], "runout_normalized": s["runout_normalized"],
                         "final_height_normalized": s["final_height_normalized"],
                         "duration_s": s["duration_s"], "wall_time_s": s["wall_time_s"],
                         "solver_time_s": s["solver_time_s"], "mass_relative_change": s["mass_relative_change"],
                         "ill_posed_fraction": s["ill_posed_fraction"]})
            print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    if (OUT / "convergence.csv").is_file():     # keep the other regularisation's rows
        old = pd.read_csv(OUT / "convergence.csv")
        df = pd.concat([old[~old["regularisation"].isin(regs)], df], ignore_index=True)
    for reg, g in df.groupby("regularisation"):
        g = g.sort_values("cells_across_length")
        for col in ("runout_normalized", "final_height_normalized"):
            p, ext = observed_order(list(g[col]))
            df.loc[g.index, col + "_order"] = p
            df.loc[g.index, col + "_richardson"] = ext
            df.loc[g.index, col + "_error_vs_richardson"] = (g[col] - ext).abs() / abs(ext) if np.isfinite(ext) else np.nan
    df.to_csv(OUT / "convergence.csv", index=False)
    return df


def convergence_bg() -> pd.DataFrame:
    """The same three meshes with the partial regularisation of Barker & Gray 2017."""
    return convergence(("barker-gray",))


def dem_scene(dem_scene_dict: dict, a: str, phi0: float, n: int) -> dict:
    """The DEM sweep's scene of aspect ratio ``a`` for the continuum engine: same column and
    domain, the DEM run's measured phi0, ``n`` cells across L0, mu(I) from ``CLOSURE``."""
    sc = dict(dem_scene_dict)
    sc.update(name=f"continuum-a_{a}", engine="continuum",
              packing={"volume_fraction": round(float(phi0), 4)})
    sc["fidelity"] = dict(sc.get("fidelity", {}), cells_across_length=n, **STUDY_NUMERICS)
    sc["run"] = dict(sc["run"], end_time=max(1.0, float(sc["run"]["end_time"])))
    sc["continuum"] = {"closure": CLOSURE}
    return sc


def dem(aspects=("0.5", "1", "2", "3.33", "6.26"), n: int = 10) -> pd.DataFrame:
    """The dry DEM batch's columns rerun by the continuum engine."""
    rows = []
    for a in aspects:
        dem_run = DEM_SWEEP / f"a_{a}"
        s_dem = json.loads((dem_run / "summary.json").read_text())
        sc = dem_scene(parse_yaml((DEM_SWEEP / "scenes" / f"a_{a}.yaml").read_text()), a,
                       s_dem["initial_volume_fraction"], n)
        s = _run(sc, f"dem-a_{a}")
        rows.append({"aspect_ratio": float(a), "continuum_runout": s["runout_normalized"],
                     "dem_runout": s_dem["runout_normalized"],
                     "continuum_height": s["final_height_normalized"],
                     "dem_height": s_dem["final_height_normalized"],
                     "continuum_duration_s": s["duration_s"], "dem_duration_s": s_dem["duration_s"],
                     "continuum_wall_s": s["wall_time_s"], "dem_wall_s": s_dem["wall_time_s"],
                     "n_cells": s["n_cells"], "dem_grains": s_dem["n_particles"]})
        print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(OUT / "dem.csv", index=False)
    return df


def hard_scene(reg: str) -> dict:
    """The a = 10 column (L0 = 2 cm, d = 1 mm, 5 cells across L0) with regularisation ``reg``."""
    return {"name": f"hard-a10-{reg}", "engine": "continuum",
            "column": {"length": 0.02, "height": 0.2},
            "domain": {"length": 0.38, "height": 0.21, "thickness": 0.01},
            "grains": {"diameter": 0.001}, "packing": {"volume_fraction": 0.6}, "fluid": "air",
            "run": {"end_time": 1.2, "output_interval": 0.02},
            "fidelity": {"cells_across_length": 5, **STUDY_NUMERICS},
            "continuum": {"closure": CLOSURE, "regularisation": reg}}


def hard() -> pd.DataFrame:
    """a = 10 (issue 6, item 5): a tall column with long creeping regions, regularised and not."""
    rows = []
    for reg in ("lagree", "none"):
        try:
            s = _run(hard_scene(reg), f"hard-a10-{reg}")
            rows.append({"regularisation": reg, "finished": True, "runout_normalized": s["runout_normalized"],
                         "final_height_normalized": s["final_height_normalized"],
                         "front_reached_end_wall": s["front_reached_end_wall"],
                         "wall_time_s": s["wall_time_s"], "message": ""})
        except RuntimeError as exc:
            rows.append({"regularisation": reg, "finished": False, "message": str(exc)[:300]})
        print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(OUT / "hard.csv", index=False)
    return df


def figures() -> None:
    import matplotlib.pyplot as plt

    FIG.mkdir(parents=True, exist_ok=True)
    if (OUT / "bagnold.csv").is_file():
        b = pd.read_csv(OUT / "bagnold.csv")
        fig, ax = plt.subplots(figsize=(5, 3.6))
        for angle, g in b.groupby("angle_deg"):
            ax.loglog(g["cells"], g["profile_error"], "o-", label=f"profile, {angle:g} deg")
            ax.loglog(g["cells"], g["flux_error"].abs(), "s--", label=f"|flux|, {angle:g} deg")
        ax.axhline(0.02, color="k", lw=0.8, ls=":", label="2 % (test tolerance)")
        ax.set_xlabel("cells across the flowing depth"); ax.set_ylabel("relative error")
        ax.set_title("steady incline vs Bagnold"); ax.legend(fontsize=7); ax.grid(alpha=0.3, which="both")
        fig.tight_layout(); fig.savefig(FIG / "continuum_bagnold_error.png", dpi=120); plt.close(fig)
        # profile on 20 cells
        rh0 = _closure()
        rh = Rheology(mu_s=rh0["mu_s"], mu_2=rh0["mu_2"], I0=rh0["I0"], d=0.002, rho_s=2500.0,
                           phi=rh0["phi_max"])
        fig, ax = plt.subplots(figsize=(4.5, 3.6))
        for angle in (22.0, 26.0):
            case = OUT / "bagnold" / f"n20_a{angle:g}"
            if case.is_dir():
                z, U = foam.column_profile(case, "U")
                zz = np.linspace(0, 0.02, 200)
                ax.plot(_u_bagnold(zz, 0.02, angle, rh), zz / 0.002, "k-", lw=0.8)
                ax.plot(U[:, 0], z / 0.002, "o", ms=3, label=f"slumpMuIFoam, {angle:g} deg")
        ax.set_xlabel("u [m/s]"); ax.set_ylabel("z / d"); ax.set_title("incline: 20 cells, line: Bagnold")
        ax.legend(fontsize=7); fig.tight_layout()
        fig.savefig(FIG / "continuum_bagnold_profile.png", dpi=120); plt.close(fig)
    if (OUT / "convergence.csv").is_file():
        c = pd.read_csv(OUT / "convergence.csv")
        fig, axs = plt.subplots(1, 2, figsize=(8, 3.4))
        for reg, g in c.groupby("regularisation"):
            axs[0].plot(g["cells_across_length"], g["runout_normalized"], "o-", label=reg)
            axs[1].loglog(g["n_cells"], g["wall_time_s"], "o-", label=reg)
        axs[0].set_xscale("log", base=2); axs[0].set_xlabel("cells across L0")
        axs[0].set_xticks(list(MESHES)); axs[0].set_xticklabels([str(m) for m in MESHES])
        axs[0].minorticks_off()
        axs[0].set_ylabel("(L - L0) / L0"); axs[0].set_title("a = 2 runout against mesh"); axs[0].legend()
        axs[1].set_xlabel("cells"); axs[1].set_ylabel("wall time [s] (shared machine)")
        axs[1].set_title("cost"); axs[1].xaxis.set_minor_formatter(plt.NullFormatter())
        for ax in axs:
            ax.grid(alpha=0.3, which="both")
        fig.tight_layout(); fig.savefig(FIG / "continuum_convergence.png", dpi=120); plt.close(fig)
        # deposit profiles on the three meshes
        fig, ax = plt.subplots(figsize=(7, 3.2))
        for n in MESHES:
            run = OUT / f"conv-lagree-n{n}"
            if (run / "DONE").is_file():
                C, _ = foam.read_centres(run / "case")
                t, last = foam.time_dirs(run / "case")[-1]
                x, h = foam.height_profile(C, foam.read_field(last / "alpha.granular"))
                ax.plot(x / 0.04, h / 0.04, label=f"{n} cells across L0")
        _dem_profile(ax, DEM_SWEEP / "a_2")
        ax.set_xlabel("x / L0"); ax.set_ylabel("h / L0"); ax.set_xlim(0, 5); ax.legend(fontsize=7)
        ax.set_title("a = 2 final deposit"); fig.tight_layout()
        fig.savefig(FIG / "continuum_deposit_meshes.png", dpi=120); plt.close(fig)
    if (OUT / "dem.csv").is_file():
        d = _with_periodic(pd.read_csv(OUT / "dem.csv"))
        fig, ax = plt.subplots(figsize=(5, 3.8))
        a = np.linspace(0.4, 9, 200)
        ax.plot(a, np.minimum(1.2 * a, 1.9 * a ** (2 / 3)), "k--", lw=0.8, label="Lube et al. 2005")
        ax.plot(a, np.minimum(1.8 * a, 2.3 * a ** (2 / 3)), "k:", lw=0.8, label="Lajeunesse et al. 2005")
        ax.plot(a, np.minimum(2.2 * a, 3.9 * a ** 0.7), "c-.", lw=0.8, label="Lagree et al. 2011 (mu(I))")
        ax.plot(d["aspect_ratio"], d["dem_runout"], "s", label="DEM, walled slab")
        if "dem_periodic_runout" in d:
            ax.plot(d["aspect_ratio"], d["dem_periodic_runout"], "^", label="DEM, periodic slab")
        ax.plot(d["aspect_ratio"], d["continuum_runout"], "o", label="continuum mu(I), 10 cells/L0")
        ax.set_xscale("log"); ax.set_yscale("log"); ax.set_xlabel("a = H0 / L0")
        ax.set_ylabel("(L - L0) / L0"); ax.legend(fontsize=7); ax.grid(alpha=0.3, which="both")
        fig.tight_layout(); fig.savefig(FIG / "continuum_vs_dem_runout.png", dpi=120); plt.close(fig)
        # front against time, scaled by sqrt(H0/g)
        fig, ax = plt.subplots(figsize=(5.5, 3.8))
        for k, a_s in enumerate(d["aspect_ratio"]):
            key = f"{a_s:g}"
            col = f"C{k}"
            for run, style, lab in ((OUT / f"dem-a_{key}", "-", "continuum"), (DEM_SWEEP / f"a_{key}", "--", "DEM")):
                ts = run / "timeseries.csv"
                if ts.is_file():
                    s = pd.read_csv(ts)
                    sc = yaml.safe_load((run / "scene.yaml").read_text())
                    L0, H0 = sc["column"]["length"], sc["column"]["height"]
                    ax.plot(s["t"] / math.sqrt(H0 / G), (s["front"] - L0) / L0, style, color=col,
                            label=f"a = {key} {lab}")
        ax.set_xlabel("t / sqrt(H0 / g)"); ax.set_ylabel("(L(t) - L0) / L0"); ax.set_xlim(0, 8)
        ax.legend(fontsize=6, ncol=2); ax.grid(alpha=0.3)
        fig.tight_layout(); fig.savefig(FIG / "continuum_vs_dem_front.png", dpi=120); plt.close(fig)


def tables() -> None:
    """Print the markdown tables of docs/validation-continuum.md from the study's CSVs."""
    if (OUT / "convergence.csv").is_file():
        c = pd.read_csv(OUT / "convergence.csv")
        print("| regularisation | cells across L0 | cell / d | cells | (L∞−L0)/L0 | H∞/L0 | duration [s] "
              "| wall [s] | ill-posed share |")
        print("|---|---|---|---|---|---|---|---|---|")
        for _, r in c.iterrows():
            print(f"| {r.regularisation} | {r.cells_across_length} | {r.cell_size_d:g} | {r.n_cells} | "
                  f"{r.runout_normalized:.3f} | {r.final_height_normalized:.3f} | {r.duration_s:.2f} | "
                  f"{r.wall_time_s:.0f} | {r.ill_posed_fraction:.2f} |")
        for reg, g in c.groupby("regularisation"):
            g = g.iloc[0]
            print(f"{reg}: runout order {g.runout_normalized_order:.2f}, Richardson "
                  f"{g.runout_normalized_richardson:.3f}; height order {g.final_height_normalized_order:.2f}, "
                  f"Richardson {g.final_height_normalized_richardson:.3f}")
    if (OUT / "dem.csv").is_file():
        d = _with_periodic(pd.read_csv(OUT / "dem.csv"))
        print("| a | continuum (L∞−L0)/L0 | DEM walled | DEM periodic | continuum H∞/L0 | DEM walled "
              "| DEM periodic | continuum duration [s] | DEM | cells | grains | continuum wall [s] | DEM wall [s] |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for _, r in d.iterrows():
            print(f"| {r.aspect_ratio:g} | {r.continuum_runout:.2f} | {r.dem_runout:.2f} | "
                  f"{r.dem_periodic_runout:.2f} | {r.continuum_height:.2f} | {r.dem_height:.2f} | "
                  f"{r.dem_periodic_height:.2f} | "
                  f"{r.continuum_duration_s:.2f} | {r.dem_duration_s:.2f} | {r.n_cells} | {r.dem_grains} | "
                  f"{r.continuum_wall_s:.0f} | {r.dem_wall_s:.0f} |")


def _dem_profile(ax, run: Path) -> None:
    """The DEM run's final deposit profile (from its last grain dump), if the dumps are there."""
    try:
        from analysis.io import dump_files, iter_frames
        from analysis.profile import height_profile
        files = dump_files(run / "post")
        fr = list(iter_frames(files[-1]))[-1]
        g = fr.data[fr.data["type"] == 1]
        x, h = height_profile(g["x"].to_numpy(), g["z"].to_numpy(), g["radius"].to_numpy(), 0.004)
        ax.step(x / 0.04, h / 0.04, "k", where="mid", lw=0.8, label="DEM (top of the grains)")
    except Exception as exc:  # the comparison figure is still useful without it
        print(f"no DEM profile from {run}: {exc}")


# ---- stages -------------------------------------------------------------------------------------
def _stage(fn):
    """A stage of ``fn()``: the study's folder made first."""
    def stage(args: argparse.Namespace) -> None:
        OUT.mkdir(parents=True, exist_ok=True)
        fn()
    stage.__doc__ = fn.__doc__
    return stage


STAGES = {name: _stage(fn) for name, fn in (
    ("bagnold", bagnold), ("convergence", convergence), ("convergence_bg", convergence_bg),
    ("dem", dem), ("hard", hard), ("figures", figures), ("tables", tables))}


def main(argv=None) -> int:
    return run_stages(__doc__, STAGES, argv)


if __name__ == "__main__":
    raise SystemExit(main())
