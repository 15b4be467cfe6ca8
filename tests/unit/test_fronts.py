"""The front measures (analysis.fronts) on analytic series, and the collapse duration built on them."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis import foam
from analysis.collapse import CollapseHistory, final_observables
from analysis.fronts import time_to_fraction


def test_linear_front_gives_the_exact_interpolated_crossing():
    # L = L0 + v t to t_end: 0.95 L_inf is crossed at t* = (0.95 (L0 + v t_end) - L0) / v, between
    # two samples of the coarse series
    L0, v, t_end = 0.06, 0.1, 1.0
    t = np.linspace(0.0, t_end, 11)
    f = L0 + v * t
    exact = (0.95 * (L0 + v * t_end) - L0) / v                  # 0.943 s, between 0.9 and 1.0
    assert not np.any(np.isclose(t, exact))
    assert time_to_fraction(t, f, 0.95) == pytest.approx(exact, rel=1e-12)
    assert time_to_fraction(t, f) == time_to_fraction(t, f, 0.95)   # the default is 0.95
    # a fraction reached at a sample is that sample's time
    assert time_to_fraction(t, f, (L0 + 0.5 * v) / (L0 + v)) == pytest.approx(0.5, abs=1e-12)
    # of the runout L - L0: t* = 0.95 t_end
    assert time_to_fraction(t, f - L0, 0.95) == pytest.approx(0.95 * t_end, rel=1e-12)


def test_edge_cases():
    t = np.arange(4.0)
    assert time_to_fraction(t, np.array([1.0, 1.0, 1.0, 1.0])) == 0.0     # there from the start
    assert math.isnan(time_to_fraction(t, np.array([1.0, 2.0, 3.0, 3.0]), 1.5))      # never reached
    with pytest.raises(ValueError):
        time_to_fraction([], [])
    with pytest.raises(ValueError):
        time_to_fraction(t, np.array([1.0, 2.0, 3.0, np.nan]))


def _history(t, front):
    series = pd.DataFrame({"t": t, "front": front, "wall_height": 0.0, "ke": 0.0, "n": 10, "mass": 1.0})
    profiles = {float(ti): (np.array([0.005, 0.015]), np.array([0.02, 0.01 + 0.001 * k]))
                for k, ti in enumerate(t)}
    return CollapseHistory(series, profiles)


def test_duration_of_a_collapse_is_the_interpolated_t95():
    L0, v = 0.05, 0.2
    t = np.linspace(0.0, 0.5, 6)
    hist = _history(t, L0 + v * t)
    obs = final_observables(hist, L0)
    assert obs["duration_s"] == pytest.approx((0.95 * (L0 + v * 0.5) - L0) / v, rel=1e-12)
    assert obs["runout_m"] == L0 + v * 0.5 and obs["runout_normalized"] == pytest.approx(v * 0.5 / L0)
    assert obs["final_height_m"] == 0.02 and obs["final_height_normalized"] == 0.02 / L0
    # the continuum engine's observables are the same function
    assert foam.final_observables is final_observables
