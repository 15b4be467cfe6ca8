"""The CFD-DEM validation ladder (``make validate-cfddem``): slumpCfdDemFoam against textbook cases.

Cases (docs/validation-cfddem.md):

1. one sphere settling at Re < 0.1 (reference Stokes) and at Re ~ 40 (Schiller-Naumann), within
   3 %.  Unresolved coupling makes the grain drag its own disturbance along: the fluid velocity
   interpolated at the grain contains part of the grain's own Stokeslet.  With a Gaussian kernel of
   width sigma that part is about (d/2)/(sigma sqrt(pi)) of the slip (the force-coupling result of
   Maxey & Patel 2001), so these cases use cells of 10 d and sigma = 20 d (about 1.4 %) instead of
   a correction;
2. a fixed bed with upward flow against Ergun (1952), within 5 %, at two superficial velocities;
3. hindered settling of homogeneous suspensions at four void fractions against Richardson & Zaki
   (1954), U = U_i eps^n, n = 4.65 at low Re, exponent within 10 % (Di Felice at phi = 0.05-0.2;
   Gidaspow at phi = 0.03-0.15, its Wen-Yu branch: below eps = 0.8 it switches to Ergun).

    python -m studies.cfddem_validation [ladder] [figures] [accuracy] [submerged] [permeability] [settling] [real_coupling] [blend] [stabilisation_shear] [new_defaults] [--quick] [--runs RUN ...]

(default: ``ladder``)

* ``ladder``: the three rungs and the volume and momentum bookkeeping of every exchange ->
  ``cfddem_cases/validation/validation.json`` (a list of records: case, measured, reference,
  relative_error, tolerance, passed, plus case details) and the figures
  ``docs/figures/cfddem_{single_sphere,packed_bed,hindered_settling}.png``; exits 1 when a
  record is out of tolerance.  ``--quick``: Gidaspow only (skips the other drag models)
* ``figures``: the same figures redrawn from validation.json (its time series are the short ones)
* ``accuracy``: cell size, smoothing length and coupling interval against error and wall time ->
  ``cfddem_cases/validation/accuracy_cost.json`` (and a markdown table on the screen)
* ``submerged``: basal pressure and front of finished submerged collapse runs (``--runs``) ->
  ``docs/figures/cfddem_submerged_collapse.png``
* ``permeability``: fixed beds at phi = 0.50-0.62 in Stokes flow, each drag law against
  Carman-Kozeny and Ergun -> ``docs/data/cfddem_bed_permeability.csv``
* ``real_coupling``: the unstabilised coupling limit at Rondon's viscosity, per grain size, and a
  dense bed at 1-5 times it -> ``docs/data/cfddem_real_viscosity_{limits,coupling}.csv``
* ``settling``: hindered settling of suspensions at phi = 0.2-0.5, each drag law against
  Richardson-Zaki -> ``docs/data/cfddem_dense_settling.csv`` and
  ``docs/figures/cfddem_dense_settling.png``
* ``blend``: the Di Felice-Beetstra blend on fixed beds at phi = 0.525-0.62 and the suspension at
  phi 0.5 (criteria M1-M3) -> ``docs/data/cfddem_drag_blend.csv`` and ``..._checks.json``
* ``stabilisation_shear``: the bed stabilisation with and without its reaction on the tiny
  immersed incline against the unstabilised 1-step run (criteria T1-T2) ->
  ``docs/data/cfddem_stabilisation_shear.csv``
* ``new_defaults``: the small submerged pair on the old defaults, the blend alone and the new
  defaults -> ``docs/data/cfddem_new_defaults.csv``

The cases are written afresh under ``runs/cfddem_validation/``.  Needs the solver (``make solvers``).
"""
from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import time
from pathlib import Path

import numpy as np

from analysis import foam
from analysis.cfddem import read_coupling_log
from analysis.io import dump_files, read_frame
from slumpcore import ergun_gradient, stokes_settling_speed, terminal_velocity
from slumplab.backends.cfddem_case import (CaseSpec, Patch, lattice_grains, random_grains, run_case,
                                           write_case)
from studies._study import DOCS_FIGURES, REPO, RUNS, run_stages

OUT_JSON = REPO / "cfddem_cases" / "validation" / "validation.json"
ACCURACY_JSON = OUT_JSON.parent / "accuracy_cost.json"
FIGURES = DOCS_FIGURES
WORK = RUNS / "cfddem_validation"
PERIODIC_XY = {k: Patch("cyclic") for k in ("xmin", "xmax", "ymin", "ymax")}


def _record(case: str, measured: float, reference: float, tolerance: float | None, **extra) -> dict:
    rel = abs(measured - reference) / abs(reference)
    return {"case": case, "measured": measured, "reference": reference, "relative_error": rel,
            "tolerance": tolerance, "passed": None if tolerance is None else bool(rel <= tolerance),
            **extra}


# ---- 1. single sphere -------------------------------------------------------------------------
def single_sphere(name: str, d: float, rho_s: float, rho_f: float, mu: float, t_end: float,
                  dt_cfd: float, drag: str = "Gidaspow", cells_per_d: float = 10.0,
                  sigma_d: float = 20.0, n_cells=(24, 24, 24), reference: str = "SN",
                  log=print) -> dict:
    """One grain released at rest in the middle of a box (periodic in x, y, walls in z)."""
    dx = cells_per_d * d
    L = np.array(n_cells) * dx
    x0 = (L[0] / 2 + 0.3 * dx, L[1] / 2 + 0.2 * dx, 0.7 * L[2])
    dt_dem = dt_cfd / 20
    spec = CaseSpec(lo=(0, 0, 0), hi=tuple(L), cells=tuple(n_cells),
                    grains=np.array([[*x0, d]]), density=rho_s, rho_f=rho_f, nu_f=mu / rho_f,
                    patches=dict(PERIODIC_XY), dt_dem=dt_dem, coupling_interval=20,
                    end_time=t_end, smoothing_length=sigma_d * d, drag=drag,
                    dump_interval=t_end / 100)
    case = write_case(_fresh(WORK / name), spec)
    wall = run_case(case, nprocs=1)
    t, vz = [], []
    for f in dump_files(case / "post"):
        fr = read_frame(f)
        t.append(fr.step * dt_dem)
        vz.append(float(fr.data["vz"].iloc[0]))
    t, vz = np.array(t), -np.array(vz)
    tail = t >= 0.8 * t[-1]
    u = float(vz[tail].mean())
    drift = float((vz[tail].max() - vz[tail].min()) / u)
    ut_sn = terminal_velocity(d, rho_s, rho_f, mu)
    ut_st = stokes_settling_speed(d, rho_s, rho_f, mu)
    ref = ut_st if reference == "Stokes" else ut_sn
    re = rho_f * u * d / mu
    log(f"  {name}: U = {u:.5g} m/s (Re = {re:.3g}), {reference} {ref:.5g} m/s, "
        f"error {100 * (u / ref - 1):+.2f} %, wall {wall:.0f} s")
    return _record(f"single_sphere_{name}", u, ref, 0.03, reference_law=reference, drag_model=drag,
                   reynolds=re, cell_size_d=cells_per_d, smoothing_length_d=sigma_d,
                   tail_variation=drift, wall_time_s=wall, series={"t": t.tolist(), "u": vz.tolist()})


