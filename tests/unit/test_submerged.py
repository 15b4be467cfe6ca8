"""The experiment side of the submerged collapse (analysis.submerged): the digitised Rondon et al.
2011 fronts against the figures quoted in validation-targets.md, the time scales, the stopping
time and the basal excess pore pressure on analytic inputs, and the comparison plot."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis._figures import save_figure
from analysis.fronts import final_front, fraction_of_final, stopping_time, time_to_fraction
from analysis.submerged import (RONDON, RONDON_CASES, dimensionless_front, excess_pore_pressure,
                                hydrostatic_pressure, plot_fronts, read_basal_pressure, read_front,
                                reference_dir, rondon_front, time_scales)

have_data = pytest.mark.skipif(not (reference_dir() / RONDON_CASES["loose"]["file"]).is_file(),
                               reason="../shared/reference/rondon2011 not present")


# ---- the digitised data -------------------------------------------------------------------------
@have_data
@pytest.mark.parametrize("case, L0, H0", [("loose", 0.06, 0.048), ("dense", 0.06, 0.042)])
def test_reads_the_data_with_its_geometry(case, L0, H0):
    df = rondon_front(case)
    assert list(df.columns) == ["t", "front_m"]
    assert df.attrs["L0"] == pytest.approx(L0) and df.attrs["H0"] == pytest.approx(H0)
    assert df.attrs["phi0"] == RONDON_CASES[case]["phi0"]
    assert np.all(np.diff(df["t"]) > 0)
    assert df["front_m"].iloc[0] > 0.9 * L0          # first frame just after the gate opened


@have_data
@pytest.mark.parametrize("case", ["loose", "dense"])
def test_data_match_validation_targets(case):
    # validation-targets.md section 4: loose ~96 % of the final 21.2 cm by 1.9 s;
    # dense ~95 % of the final 12.1 cm by 5 s
    df = rondon_front(case)
    frac, at = RONDON_CASES[case]["check"]
    assert 100 * final_front(df["front_m"]) == pytest.approx(RONDON_CASES[case]["final_cm"], abs=0.05)
    assert fraction_of_final(df["t"], df["front_m"], at) == pytest.approx(frac, abs=0.01)


@have_data
def test_the_contrast_in_the_data():
    lo, de = rondon_front("loose"), rondon_front("dense")
    r_lo = (final_front(lo["front_m"]) - 0.06) / 0.06
    r_de = (final_front(de["front_m"]) - 0.06) / 0.06
    assert r_lo > 2 * r_de * 1.2                     # the loose pile runs out more than twice as far
    t_lo = stopping_time(lo["t"], lo["front_m"])
    t_de = stopping_time(de["t"], de["front_m"])
    # loose within 1 % of 21.2 cm from about 3.1 s, dense (of its 10 s value) from about 7.6 s
    assert t_lo == pytest.approx(3.14, abs=0.05) and t_de == pytest.approx(7.63, abs=0.05)
    assert t_de > 2 * t_lo
    assert time_to_fraction(de["t"], de["front_m"], 0.95) > 2.5 * time_to_fraction(lo["t"], lo["front_m"], 0.95)


def test_read_front_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_front(tmp_path / "none_L6_H4_front.tsv")
    bad = tmp_path / "x_L6_H4_front.tsv"
    bad.write_text("time\tfront\n0\t6\n1\t7\n")
    with pytest.raises(ValueError, match="missing"):
        read_front(bad)
    bad.write_text("time_s\tfront_cm\n0\t6\n0\t7\n")
    with pytest.raises(ValueError, match="repeated"):
        read_front(bad)
    bad.write_text("time_s\tfront_cm\n0\t6\n1\tabc\n")
    with pytest.raises(ValueError, match="finite"):
        read_front(bad)
    good = tmp_path / "y_front.tsv"
    good.write_text("time_s\tfront_cm\n1\t8\n0\t6\n")
    df = read_front(good)                      # sorted; no geometry in the name -> NaN
    assert df["front_m"].tolist() == [0.06, 0.08] and math.isnan(df.attrs["L0"])
    with pytest.raises(ValueError):
        rondon_front("medium")


# ---- time scales and the dimensionless front -------------------------------------------------------
def test_time_scales_of_the_experiment():
    ts = time_scales(0.048, RONDON["rho_s"], RONDON["rho_f"], RONDON["eta_f"], RONDON["d"], 0.55)
    gp = 9.81 * 1490 / 2500
    assert ts["g_reduced"] == pytest.approx(gp)
    assert ts["T_fall"] == pytest.approx(math.sqrt(0.048 / gp))          # 0.0906 s
    eps = 0.45
    k = RONDON["d"] ** 2 * eps**3 / (180 * 0.55**2)
    assert ts["T_drain"] == pytest.approx(RONDON["eta_f"] * 0.048 / (k * 1490 * 9.81))
    assert ts["stokes"] == pytest.approx(0.066, abs=0.002)                # validation-targets: ~0.07
    # St = V_stokes / (sqrt(2) sqrt(g' d)): the settling time is H0 / (sqrt(2) St sqrt(g' d))
    v_st = 1490 * 9.81 * RONDON["d"] ** 2 / (18 * RONDON["eta_f"])
    assert v_st / math.sqrt(2 * gp * RONDON["d"]) == pytest.approx(ts["stokes"], rel=1e-12)
    assert ts["T_stokes"] == pytest.approx(0.048 / v_st)
    # T_drain / T_fall = sqrt(H0/d) / (18 sqrt(2) c St) with k = c d^2: depends on H0/d and St only
    c = k / RONDON["d"] ** 2
    assert ts["drain_to_fall"] == pytest.approx(
        math.sqrt(0.048 / RONDON["d"]) / (18 * math.sqrt(2) * c * ts["stokes"]), rel=1e-12)
    with pytest.raises(ValueError):
        time_scales(0.05, 1000.0, 1010.0)
    with pytest.raises(ValueError):
        time_scales(0.05, 2500.0, 1000.0, eta_f=0.0, d=1e-3, phi0=0.6)


def test_dimensionless_front():
    df = pd.DataFrame({"t": [0.0, 0.5, 1.0], "front_m": [0.06, 0.12, 0.18]})
    nd = dimensionless_front(df, 0.06, 0.5)
    assert nd["t_star"].tolist() == [0.0, 1.0, 2.0]
    assert nd["runout"].tolist() == pytest.approx([0.0, 1.0, 2.0])
    assert nd["L_over_L0"].tolist() == pytest.approx([1.0, 2.0, 3.0])
    # a run's timeseries.csv calls the column 'front'
    assert dimensionless_front(df.rename(columns={"front_m": "front"}), 0.06, 0.5)["runout"].iloc[-1] == 2.0
    with pytest.raises(ValueError):
        dimensionless_front(df, 0.0, 1.0)
    with pytest.raises(ValueError, match="front_m"):
        dimensionless_front(df.rename(columns={"front_m": "x"}), 0.06, 1.0)


# ---- stopping time -----------------------------------------------------------------------------
def test_stopping_time_of_an_exponential_approach():
    # L = L_inf - A exp(-t / tau): within tol L_inf from t = tau ln(A / (tol L_inf))
    tau, L_inf, A = 0.7, 0.2, 0.12
    t = np.linspace(0, 10, 20001)
    f = L_inf - A * np.exp(-t / tau)
    f[-1] = L_inf                                   # the series ends at rest
    assert stopping_time(t, f, tol=0.01) == pytest.approx(tau * math.log(A / (0.01 * L_inf)), abs=1e-3)
    # relative to the runout L_inf - L0
    L0 = 0.06
    assert stopping_time(t, f, tol=0.01, L0=L0) == pytest.approx(
        tau * math.log(A / (0.01 * (L_inf - L0))), abs=1e-3)
    # creep criterion: speed A/tau exp(-t/tau) below v from t = tau ln(A / (tau v))
    v = 1e-3
    assert stopping_time(t, f, method="creep", v_creep=v, window=0.01) == pytest.approx(
        tau * math.log(A / (tau * v)), abs=0.01)


def test_stopping_time_edge_cases():
    t = np.arange(5.0)
    assert stopping_time(t, np.full(5, 0.1)) == 0.0                      # never moved
    moving = 0.06 + 0.01 * t                                             # still moving at the end
    assert math.isnan(stopping_time(t, moving, method="creep", v_creep=1e-3, window=2.0))
    with pytest.raises(ValueError):
        stopping_time(t, moving, method="creep")
    with pytest.raises(ValueError):
        stopping_time(t, moving, method="other")
    with pytest.raises(ValueError):
        stopping_time(t, moving[:3])


# ---- basal excess pore pressure ----------------------------------------------------------------------
def test_excess_pore_pressure_sign_at_start():
    rho_f, zs = 1010.0, 0.08
    zp = np.array([0.001, 0.001, 0.002])
    t = np.linspace(-0.1, 3.0, 3101)
    ph = hydrostatic_pressure(rho_f, zs, zp)
    assert ph == pytest.approx(rho_f * 9.81 * (zs - zp))
    # probe 0: positive excess that decays (loose), probe 1: suction (dense), probe 2: none
    on = (t >= 0).astype(float)
    excess = np.column_stack([120 * np.exp(-t / 0.2) * on, -80 * (1 - np.exp(-t / 0.05)) * on,
                              0.5 * np.sin(40 * t)])
    res = excess_pore_pressure(t, ph[None, :] + excess, rho_f, zs, zp, duration=2.0, noise=1.0,
                               weight=400.0)
    assert res.start_window == (0.0, pytest.approx(0.2))
    assert res.start_sign.tolist() == [1, -1, 0]
    assert res.excess == pytest.approx(excess, abs=1e-9)
    assert res.start_mean[0] == pytest.approx(120 * 0.2 / 0.2 * (1 - math.exp(-1)), rel=0.01)
    assert res.start_extreme[0] == pytest.approx(120, rel=1e-3)
    assert res.start_extreme[1] < -75
    assert res.normalized == pytest.approx(excess / 400.0, abs=1e-9)
    # a single probe, pressure already relative to the surface
    one = excess_pore_pressure(t, ph[0] + excess[:, 0], rho_f, zs, zp[0], duration=2.0)
    assert one.start_sign.tolist() == [1]


def test_excess_pore_pressure_errors():
    t = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match="shape"):
        excess_pore_pressure(t, np.zeros((10, 2)), 1000.0, 0.1, 0.0, duration=1.0)
    with pytest.raises(ValueError, match="duration"):
        excess_pore_pressure(t, np.zeros(11), 1000.0, 0.1, 0.0, duration=0.0)
    with pytest.raises(ValueError, match="above"):
        excess_pore_pressure(t, np.zeros(11), 1000.0, 0.1, 0.2, duration=1.0)
    with pytest.raises(ValueError, match="start window"):
        excess_pore_pressure(t, np.zeros(11), 1000.0, 0.1, 0.0, duration=1.0, t_start=5.0)
    with pytest.raises(ValueError, match="increase"):
        excess_pore_pressure(t[::-1], np.zeros(11), 1000.0, 0.1, 0.0, duration=1.0)


def test_read_basal_pressure(tmp_path):
    path = tmp_path / "basal_pressure.csv"
    path.write_text("t_s,p_excess_Pa_x0.015,p_excess_Pa_x0.03\n0,1.5,-2\n0.1,2.5,-3\n")
    t, e, x = read_basal_pressure(path)
    assert t.tolist() == [0.0, 0.1] and e.shape == (2, 2) and x == [0.015, 0.03]
    (tmp_path / "bad.csv").write_text("t,p\n0,1\n")
    with pytest.raises(ValueError):
        read_basal_pressure(tmp_path / "bad.csv")


# ---- the comparison plot ---------------------------------------------------------------------
@have_data
@pytest.mark.parametrize("time_scale", ["fall", "drain", "s"])
def test_plot_puts_a_simulation_beside_the_data(tmp_path, time_scale):
    t = np.linspace(0, 3, 50)
    sim = pd.DataFrame({"t": t, "front_m": 0.06 + 0.15 * (1 - np.exp(-t / 0.5))})
    scales = {"sim loose (d = 1 mm)": {"L0": 0.06, "H0": 0.048, "rho_s": 2500, "rho_f": 1010,
                                       "eta_f": 0.112, "d": 1e-3, "phi0": 0.55}}
    out = tmp_path / f"fronts_{time_scale}.png"
    ax = plot_fronts({"sim loose (d = 1 mm)": sim}, time_scale=time_scale, sim_scales=scales)
    save_figure(lambda: ax, out)
    assert len(ax.lines) == 3                       # two data sets and one simulation
    assert out.is_file() and out.stat().st_size > 5000
    # the data's last point in the chosen units
    T = {"fall": time_scales(0.042, 2500, 1010)["T_fall"],
         "drain": time_scales(0.042, 2500, 1010, RONDON["eta_f"], RONDON["d"], 0.60)["T_drain"], "s": 1.0}
    assert ax.lines[1].get_xdata()[-1] == pytest.approx(10.0 / T[time_scale])
    assert ax.lines[1].get_ydata()[-1] == pytest.approx((0.12107 - 0.06) / 0.06)
    with pytest.raises(ValueError):
        plot_fronts(sim, time_scale="hours")


# ---- the recommended scaled scenes (docs/submerged.md) ------------------------------------------------
@pytest.mark.parametrize("case", ["loose", "dense", "loose_d1.5", "dense_d1.5"])
def test_rondon_scenes_validate_and_keep_the_dimensionless_numbers(case):
    from pathlib import Path

    from slumplab.plan import plan_physics
    from slumplab.scene import load_scene

    sc = load_scene(Path(__file__).resolve().parents[2] / "cfddem_cases" / "scenes" / f"rondon_{case}.yaml")
    plan = plan_physics(sc)
    assert plan.engine == "cfddem"
    for effect in ("fluid_drag", "pore_pressure", "pressure_gradient"):
        assert plan.includes(effect), effect
    assert not plan.includes("added_mass") and not plan.includes("lift")
    exp = time_scales(0.048, RONDON["rho_s"], RONDON["rho_f"], RONDON["eta_f"], RONDON["d"], 0.55)
    assert plan.numbers["stokes"] == pytest.approx(exp["stokes"], rel=0.005)          # St kept
    assert plan.numbers["density_ratio_r"] == pytest.approx(math.sqrt(2500 / 1010))  # r kept
    s = sc.data
    case = case.split("_")[0]
    assert (s["column"]["length"], s["column"]["height"]) == (0.06, {"loose": 0.048, "dense": 0.042}[case])
    # phi0 - phi_c kept: the loosest sedimented deposit, and the dense pile as far above phi_c
    # as the experiment's 0.60 above its 0.58
    if case == "loose":
        assert s["packing"] == {"state": "loose", "protocol": "sediment"}
    else:
        assert s["packing"]["volume_fraction"] == pytest.approx(0.59 + RONDON_CASES[case]["phi0"] - 0.58)
    assert s["fluid"]["density"] == RONDON["rho_f"] and s["grains"]["density"] == RONDON["rho_s"]


def test_scene_files_are_the_scaled_scenes_of_the_doc():
    from pathlib import Path

    from slumplab.scene import load_scene, scene_from_dict
    from studies.submerged_scaling import scaled_scene

    folder = Path(__file__).resolve().parents[2] / "cfddem_cases" / "scenes"
    for suffix, d, ends, n in (("", 2e-3, (12.0, 20.0), 12), ("_d1.5", 1.5e-3, (3.0, 6.0), None)):
        for case, end in zip(("loose", "dense"), ends):
            got = load_scene(folder / f"rondon_{case}{suffix}.yaml").data
            want = scene_from_dict(scaled_scene(case, d, end_time=end, coupling_interval=n)).data
            for key in ("column", "domain", "grains", "packing", "fluid", "run", "fidelity", "base"):
                assert got[key] == want[key], (case, d, key)
            # loose by sedimentation, dense by the dry rain (docs/submerged.md, section 6.1)
            assert got["packing"]["protocol"] == {"loose": "sediment", "dense": "rain"}[case]


def test_scaling_table_keeps_what_it_claims():
    from studies.submerged_scaling import scaling_table

    t = scaling_table().set_index(["option", "case"])
    full, A, B, C = "full scale", "A: 1 mm, St kept", "B: 1 mm, drainage kept", "C: 225 um, geometry x0.225"
    for case in ("loose", "dense"):
        # St kept by A and C, the drainage ratio by B; A and C share H0/d and St, hence the ratio
        assert t.loc[(A, case), "stokes"] == pytest.approx(t.loc[(full, case), "stokes"], rel=1e-3)
        assert t.loc[(B, case), "drain_to_fall"] == pytest.approx(t.loc[(full, case), "drain_to_fall"], rel=1e-3)
        assert t.loc[(C, case), "drain_to_fall"] == pytest.approx(t.loc[(A, case), "drain_to_fall"], rel=1e-3)
        # A loses sqrt(d / d_exp) of the drainage ratio
        s = 1e-3 / RONDON["d"]
        assert t.loc[(A, case), "drain_to_fall"] == pytest.approx(
            t.loc[(full, case), "drain_to_fall"] / math.sqrt(s), rel=1e-3)
        assert t.loc[(A, case), "grains"] == t.loc[(C, case), "grains"]
    # for the same grain count the smaller geometry costs sqrt(s) more on the creeping pile
    assert t.loc[(C, "dense"), "grain_steps"] / t.loc[(A, "dense"), "grain_steps"] == pytest.approx(
        math.sqrt(1e-3 / RONDON["d"]), rel=0.02)
    assert t.loc[(A, "dense"), "wall_h_estimate"] < 2 < t.loc[(full, "loose"), "wall_h_estimate"]


# ---- run folders and the contrast ------------------------------------------------------------------
def fake_run(folder, case, L_inf, tau, t_end, p0, tau_p):
    """A finished run folder as the cfddem engine writes it, with an exponential front and a basal
    excess pressure p0 exp(-t / tau_p) at the probes (x = 0.25, 0.5, 0.75, 1.5, 2.5 L0)."""
    import json

    from slumplab.scene import scene_from_dict
    from studies.submerged_scaling import scaled_scene

    folder.mkdir(parents=True)
    sc = scene_from_dict(scaled_scene(case, 1e-3))
    (folder / "scene.yaml").write_text(sc.to_yaml())
    phi0 = RONDON_CASES[case]["phi0"] + 0.003
    (folder / "summary.json").write_text(json.dumps({"initial_volume_fraction": phi0,
                                                     "grain_diameter_m": 1e-3}))
    t = np.arange(0, t_end + 1e-9, 0.02)
    L0 = 0.06
    front = L_inf - (L_inf - L0) * np.exp(-t / tau)
    front[-1] = L_inf
    pd.DataFrame({"t": t, "front": front, "n": 100}).to_csv(folder / "timeseries.csv", index=False)
    xs = [0.015, 0.03, 0.045, 0.09, 0.15]
    ex = np.column_stack([p0 * np.exp(-t / tau_p)] * len(xs))
    pd.DataFrame(np.column_stack([t, ex]), columns=["t_s"] + [f"p_excess_Pa_x{x:.4g}" for x in xs]).to_csv(
        folder / "basal_pressure.csv", index=False)
    (folder / "DONE").write_text("")
    return folder


@have_data
def test_contrast_of_two_runs(tmp_path):
    from analysis.submerged import contrast, main, run_observables

    lo = fake_run(tmp_path / "loose", "loose", 0.20, 0.5, 4.0, p0=60.0, tau_p=0.3)
    de = fake_run(tmp_path / "dense", "dense", 0.12, 3.0, 20.0, p0=-40.0, tau_p=2.0)
    o = run_observables(lo)
    assert o["runout_normalized"] == pytest.approx((0.20 - 0.06) / 0.06)
    assert o["stop_s"] == pytest.approx(0.5 * math.log(0.14 / (0.01 * 0.20)), abs=0.02)
    assert o["start_sign"] == [1] * 5 and o["start_sign_under_column"] == 1
    assert o["T_fall"] == pytest.approx(time_scales(0.048, 2500, 1010)["T_fall"])
    res = contrast(lo, de, out=tmp_path / "out")
    c = res["verdict"]
    # at the criteria's 4 and 6 s: loose (0.20 - 0.14 e^-8 - 0.06)/0.06 = 2.333 against the data's
    # 2.53, dense (0.12 - 0.06 e^-2 - 0.06)/0.06 = 0.865 against 0.99, ratio 2.70, t95 of the
    # runout 3 ln 20 / (0.5 ln 20) = 6, signs + / -: every criterion holds
    r_lo, r_de = (0.14 - 0.14 * math.exp(-8)) / 0.06, (0.06 - 0.06 * math.exp(-2)) / 0.06
    assert res["dense"]["runout_at_criteria_time"] == pytest.approx(r_de, rel=1e-3)
    assert c["loose_over_data"] == pytest.approx(r_lo / 2.528, rel=0.01)
    assert c["ratio"] == pytest.approx(r_lo / r_de, rel=1e-3) and c["t95_ratio"] == pytest.approx(6.0, rel=0.02)
    assert all(c[k] for k in ("C1_loose", "C1_dense", "C2_ratio", "C3_t95", "C4_signs", "all"))
    assert res["loose"]["start_fraction"] == 0.2 and res["criteria"]["pressure_fraction"] == 0.2
    # the information ratios stay the front's own: t95 of L (0.95 L_inf), not of L - L0
    tl, td = (0.5 * math.log(0.14 / (0.05 * 0.20)), 3.0 * math.log(0.06 / (0.05 * 0.12)))
    assert res["checks"]["t95_ratio"] == pytest.approx(td / tl, rel=0.02)
    assert res["checks"]["data_runout_ratio"] == pytest.approx(1.018 / 2.533, rel=0.01)
    for name in ("contrast.json", "fronts_fall.png", "fronts_drain.png"):
        assert (tmp_path / "out" / name).is_file()
    assert main([str(lo), str(de)]) == 0
    # the dense pile with a positive start pressure: the contrast fails (exit 1)
    de2 = fake_run(tmp_path / "dense2", "dense", 0.12, 3.0, 20.0, p0=40.0, tau_p=2.0)
    assert main([str(lo), str(de2)]) == 1
    assert main([str(lo), str(tmp_path / "missing")]) == 2


# ---- the real-liquid ladder (issue 14; docs/submerged.md, section 3) ----------------------------
@pytest.mark.parametrize("d", [2e-3, 1.5e-3, 1e-3])
def test_the_real_liquid_ladder_keeps_the_viscous_number_and_the_landing(d):
    from slumplab.plan import plan_physics
    from slumplab.scene import scene_from_dict
    from slumpcore import G, stokes_settling_speed
    from studies.submerged_scaling import scaled_scene

    for case in ("loose", "dense"):
        sc = scene_from_dict(scaled_scene(case, d, keep="liquid", end_time=1.0))
        plan = plan_physics(sc)
        assert sc.data["fluid"]["viscosity"] == pytest.approx(RONDON["eta_f"], rel=1e-3)
        phi0, H0 = RONDON_CASES[case]["phi0"], sc.data["column"]["height"]
        ts = time_scales(H0, RONDON["rho_s"], RONDON["rho_f"], RONDON["eta_f"], d, phi0)
        exp = time_scales(H0, RONDON["rho_s"], RONDON["rho_f"], RONDON["eta_f"], RONDON["d"], phi0)
        # J_fall = eta / (P T_fall) depends on the liquid and the tank only: kept; St grows as d^1.5
        assert ts["T_fall"] == pytest.approx(exp["T_fall"])
        assert plan.numbers["stokes"] == pytest.approx(exp["stokes"] * (d / RONDON["d"]) ** 1.5, rel=0.005)
        # added mass is out either way, and forced out (so said in the plan) only where St > 1
        assert not plan.includes("added_mass")
        assert ("physics" in sc.data and sc.data["physics"].get("added_mass") is False) == (plan.numbers["stokes"] > 1)
        f = sc.data["fidelity"]
        assert f["bed_stabilisation"] == 0.0 and f["drag_slip"] == "debiased" and f["debias_passes"] == 3
        if case == "loose":
            # the experiment's landing energy V^2 / (2 g' d), its beads settling in its liquid
            gp = G * (1 - RONDON["rho_f"] / RONDON["rho_s"])
            v_exp = stokes_settling_speed(RONDON["d"], RONDON["rho_s"], RONDON["rho_f"], RONDON["eta_f"])
            assert f["settling_speed"] ** 2 / (2 * gp * d) == pytest.approx(v_exp**2 / (2 * gp * RONDON["d"]), rel=2e-3)
        else:
            assert "settling_speed" not in f


def test_the_ladder_extrapolation_recovers_a_line_and_grows_its_error_with_curvature():
    from studies.submerged import _extrapolate

    d = np.array([2e-3, 1.5e-3, 1e-3])
    val, unc = _extrapolate(d, 3.0 - 500.0 * d, 0.225e-3)
    assert val == pytest.approx(3.0 - 500.0 * 0.225e-3) and unc == pytest.approx(0.0, abs=1e-9)
    # a curved trend: the line's error bar covers the change from dropping the 2 mm rung
    y = 3.0 - 2e5 * d**2
    val, unc = _extrapolate(d, y, 0.225e-3)
    two = np.polyval(np.polyfit(d[1:], y[1:], 1), 0.225e-3)
    assert unc >= abs(two - val) > 0


def test_the_ladder_criteria_are_the_registered_ones():
    """The values of docs/submerged.md, section 3 (pinned: a change must be a visible edit), and
    their boundaries: within 20 % of the data at 4 and 6 s, the ratio 2.5 +- 0.4, the dense pile
    at least twice as slow, the signs + / -; the ladder's runs end where the criteria read the data."""
    from analysis.submerged import CRITERIA, criteria_checks
    from studies.submerged import LADDER_END

    assert CRITERIA == {"runout_rel_tol": 0.20, "ratio": 2.5, "ratio_tol": 0.4, "t95_ratio_min": 2.0,
                        "pressure_fraction": 0.2, "data_time_s": {"loose": 4.0, "dense": 6.0}}
    assert LADDER_END == CRITERIA["data_time_s"]
    ok = criteria_checks(2.4, 1.05, 2.53, 1.00, 2.5, 0.3, -0.2)
    assert ok["all"] and all(ok[k] for k in ("C1_loose", "C1_dense", "C2_ratio", "C3_t95", "C4_signs"))
    bad = criteria_checks(1.9, 1.21, 2.53, 1.00, 1.9, -0.1, -0.2)
    assert not bad["all"] and not any(bad[k] for k in ("C1_loose", "C1_dense", "C2_ratio", "C3_t95", "C4_signs"))
    edge = criteria_checks(2.0 * 1.199, 0.801, 2.0, 1.0, 2.0, 1e-3, -1e-3)      # just inside
    assert edge["C1_loose"] and edge["C1_dense"] and edge["C3_t95"] and edge["C4_signs"]
    assert criteria_checks(2.9 * 0.999, 1.0, 2.53, 1.0, 2.0, 0.1, -0.1)["C2_ratio"]
    assert not criteria_checks(2.9 * 1.001, 1.0, 2.53, 1.0, 2.0, 0.1, -0.1)["C2_ratio"]
    assert not criteria_checks(2.1 * 0.999, 1.0, 2.53, 1.0, 1.999, 0.1, -0.1)["C2_ratio"]
    # no pressure: C4 is not judged, and "all" is the other four
    nop = criteria_checks(2.4, 1.05, 2.53, 1.00, 2.5)
    assert "C4_signs" not in nop and nop["all"]


