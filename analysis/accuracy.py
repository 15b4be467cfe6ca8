"""Accuracy against cost: each fidelity knob's error against its finest value, and its wall time."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["accuracy_table", "plot_accuracy"]


def _value(label: str) -> float:
    return float(label.rsplit("_", 1)[1])


def accuracy_table(folder: str | Path, spec: dict) -> pd.DataFrame:
    """One row per (knob, value): runout and final height, their relative error against the
    knob's reference value (``spec['reference_values']``), wall time and its ratio to the reference.
    """
    folder = Path(folder)
    aliases = spec.get("aliases", {})
    rows = []
    for knob, values in spec["sweep"].items():
        short = knob.split(".")[-1]
        recs = {}
        for v in values:
            name = f"{short}_{v:g}"
            run = folder / aliases.get(name, name)
            if not (run / "DONE").is_file():
                continue
            recs[v] = json.loads((run / "summary.json").read_text())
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


def plot_accuracy(table: pd.DataFrame, out: str | Path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    knobs = list(dict.fromkeys(table["knob"]))
    fig, axes = plt.subplots(1, len(knobs), figsize=(4.2 * len(knobs), 3.6), squeeze=False)
    for ax, knob in zip(axes[0], knobs):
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
        ax.set_title(knob, fontsize=9); ax.set_xlabel("wall time [s]"); ax.set_ylabel("relative error")
        ax.grid(alpha=0.3, which="both"); ax.legend(fontsize=7)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
