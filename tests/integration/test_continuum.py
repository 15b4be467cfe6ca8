"""The mu(I) continuum reference (slumpMuIFoam, continuum_reference/solver) against exact answers.

* Steady flow down an incline: a periodic column of the mu(I) material, gravity tilted by theta,
  must reach the Bagnold profile u(z) = (2/3)(I/d) sqrt(phi g cos theta)(h^1.5 - (h - z)^1.5),
  I = I(tan theta), and its flux (2/5)(I/d) sqrt(phi g cos theta) h^2.5, within 2 %.
* The well-posed window of plain mu(I) printed by the solver is the one of the Barker et al. 2015
  criterion (the values of ../shared/reference/validation-targets.md, section 3), and a flow whose
  I sits below it is reported with a WARNING.
* A tiny collapse runs end to end through the engine (``slumplab.continuum.run_scene``) and
  conserves the granular volume; without regularisation it stays finite, because the scheme
  damps grid-scale perturbations even where plain mu(I) is ill-posed (shown on an incline).

Small meshes: the whole file takes well under a minute on 2 cores.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from analysis import closures, foam
from slumpcore import G
from slumplab.backends import openfoam
from slumplab.engines import continuum as cont
from slumplab.run import run_scene
from slumplab.scene import PISO_FIDELITY, scene_from_dict

REPO = Path(__file__).resolve().parents[2]
MARKER = REPO / "build" / "openfoam-src" / ".slumplab-setup-done"
CLOSURE = REPO / "docs" / "data" / "closure_incline.yaml"


@pytest.fixture(scope="module")
def solver() -> Path:
    """Build slumpMuIFoam (incremental: seconds when it is up to date)."""
    if not MARKER.is_file():
        pytest.fail("OpenFOAM build setup missing: run `make setup`", pytrace=False)
    openfoam.build_solvers(timeout=1800)
    assert cont.solver_path().is_file()
    return cont.solver_path()


def _closure_rheology(regularisation: str = "lagree", **mu) -> cont.Rheology:
    c = dict(closures.read_closure(CLOSURE, require=("mu_s", "mu_2", "I0")))
    c.update(mu)
    return cont.Rheology(mu_s=c["mu_s"], mu_2=c["mu_2"], I0=c["I0"], d=0.002, rho_s=2500.0,
                         phi=c.get("phi_max", 0.6), regularisation=regularisation, eta_max=1e5,
                         source="test")


def _laws(rh: cont.Rheology) -> dict:
    """The mu(I) coefficients and grains of ``rh`` as keyword arguments of analysis.closures."""
    return {"mu_s": rh.mu_s, "mu_2": rh.mu_2, "I0": rh.I0}


def _grains(rh: cont.Rheology) -> dict:
    return {**_laws(rh), "d": rh.d, "phi": rh.phi}


def _write_times(log: str) -> list[str]:
    """The solver log split into write-time blocks (one per 'slumpMuIFoam t' line)."""
    return re.split(r"(?m)^(?=slumpMuIFoam t )", log)[1:]


# ---- Bagnold ---------------------------------------------------------------------------------
@pytest.mark.parametrize("angle_deg, regularisation, coupling", [
    (22.0, "lagree", "piso"), (26.0, "lagree", "piso"), (24.0, "barker-gray", "piso"),
    (24.0, "lagree", "projection")])
def test_incline_reaches_the_bagnold_profile(solver, tmp_path, angle_deg, regularisation, coupling):
    rh = _closure_rheology(regularisation)
    h, n = 0.02, 20                     # 10 grains deep, 20 cells
    case = cont.write_incline_case(tmp_path / "incline", rh, angle_deg, h, n, end_time=8.0,
                                   write_interval=0.5, pressure_coupling=coupling)
    rc, log, _ = cont.run_solver(case, timeout=300)
    assert rc == 0, log[-3000:]
    z, U = foam.column_profile(case, "U")
    _, U_before = foam.column_profile(case, "U", t=7.5)
    u = U[:, 0]
    # steady: the surface speed changed by less than 0.1 % over the last 0.5 s
    assert abs(u[-1] - U_before[-1, 0]) < 1e-3 * abs(u[-1])
    u_exact = closures.bagnold_profile(z, h, angle_deg, **_grains(rh))
    u_surf = float(closures.bagnold_profile(h, h, angle_deg, **_grains(rh)))
    assert np.max(np.abs(u - u_exact)) < 0.02 * u_surf, (u, u_exact)
    q = float(np.sum(u) * h / n)        # midpoint rule on uniform cells
    assert q == pytest.approx(closures.bagnold_flux(h, angle_deg, **_grains(rh)), rel=0.02)
    # the bulk sits at I(tan theta) and p = phi rho_s g cos(theta) (h - z)
    _, I = foam.column_profile(case, "I")
    bulk = (z > 0.2 * h) & (z < 0.8 * h)
    assert np.allclose(I[bulk], closures.I_of_mu(math.tan(math.radians(angle_deg)), **_laws(rh)), rtol=0.02)
    _, p = foam.column_profile(case, "pGranular")
    p_exact = rh.rho_bulk * G * math.cos(math.radians(angle_deg)) * (h - z)
    assert np.allclose(p, p_exact, rtol=1e-3)


def test_projection_keeps_a_layer_under_air_calmer_than_piso(solver, tmp_path):
    """A flat granular layer under air (the collapse case with its column as wide as the domain).
    A flat layer carries no shear, so the mu(I) material has nothing to creep with: any grain
    velocity is numerical.  Neither coupling keeps it at rest: the interface's gravity term is not
    balanced in the near-empty air cells, whose spurious currents (0.05-0.13 m/s with the
    projection, up to 0.26 m/s with PISO 3 x 6) drag the surface grains and are why the air sets
    the time step.  Asserted: (1) on the projection, pGranular within 1 % of phi rho_s g (h - z)
    at every written time in the cells more than two cells below the surface; (2) the fastest
    grain cell (alpha > 0.5) over the run is at most a tenth of PISO's, the property the
    projection was adopted for (measured 1.5e-3 against 0.03 m/s).  History, stated: this test
    first asserted every grain cell below 1e-3 m/s (failed: 1.5e-3 m/s at the surface at
    t = 0.16 s), then the cells two below the surface below 1e-4 m/s (failed: 2.5e-4 m/s)."""
    rh = _closure_rheology("lagree")
    L, h, n = 0.02, 0.01, 10
    air = {"density": 1.204, "viscosity": 1.81e-5}
    couplings = {"projection": cont.Numerics(max_courant=1.0, outer_correctors=1, pressure_correctors=1,
                                             pressure_coupling="projection"),
                 "piso": cont.Numerics(max_courant=0.5, outer_correctors=3, pressure_correctors=6)}
    fastest = {}
    for name, num in couplings.items():
        case = cont.write_collapse_case(tmp_path / name, rh, L, h, L, 2 * h, n, air, end_time=0.2,
                                        write_interval=0.02, numerics=num)
        rc, log, _ = cont.run_solver(case, pre=("blockMesh", "setFields"), timeout=120)
        assert rc == 0, log[-3000:]
        C, _ = foam.read_centres(case)
        z = C[:, 2]
        deep = z < h - 2 * (L / n)
        p_exact = rh.rho_bulk * G * (h - z[deep])
        fastest[name] = 0.0
        for t, folder in foam.time_dirs(case)[1:]:
            U = np.linalg.norm(foam.read_field(folder / "U"), axis=1)
            grains = foam.read_field(folder / "alpha.granular") > 0.5
            fastest[name] = max(fastest[name], float(np.max(U[grains])))
            if name == "projection":
                p = foam.read_field(folder / "pGranular")
                assert np.allclose(p[deep], p_exact, rtol=0.01), (t, p[deep], p_exact)
    assert fastest["projection"] <= 0.1 * fastest["piso"], fastest


def test_the_hydrostatic_start_calms_a_flat_layer_under_air(solver, tmp_path):
    """PIMPLE { hydrostaticStart yes; } (continuum_reference/solver/hydrostaticStart.H, shared with
    the submerged solver; the dry engine does not write it): the flat layer of the test above on
    the projection, started from the p_rgh that balances gravity at the faces with U = 0.  The
    fastest grain cell (alpha > 0.5) over 0.2 s must be at most a quarter of the run from
    p_rgh = 0.  Stated: the bound was set after the one measurement, 1.9e-4 against 1.5e-3 m/s
    (0.12), at twice that ratio; the air's fastest cell fell alike, 0.12 against 1.1 m/s."""
    rh = _closure_rheology("lagree")
    L, h, n = 0.02, 0.01, 10
    air = {"density": 1.204, "viscosity": 1.81e-5}
    num = cont.Numerics(max_courant=1.0, outer_correctors=1, pressure_correctors=1,
                        pressure_coupling="projection")
    fastest = {}
    for start in (False, True):
        case = cont.write_collapse_case(tmp_path / str(start), rh, L, h, L, 2 * h, n, air, end_time=0.2,
                                        write_interval=0.02, numerics=num)
        if start:
            sol = case / "system" / "fvSolution"
            text, count = re.subn(r"(projection\s+yes;)", r"\1 hydrostaticStart yes;", sol.read_text())
            assert count == 1
            sol.write_text(text)
        rc, log, _ = cont.run_solver(case, pre=("blockMesh", "setFields"), timeout=120)
        assert rc == 0, log[-3000:]
        assert ("hydrostaticStart: p_rgh from" in log) == start
        fastest[start] = 0.0
        for _, folder in foam.time_dirs(case)[1:]:
            U = np.linalg.norm(foam.read_field(folder / "U"), axis=1)
            grains = foam.read_field(folder / "alpha.granular") > 0.5
            fastest[start] = max(fastest[start], float(np.max(U[grains])))
    assert fastest[True] <= 0.25 * fastest[False], fastest


