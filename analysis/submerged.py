"""The experiment side of the submerged collapse (Rondon, Pouliquen & Aussillous 2011, Phys. Fluids
23 073301): the digitised front positions, their dimensionless form, the comparison plot, and the
basal excess pore pressure and stopping time of a run.

Data
----
``../shared/reference/rondon2011/{loose_L6_H4.8,dense_L6_H4.2}_front.tsv``: time [s] and front
position from the back wall [cm] (tab separated, header ``time_s front_cm``).  The file name
carries L0 and H0 in cm.  Glass beads d = 225 um, rho_s = 2500 kg/m^3 in a liquid of rho_f = 1010
kg/m^3 and kinematic viscosity 1.2e-5 m^2/s (eta = 12.1 mPa s); loose phi0 ~ 0.55, dense ~ 0.60
(``validation-targets.md``, section 4).

Dimensionless form
------------------
Front: ``(L - L0) / L0`` (the runout of the dry-collapse literature) and ``L / L0``.  Time: two
scales, both computed here (:func:`time_scales`):

* ``T_fall = sqrt(H0 / g')``, ``g' = g (rho_s - rho_f) / rho_s``: the time for the column to fall
  its height under its buoyant weight.  This is the default of the plots.  It is the time of the
  *loose* collapse, which is fast because its pore pressure carries the grains (the data: 96 % of
  its final front after about 20 T_fall), and it is what a scaled simulation keeps exactly when it keeps
  H0, rho_s and rho_f (``docs/submerged.md``).
* ``T_drain = eta H0 / (k (rho_s - rho_f) g)``, Carman-Kozeny ``k = d^2 eps^3 / (180 (1 - eps)^2)``,
  eps = 1 - phi0: the time for the pore liquid to flow through the pile over a height H0 when
  driven by the buoyant weight (Iverson 1997; ``slumpcore.drain_time`` with
  ``slumpcore.carman_kozeny_permeability``).  A dense pile can only move as fast as liquid reaches its dilating pores, so its creep lasts of order
  ``T_drain dphi / phi`` (dphi ~ 0.05: 58 s for the dense experiment, against the 30-40 s reported).
  A scaled simulation does not keep T_drain / T_fall (it goes with sqrt(H0/d) at fixed Stokes
  number), so dense runs are also shown against t / T_drain.

Why these and not the viscous settling time ``H0 / V_Stokes`` (V_Stokes = (rho_s - rho_f) g d^2 /
(18 eta)): at the Stokes number St = V_Stokes / (sqrt(2) sqrt(g' d)) ~ 0.07 of the experiment it is
14 s, ten times the loose collapse, and nearly the same for both piles (same grains and liquid),
so it cannot carry a contrast whose durations differ tenfold: the loose pile is limited not by
single-grain drag but by the liquid that the contracting pile expels, the dense one by the liquid
the dilating pile draws in.

Pore pressure
-------------
:func:`excess_pore_pressure`: p - p_h with the hydrostatic p_h = rho_f g (z_surface - z_probe), its
mean over the first 10 % of the collapse (gate removal to the stopping time) and the sign of that
mean.  The stopping time, the final front and the time to a fraction of it are those of
:mod:`analysis.fronts` (:func:`~analysis.fronts.stopping_time`: the time after which the front
stays within 1 % of its final value, ``method="final"``, or after which it creeps slower than a
given speed, ``method="creep"``).

Run folders
-----------
:func:`run_observables` reads a finished submerged run (``scene.yaml`` as a plain mapping,
``summary.json``, ``timeseries.csv``, ``basal_pressure.csv``) and :func:`contrast` puts a loose
and a dense run side by side against the data: ``python -m analysis.submerged LOOSE_RUN DENSE_RUN
[--out DIR]`` writes ``contrast.json`` and ``fronts_fall.png``, ``fronts_drain.png``,
``basal_pressure.png`` (the core of ``make submerged-pair``).

The scaled scenes and the scaling table of ``docs/submerged.md`` are study code:
``studies.submerged_scaling``.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from slumpcore import (G, atomic_write_text, carman_kozeny_permeability, drain_time, fall_time,
                       stokes_number, stokes_settling_speed)

from ._figures import new_axes, save_figure
from .fronts import final_front, stopping_time, time_to_fraction
from .io import read_scene, scene_diameter, scene_fluid

__all__ = ["RONDON", "RONDON_CASES", "reference_dir", "read_front", "rondon_front", "time_scales",
           "dimensionless_front", "hydrostatic_pressure", "excess_pore_pressure", "ExcessPressure",
           "read_basal_pressure", "plot_fronts", "plot_basal_pressure", "run_observables",
           "contrast", "save_contrast_figures", "main"]

#: Grains and liquid of Rondon et al. 2011 (validation-targets.md section 4) [SI].
RONDON = {"d": 225e-6, "rho_s": 2500.0, "rho_f": 1010.0, "nu_f": 1.2e-5, "eta_f": 1.2e-5 * 1010.0}

#: The two digitised experiments: file, initial volume fraction, and the checks quoted in
#: validation-targets.md (final front [cm]; fraction of it reached by a time [s]).
RONDON_CASES = {
    "loose": {"file": "loose_L6_H4.8_front.tsv", "phi0": 0.55, "final_cm": 21.2, "check": (0.96, 1.9)},
    "dense": {"file": "dense_L6_H4.2_front.tsv", "phi0": 0.60, "final_cm": 12.1, "check": (0.95, 5.0)},
}

#: The submerged criteria, written before the ladder's runs (docs/submerged.md, section 3; issue
#: 14, item 4), and the one place every submerged comparison reads them: each runout within
#: ``runout_rel_tol`` of the data's at ``data_time_s`` (C1), the loose/dense runout ratio
#: ``ratio`` +- ``ratio_tol`` (C2), the dense pile at least ``t95_ratio_min`` times as slow to
#: 95 % of its runout (C3), and the basal excess pressure under the column over the first
#: ``pressure_fraction`` of each collapse positive for the loose pile and negative for the dense (C4)
CRITERIA = {"runout_rel_tol": 0.20, "ratio": 2.5, "ratio_tol": 0.4, "t95_ratio_min": 2.0,
            "pressure_fraction": 0.2, "data_time_s": {"loose": 4.0, "dense": 6.0}}


def criteria_checks(loose: float, dense: float, loose_data: float, dense_data: float, t95_ratio: float,
                    p_loose: float = np.nan, p_dense: float = np.nan) -> dict:
    """The verdicts C1-C4 of :data:`CRITERIA` on one loose/dense pair.

    Parameters
    ----------
    loose, dense : float
        Runouts (L - L0)/L0 of the two piles.
    loose_data, dense_data : float
        The data's runouts at ``CRITERIA["data_time_s"]`` (:func:`data_runout`).
    t95_ratio : float
        Dense over loose time to 95 % of the runout.
    p_loose, p_dense : float, optional
        Basal excess pressure under the column over the first ``pressure_fraction`` of each
        collapse, over the buoyant weight; NaN (not measured) leaves C4 out.

    Returns
    -------
    dict
        The ratios, booleans ``C1_loose``, ``C1_dense``, ``C2_ratio``, ``C3_t95``, ``C4_signs``
        (if judged) and ``all`` (every judged criterion holds).
    """
    c = CRITERIA
    ratio = loose / dense
    out = {"loose_runout": loose, "dense_runout": dense, "loose_over_data": loose / loose_data,
           "dense_over_data": dense / dense_data, "ratio": ratio, "t95_ratio": t95_ratio,
           "C1_loose": bool(abs(loose / loose_data - 1) <= c["runout_rel_tol"]),
           "C1_dense": bool(abs(dense / dense_data - 1) <= c["runout_rel_tol"]),
           "C2_ratio": bool(abs(ratio - c["ratio"]) <= c["ratio_tol"]),
           "C3_t95": bool(t95_ratio >= c["t95_ratio_min"])}
    if np.isfinite(p_loose) and np.isfinite(p_dense):
        out.update({"p_loose_over_weight": p_loose, "p_dense_over_weight": p_dense,
                    "C4_signs": bool(p_loose > 0 > p_dense)})
    out["all"] = all(v for k, v in out.items() if k[:2] in ("C1", "C2", "C3", "C4"))
    return out


_NAME_RE = re.compile(r"_L(?P<L>\d+(?:\.\d+)?)_H(?P<H>\d+(?:\.\d+)?)_")


def reference_dir() -> Path:
    """Folder of the digitised data: ``$SLUMPLAB_REFERENCE/rondon2011`` if set, else
    ``../shared/reference/rondon2011`` beside the repository if it exists, else the copy in
    ``docs/data/rondon2011``."""
    env = os.environ.get("SLUMPLAB_REFERENCE")
    if env:
        return Path(env) / "rondon2011"
    repo = Path(__file__).resolve().parents[1]
    shared = repo.parent / "shared" / "reference" / "rondon2011"
    return shared if shared.is_dir() else repo / "docs" / "data" / "rondon2011"


def read_front(path: str | Path) -> pd.DataFrame:
    """Read a digitised front file (``time_s``, ``front_cm``).

    Parameters
    ----------
    path : str or Path
        A ``*_L<L0 cm>_H<H0 cm>_front.tsv`` file.

    Returns
    -------
    pandas.DataFrame
        Columns ``t`` [s] and ``front_m`` [m], sorted by time; ``attrs`` hold ``L0``, ``H0`` [m]
        (from the file name, NaN if it has none) and ``source``.

    Raises
    ------
    FileNotFoundError, ValueError
        Missing file; missing columns, non-numeric or non-finite values, repeated times.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such front file")
    df = pd.read_csv(path, sep="\t", comment="#")
    lack = sorted({"time_s", "front_cm"} - set(df.columns))
    if lack:
        raise ValueError(f"{path}: columns {lack} missing (have {list(df.columns)})")
    t = pd.to_numeric(df["time_s"], errors="coerce").to_numpy(float)
    x = pd.to_numeric(df["front_cm"], errors="coerce").to_numpy(float)
    if t.size < 2 or not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise ValueError(f"{path}: needs at least 2 rows of finite numbers")
    order = np.argsort(t, kind="stable")
    t, x = t[order], x[order]
    if np.any(np.diff(t) <= 0):
        raise ValueError(f"{path}: repeated times")
    out = pd.DataFrame({"t": t, "front_m": x / 100.0})
    m = _NAME_RE.search(path.name)
    out.attrs.update({"L0": float(m["L"]) / 100 if m else float("nan"),
                      "H0": float(m["H"]) / 100 if m else float("nan"), "source": str(path)})
    return out


