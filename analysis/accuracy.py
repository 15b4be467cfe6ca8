"""Accuracy against cost: each fidelity knob's error against its finest value, and its wall time.

A sweep over ``seed`` (the random insertion) is not a fidelity knob: it measures how much the
runout of one realisation scatters, the floor below which no knob's error means anything.  Its
rows carry the relative standard deviation over the seeds in the error columns.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ._figures import axes_grid, save_figure

__all__ = ["accuracy_table", "plot_accuracy", "save_accuracy_figure"]


def _value(label: str) -> float:
    return float(label.rsplit("_", 1)[1])


def accuracy_table(folder: str | Path, spec: dict) -> pd.DataFrame:
    """One row per (knob, value): runout and final height, their relative error against the
    knob's reference value (``spec['reference_values']``), wall time and its ratio to the reference.

    ``spec`` is a batch spec as returned by ``slumplab.batch.expand_batch`` (with ``runs_of``:
    sweep key -> [(value, run folder)]).
    """
    folder = Path(folder)
    rows = []
    for knob, runs in spec["runs_of"].items():
        if knob == "reference":
            continue
        recs = {}
        for v, name in runs:
            if (folder / name / "DONE").is_file():
                recs[v] = json.loads((folder / name / "summary.json").read_text())
        if knob == "seed":
            rows.extend(_seed_scatter(list(recs.values())))
            continue
        ref_v = spec["reference_values"][knob]
        if ref_v not in recs:
            continue
        ref = recs[ref_v]
        for v, s in recs.items():
            rows.append({
                "knob": knob, "value": v, "reference": v == ref_v, "n_particles": s["n_particles"],
                "timestep_s": s["timestep_s"], "runout_normalized": s["runout_normalized"],
                "final_height_normalized": s["final_height_normalized"],
                "runout_error": abs(s["runout_m"] - ref["runout_m"]) / ref["runout_m"],
                "height_error": abs(s["final_height_m"] - ref["final_height_m"]) / ref["final_height_m"],
                "wall_time_s": s["wall_time_s"], "cost_ratio": s["wall_time_s"] / ref["wall_time_s"]})
    return pd.DataFrame(rows)


def _seed_scatter(recs: list[dict]) -> list[dict]:
    if len(recs) < 2:
        return []
    L = np.array([r["runout_m"] for r in recs])
    H = np.array([r["final_height_m"] for r in recs])
    return [{"knob": "seed", "value": len(recs), "reference": False, "n_particles": recs[0]["n_particles"],
             "timestep_s": recs[0]["timestep_s"],
             "runout_normalized": float(np.mean([r["runout_normalized"] for r in recs])),
             "final_height_normalized": float(np.mean([r["final_height_normalized"] for r in recs])),
             "runout_error": float(L.std(ddof=1) / L.mean()), "height_error": float(H.std(ddof=1) / H.mean()),
             "wall_time_s": float(np.mean([r["wall_time_s"] for r in recs])), "cost_ratio": float("nan")}]


def plot_accuracy(table: pd.DataFrame, axes=None):
    """Relative error of runout and final height against wall time [s], one panel per knob, with
    the reference cost and the seed scatter (the noise floor) marked.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`accuracy_table`.
    axes : sequence of matplotlib Axes, optional
        One per knob other than ``seed`` (default: a new figure, 4.2 in wide per knob).

    Returns
    -------
    matplotlib.figure.Figure
    """
    noise = table[table["knob"] == "seed"]
    table = table[table["knob"] != "seed"]
    knobs = list(dict.fromkeys(table["knob"]))
    fig, grid = axes_grid(axes, 1, len(knobs), (4.2 * len(knobs), 3.6), "plot_accuracy")
    for ax, knob in zip(grid[0], knobs):
        t = table[(table["knob"] == knob) & ~table["reference"]].sort_values("wall_time_s")
        floor = 1e-4
        ax.loglog(t["wall_time_s"], np.maximum(t["runout_error"], floor), "o-", label="runout L_inf")
        ax.loglog(t["wall_time_s"], np.maximum(t["height_error"], floor), "s--", label="height H_inf")
        for _, r in t.iterrows():
            ax.annotate(f"{r['value']:g}", (r["wall_time_s"], max(r["runout_error"], floor)), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
        ref = table[(table["knob"] == knob) & table["reference"]]
        if len(ref):
            ax.axvline(float(ref["wall_time_s"].iloc[0]), color="0.6", lw=0.8, label="reference cost")
        if len(noise):
            ax.axhline(float(noise["runout_error"].iloc[0]), color="C0", ls=":", lw=1,
                       label="seed scatter of L_inf (1 sd)")
            ax.axhline(float(noise["height_error"].iloc[0]), color="C1", ls=":", lw=1,
                       label="seed scatter of H_inf (1 sd)")
        ax.set_title(knob, fontsize=9); ax.set_xlabel("wall time [s]"); ax.set_ylabel("relative error")
        ax.grid(alpha=0.3, which="both"); ax.legend(fontsize=7)
    return fig


def save_accuracy_figure(table: pd.DataFrame, path: str | Path) -> Path:
    """:func:`plot_accuracy` saved to ``path`` (PNG) and closed; returns ``path``."""
    return save_figure(lambda: plot_accuracy(table), path, dpi=120)