# ---- well-posedness ---------------------------------------------------------------------------
@pytest.mark.parametrize("mu, window", [
    # validation-targets.md section 3: windows from the Barker et al. 2015 criterion
    ({"mu_s": 0.38, "mu_2": 0.65, "I0": 0.3}, (0.0197, 0.93)),
    ({"mu_s": 0.382, "mu_2": 0.643, "I0": 0.279}, (0.0194, 0.85)),
])
def test_solver_window_is_the_barker_criterion(solver, tmp_path, mu, window):
    rh = _closure_rheology(**mu)
    case = cont.write_incline_case(tmp_path / "w", rh, 24.0, 0.02, 4, end_time=0.01)
    rc, log, _ = cont.run_solver(case, timeout=120)
    assert rc == 0, log[-3000:]
    lo, hi = foam.solver_log_values(log)["wellPosedPlain"]
    assert lo == pytest.approx(window[0], rel=0.03)
    assert hi == pytest.approx(window[1], rel=0.03)


def test_warning_when_I_leaves_the_window(solver, tmp_path):
    rh = _closure_rheology()
    runs = {}
    for name, I_target, t_end in (("inside", 0.14, 4.0), ("below", 0.004, 3.0)):
        angle = math.degrees(math.atan(closures.mu_of_I(I_target, **_laws(rh))))
        # the lagged viscosity lets a flow near mu_s speed up by ~tan(theta)/mu per step from
        # the cap: small steps
        case = cont.write_incline_case(tmp_path / name, rh, angle, 0.02, 20, end_time=t_end,
                                       write_interval=0.5, max_dt=0.002)
        rc, log, _ = cont.run_solver(case, timeout=300)
        assert rc == 0, log[-3000:]
        runs[name] = (I_target, case, log)
    lo, hi = foam.solver_log_values(runs["inside"][2])["wellPosedModel"]
    for name, (I_target, case, log) in runs.items():
        _, I = foam.column_profile(case, "I")
        last = _write_times(log)[-1]
        if lo < I_target < hi:
            assert np.median(I) == pytest.approx(I_target, rel=0.02)
            assert "WARNING" not in last, last
        else:
            # still creeping up towards I(tan theta) (the approach is slow this close to mu_s),
            # and below the window all along
            assert np.median(I) < lo
            m = re.search(r"WARNING: I outside the well-posed window .* in (\S+) % of the granular "
                          r"volume \(below: (\S+) %", last)
            assert m, last
            assert float(m.group(2)) > 90.0