def _ladder_rows(sizes, loose, dense, variant=""):
    return [{"variant": variant, "case": case, "d_m": d, "runout": r, "data_runout": 2.53 if case == "loose" else 0.99,
             "t95_runout_s": 0.5 if case == "loose" else t, "p_start_over_weight": 0.2 if case == "loose" else -0.1}
            for d, lo, de, t in zip(sizes, loose, dense, (1.2, 1.1, 1.0)) for case, r in (("loose", lo), ("dense", de))]


def test_the_ladder_table_pairs_the_piles_and_extrapolates_only_through_three_rungs():
    from studies.submerged import ladder_table

    sizes = (2e-3, 1.5e-3, 1e-3)
    # two rungs: per-rung verdicts only
    _, v = ladder_table(_ladder_rows(sizes[:2], (1.0, 1.5), (0.8, 0.9)))
    assert set(v) == {"2 mm", "1.5 mm"}
    assert v["1.5 mm"]["ratio"] == pytest.approx(1.5 / 0.9) and v["1.5 mm"]["t95_ratio"] == pytest.approx(1.1 / 0.5)
    # three rungs on a line in d, and a variant that is judged on its own and not extrapolated
    rows = _ladder_rows(sizes, (1.0, 1.5, 2.0), (0.8, 0.9, 1.0)) + _ladder_rows(sizes[:1], (0.5,), (0.4,), "grainslip")
    t, v = ladder_table(rows)
    ex = v["225 um (straight line in d)"]
    assert ex["loose_runout"] == pytest.approx(1.0 + (2e-3 - 0.225e-3) * 1000.0)
    assert ex["dense_runout"] == pytest.approx(0.8 + (2e-3 - 0.225e-3) * 200.0)
    assert ex["loose_uncertainty"] == pytest.approx(0.0, abs=1e-9)
    assert v["2 mm, grainslip"]["ratio"] == pytest.approx(0.5 / 0.4)
    assert "C4_signs" not in ex and v["1 mm"]["C4_signs"]
    assert list(t[t["variant"] == ""]["d_m"]) == [2e-3, 2e-3, 1.5e-3, 1.5e-3, 1e-3, 1e-3]