def rondon_front(case: str, folder: str | Path | None = None) -> pd.DataFrame:
    """The digitised front of ``case`` (``loose`` or ``dense``), with ``attrs`` also holding ``phi0``
    and ``case``."""
    if case not in RONDON_CASES:
        raise ValueError(f"case must be one of {sorted(RONDON_CASES)} (got {case!r})")
    df = read_front(Path(folder or reference_dir()) / RONDON_CASES[case]["file"])
    df.attrs.update({"phi0": RONDON_CASES[case]["phi0"], "case": case})
    return df


def data_runout(case: str, t: float | None = None, folder: str | Path | None = None) -> float:
    """The data's runout (L - L0)/L0 at ``t`` [s] (default: ``CRITERIA["data_time_s"][case]``,
    where the criteria compare it)."""
    df = rondon_front(case, folder)
    t = CRITERIA["data_time_s"][case] if t is None else t
    return float((np.interp(t, df["t"], df["front_m"]) - df.attrs["L0"]) / df.attrs["L0"])


def time_scales(H0: float, rho_s: float, rho_f: float, eta_f: float | None = None,
                d: float | None = None, phi0: float | None = None, g: float = G) -> dict:
    """The time scales of the dimensionless front (module docstring).

    Parameters
    ----------
    H0 : float
        Column height [m].
    rho_s, rho_f : float
        Grain and fluid densities [kg/m^3], rho_f < rho_s.
    eta_f, d, phi0 : float, optional
        Fluid viscosity [Pa s], grain diameter [m] and initial volume fraction: all three give
        ``T_drain`` and ``T_stokes`` as well.
    g : float
        Gravity [m/s^2].

    Returns
    -------
    dict
        ``T_fall`` [s] and ``g_reduced`` [m/s^2]; with the optional inputs also ``T_drain``,
        ``T_stokes`` (H0 / V_Stokes), ``permeability`` [m^2], ``stokes`` (St of Courrech du Pont
        et al. 2003) and ``drain_to_fall``.
    """
    if not (H0 > 0 and rho_s > rho_f >= 0):
        raise ValueError(f"need H0 > 0 and rho_s > rho_f >= 0 (got H0={H0}, rho_s={rho_s}, rho_f={rho_f})")
    gp = g * (rho_s - rho_f) / rho_s
    out = {"g_reduced": gp, "T_fall": fall_time(H0, gp)}
    if eta_f is not None and d is not None and phi0 is not None:
        if not (eta_f > 0 and d > 0 and 0 < phi0 < 1):
            raise ValueError("need eta_f > 0, d > 0 and 0 < phi0 < 1")
        k = carman_kozeny_permeability(d, phi0)
        out.update({"permeability": k, "T_drain": drain_time(eta_f, H0, k, rho_s, rho_f, g),
                    "T_stokes": H0 / stokes_settling_speed(d, rho_s, rho_f, eta_f, g),
                    "stokes": stokes_number(d, rho_s, rho_f, eta_f, g)})
        out["drain_to_fall"] = out["T_drain"] / out["T_fall"]
    return out


