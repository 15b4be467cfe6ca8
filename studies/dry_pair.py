"""A loose and a dense dry column of the same grains at a = 2: runout against the realisation
scatter, and the maps of dilation and compaction (issue 15, item 2; criteria in
docs/dry-packing.md, written before the runs).

Stages:

* ``run``: the batch ``dem_cases/batches/dry_pair.yaml`` into ``runs/dry-pair`` (resumable);
* ``cg``: ``python -m analysis cg`` (w = 1 d) of the first insertion of each packing at t = 0
  and ``TIMES``;
* ``tables``: runouts, heights and φ0 of every run (``docs/data/dry_pair.csv``); the difference of
  the means against its standard error, and the mean φ − φ0 over the cells that have moved
  (``docs/data/dry_pair.json``);
* ``figures``: maps of φ − φ0 (``docs/figures/dry_pair_maps.png``).

``python -m studies.dry_pair [run] [cg] [tables] [figures] [--jobs N]``
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pandas as pd

from studies._study import DOCS_DATA, DOCS_FIGURES, REPO, RUNS, batch_results, run_batch, run_stages

BATCH = REPO / "dem_cases" / "batches" / "dry_pair.yaml"
RUN_DIR = RUNS / "dry-pair"
CSV = DOCS_DATA / "dry_pair.csv"
JSON = DOCS_DATA / "dry_pair.json"
FIGURE = DOCS_FIGURES / "dry_pair_maps.png"
TIMES = (0.1, 0.2, 0.3)
MAPPED = ("loose_s1", "dense_s1")
MOVED = 0.05            # cells that have moved: speed above MOVED sqrt(g d)
PHI_BULK = 0.45         # cells of the pile: the smeared surface (phi below it) left out


def _run(a) -> None:
    run_batch(BATCH, RUN_DIR, a.jobs)


def _cg(a) -> None:
    for name in MAPPED:
        subprocess.run([sys.executable, "-m", "analysis", "cg", str(RUN_DIR / name), "--width", "1",
                        "--times", "0", *map(str, TIMES), "--out", str(RUN_DIR / name / "cg" / "fields.csv")],
                       check=True, cwd=REPO)


def _summaries() -> pd.DataFrame:
    rows = []
    for name, scene, s in batch_results(BATCH, RUN_DIR):
        rows.append({"case": name, "packing": scene["packing"]["state"], "seed": scene.get("seed"),
                     "n_particles": s["n_particles"], "phi0": s["initial_volume_fraction"],
                     "runout": s["runout_normalized"], "final_height": s["final_height_normalized"],
                     "duration_s": s["duration_s"], "at_rest": s["at_rest"],
                     "wall_time_s": s["wall_time_s"]})
    return pd.DataFrame(rows)


def _diameter() -> float:
    from slumplab.batch import expand_batch
    _, runs = expand_batch(BATCH)
    return float(runs[MAPPED[0]]["grains"]["diameter"])


def _change(name: str, d: float) -> pd.DataFrame:
    """phi - phi0 per cell and time (phi0: the prepared column's measured bulk fraction), with
    the cell's speed in units of sqrt(g d)."""
    f = pd.read_csv(RUN_DIR / name / "cg" / "fields.csv")
    phi0 = json.loads((RUN_DIR / name / "summary.json").read_text())["initial_volume_fraction"]
    f = f[f["t"] > f["t"].min()].copy()
    f["phi0"] = phi0
    f["dphi"] = f["phi"] - phi0
    f["speed"] = np.hypot(f["vx"], f["vz"]) / math.sqrt(9.81 * d)
    return f


def _tables(a) -> None:
    df = _summaries()
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    df.to_csv(CSV, index=False, float_format="%.5g")
    g = df.groupby("packing")["runout"]
    m, s, n = g.mean(), g.std(ddof=1), g.count()
    se = math.sqrt(s["loose"] ** 2 / n["loose"] + s["dense"] ** 2 / n["dense"])
    diff = float(m["loose"] - m["dense"])
    out = {"runout_mean": m.to_dict(), "runout_sd": s.to_dict(),
           "phi0_mean": df.groupby("packing")["phi0"].mean().to_dict(),
           "difference_loose_minus_dense": diff, "standard_error": se,
           "resolved": bool(abs(diff) > 2 * se), "maps": {}}
    d = _diameter()
    for name in MAPPED:
        f = _change(name, d)
        for t in sorted(f["t"].unique()):
            sel = f[(f["t"] == t) & (f["speed"] > MOVED) & (f["phi"] > PHI_BULK)]
            out["maps"].setdefault(name, {})[f"{t:.2f}"] = {
                "mean_dphi_moved": float(sel["dphi"].mean()) if len(sel) else None, "cells": int(len(sel))}
    dl = out["maps"]["loose_s1"]["0.10"]["mean_dphi_moved"]
    dd = out["maps"]["dense_s1"]["0.10"]["mean_dphi_moved"]
    out["prediction_dense_dilates"] = bool(dd is not None and dd < -0.01)
    out["prediction_loose_changes_less"] = bool(dl is not None and dd is not None and abs(dl) < abs(dd))
    JSON.write_text(json.dumps(out, indent=2) + "\n")
    print(df.to_string(index=False))
    print(json.dumps(out, indent=2))


def _figures(a) -> None:
    import matplotlib.pyplot as plt
    d = _diameter()
    fig, axes = plt.subplots(len(MAPPED), len(TIMES), figsize=(11, 4.6), sharex=True, sharey=True)
    for i, name in enumerate(MAPPED):
        f = _change(name, d)
        for j, t in enumerate(sorted(f["t"].unique())[: len(TIMES)]):
            ax = axes[i, j]
            c = f[f["t"] == t]
            grid = c.pivot_table(index="z", columns="x", values="dphi")
            pile = c.pivot_table(index="z", columns="x", values="phi")
            z = grid.where((pile > PHI_BULK).to_numpy())
            im = ax.pcolormesh(grid.columns, grid.index, z, cmap="RdBu_r", vmin=-0.1, vmax=0.1,
                               shading="nearest")
            ax.set_title(f"{name.split('_')[0]}, t = {t:.2f} s", fontsize=9)
            ax.set_aspect("equal")
            ax.set_xlim(0, 0.2)
            ax.set_ylim(0, 0.085)
    for ax in axes[-1]:
        ax.set_xlabel("x [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("z [m]")
    fig.colorbar(im, ax=axes, shrink=0.8, label="φ − φ0 of the prepared column (red: compaction, blue: dilation)")
    DOCS_FIGURES.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=110)
    print(f"study: wrote {FIGURE}")


if __name__ == "__main__":
    raise SystemExit(run_stages(__doc__, {"run": _run, "cg": _cg, "tables": _tables, "figures": _figures},
                                default=("run", "cg", "tables", "figures")))