def test_realisation_mean_of_the_pore_pressure():
    from studies.submerged import realisation_mean

    frames = []
    for k, t_end in enumerate((1.0, 0.8, 1.2)):
        t = np.arange(-0.05, t_end, 0.001)
        # a common signal, a realisation offset k and grain-scale noise of zero mean in a window
        p = np.sin(t)[:, None] + k + 0.5 * (-1) ** np.arange(len(t))[:, None] * np.ones((1, 2))
        frames.append(pd.DataFrame({"t_s": np.repeat(t, 2), "x_m": np.tile([0.01, 0.02], len(t)),
                                    "p_excess_Pa": p.reshape(-1)}))
    m = realisation_mean(frames, dt=0.01)
    assert m["t_s"].min() > 0 and m["t_s"].max() <= 0.8 + 0.01          # from the gate, to the shortest
    assert set(m["n_realisations"]) == {3}
    assert np.allclose(m["p_excess_std_Pa"], 1.0, atol=0.02)             # offsets 0, 1, 2
    assert np.allclose(m["p_excess_Pa"], np.sin(m["t_s"]) + 1.0, atol=0.02)


@have_data
def test_the_st_kept_pair_is_judged_as_a_row_of_the_ladder(tmp_path):
    """The pair's contrast file gives two rows of the ladder's table, judged by the same criteria;
    its basal pressure counts only if its window is the criteria's."""
    import json

    from analysis.submerged import contrast
    from studies.submerged import PAIR_VARIANT, ladder_table, pair_rows

    lo = fake_run(tmp_path / "loose", "loose", 0.20, 0.5, 4.0, p0=60.0, tau_p=0.3)
    de = fake_run(tmp_path / "dense", "dense", 0.12, 3.0, 20.0, p0=-40.0, tau_p=2.0)
    contrast(lo, de, out=tmp_path / "out")
    path = tmp_path / "out" / "contrast.json"
    rows = pair_rows(path)
    assert [r["case"] for r in rows] == ["loose", "dense"] and {r["variant"] for r in rows} == {PAIR_VARIANT}
    _, v = ladder_table(rows)
    (rung,) = v
    # the runouts at the criteria's 4 and 6 s (as the contrast file now holds them)
    r_lo, r_de = (0.14 - 0.14 * math.exp(-8)) / 0.06, (0.06 - 0.06 * math.exp(-2)) / 0.06
    assert PAIR_VARIANT in rung and v[rung]["C4_signs"] and v[rung]["ratio"] == pytest.approx(r_lo / r_de, rel=1e-3)
    # an older file, its pressure over the first 10 %: C4 is not judged
    c = json.loads(path.read_text())
    for case in ("loose", "dense"):
        c[case]["start_fraction"] = 0.1
    path.write_text(json.dumps(c))
    _, v = ladder_table(pair_rows(path))
    assert "C4_signs" not in v[rung] and v[rung]["C1_loose"]
    assert pair_rows(tmp_path / "missing.json") == []


