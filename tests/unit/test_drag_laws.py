"""The Python drag laws the CFD-DEM checks predict from (slumpcore.formulas), read against their
papers, and the case writer's imposed fluid acceleration."""
from __future__ import annotations

import math

import numpy as np
import pytest

from slumpcore import di_felice_drag_coefficient, di_felice_voidage_exponent, schiller_naumann_drag

D, RHO_F, ETA = 225e-6, 1010.0, 12.1e-3


def test_di_felice_voidage_exponent_is_the_papers():
    # Di Felice 1994: chi = 3.7 at low and high Re, its minimum 3.7 - 0.65 = 3.05 at log10 Re = 1.5
    assert di_felice_voidage_exponent(10**1.5) == pytest.approx(3.05, abs=1e-12)
    assert di_felice_voidage_exponent(1e-6) == pytest.approx(3.7, abs=1e-9)
    assert di_felice_voidage_exponent(1e6) == pytest.approx(3.7, abs=1e-4)   # 3.7 - 3e-5
    assert di_felice_voidage_exponent(0.0) == 3.7


def test_di_felice_alone_is_dallavalles_single_sphere_drag():
    # eps = 1: f = C_D0 rho U^2/2 pi d^2/4 with C_D0 = (0.63 + 4.8/sqrt(Re))^2; within 15 % of
    # Schiller-Naumann over 0.01 < Re < 100 (two fits of the same standard drag curve:
    # Dallavalle's Stokes limit is 23.04/Re against 24/Re, and it runs 11-13 % above
    # Schiller-Naumann at Re = 10-100)
    for re in (0.01, 0.1, 1.0, 10.0, 100.0):
        u = re * ETA / (RHO_F * D)
        f = di_felice_drag_coefficient(1.0, u, D, RHO_F, ETA) * u
        cd0 = (0.63 + 4.8 / math.sqrt(re)) ** 2
        assert f == pytest.approx(cd0 * 0.5 * RHO_F * u * u * math.pi * D * D / 4, rel=1e-12)
        assert f == pytest.approx(schiller_naumann_drag(D, u, RHO_F, ETA), rel=0.15)


def test_di_felice_eps_convention_is_the_superficial_velocitys():
    # The paper's force uses the superficial slip U = eps u_r in C_D0, Re and U^2; with the
    # interstitial slip u_r, beta = f/u_r = (pi/8) eta d eps^(1-chi) (0.63 sqrt(Re) + 4.8)^2,
    # the closed form slumpCfdDemFoam's DiFelice.C evaluates.  Its Stokes limit (Re -> 0) is
    # 2.88 pi eta d eps^(-2.7), reached continuously.
    for eps in (0.4, 0.6, 0.9):
        for u_r in (1e-6, 1e-3, 0.1):
            re = RHO_F * D * eps * u_r / ETA
            chi = di_felice_voidage_exponent(re)
            closed = math.pi / 8 * ETA * D * eps ** (1 - chi) * (0.63 * math.sqrt(re) + 4.8) ** 2
            assert di_felice_drag_coefficient(eps, u_r, D, RHO_F, ETA) == pytest.approx(closed, rel=1e-12)
        stokes = 2.88 * math.pi * ETA * D * eps**-2.7
        assert di_felice_drag_coefficient(eps, 0.0, D, RHO_F, ETA) == pytest.approx(stokes, rel=1e-12)
        assert di_felice_drag_coefficient(eps, 1e-12, D, RHO_F, ETA) == pytest.approx(stokes, rel=1e-4)


def _coupling_text(tmp_path, name, **kw) -> str:
    from slumplab.backends.cfddem_case import CaseSpec, lattice_grains, write_case

    grains = lattice_grains((0, 0, 0), (4e-3, 4e-3, 4e-3), 1e-3, 2e-3)
    spec = CaseSpec(lo=(0, 0, 0), hi=(4e-3, 4e-3, 4e-3), cells=(2, 2, 2), grains=grains, **kw)
    return (write_case(tmp_path / name, spec) / "constant" / "couplingProperties").read_text()


def test_fluid_acceleration_is_written_only_when_set(tmp_path):
    default = _coupling_text(tmp_path, "default")
    assert "fluidAcceleration" not in default
    assert _coupling_text(tmp_path, "zero", fluid_acceleration=(0.0, 0.0, 0.0)) == default
    text = _coupling_text(tmp_path, "set", fluid_acceleration=(1.5, 0.0, -2.0))
    assert "fluidAcceleration" in text
    entry = next(ln for ln in text.splitlines() if ln.strip().startswith("fluidAcceleration"))
    vals = np.array(entry.split("(", 1)[1].split(")")[0].split(), float)
    assert np.array_equal(vals, [1.5, 0.0, -2.0])
    with pytest.raises(ValueError, match="fluid_acceleration"):
        _coupling_text(tmp_path, "bad", fluid_acceleration=(1.0, 0.0))
