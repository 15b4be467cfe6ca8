"""The coupled CFD-DEM solver (cfddem_cases/solver, slumpCfdDemFoam): builds, runs, conserves.

Tiny cases (at most 300 grains).  Every assertion is a physical fact:

* the drag LIGGGHTS applies to the grains (summed over its own ranks from its own per-atom data)
  equals the momentum the fluid gives up (summed over the fluid cells): Newton's third law, to
  round-off (1e-8 of the summed magnitudes), so every grain's force is applied exactly once
  whatever the two decompositions;
* grain volume + fluid volume = cell volume (1e-10): the void fraction conserves volume;
* 0 < eps <= 1, no NaN, no grain lost (LIGGGHTS also stops on a lost grain);
* at t = 0 (fluid at rest, p = hydrostatic) the only fluid force is buoyancy, rho_f g sum V_p;
* a dense bed (phi = 0.62, cells of 2 d) at the largest coupling interval the scene allows stays
  stable: no grain outruns its own free-settling (Stokes) velocity, no NaN, eps bounded;
* the fluid side of the immersed periodic incline (issue 12), Rondon et al. 2011's liquid and
  grains: in a cell tilted 25 degrees and periodic along the slope, liquid at rest over a frozen
  bed stays at rest (max |U| < 1e-9 V_St) and its force on the grains is their tilted buoyancy
  (1e-12); through a frozen lattice bed in a fully periodic cell, driven by the imposed mean
  gradient fluidAcceleration, the superficial velocity is the drag law's Darcy velocity (Di
  Felice, Gidaspow = Ergun; 1e-6) and the grains hold the whole imposed gradient.
"""
from __future__ import annotations

import math
import re
import shutil
import subprocess

import numpy as np
import pytest

from analysis.io import dump_files, read_frame
from analysis.cfddem import CouplingLog, read_coupling_log
from slumplab.backends import openfoam
from slumplab.backends.cfddem_case import (CaseSpec, Patch, fcc_bed, lattice_grains, random_grains,
                                           run_case, write_case)
from slumplab.engines.cfddem import max_coupling_interval

REPO = openfoam.REPO
MARKER = REPO / "build" / "openfoam-src" / ".slumplab-setup-done"
D = 1e-3                # grain diameter [m]
RHO_S, RHO_F, NU_F = 2500.0, 1000.0, 1e-6
PERIODIC_XY = {k: Patch("cyclic") for k in ("xmin", "xmax", "ymin", "ymax")}


@pytest.fixture(scope="module")
def solver():
    if not MARKER.is_file():
        pytest.fail("OpenFOAM build setup missing: run `make setup`", pytrace=False)
    for tool in ("blockMesh", "decomposePar", "mpirun"):
        if shutil.which(tool) is None:
            pytest.fail(f"`{tool}` not on PATH: run `make setup`", pytrace=False)
    return openfoam.build_solvers() / "slumpCfdDemFoam"


def test_solver_builds_and_links_liggghts(solver):
    out = subprocess.run(["ldd", str(solver)], stdout=subprocess.PIPE, text=True, check=True).stdout
    libs = dict(re.findall(r"^\s*(lib\S+\.so[.\d]*) => (\S+)", out, re.M))
    for lib in ("libliggghts.so.3", "libOpenFOAM.so", "libfiniteVolume.so", "libmpi.so.40"):
        assert lib in libs, f"{lib} not linked:\n{out}"


def _settling_spec(n_grains: int = 100, decomposition=(1, 1, 1), dem_grid="* * *",
                   crossing: bool = False) -> CaseSpec:
    """Grains settling in water in a periodic slab, cells of 3 d."""
    rng = np.random.default_rng(7)
    lo, hi = (0.0, 0.0, 0.0), (12 * D, 6 * D, 24 * D)
    grains = random_grains(n_grains, (0, 0, 6 * D), (12 * D, 6 * D, 20 * D), D, rng)
    vel = np.zeros((n_grains, 3))
    if crossing:
        # grain 1 sits just left of the fluid's processor boundary (x = 6 d) and moves across
        # it; the falling grains cross LIGGGHTS' boundary (z = 12 d) on their own
        grains[0, :3] = (5.6 * D, 3 * D, 13 * D)
        keep = np.linalg.norm(grains[1:, :3] - grains[0, :3], axis=1) > 1.5 * D
        grains = np.vstack([grains[:1], grains[1:][keep]])
        vel = np.zeros((len(grains), 3))
        vel[0] = (0.05, 0, 0)
    return CaseSpec(lo=lo, hi=hi, cells=(4, 2, 8), grains=grains, density=RHO_S, rho_f=RHO_F,
                    nu_f=NU_F, patches=dict(PERIODIC_XY), dt_dem=2e-5, coupling_interval=10,
                    end_time=0.02, smoothing_length=2.5 * D, drag="DiFelice",
                    foam_decomposition=decomposition, dem_grid=dem_grid, velocities=vel,
                    dump_interval=0.002)