def test_the_coupled_estimate_is_the_ladders_measured_cost():
    """The cfddem engine's estimate of a coupled collapse (its DEM steps, the coupling once per
    fluid step per grain, the fluid's cells: slumplab.engines.cfddem.coupled_wall_time) against
    the real-liquid ladder's measured coupled wall times (docs/data/submerged_ladder.csv, the
    2-core VM, two runs at once): within 30 %, the scatter of this machine's timings, over a
    factor 7 in cost and 2 in the coupling interval. The cluster job's core-hours rest on it."""
    from slumplab.engines.column import liggghts_wall_time
    from slumplab.run import check_run
    from slumplab.scene import scene_from_dict
    from studies.submerged import ladder_scene

    t = pd.read_csv(Path(__file__).resolve().parents[2] / "docs" / "data" / "submerged_ladder.csv")
    t = t[t["coupled_per_simulated_s"].notna()]
    assert len(t) >= 8 and t["coupling_interval"].nunique() == 3
    ratios = []
    for _, r in t.iterrows():
        raw = ladder_scene(r["d_m"], r["case"], variant=r["variant"] if isinstance(r["variant"], str) else None)
        scene = scene_from_dict(raw)
        engine, _, setup, _ = check_run(scene, 1)
        assert setup.coupling_interval == r["coupling_interval"]
        est = engine.estimate(scene, setup, 1)
        coupled = est["wall_time_s"] - liggghts_wall_time(est["atoms"], est["preparation_steps"], 1)
        ratios.append(coupled / (r["coupled_per_simulated_s"] * r["t_end_s"]))
    assert 0.7 < min(ratios) and max(ratios) < 1.3, ratios


