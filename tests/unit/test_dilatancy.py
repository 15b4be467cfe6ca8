"""The dilatancy transient's points and K fit (analysis.dilatancy) on synthetic incline dumps.

The synthetic layer is sheared at a uniform rate and dilated affinely, z - z_b -> (z - z_b)(1 + e t),
so its volume fraction falls as phi0 / (1 + e t) at every height of the bulk and the dilatancy is
known exactly: tan psi = -(d phi / d t) / (phi gamma_dot) = e / ((1 + e t) gamma_dot).  Its contact
stress is imposed through the per-grain virial (sigma = -sum S_i psi), uniform P0 and tau0.
"""
import json
import math

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.closures import phi_of_J
from analysis.dilatancy import fit_k, transient_points

D = 2.25e-4
ETA = 0.0121
M = 2500.0 * math.pi / 6 * D**3
COLS = ["id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz",
        "c_sa[1]", "c_sa[2]", "c_sa[3]", "c_sa[4]", "c_sa[5]", "c_sa[6]"]


def _synthetic_run(folder, eps=0.25, gdot=5.0, P0=18.0, tau0=9.0, n_frames=24, dt_frame=0.02,
                   seed=1, phi0=0.55, gradient=0.0):
    Lx, W, H0 = 10 * D, 12 * D, 20 * D
    rng = np.random.default_rng(seed)
    n = int(phi0 * Lx * W * H0 / (math.pi / 6 * D**3))
    # heights with a number density falling linearly upwards, (1 + gradient (1/2 - z/H0)) / H0
    u = rng.uniform(0, 1, n)
    if gradient:
        a, b = 1 + gradient / 2, -gradient          # density a + b x on x = z/H0 in [0, 1]
        x = (-a + np.sqrt(a * a + 2 * b * u)) / b
    else:
        x = u
    base0 = np.column_stack([rng.uniform(0, Lx, n), rng.uniform(0, W, n), x * H0])
    nb = 400
    base = np.column_stack([rng.uniform(0, Lx, nb), rng.uniform(0, W, nb), np.full(nb, -D / 2)])
    post = folder / "post"
    post.mkdir(parents=True)
    dt_dem = 1e-5
    nout = int(round(dt_frame / dt_dem))
    t_first = 0.01
    for k in range(n_frames):
        t = t_first + k * dt_frame
        s = 1.0 + eps * t
        z = base0[:, 2] * s
        x0 = base0[:, 2] / H0
        dens = n * (1 + gradient * (0.5 - x0)) / (Lx * W * H0 * s)   # grains per volume, at each grain
        vel = np.column_stack([gdot * z, np.zeros(n), eps * z / s])
        S = np.zeros((n, 6))
        S[:, 2] = -P0 / dens                            # sigma_zz = P0 (to the sampling noise)
        S[:, 4] = tau0 / dens                           # tau = -sigma_xz = tau0
        rows = []
        for i in range(n):
            rows.append([i + 1, 1, D / 2, M, base0[i, 0], base0[i, 1], z[i], *vel[i], *S[i]])
        for j in range(nb):
            rows.append([n + j + 1, 2, D / 2, M, *base[j], 0, 0, 0, 0, 0, 0, 0, 0, 0])
        step = 1000 + k * nout
        with open(post / f"grains_{step}.dump", "w") as fh:
            fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(rows)}\n")
            fh.write(f"ITEM: BOX BOUNDS pp pp fm\n0 {Lx!r}\n0 {W!r}\n{-D!r} {3 * H0!r}\n")
            fh.write("ITEM: ATOMS " + " ".join(COLS) + "\n")
            np.savetxt(fh, np.array(rows, dtype=float), fmt="%.10g")
    scene = {"geometry": "incline", "incline": {"angle_deg": 27, "length": Lx, "width": W, "depth": H0},
             "grains": {"diameter": D, "density": 2500.0},
             "fluid": {"name": "liquid", "density": 1010.0, "viscosity": ETA}}
    (folder / "scene.yaml").write_text(yaml.safe_dump(scene))
    (folder / "setup.json").write_text(json.dumps({"d_mean": D, "dt": dt_dem, "sample_start": t_first}))
    return {"eps": eps, "gdot": gdot, "P0": P0, "tau0": tau0}


