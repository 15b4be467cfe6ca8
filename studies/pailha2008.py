"""Pailha, Nicolas & Pouliquen 2008's sudden-tilt avalanches on the submerged continuum
(``make pailha2008``; docs/submerged-continuum.md, "Validation against Pailha et al. 2008").

    python -m studies.pailha2008 [runs] [tables] [figures] [--jobs N]

(default: all, in that order)

* ``runs``: the 1-D periodic incline (slumplab.engines.submerged_continuum.write_incline_case)
  for each initial solid fraction of the data, each closure of :data:`CLOSURES` and each mesh of
  :data:`MESHES`; one folder each under runs/pailha2008/ holding ``series.csv`` (t_s,
  p_base_Pa from the bottom cell's probe, every step to 10 s and every second after;
  v_surface_m_per_s at the written times, every 2 s) and ``DONE`` (finished folders are reused; a run whose solver
  stopped leaves ``FAILED`` with the reason).  The OpenFOAM time folders are removed once the
  series is written.
* ``tables``: docs/data/pailha2008_runs.csv (one row per run: the registered metrics, the data's
  values and whether each is met) and docs/data/pailha2008_series.csv (the 20-cell series).
* ``figures``: docs/figures/pailha2008.png (basal p_e and surface velocity against time, data
  and both closures).
"""
from __future__ import annotations

import json
import math
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from studies._study import DOCS_DATA, DOCS_FIGURES, REPO, RUNS, run_stages

OUT = RUNS / "pailha2008"
DATA = REPO / "docs" / "data" / "pailha2008"
#: the initial solid fractions of the data files
PHI0 = (0.562, 0.568, 0.571, 0.578, 0.584, 0.588, 0.592)
LOOSE, DENSE, UNSCORED = (0.562, 0.568), (0.578, 0.584, 0.588, 0.592), (0.571,)
#: closures (the Rondon study's): A the immersed closure file from grains, B the same with
#: Pailha & Pouliquen 2009's K
CLOSURES = {"A": {}, "B": {"K": 4.09}}
MESHES = (20, 40)
#: the experiment (docs/data/pailha2008/README.md)
THETA_DEG, DEPTH, D, RHO_S, RHO_F, ETA_F = 25.0, 4.9e-3, 160e-6, 2500.0, 1041.0, 0.096
LIQUID_ABOVE = DEPTH / 2
END_TIME, WRITE_INTERVAL = 400.0, 2.0
#: a creeping layer at J ~ 1e-6 needs eta_f/J ~ 1e5 Pa s
ETA_MAX = 1e5
#: the registered metrics (docs): sign window, magnitude window, avalanche speed, loose check time
SIGN_WINDOW, MAGNITUDE_WINDOW, V_AVALANCHE, T_LOOSE = (5.0, 50.0), (0.0, 100.0), 1e-4, 2.0


def _closure(name: str) -> dict:
    from analysis.closures import read_closure
    from slumplab.plan import DEFAULT_IMMERSED_CLOSURE

    c = read_closure(DEFAULT_IMMERSED_CLOSURE, require=("mu_1", "mu_2", "J0", "phi_m", "K"), kind="immersed")
    base = {"mu1": c["mu_1"], "mu2": c["mu_2"], "J0": c["J0"], "phi_c": c["phi_m"], "K": c["K"]}
    return {**base, **CLOSURES[name]}


def _folder(phi0: float, closure: str, n: int) -> Path:
    return OUT / f"{closure}_phi{phi0:.3f}_n{n}"