def test_the_full_scale_cluster_pair_is_the_ladders_rung_at_the_experiments_grains():
    """cfddem_cases/batches/rondon_full_scale.yaml (the Slurm job of docs/submerged.md, section 8)
    is the ladder's scene at 225 um for both piles: the same grains, liquid, slab, drag and
    coupling; only the name, a longer run and fidelity.allow_large differ."""
    from slumplab.batch import expand_batch
    from slumplab.scene import scene_from_dict
    from studies.submerged import LADDER_END, ladder_scene

    repo = Path(__file__).resolve().parents[2]
    _, runs = expand_batch(repo / "cfddem_cases" / "batches" / "rondon_full_scale.yaml")
    assert set(runs) == {"loose", "dense"}
    for case, data in runs.items():
        batch = scene_from_dict(data).data
        ladder = scene_from_dict(ladder_scene(225e-6, case)).data
        assert batch["run"]["end_time"] >= LADDER_END[case] and batch["fidelity"]["allow_large"]
        for d in (batch, ladder):
            d.pop("name")
            d["run"].pop("end_time")
            d["fidelity"].pop("allow_large", None)
        assert batch == ladder


def test_the_make_time_schedules_jobs_as_the_pool_hands_them_out():
    """Jobs go in order to the first free worker: the long job last costs its whole length after
    the others; first, it overlaps them. One worker: the sum."""
    from studies.submerged import makespan

    assert makespan([3.0, 1.0, 1.0, 1.0], 2) == 3.0
    assert makespan([1.0, 1.0, 1.0, 3.0], 2) == 4.0
    assert makespan([1.0, 2.0, 3.0], 1) == 6.0 and makespan([], 2) == 0.0


