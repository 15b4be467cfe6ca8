"""The dilatancy transient of an immersed incline started from rest, and the constant K.

A loose or dense bed tilted at once (Pailha, Boustingorry & Pouliquen 2008) first compacts or
dilates towards its steady volume fraction phi_eq(J).  Pailha & Pouliquen (2009) write the rate
as ``D phi / D t = -phi gamma_dot tan psi`` with ``tan psi = K (phi - phi_eq(J))``, and add
``tan psi`` to the friction, ``mu = mu_eq(J) + tan psi``.  This module measures both from the
dumps of an incline whose sampling window starts at the tilt (``run.end_time`` small,
``run.sample_time`` the transient; see docs/immersed-closures.md, "Dilatancy"):

* every frame is coarse-grained as in :func:`analysis.incline.incline_profiles` (the same kernel,
  grid, periodic images and per-grain virial);
* the frames are grouped into consecutive time blocks, and the bulk (``margin_d`` from base and
  surface) into *material* bands, each holding the same solid (about ``band_d`` deep): its edges
  sit at fixed values of the cumulative solid height ``m(z) = integral of phi dz`` from the base.
  Each (block, band) is one point with the band's phi (its solid over its thickness), shear rate,
  contact pressure P = sigma_zz, contact friction mu = tau / P and J = eta_f gamma_dot / P;
* ``tan psi = -(D phi / D t) / (phi gamma_dot)``, positive when the bed dilates
  (:mod:`analysis.viscous`'s sign), with the band's rate a centred difference between the
  neighbouring blocks.  A material band needs no advective term: at a fixed height phi would
  also change as the normal velocity carries a phi(z) that varies with depth.

The points have the columns of :func:`analysis.viscous.closure_points` (``block``, ``J``, ``mu``,
``phi``, ``tan_psi``), so :func:`analysis.viscous.bootstrap_immersed` fits them; :func:`fit_k`
fits K alone with phi_eq(J) fixed by a steady calibration's phi_m, and bootstraps over blocks.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from .cg import CoarseGrainer
from .closures import phi_of_J
from .contacts import iter_contact_frames
from .incline import _ADDITIVE, _frame_fields, _run_params, _surface, bulk_mask, derive_profile
from .io import dump_files, iter_frames, read_scene

__all__ = ["transient_points", "fit_k"]


def _frame_time(step: int, first_step: int, t_first: float, dt: float) -> float:
    return t_first + (step - first_step) * dt


def transient_points(run: str | Path, frames_per_block: int = 4, band_d: float = 4.0,
                     margin_d: float = 4.0, width_d: float = 1.0, dz_d: float = 0.25,
                     gamma_min: float = 0.0) -> pd.DataFrame:
    """Closure points of the transient in ``run/post`` (see the module docstring).

    Returns one row per (time block, depth band) with ``t`` [s after the tilt], ``block``
    (``<run name>:<k>``), ``band``, ``zeta_d`` (band centre above the base, in d), ``phi``,
    ``gamma_dot``, ``P``, ``mu`` (contact), ``J``, ``tan_psi`` (NaN at the first and last block,
    or where ``|gamma_dot| <= gamma_min``) and ``phi_layer`` (the layer's mean phi from its
    thickness).  Raises ValueError with fewer than 3 blocks.
    """
    run = Path(run)
    prm = _run_params(run)
    setup = json.loads((run / "setup.json").read_text())
    scene = read_scene(run / "scene.yaml")
    eta = float(scene["fluid"]["viscosity"])
    d, rho_s, Lx, W = prm["d"], prm["rho_s"], prm["length"], prm["width"]
    gfiles = dump_files(run / "post", "grains_")
    nb = len(gfiles) // frames_per_block
    if nb < 3:
        raise ValueError(f"{run}: {len(gfiles)} frames give {nb} blocks of {frames_per_block}; "
                         "need at least 3 for a centred rate")
    steps = [int(f.stem.split("_")[-1]) for f in gfiles]
    t_first = float(setup.get("sample_start", 0.0))
    w = width_d * d
    first = next(iter_frames(gfiles[0])).data
    z_top = float(first["z"].max()) + 6 * w
    nx = max(int(round(Lx / w)), 4)
    cg = CoarseGrainer((np.arange(nx) + 0.5) * Lx / nx, np.arange(0.0, z_top, dz_d * d), w,
                       kernel="gauss", thickness=W, diameter=d)
    gz = cg.grid_z if hasattr(cg, "grid_z") else np.arange(0.0, z_top, dz_d * d)
    reach = cg.support + 1.5 * d

    frames, times, z_base, n_flow = [], [], [], 0
    for gf, st in zip(gfiles[:nb * frames_per_block], steps):
        gdf = next(iter_frames(gf)).data
        cfile = gf.parent / gf.name.replace("grains_", "contacts_")
        cf = next(iter_contact_frames(cfile)) if cfile.is_file() else None
        base = gdf[gdf["type"] == 2]
        z_base.append(float((base["z"] + base["radius"]).mean()))
        n_flow = int((gdf["type"] == 1).sum())
        vol_flow = float((4.0 / 3.0 * math.pi * gdf.loc[gdf["type"] == 1, "radius"] ** 3).sum())
        frames.append((_frame_fields(cg, gdf, cf, Lx, reach, rho_s), vol_flow))
        times.append(_frame_time(st, steps[0], t_first, prm["dt"]))
    zb = float(np.mean(z_base))

    # the bands are material: each holds the same solid, between fixed values of the cumulative
    # solid height m(z) = integral of phi from the base, so a band's phi is its solid over its
    # thickness and its rate is the Lagrangian D phi / D t (no advection by the normal velocity
    # where phi varies with z); the m edges lie inside every block's bulk
    profs, times_b, layers, cums = [], [], [], []
    for b in range(nb):
        sl = frames[b * frames_per_block:(b + 1) * frames_per_block]
        acc = {k: np.mean([f[0][k] for f in sl], axis=0) for k in _ADDITIVE}
        prof = derive_profile(gz, acc, d, rho_s, zb)
        ph = np.nan_to_num(prof["phi"].to_numpy())
        surface = _surface(gz, ph, zb, d)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (ph[1:] + ph[:-1]) * np.diff(gz))])
        profs.append((prof, bulk_mask(gz, zb, surface, d, margin_d)))
        cums.append(cum)
        times_b.append(float(np.mean(times[b * frames_per_block:(b + 1) * frames_per_block])))
        layers.append(sl[0][1] / (Lx * W * (surface - zb)) if surface > zb else float("nan"))
    m_lo = max(float(np.interp(p[1][1], gz, c)) for p, c in zip(profs, cums))
    m_hi = min(float(np.interp(p[1][2], gz, c)) for p, c in zip(profs, cums))
    if m_hi - m_lo < 0.5 * d:
        raise ValueError(f"{run}: the bulk common to every block holds {(m_hi - m_lo) / d:.2g} d of solid")
    n_bands = max(int((m_hi - m_lo) // (0.55 * band_d * d)), 1)
    m_edges = m_lo + np.arange(n_bands + 1) * (m_hi - m_lo) / n_bands
    rows = []
    for b, ((prof, _), t, phi_layer, cum) in enumerate(zip(profs, times_b, layers, cums)):
        inc = np.concatenate([[True], np.diff(cum) > 0])      # m(z) strictly increasing
        edges = np.interp(m_edges, cum[inc], gz[inc])
        for k in range(n_bands):
            band = prof[(gz >= edges[k]) & (gz <= edges[k + 1])]
            P = float(band["P"].mean())
            gdot = float(band["gamma_dot"].mean())
            rows.append({"t": t, "block": f"{run.name}:{b}", "band": k,
                         "zeta_d": float(0.5 * (edges[k] + edges[k + 1]) - zb) / d,
                         "phi": float((m_edges[k + 1] - m_edges[k]) / (edges[k + 1] - edges[k])),
                         "gamma_dot": gdot, "P": P,
                         "mu": float(band["tau"].mean()) / P if P > 0 else float("nan"),
                         "J": eta * abs(gdot) / P if P > 0 else float("nan"),
                         "phi_layer": phi_layer, "b": b})
    df = pd.DataFrame(rows)
    df["tan_psi"] = np.nan
    for k, g in df.groupby("band"):
        g = g.sort_values("b")
        t, ph, gd = g["t"].to_numpy(), g["phi"].to_numpy(), g["gamma_dot"].to_numpy()
        rate = np.full(t.size, np.nan)
        rate[1:-1] = (ph[2:] - ph[:-2]) / (t[2:] - t[:-2])
        with np.errstate(invalid="ignore", divide="ignore"):
            tp = np.where(np.abs(gd) > gamma_min, -rate / (ph * np.abs(gd)), np.nan)
        df.loc[g.index, "tan_psi"] = tp
    return df.drop(columns="b").reset_index(drop=True)


def fit_k(points: pd.DataFrame, phi_m: float, n_boot: int = 1000, seed: int = 0,
          confidence: float = 0.68) -> dict:
    """K of ``tan psi = K (phi - phi_m / (1 + J^(1/2)))`` with phi_m held (the steady fit's),
    by least squares through the origin, and its bootstrap over time blocks.

    Returns ``K``, ``K_std`` (bootstrap), ``K_low``/``K_high`` (percentile interval at
    ``confidence``), ``n_points``, ``n_blocks`` and ``r2`` (the share of the variance of tan psi
    the law explains).
    """
    p = points.dropna(subset=["J", "phi", "tan_psi"])
    p = p[(p["J"] > 0)]
    if len(p) < 3:
        raise ValueError(f"{len(p)} usable transient points; need at least 3")
    x_all = (p["phi"] - phi_of_J(p["J"].to_numpy(), phi_m)).to_numpy()
    t_all = p["tan_psi"].to_numpy()

    def k_of(x, t):
        sxx = float(np.dot(x, x))
        return float(np.dot(x, t) / sxx) if sxx > 0 else float("nan")

    K = k_of(x_all, t_all)
    res = t_all - K * x_all
    r2 = 1.0 - float(np.dot(res, res)) / float(np.dot(t_all - t_all.mean(), t_all - t_all.mean()))
    labels = p["block"].to_numpy()
    uniq = np.unique(labels)
    idx = {u: np.where(labels == u)[0] for u in uniq}

    def stat(sample_idx):
        sel = np.concatenate([idx[uniq[int(i)]] for i in sample_idx])
        return k_of(x_all[sel], t_all[sel])

    boot = stats.bootstrap((np.arange(uniq.size),), stat, n_resamples=n_boot, vectorized=False,
                           method="percentile", confidence_level=confidence,
                           random_state=np.random.default_rng(seed))
    return {"K": K, "K_std": float(boot.standard_error), "K_low": float(boot.confidence_interval.low),
            "K_high": float(boot.confidence_interval.high), "n_points": int(len(p)),
            "n_blocks": int(uniq.size), "r2": r2, "phi_m": phi_m}


def fit_k_joint(points: pd.DataFrame) -> dict:
    """K and phi_m of ``tan psi = K (phi - phi_m / (1 + J^(1/2)))`` fitted together (when no
    steady phi(J) is at hand): :class:`analysis.viscous.DilatancyModel` with phi_m free."""
    from .viscous import DilatancyModel
    p = points.dropna(subset=["J", "phi", "tan_psi"])
    m = DilatancyModel()
    if not m.estimate(p["J"].to_numpy(), p["phi"].to_numpy(), p["tan_psi"].to_numpy()):
        raise ValueError(f"the joint dilatancy fit failed on {len(p)} points")
    K, phi_m = m.params
    sd = np.sqrt(np.diag(m.covariance))
    return {"K": float(K), "K_std": float(sd[0]), "phi_m": float(phi_m), "phi_m_std": float(sd[1]),
            "n_points": int(len(p)), "std_from": "least-squares covariance (points taken as independent)"}


def plot_dilatancy(points: pd.DataFrame, fit: dict, axes=None):
    """tan psi against phi - phi_eq(J) for each run (colour) with the fitted line, and phi(t)."""
    import matplotlib.pyplot as plt
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 4))
    p = points.dropna(subset=["J", "phi", "tan_psi"])
    runs = p["block"].str.rsplit(":", n=1).str[0]
    for name in sorted(runs.unique()):
        q = p[runs == name]
        x = q["phi"] - phi_of_J(q["J"].to_numpy(), fit["phi_m"])
        axes[0].plot(x, q["tan_psi"], "o", ms=4, label=name)
        allq = points[points["block"].str.rsplit(":", n=1).str[0] == name]
        for band, g in allq.groupby("band"):
            axes[1].plot(g["t"], g["phi"], "-", lw=1, label=f"{name}, band {band}")
    xs = np.linspace(*axes[0].get_xlim(), 2)
    axes[0].plot(xs, fit["K"] * xs, "k-", label=f"K = {fit['K']:.3g} ± {fit['K_std']:.2g}")
    axes[0].axhline(0, color="0.7", lw=0.5)
    axes[0].axvline(0, color="0.7", lw=0.5)
    axes[0].set(xlabel=r"$\phi - \phi_{eq}(J)$", ylabel=r"$\tan\psi$",
                title=rf"Pailha & Pouliquen 2009, $\phi_m$ = {fit['phi_m']:.3f}")
    axes[0].legend(fontsize=7)
    axes[1].set(xlabel="t after the tilt [s]", ylabel=r"$\phi$ (material band)")
    axes[1].legend(fontsize=6)
    return axes[0].figure


def main(argv=None) -> int:
    """``python -m analysis.dilatancy RUN [RUN ...] --out FILE.json [--closure C.yaml]``: the
    transient points of each run, K with phi_m from the closure file (its steady phi(J)) when given,
    else K and phi_m fitted together; writes FILE.json, the points as FILE.csv and a figure."""
    import argparse
    import sys
    from ._figures import save_figure
    from .closures import read_closure
    from slumpcore.files import atomic_write_text

    ap = argparse.ArgumentParser(prog="python -m analysis.dilatancy", description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="immersed incline run folders whose window starts at the tilt")
    ap.add_argument("--out", required=True, help="result JSON (the points go to the same name .csv, the "
                                                 "figure to .png)")
    ap.add_argument("--closure", help="immersed closure file whose phi_m fixes phi_eq(J)")
    ap.add_argument("--frames-per-block", type=int, default=5)
    ap.add_argument("--band", type=float, default=4.0, help="material band depth [d] (default 4)")
    ap.add_argument("--n-boot", type=int, default=1000)
    ap.add_argument("--figure", help="the figure's path (default: the result's name, .png)")
    a = ap.parse_args(argv)
    try:
        pts = pd.concat([transient_points(r, frames_per_block=a.frames_per_block, band_d=a.band)
                         for r in a.runs], ignore_index=True)
        joint = fit_k_joint(pts)
        fixed = None
        if a.closure and Path(a.closure).is_file():
            phi_m = float(read_closure(a.closure, require=("phi_m",), kind="immersed")["phi_m"])
            fixed = fit_k(pts, phi_m, n_boot=a.n_boot)
        best = fixed or {**joint, "K_low": float("nan"), "K_high": float("nan")}
    except (ValueError, FileNotFoundError, KeyError) as exc:
        print(f"python -m analysis.dilatancy: error: {exc}", file=sys.stderr)
        return 2
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    pts.to_csv(out.with_suffix(".csv"), index=False)
    result = {"definition": "tan psi = K (phi - phi_m / (1 + J^(1/2))), D phi/D t = -phi gamma_dot tan psi "
                            "(Pailha & Pouliquen 2009); J and mu from the contact stress",
              "K": best["K"], "K_std": best["K_std"], "relative_uncertainty": best["K_std"] / abs(best["K"]),
              "phi_eq_from": "closure " + a.closure if fixed else "joint fit",
              "fixed_phi_m": fixed, "joint": joint, "runs": list(a.runs),
              "J_range": [float(pts["J"].min()), float(pts["J"].max())],
              "phi_range": [float(pts["phi"].min()), float(pts["phi"].max())]}
    atomic_write_text(out, json.dumps(result, indent=2) + "\n")
    fig = Path(a.figure) if a.figure else out.with_suffix(".png")
    fig.parent.mkdir(parents=True, exist_ok=True)
    save_figure(lambda: plot_dilatancy(pts, best if "phi_m" in best else joint), fig)
    print(f"analysis.dilatancy: K = {best['K']:.3g} +- {best['K_std']:.2g} ({result['phi_eq_from']}); "
          f"joint K = {joint['K']:.3g}, phi_m = {joint['phi_m']:.3f} -> {out}")
    return 0


if __name__ == "__main__":
    from analysis.__main__ import use_batch_backend
    use_batch_backend()
    raise SystemExit(main())
