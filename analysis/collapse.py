"""Observables of a column collapse from its grain dumps: front, wall height, energy, deposit.

Engines never post-process; this module does, for every engine's grain output alike.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .fronts import time_to_fraction
from .io import dump_files, iter_frames
from .profile import front_position, height_profile, wall_height

__all__ = ["CollapseHistory", "collapse_history", "final_observables", "profiles_table"]


@dataclass
class CollapseHistory:
    """Time series and profile snapshots of a collapse.

    Attributes
    ----------
    series : pandas.DataFrame
        One row per frame: ``t`` [s], ``front`` [m], ``wall_height`` [m], ``ke`` (translational +
        rotational) [J], ``n`` grains, ``mass`` [kg], ``x_max``/``z_min`` extremes [m].
    profiles : dict
        t -> (bin centres [m], top height [m]) for every frame.
    """

    series: pd.DataFrame
    profiles: dict


def collapse_history(post: str | Path, dt: float, d: float, thickness: float,
                     x_max: float | None = None, first_step: int = 0) -> CollapseHistory:
    """Read the grain dumps of ``post`` frame by frame and extract the collapse observables.

    Parameters
    ----------
    post : str or Path
        Folder with ``grains_<step>.dump`` files (type 1 = flowing grains).
    dt : float
        Time step [s]; t = (step - first_step) * dt.
    d : float
        Mean grain diameter [m] (bin width of the front detection).
    thickness : float
        Slab thickness W [m].
    x_max : float, optional
        Extent of the height profiles [m].
    first_step : int
        Step of the gate removal (t = 0).

    Returns
    -------
    CollapseHistory
        Frames sorted by t.

    Raises
    ------
    ValueError
        If ``post`` holds no grain dump.
    """
    rows, profiles = [], {}
    for path in dump_files(post):
        for fr in iter_frames(path):
            g = fr.data[fr.data["type"] == 1]
            x, z, r, m = (g[c].to_numpy() for c in ("x", "z", "radius", "mass"))
            v2 = (g[["vx", "vy", "vz"]].to_numpy() ** 2).sum(axis=1)
            w2 = (g[["omegax", "omegay", "omegaz"]].to_numpy() ** 2).sum(axis=1)
            ke = 0.5 * np.sum(m * v2) + 0.5 * np.sum(0.4 * m * r * r * w2)
            t = (fr.step - first_step) * dt
            rows.append({"t": t, "front": front_position(x, r, thickness, d),
                         "wall_height": wall_height(x, z, r, d), "ke": ke, "n": len(g),
                         "mass": float(np.sum(m)), "x_max": float(np.max(x + r)),
                         "x_min": float(np.min(x - r)), "z_min": float(np.min(z - r))})
            profiles[t] = height_profile(x, z, r, 2 * d, x_max=x_max)
    if not rows:
        raise ValueError(f"no grain dumps in {post}")
    return CollapseHistory(pd.DataFrame(rows).sort_values("t", ignore_index=True), profiles)


def profiles_table(hist: CollapseHistory) -> pd.DataFrame:
    """The height profiles of every frame as one long table: ``t_s``, ``x_m`` (bin centre) and
    ``h_m`` (the top of the deposit there; 0 where it is bare): the deposit profiles a run folder
    keeps as ``profiles.csv``, the last time being the final deposit."""
    parts = [pd.DataFrame({"t_s": t, "x_m": np.asarray(x, float), "h_m": np.asarray(h, float)})
             for t, (x, h) in sorted(hist.profiles.items())]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=["t_s", "x_m", "h_m"])


def final_observables(hist: CollapseHistory, L0: float) -> dict:
    """Runout, final height and duration from a :class:`CollapseHistory` (any engine's).

    Parameters
    ----------
    hist : CollapseHistory
        The series (``t`` [s], ``front`` [m]) and the height profile of every frame.
    L0 : float
        Initial column length [m].

    Returns
    -------
    dict
        ``runout_m`` (L_inf, front from the back wall, its last value), ``runout_normalized``
        ((L_inf - L0)/L0), ``final_height_m`` (H_inf, highest point of the last profile),
        ``final_height_normalized`` (H_inf/L0), ``duration_s`` (the first time the front reaches
        0.95 L_inf, interpolated between frames: :func:`analysis.fronts.time_to_fraction`).
    """
    s = hist.series
    t_last = float(s["t"].iloc[-1])
    _, h = hist.profiles[t_last]
    L_inf = float(s["front"].iloc[-1])
    H_inf = float(np.max(h))
    return {"runout_m": L_inf, "runout_normalized": (L_inf - L0) / L0, "final_height_m": H_inf,
            "final_height_normalized": H_inf / L0,
            "duration_s": time_to_fraction(s["t"].to_numpy(), s["front"].to_numpy(), 0.95)}
