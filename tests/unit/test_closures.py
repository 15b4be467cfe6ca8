"""The closure laws and the closure file (analysis.closures): inverse and Bagnold solution of
mu(I), the versioned file written and read back to the bit, the committed version-0 files, and
the errors that name the file and the key."""
from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.closures import (DRY_PARAMS, I_of_mu, bagnold_flux, bagnold_profile, mu_of_I,
                               phi_of_I, read_closure, write_closure)
from slumpcore import G

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "docs" / "data"
JOP = (0.382, 0.643, 0.279)         # mu_s, mu_2, I0 (Jop et al. 2006 glass beads)


# ---- laws ---------------------------------------------------------------------------------------
def test_I_of_mu_inverts_mu_of_I():
    I = np.geomspace(1e-4, 10.0, 50)
    assert I_of_mu(mu_of_I(I, *JOP), *JOP) == pytest.approx(I, rel=1e-9)
    assert isinstance(I_of_mu(0.5, *JOP), float)
    assert mu_of_I(0.0, *JOP) == JOP[0] and phi_of_I(0.5, 0.6, 0.2) == pytest.approx(0.5)
    for mu in (JOP[0], JOP[1], 0.1, 0.9):
        with pytest.raises(ValueError, match="outside"):
            I_of_mu(mu, *JOP)
    with pytest.raises(ValueError, match="outside"):
        I_of_mu([0.5, 0.9], *JOP)


def test_bagnold_solution():
    h, theta, d, phi = 0.02, 25.0, 0.002, 0.58
    z = np.linspace(0.0, h, 20001)
    u = bagnold_profile(z, h, theta, *JOP, d, phi)
    assert u[0] == 0.0 and np.all(np.diff(u) > 0)
    # the shear rate is I sqrt(p / rho_s) / d with p = phi rho_s g cos(theta) (h - z) and
    # I = I(tan theta) uniform
    I = I_of_mu(math.tan(math.radians(theta)), *JOP)
    gd = np.gradient(u, z)
    want = I / d * np.sqrt(phi * G * math.cos(math.radians(theta)) * (h - z))
    assert gd[100:-100] == pytest.approx(want[100:-100], rel=1e-4)
    # the flux is the integral of the profile
    q = float(np.sum(0.5 * (u[1:] + u[:-1]) * np.diff(z)))
    assert bagnold_flux(h, theta, *JOP, d, phi) == pytest.approx(q, rel=1e-8)
    assert bagnold_profile(2 * h, h, theta, *JOP, d, phi) == bagnold_profile(h, h, theta, *JOP, d, phi)
    with pytest.raises(ValueError, match="outside"):
        bagnold_flux(h, 15.0, *JOP, d, phi)          # tan 15 deg < mu_s: no steady flow


def test_bagnold_matches_the_continuum_engine_to_the_bit():
    cont = pytest.importorskip("slumplab.continuum")
    if not hasattr(cont, "bagnold_profile"):
        pytest.skip("slumplab.continuum.bagnold_profile removed (analysis.closures has it)")
    rh = cont.Rheology(mu_s=JOP[0], mu_2=JOP[1], I0=JOP[2], d=0.002, rho_s=2500.0, phi=0.6)
    z = np.linspace(0, 0.03, 31)
    for theta in (22.0, 26.0):
        assert np.array_equal(bagnold_profile(z, 0.03, theta, *JOP, 0.002, 0.6),
                              cont.bagnold_profile(z, 0.03, theta, rh))
        assert bagnold_flux(0.03, theta, *JOP, 0.002, 0.6) == cont.bagnold_flux(0.03, theta, rh)


# ---- the closure file ---------------------------------------------------------------------------
def _dry_entry():
    # values that have no short decimal form, numpy scalars among them
    return {"closure": "mu(I) ...", "mu_s": {"value": np.float64(0.1) + 0.2, "std": 1 / 3},
            "mu_2": {"value": 2 / 3, "std": np.float64(1e-17)}, "I0": {"value": math.pi / 10, "std": 0.0},
            "phi_max": {"value": math.sqrt(0.35), "std": 1e-3}, "b": 0.15843759282933673,
            "runs": [{"run": "runs/a", "angle_deg": np.float64(22.0), "bagnold_r2": None}],
            "angles_deg": (22.0, 24.0)}


def test_dry_round_trip_is_exact(tmp_path):
    path = tmp_path / "closure.yaml"
    entry = _dry_entry()
    assert write_closure(path, "dry", entry) == path
    got = read_closure(path, require=DRY_PARAMS)
    want = {"mu_s": 0.1 + 0.2, "mu_2": 2 / 3, "I0": math.pi / 10, "phi_max": math.sqrt(0.35),
            "b": 0.15843759282933673}
    assert {k: got[k] for k in DRY_PARAMS} == want            # the same floats, to the bit
    assert got["source"] == str(path) and got["kind"] == "dry"
    doc = yaml.safe_load(path.read_text())
    assert list(doc)[:4] == ["schema", "version", "kind", "closure"]
    assert (doc["schema"], doc["version"], doc["kind"]) == ("slumplab-closure", 1, "dry")
    assert doc["angles_deg"] == [22.0, 24.0] and doc["runs"][0]["bagnold_r2"] is None


#: the dry closure as committed before version 1 (make calibrate now writes version 1)
V0_DRY = Path(__file__).resolve().parents[1] / "data" / "closure_incline_v0.yaml"