# ---- 2. packed bed ----------------------------------------------------------------------------
def packed_bed(name: str, us: float, drag: str = "Gidaspow", d: float = 1e-3, rho_f: float = 1000.0,
               mu: float = 1e-3, phi: float | None = None, log=print) -> dict:
    """Fixed grains on a jittered bcc lattice (phi = 0.61, gaps of 0.04 d; or the lattice spaced
    for ``phi``, at most 0.66), fluid entering at the bottom at the superficial velocity ``us``."""
    rng = np.random.default_rng(11)
    # bcc cube edge 1.2 d (phi 0.606), or the edge of two grains per cube at phi; 10 cubes across,
    # cells of 2.5 cube edges (3 d at the default edge)
    a = 1.2 * d if phi is None else d * (math.pi / (3.0 * phi)) ** (1.0 / 3.0)
    if a * math.sqrt(3.0) / 2.0 < 1.01 * d:
        raise ValueError(f"packed_bed: phi = {phi} is too dense for a bcc lattice with gaps (at most 0.66)")
    dx = 2.5 * a
    nx, nz = 4, 20
    L = (nx * dx, nx * dx, nz * dx)
    z_bed = (4 * dx, 16 * dx)
    corners = lattice_grains((0, 0, z_bed[0]), (L[0], L[1], z_bed[1]), d, a)
    centres = corners.copy()
    centres[:, :3] += a / 2
    centres = centres[centres[:, 2] < z_bed[1]]
    grains = np.vstack([corners, centres])
    grains[:, :3] += 0.03 * d * (rng.random((len(grains), 3)) - 0.5)
    bed_volume = L[0] * L[1] * (z_bed[1] - z_bed[0])
    eps_bed = 1 - len(grains) * math.pi / 6 * d**3 / bed_volume
    patches = dict(PERIODIC_XY)
    patches["zmin"] = Patch("inlet", (0.0, 0.0, us))
    patches["zmax"] = Patch("outlet")
    dt_dem = 1e-5
    spec = CaseSpec(lo=(0, 0, 0), hi=L, cells=(nx, nx, nz), grains=grains, density=2500.0,
                    rho_f=rho_f, nu_f=mu / rho_f, g=0.0, patches=patches, dt_dem=dt_dem,
                    coupling_interval=50, end_time=0.02, smoothing_length=2.5 * d, drag=drag,
                    integrate=False, write_interval=0.02)
    case = write_case(_fresh(WORK / name), spec)
    wall = run_case(case, nprocs=1)
    last = foam.time_dirs(case)[-1][1]
    p = foam.read_field(last / "p")
    eps = foam.read_field(last / "voidfraction")
    zc = (np.arange(nz) + 0.5) * dx
    # p is stored x fastest, then y, then z: average each layer
    p_layer = p.reshape(nz, nx * nx).mean(axis=1) * rho_f
    eps_layer = eps.reshape(nz, nx * nx).mean(axis=1)
    inner = (zc > z_bed[0] + 3 * d * 2.5) & (zc < z_bed[1] - 3 * d * 2.5)
    slope = np.polyfit(zc[inner], p_layer[inner], 1)[0]
    eps_in = float(eps_layer[inner].mean())
    ref = ergun_gradient(eps_in, us, d, rho_f, mu)
    ck = 180.0 * mu * (1 - eps_in) ** 2 * us / (eps_in**3 * d * d)      # Carman-Kozeny
    re = rho_f * us * d / mu
    log(f"  {name}: -dP/dz = {-slope:.5g} Pa/m, Ergun {ref:.5g} Pa/m (eps {eps_in:.4f}, grains "
        f"{eps_bed:.4f}, Re_s = {re:.3g}), error {100 * (-slope / ref - 1):+.2f} %, wall {wall:.0f} s")
    return _record(f"packed_bed_{name}", float(-slope), ref, 0.05 if drag == "Gidaspow" else None,
                   reference_law="Ergun 1952", drag_model=drag, void_fraction=eps_in,
                   carman_kozeny=ck,
                   void_fraction_grains=eps_bed, superficial_velocity=us, reynolds_superficial=re,
                   n_grains=int(len(grains)), wall_time_s=wall,
                   profile={"z": zc.tolist(), "p": p_layer.tolist(), "eps": eps_layer.tolist()})


def _fresh(folder: Path) -> Path:
    """An empty case folder (a rerun never reads the last run's time folders)."""
    shutil.rmtree(folder, ignore_errors=True)
    return folder


# ---- 3. hindered settling ---------------------------------------------------------------------
def hindered_settling(name: str, phi: float, drag: str, d: float = 1e-3, rho_s: float = 2500.0,
                      rho_f: float = 1000.0, mu: float = 0.1, cell_d: float = 3.0,
                      sigma_d: float = 2.5, interval: int = 25, log=print) -> dict:
    """A homogeneous suspension settling between a floor and a lid (periodic in x, y): a box of
    12 d x 12 d x 48 d in cells of ``cell_d`` d."""
    rng = np.random.default_rng(int(phi * 1000) + 3)
    dx = cell_d * d
    n = tuple(int(round(k / cell_d)) for k in (12, 12, 48))
    L = tuple(np.array(n) * dx)
    n_grains = int(round(phi * L[0] * L[1] * L[2] / (math.pi / 6 * d**3)))
    grains = random_grains(n_grains, (0, 0, 0), L, d, rng)
    ut = stokes_settling_speed(d, rho_s, rho_f, mu)
    tau = rho_s * d * d / (18 * mu)
    dt_dem = 4e-5
    t_end = 0.3
    spec = CaseSpec(lo=(0, 0, 0), hi=L, cells=n, grains=grains, density=rho_s, rho_f=rho_f,
                    nu_f=mu / rho_f, patches=dict(PERIODIC_XY), dt_dem=dt_dem,
                    coupling_interval=interval, end_time=t_end, smoothing_length=sigma_d * d,
                    drag=drag, young_modulus=5e5,
                    dump_interval=0.01)
    case = write_case(_fresh(WORK / name), spec)
    wall = run_case(case, nprocs=1)
    vs, phis = _slab_settling(case, L, d, dt_dem, max(0.1, 20 * tau))
    v = float(np.mean(vs))
    phi_mid = float(np.mean(phis))
    log(f"  {name}: phi {phi_mid:.4f} (set {phi:.3f}), U = {v:.5g} m/s, U/U_Stokes = {v / ut:.4f}, "
        f"{n_grains} grains, wall {wall:.0f} s")
    return {"case": f"hindered_{name}", "phi": phi_mid, "phi_set": phi, "velocity": v,
            "stokes_velocity": ut, "drag_model": drag, "n_grains": n_grains, "wall_time_s": wall,
            "reynolds_stokes": rho_f * ut * d / mu}


def bcc_suspension(phi: float, d: float, width_d: float, height_d: float,
                   rng: np.random.Generator) -> tuple[np.ndarray, tuple[float, float, float]]:
    """Grains of a bcc lattice spaced for ``phi``, each moved at random by up to a quarter of the
    gap between neighbours (no overlaps), filling a box of about ``width_d`` d square and
    ``height_d`` d high whose sides are whole lattice cubes (so that x and y can be periodic).
    Random sequential addition jams near phi 0.38; the lattice reaches 0.68."""
    a = d * (math.pi / (3.0 * phi)) ** (1.0 / 3.0)
    gap = a * math.sqrt(3.0) / 2.0 - d
    if gap < 0.02 * d:
        raise ValueError(f"bcc_suspension: phi = {phi} is too dense for a bcc lattice with gaps")
    k, m = max(2, round(width_d * d / a)), max(2, round(height_d * d / a))
    L = (k * a, k * a, m * a)
    corners = lattice_grains((0, 0, 0), L, d, a)
    centres = corners.copy()
    centres[:, :3] += a / 2
    centres = centres[centres[:, 2] + a / 2 < L[2]]          # the last layer would touch the lid
    grains = np.vstack([corners, centres])
    grains[:, :3] += 0.5 * gap * (rng.random((len(grains), 3)) - 0.5)
    grains[:, :2] %= L[0]                                     # x and y are periodic
    return grains, L


