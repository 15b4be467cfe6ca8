"""Published runout laws for planar granular column collapse, and batch tables against them.

``(L_inf - L0)/L0`` against the aspect ratio a = H0/L0 (see ../shared/reference/validation-targets.md):

* Lube, Huppert, Sparks & Freundt 2005 (PRE 72 041301), planar: 1.2 a at small a, 1.9 a^(2/3)
  at large a (secondary quotes).
* Lajeunesse, Monnier & Homsy 2005 (Phys. Fluids 17 103302), 2D channel: 1.8 a (a < 3),
  2.3 a^(2/3) (a > 3) (secondary quotes).

Each law is used as the continuous ``min(linear, power)``, which switches branch where the two
meet (a = 3.97 for Lube, a = 2.09 for Lajeunesse); the quoted switch-over ranges (1.8-2.3 and 3)
are inside or near those points.  The acceptance band is 0.85 x the lower and 1.15 x the upper law.
Final height (Lube et al. 2005): H_inf = H0 for a <~ 1.15, H_inf/L0 ~ a^0.4 above, used as
``min(a, a^0.4)``.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ._figures import axes_grid, save_figure

__all__ = ["lube2005", "lajeunesse2005", "runout_band", "final_height_lube2005",
           "summarise_batch", "plot_aspect_sweep", "save_aspect_sweep_figure"]


def lube2005(a):
    """(L_inf - L0)/L0 of Lube et al. 2005, planar."""
    a = np.asarray(a, float)
    return np.minimum(1.2 * a, 1.9 * a ** (2 / 3))


def lajeunesse2005(a):
    """(L_inf - L0)/L0 of Lajeunesse et al. 2005, 2D channel."""
    a = np.asarray(a, float)
    return np.minimum(1.8 * a, 2.3 * a ** (2 / 3))


def runout_band(a, margin: float = 0.15):
    """(low, high) of the band spanned by the two laws, widened by ``margin``."""
    lo = np.minimum(lube2005(a), lajeunesse2005(a)) * (1 - margin)
    hi = np.maximum(lube2005(a), lajeunesse2005(a)) * (1 + margin)
    return lo, hi


def final_height_lube2005(a):
    """H_inf/L0 of Lube et al. 2005."""
    a = np.asarray(a, float)
    return np.minimum(a, a**0.4)


_COLS = ["aspect_ratio", "n_particles", "initial_volume_fraction", "runout_m", "runout_normalized",
         "final_height_m", "final_height_normalized", "duration_s", "simulated_time_s", "at_rest",
         "front_reached_end_wall", "grains_lost", "wall_time_s", "mpi_ranks"]


def summarise_batch(folder: str | Path, runs: list[str]) -> pd.DataFrame:
    """One row per finished run of a batch (unfinished runs are listed with ``finished`` False)."""
    rows = []
    for name in runs:
        f = Path(folder) / name / "summary.json"
        done = (Path(folder) / name / "DONE").is_file()
        row = {"run": name, "finished": done}
        if done and f.is_file():
            s = json.loads(f.read_text())
            row.update({k: s.get(k) for k in _COLS})
            row["timestep_s"] = s.get("timestep_s")
            row["grain_diameter_m"] = s.get("grain_diameter_m")
            a = s["aspect_ratio"]
            lo, hi = runout_band(a)
            row.update({"law_lube2005": float(lube2005(a)), "law_lajeunesse2005": float(lajeunesse2005(a)),
                        "band_low": float(lo), "band_high": float(hi),
                        "in_band": bool(lo <= s["runout_normalized"] <= hi)})
        rows.append(row)
    return pd.DataFrame(rows)


def plot_aspect_sweep(table: pd.DataFrame, axes=None):
    """Runout and final height against a, beside the published laws and the +-15 % band.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`summarise_batch` (rows with ``finished`` False are left out).
    axes : two matplotlib Axes, optional
        Runout and final height panels (default: a new 10 x 4 in figure).

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = table[table["finished"]].sort_values("aspect_ratio")
    a = np.geomspace(0.3, 12, 200)
    lo, hi = runout_band(a)
    fig, grid = axes_grid(axes, 1, 2, (10, 4), "plot_aspect_sweep")
    ax1, ax2 = grid[0]
    ax1.fill_between(a, lo, hi, color="0.85", label="Lube / Lajeunesse 2005, +-15 %")
    ax1.loglog(a, lube2005(a), "k--", lw=1, label="Lube et al. 2005: 1.2a, 1.9a^(2/3)")
    ax1.loglog(a, lajeunesse2005(a), "k:", lw=1, label="Lajeunesse et al. 2005: 1.8a, 2.3a^(2/3)")
    ax1.loglog(t["aspect_ratio"], t["runout_normalized"], "o", color="C3", label="slumplab DEM")
    ax1.set_xlabel("a = H0 / L0"); ax1.set_ylabel("(L_inf - L0) / L0"); ax1.legend(fontsize=7)
    ax1.grid(alpha=0.3, which="both")
    ax2.loglog(a, final_height_lube2005(a), "k--", lw=1, label="Lube et al. 2005: a, a^0.4")
    ax2.loglog(t["aspect_ratio"], t["final_height_normalized"], "s", color="C0", label="slumplab DEM")
    ax2.set_xlabel("a = H0 / L0"); ax2.set_ylabel("H_inf / L0"); ax2.legend(fontsize=7)
    ax2.grid(alpha=0.3, which="both")
    return fig


def save_aspect_sweep_figure(table: pd.DataFrame, path: str | Path) -> Path:
    """:func:`plot_aspect_sweep` saved to ``path`` (PNG) and closed; returns ``path``."""
    return save_figure(lambda: plot_aspect_sweep(table), path, dpi=120)
