"""The rest time and end drift of a collapse summary (slumplab.run), on synthetic histories."""
from __future__ import annotations

import numpy as np
import pandas as pd

from slumplab.run import _end_drift, _first_rest_time


def test_rest_time_is_after_the_peak():
    t = np.linspace(0.0, 1.0, 101)
    ke = np.exp(-((t - 0.2) / 0.05) ** 2)          # below 1e-4 before and after the peak
    rest = 1e-4 * ke.max()
    t_rest = _first_rest_time(t, ke, rest)
    # exp(-x^2) = 1e-4 at x = sqrt(ln 1e4) = 3.035: 0.2 + 0.152 = 0.352, first sample after it
    assert abs(t_rest - 0.36) < 1e-9
    assert _first_rest_time(t, ke + 1.0, rest) is None


def test_end_drift_of_a_creeping_deposit():
    """A height decaying as h = 1 - 0.1 t over [0, 1]: over the last tenth it loses
    0.01 / 0.91 of its value."""
    t = np.linspace(0.0, 1.0, 101)
    ser = pd.DataFrame({"t": t, "front": np.full_like(t, 0.16), "wall_height": 1.0 - 0.1 * t})
    d = _end_drift(ser)
    assert d["front_change_last_tenth"] == 0.0
    assert abs(d["height_change_last_tenth"] - (0.90 / 0.91 - 1.0)) < 1e-12
