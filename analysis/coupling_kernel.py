"""The CFD-DEM coupling's kernel seen from the grains: the liquid of a dense viscous bed as the
kernel's smoother of the grain velocities, and the viscosity that smoothing adds.

In a dense bed under a viscous liquid the drag relaxes the liquid towards the grains at a rate
``Kf ~ n beta / rho_f`` (thousands per second) far above its viscous rate ``nu / dx^2`` or the rate
at which the flow changes.  Each cell's velocity is then the drag-weighted kernel mean of the grain
velocities, ``U_c = sum_g w_gc beta_g v_g / sum_g w_gc beta_g``, and a grain is dragged towards
that field interpolated back with the same weights: a double kernel average of its neighbours.
For a profile v(z) the average lags a grain by ``sigma^2 v''`` in the bulk, so the drag is the
divergence of a liquid stress ``eta_k gamma_dot`` with the *kernel viscosity*

    eta_k = n beta sigma^2,      eta_k / eta = 18 phi F (sigma / d)^2,   F = beta / (3 pi eta d),

and a steady layer splits its load as ``mu_c(J) P + eta_k gamma_dot = tan(theta) W_n``: the liquid's
share of the shear is ``A J / (mu_c + A J)`` with ``A = eta_k / eta``
(docs/immersed-closures.md, finding 10).

:func:`rebuilt_fluid_velocity` checks the first statement on a run's dumps: it rebuilds the
liquid velocity at every grain from the grains alone, with the solver's kernel (rewritten here
from its definition in ``voidFractionModels/gaussian``: a Gaussian of standard deviation sigma
per axis, shifted to vanish at its cut-off, wrapped across periodic sides, dropped beyond walls,
normalised per grain), and compares it with the velocity the coupling dumped.

Command line: ``python -m analysis kernel RUN [RUN ...]``.
"""
from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd

from .io import dump_files, iter_frames, read_scene

__all__ = ["kernel_weights", "rebuilt_fluid_velocity", "kernel_viscosity", "kernel_share",
           "kernel_terms", "main"]


def kernel_weights(x: np.ndarray, lo, hi, cells, sigma: float, cutoff: float = 3.0,
                   periodic=(True, True, False)) -> list[tuple[np.ndarray, np.ndarray]]:
    """The coupling's kernel weights of each grain centre ``x`` (n, 3) on a uniform grid.

    Returns, per grain, the flat cell indices ``i + nx (j + ny k)`` and the weights, summing to 1.
    """
    lo, hi, n = np.asarray(lo, float), np.asarray(hi, float), np.asarray(cells, int)
    dx = (hi - lo) / n
    rc = cutoff * sigma
    w_cut = math.exp(-rc * rc / (2 * sigma * sigma))
    reach = [int(math.ceil(rc / dx[a])) + 1 for a in range(3)]
    out = []
    for xp in np.asarray(x, float):
        axes = []
        for a in range(3):
            c0 = int(math.floor((xp[a] - lo[a]) / dx[a]))
            m = reach[a]
            if not periodic[a]:
                m, c0 = min(m, n[a]), min(max(c0, 0), n[a] - 1)
            k = np.arange(c0 - m, c0 + m + 1)
            dist = lo[a] + (k + 0.5) * dx[a] - xp[a]
            keep = np.abs(dist) <= rc
            if periodic[a]:
                kw = np.mod(k, n[a])
            else:
                keep &= (k >= 0) & (k < n[a])
                kw = k
            w = np.maximum(np.exp(-dist[keep] ** 2 / (2 * sigma * sigma)) - w_cut, 0.0)
            axes.append((kw[keep], w))
        (ix, wx), (iy, wy), (iz, wz) = axes
        w = (wz[:, None, None] * wy[None, :, None] * wx[None, None, :]).ravel()
        idx = (ix[None, None, :] + n[0] * (iy[None, :, None] + n[1] * iz[:, None, None])).ravel()
        s = w.sum()
        if s <= 0:      # no cell centre within the cut-off: the solver puts the grain in its cell
            c = np.clip(np.floor((xp - lo) / dx).astype(int), 0, n - 1)
            idx, w, s = np.array([c[0] + n[0] * (c[1] + n[1] * c[2])]), np.ones(1), 1.0
        out.append((idx, w / s))
    return out