#: dense hindered settling: the solid fractions (docs/validation-cfddem.md)
SETTLING_PHI = (0.2, 0.3, 0.4, 0.5)
#: Richardson & Zaki 1954's exponent for Re_t < 0.2
RZ_EXPONENT = 4.65


def dense_settling(name: str, phi: float, drag: str, d: float = 1e-3, rho_s: float = 2500.0,
                   rho_f: float = 1000.0, mu: float = 0.1, reuse: bool = False, log=print,
                   work: Path | None = None) -> dict:
    """A suspension on a jittered bcc lattice settling between a floor and a lid (periodic in x
    and y), cells of about 3 d, smoothing 2.5 d: the mean settling speed of the grains between
    0.3 and 0.6 of the height (as :func:`hindered_settling`), against Richardson-Zaki at the
    lattice's phi (the suspension there keeps its initial phi until the sediment or the clear
    layer arrives; a slab count of grain centres is biased by the lattice's layers by about
    1 %).  ``reuse``: measure a finished case folder again instead of rerunning it; ``work``: the
    folder of the case folders (default runs/cfddem_validation)."""
    rng = np.random.default_rng(int(phi * 1000) + 7)
    grains, L = bcc_suspension(phi, d, 12.0, 48.0, rng)
    phi_lattice = len(grains) * math.pi / 6 * d**3 / (L[0] * L[1] * L[2])
    n = tuple(max(1, int(round(x / (3.0 * d)))) for x in L)
    ut = stokes_settling_speed(d, rho_s, rho_f, mu)
    tau = rho_s * d * d / (18 * mu)
    # the drag is held over a coupling interval: in a dense suspension it relaxes a grain's slip
    # in tau / F(phi), about 0.1 ms at phi 0.5, so the interval is 20 us (the ladder's 1 ms lost
    # grains at phi 0.4, docs/validation-cfddem.md)
    dt_dem, end_time = 1e-5, 0.2
    spec = CaseSpec(lo=(0, 0, 0), hi=L, cells=n, grains=grains, density=rho_s, rho_f=rho_f,
                    nu_f=mu / rho_f, patches=dict(PERIODIC_XY), dt_dem=dt_dem,
                    coupling_interval=2, end_time=end_time, smoothing_length=2.5 * d, drag=drag,
                    young_modulus=5e5, dump_interval=0.01)
    case = (WORK if work is None else Path(work)) / name
    last = dump_files(case / "post")[-1:] if (case / "post").is_dir() else []
    if reuse and last and round(read_frame(last[0]).step * dt_dem, 6) >= end_time:
        log_text = (case / "log.solver").read_text() if (case / "log.solver").is_file() else ""
        clock = re.findall(r"ClockTime = ([0-9.]+) s", log_text)
        wall = float(clock[-1]) if clock else float("nan")
    else:
        case = write_case(_fresh(case), spec)
        wall = run_case(case, nprocs=1)
    vs, phis = _slab_settling(case, L, d, dt_dem, max(0.1, 20 * tau), n_grains=len(grains))
    v, phi_mid = float(np.mean(vs)), float(np.mean(phis))
    if not (vs and np.isfinite(v)):
        raise RuntimeError(f"dense_settling {name}: no finite settling speed")
    eps = 1.0 - phi_lattice
    rz = ut * eps**RZ_EXPONENT
    ck = ut * eps**3 / (10.0 * phi_mid)       # Carman-Kozeny's bed resistance, as a settling speed
    log(f"  {name}: phi {phi_lattice:.4f} (set {phi:.2f}, slab count {phi_mid:.4f}), U/U_Stokes "
        f"{v / ut:.4f}, over RZ {v / rz:.3f}, over CK {v / ck:.3f}, {len(grains)} grains, wall {wall:.0f} s")
    return {"phi_set": phi, "phi": phi_lattice, "phi_slab": phi_mid, "drag": drag, "velocity_m_s": v,
            "stokes_velocity_m_s": ut, "over_stokes": v / ut, "richardson_zaki_m_s": rz,
            "over_richardson_zaki": v / rz, "carman_kozeny_m_s": ck, "over_carman_kozeny": v / ck,
            "frame_std_m_s": float(np.std(vs)), "n_grains": int(len(grains)),
            "reynolds_stokes": rho_f * ut * d / mu, "wall_time_s": wall}


def _slab_settling(case: Path, L, d: float, dt_dem: float, t_start: float,
                   n_grains: int | None = None) -> tuple[list[float], list[float]]:
    """Per dump from ``t_start`` on: the mean settling speed and the solid fraction of the grains
    between 0.3 and 0.6 of the box height.  ``n_grains``: refuse a dump that has lost grains."""
    vs, phis = [], []
    for f in dump_files(case / "post"):
        fr = read_frame(f)
        if fr.step * dt_dem < t_start:
            continue
        df = fr.data
        if n_grains is not None and len(df) != n_grains:
            raise RuntimeError(f"{case.name}: {n_grains - len(df)} grains lost")
        mid = (df["z"] > 0.3 * L[2]) & (df["z"] < 0.6 * L[2])
        vs.append(-float(df.loc[mid, "vz"].mean()))
        phis.append(float(mid.sum() * math.pi / 6 * d**3 / (L[0] * L[1] * 0.3 * L[2])))
    return vs, phis


def richardson_zaki_fit(points: list[dict]) -> tuple[float, float]:
    """n and U_i of U = U_i eps^n (least squares in logs)."""
    eps = np.array([1 - p["phi"] for p in points])
    u = np.array([p["velocity"] for p in points])
    n, ln_ui = np.polyfit(np.log(eps), np.log(u), 1)
    return float(n), float(math.exp(ln_ui))


# ---- driver -----------------------------------------------------------------------------------
def accuracy_cost(log=print) -> list[dict]:
    """Cell size, smoothing length and coupling interval against error and wall time.

    Hindered settling at phi = 0.1 (Di Felice; error of the settling velocity against
    Richardson-Zaki with n = 4.65 and U_t of Stokes) and the fixed bed at Re_s = 1 (Gidaspow;
    error against Ergun).  One knob at a time from the ladder's settings (cells 3 d, smoothing
    2.5 d, 25 DEM steps per fluid step).
    """
    WORK.mkdir(parents=True, exist_ok=True)
    rows = []

    def hs(tag: str, **kw) -> None:
        r = hindered_settling(f"acc_{tag}", 0.1, "DiFelice", log=log, **kw)
        ref = r["stokes_velocity"] * (1 - r["phi"]) ** 4.65
        rows.append({"case": "hindered_phi0.1_DiFelice", "knob": tag.split("_")[0], "setting": kw,
                     "error": r["velocity"] / ref - 1, "wall_time_s": r["wall_time_s"]})

    for c in (2.0, 3.0, 4.0, 6.0):
        hs(f"cell_{c:g}", cell_d=c)
    for sg in (1.5, 2.5, 4.0):
        hs(f"sigma_{sg:g}", sigma_d=sg)
    for n in (2, 25, 100, 250):
        hs(f"interval_{n}", interval=n)
    return rows