def _front_column(df: pd.DataFrame) -> np.ndarray:
    for c in ("front_m", "front"):          # ``front`` is the column of a run's timeseries.csv
        if c in df.columns:
            return df[c].to_numpy(float)
    raise ValueError(f"front table needs a column front_m (or front) [m] (have {list(df.columns)})")


def dimensionless_front(df: pd.DataFrame, L0: float, T: float) -> pd.DataFrame:
    """``t_star = t / T``, ``runout = (L - L0) / L0`` and ``L_over_L0`` of a front table
    (columns ``t`` [s] and ``front_m`` or ``front`` [m])."""
    if not (L0 > 0 and T > 0):
        raise ValueError(f"need L0 > 0 and T > 0 (got {L0}, {T})")
    if "t" not in df.columns:
        raise ValueError("front table needs a column t [s]")
    L = _front_column(df)
    return pd.DataFrame({"t_star": df["t"].to_numpy(float) / T, "runout": (L - L0) / L0,
                         "L_over_L0": L / L0})


def hydrostatic_pressure(rho_f: float, z_surface: float, z_probe, g: float = G):
    """p_h = rho_f g (z_surface - z_probe) [Pa] (gauge, zero at the free surface)."""
    if rho_f < 0:
        raise ValueError("rho_f must be >= 0")
    z = np.asarray(z_probe, dtype=float)
    if np.any(z > z_surface):
        raise ValueError("a probe lies above the free surface")
    return rho_f * g * (z_surface - z)