def test_transient_points_recover_an_affine_dilation(tmp_path):
    """tan psi, mu and the shear rate in J of a layer dilating at a known rate, within 2 %, 1 %
    and 2 %, in a layer whose phi falls by 40 % from base to top.

    Tolerances: the centred difference of phi0/(1 + e t) over two blocks has a relative error
    (e Dt)^2 / 3 ~ 3e-4, and a material band's phi is exact for an affine stretch whatever the
    configuration's phi(z); what is left is the kernel's (1 d) smoothing of the gradient at the
    edges of the 4 d bands, 1-2 %.  A band at fixed heights would see the stretch carry the
    gradient past it: its rate would be off by z (dphi/dz)/phi, 7-36 % across these bands.  mu is a
    ratio of two stresses that both scale with the local number density (P alone follows the
    band's number density, whose sampling noise is 1/sqrt(~600 points per band) ~ 4 %, so J is
    checked through the shear rate it carries, J P / eta, against the imposed one)."""
    prm = _synthetic_run(tmp_path / "run", gradient=0.4)
    pts = transient_points(tmp_path / "run", frames_per_block=4)
    assert pts["block"].nunique() == 6 and pts["band"].nunique() >= 2
    inner = pts.dropna(subset=["tan_psi"])
    assert len(inner) >= 8
    exact = prm["eps"] / ((1 + prm["eps"] * inner["t"]) * prm["gdot"])
    np.testing.assert_allclose(inner["tan_psi"], exact, rtol=0.02)
    np.testing.assert_allclose(pts["mu"], prm["tau0"] / prm["P0"], rtol=0.01)
    np.testing.assert_allclose(pts["J"] * pts["P"] / ETA, prm["gdot"], rtol=0.02)   # gamma_dot
    assert pts["tan_psi"].isna().sum() == 2 * pts["band"].nunique()     # first and last blocks


def test_transient_points_need_three_blocks(tmp_path):
    _synthetic_run(tmp_path / "run", n_frames=8)
    with pytest.raises(ValueError, match="at least 3"):
        transient_points(tmp_path / "run", frames_per_block=4)


def test_fit_k_recovers_k_and_covers_it():
    """K from points on tan psi = K (phi - phi_eq(J)) with noise shared within each time block
    (as a block's rate shares its neighbours' phi): the true K lies within 3 bootstrap standard
    errors, with phi_m held and fitted, and the error shrinks as the noise does."""
    rng = np.random.default_rng(4)
    K, phi_m = 4.0, 0.585
    n_runs, n_blocks, per = 2, 12, 4
    J = 10 ** rng.uniform(-3.5, -2, n_runs * n_blocks * per)
    phi = phi_of_J(J, phi_m) + rng.uniform(-0.03, 0.03, J.size)
    block = [f"run{r}:{b}" for r in range(n_runs) for b in range(n_blocks) for _ in range(per)]
    errs = []
    for noise in (0.02, 0.005):
        shared = np.repeat(noise * rng.standard_normal(n_runs * n_blocks), per)
        t = K * (phi - phi_of_J(J, phi_m)) + shared + 0.3 * noise * rng.standard_normal(J.size)
        pts = pd.DataFrame({"block": block, "J": J, "phi": phi, "tan_psi": t})
        out = fit_k(pts, phi_m, n_boot=300)
        assert abs(out["K"] - K) < 3 * out["K_std"], out
        assert out["K_low"] < out["K"] < out["K_high"] and out["n_failed"] == 0
        assert set(out["K_per_run"]) == {"run0", "run1"}
        joint = fit_k(pts, None, n_boot=300)
        assert abs(joint["K"] - K) < 3 * joint["K_std"] and abs(joint["phi_m"] - phi_m) < 3 * joint["phi_m_std"]
        errs.append(out["K_std"])
    assert errs[1] < 0.5 * errs[0]


def test_fit_k_refuses_too_few_points():
    pts = pd.DataFrame({"block": [0, 1], "J": [1e-3, 2e-3], "phi": [0.56, 0.57], "tan_psi": [0.01, 0.02]})
    with pytest.raises(ValueError, match="at least 3"):
        fit_k(pts, 0.585)


def test_the_command_line_writes_k_points_and_figure(tmp_path):
    """``python -m analysis.dilatancy``: the points, the result and the figure of two transients
    (one dilating, one compacting), and exit code 2 with one line for a folder without dumps."""
    from analysis.dilatancy import main
    folders = []
    for name, eps, phi0 in (("dense", 0.1, 0.60), ("loose", -0.1, 0.50)):
        _synthetic_run(tmp_path / name, eps=eps, n_frames=16, phi0=phi0)
        folders.append(str(tmp_path / name))
    out = tmp_path / "k.json"
    assert main([*folders, "--out", str(out), "--frames-per-block", "4"]) == 0
    res = json.loads(out.read_text())
    # the denser layer dilates, the looser compacts: K > 0 (phi_m fitted between them)
    assert res["phi_eq_from"] == "phi_m fitted with K" and res["n_points"] >= 8 and res["K"] > 0
    assert 0.50 < res["phi_m"] < 0.60
    pts = pd.read_csv(tmp_path / "k.csv")
    # the dilating layer's tan psi is positive, the compacting one's negative
    assert (pts[pts["block"].str.startswith("dense")]["tan_psi"].dropna() > 0).all()
    assert (pts[pts["block"].str.startswith("loose")]["tan_psi"].dropna() < 0).all()
    assert (tmp_path / "k.png").stat().st_size > 1000
    assert main([str(tmp_path / "nowhere"), "--out", str(out)]) == 2
    assert main([*folders, "--out", str(out), "--closure", str(tmp_path / "no.yaml")]) == 2
    assert main([*folders, "--out", str(out), "--frames-per-block", "0"]) == 2