def _series_of(case: Path, n: int) -> pd.DataFrame:
    """Basal p_e from the bottom cell's probe (every step up to 10 s, then every second: the
    pressure peaks within the first seconds) and the surface velocity (the down-slope velocity of
    the highest cell in contact, phi >= phi_contact) at the written times (NaN between)."""
    from analysis import foam
    from slumplab.engines.submerged_continuum import MixtureProperties

    phi_contact = MixtureProperties().phi_contact
    probe = np.loadtxt(case / "postProcessing" / "probes" / "0" / "p_excess", comments="#")
    tp, pp = probe[:, 0], probe[:, 1]
    grid = np.union1d(tp[tp <= 10.0], np.arange(10.0, tp.max() + 1e-9, 1.0))
    out = pd.DataFrame({"t_s": grid, "p_base_Pa": np.interp(grid, tp, pp)})
    rows = []
    for t, folder in foam.time_dirs(case):
        if t == 0:
            continue
        a = foam.read_field(folder / "alpha.solid")
        U = foam.read_field(folder / "U")
        inside = np.nonzero(a >= phi_contact)[0]
        top = int(inside.max()) if inside.size else 0
        rows.append({"t_s": t, "v_surface_m_per_s": float(U[top, 0]), "surface_cell": top})
    v = pd.DataFrame(rows)
    out = pd.concat([out, v]).groupby("t_s", as_index=False).first().sort_values("t_s")
    out["p_base_Pa"] = np.interp(out["t_s"], tp, pp)
    return out


def _reason(log: str) -> str:
    """One line on why a solver run stopped, without paths: the fatal error's message, or the
    signal."""
    lines = [ln.strip() for ln in log.splitlines() if ln.strip()]
    for i, ln in enumerate(lines):
        if "FOAM FATAL" in ln and i + 1 < len(lines):
            return lines[i + 1][:200]
    if any("sigFpe" in ln for ln in lines):
        t = [ln for ln in lines if ln.startswith("Time = ")]
        return "floating-point exception" + (f" at t = {t[-1].split()[-1]} s" if t else "")
    return lines[-1][:200] if lines else "no log"


def run_one(phi0: float, closure: str, n: int) -> dict:
    """One run (reused when finished): ``{"series": path}`` or ``{"failed": reason}``."""
    from analysis import foam
    from slumplab.engines import submerged_continuum as sub

    folder = _folder(phi0, closure, n)
    if (folder / "DONE").is_file():
        return json.loads((folder / "DONE").read_text())
    if (folder / "FAILED").is_file():
        return {"failed": (folder / "FAILED").read_text().strip()}
    mp = sub.MixtureProperties(rho_s=RHO_S, rho_f=RHO_F, eta_f=ETA_F, d=D, eta_max=ETA_MAX,
                               permeability=dict(sub.PERMEABILITY_OF_DRAG["DiFelice"]),
                               compressibility=1e-6, consolidation="uncoupled", **_closure(closure))
    case = sub.write_incline_case(folder / "case", mp, THETA_DEG, DEPTH, phi0, n, end_time=END_TIME,
                                  write_interval=WRITE_INTERVAL, liquid_above=LIQUID_ABOVE, probe_base=True)
    try:
        rc, log, wall = sub.run_solver(case, timeout=3600)
    except Exception as exc:             # a hung or unstartable run: recorded, the others go on
        rc, log, wall = -1, f"{type(exc).__name__}: {exc}", 0.0
    if rc != 0:
        (folder / "FAILED").write_text(f"solver exit {rc}: {_reason(log)}\n")
        return {"failed": (folder / "FAILED").read_text().strip()}
    ser = _series_of(case, n)
    ser.to_csv(folder / "series.csv", index=False, float_format="%.6g")
    for _, f in foam.time_dirs(case)[1:-1]:
        shutil.rmtree(f)
    res = {"series": str(folder / "series.csv"), "solver_wall_s": wall}
    (folder / "DONE").write_text(json.dumps(res) + "\n")
    return res


def stage_runs(a) -> None:
    todo = [(p, c, n) for n in sorted(MESHES, reverse=True) for c in CLOSURES for p in PHI0]
    with ThreadPoolExecutor(max(1, a.jobs)) as ex:
        for (p, c, n), r in zip(todo, ex.map(lambda t: run_one(*t), todo)):
            print(f"  {c} phi0 {p:.3f} n{n}: " + (f"FAILED {r['failed']}" if "failed" in r
                                                  else f"{r['solver_wall_s']:.0f} s"), flush=True)