def _case_kernel(run: Path) -> dict:
    setup = json.loads((run / "setup.json").read_text())
    scene = read_scene(run / "scene.yaml")
    props = (run / "cfd" / "constant" / "couplingProperties").read_text()
    cut = re.search(r"cutOff\s+([-+\d.eE]+)\s*;", props)
    inc = scene["incline"]
    return {"lo": (0.0, 0.0, 0.0), "hi": (float(inc["length"]), float(inc["width"]), float(setup["lid"])),
            "cells": setup["cells"], "sigma": float(setup["smoothing_length"]),
            "cutoff": float(cut.group(1)) if cut else 3.0, "d": float(setup["d_mean"]),
            "eta": float(scene["fluid"]["viscosity"]), "area": float(inc["length"]) * float(inc["width"])}


def _kernel_mean(w, beta, values, ncell) -> np.ndarray:
    """The drag-weighted kernel mean of per-grain ``values`` in each cell, interpolated back to the
    grains with the same weights (the coupling's smoothing S)."""
    K, KU = np.zeros(ncell), np.zeros(ncell)
    for (idx, wi), b, v in zip(w, beta, values):
        np.add.at(K, idx, wi * b)
        np.add.at(KU, idx, wi * b * v)
    U = np.divide(KU, K, out=np.zeros(ncell), where=K > 0)
    return np.array([float(np.dot(wi, U[idx])) for idx, wi in w])


def rebuilt_fluid_velocity(run: str | Path, max_frames: int = 10, slip: str = "grain",
                           passes: int = 1) -> pd.DataFrame:
    """The velocity along the slope each grain is dragged towards, rebuilt from the grains alone,
    beside the dumped one (an immersed incline run folder with the coupling columns in ``post/``).

    Columns: ``frame, type, z, vx, beta, uf`` (dumped) and ``uf_kernel``: on the grain's own slip
    the liquid slaved to the grains, ``S v`` (S: the drag-weighted kernel mean, interpolated back);
    on the debiased slip ``S v - D`` with ``D = sum_j S e_j`` over ``passes`` passes, ``e_1 = S v - v``
    and ``e_(j+1) = e_j - S e_j`` (``cfdDemCoupling::computeSlipBias``).
    """
    if slip not in ("grain", "debiased"):
        raise ValueError(f"slip must be grain or debiased, not {slip!r}")
    run = Path(run)
    k = _case_kernel(run)
    ncell = int(np.prod(k["cells"]))
    rows = []
    for i, f in enumerate(dump_files(run / "post", "grains_")[-max_frames:]):
        g = next(iter_frames(f)).data
        if "f_Ksl" not in g.columns:
            raise ValueError(f"{f}: no coupling columns (f_Ksl, f_uf[1]) in the dump")
        w = kernel_weights(g[["x", "y", "z"]].to_numpy(), k["lo"], k["hi"], k["cells"], k["sigma"],
                           k["cutoff"])
        beta, vx = g["f_Ksl"].to_numpy(), g["vx"].to_numpy()
        u = _kernel_mean(w, beta, vx, ncell)
        if slip == "debiased":
            e, D = u - vx, np.zeros_like(u)
            for _ in range(passes):
                s = _kernel_mean(w, beta, e, ncell)
                D, e = D + s, e - s
            u = u - D
        rows.append(pd.DataFrame({"frame": i, "type": g["type"].to_numpy(), "z": g["z"].to_numpy(),
                                  "vx": vx, "beta": beta, "uf": g["f_uf[1]"].to_numpy(), "uf_kernel": u}))
    return pd.concat(rows, ignore_index=True)


def kernel_viscosity(phi: float, beta: float, sigma: float, d: float) -> float:
    """``eta_k = n beta sigma^2`` [Pa s]: the viscosity the coupling's double kernel average adds to a
    sheared bed of volume fraction ``phi``, drag coefficient ``beta`` per grain [N s/m], grain
    diameter ``d`` and kernel standard deviation ``sigma`` [m]."""
    return 6.0 * phi / (math.pi * d ** 3) * beta * sigma ** 2