def conservation(cases: list[Path]) -> list[dict]:
    """Volume and momentum bookkeeping over every exchange of ``cases`` (their coupling.dat):
    grain + fluid volume against the cells' volume, and the drag on the grains against the
    momentum taken from the fluid (relative to the drag's scale), as maxima over all exchanges."""
    vol, mom = 0.0, 0.0
    for case in cases:
        c = read_coupling_log(case)
        vol = max(vol, float(np.max(np.abs(c["volGrains"] + c["volFluid"] - c["volCells"])
                                    / c["volCells"])))
        rows = c["dragScale"] > 0
        if rows.any():
            diff = np.linalg.norm(c.vec("dragGrains") - c.vec("takenFluid"), axis=1)
            mom = max(mom, float(np.max(diff[rows] / c["dragScale"][rows])))
    extra = {"reference_law": "exact bookkeeping (0)", "n_cases": len(cases)}
    return [{"case": "volume_grains_plus_fluid_vs_cells", "measured": vol, "reference": 0.0,
             "relative_error": vol, "tolerance": 1e-10, "passed": bool(vol <= 1e-10), **extra},
            {"case": "drag_on_grains_vs_momentum_from_fluid", "measured": mom, "reference": 0.0,
             "relative_error": mom, "tolerance": 1e-8, "passed": bool(mom <= 1e-8), **extra}]


def run_all(quick: bool = False, log=print) -> list[dict]:
    """Run the ladder, return the records (also written to validation.json)."""
    WORK.mkdir(parents=True, exist_ok=True)
    t_start = time.time()
    records: list[dict] = []
    log("slumplab validate-cfddem: single sphere")
    records.append(single_sphere("stokes", d=1e-3, rho_s=2500, rho_f=1000, mu=1.0, t_end=2.0,
                                 dt_cfd=5e-3, reference="Stokes", log=log))
    records.append(single_sphere("re40", d=0.5e-3, rho_s=2500, rho_f=1000, mu=1e-3, t_end=0.25,
                                 dt_cfd=1e-3, n_cells=(24, 24, 32), log=log))
    log("slumplab validate-cfddem: packed bed (Ergun)")
    for us, tag in ((1e-3, "re1"), (2e-2, "re20")):
        records.append(packed_bed(f"{tag}_Gidaspow", us, "Gidaspow", log=log))
        if not quick:
            for drag in ("DiFelice", "Beetstra"):
                records.append(packed_bed(f"{tag}_{drag}", us, drag, log=log))
    log("slumplab validate-cfddem: hindered settling (Richardson-Zaki)")
    # Gidaspow is Ergun below eps = 0.8: its Wen-Yu branch (the one Richardson-Zaki speaks to)
    # is tested where no cell comes near that switch
    fractions = {"Gidaspow": (0.03, 0.06, 0.1, 0.15), "DiFelice": (0.05, 0.1, 0.15, 0.2)}
    for drag in (("Gidaspow",) if quick else ("Gidaspow", "DiFelice")):
        pts = [hindered_settling(f"{drag}_phi{phi:.2f}", phi, drag, log=log)
               for phi in fractions[drag]]
        n, ui = richardson_zaki_fit(pts)
        log(f"  {drag}: n = {n:.3f} (Richardson-Zaki 4.65), U_i/U_Stokes = {ui / pts[0]['stokes_velocity']:.3f}")
        records.append(_record(f"richardson_zaki_exponent_{drag}", n, 4.65, 0.10,
                               reference_law="Richardson & Zaki 1954, n = 4.65 (Re < 0.2)",
                               drag_model=drag, intercept_velocity=ui, points=pts))
    # every case of this ladder run (their folders are made afresh), at every exchange
    cases = sorted(p.parent.parent for p in WORK.glob("*/postProcessing/coupling.dat")
                   if p.stat().st_mtime >= t_start)
    records.extend(conservation(cases))
    log(f"  bookkeeping over {len(cases)} cases: volume {records[-2]['measured']:.2g}, "
        f"momentum {records[-1]['measured']:.2g}")
    return records