def _data(phi0: float) -> tuple[pd.DataFrame, pd.DataFrame]:
    p = pd.read_csv(DATA / f"pressure_phi{phi0:.3f}.csv").sort_values("t_s")
    v = pd.read_csv(DATA / f"velocity_phi{phi0:.3f}.csv").sort_values("t_s")
    return p, v


def _metrics(t_p, p, t_v, v) -> dict:
    """The registered metrics of one series (model or data), linear interpolation between
    points."""
    t_p, p, t_v, v = map(np.asarray, (t_p, p, t_v, v))
    grid = np.linspace(*SIGN_WINDOW, 451)
    mean = float(np.mean(np.interp(grid, t_p, p)))
    w = (t_p >= MAGNITUDE_WINDOW[0]) & (t_p <= MAGNITUDE_WINDOW[1])
    extreme = float(p[w][np.argmax(np.abs(p[w]))]) if w.any() else math.nan
    above = np.nonzero(v > V_AVALANCHE)[0]
    if above.size == 0:
        t_av = math.nan
    elif above[0] == 0:
        t_av = float(t_v[0])
    else:
        i = above[0]
        t_av = float(np.interp(V_AVALANCHE, [v[i - 1], v[i]], [t_v[i - 1], t_v[i]]))
    return {"pe_mean_5_50s_Pa": mean, "pe_extreme_0_100s_Pa": extreme, "t_avalanche_s": t_av,
            "v_at_2s_m_per_s": float(np.interp(T_LOOSE, t_v, v)), "t_end_s": float(t_v.max())}


def stage_tables(a) -> None:
    rows, series = [], []
    for n in MESHES:
        for c in CLOSURES:
            for p0 in PHI0:
                folder = _folder(p0, c, n)
                row = {"closure": c, "cells": n, "phi0": p0,
                       "class": "loose" if p0 in LOOSE else "dense" if p0 in DENSE else "unscored"}
                if (folder / "FAILED").is_file():
                    rows.append({**row, "failed": (folder / "FAILED").read_text().strip()})
                    continue
                if not (folder / "DONE").is_file():
                    continue
                ser = pd.read_csv(folder / "series.csv")
                if n == MESHES[0]:
                    series.append(ser.assign(closure=c, phi0=p0))
                # scored at the written times (every 2 s), as the metric was first computed, before
                # any result; the every-step extreme (the probe) is reported beside it: it is a
                # transient of the first milliseconds of the tilt, which the data's sampling
                # (seconds) cannot show
                sv = ser.dropna(subset=["v_surface_m_per_s"])
                m = _metrics(sv["t_s"], sv["p_base_Pa"], sv["t_s"], sv["v_surface_m_per_s"])
                w = ser[ser["t_s"] <= MAGNITUDE_WINDOW[1]]
                k = w["p_base_Pa"].abs().idxmax()
                row["pe_extreme_every_step_Pa"] = float(w.loc[k, "p_base_Pa"])
                row["pe_extreme_every_step_t_s"] = float(w.loc[k, "t_s"])
                dp, dv = _data(p0)
                d = _metrics(dp["t_s"], dp["p_excess_Pa"], dv["t_s"], dv["v_m_per_s"])
                row.update({k: v for k, v in m.items() if k != "t_end_s"})
                row.update({f"data_{k}": v for k, v in d.items()})
                row["failed"] = ""
                if row["class"] != "unscored":
                    sign = 1.0 if row["class"] == "loose" else -1.0
                    row["sign_met"] = bool(sign * m["pe_mean_5_50s_Pa"] > 0)
                    ratio = m["pe_extreme_0_100s_Pa"] / d["pe_extreme_0_100s_Pa"]
                    row["magnitude_ratio"] = ratio
                    row["magnitude_met"] = bool(0.5 <= ratio <= 2.0)
                    if row["class"] == "dense":
                        r = m["t_avalanche_s"] / d["t_avalanche_s"]
                        row["t_avalanche_ratio"] = r
                        row["t_avalanche_met"] = bool(0.5 <= r <= 2.0)
                    else:
                        row["t_avalanche_met"] = bool(m["v_at_2s_m_per_s"] > V_AVALANCHE)
                rows.append(row)
    df = pd.DataFrame(rows)
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    df.to_csv(DOCS_DATA / "pailha2008_runs.csv", index=False, float_format="%.4g")
    if series:
        pd.concat(series).to_csv(DOCS_DATA / "pailha2008_series.csv", index=False, float_format="%.5g")
    with pd.option_context("display.width", 250, "display.max_columns", 40):
        print(df.drop(columns=[c for c in df.columns if c.startswith("data_v") or c == "data_t_end_s"],
                      errors="ignore").to_string(index=False))
    for (c, n), g in df[df.get("failed", "") == ""].groupby(["closure", "cells"]):
        dense = g[g["class"] == "dense"].sort_values("phi0")["t_avalanche_s"].to_numpy()
        trend = bool(len(dense) > 1 and np.all(np.diff(dense) > 0))
        met = {k: int(g[k].astype("boolean").sum()) for k in ("sign_met", "magnitude_met", "t_avalanche_met") if k in g}
        print(f"  closure {c}, {n} cells: met {met} of {int((g['class'] != 'unscored').sum())} scored; "
              f"trend of the avalanche time with phi0 (dense): {'met' if trend else 'not met'} ({np.round(dense, 1)})")


