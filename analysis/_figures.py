"""The figure chores every plot module shares: the Axes to draw on, and saving a figure.

Neither selects a matplotlib backend: that is the command line's choice
(``python -m analysis`` and the slumplab command line select Agg).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = ["new_axes", "axes_grid", "save_figure"]


def new_axes(ax=None, figsize: tuple[float, float] = (6.4, 4.8)):
    """``ax`` itself, or the Axes of a new figure of ``figsize`` [in] when it is None."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt
    return plt.subplots(figsize=figsize)[1]


def axes_grid(axes, nrows: int, ncols: int, figsize: tuple[float, float], name: str = "the plot",
              **subplots):
    """``(figure, Axes array of shape (nrows, ncols))``: the ``axes`` given (any nesting of that
    many Axes, in row order) or, when None, those of a new figure (``plt.subplots`` with
    ``figsize`` and ``subplots``, e.g. ``sharey=True``).

    Raises
    ------
    ValueError
        If ``axes`` holds another number of Axes.
    """
    if axes is None:
        import matplotlib.pyplot as plt
        fig, grid = plt.subplots(nrows, ncols, figsize=figsize, squeeze=False, **subplots)
        return fig, grid
    flat = np.ravel(np.asarray(axes, dtype=object))
    if flat.size != nrows * ncols:
        raise ValueError(f"{name} needs {nrows * ncols} axes (got {flat.size})")
    return flat[0].figure, flat.reshape(nrows, ncols)


def save_figure(draw: Callable[[], Any], path: str | Path, dpi: int = 110, tight: bool = True,
                **savefig) -> Path:
    """Draw a figure with ``draw()`` (returning its Figure or an Axes of it), lay it out
    (``tight``), save it to ``path`` and close it; returns ``path``.

    Every figure opened during the call is closed, also when drawing or saving fails, so a saver
    built on this never leaks figures.
    """
    import matplotlib.pyplot as plt
    path = Path(path)
    before = set(plt.get_fignums())
    try:
        out = draw()
        fig = getattr(out, "figure", out)
        if tight:
            fig.tight_layout()
        fig.savefig(path, dpi=dpi, **savefig)
    finally:
        for num in set(plt.get_fignums()) - before:
            plt.close(num)
    return path