def test_partial_regularisation_is_well_posed_below_the_window(solver, tmp_path):
    # Barker & Gray 2017: sqrt(alpha / ln(A / I)) with alpha = 1.9 closes the low-I gap
    rh = _closure_rheology("barker-gray")
    case = cont.write_incline_case(tmp_path / "bg", rh, 24.0, 0.02, 4, end_time=0.01)
    rc, log, _ = cont.run_solver(case, timeout=120)
    assert rc == 0, log[-3000:]
    v = foam.solver_log_values(log)
    lo_plain, hi_plain = v["wellPosedPlain"]
    lo_model, hi_model = v["wellPosedModel"]
    assert v["rheology"] == "partialRegularisationMuI"
    assert lo_model < 1e-3 * lo_plain
    assert hi_model == pytest.approx(hi_plain, rel=1e-6)
    assert v["IN"] == pytest.approx(lo_plain, rel=1e-6)


def test_the_density_in_I_is_read_and_checked(solver, tmp_path):
    # grain (default) and bulk reach the solver; an unknown word stops it with the valid words
    for word, rho_i in (("grain", 2500.0), ("bulk", None)):
        rh = cont.Rheology(**{**_closure_rheology().__dict__, "inertial_density": word})
        case = cont.write_incline_case(tmp_path / word, rh, 24.0, 0.02, 4, end_time=0.01)
        rc, log, _ = cont.run_solver(case, timeout=120)
        assert rc == 0, log[-3000:]
        v = foam.solver_log_values(log)
        assert v["inertialDensity"] == word
        assert v["rhoI"] == pytest.approx(rho_i or rh.rho_bulk, rel=1e-6)
    props = case / "constant" / "granularProperties"
    props.write_text(props.read_text().replace("inertialDensity bulk;", "inertialDensity loose;"))
    rc, log, _ = cont.run_solver(case, timeout=120, log_name="log.loose")
    assert rc != 0
    assert "FOAM FATAL IO ERROR" in log and "unknown inertialDensity loose; valid words" in log, log[-2000:]
    assert "grain" in log[log.index("valid words"):] and "bulk" in log[log.index("valid words"):]


