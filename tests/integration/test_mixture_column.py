"""The submerged mixture–Darcy solver (slumpMixtureFoam, continuum_reference/mixture_solver) on a
1-D column of Rondon et al. 2011's grains and liquid, against exact answers (criteria of
docs/submerged-continuum.md, fixed before the runs):

* hydrostatic rest: the buoyant weight on the contacts, p_s = φ (ρs − ρf) g (h − z), within 2 %
  below the bed's top two cells; |p_e| below 1 % of the basal p_s; the mixture at rest;
* Terzaghi consolidation of a bed loaded undrained by its own weight: the basal excess pore
  pressure against the series 2 γ' h Σ exp(−M² T)/M² (drained top, impermeable base) within
  5 % of its initial value at T = 0.05, 0.2 and 0.5;
* hindered settling of a suspension (φ0 0.2, the Stokes limit of the CFD-DEM engine's Di Felice
  drag): the top front (φ = φ0/2) falls at (18/17.28) v_t (1 − φ0)^4.7 within 5 %;
* steady immersed flow down an incline (Cassar et al. 2005): J = J_θ from μ(J) + J = tan θ (the
  liquid's own viscosity is the + J) and u(z) = J_θ φ Δρ g cos θ (h z − z²/2)/η_f, within 3 % at
  the top cell.

40 cells; each run takes seconds.
"""
from __future__ import annotations

import math
from pathlib import Path

from scipy.optimize import brentq

import numpy as np
import pytest

from analysis import foam
from slumpcore import G
from slumplab.backends import openfoam
from slumplab.engines import submerged_continuum as sub

REPO = Path(__file__).resolve().parents[2]
MARKER = REPO / "build" / "openfoam-src" / ".slumplab-setup-done"
PHI0 = 0.6
BED = 0.02          # bed height [m]
COLUMN = 0.04       # liquid column [m]
CELLS = 40


@pytest.fixture(scope="module")
def solver() -> Path:
    if not MARKER.is_file():
        pytest.fail("OpenFOAM build setup missing: run `make setup`", pytrace=False)
    openfoam.build_solvers(timeout=1800)
    assert sub.solver_path().is_file()
    return sub.solver_path()


def _run(case: Path) -> None:
    rc, log, _ = sub.run_solver(case)
    assert rc == 0, log[-2000:]


def _fields(case: Path, t: float) -> dict:
    times = dict(foam.time_dirs(case))
    folder = times[min(times, key=lambda s: abs(s - t))]
    C = foam.read_centres(case)[0]
    out = {"z": C[:, 2]}
    for name in ("p_contact", "p_excess", "alpha.solid"):
        out[name] = foam.read_field(folder / name)
    out["U"] = foam.read_field(folder / "U")
    return out


def _assert_buoyant_weight(f: dict, mp: sub.MixtureProperties, when: str) -> None:
    """Hydrostatic rest: p_s = phi0 (rho_s - rho_f) g (h - z) within 2 % below the bed's top two
    cells, and |p_e| below 1 % of the basal p_s."""
    inside = f["z"] < BED - 2 * COLUMN / CELLS
    expected = PHI0 * (mp.rho_s - mp.rho_f) * G * (BED - f["z"])
    rel = np.abs(f["p_contact"][inside] / expected[inside] - 1)
    assert rel.max() < 0.02, f"p_s off the buoyant weight by {rel.max():.3%} {when}"
    assert np.abs(f["p_excess"]).max() < 0.01 * expected[0]


@pytest.mark.parametrize("coupling", ["piso", "projection"])
def test_hydrostatic_rest_puts_the_buoyant_weight_on_the_contacts(solver, tmp_path, coupling):
    mp = sub.MixtureProperties(compressibility=1e-6)
    case = sub.write_column_case(tmp_path / "rest", mp, COLUMN, BED, PHI0, CELLS,
                                 end_time=0.2, write_interval=0.1, pressure_coupling=coupling)
    _run(case)
    f = _fields(case, 0.2)
    dz = COLUMN / CELLS
    _assert_buoyant_weight(f, mp, "at 0.2 s")
    assert np.abs(f["U"]).max() < 1e-6
    # no contacts in the clear liquid
    assert np.all(f["p_contact"][f["z"] > BED + dz] == 0)