@pytest.mark.parametrize("path", [V0_DRY, DATA / "closure_immersed.yaml"], ids=["dry", "immersed"])
def test_version_0_files_read(path):
    name = path.name
    raw = yaml.safe_load(path.read_text())
    assert "version" not in raw                               # written before version 1
    dry = read_closure(path, require=DRY_PARAMS, kind="dry")
    assert {k: dry[k] for k in DRY_PARAMS} == {k: raw[k]["value"] for k in DRY_PARAMS}
    if name == "closure_immersed.yaml":
        imm = read_closure(path)                              # its kind: it has an immersed entry
        assert imm["kind"] == "immersed" and imm["contact_only"] is True
        for k in ("mu_1", "mu_2", "J0", "phi_m", "K"):
            assert imm[k] == raw["immersed"][k]["value"]
        assert imm["mu_1"] == pytest.approx(0.347109)
    else:
        assert read_closure(path)["kind"] == "dry"
        with pytest.raises(ValueError, match=f"{name}: no 'immersed' closure entry"):
            read_closure(path, kind="immersed")


@pytest.mark.parametrize("name", ["closure_incline.yaml", "closure_incline_invariant.yaml"])
def test_committed_dry_closures_are_version_1_with_provenance(name):
    """make calibrate writes them: version 1, the grains and base they were measured on."""
    raw = yaml.safe_load((DATA / name).read_text())
    assert (raw["schema"], raw["version"], raw["kind"]) == ("slumplab-closure", 1, "dry")
    assert {"friction", "rolling_friction", "restitution", "size_spread"} <= set(raw["grains"])
    assert raw["provenance"]["command"].startswith("python -m analysis fit")
    dry = read_closure(DATA / name, require=DRY_PARAMS)
    assert {k: dry[k] for k in DRY_PARAMS} == {k: raw[k]["value"] for k in DRY_PARAMS}


def test_immersed_entry_keeps_the_dry_closure_it_is_written_over(tmp_path):
    path = tmp_path / "closure.yaml"
    shutil.copy(DATA / "closure_incline_invariant.yaml", path)
    before = read_closure(path, require=DRY_PARAMS, kind="dry")
    entry = {"closure": "mu(J) ...", "mu_1": {"value": 0.347109, "std": 0.0, "ci": [0.347109, 0.347109]},
             "mu_2": {"value": 0.1 + 0.475, "std": 0.02, "ci": [0.55, 0.6]},
             "J0": {"value": 2.0531951038464673e-3, "std": 5e-4, "ci": [1e-3, 3e-3]},
             "phi_m": {"value": 0.5940894871128769, "std": 1e-3, "ci": [0.59, 0.6]},
             "K": {"value": -1 / 7, "std": 0.5, "ci": [-1.0, 1.0]}, "contact_only": True}
    write_closure(path, "immersed", entry)
    after = read_closure(path, require=DRY_PARAMS, kind="dry")
    assert {k: after[k] for k in DRY_PARAMS} == {k: before[k] for k in DRY_PARAMS}
    imm = read_closure(path)
    assert imm["kind"] == "immersed" and imm["K"] == -1 / 7 and imm["mu_2"] == 0.1 + 0.475
    assert imm["contact_only"] is True
    doc = yaml.safe_load(path.read_text())
    assert doc["kind"] == "immersed" and doc["version"] == 1 and list(doc)[-1] == "immersed"
    assert list(doc).count("schema") == 1
    # written again: one entry, the same file otherwise
    text = path.read_text()
    write_closure(path, "immersed", entry)
    assert path.read_text() == text


def test_missing_key_names_the_file_and_the_key(tmp_path):
    path = tmp_path / "partial.yaml"
    path.write_text("mu_s: {value: 0.3}\nmu_2: {value: 0.7}\nI0: 0.3\n")
    assert read_closure(path)["I0"] == 0.3                    # plain numbers are values too
    with pytest.raises(ValueError, match=r"partial\.yaml: dry closure key 'phi_max' missing"):
        read_closure(path, require=DRY_PARAMS)
    path.write_text("mu_s: {value: 0.3}\n")
    with pytest.raises(ValueError, match=r"partial\.yaml: dry closure key 'mu_2' missing"):
        read_closure(path)
    with pytest.raises(FileNotFoundError):
        read_closure(tmp_path / "none.yaml")


@pytest.mark.parametrize("text, match", [
    ("schema: slumplab-closure\nversion: 2\nkind: dry\nmu_s: 0.3\n", "version 2"),
    ("schema: other\nversion: 1\nkind: dry\n", "schema 'other'"),
    ("schema: slumplab-closure\nversion: 1\nkind: wet\n", "kind 'wet'"),
    ("- 1\n- 2\n", "not a closure file"),
])
def test_bad_files_are_refused(tmp_path, text, match):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        read_closure(path)


def test_writer_refuses_an_incomplete_closure(tmp_path):
    with pytest.raises(ValueError, match="'I0' missing or not finite"):
        write_closure(tmp_path / "c.yaml", "dry", {"mu_s": 0.3, "mu_2": 0.7, "I0": float("nan")})
    with pytest.raises(ValueError, match="'K' missing"):
        write_closure(tmp_path / "c.yaml", "immersed", {"mu_1": 0.3, "mu_2": 0.7, "J0": 0.01, "phi_m": 0.59})
    with pytest.raises(ValueError, match="kind"):
        write_closure(tmp_path / "c.yaml", "wet", {})
    assert not (tmp_path / "c.yaml").exists()