def kernel_share(A: float, J: float, mu_c: float) -> float:
    """The liquid's share of the shear, ``A J / (mu_c + A J)``, that a kernel viscosity ``A eta``
    carries in a layer whose contacts carry ``mu_c P`` at viscous number ``J``."""
    return A * J / (mu_c + A * J)


def kernel_terms(run: str | Path, phi: float, J: float, mu_c: float) -> dict:
    """The kernel viscosity of an immersed incline run and the share of the shear it predicts, for
    its summary: ``kernel_viscosity_ratio`` (A = eta_k / eta, with the flowing grains' mean Ksl of
    the last dumped frame) and ``kernel_share`` (A J / (mu_c + A J))."""
    run = Path(run)
    k = _case_kernel(run)
    g = next(iter_frames(dump_files(run / "post", "grains_")[-1])).data
    beta = float(g.loc[g["type"] == 1, "f_Ksl"].mean())
    A = kernel_viscosity(phi, beta, k["sigma"], k["d"]) / k["eta"]
    return {"kernel_viscosity_ratio": A, "kernel_share": kernel_share(A, J, mu_c)}


def check_run(run: str | Path, max_frames: int = 10) -> dict:
    """The rebuilt liquid against the dumped one, and the kernel's share against the measured one."""
    run = Path(run)
    k = _case_kernel(run)
    df = rebuilt_fluid_velocity(run, max_frames)
    fl = df[df["type"] == 1]
    slip = fl["uf"] - fl["vx"]
    s = json.loads((run / "summary.json").read_text())
    beta = float(fl["beta"].mean())
    A = kernel_viscosity(s["phi_bulk"], beta, k["sigma"], k["d"]) / k["eta"]   # over the frames
    # the liquid's share above each height, from the dumped and the rebuilt velocity
    nf = df["frame"].nunique()
    zq = np.quantile(fl["z"], [0.25, 0.5, 0.75])
    tau = {}
    for col in ("uf", "uf_kernel"):
        tau[col] = [float(-(fl.loc[fl["z"] > z, "beta"] * (fl.loc[fl["z"] > z, col]
                                                          - fl.loc[fl["z"] > z, "vx"])).sum()
                          / k["area"] / nf) for z in zq]
    return {"run": str(run), "sigma_d": k["sigma"] / k["d"],
            "correlation": float(np.corrcoef(fl["uf"], fl["uf_kernel"])[0, 1]),
            "rms_slip": float(np.sqrt((slip ** 2).mean())),
            "rms_rebuilt_error": float(np.sqrt(((fl["uf"] - fl["uf_kernel"]) ** 2).mean())),
            "tau_drag_quartiles_Pa": tau["uf"], "tau_drag_rebuilt_quartiles_Pa": tau["uf_kernel"],
            "F": beta / (3 * math.pi * k["eta"] * k["d"]), "A": A,
            "J_bulk": s["J_bulk"], "mu_contact": s["mu_bulk"],
            "share_kernel": kernel_share(A, s["J_bulk"], s["mu_bulk"]),
            "share_measured": s["fluid_shear_share"]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis kernel", description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="immersed incline run folders")
    ap.add_argument("--frames", type=int, default=10, help="last frames of post/ to use (10)")
    a = ap.parse_args(argv)
    rows = [check_run(r, a.frames) for r in a.runs]
    for r in rows:
        print(f"{r['run']}: sigma {r['sigma_d']:.2f} d; rebuilt uf: correlation {r['correlation']:.4f}, "
              f"rms error {r['rms_rebuilt_error'] / r['rms_slip']:.1%} of the rms slip; "
              f"liquid share above the quartiles {np.round(r['tau_drag_quartiles_Pa'], 3).tolist()} Pa, "
              f"rebuilt {np.round(r['tau_drag_rebuilt_quartiles_Pa'], 3).tolist()} Pa")
        print(f"  F {r['F']:.2f}, A = eta_k/eta {r['A']:.0f}, J {r['J_bulk']:.2g}, mu_c {r['mu_contact']:.3f}: "
              f"share A J/(mu_c + A J) {r['share_kernel']:.3f}, measured {r['share_measured']:.3f}")
    return 0
