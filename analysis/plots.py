"""Plots of a collapse run.  matplotlib is imported lazily, with the Agg backend (no display)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .collapse import CollapseHistory

__all__ = ["plot_collapse"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_collapse(hist: CollapseHistory, L0: float, H0: float, out: str | Path, title: str = "") -> list[Path]:
    """Write deposit-profile snapshots, front/wall-height and kinetic-energy plots into ``out``.

    Returns
    -------
    list of Path
        The PNG files written.
    """
    plt = _plt()
    out = Path(out)
    s = hist.series
    files = []

    fig, ax = plt.subplots(figsize=(7, 3.2))
    times = sorted(hist.profiles)
    pick = np.unique(np.round(np.linspace(0, len(times) - 1, 7)).astype(int))
    cmap = plt.get_cmap("viridis")
    for j, i in enumerate(pick):
        xc, h = hist.profiles[times[i]]
        ax.step(xc / L0, h / L0, where="mid", color=cmap(j / max(len(pick) - 1, 1)),
                label=f"t = {times[i]:.2f} s")
    ax.plot([0, 1, 1], [H0 / L0, H0 / L0, 0], "k--", lw=0.8, label="initial column")
    ax.set_xlabel("x / L0"); ax.set_ylabel("h / L0"); ax.set_title(title + " deposit profile")
    ax.legend(fontsize=7, ncol=2); ax.set_xlim(left=0); ax.set_ylim(bottom=0)
    fig.tight_layout(); files.append(out / "profiles.png"); fig.savefig(files[-1], dpi=120); plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(s["t"], s["front"] / L0, label="front L(t) / L0")
    ax.plot(s["t"], s["wall_height"] / L0, label="height at back wall H(t) / L0")
    ax.set_xlabel("t [s] (gate removed at 0)"); ax.set_ylabel("/ L0"); ax.legend(); ax.grid(alpha=0.3)
    ax.set_title(title + " front and height")
    fig.tight_layout(); files.append(out / "front_height.png"); fig.savefig(files[-1], dpi=120); plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 3.5))
    ke = s["ke"].to_numpy()
    ax.semilogy(s["t"], np.maximum(ke, 1e-30))
    ax.set_xlabel("t [s]"); ax.set_ylabel("kinetic energy [J]"); ax.grid(alpha=0.3, which="both")
    ax.set_title(title + " kinetic energy")
    fig.tight_layout(); files.append(out / "kinetic_energy.png"); fig.savefig(files[-1], dpi=120); plt.close(fig)
    return files
