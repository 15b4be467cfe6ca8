"""Plots draw on the Axes they are given and return them; savers write the run folder's files and
leave no figure open, also when drawing fails."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")     # the test session's choice, as a command line's

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from analysis._figures import save_figure  # noqa: E402
from analysis.collapse import CollapseHistory  # noqa: E402
from analysis.incline import InclineProfiles, plot_incline_flow, plot_incline_profiles, save_incline_figures  # noqa: E402
from analysis.plots import plot_front_height, plot_kinetic_energy, plot_profiles, save_collapse_figures  # noqa: E402


def history():
    t = np.linspace(0, 0.5, 6)
    xc = np.linspace(0.001, 0.099, 50)
    series = pd.DataFrame({"t": t, "front": 0.05 + 0.1 * t, "wall_height": 0.1 - 0.1 * t,
                           "ke": np.exp(-10 * t), "n": 100, "mass": 1.0})
    profiles = {float(ti): (xc, np.clip(0.1 - ti * 0.1 - xc * (1 - ti), 0, None)) for ti in t}
    return CollapseHistory(series, profiles)


def incline():
    z = np.linspace(0.0, 0.03, 61)
    d, zb, h = 0.002, 0.002, 0.022
    phi = np.where(z < h, 0.58, 0.0)
    u = np.where(z > zb, (h - zb) ** 1.5 - (h - np.clip(z, zb, h)) ** 1.5, 0.0) * 100
    prof = pd.DataFrame({"z": z, "zeta_d": (z - zb) / d, "phi": phi, "u": u, "gamma_dot": np.gradient(u, z),
                         "P": 100 * (h - z), "tau": 45 * (h - z), "mu": 0.45 + 0 * z, "mu_inv": 0.4 + 0 * z,
                         "I": 0.15 + 0 * z})
    info = {"d": d, "z_base": zb, "surface": h, "tan_theta": 0.445, "angle_deg": 24.0, "mu_bulk": 0.445,
            "mu_error": 0.0, "I_bulk": 0.15, "phi_bulk": 0.58, "bulk_z_lo": zb + 4 * d, "bulk_z_hi": h - 4 * d,
            "bagnold": {"u_base": 0.0, "A": 100.0, "r2": 0.999}}
    flow = pd.DataFrame({"t": np.linspace(0, 1, 20), "vx_mean": np.linspace(0, 0.2, 20),
                         "ke_trans": np.linspace(1e-6, 1e-3, 20)})
    return InclineProfiles(profile=prof, blocks=prof.assign(block=0), info=info), flow


def test_collapse_plots_draw_on_the_given_axes():
    hist = history()
    fig, axes = plt.subplots(1, 3)
    try:
        assert plot_profiles(hist, 0.05, 0.1, ax=axes[0], title="t") is axes[0]
        assert plot_front_height(hist, 0.05, ax=axes[1]) is axes[1]
        assert plot_kinetic_energy(hist, ax=axes[2]) is axes[2]
        assert len(axes[0].lines) == 7 and len(axes[1].lines) == 2 and len(axes[2].lines) == 1
    finally:
        plt.close(fig)
    ax = plot_profiles(hist, 0.05, 0.1)
    assert isinstance(ax, matplotlib.axes.Axes)
    plt.close(ax.figure)


def test_save_collapse_figures_writes_the_three_files_and_closes_them(tmp_path):
    before = plt.get_fignums()
    files = save_collapse_figures(history(), 0.05, 0.1, tmp_path, title="tiny")
    assert [f.name for f in files] == ["profiles.png", "front_height.png", "kinetic_energy.png"]
    assert all(f.parent == tmp_path and f.stat().st_size > 5000 for f in files)
    assert plt.get_fignums() == before


def test_incline_figures(tmp_path):
    prof, flow = incline()
    fig, axes = plt.subplots(1, 6, sharey=True)
    try:
        assert plot_incline_profiles(prof, axes=axes) is fig
    finally:
        plt.close(fig)
    with pytest.raises(ValueError):
        plot_incline_flow(flow, axes=[None])
    before = plt.get_fignums()
    files = save_incline_figures(prof, tmp_path, flow, title="tiny")
    assert [f.name for f in files] == ["incline_profiles.png", "incline_flow.png"]
    assert all(f.stat().st_size > 5000 for f in files)
    assert [f.name for f in save_incline_figures(prof, tmp_path / ".", None)] == ["incline_profiles.png"]
    assert plt.get_fignums() == before


def test_a_failing_drawing_leaks_no_figure(tmp_path):
    before = plt.get_fignums()

    def draw():
        plt.subplots(1, 2)
        raise RuntimeError("drawing failed")
    with pytest.raises(RuntimeError):
        save_figure(draw, tmp_path / "x.png")
    assert plt.get_fignums() == before and not (tmp_path / "x.png").exists()