def _terminal_velocity() -> float:
    """Terminal velocity [m/s] of one grain in the fluid, Schiller-Naumann drag (bisection)."""
    w = math.pi / 6 * D**3 * (RHO_S - RHO_F) * 9.81
    mu = RHO_F * NU_F

    def drag(u: float) -> float:
        re = RHO_F * u * D / mu
        return 3 * math.pi * mu * D * u * (1 + 0.15 * re**0.687)

    lo, hi = 0.0, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if drag(mid) < w else (lo, mid)
    return 0.5 * (lo + hi)


def _check_conservation(log: CouplingLog, n_grains: int) -> None:
    assert len(log) > 5
    assert np.all(log["nonFinite"] == 0), "NaN or Inf in the fluid or the grains"
    assert np.all(log["epsMin"] > 0) and np.all(log["epsMax"] <= 1.0)
    # no grain lost; each grain owned (its force handed to LIGGGHTS) by exactly one fluid rank
    for key in ("nGrains", "nPresent", "nOwned"):
        assert np.all(log[key] == n_grains), key
    # volume: grains + fluid = cells (no cell was floored at epsMin here)
    assert np.all(log["nClipped"] == 0)
    vol_err = np.abs(log["volGrains"] + log["volFluid"] - log["volCells"]) / log["volCells"]
    assert vol_err.max() < 1e-10
    # Newton's third law for the drag, at every exchange after the first (fluid at rest)
    rows = log["dragScale"] > 0
    assert rows.sum() >= len(log) - 1
    diff = np.linalg.norm(log.vec("dragGrains") - log.vec("takenFluid"), axis=1)
    assert (diff[rows] / log["dragScale"][rows]).max() < 1e-8
    # the grains' pressure-gradient force is the cells' solid share of it (same kernel)
    pg = np.linalg.norm(log.vec("pgradGrains") - log.vec("pgradCells"), axis=1)
    scale = np.linalg.norm(log.vec("pgradGrains"), axis=1)
    assert np.all(pg <= 1e-8 * scale + 1e-30)


def _check_buoyancy_at_start(log: CouplingLog) -> None:
    # fluid at rest, p = hydrostatic: the explicit force is buoyancy only, rho_f g sum V_p, upward
    expl = log.vec("explGrains")[0]
    buoy = RHO_F * 9.81 * log["volGrains"][0]
    assert expl[2] == pytest.approx(buoy, rel=1e-12)
    assert abs(expl[0]) < 1e-12 * buoy and abs(expl[1]) < 1e-12 * buoy


def test_coupled_serial(solver, tmp_path):
    spec = _settling_spec()
    case = write_case(tmp_path / "serial", spec)
    run_case(case, nprocs=1, timeout=120)
    log = read_coupling_log(case)
    _check_conservation(log, len(spec.grains))
    _check_buoyancy_at_start(log)
    # the grains settle: mean vertical velocity negative, bounded by a lone grain's
    last = read_frame(dump_files(case / "post")[-1]).data
    ut = _terminal_velocity()
    assert last["vz"].mean() < 0
    assert np.abs(last["vz"]).max() < ut


def test_coupled_two_ranks_grain_crosses_both_boundaries(solver, tmp_path):
    # fluid split along x, LIGGGHTS along z: the two decompositions differ
    spec = _settling_spec(decomposition=(2, 1, 1), dem_grid="1 1 2", crossing=True)
    case = write_case(tmp_path / "parallel", spec)
    run_case(case, nprocs=2, timeout=120)
    log = read_coupling_log(case)
    _check_conservation(log, len(spec.grains))
    _check_buoyancy_at_start(log)
    frames = [read_frame(f).data.set_index("id") for f in dump_files(case / "post")]
    x1 = np.array([fr.loc[1, "x"] for fr in frames])
    assert x1[0] < 6 * D < x1[-1], f"grain 1 did not cross the fluid's processor boundary: {x1}"
    z = np.array([fr["z"].to_numpy() for fr in frames if len(fr) == len(frames[0])])
    crossed = np.any((z[0] > 12 * D) & (z[-1] < 12 * D))
    assert crossed, "no grain crossed LIGGGHTS' processor boundary"