@dataclass
class ExcessPressure:
    """Basal excess pore pressure of a run (all pressures in Pa, times in s after gate removal).

    Attributes
    ----------
    t : numpy.ndarray
        Times (n_t,).
    excess : numpy.ndarray
        p - p_h, shape (n_t, n_probes).
    start_window : tuple
        (t_start, t_start + fraction * duration): the start of the collapse.
    start_mean, start_extreme : numpy.ndarray
        Mean, and the value of largest magnitude, of the excess in the start window, per probe.
    start_sign : numpy.ndarray
        +1 / -1 where ``|start_mean|`` exceeds ``noise``, else 0, per probe.
    normalized : numpy.ndarray or None
        ``excess / weight`` when the buoyant weight of the column was given.
    """

    t: np.ndarray
    excess: np.ndarray
    start_window: tuple
    start_mean: np.ndarray
    start_extreme: np.ndarray
    start_sign: np.ndarray
    normalized: np.ndarray | None = None


def excess_pore_pressure(t, p, rho_f: float, z_surface: float, z_probe, duration: float,
                         t_start: float = 0.0, fraction: float = 0.1, noise: float = 0.0,
                         weight: float | None = None, g: float = G) -> ExcessPressure:
    """Excess pore pressure at basal probes and its sign at the start of the collapse.

    Parameters
    ----------
    t : array_like
        Times [s], increasing.
    p : array_like
        Probe pressures [Pa] (gauge: zero at the free surface), shape (n_t,) or (n_t, n_probes).
    rho_f : float
        Fluid density [kg/m^3].
    z_surface : float
        Height of the free liquid surface [m].
    z_probe : float or array_like
        Probe heights [m] (one, or one per probe).
    duration : float
        Duration of the collapse [s] (e.g. :func:`stopping_time` of the front).
    t_start : float
        Gate removal [s].
    fraction : float
        The start is ``t_start .. t_start + fraction * duration`` (default the first 10 %).
    noise : float
        |mean| at or below this [Pa] gives sign 0 (e.g. the probes' noise before the release).
    weight : float, optional
        Buoyant weight of the column per area, (rho_s - rho_f) g phi0 H0 [Pa], for ``normalized``.

    Returns
    -------
    ExcessPressure

    Raises
    ------
    ValueError
        On shapes that do not match, a non-positive duration, or no sample in the start window.
    """
    t = np.asarray(t, dtype=float)
    p = np.asarray(p, dtype=float)
    if p.ndim == 1:
        p = p[:, None]
    if p.ndim != 2 or p.shape[0] != t.size:
        raise ValueError(f"p must have shape (n_t,) or (n_t, n_probes) with n_t = {t.size} (got {p.shape})")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ValueError("t must increase")
    if not (duration > 0 and 0 < fraction <= 1):
        raise ValueError(f"need duration > 0 and 0 < fraction <= 1 (got {duration}, {fraction})")
    ph = np.broadcast_to(hydrostatic_pressure(rho_f, z_surface, z_probe, g), (p.shape[1],))
    excess = p - ph[None, :]
    win = (t_start, t_start + fraction * duration)
    m = (t >= win[0]) & (t <= win[1])
    if not m.any():
        raise ValueError(f"no sample in the start window {win[0]:.4g} .. {win[1]:.4g} s")
    e = excess[m]
    mean = e.mean(axis=0)
    extreme = e[np.argmax(np.abs(e), axis=0), np.arange(e.shape[1])]
    sign = np.where(np.abs(mean) > noise, np.sign(mean), 0.0).astype(int)
    norm = excess / weight if weight else None
    return ExcessPressure(t=t, excess=excess, start_window=win, start_mean=mean,
                          start_extreme=extreme, start_sign=sign, normalized=norm)


def read_basal_pressure(path: str | Path) -> tuple[np.ndarray, np.ndarray, list]:
    """``(t, excess, x)`` from a run's ``basal_pressure.csv`` (columns ``t_s`` and
    ``p_excess_Pa_x<x>``, written by ``slumplab.cfddem``; excess over hydrostatic already)."""
    df = pd.read_csv(path)
    cols = [c for c in df.columns if c.startswith("p_excess_Pa_x")]
    if "t_s" not in df.columns or not cols:
        raise ValueError(f"{path}: needs t_s and p_excess_Pa_x<x> columns")
    return (df["t_s"].to_numpy(float), df[cols].to_numpy(float),
            [float(c[len("p_excess_Pa_x"):]) for c in cols])


