"""Immersed-regime closures (analysis.viscous): the laws, their limits, the fits on synthetic data
drawn from the laws with noise (tolerances from the noise), the dilation-rate estimators on an
analytic field, the bootstrap and the closure file."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.closures import DRY_PARAMS, mu_of_J, phi_of_J, read_closure, tan_psi_law, write_closure
from analysis.viscous import (BOYER_2011, DilatancyModel, MuJModel, PhiJModel, bootstrap_immersed,
                              closure_points, dilation_rate, immersed_closure_entry,
                              tan_psi_from_rate, viscous_number)

REPO = Path(__file__).resolve().parents[2]


def read_dry_closure(path):
    """The dry closure as the collapse maps read it (all five parameters required)."""
    return read_closure(path, require=DRY_PARAMS, kind="dry")


def read_immersed_closure(path):
    return read_closure(path, kind="immersed")


def write_immersed_closure(path, fit, runs=()):
    return write_closure(path, "immersed", immersed_closure_entry(fit, runs=runs))
P = BOYER_2011
K_TRUE = 4.0
SIG_MU, SIG_T, DPHI = 0.01, 0.01, 0.03     # noise on mu and tan psi; phi - phi_eq ~ U(-DPHI, DPHI)
N_SIGMA = 4.0                              # |estimate - truth| < 4 standard errors (p ~ 6e-5 each)


def synthetic(n_blocks=8, n_per=50, seed=3):
    """Closure points drawn from the laws: J log-uniform over 1e-4 .. 0.3, transient phi around
    phi_eq(J), tan psi from the dilatancy law plus noise, mu = mu(J) + tan psi plus noise."""
    rng = np.random.default_rng(seed)
    n = n_blocks * n_per
    J = np.exp(rng.uniform(np.log(1e-4), np.log(0.3), n))
    phi = phi_of_J(J, P["phi_m"]) + rng.uniform(-DPHI, DPHI, n)
    tp = tan_psi_law(phi, J, K_TRUE, P["phi_m"]) + rng.normal(0, SIG_T, n)
    mu = mu_of_J(J, P["mu_1"], P["mu_2"], P["J0"], P["phi_m"]) + tp + rng.normal(0, SIG_MU, n)
    return pd.DataFrame({"block": np.repeat(np.arange(n_blocks), n_per), "J": J, "mu": mu,
                         "phi": phi, "tan_psi": tp})


def mu_standard_errors(J):
    """Standard errors of (mu_1, mu_2, J0) from the noise SIG_MU: SIG_MU^2 (A^T A)^-1 with A the
    Jacobian of the contact part mu_1 + (mu_2 - mu_1) J / (J + J0) at the true parameters."""
    x = J / (J + P["J0"])
    A = np.column_stack([1 - x, x, -(P["mu_2"] - P["mu_1"]) * J / (J + P["J0"]) ** 2])
    return np.sqrt(np.diag(SIG_MU**2 * np.linalg.inv(A.T @ A)))


# ---- laws and limits ----------------------------------------------------------------------------
def test_limits_at_small_and_large_J():
    assert mu_of_J(0.0, **P) == pytest.approx(P["mu_1"], abs=1e-15)
    assert phi_of_J(0.0, P["phi_m"]) == pytest.approx(P["phi_m"], abs=1e-15)
    # J -> 0: mu - mu_1 ~ 2.5 phi_m sqrt(J) (the Einstein term dominates the contact term's J/J0)
    J = 1e-12
    assert mu_of_J(J, **P) - P["mu_1"] == pytest.approx(2.5 * P["phi_m"] * 1e-6, rel=1e-3)
    assert P["phi_m"] - phi_of_J(J, P["phi_m"]) == pytest.approx(P["phi_m"] * 1e-6, rel=1e-3)
    # J >> 1: the suspension is viscous: mu ~ J, phi -> 0
    assert mu_of_J(1e6, **P) / 1e6 == pytest.approx(1.0, rel=1e-2)
    assert phi_of_J(1e8, P["phi_m"]) < 1e-4
    # the contact part reaches mu_2 at J >> J0
    assert mu_of_J(1.0, **P) - 1.0 - 2.5 * P["phi_m"] == pytest.approx(
        P["mu_1"] + (P["mu_2"] - P["mu_1"]) / (1 + P["J0"]), rel=1e-12)
    # steady state: no dilatancy
    assert tan_psi_law(phi_of_J(0.01, 0.6), 0.01, 4.0, 0.6) == pytest.approx(0.0, abs=1e-15)


def test_viscous_number_and_tan_psi_definitions():
    J = viscous_number([2.0, 0.0, 1.0], [100.0, 10.0, 0.0], 0.012)
    assert J[0] == pytest.approx(0.012 * 2 / 100)
    assert J[1] == 0.0 and np.isnan(J[2])               # no pressure: J undefined
    t = tan_psi_from_rate([0.1, -0.2, 0.3], [1.0, 2.0, 0.0])
    assert t[0] == pytest.approx(0.1) and t[1] == pytest.approx(-0.1) and np.isnan(t[2])


@pytest.mark.parametrize("call", [
    lambda: mu_of_J(-1e-3, **P),
    lambda: mu_of_J(0.1, 0.3, 0.7, 0.0, 0.58),
    lambda: mu_of_J(0.1, 0.3, 0.7, 0.005, 1.2),
    lambda: phi_of_J(-0.5, 0.58),
    lambda: phi_of_J(0.1, 0.0),
    lambda: viscous_number(1.0, 1.0, 0.0),
    lambda: viscous_number(-1.0, 1.0, 1e-3),
    lambda: PhiJModel().estimate([0.1, 0.2], [0.5]),
    lambda: MuJModel(phi_m=1.5),
    lambda: DilatancyModel(phi_m=0.0),
    lambda: PhiJModel().estimate([-0.1, 0.2, 0.3], [0.5, 0.5, 0.5]),
])
def test_bad_input_raises(call):
    with pytest.raises(ValueError):
        call()


def test_too_few_points_fail_cleanly():
    assert not PhiJModel().estimate([0.1], [0.5])
    m = MuJModel(0.58)
    assert not m.estimate([0.1, 0.2, 0.3], [0.4, 0.5, 0.6]) and m.params is None
    with pytest.raises(RuntimeError):
        m.predict(0.1)
    d = synthetic(n_blocks=1)
    with pytest.raises(ValueError, match="at least 2"):
        bootstrap_immersed(d, n_boot=10)
    with pytest.raises(ValueError, match="lack"):
        bootstrap_immersed(d.drop(columns="block"), n_boot=10)
    with pytest.raises(ValueError, match="phi_eq"):
        bootstrap_immersed(synthetic(), n_boot=10, phi_eq="nope")


# ---- fits recover the parameters within tolerances from the noise ---------------------------------
def test_phi_fit_recovers_phi_m():
    d = synthetic()
    m = PhiJModel()
    assert m.estimate(d["J"], d["phi"])
    g = 1 / (1 + np.sqrt(d["J"].to_numpy()))
    se = (2 * DPHI / np.sqrt(12)) / np.sqrt(np.sum(g**2))     # uniform scatter's std / sqrt(sum g^2)
    assert abs(m.params[0] - P["phi_m"]) < N_SIGMA * se
    assert np.sqrt(m.covariance[0, 0]) == pytest.approx(se, rel=0.15)


def test_mu_fit_recovers_parameters():
    d = synthetic()
    m = MuJModel(P["phi_m"])
    assert m.estimate(d["J"], d["mu"] - d["tan_psi"])
    se = mu_standard_errors(d["J"].to_numpy())
    for est, true, s in zip(m.params, (P["mu_1"], P["mu_2"], P["J0"]), se):
        assert abs(est - true) < N_SIGMA * s, (est, true, s)
    # the fit's own covariance agrees with the noise-derived errors
    assert np.sqrt(np.diag(m.covariance)) == pytest.approx(se, rel=0.2)


def test_mu_fit_with_mu_1_held_recovers_mu_2_and_J0_above_J0():
    """Points only at J > J0 (as in the submerged runs): with mu_1 held at its true value the fit
    returns mu_2 and J0 within 4 of its own standard errors, and reports mu_1 exactly."""
    rng = np.random.default_rng(3)
    J = 10 ** rng.uniform(np.log10(2 * P["J0"]), np.log10(50 * P["J0"]), 400)
    mu = mu_of_J(J, P["mu_1"], P["mu_2"], P["J0"], P["phi_m"]) + rng.normal(0, 0.01, J.size)
    m = MuJModel(P["phi_m"], mu_1=P["mu_1"])
    assert m.estimate(J, mu)
    assert m.params[0] == P["mu_1"] and m.covariance[0, 0] == 0
    se = np.sqrt(np.diag(m.covariance))
    assert abs(m.params[1] - P["mu_2"]) < N_SIGMA * se[1]
    assert abs(m.params[2] - P["J0"]) < N_SIGMA * se[2]


def test_contact_only_fit_does_not_subtract_the_fluid_share():
    """Contact-stress data mu_c(J) (no J + 2.5 phi_m J^(1/2) in them): the contact-only fit
    recovers mu_2 and J0; the default fit, which subtracts the fluid share, returns a mu_2 lower
    by about that share (here 2.5 phi_m J^(1/2) ~ 0.1 at J ~ 10 J0)."""
    rng = np.random.default_rng(5)
    J = 10 ** rng.uniform(np.log10(P["J0"] / 3), np.log10(30 * P["J0"]), 600)
    mu_c = P["mu_1"] + (P["mu_2"] - P["mu_1"]) * J / (J + P["J0"]) + rng.normal(0, 0.005, J.size)
    m = MuJModel(P["phi_m"], mu_1=P["mu_1"], contact_only=True)
    assert m.estimate(J, mu_c)
    se = np.sqrt(np.diag(m.covariance))
    assert abs(m.params[1] - P["mu_2"]) < N_SIGMA * se[1] and abs(m.params[2] - P["J0"]) < N_SIGMA * se[2]
    assert np.allclose(m.predict(J), P["mu_1"] + (m.params[1] - P["mu_1"]) * J / (J + m.params[2]))
    wrong = MuJModel(P["phi_m"], mu_1=P["mu_1"])
    assert wrong.estimate(J, mu_c) and wrong.params[1] < P["mu_2"] - 0.05


@pytest.mark.parametrize("phi_m", [P["phi_m"], None])
def test_dilatancy_fit_recovers_K(phi_m):
    d = synthetic()
    m = DilatancyModel(phi_m)
    assert m.estimate(d["J"], d["phi"], d["tan_psi"])
    x = d["phi"] - phi_of_J(d["J"], P["phi_m"])
    se_K = SIG_T / np.sqrt(np.sum(x**2))
    assert abs(m.params[0] - K_TRUE) < N_SIGMA * se_K
    if phi_m is None:       # phi_m from where tan psi = 0: se ~ SIG_T / (K sqrt(sum g^2))
        g = 1 / (1 + np.sqrt(d["J"]))
        assert abs(m.params[1] - P["phi_m"]) < N_SIGMA * SIG_T / (K_TRUE * np.sqrt(np.sum(g**2)))


def test_bootstrap_over_blocks_recovers_and_sizes_the_errors():
    d = synthetic(n_blocks=8, n_per=50)
    r = bootstrap_immersed(d, n_boot=120, seed=1)
    x = d["phi"] - phi_of_J(d["J"], P["phi_m"])
    se_K = SIG_T / np.sqrt(np.sum(x**2))
    assert abs(r.params["K"] - K_TRUE) < N_SIGMA * se_K
    se_mu = mu_standard_errors(d["J"].to_numpy())
    for k, s in zip(("mu_1", "mu_2", "J0"), se_mu):
        assert abs(r.params[k] - P[k]) < N_SIGMA * s
    # blocks are independent here, so the block bootstrap reproduces the noise-derived error of K
    # (its own sampling error with 8 blocks is about 1/sqrt(2 * 7) ~ 27 %, hence the wide band)
    assert 0.5 * se_K < r.std["K"] < 1.6 * se_K
    assert r.n_failed == 0 and r.n_blocks == 8 and r.n_points == 400
    lo, hi = r.ci["K"]
    assert lo < r.params["K"] < hi
    # K is the same with phi_m fitted jointly: the residual phi - phi_m g of the phi(J) least squares
    # is orthogonal to g, so regressing tan psi on (phi, g) gives the same slope
    rj = bootstrap_immersed(d, n_boot=20, seed=1, phi_eq="joint")
    assert rj.params["K"] == pytest.approx(r.params["K"], rel=1e-9)
    assert abs(rj.params["phi_m_dilatancy"] - P["phi_m"]) < 0.002


# ---- dilation rate from coarse-grained fields --------------------------------------------------
def uniform_dilation_fields(a=0.3, b=-0.1, nt=7, dt=0.02, phi0=0.58):
    """v = (a x, b z): div u = a + b everywhere; phi uniform, phi(t) = phi0 exp(-(a + b) t)."""
    xs, zs = np.linspace(0.0, 0.02, 11), np.linspace(0.001, 0.011, 6)
    rows = []
    for k in range(nt):
        t = k * dt
        phi = phi0 * np.exp(-(a + b) * t)
        for z in zs:
            for x in xs:
                rows.append((t, x, z, phi, a * x, b * z, 2.0, 50.0, 0.4))
    return pd.DataFrame(rows, columns=["t", "x", "z", "phi", "vx", "vz", "gamma_dot", "p", "mu"])


@pytest.mark.parametrize("method", ["phi", "div"])
def test_dilation_rate_of_an_analytic_field(method):
    f = uniform_dilation_fields()
    r = dilation_rate(f, method=method)
    inner = r.dropna()
    assert len(inner) > 0
    # centred differences of exp(-c t) over 2 dt: relative error (c dt)^2 / 6 ~ 3e-6
    assert np.allclose(inner["div_u"], 0.2, rtol=1e-4)


def test_closure_points_from_fields():
    f = uniform_dilation_fields(nt=10, phi0=0.62)
    f.loc[f["z"] == f["z"].max(), "phi"] = 0.05          # a free surface above the pile
    pts = closure_points(f, eta_f=0.012, n_blocks=5)
    assert set(pts["block"]) == {0, 1, 2, 3, 4}
    assert np.allclose(pts["J"], 0.012 * 2.0 / 50.0)
    assert np.allclose(pts["tan_psi"], 0.2 / 2.0, rtol=1e-4)
    # the row above the surface and the row next to it are left out: 10 frames x 11 x (6 - 2)
    assert len(pts) == 10 * 11 * 4
    # the pile stays denser than phi_eq(J) (0.62 .. 0.598 > 0.585 / (1 + sqrt(4.8e-4)) = 0.5725) and dilates:
    # with tan psi = div u / gamma_dot, K comes out positive (dense dilates)
    m = DilatancyModel(P["phi_m"])
    assert m.estimate(pts["J"], pts["phi"], pts["tan_psi"]) and m.params[0] > 0
    # another pressure column: mu = tau / P
    g = f.assign(szz=100.0, tau=30.0)
    pz = closure_points(g, eta_f=0.012, n_blocks=5, pressure="szz")
    assert np.allclose(pz["J"], 0.012 * 2.0 / 100.0) and np.allclose(pz["mu"], 0.3)
    with pytest.raises(ValueError, match="tau"):
        closure_points(f.assign(szz=100.0), eta_f=0.012, n_blocks=5, pressure="szz")
    with pytest.raises(ValueError, match="lacks"):
        dilation_rate(f.drop(columns="vz"))
    with pytest.raises(ValueError, match="rectilinear"):
        dilation_rate(f.iloc[:-1])
    with pytest.raises(ValueError, match="frames"):
        closure_points(f, eta_f=0.012, n_blocks=20)


# ---- the closure file ---------------------------------------------------------------------------
def test_writer_adds_immersed_keys_and_keeps_the_dry_reader(tmp_path):
    src = REPO / "docs" / "data" / "closure_incline.yaml"
    path = tmp_path / "closure.yaml"
    shutil.copy(src, path)
    before = read_dry_closure(path)
    fit = bootstrap_immersed(synthetic(n_blocks=4, n_per=40), n_boot=20, seed=2)
    write_immersed_closure(path, fit, runs=["runs/rondon-loose", "runs/rondon-dense"])
    assert read_dry_closure(path) == before                 # the dry reader is unaffected
    got = read_immersed_closure(path)
    assert got["K"] == pytest.approx(fit.params["K"])
    assert set(got) == {"mu_1", "mu_2", "J0", "phi_m", "K", "contact_only", "source", "kind"}
    import yaml
    doc = yaml.safe_load(path.read_text())
    assert list(doc)[:3] == ["schema", "version", "kind"] and doc["kind"] == "immersed"
    assert list(doc)[3] == "closure" and list(doc)[-1] == "immersed"    # order kept, key appended
    assert doc["immersed"]["K"]["std"] > 0 and len(doc["immersed"]["K"]["ci"]) == 2
    # writing again replaces the entry; a missing file is created
    write_immersed_closure(path, fit)
    assert list(yaml.safe_load(path.read_text())).count("immersed") == 1
    new = tmp_path / "new.yaml"
    write_immersed_closure(new, fit)
    assert read_immersed_closure(new)["phi_m"] == pytest.approx(fit.params["phi_m"])
    with pytest.raises(ValueError, match="immersed"):
        read_immersed_closure(src)


def steady_fields(seed=5, nt=8):
    """A pile at rest in shape (v = 0, so tan psi = 0) whose grid points sit at different J with
    phi = phi_eq(J) + noise and mu = mu(J) + noise, constant in time."""
    rng = np.random.default_rng(seed)
    xs, zs = np.linspace(0, 0.05, 26), np.linspace(0.002, 0.02, 10)
    X, Z = np.meshgrid(xs, zs)
    J = np.exp(rng.uniform(np.log(1e-4), np.log(0.05), X.shape))
    p = 200.0 + 0 * X
    eta = 0.1
    gd = J * p / eta
    phi = phi_of_J(J, P["phi_m"]) + rng.normal(0, 0.002, X.shape)
    mu = mu_of_J(J, P["mu_1"], P["mu_2"], P["J0"], P["phi_m"]) + rng.normal(0, SIG_MU, X.shape)
    frames = []
    for k in range(nt):
        frames.append(pd.DataFrame({"t": 0.05 * k, "x": X.ravel(), "z": Z.ravel(), "phi": phi.ravel(),
                                    "vx": 0.0, "vz": 0.0, "gamma_dot": gd.ravel(), "p": p.ravel(),
                                    "mu": mu.ravel()}))
    return pd.concat(frames, ignore_index=True), J


def test_command_line_fits_fields_and_writes_the_closure(tmp_path):
    from analysis.viscous import main

    f, J = steady_fields()
    path = tmp_path / "fields.csv"
    f.to_csv(path, index=False)
    closure = tmp_path / "closure.yaml"
    shutil.copy(REPO / "docs" / "data" / "closure_incline.yaml", closure)
    assert main([str(path), "--eta", "0.1", "--closure", str(closure), "--out", str(tmp_path / "o"),
                 "--n-boot", "20", "--blocks", "4"]) == 0
    for name in ("immersed_points.csv", "immersed_fit.json", "immersed_closure.png"):
        assert (tmp_path / "o" / name).is_file()
    got = read_immersed_closure(closure)
    se = mu_standard_errors(J.ravel())      # the frames repeat the same points: no extra information
    for k, s in zip(("mu_1", "mu_2", "J0"), se):
        assert abs(got[k] - P[k]) < N_SIGMA * s
    assert abs(got["phi_m"] - P["phi_m"]) < 0.001
    assert abs(got["K"]) < 1e-6                              # no dilation anywhere
    assert read_dry_closure(closure)["mu_s"] == pytest.approx(0.3345, abs=1e-4)
    # no viscosity and no scene.yaml next to the table: an error, exit 2
    assert main([str(path), "--out", str(tmp_path / "o2")]) == 2