def test_dense_bed_at_coupling_limit_is_stable(solver, tmp_path):
    """phi = 0.62 (an fcc lattice with gaps, which compacts under gravity), cells of 2 d, the
    largest coupling interval the scene allows (slumplab.engines.cfddem.max_coupling_interval)."""
    grains, (lx, ly) = fcc_bed(0.62, D, (3, 2, 6))          # 4 grains per cube: 144 grains
    cube = lx / 3                                             # fcc cube edge
    lz = 2 * D * math.ceil((6 * cube + 4 * D) / (2 * D))
    dt = 1e-5
    n_couple = max_coupling_interval(dt, D, RHO_S, RHO_F, NU_F * RHO_F)
    spec = CaseSpec(lo=(0, 0, 0), hi=(lx, ly, lz),
                    cells=(round(lx / (2 * D)) or 1, round(ly / (2 * D)) or 1, round(lz / (2 * D))),
                    grains=grains, density=RHO_S, rho_f=RHO_F, nu_f=NU_F,
                    patches=dict(PERIODIC_XY), dt_dem=dt, coupling_interval=n_couple,
                    end_time=12 * n_couple * dt, smoothing_length=2.5 * D, drag="Gidaspow",
                    dump_interval=n_couple * dt)
    case = write_case(tmp_path / "dense", spec)
    run_case(case, nprocs=1, timeout=120)
    log = read_coupling_log(case)
    assert np.all(log["nonFinite"] == 0)
    assert np.all(log["nGrains"] == len(grains))
    assert np.all(log["epsMin"] > 0) and np.all(log["epsMax"] <= 1.0)
    assert np.all(log["nClipped"] == 0)
    diff = np.linalg.norm(log.vec("dragGrains") - log.vec("takenFluid"), axis=1)
    rows = log["dragScale"] > 0
    assert (diff[rows] / log["dragScale"][rows]).max() < 1e-8
    # hindered settling is slower than free settling: no grain may outrun a lone grain's
    # terminal velocity (Schiller-Naumann)
    ut = _terminal_velocity()
    for f in dump_files(case / "post"):
        fr = read_frame(f).data
        speed = np.sqrt(fr["vx"] ** 2 + fr["vy"] ** 2 + fr["vz"] ** 2)
        assert speed.max() < ut, f"{f.name}: a grain at {speed.max():.3g} m/s > U_t = {ut:.3g} m/s"


def test_engine_runs_a_submerged_collapse(solver, tmp_path):
    """``slumplab run`` on a scene that needs CFD-DEM (about 180 grains in a viscous liquid)."""
    import json

    from slumplab.run import run_scene
    from slumplab.scene import load_scene

    scene = load_scene(REPO / "cfddem_cases" / "scenes" / "tiny_submerged.yaml")
    out = tmp_path / "run"
    summary = run_scene(scene, out, nprocs=1, log=lambda *_: None)
    assert (out / "DONE").is_file()
    assert summary == json.loads((out / "summary.json").read_text())
    assert summary["engine"] == "cfddem" and summary["n_particles"] <= 200
    assert summary["grains_lost"] == 0 and summary["mass_relative_change"] < 1e-12
    assert summary["non_finite"] == 0 and 0 < summary["void_fraction_min"] <= 1
    assert summary["coupling_force_imbalance_max"] < 1e-8
    assert summary["coupling_volume_error_max"] < 1e-10
    # the plan's force terms are the ones the solver applied: buoyancy once, through grad p
    ft = summary["force_terms"]
    assert ft["pressure_gradient_with_buoyancy"] and not ft["explicit_buoyancy"]
    assert "pressure_gradient" in summary["physics"] and "fluid_drag" in summary["physics"]
    # basal probes: a column at rest behind the gate stands in hydrostatic fluid, so the excess
    # pore pressure at the gate removal is nil (1 % of the column's buoyant weight per area)
    bp = np.loadtxt(out / "basal_pressure.csv", delimiter=",", skiprows=1)
    basal = summary["basal_pressure"]
    assert bp.shape[1] == 1 + len(basal["x_m"]) and np.all(np.isfinite(bp))
    assert np.max(np.abs(basal["at_gate_removal_Pa"])) < 0.01 * basal["buoyant_column_weight_Pa"]
    # the same series in the long format every submerged engine writes, and the deposit profiles
    pp = np.loadtxt(out / "pore_pressure.csv", delimiter=",", skiprows=1)
    assert pp.shape == (bp.shape[0] * len(basal["x_m"]), 3)
    assert np.allclose(pp[:, 2].reshape(bp.shape[0], -1), bp[:, 1:])
    prof = np.loadtxt(out / "profiles.csv", delimiter=",", skiprows=1)
    last = prof[prof[:, 0] == prof[:, 0].max()]
    assert np.max(last[:, 2]) == pytest.approx(summary["final_height_m"])
    # the column spreads: the front moves beyond the gate
    assert summary["runout_m"] > scene.data["column"]["length"]


def test_engine_refuses_effects_it_does_not_model(tmp_path):
    """2 mm glass in water needs added mass (rho_f/(2 rho_s) = 0.2, St > 1): refused before any
    folder is written, with the plan's reason."""
    from slumplab.engines import EngineRefused
    from slumplab.run import run_scene
    from slumplab.scene import parse_yaml, scene_from_dict

    raw = parse_yaml((REPO / "cfddem_cases" / "scenes" / "tiny_submerged.yaml").read_text())
    raw["fluid"] = "water"
    out = tmp_path / "run"
    with pytest.raises(EngineRefused, match="added_mass"):
        run_scene(scene_from_dict(raw), out, log=lambda *_: None)
    assert not out.exists()