def plot_fronts(sim: Mapping[str, pd.DataFrame] | pd.DataFrame | None = None, cases: Sequence[str] = ("loose", "dense"),
                time_scale: str = "fall", sim_scales: Mapping[str, dict] | None = None,
                ax=None, folder: str | Path | None = None):
    """Simulated front curves beside the digitised data, as (L - L0)/L0 against t / T.

    Parameters
    ----------
    sim : DataFrame or mapping label -> DataFrame, optional
        Simulated fronts: columns ``t`` [s after gate removal] and ``front_m`` (or ``front``) [m].
        A single DataFrame is labelled ``simulation``.
    cases : sequence of str
        Which experiments to draw (``loose``, ``dense``).
    time_scale : {"fall", "drain", "s"}
        t / T_fall, t / T_drain (:func:`time_scales`), or seconds.
    sim_scales : mapping label -> dict, optional
        For each simulation: ``L0``, ``H0`` [m], ``rho_s``, ``rho_f`` and, for ``drain``, ``eta_f``,
        ``d``, ``phi0`` (its own scene's values).  Missing: the simulation is taken to have the
        scales of the experiment whose name occurs in its label (``loose``/``dense``), else of the
        first case.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new 6.5 x 4.2 in figure).
    folder : path, optional
        Folder of the digitised data (default :func:`reference_dir`).

    Returns
    -------
    matplotlib.axes.Axes
        Data sets first (``ax.lines[0:len(cases)]``), then the simulations.
    """
    if time_scale not in ("fall", "drain", "s"):
        raise ValueError(f"time_scale must be 'fall', 'drain' or 's' (got {time_scale!r})")
    if isinstance(sim, pd.DataFrame):
        sim = {"simulation": sim}
    sim = dict(sim or {})
    sim_scales = dict(sim_scales or {})

    def scale_of(sc: dict) -> float:
        if time_scale == "s":
            return 1.0
        ts = time_scales(sc["H0"], sc["rho_s"], sc["rho_f"], sc.get("eta_f"), sc.get("d"), sc.get("phi0"))
        key = "T_fall" if time_scale == "fall" else "T_drain"
        if key not in ts:
            raise ValueError(f"time_scale 'drain' needs eta_f, d and phi0 (got {sorted(sc)})")
        return ts[key]

    ax = new_axes(ax, (6.5, 4.2))
    colours = {"loose": "tab:red", "dense": "tab:blue"}
    exp_scales = {}
    for case in cases:
        df = rondon_front(case, folder)
        sc = {"L0": df.attrs["L0"], "H0": df.attrs["H0"], "rho_s": RONDON["rho_s"],
              "rho_f": RONDON["rho_f"], "eta_f": RONDON["eta_f"], "d": RONDON["d"], "phi0": df.attrs["phi0"]}
        exp_scales[case] = sc
        nd = dimensionless_front(df, sc["L0"], scale_of(sc))
        ax.plot(nd["t_star"], nd["runout"], "o", ms=5, mfc="none", color=colours.get(case, "k"),
                label=f"Rondon et al. 2011, {case} (phi0 {sc['phi0']:.2f}, H0 {100 * sc['H0']:.1f} cm)")
    for label, df in sim.items():
        sc = sim_scales.get(label)
        if sc is None:
            match = [c for c in exp_scales if c in label]
            if not exp_scales:
                raise ValueError(f"no scales for simulation {label!r}: give sim_scales")
            sc = exp_scales[match[0] if match else next(iter(exp_scales))]
        colour = next((colours[c] for c in colours if c in label), None)
        nd = dimensionless_front(df, sc["L0"], scale_of(sc))
        ax.plot(nd["t_star"], nd["runout"], "-", lw=1.6, color=colour, label=label)
    ax.set_xlabel({"fall": "t / T_fall,  T_fall = sqrt(H0 / g'),  g' = g (rho_s - rho_f) / rho_s",
                   "drain": "t / T_drain,  T_drain = eta H0 / (k (rho_s - rho_f) g)",
                   "s": "t [s]"}[time_scale], fontsize=8)
    ax.set_ylabel("(L - L0) / L0")
    ax.set_ylim(bottom=0)
    ax.set_xlim(left=0)
    ax.legend(fontsize=7)
    return ax


# ---- run folders: one run's observables and the loose/dense contrast ----------------------------------
#: The creep stopping criterion of :func:`run_observables`: front speed below 1 % of L0 per second
#: (0.6 mm/s for Rondon's 6 cm column: a tenth of a grain per second), over a 2 s window.
CREEP_SPEED = 0.01
CREEP_WINDOW = 2.0