def stage_figures(a) -> None:
    import matplotlib.pyplot as plt

    f = DOCS_DATA / "pailha2008_series.csv"
    if not f.is_file():
        print("  no series: run the runs and tables stages first")
        return
    ser = pd.read_csv(f)
    fig, axs = plt.subplots(2, 3, figsize=(14, 7.5), sharex=True)
    cmap = plt.get_cmap("viridis")
    for k, p0 in enumerate(PHI0):
        col = cmap(k / (len(PHI0) - 1))
        dp, dv = _data(p0)
        for j, c in enumerate(CLOSURES):
            s = ser[(ser.closure == c) & np.isclose(ser.phi0, p0)]
            axs[0, j].plot(s["t_s"], s["p_base_Pa"], color=col, label=f"φ0 {p0:.3f}")
            sv = s.dropna(subset=["v_surface_m_per_s"])
            axs[1, j].semilogy(sv["t_s"], np.maximum(sv["v_surface_m_per_s"], 1e-9) * 1e3, color=col)
        axs[0, 2].plot(dp["t_s"], dp["p_excess_Pa"], "o-", ms=3, color=col, label=f"φ0 {p0:.3f}")
        axs[1, 2].semilogy(dv["t_s"], np.maximum(dv["v_m_per_s"], 1e-9) * 1e3, "o-", ms=3, color=col)
    titles = [f"closure {c}" + (" (K 4.09)" if c == "B" else " (from grains)") for c in CLOSURES]
    for j, t in enumerate(titles + ["Pailha et al. 2008"]):
        axs[0, j].set_title(t)
        axs[0, j].axhline(0, color="k", lw=0.5)
        axs[1, j].axhline(V_AVALANCHE * 1e3, color="k", lw=0.5, ls=":")
        axs[1, j].set_xlabel("t [s]")
        axs[1, j].set_ylim(1e-4, 10)
    axs[0, 0].set_ylabel("basal excess pore pressure [Pa]")
    axs[1, 0].set_ylabel("surface velocity [mm/s]")
    axs[0, 2].legend(fontsize=7)
    fig.suptitle("Sudden tilt to 25°: 160 µm glass, η 0.096 Pa s, 4.9 mm layer, continuum on 20 cells")
    fig.tight_layout()
    DOCS_FIGURES.mkdir(parents=True, exist_ok=True)
    fig.savefig(DOCS_FIGURES / "pailha2008.png", dpi=110)
    print(f"  wrote {DOCS_FIGURES / 'pailha2008.png'}")


def main(argv=None) -> int:
    return run_stages(__doc__, {"runs": stage_runs, "tables": stage_tables, "figures": stage_figures}, argv)


if __name__ == "__main__":
    raise SystemExit(main())
