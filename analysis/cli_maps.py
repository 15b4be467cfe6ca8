"""``python -m analysis maps``: maps of a collapse's coarse-grained fields, and its (I, mu), (I, phi)
points against the inclined-plane closures, with mu(I)'s ill-posed ranges marked.

Usage::

    python -m analysis maps FIELDS.csv [--closure CLOSURE.yaml] [--out DIR] [--times T ...]
                                       [--phi-dense 0.45] [--base-clearance 2]

``FIELDS.csv`` is the output of ``python -m analysis cg`` (columns t x z phi gamma_dot mu I p ...).
Writes into DIR (default: the folder of FIELDS.csv):

* ``maps.png`` (:func:`plot_field_maps`): phi, I, mu and gamma_dot on the x-z plane at up to four
  times (rows), with the grid points where plain mu(I) is ill posed (Barker et al. 2015,
  ``analysis.wellposed``) hatched;
* ``closure_points.png`` (:func:`plot_closure_points`): the (I, mu) and (I, phi) points of the
  dense flowing pile (phi above ``--phi-dense``, more than ``--base-clearance`` grain diameters
  above the base, finite I > 0) coloured by time, against mu(I) and phi(I) of the closure file
  (its dry closure: mu_s, mu_2, I0, phi_max, b; ``analysis.closures``), with the ill-posed I
  ranges shaded;
* ``closure_points.json``: the window, the number of dense points, the share of them outside the
  window (below and above) and the median |mu - mu(I)| / mu(I).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from slumpcore import atomic_write_text

from ._figures import axes_grid, save_figure
from .closures import DRY_PARAMS, mu_of_I, phi_of_I, read_closure
from .wellposed import is_well_posed, well_posed_window

__all__ = ["main", "build_parser", "dense_points", "plot_field_maps", "plot_closure_points"]

_DEFAULT_CLOSURE = Path(__file__).resolve().parents[1] / "docs" / "data" / "closure_incline.yaml"


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m analysis maps",
                                 description="Maps of phi, I, mu, gamma_dot of a collapse and its "
                                             "(I, mu), (I, phi) points against the closures.")
    ap.add_argument("fields", help="CSV written by python -m analysis cg")
    ap.add_argument("--closure", default=str(_DEFAULT_CLOSURE),
                    help="closure YAML of python -m analysis fit (default: docs/data/closure_incline.yaml)")
    ap.add_argument("--out", help="output folder (default: the folder of FIELDS)")
    ap.add_argument("--times", type=float, nargs="+", help="times of the maps (nearest frames; "
                                                            "default: four spread over the run)")
    ap.add_argument("--phi-dense", type=float, default=0.45,
                    help="volume fraction above which a point belongs to the dense pile")
    ap.add_argument("--base-clearance", type=float, default=3.0,
                    help="points closer than this many grain diameters to the base are left out")
    ap.add_argument("--diameter", type=float, default=None,
                    help="grain diameter [m] for --base-clearance (default: from the run folder "
                         "of FIELDS or 2 mm)")
    return ap


def dense_points(df: pd.DataFrame, phi_dense: float, z_min: float) -> pd.DataFrame:
    """Grid points of the dense, flowing pile: phi > phi_dense, z > z_min, finite I > 0 and mu."""
    m = (df["phi"] > phi_dense) & (df["z"] > z_min) & np.isfinite(df["I"]) & (df["I"] > 0) \
        & np.isfinite(df["mu"])
    return df[m]


def _pick_times(ts: np.ndarray, times) -> list[float]:
    if times:
        return sorted({float(ts[np.argmin(np.abs(ts - t))]) for t in times})
    if ts.size <= 4:
        return [float(t) for t in ts]
    idx = np.unique(np.round(np.linspace(0.1, 0.75, 4) * (ts.size - 1)).astype(int))
    return [float(ts[i]) for i in idx]


def plot_field_maps(df: pd.DataFrame, times: list[float], cl: dict, window, axes=None):
    """phi, I, mu and gamma_dot on the x-z plane, one row per time, ill-posed points hatched.

    Parameters
    ----------
    df : pandas.DataFrame
        Fields of ``python -m analysis cg`` (``t x z phi I mu gamma_dot``; lengths in m, t in s).
    times : list of float
        Times of ``df["t"]`` to map (rows).
    cl : dict
        Dry closure (``mu_s, mu_2, I0``).
    window : (float, float)
        The well-posed I window (:func:`analysis.wellposed.well_posed_window`).
    axes : numpy.ndarray of Axes, shape (len(times), 4), optional
        Default: a new figure, 16 in wide, sharing x and y.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.colors import LogNorm

    fields = (("phi", "volume fraction $\\phi$", None, (0.3, 0.65)),
              ("I", "inertial number $I$", "log", (1e-3, 1.0)),
              ("mu", "$\\mu = |\\tau|/P$", None, (0.0, 1.0)),
              ("gamma_dot", "$\\dot\\gamma$ [1/s]", "log", None))
    fig, axes = axes_grid(axes, len(times), 4, (16, 2.2 * len(times) + 0.8), "plot_field_maps",
                          sharex=True, sharey=True)
    xmax = df.loc[df["phi"] > 0.1, "x"].max()
    zmax = df.loc[df["phi"] > 0.1, "z"].max()
    for r, t in enumerate(times):
        fr = df[df["t"] == t]
        xs, zs = np.unique(fr["x"]), np.unique(fr["z"])
        grid = {c: fr.pivot_table(index="z", columns="x", values=c, dropna=False).reindex(
            index=zs, columns=xs).to_numpy() for c in ("phi", "I", "mu", "gamma_dot")}
        solid = grid["phi"] > 0.1
        ill = solid & np.isfinite(grid["I"]) & ~is_well_posed(grid["I"], cl["mu_s"], cl["mu_2"],
                                                               cl["I0"])
        for c, (key, label, scale, lim) in enumerate(fields):
            ax = axes[r, c]
            val = np.where(solid, grid[key], np.nan)
            if scale == "log":
                pos = val[np.isfinite(val) & (val > 0)]
                lo, hi = lim if lim else ((np.percentile(pos, 2), pos.max()) if pos.size else (1e-3, 1))
                im = ax.pcolormesh(xs, zs, np.where(val > 0, val, np.nan), shading="nearest",
                                   norm=LogNorm(vmin=lo, vmax=hi), cmap="viridis")
            else:
                im = ax.pcolormesh(xs, zs, val, shading="nearest", vmin=lim[0], vmax=lim[1],
                                   cmap="viridis")
            if key in ("I", "mu"):
                ax.contourf(xs, zs, ill.astype(float), levels=[0.5, 1.5], colors="none",
                            hatches=["////"])
            fig.colorbar(im, ax=ax, fraction=0.04, pad=0.01)
            ax.set_xlim(0, xmax)
            ax.set_ylim(0, zmax)
            ax.set_aspect("equal")
            if r == 0:
                ax.set_title(label + (" (hatched: ill posed)" if key in ("I", "mu") else ""),
                             fontsize=9)
            if c == 0:
                ax.set_ylabel(f"t = {t:.3f} s\nz [m]")
            if r == len(times) - 1:
                ax.set_xlabel("x [m]")
    fig.suptitle(f"coarse-grained collapse; mu(I) well posed for {window[0]:.3g} < I < "
                 f"{window[1]:.3g} (Barker et al. 2015)", fontsize=10)
    return fig