# --- the fluid side of the immersed periodic incline cell (issue 12) --------------------------
# Rondon, Pouliquen & Aussillous 2011's liquid and grains: glass in a water-glycerol mixture.
# The grains keep their real size, 225 um: with the bed frozen (integrate off) the DEM step
# plays no part, and the box is counted in grain diameters, so a larger grain would not save
# cells.
RONDON_D, RONDON_RHO_S, RONDON_RHO_F, RONDON_ETA = 225e-6, 2500.0, 1010.0, 12.1e-3


def _fluid_velocity_max(case) -> float:
    """max |U| over the cells of every written time after t = 0 [m/s]."""
    from analysis.foam import read_field, time_dirs

    peaks = [np.linalg.norm(read_field(d / "U").reshape(-1, 3), axis=1).max()
             for t, d in time_dirs(case) if t > 0]
    assert peaks, "no fluid time was written"
    return float(max(peaks))


def test_liquid_at_rest_over_a_static_bed_in_a_tilted_periodic_cell(solver, tmp_path):
    """A closed tilted tank, periodic along the slope: the liquid at rest over a bed at rest
    stays at rest, and the fluid's only force on the grains is their buoyancy, tilted.

    Cell periodic in x (along the slope) and y, tilted 25 degrees (g = g (sin, 0, -cos)),
    no-slip base, slip lid; 300 grains frozen in the lower 10 d of a 24 d deep cell (a bed of
    phi ~ 0.2 under clear liquid: eps varies in z, so the void-fraction gradient is exercised).
    """
    from slumpcore import stokes_settling_speed

    d, theta = RONDON_D, math.radians(25.0)
    gdir = (math.sin(theta), 0.0, -math.cos(theta))
    rng = np.random.default_rng(12)
    lo, hi = (0.0, 0.0, 0.0), (12 * d, 6 * d, 24 * d)
    grains = random_grains(300, (0, 0, 0), (12 * d, 6 * d, 10 * d), d, rng)
    dt, n_couple, n_steps = 1e-5, 10, 40
    spec = CaseSpec(lo=lo, hi=hi, cells=(4, 2, 8), grains=grains, density=RONDON_RHO_S,
                    rho_f=RONDON_RHO_F, nu_f=RONDON_ETA / RONDON_RHO_F, gravity_direction=gdir,
                    patches={**PERIODIC_XY, "zmin": Patch("wall"), "zmax": Patch("slip")},
                    dt_dem=dt, coupling_interval=n_couple, end_time=n_steps * n_couple * dt,
                    write_interval=n_steps * n_couple * dt / 4, integrate=False,
                    smoothing_length=2.5 * d, drag="DiFelice")
    case = write_case(tmp_path / "tilted_rest", spec)
    run_case(case, nprocs=1, timeout=120)
    log = read_coupling_log(case)
    assert len(log) == n_steps + 1 and np.all(log["nonFinite"] == 0)
    assert np.all(log["nClipped"] == 0) and log["epsMin"].min() < 0.9 < log["epsMax"].max()

    # Rest: U stays at round-off.  Scale: the grains' Stokes settling speed V_St (3.4 mm/s).
    # An unbalanced body force delta g on the liquid (delta = 1 for gravity left in the
    # momentum equation, or buoyancy counted on the wrong phase) drives a Darcy flow of about
    # delta V_St through the bed and delta g t above it (t = 4 ms: 0.04 m/s for delta = 1), so
    # the bound 1e-9 V_St (3e-12 m/s) catches any delta above ~1e-9; the discrete equations
    # have U = 0, p = 0 as their exact solution, so round-off (1e-16 relative) sits far below.
    v_st = stokes_settling_speed(d, RONDON_RHO_S, RONDON_RHO_F, RONDON_ETA)
    u_max = _fluid_velocity_max(case)
    print(f"\ntilted rest: max|U| = {u_max:.3g} m/s (V_St = {v_st:.3g} m/s)")
    assert u_max < 1e-9 * v_st

    # Force: what LIGGGHTS applies (drag + explicit forces, summed over its own per-atom data)
    # is the buoyancy -rho_f g sum V_p, the tilted vector, at every exchange.  1e-12 of
    # |buoyancy|: the sum of 300 terms of double precision rounds at ~1e-14 of it.
    g_vec = spec.g * np.asarray(gdir)
    buoyancy = -RONDON_RHO_F * g_vec * log["volGrains"][:, None]
    fluid_force = log.vec("dragGrains") + log.vec("explGrains")
    err = np.linalg.norm(fluid_force - buoyancy, axis=1) / np.linalg.norm(buoyancy, axis=1)
    print(f"tilted rest: fluid force on the grains {fluid_force[-1]} N, buoyancy {buoyancy[-1]} N,"
          f" worst relative difference {err.max():.3g}")
    assert err.max() < 1e-12
    # and grain by grain in LIGGGHTS' dump (integrate off, no contacts: f = m g + fluid force);
    # the dump prints 6 significant digits, hence 1e-5 of the grain's weight
    fr = read_frame(dump_files(case / "post")[-1]).data
    vol = math.pi / 6 * (2 * fr["radius"].to_numpy()) ** 3
    f_fluid = fr[["fx", "fy", "fz"]].to_numpy() - fr["mass"].to_numpy()[:, None] * g_vec
    f_expect = -RONDON_RHO_F * vol[:, None] * g_vec
    weight = fr["mass"].to_numpy() * spec.g
    per_grain = float(np.abs(f_fluid - f_expect).max() / weight.min())
    print(f"tilted rest: per grain (dump), worst |f - m g + rho_f V g| / (m g) = {per_grain:.2g}")
    assert per_grain < 1e-5