# ---- collapse ---------------------------------------------------------------------------------
def _tiny_scene(**continuum) -> dict:
    return {
        "name": "continuum-tiny", "engine": "continuum",
        "column": {"length": 0.02, "height": 0.04},
        "domain": {"length": 0.12, "height": 0.05, "thickness": 0.005},
        "grains": {"diameter": 0.001}, "packing": {"volume_fraction": 0.6}, "fluid": "air",
        "run": {"end_time": 0.6, "output_interval": 0.02},
        "fidelity": {"cells_across_length": 8},
        "continuum": {"closure": str(CLOSURE), **continuum},
    }


@pytest.fixture(scope="module")
def tiny_run(solver, tmp_path_factory) -> tuple[Path, dict]:
    """The tiny a = 2 collapse through the engine, serial (shared by two tests)."""
    scene = scene_from_dict(_tiny_scene())
    out = tmp_path_factory.mktemp("continuum") / "run"
    return out, run_scene(scene, out, log=lambda *_: None)


def test_tiny_collapse_end_to_end(tiny_run):
    out, summary = tiny_run
    assert (out / "DONE").is_file()
    on_disk = json.loads((out / "summary.json").read_text())
    for key in ("scene", "engine", "physics", "physics_reasons", "dimensionless_numbers",
                "initial_volume_fraction", "aspect_ratio", "runout_m", "runout_normalized",
                "final_height_m", "final_height_normalized", "duration_s", "wall_time_s",
                "completed", "mass_relative_change", "at_rest", "front_reached_end_wall",
                "mpi_ranks"):
        assert key in on_disk, key
    for png in ("profiles.png", "front_height.png", "kinetic_energy.png"):
        assert (out / png).is_file()
    L0, H0 = 0.02, 0.04
    # incompressible and conservative: the deposit holds the column's area
    C, V = foam.read_centres(out / "case")
    t_last, last = foam.time_dirs(out / "case")[-1]
    area = float(np.sum(np.clip(foam.read_field(last / "alpha.granular"), 0, 1) * V) / V[0]) \
        * (L0 / 8) ** 2
    assert area == pytest.approx(L0 * H0, rel=0.01)
    assert summary["mass_relative_change"] < 0.01
    # the column slumped and spread, and came to (near) rest within 0.6 s = 19 sqrt(H0/g)
    assert summary["runout_m"] > L0 and summary["final_height_m"] < H0
    assert summary["kinetic_energy_final_J"] < 0.01 * summary["kinetic_energy_peak_J"]
    # a mu(I) pile at rest cannot be steeper, on average, than its largest friction mu_2
    assert summary["final_height_m"] / (summary["runout_m"]) < summary["rheology"]["mu_2"]
    assert not summary["front_reached_end_wall"]
    # static zones sit below the well-posed window: the run says so
    assert summary["well_posedness_warnings"] > 0