def test_the_projection_starts_from_the_buoyant_weight(solver, tmp_path):
    """hydrostaticStart.H (written with the projection): after the first step of 10^-4 s the
    contacts already carry the buoyant weight, within the rest test's 2 % below the top two cells,
    and the excess pore pressure is below 1 % of the basal contact pressure.  From p_rgh = 0 the
    first step's splitting error left the liquid moving for seconds (docs/submerged-continuum.md,
    "The projection on the mixture")."""
    mp = sub.MixtureProperties(compressibility=1e-6)
    case = sub.write_column_case(tmp_path / "start", mp, COLUMN, BED, PHI0, CELLS, end_time=1e-4,
                                 write_interval=1e-4, pressure_coupling="projection")
    _run(case)
    _assert_buoyant_weight(_fields(case, 1e-4), mp, "after one step")


def _terzaghi_base(T: float, depth_fraction: float, terms: int = 200) -> float:
    """Excess pore pressure over γ' h at the depth fraction Z (from the drained top) of a layer
    loaded by its own weight, impermeable base: 2 Σ (−1)^m sin(M Z) exp(−M² T)/M²."""
    m = np.arange(terms)
    M = (2 * m + 1) * math.pi / 2
    return float(np.sum(2 * (-1.0) ** m * np.sin(M * depth_fraction) * np.exp(-M ** 2 * T) / M ** 2))


@pytest.mark.parametrize("drag, phi0, coupling", [(None, PHI0, "piso"), ("DiFeliceBeetstra", 0.52, "piso"),
                                                  (None, PHI0, "projection")])
def test_self_weight_consolidation_follows_terzaghi(solver, tmp_path, drag, phi0, coupling):
    """Terzaghi's time scale h^2 eta m_v / k uses the permeability's formula (Python); the
    solver's own k (C++) must give the same decay.  The second case is the CFD-DEM blend's
    permeability inside its window (phi 0.52: Beetstra's weight 0.35), so both laws count.  The
    third is the first on the incremental projection, with the same tolerance."""
    perm = {} if drag is None else {"permeability": dict(sub.PERMEABILITY_OF_DRAG[drag])}
    probe = sub.MixtureProperties(**perm)
    k_eta = probe.permeability_over_viscosity(phi0)
    t_c = 1.0                                  # h^2 eta m_v / k, the consolidation time
    mp = sub.MixtureProperties(compressibility=t_c * k_eta / BED ** 2, initial_excess="undrained", **perm)
    case = sub.write_column_case(tmp_path / "terzaghi", mp, COLUMN, BED, phi0, CELLS,
                                 end_time=0.5, write_interval=0.05, max_dt=4e-3, pressure_coupling=coupling)
    _run(case)
    # the solver's own k/eta (its written kByEta) in the bed is the Python formula's at the written
    # phi: to 1e-4 (the fields carry 8 digits, and phi moves by less than that within the last
    # step of this slow consolidation); the blend differs from either law by 20 % at phi 0.52
    f = _fields(case, 0.5)
    inside = f["z"] < BED - 2 * COLUMN / CELLS
    k_solver = foam.read_field(foam.time_dirs(case)[-1][1] / "kByEta")[inside]
    k_formula = np.array([mp.permeability_over_viscosity(float(a)) for a in f["alpha.solid"][inside]])
    assert np.allclose(k_solver, k_formula, rtol=1e-4), np.max(np.abs(k_solver / k_formula - 1))
    gamma_h = phi0 * (mp.rho_s - mp.rho_f) * G * BED
    dz = COLUMN / CELLS
    z_base = dz / 2
    for T in (0.05, 0.2, 0.5):
        f = _fields(case, T * t_c)
        expected = gamma_h * _terzaghi_base(T, 1 - z_base / BED)
        got = f["p_excess"][0]
        assert abs(got - expected) < 0.05 * gamma_h, \
            f"T = {T}: basal p_e {got:.2f} Pa against Terzaghi {expected:.2f} Pa (γ'h {gamma_h:.1f} Pa)"