def _darcy_prediction(drag: str, eps: float, a: float, d: float, rho_f: float,
                      eta: float) -> float:
    """Superficial velocity q [m/s] of the steady flow through a frozen uniform bed driven by
    the mean gradient rho_f a, from the drag law's published formula (independent of the
    solver's C++).

    Set II (model A): the fluid's force balance per unit volume is eps rho_f a = n beta U, with
    U = q / eps interstitial and n = (1 - eps) / V_p.  Di Felice: beta(eps, U) of
    slumpcore.di_felice_drag_coefficient, solved for q by fixed point (beta varies with Re only
    through sqrt(Re) ~ 0.03 here).  Gidaspow below eps = 0.8 is Ergun's law: in model A,
    eps dP/dx = n beta U turns its beta into Ergun's gradient dP/dx = rho_f a exactly, solved
    for q (the quadratic's positive root).
    """
    from slumpcore import beetstra_drag_coefficient, di_felice_drag_coefficient, drag_blend_weight

    vp = math.pi / 6 * d**3
    n = (1 - eps) / vp
    if drag in ("DiFelice", "DiFeliceBeetstra"):
        # the blend: beta = (1 - w) beta_DiFelice + w beta_Beetstra, w the smooth step in phi
        w = 0.0 if drag == "DiFelice" else drag_blend_weight(1 - eps)
        beta = lambda u: ((1 - w) * di_felice_drag_coefficient(eps, u, d, rho_f, eta)
                          + w * beetstra_drag_coefficient(eps, u, d, rho_f, eta))
        q = 0.0
        for _ in range(100):
            q = eps * eps * rho_f * a / (n * beta(q / eps))
        return q
    if drag == "Gidaspow":
        assert eps < 0.8
        c1 = 150 * eta * (1 - eps) ** 2 / (eps**3 * d * d)
        c2 = 1.75 * rho_f * (1 - eps) / (eps**3 * d)
        return (-c1 + math.sqrt(c1 * c1 + 4 * c2 * rho_f * a)) / (2 * c2)
    raise ValueError(drag)


def _fcc_lattice(phi: float, d: float, m: int) -> tuple[np.ndarray, float]:
    """A face-centred cubic lattice of m^3 cubes (4 grains each) at volume fraction ``phi``, and
    its box side: periodic in every direction, every cube alike."""
    a = d * (4 * math.pi / 6 / phi) ** (1 / 3)
    base = np.array([(0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0.5), (0, 0.5, 0.5)]) + 0.25
    cubes = np.array([(i, j, k) for i in range(m) for j in range(m) for k in range(m)], float)
    pts = (cubes[:, None, :] + base[None, :, :]).reshape(-1, 3) * a
    return np.column_stack([pts, np.full(len(pts), d)]), m * a


@pytest.mark.parametrize("drag, lattice", [("DiFelice", ("sc", 1.1)), ("Gidaspow", ("sc", 1.1)),
                                           ("DiFeliceBeetstra", ("sc", 1.005)),
                                           ("DiFeliceBeetstra", ("fcc", 0.60))])