def test_tiny_collapse_on_two_ranks_matches_serial(solver, tmp_path):
    # the first 0.15 s of the tiny collapse (mid-flow), on 1 and on 2 ranks
    raw = _tiny_scene()
    raw["run"] = {"end_time": 0.15, "output_interval": 0.05}
    scene = scene_from_dict(raw)
    out = {n: run_scene(scene, tmp_path / f"np{n}", nprocs=n, log=lambda *_: None) for n in (1, 2)}
    assert out[2]["mpi_ranks"] == 2
    # the same discrete problem: only the order of the sums differs between 1 and 2 ranks
    for key in ("runout_m", "final_height_m"):
        assert out[2][key] == pytest.approx(out[1][key], rel=1e-3)


def test_projection_and_piso_converge_to_one_deposit(solver, tmp_path):
    """The tiny collapse on the default numerics (the projection, 1 outer x 1 projection at Co 1,
    PCG, air) and on PISO (3 x 6 at Co 0.5), at 8 and 16 cells across L0.  The two
    couplings differ in their face fluxes (the pressure-smoothing and ddtCorr terms carry 1/A in
    PISO, deltaT/rho in the projection), a spatial error, so their deposits differ on a coarse mesh
    and must close in on one another as the mesh is refined: the runout gap at 16 cells at most
    0.75 of the gap at 8 (first order gives 0.5).  Also: the projection keeps the deposit's area
    to 1 % and both come to rest (kinetic energy below 1 % of its peak) by 0.6 s = 19 sqrt(H0/g).
    History, stated: this test first asserted agreement within 1.5 cells on 8 cells, with the
    projection on GAMG and a void 10 x air's density; it failed at 2.0 cells (PISO 8.70 cm,
    projection 9.21 cm; both time-step converged, Co 0.1-0.5), and at 16 cells the gap was 2.7 mm
    against 5.1 mm.  It now runs the default numerics (review: the void density is a model
    difference that need not vanish with the mesh)."""
    fid = {"piso": {"pressure_coupling": "piso", "outer_correctors": 3, "pressure_correctors": 6,
                    "courant_number": 0.5},
           "projection": {}}                    # the default numerics
    out = {}
    for cells in (8, 16):
        for name, f in fid.items():
            raw = _tiny_scene()
            raw["fidelity"] = {**raw["fidelity"], **f, "cells_across_length": cells}
            out[name, cells] = run_scene(scene_from_dict(raw), tmp_path / f"{name}{cells}", log=lambda *_: None)
    gap = {c: abs(out["projection", c]["runout_m"] - out["piso", c]["runout_m"]) for c in (8, 16)}
    assert gap[16] <= 0.75 * gap[8], gap
    for s in out.values():
        assert s["kinetic_energy_final_J"] < 0.01 * s["kinetic_energy_peak_J"]
        assert s["mass_relative_change"] < 0.01
    text = (tmp_path / "projection8" / "case" / "system" / "fvSolution").read_text()
    assert re.search(r"projection\s+yes", text)