def plot_closure_points(pts: pd.DataFrame, cl: dict, window, title: str = "", axes=None):
    """The (I, mu) and (I, phi) points of ``pts`` coloured by t, against mu(I) and phi(I) of the
    dry closure ``cl`` (``mu_s, mu_2, I0, phi_max, b``), the ill-posed ranges of I shaded.

    ``axes``: two Axes (default: a new 11 x 4.2 in figure).  Returns the Figure.
    """
    fig, grid = axes_grid(axes, 1, 2, (11, 4.2), "plot_closure_points")
    ax = grid[0]
    Ic = np.logspace(-4, 0.5, 300)
    for a in ax:
        a.axvspan(1e-4, window[0], color="0.85", zorder=0)
        a.axvspan(window[1], 10 ** 0.5, color="0.85", zorder=0)
        a.set_xscale("log")
        a.set_xlim(1e-4, 10 ** 0.5)
        a.set_xlabel("I")
    sc = ax[0].scatter(pts["I"], pts["mu"], c=pts["t"], s=3, cmap="plasma", alpha=0.5)
    ax[0].plot(Ic, mu_of_I(Ic, cl["mu_s"], cl["mu_2"], cl["I0"]), "k-", lw=2,
               label=f"incline fit: $\\mu_s$ {cl['mu_s']:.3f}, $\\mu_2$ {cl['mu_2']:.3f}, "
                     f"$I_0$ {cl['I0']:.3f}")
    ax[0].set_ylabel("$\\mu$")
    ax[0].set_ylim(0, 1.2)
    ax[0].legend(fontsize=8, loc="upper left")
    ax[1].scatter(pts["I"], pts["phi"], c=pts["t"], s=3, cmap="plasma", alpha=0.5)
    ax[1].plot(Ic, phi_of_I(Ic, cl["phi_max"], cl["b"]), "k-", lw=2,
               label=f"incline fit: $\\phi_{{max}}$ {cl['phi_max']:.3f}, b {cl['b']:.3f}")
    ax[1].set_ylabel("$\\phi$")
    ax[1].set_ylim(0.4, 0.68)
    ax[1].legend(fontsize=8, loc="lower left")
    fig.colorbar(sc, ax=ax, label="t [s]", fraction=0.03)
    fig.suptitle(title + " (grey: mu(I) ill posed)", fontsize=10)
    return fig