def _save(fig, name: str) -> Path:
    """Save ``fig`` to ``docs/figures/<name>`` and close it."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    path = FIGURES / name
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot(records: list[dict]) -> list[Path]:
    """Figures of the ladder into docs/figures/."""
    import matplotlib.pyplot as plt

    FIGURES.mkdir(parents=True, exist_ok=True)
    out = []
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    for ax, r in zip(axes, [r for r in records if r["case"].startswith("single_sphere")]):
        t, u = np.array(r["series"]["t"]), np.array(r["series"]["u"])
        ax.plot(t, u / r["reference"], label="slumpCfdDemFoam")
        ax.axhline(1.0, color="k", ls="--", label=r["reference_law"])
        ax.fill_between([t[0], t[-1]], 0.97, 1.03, color="0.85", label="±3 %")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("U / U_ref")
        ax.set_ylim(0, 1.2)
        ax.set_title(f"{r['case']} (Re = {r['reynolds']:.2g})")
        ax.legend(fontsize=8, loc="lower right")
    out.append(_save(fig, "cfddem_single_sphere.png"))

    beds = [r for r in records if r["case"].startswith("packed_bed")]
    if beds:
        fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(9, 3.8))
        ref = next(r for r in beds if r["drag_model"] == "Gidaspow")
        z, pz, ez = (np.array(ref["profile"][k]) for k in ("z", "p", "eps"))
        ax0.plot(1e3 * z, pz, "o-", ms=3, label="p - p_hydrostatic (layer mean)")
        ax0.set_xlabel("z [mm]")
        ax0.set_ylabel("p [Pa]")
        ax0b = ax0.twinx()
        ax0b.plot(1e3 * z, ez, "s--", ms=3, color="C1", label="void fraction")
        ax0b.set_ylabel("eps", color="C1")
        ax0.set_title(f"fixed bed, {ref['drag_model']}, Re = {ref['reynolds_superficial']:.2g}")
        ax0.legend(fontsize=7, loc="upper right")
        models = sorted({r["drag_model"] for r in beds})
        for k, m in enumerate(models):
            rs = [r for r in beds if r["drag_model"] == m]
            ax1.semilogx([r["reynolds_superficial"] for r in rs],
                         [r["measured"] / r["reference"] for r in rs], "o-", label=m)
        ax1.axhspan(0.95, 1.05, color="0.85", label="Ergun ± 5 %")
        ax1.axhline(1.0, color="k", ls="--", lw=0.8)
        ax1.set_xlabel("Re (superficial)")
        ax1.set_ylabel("(-dP/dz) / Ergun")
        ax1.legend(fontsize=8)
        out.append(_save(fig, "cfddem_packed_bed.png"))

    rz = [r for r in records if r["case"].startswith("richardson_zaki")]
    if rz:
        fig, ax = plt.subplots(figsize=(5, 4))
        e = np.linspace(0.75, 1.0, 50)
        for r in rz:
            pts = r["points"]
            eps = np.array([1 - p["phi"] for p in pts])
            u = np.array([p["velocity"] / p["stokes_velocity"] for p in pts])
            h = ax.plot(eps, u, "o", label=f"{r['drag_model']}: n = {r['measured']:.2f}")
            ax.plot(e, r["intercept_velocity"] / pts[0]["stokes_velocity"] * e ** r["measured"],
                    color=h[0].get_color(), lw=0.8)
        ax.plot(e, e**4.65, "k--", label="Richardson-Zaki, n = 4.65")
        ax.set_xlabel("void fraction eps")
        ax.set_ylabel("U / U_Stokes")
        ax.legend(fontsize=8)
        out.append(_save(fig, "cfddem_hindered_settling.png"))
    return out


def plot_submerged(runs: list[Path]) -> Path:
    """Basal excess pore pressure (under the column, x = L0/4) and front position of submerged
    collapse runs (engine cfddem), for docs/figures/cfddem_submerged_collapse.png."""
    import matplotlib.pyplot as plt
    import pandas as pd

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(9, 3.6))
    for run in runs:
        run = Path(run)
        summ = json.loads((run / "summary.json").read_text())
        a = np.loadtxt(run / "basal_pressure.csv", delimiter=",", skiprows=1)
        w = summ["basal_pressure"]["buoyant_column_weight_Pa"]
        k = max(1, int(round(0.005 / summ["fluid_timestep_s"])))      # 5 ms running mean
        p = np.convolve(a[:, 1], np.ones(k) / k, mode="same")
        label = f"{summ['scene']} (phi0 = {summ['initial_volume_fraction']:.3f})"
        ax0.plot(a[:, 0], p / w, label=label)
        ts = pd.read_csv(run / "timeseries.csv")
        L0 = summ["runout_m"] / (1 + summ["runout_normalized"])
        ax1.plot(ts["t"], (ts["front"] - L0) / L0, label=label)
    ax0.axhline(0, color="k", lw=0.6)
    ax0.set_xlabel("t after gate removal [s]")
    ax0.set_ylabel("basal excess pore pressure / (rho' g H0 phi0)")
    ax0.set_title("under the column, x = L0/4 (5 ms mean)")
    ax0.legend(fontsize=7)
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("(L - L0) / L0")
    ax1.legend(fontsize=7)
    fig.tight_layout()
    out = FIGURES / "cfddem_submerged_collapse.png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def _slim(records: list[dict]) -> list[dict]:
    """Records for the tracked json: the time series are kept short."""
    slim = []
    for r in records:
        r = dict(r)
        if "series" in r:
            t, u = r["series"]["t"], r["series"]["u"]
            step = max(1, len(t) // 25)
            r["series"] = {"t": t[::step], "u": u[::step]}
        slim.append(r)
    return slim


def _rel(path: Path) -> str:
    return str(Path(path).resolve().relative_to(REPO))


# ---- stages -------------------------------------------------------------------------------------
def ladder(args: argparse.Namespace) -> None:
    """Run the ladder, write validation.json and the figures; exit 1 when out of tolerance."""
    t0 = time.perf_counter()
    records = run_all(quick=args.quick)
    OUT_JSON.parent.mkdir(parents=True, exist_ok=True)
    OUT_JSON.write_text(json.dumps(_slim(records), indent=1) + "\n")
    figs = plot(records)
    failed = [r["case"] for r in records if r["passed"] is False]
    print(f"slumplab validate-cfddem: {len(records)} records -> {_rel(OUT_JSON)}; figures "
          + ", ".join(_rel(f) for f in figs)
          + f"; {time.perf_counter() - t0:.0f} s; " + ("all within tolerance" if not failed else
                                                       "OUT OF TOLERANCE: " + ", ".join(failed)))
    if failed:
        raise SystemExit(1)


def figures(args: argparse.Namespace) -> None:
    """Redraw the figures from validation.json."""
    figs = plot(json.loads(OUT_JSON.read_text()))
    print("slumplab validate-cfddem: " + ", ".join(_rel(f) for f in figs))


def accuracy(args: argparse.Namespace) -> None:
    """Cell size, smoothing length and coupling interval against error and wall time."""
    rows = accuracy_cost()
    ACCURACY_JSON.write_text(json.dumps(rows, indent=1) + "\n")
    for r in rows:
        print(f"| {r['knob']} | {r['setting']} | {100 * r['error']:+.2f} % | {r['wall_time_s']:.1f} s |")


def submerged(args: argparse.Namespace) -> None:
    """Basal pressure and front of the finished submerged collapse runs of ``--runs``."""
    if not args.runs:
        raise SystemExit("cfddem_validation: stage submerged needs --runs RUN [RUN ...]")
    print(_rel(plot_submerged([Path(r) for r in args.runs])))


#: bed permeability: the solid fractions and the superficial Reynolds number (docs/validation-cfddem.md)
PERMEABILITY_PHI = (0.50, 0.55, 0.58, 0.62)
PERMEABILITY_RE = 0.1


def permeability(args: argparse.Namespace) -> None:
    """Fixed beds at phi 0.50-0.62 in Stokes flow, each drag law against Carman-Kozeny and
    Ergun (criteria B1-B3 of docs/validation-cfddem.md) -> docs/data/cfddem_bed_permeability.csv."""
    import pandas as pd
    from studies._study import DOCS_DATA
    d, rho_f, mu = 1e-3, 1000.0, 1e-3
    us = PERMEABILITY_RE * mu / (rho_f * d)
    rows = []
    for phi in PERMEABILITY_PHI:
        for drag in ("DiFelice", "Gidaspow", "Beetstra"):
            r = packed_bed(f"perm_phi{phi:.2f}_{drag}", us, drag, d=d, rho_f=rho_f, mu=mu, phi=phi)
            rows.append({"phi_set": phi, "phi": 1 - r["void_fraction"], "drag": drag,
                         "dpdz_Pa_per_m": r["measured"], "ergun": r["reference"],
                         "carman_kozeny": r["carman_kozeny"],
                         "over_ergun": r["measured"] / r["reference"],
                         "over_carman_kozeny": r["measured"] / r["carman_kozeny"],
                         "wall_time_s": r["wall_time_s"]})
    df = pd.DataFrame(rows)
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    out = DOCS_DATA / "cfddem_bed_permeability.csv"
    df.to_csv(out, index=False, float_format="%.5g")
    by = df.groupby("drag")
    off_ck = by["over_carman_kozeny"].apply(lambda x: float(np.mean(np.abs(x - 1))))
    checks = {
        "B1_gidaspow_is_ergun": bool((df[df.drag == "Gidaspow"]["over_ergun"] - 1).abs().max() <= 0.05),
        "B2_beetstra_closest_to_ck": bool(off_ck.idxmin() == "Beetstra"
                                          and (df[df.drag == "Beetstra"]["over_carman_kozeny"] - 1).abs().max() <= 0.05),
        "B3_difelice_range": bool(df[df.drag == "DiFelice"]["over_carman_kozeny"].between(0.65, 0.80).all()),
        "closest_to_carman_kozeny": off_ck.idxmin(), "mean_abs_deviation_from_ck": off_ck.to_dict()}
    print(df.to_string(index=False))
    print(json.dumps(checks, indent=2))
    print(f"cfddem_validation: wrote {_rel(out)}")


def settling(args: argparse.Namespace) -> None:
    """Hindered settling at phi 0.2-0.5 for each drag law against Richardson-Zaki (criteria
    S1-S4 of docs/validation-cfddem.md) -> docs/data/cfddem_dense_settling.csv and a figure."""
    import pandas as pd
    from analysis._figures import save_figure
    from studies._study import DOCS_DATA
    rows = []
    out = DOCS_DATA / "cfddem_dense_settling.csv"
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    for drag in ("DiFelice", "Gidaspow", "Beetstra"):
        for phi in SETTLING_PHI:
            rows.append(dense_settling(f"settle_phi{phi:.2f}_{drag}", phi, drag, reuse=args.reuse))
            pd.DataFrame(rows).to_csv(out, index=False, float_format="%.5g")
    df = pd.DataFrame(rows)
    off = df.groupby("drag")["over_richardson_zaki"].apply(lambda x: float(np.mean(np.abs(x - 1))))
    ladder = _ladder_point("hindered_DiFelice_phi0.20")
    ladder_dif = None if ladder is None else ladder[0]
    dif02 = df[(df.drag == "DiFelice") & (df.phi_set == 0.2)].iloc[0]
    beet = df[(df.drag == "Beetstra") & (df.phi_set >= 0.3)]["over_richardson_zaki"]
    checks = {
        "S1_lattice_matches_random_DiFelice_phi0.2": (
            None if ladder_dif is None else bool(abs(dif02.velocity_m_s / ladder_dif - 1) <= 0.05)),
        "S1_ratio": None if ladder_dif is None else float(dif02.velocity_m_s / ladder_dif),
        # the same at equal phi: each against Richardson-Zaki at its own phi
        "S1_ratio_over_rz": None if ladder is None else float(
            dif02.over_richardson_zaki / (ladder[0] / (ladder[2] * (1 - ladder[1]) ** RZ_EXPONENT))),
        "S2_difelice_closest_to_rz_within_15pc": bool(
            off.idxmin() == "DiFelice"
            and (df[df.drag == "DiFelice"]["over_richardson_zaki"] - 1).abs().max() <= 0.15),
        "S3_beetstra_0.55_0.80_of_rz": bool(beet.between(0.55, 0.80).all()),
        "closest_to_richardson_zaki": off.idxmin(), "mean_abs_deviation_from_rz": off.to_dict()}
    print(df[["drag", "phi_set", "phi", "over_stokes", "over_richardson_zaki",
              "over_carman_kozeny", "n_grains", "wall_time_s"]].to_string(index=False))
    print(json.dumps(checks, indent=2))
    (DOCS_DATA / "cfddem_dense_settling_checks.json").write_text(json.dumps(checks, indent=2) + "\n")

    def draw():
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4.5))
        eps = np.linspace(0.48, 0.82, 50)
        ax.plot(eps, eps**RZ_EXPONENT, "k-", label=f"Richardson-Zaki, n = {RZ_EXPONENT}")
        ax.plot(eps, eps**3 / (10 * (1 - eps)), "k--", label="Carman-Kozeny bed, eps^3 / (10 phi)")
        for drag, g in df.groupby("drag"):
            ax.plot(1 - g.phi, g.over_stokes, "o", label=f"CFD-DEM, {drag}")
        ax.set_yscale("log")
        ax.set_xlabel("void fraction eps")
        ax.set_ylabel("settling speed / Stokes speed")
        ax.set_title("Hindered settling, Re_t = 0.08", fontsize=10)
        ax.legend(fontsize=7)
        return fig

    print("cfddem_validation: wrote", _rel(out), _rel(save_figure(draw, DOCS_FIGURES / "cfddem_dense_settling.png")))


#: the blend's stage (criteria M1-M3 of docs/validation-cfddem.md)
BLEND_BED_PHI = (0.525, 0.55, 0.58, 0.62)


def blend(args: argparse.Namespace) -> None:
    """The Di Felice-Beetstra blend: fixed beds at phi 0.525-0.62 and the suspension at phi 0.5
    (criteria M1-M3 of docs/validation-cfddem.md) -> docs/data/cfddem_drag_blend.csv and
    docs/data/cfddem_drag_blend_checks.json."""
    import pandas as pd
    from slumpcore import drag_blend_weight
    from studies._study import DOCS_DATA
    d, rho_f, mu = 1e-3, 1000.0, 1e-3
    us = PERMEABILITY_RE * mu / (rho_f * d)
    rows = []
    beds = [(phi, "DiFeliceBeetstra") for phi in BLEND_BED_PHI]
    beds += [(0.525, "DiFelice"), (0.525, "Beetstra")]
    for phi, drag in beds:
        r = packed_bed(f"perm_phi{phi:.3f}_{drag}", us, drag, d=d, rho_f=rho_f, mu=mu, phi=phi)
        rows.append({"case": "bed", "phi_set": phi, "phi": 1 - r["void_fraction"], "drag": drag,
                     "weight": drag_blend_weight(1 - r["void_fraction"]), "measured": r["measured"],
                     "carman_kozeny": r["carman_kozeny"], "over_carman_kozeny": r["measured"] / r["carman_kozeny"],
                     "richardson_zaki": None, "over_richardson_zaki": None, "wall_time_s": r["wall_time_s"]})
    # phi 0.5 is M2's point (the lattice comes out at 0.493, below the window: weight 0); 0.525, the
    # window's middle, was added after the review of M2 and is reported, not a criterion
    for phi, drag in ((0.5, "DiFeliceBeetstra"), (0.525, "DiFeliceBeetstra"), (0.525, "DiFelice"),
                      (0.525, "Beetstra")):
        r = dense_settling(f"settle_phi{phi:.{2 if phi == 0.5 else 3}f}_{drag}", phi, drag, reuse=args.reuse)
        rows.append({"case": "settling", "phi_set": phi, "phi": r["phi"], "drag": drag,
                     "weight": drag_blend_weight(r["phi"]), "measured": r["velocity_m_s"],
                     "carman_kozeny": r["carman_kozeny_m_s"], "over_carman_kozeny": r["over_carman_kozeny"],
                     "richardson_zaki": r["richardson_zaki_m_s"], "over_richardson_zaki": r["over_richardson_zaki"],
                     "wall_time_s": r["wall_time_s"]})
    df = pd.DataFrame(rows)
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    out = DOCS_DATA / "cfddem_drag_blend.csv"
    df.to_csv(out, index=False, float_format="%.5g")
    bed = df[(df.case == "bed") & (df.drag == "DiFeliceBeetstra")]
    mid = {k: float(df[(df.case == "bed") & (df.phi_set == 0.525) & (df.drag == k)]["measured"].iloc[0])
           for k in ("DiFelice", "Beetstra", "DiFeliceBeetstra")}
    m3 = mid["DiFeliceBeetstra"] / (0.5 * (mid["DiFelice"] + mid["Beetstra"])) - 1
    settle = df[(df.case == "settling") & (df.phi_set == 0.5)].iloc[0]
    checks = {
        "M1_beds_within_3pc_of_ck": bool((bed[bed.phi_set >= 0.55]["over_carman_kozeny"] - 1).abs().max() <= 0.03),
        "M1_over_ck": bed[bed.phi_set >= 0.55]["over_carman_kozeny"].round(4).tolist(),
        "M2_suspension_within_10pc_of_rz": bool(abs(settle.over_richardson_zaki - 1) <= 0.10),
        "M2_over_rz": round(float(settle.over_richardson_zaki), 4),
        "M3_midpoint_within_2pc_of_mean": bool(abs(m3) <= 0.02), "M3_deviation": round(float(m3), 5),
        "M3_weight_at_midpoint": round(float(bed[bed.phi_set == 0.525]["weight"].iloc[0]), 4)}
    checks["default_rule_blend_becomes_default"] = checks["M1_beds_within_3pc_of_ck"] and checks["M2_suspension_within_10pc_of_rz"]
    print(df.to_string(index=False))
    print(json.dumps(checks, indent=2))
    (DOCS_DATA / "cfddem_drag_blend_checks.json").write_text(json.dumps(checks, indent=2) + "\n")
    print(f"cfddem_validation: wrote {_rel(out)}")


#: the sheared-bed check of the bed stabilisation (criteria T1-T2 of docs/validation-cfddem.md):
#: name -> (coupling interval: an int is DEM steps, "bed" the scene's own, a float a multiple of
#: the scene's own; c; reaction)
STAB_SHEAR = {"ref": (1, 0.0, "none"), "n_bed": ("bed", 0.0, "none"), "fluid_1x": (1.0, 1.0, "fluid"),
              "fluid_3x": (3.0, 1.0, "fluid"), "none_3x": (3.0, 1.0, "none")}
STAB_SHEAR_SCENE = REPO / "tests" / "data" / "tiny_immersed_incline.yaml"


#: realisations of the T3 stage (added after T2 failed, docs/validation-cfddem.md): these runs
#: again with other seeds (other bases and deposits)
STAB_SHEAR_SEEDED = ("ref", "n_bed", "fluid_1x")


def _stab_shear_run(name: str, n_bed: int | None, realisation: int = 0) -> dict:
    from slumplab.run import run_scene
    from slumplab.scene import parse_yaml, scene_from_dict
    n, c, reaction = STAB_SHEAR[name]
    raw = parse_yaml(STAB_SHEAR_SCENE.read_text())
    raw["name"] = f"stab-shear-{name}"
    if realisation:
        from slumplab.engines.column import realisation_seed
        # the step of the committed T3 runs (docs/data/cfddem_stabilisation_shear_realisations.csv)
        raw["seed"] = realisation_seed(raw.get("seed", 15485863), realisation, step=1000)
        raw["name"] += f"-s{realisation}"
        name = f"{name}_s{realisation}"
    fid = raw.setdefault("fidelity", {})
    fid.update({"bed_stabilisation": c, "bed_stabilisation_reaction": reaction})
    if n != "bed":
        fid["coupling_interval"] = n if isinstance(n, int) else int(round(n * n_bed))
    folder = WORK / f"stab_shear_{name}"
    if (folder / "DONE").is_file():
        return json.loads((folder / "summary.json").read_text())
    return run_scene(scene_from_dict(raw), folder, nprocs=1, force=True)


def stabilisation_shear(args: argparse.Namespace) -> None:
    """The bed stabilisation with and without its reaction on the tiny immersed incline, against
    the unstabilised 1-step reference (criteria T1-T2 of docs/validation-cfddem.md) ->
    docs/data/cfddem_stabilisation_shear.csv."""
    import pandas as pd
    from studies._study import DOCS_DATA
    res = {"n_bed": _stab_shear_run("n_bed", None)}
    n_bed = int(res["n_bed"]["coupling_interval"])
    for name in ("fluid_1x", "fluid_3x", "none_3x", "ref"):
        res[name] = _stab_shear_run(name, n_bed)
    flows = {k: np.atleast_2d(np.loadtxt(WORK / f"stab_shear_{k}" / "flow.txt", comments="#")) for k in res}
    t_ref, u_ref = flows["ref"][:, 0], flows["ref"][:, 3]
    rows = []
    for k, r in res.items():
        t, u = flows[k][:, 0], flows[k][:, 3]
        sel = (t_ref >= t.min()) & (t_ref <= min(t.max(), 0.8 + 1e-9))
        dev = float(np.max(np.abs(np.interp(t_ref[sel], t, u) - u_ref[sel])) / np.max(np.abs(u_ref)))
        rows.append({"run": k, "coupling_interval": r["coupling_interval"], "bed_stabilisation": STAB_SHEAR[k][1],
                     "reaction": STAB_SHEAR[k][2], "mu_c": r["mu_bulk"], "mu_c_window_std": r["mu_bulk_std"],
                     "P_over_Wn": r["buoyant_load_ratio"], "J": r["J_bulk"], "phi": r["phi_bulk"],
                     "fluid_shear_share": r["fluid_shear_share"], "vx_final": r["vx_mean_final"],
                     "transient_deviation": dev, "solver_time_s": r.get("solver_time_s")})
    df = pd.DataFrame(rows)
    ref = df[df.run == "ref"].iloc[0]
    df["mu_c_change"] = df["mu_c"] / ref["mu_c"] - 1
    df["P_over_Wn_change"] = df["P_over_Wn"] / ref["P_over_Wn"] - 1
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    df.to_csv(DOCS_DATA / "cfddem_stabilisation_shear.csv", index=False, float_format="%.5g")
    print(df.to_string(index=False))
    ok = lambda k: bool(df[df.run == k].eval("abs(mu_c_change) < 0.02 and abs(P_over_Wn_change) < 0.02 "
                                              "and transient_deviation < 0.05").iloc[0])
    print(json.dumps({"T1_fluid_1x": ok("fluid_1x"), "T1_fluid_3x": ok("fluid_3x"),
                      "T2_noise_floor_within_bounds": ok("n_bed"), "none_3x_within_bounds": ok("none_3x")}, indent=2))
    if args.seeds > 1:
        _stab_shear_realisations(args.seeds, n_bed)


def _stab_shear_realisations(n_seeds: int, n_bed: int) -> None:
    """T3: the runs of STAB_SHEAR_SEEDED in ``n_seeds`` realisations; a change against ref is
    resolved when the mean difference exceeds 2 standard errors of it ->
    docs/data/cfddem_stabilisation_shear_realisations.csv."""
    import pandas as pd
    from studies._study import DOCS_DATA
    rows = []
    for k in range(n_seeds):
        for name in STAB_SHEAR_SEEDED:
            r = _stab_shear_run(name, n_bed, k)
            rows.append({"run": name, "realisation": k, "coupling_interval": r["coupling_interval"],
                         "mu_c": r["mu_bulk"], "P_over_Wn": r["buoyant_load_ratio"], "J": r["J_bulk"],
                         "phi": r["phi_bulk"], "vx_final": r["vx_mean_final"]})
    df = pd.DataFrame(rows)
    df.to_csv(DOCS_DATA / "cfddem_stabilisation_shear_realisations.csv", index=False, float_format="%.5g")
    print(df.to_string(index=False))
    g = df.groupby("run")
    for q in ("mu_c", "P_over_Wn"):
        ref_m, ref_s = g[q].mean()["ref"], g[q].std()["ref"]
        for name in ("n_bed", "fluid_1x"):
            m, sd, n = g[q].mean()[name], g[q].std()[name], g[q].count()[name]
            se = math.sqrt((sd**2 + ref_s**2) / n)
            diff = m / ref_m - 1
            print(f"  T3 {q}: {name} {m:.4f} against ref {ref_m:.4f} ({diff:+.1%}; 2 standard errors "
                  f"{2 * se / ref_m:.1%}): {'resolved' if abs(m - ref_m) > 2 * se else 'not resolved'}")


#: the small submerged pair on the old and the new defaults (docs/validation-cfddem.md, "What the
#: new defaults do to a collapse"): name -> (drag law, stabilisation reaction)
DEFAULTS_VARIANTS = {"old": ("DiFelice", "none"), "blend": ("DiFeliceBeetstra", "none"),
                     "reaction": ("DiFeliceBeetstra", "fluid")}


def new_defaults(args: argparse.Namespace) -> None:
    """cfddem_cases/scenes/submerged_{loose,dense}.yaml on the old defaults, the blend alone and
    the new defaults, two runs at a time on one rank each -> docs/data/cfddem_new_defaults.csv."""
    from concurrent.futures import ThreadPoolExecutor

    import pandas as pd
    from slumplab.run import run_scene
    from slumplab.scene import parse_yaml, scene_from_dict
    from studies._study import DOCS_DATA

    def one(job):
        state, name = job
        drag, reaction = DEFAULTS_VARIANTS[name]
        raw = parse_yaml((REPO / "cfddem_cases" / "scenes" / f"submerged_{state}.yaml").read_text())
        raw["fidelity"].update({"drag_law": drag, "bed_stabilisation_reaction": reaction})
        raw["name"] = f"{raw['name']}-{name}"
        folder = WORK / f"defaults_{state}_{name}"
        if (folder / "DONE").is_file():
            return json.loads((folder / "summary.json").read_text())
        if (folder / "FAILED").is_file():
            return {"failed": (folder / "FAILED").read_text().strip()}
        try:
            return run_scene(scene_from_dict(raw), folder, nprocs=1, force=True, log=lambda *_: None)
        except Exception as exc:          # a crashed run is a result here, recorded and reported
            msg = " ".join(str(exc).split())[:300]
            (folder / "FAILED").write_text(msg + "\n")
            return {"failed": msg}

    jobs = [(s_, n) for s_ in ("loose", "dense") for n in DEFAULTS_VARIANTS]
    with ThreadPoolExecutor(2) as ex:
        res = list(ex.map(one, jobs))
    rows = []
    for (state, name), r in zip(jobs, res):
        if "failed" in r:
            rows.append({"pile": state, "variant": name, "drag_law": DEFAULTS_VARIANTS[name][0],
                         "reaction": DEFAULTS_VARIANTS[name][1], "failed": r["failed"]})
            continue
        bp = r["basal_pressure"]
        rows.append({"pile": state, "variant": name, "drag_law": DEFAULTS_VARIANTS[name][0],
                     "reaction": DEFAULTS_VARIANTS[name][1], "phi0": r.get("initial_volume_fraction"),
                     "runout": r.get("runout_normalized"), "height": r.get("final_height_normalized"),
                     "basal_pe_min_Pa": min(bp["min_Pa"][:3]), "basal_pe_max_Pa": max(bp["max_Pa"][:3]),
                     "buoyant_weight_Pa": bp.get("buoyant_column_weight_Pa"),
                     "solver_time_s": r.get("solver_time_s"), "failed": ""})
    df = pd.DataFrame(rows)
    df.to_csv(DOCS_DATA / "cfddem_new_defaults.csv", index=False, float_format="%.5g")
    print(df.to_string(index=False))


def _ladder_point(case: str) -> tuple[float, float, float] | None:
    """A hindered-settling point of the committed ladder (validation.json): its velocity, phi
    and Stokes velocity, or None."""
    if not OUT_JSON.is_file():
        return None
    for r in json.loads(OUT_JSON.read_text()):
        for p in r.get("points", []) or []:
            if p.get("case") == case:
                return float(p["velocity"]), float(p["phi"]), float(p["stokes_velocity"])
    return None


#: Rondon et al. 2011's liquid
RONDON_LIQUID = {"density": 1010.0, "viscosity": 0.0121}
#: the coupling intervals of the real-viscosity runs, in units of the bed limit eps tau
#: (2 and 4 were added after the first runs, to bracket the limit: docs/validation-cfddem.md)
REAL_COUPLING_MULTIPLES = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0)


def real_coupling(args: argparse.Namespace) -> None:
    """The unstabilised coupling limit at Rondon's viscosity: the limits per grain size, and a
    dense bed at 1-5 times the limit (criteria R1-R2 of docs/validation-cfddem.md)."""
    import pandas as pd
    from slumplab.backends.cfddem_case import fcc_bed
    from slumplab.engines.cfddem import bed_relaxation_time, max_coupling_interval
    from studies._study import DOCS_DATA
    rho_s, rho_f, mu = 2500.0, RONDON_LIQUID["density"], RONDON_LIQUID["viscosity"]
    H0, g = 0.048, 9.81
    limits = []
    for d in (2e-3, 1.5e-3, 1e-3, 0.5e-3, 0.225e-3):
        bed = 0.36 * bed_relaxation_time(d, rho_s, rho_f, mu)
        courant = 0.5 * 3 * d / math.sqrt(2 * g * H0)
        limits.append({"d_m": d, "bed_limit_s": bed, "courant_step_s": courant,
                       "extra_fluid_solves": max(1.0, courant / bed)})
    lim = pd.DataFrame(limits)
    DOCS_DATA.mkdir(parents=True, exist_ok=True)
    lim.to_csv(DOCS_DATA / "cfddem_real_viscosity_limits.csv", index=False, float_format="%.4g")
    print(lim.to_string(index=False))

    d, dt = 1e-3, 1e-5
    grains, (lx, ly) = fcc_bed(0.62, d, (3, 3, 8))
    lz = 2 * d * math.ceil((8 * lx / 3 + 4 * d) / (2 * d))
    n_bed = max_coupling_interval(dt, d, rho_s, rho_f, mu)
    ut = terminal_velocity(d, rho_s, rho_f, mu)
    rows = []
    for k in REAL_COUPLING_MULTIPLES:
        n = max(1, int(round(k * n_bed)))
        name = f"real_coupling_x{k:g}"
        spec = CaseSpec(lo=(0, 0, 0), hi=(lx, ly, lz),
                        cells=(round(lx / (2 * d)) or 1, round(ly / (2 * d)) or 1, round(lz / (2 * d))),
                        grains=grains, density=rho_s, rho_f=rho_f, nu_f=mu / rho_f,
                        patches=dict(PERIODIC_XY), dt_dem=dt, coupling_interval=n, end_time=0.06,
                        smoothing_length=2.5 * d, drag="Gidaspow", dump_interval=0.002)
        case = write_case(_fresh(WORK / name), spec)
        row = {"multiple_of_limit": k, "coupling_interval": n, "bed_limit_steps": n_bed,
               "fluid_step_s": n * dt, "n_grains": len(grains)}
        try:
            row["wall_time_s"] = run_case(case, nprocs=1, timeout=900)
            row["crashed"] = False
        except Exception as exc:                 # the solver stopped: lost grains, most often
            row.update(wall_time_s=float("nan"), crashed=True, error=str(exc).splitlines()[0][:160])
        try:
            log = read_coupling_log(case)
            fz = log["dragGrains_z"]
            third = max(2, len(fz) // 3)
            noise = lambda x: float(np.std(np.diff(x))) if len(x) > 2 else float("nan")
            row.update(exchanges=int(len(fz)), grains_lost=int(len(grains) - log["nGrains"].min()),
                       non_finite=int(log["nonFinite"].sum()),
                       fluctuation_growth=noise(fz[-third:]) / max(noise(fz[3:3 + third]), 1e-300))
        except Exception:
            row.update(exchanges=0, grains_lost=np.nan, non_finite=np.nan, fluctuation_growth=np.nan)
        speeds = [float(np.sqrt(fr.data["vx"] ** 2 + fr.data["vy"] ** 2 + fr.data["vz"] ** 2).max())
                  for fr in map(read_frame, dump_files(case / "post"))] if (case / "post").is_dir() else []
        row["max_speed_over_terminal"] = max(speeds) / ut if speeds else float("nan")
        row["stable"] = bool(not row["crashed"] and row.get("grains_lost") == 0
                             and row.get("non_finite") == 0 and row["max_speed_over_terminal"] < 1.0
                             and row.get("fluctuation_growth", np.inf) <= 2.0)
        rows.append(row)
        print(row, flush=True)
        pd.DataFrame(rows).to_csv(DOCS_DATA / "cfddem_real_viscosity_coupling.csv", index=False,
                                  float_format="%.4g")
    df = pd.DataFrame(rows)
    checks = {"R1_stable_at_1_and_1.5": bool(df[df.multiple_of_limit <= 1.5].stable.all()),
              "R2_unstable_at_3_and_5": bool((~df[df.multiple_of_limit >= 3].stable).all())}
    print(json.dumps(checks, indent=2))


STAGES = {"ladder": ladder, "figures": figures, "accuracy": accuracy, "submerged": submerged,
          "permeability": permeability, "settling": settling, "real_coupling": real_coupling,
          "blend": blend, "stabilisation_shear": stabilisation_shear, "new_defaults": new_defaults}


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true", help="ladder: Gidaspow only (skip the other drag models)")
    p.add_argument("--reuse", action="store_true",
                   help="settling: measure finished case folders again instead of rerunning them")
    p.add_argument("--seeds", type=int, default=1,
                   help="stabilisation_shear: realisations of ref, n_bed and fluid_1x (T3)")
    p.add_argument("--runs", nargs="+", metavar="RUN", default=[],
                   help="submerged: finished submerged collapse run folders (engine cfddem)")


def main(argv=None) -> int:
    return run_stages(__doc__, STAGES, argv, add_arguments=_arguments, default=["ladder"])


if __name__ == "__main__":
    raise SystemExit(main())