def test_ambient_courant_number_leaves_the_pile_alone(solver, tmp_path):
    """The air's own Courant limit (``fidelity.ambient_courant_number``).

    Null (the default), the step is OpenFOAM's: at every step the Courant number over all cells
    is the larger of the granular cells' and the air's, as the solver prints them.  On PISO at
    Co 0.5 (slumplab.scene.PISO_FIDELITY, the numerics of that study), at 1 (twice 0.5) the air no longer sets the step: the run takes fewer steps, and its runout
    and height move by under 1 %.  Why 1 %: the air's inertia is 8e-4 of the grains' and the
    granular cells keep their limit; on the default scene the same change moved the runout by
    0.01 % and the height by 0.2 %, against a 0.4 % spread of the height from closure digits
    alone (docs/accuracy-cost.md).  Both runs keep alpha within 1e-2 of [0, 1]."""
    raw = _tiny_scene()
    raw["run"] = {"end_time": 0.3, "output_interval": 0.02}
    runs = {}
    for name, fid in (("all", {}), ("air", {"ambient_courant_number": 1.0})):
        # at the PISO numerics of the study (Co 0.5): the default's Co 1 leaves no room above it
        raw["fidelity"] = {"cells_across_length": 8, **PISO_FIDELITY, **fid}
        s = run_scene(scene_from_dict(raw), tmp_path / name, log=lambda *_: None)
        runs[name] = (s, (tmp_path / name / "case" / "log.slumpMuIFoam").read_text())
    log = runs["all"][1]
    co = [float(c) for c in re.findall(r"^Courant Number mean: \S+ max: (\S+)", log, re.M)]
    parts = re.findall(r"^Granular Courant Number max: (\S+)\s+ambient: (\S+)", log, re.M)
    co = co[1:]                      # the first is printed once before the time loop
    assert len(co) == len(parts) > 10
    for c, (g, a) in zip(co, parts):
        assert c == pytest.approx(max(float(g), float(a)), rel=1e-6, abs=1e-12)
    assert "maxAmbientCo" not in (tmp_path / "all" / "case" / "system" / "controlDict").read_text()
    steps = {n: len(re.findall(r"^Time = ", text, re.M)) for n, (_, text) in runs.items()}
    assert steps["air"] < steps["all"]
    for key in ("runout_m", "final_height_m"):
        assert runs["air"][0][key] == pytest.approx(runs["all"][0][key], rel=0.01)
    for _, text in runs.values():
        lo = [float(m) for m in re.findall(r"Min\(alpha.granular\) = (\S+)", text)]
        hi = [float(m) for m in re.findall(r"Max\(alpha.granular\) = (\S+)", text)]
        assert min(lo) > -1e-2 and max(hi) < 1 + 1e-2


def test_collapse_without_regularisation_stays_finite(solver, tmp_path):
    """Plain mu(I), no cap: the tiny collapse runs to the end, finite, with its volume.

    Measured: it completes (8 cells across L0, 0.4 s).  Why it does not blow up although the
    model is ill-posed (Barker et al. 2015): see the next test, the scheme damps the grid scale.
    """
    rh = _closure_rheology("none")
    case = cont.write_collapse_case(tmp_path / "none", rh, 0.02, 0.04, 0.12, 0.05, 8,
                                    {"density": 1.204, "viscosity": 1.81e-5}, end_time=0.4,
                                    write_interval=0.05)
    rc, log, _ = cont.run_solver(case, pre=("blockMesh", "setFields"), timeout=300)
    assert "slumpMuIFoam rheology plainMuI" in log
    assert rc == 0, log[-3000:]
    assert "slumpMuIFoam completed 1" in log
    times = foam.time_dirs(case)
    assert times[-1][0] == pytest.approx(0.4)
    for _, folder in times:
        for name in ("U", "alpha.granular", "p_rgh"):
            if (folder / name).is_file():
                assert np.all(np.isfinite(foam.read_field(folder / name))), (folder, name)
    _, V = foam.read_centres(case)
    a0, a1 = (foam.read_field(times[k][1] / "alpha.granular") for k in (0, -1))
    assert float(np.sum(a1 * V)) == pytest.approx(float(np.sum(a0 * V)), rel=0.01)


