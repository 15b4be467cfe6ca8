"""Maps of a submerged collapse in time: grain volume fraction and excess pore pressure.

Both come from the coupled solver's own fields (``RUN/cfd/<time>/voidfraction`` and ``p``), the fields the
grains and the fluid exchanged: phi = 1 - eps on the fluid mesh (the Gaussian void fraction of
``fidelity.smoothing_length``), and the excess pore pressure rho_f p, where the solver's p is
the kinematic pressure less its hydrostatic part (zero at the open top).  The mesh is the
engine's uniform block (``setup.json``: ``cells``; the scene's domain), cells numbered x fastest,
then y, then z (blockMesh), and averaged over y.

Command line: ``python -m analysis.submerged_maps RUN [RUN ...] --out maps.png [--times T ...]``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from slumpcore import G

from ._figures import axes_grid, save_figure
from .foam import read_field, time_dirs
from .io import read_scene

__all__ = ["run_fields", "plot_maps", "save_maps_figure", "maps_pair"]


def run_fields(run: str | Path, times: Sequence[float] | None = None, n_times: int = 4) -> dict:
    """Volume fraction and excess pore pressure of a cfddem run folder at a few times.

    Parameters
    ----------
    run : path
        A run folder of the cfddem engine (``setup.json``, ``scene.yaml``, ``cfd/``).
    times : sequence of float, optional
        Times after the gate opened [s]; the nearest written fluid time is taken.  Default:
        ``n_times`` written times spread over the run (the gate's first).
    n_times : int

    Returns
    -------
    dict
        ``x``, ``z`` (cell centres [m]), ``t`` (times after the gate [s]), ``phi`` and
        ``p_excess`` (arrays of shape (n_t, nz, nx); Pa), ``L0``, ``H0``, ``weight_Pa`` (the
        buoyant weight (rho_s - rho_f) g phi0 H0 of the column), ``label``.
    """
    run = Path(run)
    setup = json.loads((run / "setup.json").read_text())
    scene = read_scene(run / "scene.yaml")
    nx, ny, nz = setup["cells"]
    Lx, Lz = scene["domain"]["length"], scene["domain"]["height"]
    hold = setup["hold_time"]
    written = [(t - hold, p) for t, p in time_dirs(run / "cfd") if (p / "voidfraction").is_file() and t >= hold - 1e-9]
    if not written:
        raise ValueError(f"{run}: no fluid fields written after the gate opened")
    if times is None:
        idx = np.unique(np.round(np.linspace(0, len(written) - 1, n_times)).astype(int))
        chosen = [written[i] for i in idx]
    else:
        chosen = [min(written, key=lambda tp: abs(tp[0] - t)) for t in times]
        chosen = [c for k, c in enumerate(chosen) if c[1] not in [q for _, q in chosen[:k]]]
    rho_f = scene["fluid"]["density"]
    phis, ps = [], []
    for _, folder in chosen:
        eps = np.broadcast_to(read_field(folder / "voidfraction"), (nx * ny * nz,))
        p = np.broadcast_to(read_field(folder / "p"), (nx * ny * nz,))
        phis.append((1.0 - eps).reshape(nz, ny, nx).mean(axis=1))
        ps.append((rho_f * p).reshape(nz, ny, nx).mean(axis=1))
    summary = json.loads((run / "summary.json").read_text()) if (run / "summary.json").is_file() else {}
    phi0 = float(summary.get("initial_volume_fraction") or 0.58)
    H0 = scene["column"]["height"]
    weight = (scene["grains"]["density"] - rho_f) * G * phi0 * H0
    return {"x": (np.arange(nx) + 0.5) * Lx / nx, "z": (np.arange(nz) + 0.5) * Lz / nz,
            "t": np.array([t for t, _ in chosen]), "phi": np.array(phis), "p_excess": np.array(ps),
            "L0": scene["column"]["length"], "H0": H0, "weight_Pa": weight,
            "label": f"{scene.get('name', run.name)} (phi0 {phi0:.3f})"}


def plot_maps(fields: Sequence[dict], axes=None, x_max: float | None = None):
    """One row of phi maps and one of excess pore pressure / buoyant weight per run, one column
    per time.

    Parameters
    ----------
    fields : sequence of dict
        :func:`run_fields` of each run.
    axes : numpy.ndarray of Axes, shape (2 * len(fields), n_t), optional
        n_t the most times of a run; default: a new figure sharing x and y.
    x_max : float, optional
        Right end of the maps [m] (default: each run's domain).

    Returns
    -------
    matplotlib.figure.Figure
    """
    nt = max(len(f["t"]) for f in fields)
    fig, axes = axes_grid(axes, 2 * len(fields), nt, (3.2 * nt, 1.9 * 2 * len(fields)), "plot_maps",
                          sharex=True, sharey=True)
    for r, f in enumerate(fields):
        xm = x_max or f["x"][-1]
        zm = min(f["z"][-1], 1.6 * f["H0"])
        for c in range(nt):
            for k, (key, cmap, lo, hi, name) in enumerate(
                    (("phi", "viridis", 0.0, 0.65, "phi"),
                     ("p_excess", "RdBu_r", -0.3, 0.3, "p_e / weight"))):
                ax = axes[2 * r + k, c]
                if c >= len(f["t"]):
                    ax.axis("off")
                    continue
                v = f[key][c] / (f["weight_Pa"] if key == "p_excess" else 1.0)
                im = ax.pcolormesh(f["x"], f["z"], v, cmap=cmap, vmin=lo, vmax=hi, shading="nearest")
                ax.set_xlim(0, xm)
                ax.set_ylim(0, zm)
                ax.set_title(f"{f['label']}\nt = {f['t'][c]:.2f} s" if k == 0 else f"t = {f['t'][c]:.2f} s",
                             fontsize=7)
                if c == nt - 1:
                    fig.colorbar(im, ax=ax, label=name, shrink=0.85)
    for ax in axes[-1]:
        ax.set_xlabel("x [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("z [m]")
    return fig


def save_maps_figure(fields: Sequence[dict], path: str | Path, x_max: float | None = None) -> Path:
    """:func:`plot_maps` saved to ``path`` (PNG) and closed; returns ``path``."""
    return save_figure(lambda: plot_maps(fields, x_max=x_max), path, dpi=120)


def maps_pair(loose: str | Path, dense: str | Path, out: str | Path, times: Sequence[float] | None = None):
    """The loose and the dense run's maps on one figure saved to ``out`` (``make submerged-pair``);
    returns their :func:`run_fields`."""
    f = [run_fields(loose, times), run_fields(dense, times)]
    save_maps_figure(f, out, x_max=max(g["x"][-1] for g in f) * 0.75)
    return f


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis.submerged_maps",
                                 description="phi and excess pore-pressure maps of cfddem runs")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", default="maps.png")
    ap.add_argument("--times", type=float, nargs="+", help="times after the gate [s]")
    a = ap.parse_args(argv)
    try:
        fields = [run_fields(r, a.times) for r in a.runs]
    except (ValueError, FileNotFoundError) as exc:
        print(f"python -m analysis.submerged_maps: error: {exc}", file=sys.stderr)
        return 2
    save_maps_figure(fields, a.out)
    return 0


if __name__ == "__main__":
    from analysis.__main__ import use_batch_backend  # the command line picks the backend
    use_batch_backend()
    raise SystemExit(main())