def test_darcy_flow_through_a_static_bed_matches_the_drag_law(solver, tmp_path, drag, lattice):
    """A fully periodic cell holding a frozen lattice (simple cubic of spacing 1.1 d, phi = 0.393;
    1.005 d, phi = 0.516, inside the Di Felice-Beetstra blend's window, weight w = 0.245; fcc at
    phi = 0.60, a dense bed of the piles' packing, on the blend's Beetstra branch, w = 1),
    driven along x by the imposed mean gradient rho_f a (fluidAcceleration): at steady state the
    superficial velocity is the drag law's Darcy velocity, and the grains hold the whole imposed
    gradient, rho_f a per unit volume of the cell (the fluid's share eps rho_f a through the
    drag, the grains' own (1 - eps) rho_f a through -V grad p_t). On the dense bed the
    permeability is also Carman-Kozeny's within 3 % (the bed rung of docs/validation-cfddem.md,
    criterion M1, which measured 0.05-0.5 % at phi 0.55-0.62)."""
    from analysis.foam import read_field, time_dirs
    from slumpcore import carman_kozeny_permeability, stokes_settling_speed

    d = RONDON_D
    if lattice[0] == "sc":
        s, m = lattice[1] * d, 6                    # lattice spacing, grains per side
        L = m * s
        grains = lattice_grains((0, 0, 0), (L, L, L), d, s)
    else:
        grains, L = _fcc_lattice(lattice[1], d, 3)  # one fcc cube per fluid cell
    phi = len(grains) * math.pi / 6 * d**3 / L**3
    eps_lattice = 1 - phi
    eta, rho_f = RONDON_ETA, RONDON_RHO_F
    # a from a target particle Reynolds number rho_f q d / eta ~ 1e-3 (Stokes flow): a = 1 m/s^2
    a = 1.0
    q_pred = _darcy_prediction(drag, eps_lattice, a, d, rho_f, eta)
    re = rho_f * q_pred * d / eta
    assert re < 2e-3
    # Steady state: the flow stays uniform (uniform eps, periodic), so no viscous diffusion
    # across the cell is needed; U relaxes to the Darcy value on the drag time
    # tau = eps rho_f / (n beta) ~ 1e-4 s.  Implicit drag, fluid step dt = 1e-4 s: the error
    # shrinks by eps / (eps + dt n beta / rho_f) ~ 0.5 a step (0.49 measured), so 60 steps
    # leave ~1e-18.
    dt, n_couple, n_steps = 1e-5, 10, 60
    spec = CaseSpec(lo=(0, 0, 0), hi=(L, L, L), cells=(3, 3, 3), grains=grains,
                    density=RONDON_RHO_S, rho_f=rho_f, nu_f=eta / rho_f,
                    patches={k: Patch("cyclic") for k in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")},
                    dt_dem=dt, coupling_interval=n_couple, end_time=n_steps * n_couple * dt,
                    integrate=False, smoothing_length=2.5 * d, drag=drag,
                    fluid_acceleration=(a, 0.0, 0.0))
    case = write_case(tmp_path / f"darcy_{drag}_{lattice[0]}", spec)
    assert "fluidAcceleration" in (case / "constant" / "couplingProperties").read_text()
    run_case(case, nprocs=1, timeout=120)
    log = read_coupling_log(case)
    assert np.all(log["nonFinite"] == 0) and np.all(log["nClipped"] == 0)

    # the void fraction is uniform (cells of 2 lattice spacings, the kernel summed over the
    # periodic images) and is the lattice's
    last = time_dirs(case)[-1][1]
    eps = read_field(last / "voidfraction")
    assert eps.max() - eps.min() < 1e-10
    assert eps.mean() == pytest.approx(eps_lattice, rel=1e-10)

    # steady: the drag the grains feel no longer changes over the last 10 exchanges (it moves
    # by 5e-10 between steps 30 and 40, by round-off after step 50)
    drag_x = log.vec("dragGrains")[:, 0]
    assert abs(drag_x[-1] - drag_x[-11]) < 1e-10 * abs(drag_x[-1])

    U = read_field(last / "U").reshape(-1, 3)
    q = eps_lattice * U[:, 0]
    assert np.abs(q - q.mean()).max() < 1e-9 * abs(q.mean())
    assert np.abs(U[:, 1:]).max() < 1e-9 * abs(U[:, 0]).max()
    q = float(q.mean())
    # Tolerance 1e-6: the fields are uniform, so the interpolation to the grains, the kernel
    # and the face fluxes are exact; what is left is the approach to steady state (~1e-18
    # after 60 steps) and the linear solvers' tolerances (1e-12).  Any error of the model
    # (an eps exponent off by one: a factor eps = 0.6; the imposed gradient missing from the
    # pressure flux: q = 0) is 1e5 times larger.
    k_law = q * eta / (rho_f * a)
    k_ck = carman_kozeny_permeability(d, phi)
    v_st = stokes_settling_speed(d, RONDON_RHO_S, rho_f, eta)
    print(f"\nDarcy {drag}: phi {phi:.4f}, q = {q:.6g} m/s, predicted {q_pred:.6g} m/s "
          f"(rel {q / q_pred - 1:.2g}), Re_p {re:.2g}; permeability k = {k_law:.4g} m^2 = "
          f"{k_law / d**2:.4g} d^2, Carman-Kozeny {k_ck:.4g} m^2 = {k_ck / d**2:.4g} d^2 "
          f"(law / CK = {k_law / k_ck:.3f}); q / V_St = {q / v_st:.3g}")
    assert q == pytest.approx(q_pred, rel=1e-6)
    if phi > 0.55:
        assert k_law / k_ck == pytest.approx(1.0, abs=0.03)

    # The grains hold the whole imposed gradient: fluid force on them, per cell volume, is
    # rho_f a along x, plus their buoyancy -rho_f g V_p along z (gravity is along -z here).
    # Same 1e-6 (the drag share carries the error of q).
    fluid_force = (log.vec("dragGrains") + log.vec("explGrains"))[-1]
    vol_cells, vol_grains = log["volCells"][-1], log["volGrains"][-1]
    print(f"Darcy {drag}: fluid force on the grains / (rho_f a V_cell) - 1 = "
          f"{fluid_force[0] / (rho_f * a * vol_cells) - 1:.2g}, z / buoyancy - 1 = "
          f"{fluid_force[2] / (rho_f * spec.g * vol_grains) - 1:.2g}")
    assert fluid_force[0] == pytest.approx(rho_f * a * vol_cells, rel=1e-6)
    assert fluid_force[2] == pytest.approx(rho_f * spec.g * vol_grains, rel=1e-6)
    assert abs(fluid_force[1]) < 1e-9 * abs(fluid_force[0])


def _periodic_momentum_rate(folder, stabilisation: float, reaction: str,
                            nprocs: int = 1) -> tuple[float, dict]:
    """A fully periodic cell of free grains on a simple-cubic lattice (spacing 1.1 d) in Rondon's
    liquid, without gravity, driven along x by the imposed mean gradient rho_f a: nothing
    outside acts on the cell but that gradient, so the total momentum of grains and liquid must
    grow at rho_f a V_cell.  The grains start at (0.3, 0.1, 0.1) m/s in liquid at rest, so that
    they cross the cell's cyclic faces (about 1.5 lattice spacings in x over the run; on 2 ranks
    also the processor boundary).  Returns the measured rate over its exact value, between 1 and
    2 ms (the phases then accelerate together, 6 slip relaxation times in), and the numbers of
    the cell."""
    from analysis.foam import read_field, time_dirs

    d, s, m = RONDON_D, 1.1 * RONDON_D, 6
    L = m * s
    grains = lattice_grains((0, 0, 0), (L, L, L), d, s)
    a, dt, n_couple = 1.0, 1e-6, 10
    spec = CaseSpec(lo=(0, 0, 0), hi=(L, L, L), cells=(3, 3, 3), grains=grains,
                    density=RONDON_RHO_S, rho_f=RONDON_RHO_F, nu_f=RONDON_ETA / RONDON_RHO_F, g=0.0,
                    patches={k: Patch("cyclic") for k in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")},
                    dt_dem=dt, coupling_interval=n_couple, end_time=2e-3, write_interval=5e-4,
                    dump_interval=5e-4, smoothing_length=2.5 * d, drag="DiFelice",
                    force_models=("pressureGradient", "viscousStress")
                    + (("bedStabilisation",) if stabilisation > 0 else ()),
                    bed_stabilisation=stabilisation, stabilisation_reaction=reaction,
                    fluid_acceleration=(a, 0.0, 0.0),
                    velocities=np.tile([0.3, 0.1, 0.1], (len(grains), 1)),
                    foam_decomposition=(nprocs, 1, 1), dem_grid=f"{nprocs} 1 1")
    case = write_case(folder, spec)
    run_case(case, nprocs=nprocs, timeout=300)
    if nprocs > 1:
        openfoam.foam_run(["reconstructPar"], case, "log.reconstructPar")
    V = L**3
    dirs = dict(time_dirs(case))
    dumps = {round(read_frame(f).step * dt, 9): read_frame(f).data for f in dump_files(case / "post")}

    def momentum(t: float) -> float:
        folder_t = dirs[min(dirs, key=lambda u: abs(u - t))]
        U = read_field(folder_t / "U").reshape(-1, 3)
        # reconstructPar writes a uniform field as one value
        eps = np.broadcast_to(read_field(folder_t / "voidfraction"), (len(U),))
        g = dumps[min(dumps, key=lambda u: abs(u - t))]
        return float(RONDON_RHO_F * np.sum(eps * U[:, 0]) * V / eps.size + np.sum(g["mass"] * g["vx"]))

    rate = (momentum(2e-3) - momentum(1e-3)) / 1e-3
    eps = 1 - len(grains) * math.pi / 6 * d**3 / V
    return rate / (RONDON_RHO_F * a * V), {"eps": eps, "n": len(grains), "V": V, "dt": dt * n_couple,
                                           "a": a, "m": RONDON_RHO_S * math.pi / 6 * d**3}


def test_bed_stabilisation_with_its_reaction_conserves_momentum_over_each_interval(solver, tmp_path):
    """The stabilisation K_e (v_x - v) acts on the grains over each coupling interval; with
    ``stabilisation_reaction: fluid`` the fluid gets its impulse K_e (dx - v_x dt) in the next
    step.  In a closed periodic cell driven only by the imposed gradient rho_f a, the total
    momentum grows at rho_f a V.  Under a steady acceleration a_g of both phases the coupling's
    own semi-implicit drag misses beta a_g dt^2 / 2 per grain and interval (the fluid sees the
    grain's velocity at the exchange, the grain its own over the interval); a stabilisation
    without its reaction misses K_e a_g dt^2 / 2 more, K_e = beta (1 - eps^2)/eps^2 (1.7 beta
    here).  So, with the drag's miss as the unit: the stabilised run with its reaction has the
    unstabilised run's balance (within a tenth of that miss), and without its reaction it is
    short by K_e / beta more (within a fifth)."""
    from slumpcore import di_felice_drag_coefficient

    r0, cell = _periodic_momentum_rate(tmp_path / "c0", 0.0, "none")
    r_fluid, _ = _periodic_momentum_rate(tmp_path / "c1_fluid", 1.0, "fluid")
    r_none, _ = _periodic_momentum_rate(tmp_path / "c1_none", 1.0, "none")
    eps = cell["eps"]
    beta = di_felice_drag_coefficient(eps, 0.0, RONDON_D, RONDON_RHO_F, RONDON_ETA)
    ke_over_beta = (1 - eps**2) / eps**2
    # the drag's own miss, predicted: n beta a_g dt / 2 over rho_f a V, a_g the mixture's
    a_g = RONDON_RHO_F * cell["a"] / (RONDON_RHO_F * eps + RONDON_RHO_S * (1 - eps))
    miss = cell["n"] * beta * a_g * cell["dt"] / (2 * RONDON_RHO_F * cell["a"] * cell["V"])
    print(f"\nmomentum rate / rho_f a V - 1: c = 0 {r0 - 1:+.4g}; c = 1 with reaction {r_fluid - 1:+.4g}, "
          f"without {r_none - 1:+.4g}; predicted drag miss {-miss:+.4g}, K_e/beta {ke_over_beta:.3f}")
    assert 0.5 * miss < 1 - r0 < 1.5 * miss          # the drag's miss is the size derived
    assert abs(r_fluid - r0) < 0.1 * miss
    assert (r0 - r_none) == pytest.approx(ke_over_beta * miss, rel=0.2)


def test_periodic_cell_momentum_rate_is_the_same_on_two_ranks(solver, tmp_path):
    """The same closed periodic cell on 2 ranks, split along a periodic direction: its cyclic
    faces become processorCyclic patches, which the void fraction's kernel must still wrap
    across (before 2026-12-21 it did not: eps ranged 0.56-0.70 in a uniform lattice, and the
    cell missed 4 % of the imposed momentum rate instead of 1.9 %)."""
    from slumpcore import di_felice_drag_coefficient
    r1, cell = _periodic_momentum_rate(tmp_path / "np1", 0.0, "none")
    r2, _ = _periodic_momentum_rate(tmp_path / "np2", 0.0, "none", nprocs=2)
    eps = cell["eps"]
    beta = di_felice_drag_coefficient(eps, 0.0, RONDON_D, RONDON_RHO_F, RONDON_ETA)
    a_g = RONDON_RHO_F * cell["a"] / (RONDON_RHO_F * eps + RONDON_RHO_S * (1 - eps))
    miss = cell["n"] * beta * a_g * cell["dt"] / (2 * RONDON_RHO_F * cell["a"] * cell["V"])
    assert abs(r2 - r1) < 0.1 * miss


def test_a_suspension_at_phi_half_settles_at_the_richardson_zaki_speed(solver, tmp_path):
    """The hindered-settling rung of docs/validation-cfddem.md at its densest: the study's jittered
    bcc suspension (set phi 0.5, lattice 0.493, 12 x 12 x 48 d between a floor and a lid, cells
    of 3 d), on the default drag (the Di Felice-Beetstra blend, Di Felice below its window),
    settles within 10 % of Richardson-Zaki (criterion M2, fixed before the study's runs, which
    measured 0.933). A smaller box settles 8 % slower (the doc), so this is the study's own box."""
    from studies.cfddem_validation import dense_settling

    r = dense_settling("phi0.50", 0.5, "DiFeliceBeetstra", work=tmp_path)
    assert r["phi"] == pytest.approx(0.493, abs=0.002)
    assert r["over_richardson_zaki"] == pytest.approx(1.0, abs=0.10)
    # and slower than a lone grain by the suspension's hindrance (RZ: eps^4.65 = 0.042)
    assert r["over_stokes"] < 0.06