def _diameter(fields: Path, given: float | None) -> float:
    if given:
        return given
    for folder in (fields.parent, fields.parent.parent):
        setup = folder / "setup.json"
        if setup.is_file():
            return float(json.loads(setup.read_text())["d_mean"])
    return 0.002


def run(args) -> dict:
    fields = Path(args.fields)
    if not fields.is_file():
        raise FileNotFoundError(f"{fields}: no such file (write it with python -m analysis cg)")
    out = Path(args.out) if args.out else fields.parent
    out.mkdir(parents=True, exist_ok=True)
    df = pd.read_csv(fields)
    cl = read_closure(args.closure, require=DRY_PARAMS, kind="dry")
    window = well_posed_window(cl["mu_s"], cl["mu_2"], cl["I0"])
    ts = np.unique(df["t"].to_numpy())
    times = _pick_times(ts, args.times)
    d = _diameter(fields, args.diameter)
    pts = dense_points(df, args.phi_dense, args.base_clearance * d)
    save_figure(lambda: plot_field_maps(df, times, cl, window), out / "maps.png")
    run_name = fields.parent.parent.name if fields.parent.name == "cg" else fields.parent.name
    title = f"{run_name}: dense pile points (phi > {args.phi_dense:g}, z > {args.base_clearance:g} d)"
    save_figure(lambda: plot_closure_points(pts, cl, window, title), out / "closure_points.png",
                tight=False, bbox_inches="tight")
    I = pts["I"].to_numpy()
    mu_pred = mu_of_I(I, cl["mu_s"], cl["mu_2"], cl["I0"])
    inside = (I > window[0]) & (I < window[1])
    res = {
        "fields": str(fields), "closure": str(args.closure), "times_mapped": times,
        "well_posed_window": list(window), "n_dense_points": int(len(pts)),
        "share_below_window": float(np.mean(I <= window[0])) if len(I) else float("nan"),
        "share_above_window": float(np.mean(I >= window[1])) if len(I) else float("nan"),
        "median_rel_mu_deviation": float(np.median(np.abs(pts["mu"] - mu_pred) / mu_pred))
        if len(I) else float("nan"),
        "median_rel_mu_deviation_in_window": float(np.median(
            np.abs(pts["mu"].to_numpy()[inside] - mu_pred[inside]) / mu_pred[inside]))
        if inside.any() else float("nan"),
        "median_phi_deviation": float(np.median(pts["phi"] - phi_of_I(I, cl["phi_max"], cl["b"])))
        if len(I) else float("nan"),
    }
    atomic_write_text(out / "closure_points.json", json.dumps(res, indent=2) + "\n")
    return res


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        res = run(args)
    except (FileNotFoundError, ValueError, KeyError) as e:
        print(f"maps: error: {e}", file=sys.stderr)
        return 2
    print(f"maps: {res['n_dense_points']} dense points; {100 * res['share_below_window']:.1f} % "
          f"below and {100 * res['share_above_window']:.1f} % above the well-posed window "
          f"{res['well_posed_window'][0]:.3g} < I < {res['well_posed_window'][1]:.3g}; wrote "
          f"maps.png, closure_points.png, closure_points.json", file=sys.stderr)
    return 0