def test_suspension_front_settles_at_the_richardson_zaki_speed_of_the_drag_law(solver, tmp_path):
    phi0 = 0.2
    mp = sub.MixtureProperties(permeability={"model": "DiFelice", "chi": 3.7})
    case = sub.write_column_case(tmp_path / "settling", mp, COLUMN, 0.03, phi0, CELLS,
                                 end_time=3.0, write_interval=0.5, max_dt=0.01)
    _run(case)

    def front(t: float) -> float:
        f = _fields(case, t)
        a, z = f["alpha.solid"], f["z"]
        i = int(np.where(a > phi0 / 2)[0].max())
        return float(z[i] + (a[i] - phi0 / 2) / (a[i] - a[i + 1]) * (z[i + 1] - z[i]))

    times = np.array([1.0, 1.5, 2.0, 2.5, 3.0])      # after the first 1 s, the front's start
    speed = -np.polyfit(times, [front(t) for t in times], 1)[0]
    v_t = mp.d ** 2 * (mp.rho_s - mp.rho_f) * G / (18 * mp.eta_f)
    expected = 18 / 17.28 * v_t * (1 - phi0) ** 4.7
    assert abs(speed / expected - 1) < 0.05, f"front {speed * 1e3:.4f} mm/s, expected {expected * 1e3:.4f} mm/s"


COUPLED_UNDER_LIQUID = pytest.mark.xfail(
    strict=True, reason="coupled consolidation sheds the layer's surface into the liquid above "
    "(its loading term), +5.9 % at 1.5 s (docs/submerged-continuum.md, 'Stability on fine meshes')")


@pytest.mark.parametrize("cells, liquid_above, consolidation, correctors",
                         [(CELLS, 0.0, "coupled", 6),
                          pytest.param(CELLS, 0.005, "coupled", 6, marks=COUPLED_UNDER_LIQUID),
                          (CELLS, 0.005, "uncoupled", 6),
                          (2 * CELLS, 0.0, "uncoupled", 12), (2 * CELLS, 0.005, "uncoupled", 12),
                          (CELLS, 0.0, "coupled", "projection"),
                          (CELLS, 0.005, "coupled", "projection"),
                          (2 * CELLS, 0.005, "uncoupled", "projection")])
def test_steady_immersed_incline_has_the_viscous_mu_j_profile(solver, tmp_path, cells, liquid_above,
                                                              consolidation, correctors):
    """With or without a clear liquid layer above the grains (its shear on the layer is small:
    η_f against the layer's η_f/J).  On 80 cells 3 x 6 pressure correctors are not enough (the
    pressure noise they leave diverges through the coupled loading term, and at times without
    it): 3 x 12 (docs/submerged-continuum.md, "Stability on fine meshes").  The uncoupled
    consolidation is exact for this uniform layer.  The liquid above is spun up by the layer
    over 4 h_l^2/(pi^2 nu) = 0.85 s, and until then it holds the layer back (-4 % at 0.5 s, on
    40 and 80 cells alike): with it the check is at 1.5 s.  ``correctors: projection`` is the
    incremental projection (1 x 1), on the 80-cell case that PISO needs 3 x 12 for, with the
    same tolerances."""
    theta, depth, phi0 = 25.0, 0.005, 0.58
    mp = sub.MixtureProperties(mu1=0.32, mu2=0.7, J0=0.005, K=0.0, consolidation=consolidation)
    end = 0.5 if liquid_above == 0 else 1.5
    case = sub.write_incline_case(tmp_path / "incline", mp, theta, depth, phi0, cells,
                                  end_time=end, write_interval=0.25, liquid_above=liquid_above,
                                  **({"outer": 1, "correctors": 1, "pressure_coupling": "projection"}
                                     if correctors == "projection" else {"correctors": correctors}))
    _run(case)
    f = _fields(case, end)
    th = math.radians(theta)
    J = brentq(lambda j: mp.mu1 + (mp.mu2 - mp.mu1) / (1 + mp.J0 / j) + j - math.tan(th), 1e-9, 1.0)
    z = f["z"][:cells]
    u = J * phi0 * (mp.rho_s - mp.rho_f) * G * math.cos(th) * (depth * z - z ** 2 / 2) / mp.eta_f
    top = cells - 1
    assert abs(f["U"][top, 0] / u[top] - 1) < 0.03, \
        f"surface speed {f['U'][top, 0]:.5f} against {u[top]:.5f} m/s"
    # the contact pressure is the buoyant weight normal to the slope: below the surface cell
    # without liquid above; in the bottom half with it (added after the run: the surface there
    # spreads by about a cell, and p_s is 5-28 % off in the top three cells, docs)
    expected_ps = phi0 * (mp.rho_s - mp.rho_f) * G * math.cos(th) * (depth - z)
    checked = slice(0, top) if liquid_above == 0 else slice(0, cells // 2)
    assert np.allclose(f["p_contact"][checked], expected_ps[checked], rtol=0.01)