def run_observables(run: str | Path, tol: float = 0.01, start_fraction: float = 0.1,
                    noise: float | None = None) -> dict:
    """Observables of a finished submerged run folder.

    Parameters
    ----------
    run : path
        A run folder of the cfddem engine: ``DONE``, ``scene.yaml`` (the validated scene, read as
        a plain mapping), ``summary.json``, ``timeseries.csv`` (``t`` [s], ``front`` [m]) and, if
        the probes ran, ``basal_pressure.csv``.
    tol : float
        Stopping criterion of :func:`stopping_time` (front within ``tol`` of L_inf).
    start_fraction : float
        The start of the collapse for the pore-pressure sign (first 10 %).
    noise : float, optional
        Pressure below which the sign is 0 [Pa]; default 1 % of the buoyant weight of the column.

    Returns
    -------
    dict
        ``L0, H0, phi0, rho_s, rho_f, eta_f, d`` and ``T_fall, T_drain``; ``runout_m``,
        ``runout_normalized``, ``t95_s``, ``stop_s`` (and over T_fall / T_drain); with probes,
        ``probe_x_m``, ``start_mean_Pa``, ``start_sign`` per probe, ``start_sign_under_column`` (sign
        of the mean over the probes under the initial column), ``weight_Pa``.  ``front`` (DataFrame)
        for the plots.
    """
    import json

    run = Path(run)
    if not (run / "DONE").is_file():
        raise ValueError(f"{run}: not a finished run (no DONE)")
    s = read_scene(run / "scene.yaml")
    summary = json.loads((run / "summary.json").read_text())
    fl = scene_fluid(s)
    if fl is None:
        raise ValueError(f"{run}: a dry run (fluid none)")
    L0, H0 = s["column"]["length"], s["column"]["height"]
    phi0 = float(summary.get("initial_volume_fraction") or s["packing"].get("volume_fraction") or 0.58)
    d = float(summary.get("grain_diameter_m") or scene_diameter(s))
    rho_s = s["grains"]["density"]
    ts = time_scales(H0, rho_s, fl["density"], fl["viscosity"], d, phi0)
    series = pd.read_csv(run / "timeseries.csv")
    t, f = series["t"].to_numpy(float), _front_column(series)
    t_stop = stopping_time(t, f, tol=tol)
    out = {"run": str(run), "L0": L0, "H0": H0, "phi0": phi0, "d": d, "rho_s": rho_s,
           "rho_f": fl["density"], "eta_f": fl["viscosity"], "T_fall": ts["T_fall"], "T_drain": ts["T_drain"],
           "runout_m": final_front(f), "runout_normalized": (final_front(f) - L0) / L0,
           "t95_s": time_to_fraction(t, f, 0.95), "stop_s": t_stop}
    # the creep criterion: the front speed (slope over CREEP_WINDOW) stays below CREEP_SPEED x L0;
    # a pile still faster at the end of the record has only a lower bound, the record's end
    t_creep = stopping_time(t, f, method="creep", v_creep=CREEP_SPEED * L0, window=CREEP_WINDOW)
    # time to 95 % of the runout (L - L0 against L_inf - L0): the duration measure that a slow
    # grain-scale creep at the toe does not move much
    out["t95_runout_s"] = time_to_fraction(t, f - L0, 0.95)
    out["still_creeping"] = bool(not np.isfinite(t_creep))
    out["stop_creep_s"] = float(t[-1]) if out["still_creeping"] else t_creep
    for k in ("t95_s", "t95_runout_s", "stop_s", "stop_creep_s"):
        out[k.replace("_s", "_over_T_fall")] = out[k] / ts["T_fall"]
        out[k.replace("_s", "_over_T_drain")] = out[k] / ts["T_drain"]
    weight = (rho_s - fl["density"]) * G * phi0 * H0
    out["weight_Pa"] = weight
    bp = run / "basal_pressure.csv"
    if bp.is_file() and np.isfinite(t_stop) and t_stop > 0:
        tb, excess, xs = read_basal_pressure(bp)
        # already relative to hydrostatic: z_surface = z_probe gives p_h = 0
        res = excess_pore_pressure(tb, excess, fl["density"], 0.0, 0.0, duration=t_stop,
                                   fraction=start_fraction, noise=0.01 * weight if noise is None else noise,
                                   weight=weight)
        under = np.array(xs) < L0
        m_under = float(res.start_mean[under].mean()) if under.any() else float("nan")
        thr = 0.01 * weight if noise is None else noise
        out.update({"probe_x_m": xs, "start_fraction": start_fraction, "start_window_s": list(res.start_window),
                    "start_mean_Pa": res.start_mean.tolist(), "start_extreme_Pa": res.start_extreme.tolist(),
                    "start_sign": res.start_sign.tolist(), "start_mean_under_column_Pa": m_under,
                    "start_sign_under_column": int(np.sign(m_under)) if abs(m_under) > thr else 0})
    out["front"] = pd.DataFrame({"t": t, "front_m": f})
    return out


