"""The dilatancy transient of an immersed incline started from rest, and the constant K.

A loose or dense bed tilted at once (Pailha, Boustingorry & Pouliquen 2008) first compacts or
dilates towards its steady volume fraction phi_eq(J).  Pailha & Pouliquen (2009) write the rate
as ``D phi / D t = -phi gamma_dot tan psi`` with ``tan psi = K (phi - phi_eq(J))``, and add
``tan psi`` to the friction, ``mu = mu_eq(J) + tan psi``.  This module measures the rate law from
the dumps of an incline whose sampling window starts at the tilt (``run.end_time`` small,
``run.sample_time`` the transient; see docs/immersed-closures.md, "Dilatancy"); each point also
carries its friction, for the second law:

* every frame is coarse-grained as in :func:`analysis.incline.incline_profiles` (the same kernel,
  grid, periodic images and per-grain virial);
* the frames are grouped into consecutive time blocks, and the bulk (``margin_d`` from base and
  surface) into *material* bands, each holding the same solid (about ``band_d`` deep): its edges
  sit at fixed values of the cumulative solid height ``m(z) = integral of phi dz`` from the base.
  Each (block, band) is one point with the band's phi (its solid over its thickness), shear
  rate, the grains' pressure P = sigma_zz (contacts, and the kinetic part, negligible here),
  friction mu = tau / P and J = eta_f gamma_dot / P;
* ``tan psi = -(D phi / D t) / (phi gamma_dot)``, positive when the bed dilates
  (:mod:`analysis.viscous`'s sign), with the band's rate a centred difference between the
  neighbouring blocks.  A material band needs no advective term: at a fixed height phi would
  also change as the normal velocity carries a phi(z) that varies with depth.

The points have the columns of :func:`analysis.viscous.closure_points` (``block``, ``J``, ``mu``,
``phi``, ``tan_psi``), so :func:`analysis.viscous.bootstrap_immersed` fits them; :func:`fit_k`
fits K alone, with phi_eq(J) from a steady calibration's phi_m or with phi_m fitted too, and
bootstraps over moving segments of each run's time blocks (a rate shares its neighbours' phi).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from .closures import phi_of_J
from .incline import _ADDITIVE, _run_params, _surface, bulk_mask, coarse_grained_frames, derive_profile
from .io import dump_files, iter_frames, read_scene
from .viscous import DilatancyModel, tan_psi_from_rate, viscous_number

__all__ = ["transient_points", "fit_k", "plot_dilatancy"]


def transient_points(run: str | Path, frames_per_block: int = 5, band_d: float = 4.0,
                     margin_d: float = 4.0, width_d: float = 1.0, dz_d: float = 0.25,
                     gamma_min: float = 0.0, label: str | None = None) -> pd.DataFrame:
    """Closure points of the transient in ``run/post`` (see the module docstring).

    Returns one row per (time block, material band) with ``t`` [s after the tilt, to one dump
    interval], ``block`` (``<label>:<k>``, label default the run folder's name), ``band``,
    ``zeta_d`` (band centre above the base, in d), ``phi``, ``gamma_dot``, ``P`` (the grains'
    sigma_zz: contacts, plus the kinetic part, negligible in these slow layers), ``mu``, ``J``,
    ``tan_psi`` (NaN at the first and last block, or where ``|gamma_dot| <= gamma_min``) and
    ``phi_layer`` (the layer's mean phi, its solid over its depth).  Raises ValueError on bad
    arguments, fewer than 3 blocks or a bulk too thin for one band.
    """
    if not (isinstance(frames_per_block, int) and frames_per_block >= 1):
        raise ValueError(f"frames_per_block must be an integer >= 1 (got {frames_per_block!r})")
    if not band_d > 0:
        raise ValueError(f"band_d must be > 0 grain diameters (got {band_d!r})")
    run = Path(run)
    label = label or run.name
    prm = _run_params(run)
    setup = json.loads((run / "setup.json").read_text())
    eta = float(read_scene(run / "scene.yaml")["fluid"]["viscosity"])
    d, rho_s = prm["d"], prm["rho_s"]
    gfiles = dump_files(run / "post", "grains_")
    nb = len(gfiles) // frames_per_block
    if nb < 3:
        raise ValueError(f"{run}: {len(gfiles)} frames give {nb} blocks of {frames_per_block}; "
                         "need at least 3 for a centred rate")
    gfiles = gfiles[:nb * frames_per_block]
    steps = [int(f.stem.split("_")[-1]) for f in gfiles]
    # the window's dumps start at sample_start (in.incline_sample), on the DEM step grid
    times = [float(setup.get("sample_start", 0.0)) + (st - steps[0]) * prm["dt"] for st in steps]
    z_top = max(float(next(iter_frames(f)).data["z"].max()) for f in (gfiles[0], gfiles[-1])) \
        + 4 * width_d * d
    gz, frames, zb = coarse_grained_frames(gfiles, prm, z_top, width_d, dz_d)

    # the bands are material: each holds the same solid, between fixed values of the cumulative
    # solid height m(z) = integral of phi from the base, so a band's phi is its solid over its
    # thickness and its rate is the Lagrangian D phi / D t (no advection by the normal velocity
    # where phi varies with z); the m edges lie inside every block's bulk
    profs, times_b, layers, cums, lims = [], [], [], [], []
    for b in range(nb):
        sl = frames[b * frames_per_block:(b + 1) * frames_per_block]
        acc = {k: np.mean([f[k] for f in sl], axis=0) for k in _ADDITIVE}
        prof = derive_profile(gz, acc, d, rho_s, zb)
        ph = np.nan_to_num(prof["phi"].to_numpy())
        surface = _surface(gz, ph, zb, d)
        if not np.isfinite(surface) or surface <= zb + d:
            raise ValueError(f"{run}: block {b} has no layer above the base (surface {surface})")
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (ph[1:] + ph[:-1]) * np.diff(gz))])
        _, lo, hi = bulk_mask(gz, zb, surface, d, margin_d)
        profs.append(prof)
        cums.append(cum)
        lims.append((float(np.interp(lo, gz, cum)), float(np.interp(hi, gz, cum))))
        times_b.append(float(np.mean(times[b * frames_per_block:(b + 1) * frames_per_block])))
        layers.append((float(np.interp(surface, gz, cum)) - float(np.interp(zb, gz, cum))) / (surface - zb))
    m_lo, m_hi = max(lo for lo, _ in lims), min(hi for _, hi in lims)
    if m_hi - m_lo < 0.5 * d:
        raise ValueError(f"{run}: the bulk common to every block holds {(m_hi - m_lo) / d:.2g} d of solid")
    n_bands = max(int((m_hi - m_lo) // (0.55 * band_d * d)), 1)
    m_edges = m_lo + np.arange(n_bands + 1) * (m_hi - m_lo) / n_bands
    rows = []
    for b, (prof, t, phi_layer, cum) in enumerate(zip(profs, times_b, layers, cums)):
        inc = np.concatenate([[True], np.diff(cum) > 0])      # m(z) strictly increasing
        edges = np.interp(m_edges, cum[inc], gz[inc])
        for k in range(n_bands):
            band = prof[(gz >= edges[k]) & (gz <= edges[k + 1])]
            P = float(band["P"].mean())
            gdot = float(band["gamma_dot"].mean())
            rows.append({"t": t, "block": f"{label}:{b}", "band": k,
                         "zeta_d": float(0.5 * (edges[k] + edges[k + 1]) - zb) / d,
                         "phi": float((m_edges[k + 1] - m_edges[k]) / (edges[k + 1] - edges[k])),
                         "gamma_dot": gdot, "P": P,
                         "mu": float(band["tau"].mean()) / P if P > 0 else float("nan"),
                         "J": float(viscous_number(abs(gdot), P, eta)),
                         "phi_layer": phi_layer, "b": b})
    df = pd.DataFrame(rows)
    df["tan_psi"] = np.nan
    for _, g in df.groupby("band"):
        g = g.sort_values("b")
        t, ph, gd = g["t"].to_numpy(), g["phi"].to_numpy(), np.abs(g["gamma_dot"].to_numpy())
        rate = np.full(t.size, np.nan)
        rate[1:-1] = (ph[2:] - ph[:-2]) / (t[2:] - t[:-2])
        df.loc[g.index, "tan_psi"] = tan_psi_from_rate(-rate / ph, gd, gamma_min)   # div u = -Dphi/Dt / phi
    return df.drop(columns="b").reset_index(drop=True)


def _moving_block_resamples(run: np.ndarray, k: np.ndarray, rng, length: int) -> np.ndarray:
    """Index array of one moving-block resample: each run's time blocks ``k`` are cut into
    overlapping segments of ``length`` consecutive blocks (a point's rate uses its neighbours'
    phi, so neighbouring blocks are correlated), drawn with replacement until each run's count of
    blocks is met."""
    out = []
    for r in np.unique(run):
        ks = np.unique(k[run == r])
        L = min(length, ks.size)
        for s0 in rng.choice(ks[: ks.size - L + 1], size=int(np.ceil(ks.size / L)), replace=True):
            out.append(np.where((run == r) & (k >= s0) & (k < s0 + L))[0])
    return np.concatenate(out)


def fit_k(points: pd.DataFrame, phi_m: float | None = None, n_boot: int = 1000, seed: int = 0,
          confidence: float = 0.68, segment: int = 3) -> dict:
    """K of ``tan psi = K (phi - phi_m / (1 + J^(1/2)))`` (:class:`analysis.viscous.DilatancyModel`):
    phi_m held when given (a steady fit's), else fitted with K; with a moving-block bootstrap over
    each run's time blocks (segments of ``segment`` blocks) and K of each run alone.

    Returns ``K``, ``K_std`` (bootstrap), ``K_low``/``K_high`` (percentile interval at
    ``confidence``), ``phi_m`` (held or fitted) and ``phi_m_std`` (bootstrap, 0 when held),
    ``K_per_run`` (run label -> K with phi_m held at the pooled value), ``n_points``, ``n_blocks``,
    ``n_failed`` (resamples whose fit failed), ``r2``.
    """
    p = points.dropna(subset=["J", "phi", "tan_psi"])
    p = p[p["J"] > 0].reset_index(drop=True)
    if len(p) < 3:
        raise ValueError(f"{len(p)} usable transient points; need at least 3")
    J, phi, t = (p[c].to_numpy() for c in ("J", "phi", "tan_psi"))

    def one(idx):
        m = DilatancyModel(phi_m)
        if not m.estimate(J[idx], phi[idx], t[idx]):
            return (np.nan, np.nan)
        return (m.params[0], phi_m if phi_m is not None else m.params[1])

    K, pm = one(np.arange(len(p)))
    if not np.isfinite(K):
        raise ValueError(f"the dilatancy fit failed on {len(p)} points")
    res = t - K * (phi - phi_of_J(J, pm))
    var = float(np.var(t)) * t.size
    r2 = 1.0 - float(np.dot(res, res)) / var if var > 0 else float("nan")
    rng = np.random.default_rng(seed)
    parts = p["block"].str.rsplit(":", n=1)
    run_of, k_of = parts.str[0].to_numpy(), parts.str[1].astype(int).to_numpy()
    boot = np.array([one(_moving_block_resamples(run_of, k_of, rng, segment)) for _ in range(n_boot)])
    ok = np.isfinite(boot[:, 0])
    lo, hi = np.percentile(boot[ok, 0], [50 * (1 - confidence), 50 * (1 + confidence)])
    per_run = {}
    for r in sorted(np.unique(run_of)):
        m = DilatancyModel(pm)
        sel = run_of == r
        per_run[r] = float(m.params[0]) if sel.sum() >= 2 and m.estimate(J[sel], phi[sel], t[sel]) \
            else float("nan")
    return {"K": float(K), "K_std": float(np.std(boot[ok, 0], ddof=1)), "K_low": float(lo),
            "K_high": float(hi), "phi_m": float(pm),
            "phi_m_std": 0.0 if phi_m is not None else float(np.std(boot[ok, 1], ddof=1)),
            "phi_m_held": phi_m is not None, "K_per_run": per_run, "n_points": int(len(p)),
            "n_blocks": int(p["block"].nunique()), "n_boot": int(n_boot),
            "n_failed": int((~ok).sum()), "r2": r2}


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
    transient points of each run, and K with phi_m held at the closure file's (its steady phi(J))
    when given, else K and phi_m fitted together; writes FILE.json, the points as FILE.csv and a
    figure.  Exit 0, or 2 with one line on an error."""
    import argparse
    import sys
    from ._figures import save_figure
    from .closures import read_closure
    from slumpcore.files import atomic_write_text

    ap = argparse.ArgumentParser(prog="python -m analysis.dilatancy", description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="immersed incline run folders whose window starts at the tilt")
    ap.add_argument("--out", required=True, help="result JSON (the points go to the same name .csv)")
    ap.add_argument("--closure", help="immersed closure file whose phi_m fixes phi_eq(J)")
    ap.add_argument("--frames-per-block", type=int, default=5)
    ap.add_argument("--band", type=float, default=4.0, help="material band depth [d] (default 4)")
    ap.add_argument("--n-boot", type=int, default=1000)
    ap.add_argument("--figure", help="the figure's path (default: the result's name, .png)")
    a = ap.parse_args(argv)
    try:
        names = [Path(r).name for r in a.runs]
        labels = names if len(set(names)) == len(names) else [f"{k}-{n}" for k, n in enumerate(names)]
        pts = pd.concat([transient_points(r, frames_per_block=a.frames_per_block, band_d=a.band, label=lab)
                         for r, lab in zip(a.runs, labels)], ignore_index=True)
        phi_m = None
        if a.closure:
            if not Path(a.closure).is_file():
                raise FileNotFoundError(f"{a.closure}: no such closure file (leave out --closure to fit "
                                        "phi_m with K)")
            phi_m = float(read_closure(a.closure, require=("phi_m",), kind="immersed")["phi_m"])
        fit = fit_k(pts, phi_m, n_boot=a.n_boot)
    except (ValueError, FileNotFoundError, KeyError, OSError) as exc:
        print(f"python -m analysis.dilatancy: error: {exc}", file=sys.stderr)
        return 2
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    pts.to_csv(out.with_suffix(".csv"), index=False)
    result = {"definition": "tan psi = K (phi - phi_m / (1 + J^(1/2))), D phi/D t = -phi gamma_dot tan psi "
                            "(Pailha & Pouliquen 2009); J and mu from the grains' stress",
              **fit, "relative_uncertainty": fit["K_std"] / abs(fit["K"]) if fit["K"] else float("inf"),
              "phi_eq_from": f"closure {a.closure}" if phi_m is not None else "phi_m fitted with K",
              "runs": list(a.runs), "J_range": [float(pts["J"].min()), float(pts["J"].max())],
              "phi_range": [float(pts["phi"].min()), float(pts["phi"].max())]}
    atomic_write_text(out, json.dumps(result, indent=2) + "\n")
    fig = Path(a.figure) if a.figure else out.with_suffix(".png")
    fig.parent.mkdir(parents=True, exist_ok=True)
    save_figure(lambda: plot_dilatancy(pts, fit), fig)
    print(f"analysis.dilatancy: K = {fit['K']:.3g} +- {fit['K_std']:.2g} (bootstrap), phi_m {fit['phi_m']:.3f} "
          f"({result['phi_eq_from']}); per run {fit['K_per_run']} -> {out}")
    return 0


if __name__ == "__main__":
    from analysis.__main__ import use_batch_backend
    use_batch_backend()
    raise SystemExit(main())
