"""The coupled CFD-DEM solver (cfddem_cases/solver, slumpCfdDemFoam): builds, runs, conserves.

Tiny cases (at most 200 grains).  Every assertion is a physical fact:

* the drag LIGGGHTS applies to the grains (summed over its own ranks from its own per-atom data)
  equals the momentum the fluid gives up (summed over the fluid cells): Newton's third law, to
  round-off (1e-8 of the summed magnitudes), so every grain's force is applied exactly once
  whatever the two decompositions;
* grain volume + fluid volume = cell volume (1e-10): the void fraction conserves volume;
* 0 < eps <= 1, no NaN, no grain lost (LIGGGHTS also stops on a lost grain);
* at t = 0 (fluid at rest, p = hydrostatic) the only fluid force is buoyancy, rho_f g sum V_p;
* a dense bed (phi = 0.62, cells of 2 d) at the largest coupling interval the scene allows stays
  stable: no grain outruns its own free-settling (Stokes) velocity, no NaN, eps bounded.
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
from slumplab.backends.cfddem_case import CaseSpec, Patch, random_grains, run_case, write_case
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
    a = D * (0.7405 / 0.62) ** (1 / 3)          # fcc nearest-neighbour distance for phi = 0.62
    cube = a * math.sqrt(2)                     # fcc cube edge
    nx, ny, nz = 3, 2, 6                        # 4 grains per cube: 144 grains
    basis = np.array([(0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0.5), (0, 0.5, 0.5)])
    pts = np.array([(i + b[0], j + b[1], k + b[2]) for i in range(nx) for j in range(ny)
                    for k in range(nz) for b in basis]) * cube + (0.25 * cube, 0.25 * cube, 0.5 * D)
    grains = np.column_stack([pts, np.full(len(pts), D)])
    lx, ly = nx * cube, ny * cube
    lz = 2 * D * math.ceil((nz * cube + 4 * D) / (2 * D))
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