def test_the_pressure_impulses_integrate_the_signed_excess_over_the_weight(tmp_path):
    """A suction of 0.1 W under the column for 1 s and +0.2 W at 1.5 L0 for 0.5 s give -0.1 s and
    +0.1 s; a step-to-step noise of +-1 W (as at the probes) that alternates cancels."""
    from studies.submerged import pressure_impulses

    L0, W = 0.06, 400.0
    t = np.round(np.arange(-0.1, 2.0 + 1e-9, 0.001), 6)
    xs = [0.01, 0.02, 0.03, 0.045, 0.09, 0.15]
    noise = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0) * W
    rows = []
    for x in xs:
        if x < L0:
            p = np.where((t >= 0) & (t < 1.0), -0.1 * W, 0.0)
        elif x == 0.09:
            p = np.where((t >= 0.5) & (t < 1.0), 0.2 * W, 0.0)
        else:
            p = np.zeros_like(t)
        rows.append(pd.DataFrame({"t_s": t, "x_m": x, "p_excess_Pa": p + noise}))
    path = tmp_path / "pore_pressure.csv"
    pd.concat(rows).to_csv(path, index=False)
    imp = pressure_impulses(path, L0, W)
    assert imp["column_impulse_s"] == pytest.approx(-0.1, abs=2e-3)
    assert imp["front_impulse_s"] == pytest.approx(0.1, abs=2e-3)
    assert np.isnan(pressure_impulses(tmp_path / "missing.csv", L0, W)["front_impulse_s"])
