"""Plots of a collapse run: deposit profiles, front and wall height, kinetic energy.

Each ``plot_*`` draws on the Axes it is given (a new figure when ``ax`` is None) and returns it;
:func:`save_collapse_figures` builds the three figures of a run folder from them, saves and
closes them.  The backend is the caller's choice (``python -m analysis`` and the slumplab command
line select Agg); nothing here selects one.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ._figures import new_axes, save_figure
from .collapse import CollapseHistory

__all__ = ["plot_profiles", "plot_front_height", "plot_kinetic_energy", "save_collapse_figures"]


def plot_profiles(hist: CollapseHistory, L0: float, H0: float, ax=None, title: str = "",
                  n_snapshots: int = 7):
    """Deposit-profile snapshots h(x) / L0 against x / L0, with the initial column dashed.

    Parameters
    ----------
    hist : CollapseHistory
        The run's profiles (t -> (bin centres [m], heights [m])).
    L0, H0 : float
        Initial column length and height [m].
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new 7 x 3.2 in figure).
    title : str
        Prefix of the title.
    n_snapshots : int
        Profiles drawn, spread evenly over the frames.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt
    ax = new_axes(ax, (7, 3.2))
    times = sorted(hist.profiles)
    pick = np.unique(np.round(np.linspace(0, len(times) - 1, n_snapshots)).astype(int))
    cmap = plt.get_cmap("viridis")
    for j, i in enumerate(pick):
        xc, h = hist.profiles[times[i]]
        ax.step(xc / L0, h / L0, where="mid", color=cmap(j / max(len(pick) - 1, 1)),
                label=f"t = {times[i]:.2f} s")
    ax.plot([0, 1, 1], [H0 / L0, H0 / L0, 0], "k--", lw=0.8, label="initial column")
    ax.set_xlabel("x / L0"); ax.set_ylabel("h / L0"); ax.set_title(title + " deposit profile")
    ax.legend(fontsize=7, ncol=2); ax.set_xlim(left=0); ax.set_ylim(bottom=0)
    return ax


def plot_front_height(hist: CollapseHistory, L0: float, ax=None, title: str = ""):
    """Front L(t) / L0 and height at the back wall H(t) / L0 against t [s]; returns the Axes."""
    ax = new_axes(ax, (5, 3.5))
    s = hist.series
    ax.plot(s["t"], s["front"] / L0, label="front L(t) / L0")
    ax.plot(s["t"], s["wall_height"] / L0, label="height at back wall H(t) / L0")
    ax.set_xlabel("t [s] (gate removed at 0)"); ax.set_ylabel("/ L0"); ax.legend(); ax.grid(alpha=0.3)
    ax.set_title(title + " front and height")
    return ax


def plot_kinetic_energy(hist: CollapseHistory, ax=None, title: str = ""):
    """Kinetic energy [J] against t [s] on a log scale (floored at 1e-30 J); returns the Axes."""
    ax = new_axes(ax, (5, 3.5))
    s = hist.series
    ke = s["ke"].to_numpy()
    ax.semilogy(s["t"], np.maximum(ke, 1e-30))
    ax.set_xlabel("t [s]"); ax.set_ylabel("kinetic energy [J]"); ax.grid(alpha=0.3, which="both")
    ax.set_title(title + " kinetic energy")
    return ax


def save_collapse_figures(hist: CollapseHistory, L0: float, H0: float, folder: str | Path,
                          title: str = "") -> list[Path]:
    """Write ``profiles.png``, ``front_height.png`` and ``kinetic_energy.png`` into ``folder``.

    Parameters
    ----------
    hist : CollapseHistory
    L0, H0 : float
        Initial column length and height [m].
    folder : str or Path
        An existing folder (a run folder).
    title : str
        Prefix of the titles (the scene's name).

    Returns
    -------
    list of Path
        The PNG files written, in that order.  The figures are closed.
    """
    folder = Path(folder)
    return [save_figure(lambda: plot_profiles(hist, L0, H0, title=title), folder / "profiles.png", dpi=120),
            save_figure(lambda: plot_front_height(hist, L0, title=title), folder / "front_height.png",
                        dpi=120),
            save_figure(lambda: plot_kinetic_energy(hist, title=title), folder / "kinetic_energy.png",
                        dpi=120)]