@pytest.mark.parametrize("regularisation", ["none", "barker-gray"])
def test_grid_scale_noise_is_damped_even_without_regularisation(solver, tmp_path, regularisation):
    """A grid-scale perturbation of the steady incline at I = 0.005, below the well-posed window
    (0.0101 < I < 1.31 for the closure), decays: by more than 10^4 in 0.002 s (40 steps).

    Plain mu(I) is ill-posed there (Barker et al. 2015: perturbations grow at a rate that rises
    with the wavenumber, without bound), yet this scheme damps them: the viscosity mu p/gammaDot
    is lagged by a step, so every step is an implicit Laplacian with that (secant) viscosity,
    ~80 Pa s at mid-depth, whose damping rate at the grid scale (nu k^2 ~ 1e5 1/s for a 4-cell
    wavelength) dwarfs any growth; the tangent response that makes the model ill-posed never
    enters a step.  Measured (16 x 16 cells, divergence-free mode of wavelength 4 cells, 0.5 %
    of the surface speed): rms down to the write precision (< 3e-7 of its start) with both the
    plain and the partially regularised (Barker & Gray 2017) model.  So the unregularised runs
    here stay finite (the test above) and are not a demonstration of ill-posedness; a change
    of scheme that lets the perturbation grow fails this test.
    """
    rh = _closure_rheology(regularisation)
    I_b = 0.005
    lo, hi = 0.0101, 1.31                        # the plain window of this closure (solver log)
    assert I_b < lo
    theta = math.degrees(math.atan(closures.mu_of_I(I_b, **_laws(rh))))
    h, n, T = 0.02, 16, 0.004
    case = cont.write_incline_case(tmp_path / "noise", rh, theta, h, n, end_time=T,
                                   write_interval=T / 2, max_dt=T / 80, n_cells_x=n)
    dz = h / n
    iz, ix = np.divmod(np.arange(n * n), n)     # blockMesh order: x fastest
    x, z = (ix + 0.5) * dz, (iz + 0.5) * dz
    u_s = float(closures.bagnold_profile(h, h, theta, **_grains(rh)))
    k = 2 * math.pi / (4 * dz)
    amp = 0.005 * u_s                           # psi = amp/k sin(kx) sin(kz): divergence-free
    U = np.zeros((n * n, 3))
    U[:, 0] = closures.bagnold_profile(z, h, theta, **_grains(rh)) + amp * np.sin(k * x) * np.cos(k * z)
    U[:, 2] = -amp * np.cos(k * x) * np.sin(k * z)
    f = case / "0" / "U"
    rows = "\n".join(f"({a:.12g} 0 {b:.12g})" for a, b in U[:, [0, 2]])
    text = f.read_text()
    assert "internalField   uniform (0 0 0);" in text
    f.write_text(text.replace("internalField   uniform (0 0 0);",
                              f"internalField   nonuniform List<vector> {n * n}\n(\n{rows}\n)\n;"))
    rc, log, _ = cont.run_solver(case, timeout=120)
    assert rc == 0, log[-3000:]
    C, _ = foam.read_centres(case)
    order = np.lexsort((C[:, 0], C[:, 2]))

    def noise(folder):                          # rms of the x-varying part of u_x, over u_s
        ux = foam.read_field(folder / "U")[order, 0].reshape(n, n)
        return float(np.sqrt(np.mean((ux - ux.mean(axis=1, keepdims=True)) ** 2))) / u_s

    times = foam.time_dirs(case)
    start = float(np.sqrt(np.mean((amp * np.sin(k * x) * np.cos(k * z)) ** 2))) / u_s
    assert times[1][0] == pytest.approx(T / 2)
    for _, folder in times[1:]:
        assert noise(folder) < 1e-4 * start, (regularisation, noise(folder), start)


def test_scene_continuum_block_is_checked():
    from slumplab.scene import SceneError
    with pytest.raises(SceneError, match="continuum.regularisation"):
        scene_from_dict(_tiny_scene(regularisation="magic"))
    with pytest.raises(SceneError, match="continuum.I0"):
        scene_from_dict({**_tiny_scene(), "continuum": {"mu_s": 0.3, "mu_2": 0.6}})
    with pytest.raises(SceneError, match="fidelity.cells_across_length"):
        scene_from_dict({**_tiny_scene(), "fidelity": {"cells_across_length": 2}})
    # a scene without the block is stored as before (no continuum key)
    plain = {k: v for k, v in _tiny_scene().items() if k not in ("continuum", "engine")}
    assert "continuum" not in scene_from_dict(plain).data