def contrast(loose_run: str | Path, dense_run: str | Path, out: str | Path | None = None,
             folder: str | Path | None = None) -> dict:
    """The loose/dense contrast of two runs, judged by :data:`CRITERIA` (issue 14, item 4).

    Returns
    -------
    dict
        ``loose``, ``dense`` (from :func:`run_observables` with the criteria's pressure window,
        without the front table; plus ``runout_at_criteria_time``, the runout at
        ``CRITERIA["data_time_s"]``, or at the run's end if it is shorter), ``data`` (the same
        observables of the digitised fronts, and ``runout_at_criteria_time``), ``criteria``,
        ``verdict`` (:func:`criteria_checks`: C1-C4) and ``checks``, the information ratios
        ``runout_ratio`` (dense/loose), ``t95_ratio`` (of L), ``stop_ratio``,
        ``stop_creep_ratio``, ``t95_runout_ratio`` (of L - L0) and their data values.  With
        ``out``, ``contrast.json``, ``fronts_fall.png`` and ``fronts_drain.png`` are written there.
    """
    import json

    frac = CRITERIA["pressure_fraction"]
    obs = {"loose": run_observables(loose_run, start_fraction=frac),
           "dense": run_observables(dense_run, start_fraction=frac)}
    data = {}
    for case in ("loose", "dense"):
        df = rondon_front(case, folder)
        t, f = df["t"].to_numpy(), df["front_m"].to_numpy()
        L0 = df.attrs["L0"]
        data[case] = {"runout_normalized": (final_front(f) - L0) / L0, "t95_s": time_to_fraction(t, f, 0.95),
                      "t95_runout_s": time_to_fraction(t, f - L0, 0.95), "stop_s": stopping_time(t, f),
                      "runout_at_criteria_time": data_runout(case, folder=folder)}
    lo, de = obs["loose"], obs["dense"]
    # information beside the verdicts (the issue-5 checks on these moved after their results:
    # docs/submerged.md, section 6.3); a creep ratio is a lower bound while the dense pile creeps
    checks = {"runout_ratio": de["runout_normalized"] / lo["runout_normalized"],
              "t95_ratio": de["t95_s"] / lo["t95_s"], "stop_ratio": de["stop_s"] / lo["stop_s"],
              "stop_creep_ratio": de["stop_creep_s"] / lo["stop_creep_s"],
              "stop_creep_ratio_is_lower_bound": bool(de["still_creeping"]),
              "t95_runout_ratio": de["t95_runout_s"] / lo["t95_runout_s"],
              "data_runout_ratio": data["dense"]["runout_normalized"] / data["loose"]["runout_normalized"],
              "data_t95_ratio": data["dense"]["t95_s"] / data["loose"]["t95_s"],
              "data_stop_ratio": data["dense"]["stop_s"] / data["loose"]["stop_s"],
              "data_t95_runout_ratio": data["dense"]["t95_runout_s"] / data["loose"]["t95_runout_s"]}

    def p_over_w(o):
        return o.get("start_mean_under_column_Pa", np.nan) / o["weight_Pa"]

    for case, o in obs.items():
        # C1 reads the run where it reads the data (a shorter run: at its end, where it must rest)
        f = o["front"]
        x = float(np.interp(CRITERIA["data_time_s"][case], f["t"], f["front_m"]))
        o["runout_at_criteria_time"] = (x - o["L0"]) / o["L0"]
    verdict = criteria_checks(lo["runout_at_criteria_time"], de["runout_at_criteria_time"],
                              data["loose"]["runout_at_criteria_time"], data["dense"]["runout_at_criteria_time"],
                              checks["t95_runout_ratio"], p_over_w(lo), p_over_w(de))
    res = {"loose": {k: v for k, v in lo.items() if k != "front"},
           "dense": {k: v for k, v in de.items() if k != "front"}, "data": data,
           "criteria": CRITERIA, "verdict": verdict, "checks": checks}
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "contrast.json", json.dumps(res, indent=2, default=float) + "\n")
        save_contrast_figures(obs, {"loose": loose_run, "dense": dense_run}, out, folder)
    return res


def save_contrast_figures(obs: Mapping[str, dict], runs: Mapping[str, str | Path], out: str | Path,
                          folder: str | Path | None = None) -> list[Path]:
    """``fronts_fall.png``, ``fronts_drain.png`` (:func:`plot_fronts` of both runs beside the
    data) and ``basal_pressure.png`` (:func:`plot_basal_pressure`) into ``out``; the figures are
    closed.

    Parameters
    ----------
    obs : mapping case -> dict
        :func:`run_observables` of the ``loose`` and ``dense`` runs (with their ``front``).
    runs : mapping case -> path
        Their run folders.
    out : path
        An existing folder.
    folder : path, optional
        Folder of the digitised data.

    Returns
    -------
    list of Path
    """
    out = Path(out)
    sims = {f"CFD-DEM {c} (phi0 {obs[c]['phi0']:.3f}, d {1e3 * obs[c]['d']:.3g} mm)": obs[c]["front"]
            for c in ("loose", "dense")}
    scales = {lab: {k: obs[c][k] for k in ("L0", "H0", "rho_s", "rho_f", "eta_f", "d", "phi0")}
              for lab, c in zip(sims, ("loose", "dense"))}
    files = [save_figure(lambda: plot_fronts(sims, time_scale=ts_name, sim_scales=scales, folder=folder),
                         out / f"fronts_{ts_name}.png") for ts_name in ("fall", "drain")]
    files.append(save_figure(lambda: plot_basal_pressure({c: runs[c] for c in ("loose", "dense")}, obs),
                             out / "basal_pressure.png", dpi=130))
    return files


def plot_basal_pressure(runs: Mapping[str, str | Path], obs: Mapping[str, dict], ax=None):
    """Basal excess pore pressure / buoyant weight against t / T_fall: the mean of the probes under
    the initial column (solid) and the probes beyond it (dotted), one colour per run.

    Parameters
    ----------
    runs : mapping case -> path
        Run folders (their ``basal_pressure.csv``; a run without one is left out).
    obs : mapping case -> dict
        :func:`run_observables` of the same runs (``L0`` [m], ``phi0``, ``T_fall`` [s],
        ``weight_Pa``).
    ax : matplotlib.axes.Axes, optional
        Default: a new 6.4 x 3.6 in figure.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax, (6.4, 3.6))
    for (case, run), colour in zip(runs.items(), ("tab:orange", "tab:blue")):
        o = obs[case]
        path = Path(run) / "basal_pressure.csv"
        if not path.is_file():
            continue
        t, p, xs = read_basal_pressure(path)
        xs = np.asarray(xs)
        keep = t >= 0
        under = xs < o["L0"]
        lab = f"{case} (phi0 {o['phi0']:.3f})"
        # each fluid step's pressure carries the grain-scale rearrangements (the liquid is
        # incompressible); the curves are running means over T_fall / 2, the raw series faint
        tk = t[keep]
        n_win = max(1, int(round(0.5 * o["T_fall"] / max(np.median(np.diff(tk)), 1e-12))))

        def smooth(y):
            return pd.Series(y).rolling(n_win, center=True, min_periods=1).mean().to_numpy()

        raw = p[keep][:, under].mean(axis=1) / o["weight_Pa"]
        ax.plot(tk / o["T_fall"], raw, color=colour, lw=0.3, alpha=0.25)
        ax.plot(tk / o["T_fall"], smooth(raw), color=colour, lw=1.8,
                label=lab + ", under the column (running mean over T_fall/2)")
        if (~under).any():
            ax.plot(tk / o["T_fall"], smooth(p[keep][:, ~under].mean(axis=1) / o["weight_Pa"]), color=colour,
                    ls=":", lw=1, label=lab + ", beyond L0")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_ylim(-0.8, 1.0)
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlim(left=0)
    ax.set_xlabel("t / T_fall (gate opens at 0)")
    ax.set_ylabel("basal excess pore pressure / buoyant weight")
    ax.legend(fontsize=7)
    return ax


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.submerged LOOSE_RUN DENSE_RUN [--out DIR]``: the contrast (exit 0 if
    every criterion of :data:`CRITERIA` holds, 1 if not, 2 on an error)."""
    import argparse
    import sys

    ap = argparse.ArgumentParser(prog="python -m analysis.submerged",
                                 description="Loose/dense contrast of two submerged runs against "
                                             "Rondon et al. 2011.")
    ap.add_argument("loose")
    ap.add_argument("dense")
    ap.add_argument("--out", help="folder for contrast.json and the front plots (default: none)")
    a = ap.parse_args(argv)
    try:
        res = contrast(a.loose, a.dense, a.out)
    except (ValueError, FileNotFoundError, KeyError) as exc:
        print(f"python -m analysis.submerged: error: {exc}", file=sys.stderr)
        return 2
    c = res["verdict"]
    yes = {True: "holds", False: "FAILS"}
    print(f"runout loose {c['loose_runout']:.3f} ({c['loose_over_data']:.2f} of the data), dense "
          f"{c['dense_runout']:.3f} ({c['dense_over_data']:.2f}): C1 {yes[c['C1_loose'] and c['C1_dense']]}; "
          f"loose/dense {c['ratio']:.2f}: C2 {yes[c['C2_ratio']]}; t95 dense/loose {c['t95_ratio']:.2f}: "
          f"C3 {yes[c['C3_t95']]}; "
          + (f"p_e/W {c['p_loose_over_weight']:+.3f} / {c['p_dense_over_weight']:+.3f}: C4 {yes[c['C4_signs']]}"
             if "C4_signs" in c else "C4 not judged (no probes)")
          + f": contrast {yes[c['all']]}")
    return 0 if c["all"] else 1


if __name__ == "__main__":
    from analysis.__main__ import use_batch_backend  # the command line picks the backend
    use_batch_backend()
    raise SystemExit(main())
