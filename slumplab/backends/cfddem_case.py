"""A case of our coupled solver ``slumpCfdDemFoam`` (cfddem_cases/solver).

A case is an OpenFOAM case folder (a uniform Cartesian block mesh, ``constant/couplingProperties``)
and the LIGGGHTS side the solver runs in-process.  :func:`write_case` writes one from a
:class:`CaseSpec`: the fluid side always; the LIGGGHTS side either the generic one (the grains of
``spec.grains`` in ``grains.data``, walls on every non-periodic side, ``in.coupled``) or the files
the caller hands over (``spec.dem_files``, for the collapse engine's prepared column).
:func:`run_case` meshes, decomposes and runs it.
"""
from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import math

import numpy as np

from slumpcore import G

from . import openfoam as of
from .liggghts import hard_particles, index_variables

#: the solver's dragSlip words (couplingProperties; the scene's fidelity.drag_slip takes the same)
DRAG_SLIPS = ("grain", "mean", "debiased")
#: the liquid's viscosity in a bed (the solver's suspensionViscosity: none | Boyer)
SUSPENSION_VISCOSITIES = ("none", "boyer")
#: where the bed stabilisation's reaction goes (couplingProperties bedStabilisationReaction)
STABILISATION_REACTIONS = ("fluid", "none")

__all__ = ["CaseSpec", "Patch", "gravity_unit", "write_case", "run_case", "random_grains", "lattice_grains",
           "SOLVER", "TEMPLATES", "CfdDemError"]

TEMPLATES = of.REPO / "cfddem_cases" / "templates"
SOLVER = "slumpCfdDemFoam"
CfdDemError = of.FoamError


@dataclass
class Patch:
    """Boundary of one side of the box.

    kind : ``wall`` (no slip, zero-gradient p), ``slip`` (a frictionless lid: no normal flow, no
    shear), ``cyclic`` (periodic; both sides of an axis), ``inlet`` (fixed velocity ``velocity``, zero-gradient p) or ``outlet`` (p = 0, zero-gradient
    U with backflow held at zero).
    """

    kind: str = "wall"
    velocity: tuple = (0.0, 0.0, 0.0)


@dataclass
class CaseSpec:
    """Everything a coupled case needs (SI units).

    Grains are rows ``(x, y, z, d)``; ``density`` is theirs.  ``cells`` counts cells per axis of
    the box ``lo``-``hi``; ``patches`` maps ``xmin``..``zmax`` to :class:`Patch`.  With
    ``dem_files`` (file name -> text) and ``dem_templates`` the LIGGGHTS side is the caller's and
    ``liggghts_input`` names its main script.
    """

    lo: tuple
    hi: tuple
    cells: tuple
    grains: np.ndarray
    density: float = 2500.0
    rho_f: float = 1000.0
    nu_f: float = 1e-6
    g: float = G
    #: direction of gravity (a vector; its length is ignored, ``g`` is the magnitude): (0, 0, -1)
    #: by default, (sin theta, 0, -cos theta) in a cell tilted by theta.  The fluid solves for p
    #: less its hydrostatic part rho g.x, so in a cell periodic along the slope the liquid carries
    #: the mean pressure gradient of a closed tilted tank and is driven only by the grains.
    gravity_direction: tuple = (0.0, 0.0, -1.0)
    #: imposed uniform mean pressure gradient as an acceleration a of the fluid [m/s^2] (the
    #: solver's fluidAcceleration): p_t/rho = p + g.x - a.x, the fluid gets eps a and the grains
    #: -V rho_f (grad p + g - a).  Written only when non-zero (old cases stay byte-identical).
    fluid_acceleration: tuple = (0.0, 0.0, 0.0)
    patches: dict = field(default_factory=dict)
    dt_dem: float = 1e-5
    coupling_interval: int = 10
    end_time: float = 0.01
    write_interval: float | None = None
    drag: str = "DiFelice"
    #: the slip the drag acts on: ``grain`` (the grain's own velocity) or ``mean`` (the
    #: kernel average of the grains' velocity; written only when not the default)
    drag_slip: str = "grain"
    debias_passes: int | None = 1     # read on the debiased slip only
    suspension_viscosity: str = "none"
    void_fraction: str = "gaussian"
    smoothing_length: float | None = None   # [m]; default 2.5 d
    cut_off: float = 3.0
    eps_min: float = 0.2
    #: fluid forces on the grains besides the drag, the solver's forceModels list:
    #: pressureGradient (total pressure, carries buoyancy), viscousStress, buoyancy (explicit,
    #: only without pressureGradient), bedStabilisation (deferred implicit bed drag)
    force_models: tuple = ("pressureGradient", "viscousStress")
    bed_stabilisation: float = 0.0   # c of the deferred bed drag Ke = c beta (1-eps^2)/eps^2
    #: where the bed stabilisation's reaction goes: ``fluid`` (its impulse over each interval is
    #: given back to the fluid in the next step: momentum conserving) or ``none`` (a force on the
    #: grains only, the form every study before 2026-12-21 ran with)
    stabilisation_reaction: str = "none"
    integrate: bool = True
    young_modulus: float = 5e6
    poisson_ratio: float = 0.3
    restitution: float = 0.5
    friction: float = 0.5
    foam_decomposition: tuple = (1, 1, 1)
    dem_grid: str = "* 1 1"
    probes: Sequence = ()
    n_correctors: int = 2
    div_scheme: str = "Gauss limitedLinearV 1"
    velocities: np.ndarray | None = None    # initial grain velocities (rows vx vy vz)
    dem_events: Sequence = ()               # (time [s], LIGGGHTS command) run once at that time
    dump_interval: float | None = None      # grain dumps post/grains_*.dump every ... [s]
    liggghts_input: str = "in.coupled"
    dem_files: Mapping[str, str] | None = None
    dem_templates: Sequence[str] = ("in.coupled",)

    @property
    def d_mean(self) -> float:
        return float(np.mean(self.grains[:, 3])) if len(self.grains) else 0.0

    def patch(self, name: str) -> Patch:
        return self.patches.get(name, Patch())


_SIDES = (("xmin", 0, 0), ("xmax", 0, 1), ("ymin", 1, 0), ("ymax", 1, 1), ("zmin", 2, 0), ("zmax", 2, 1))


def random_grains(n: int, lo, hi, d: float, rng: np.random.Generator, margin: float | None = None,
                  max_tries: int = 2000000) -> np.ndarray:
    """``n`` non-overlapping grains of diameter ``d`` placed at random in the box (rows x y z d).

    Random sequential addition with a hash grid of cells of size d (neighbours in 27 cells).
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    m = d / 2 if margin is None else margin
    span = hi - lo - 2 * m
    grid: dict[tuple, list] = {}
    pts: list[np.ndarray] = []
    tries = 0
    dmin2 = (1.0001 * d) ** 2
    neighbours = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)]
    while len(pts) < n:
        tries += 1
        if tries > max_tries:
            raise ValueError(f"could not place {n} grains of d = {d:g} in the box (placed {len(pts)})")
        p = lo + m + span * rng.random(3)
        key = tuple(int(k) for k in np.floor(p / d))
        if any((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2 < dmin2
               for off in neighbours
               for q in grid.get((key[0] + off[0], key[1] + off[1], key[2] + off[2]), ())):
            continue
        grid.setdefault(key, []).append(p)
        pts.append(p)
    out = np.empty((n, 4))
    out[:, :3] = pts
    out[:, 3] = d
    return out


def lattice_grains(lo, hi, d: float, spacing: float, jitter: float = 0.0,
                   rng: np.random.Generator | None = None) -> np.ndarray:
    """Grains on a simple cubic lattice of ``spacing`` filling the box (rows x y z d)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    axes = [np.arange(lo[i] + spacing / 2, hi[i] - spacing / 2 + 1e-12, spacing) for i in range(3)]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    if jitter and rng is not None:
        pts = pts + jitter * (rng.random(pts.shape) - 0.5)
    return np.column_stack([pts, np.full(len(pts), d)])


def fcc_bed(phi: float, d: float, cubes: tuple[int, int, int]) -> tuple[np.ndarray, tuple[float, float]]:
    """Grains on an fcc lattice spaced for ``phi`` (below 0.7405, so that neighbours have gaps),
    ``cubes`` lattice cubes in x, y, z, the lowest layer d/2 above z = 0; rows x y z d and the
    box's periodic lengths (lx, ly).  The bed compacts under gravity when released."""
    a = d * (0.7405 / phi) ** (1.0 / 3.0)       # nearest-neighbour distance
    cube = a * math.sqrt(2.0)
    nx, ny, nz = cubes
    basis = np.array([(0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0.5), (0, 0.5, 0.5)])
    pts = np.array([(i + b[0], j + b[1], k + b[2]) for i in range(nx) for j in range(ny)
                    for k in range(nz) for b in basis]) * cube + (0.25 * cube, 0.25 * cube, 0.5 * d)
    return np.column_stack([pts, np.full(len(pts), d)]), (nx * cube, ny * cube)


def _boundary_u(p: Patch) -> dict:
    if p.kind == "cyclic":
        return {"type": "cyclic"}
    if p.kind == "slip":
        return {"type": "slip"}
    if p.kind == "inlet":
        return {"type": "fixedValue", "value": of.Raw("uniform " + of.value(tuple(map(float, p.velocity))))}
    if p.kind == "outlet":
        return {"type": "inletOutlet", "inletValue": of.Raw("uniform (0 0 0)"),
                "value": of.Raw("uniform (0 0 0)")}
    return {"type": "noSlip"}


def _boundary_p(p: Patch) -> dict:
    if p.kind == "cyclic":
        return {"type": "cyclic"}
    if p.kind == "outlet":
        return {"type": "fixedValue", "value": of.Raw("uniform 0")}
    return {"type": "zeroGradient"}


def _mesh_patches(spec: CaseSpec) -> dict:
    out = {}
    for name, _, side in _SIDES:
        p = spec.patch(name)
        if p.kind == "cyclic":
            other = name[0] + ("max" if side == 0 else "min")
            if spec.patch(other).kind != "cyclic":
                raise ValueError(f"patch {name} is cyclic but {other} is not")
            out[name] = {"type": "cyclic", "neighbourPatch": other, "sides": [name]}
        else:
            out[name] = {"type": "wall" if p.kind in ("wall", "slip") else "patch", "sides": [name]}
    return out


def _control_dict(spec: CaseSpec) -> dict:
    write_interval = spec.write_interval or spec.end_time
    d = {"application": SOLVER, "startFrom": "startTime", "startTime": 0, "stopAt": "endTime",
         "endTime": float(spec.end_time), "deltaT": float(spec.dt_dem * spec.coupling_interval),
         "writeControl": "adjustableRunTime", "writeInterval": float(write_interval),
         "purgeWrite": 0, "writeFormat": "ascii", "writePrecision": 12, "writeCompression": "off",
         "timeFormat": "general", "timePrecision": 10, "runTimeModifiable": False}
    if len(spec.probes):
        d["functions"] = {"probes": {
            "type": "probes", "libs": of.Raw('("libsampling.so")'), "writeControl": "timeStep",
            "writeInterval": 1, "fields": ("p", "pTotal", "voidfraction"),
            "probeLocations": [tuple(float(x) for x in q) for q in spec.probes]}}
    return d


def _coupling_properties(spec: CaseSpec) -> dict:
    sl = spec.smoothing_length if spec.smoothing_length is not None else 2.5 * spec.d_mean
    d = {"liggghtsInput": of.word(spec.liggghts_input), "couplingInterval": int(spec.coupling_interval),
         "dragModel": of.word(spec.drag), "voidFractionModel": of.word(spec.void_fraction),
         "gaussianCoeffs": {"smoothingLength": float(sl), "cutOff": float(spec.cut_off)},
         "epsMin": float(spec.eps_min), "forceModels": [of.word(m) for m in spec.force_models]}
    if spec.drag_slip not in DRAG_SLIPS:
        raise ValueError(f"drag_slip must be one of {', '.join(DRAG_SLIPS)} (got {spec.drag_slip!r})")
    if spec.drag_slip != "grain":
        d["dragSlip"] = of.word(spec.drag_slip)
    if spec.drag_slip == "debiased":
        if not (isinstance(spec.debias_passes, int) and 1 <= spec.debias_passes <= 20):
            raise ValueError(f"debias_passes must be an integer in [1, 20] (got {spec.debias_passes!r})")
        d["debiasPasses"] = int(spec.debias_passes)
    if spec.suspension_viscosity not in SUSPENSION_VISCOSITIES:
        raise ValueError(f"suspension_viscosity must be one of {', '.join(SUSPENSION_VISCOSITIES)} "
                         f"(got {spec.suspension_viscosity!r})")
    if spec.suspension_viscosity == "boyer":
        d["suspensionViscosity"] = of.word("Boyer")
    a = tuple(float(c) for c in spec.fluid_acceleration)
    if len(a) != 3 or not all(np.isfinite(a)):
        raise ValueError(f"fluid_acceleration {spec.fluid_acceleration} must be a finite 3-vector")
    if any(a):
        d["fluidAcceleration"] = a
    if "bedStabilisation" in spec.force_models:
        d["bedStabilisationCoeffs"] = {"coefficient": float(spec.bed_stabilisation),
                                       "grainDensity": float(spec.density)}
        if spec.stabilisation_reaction not in STABILISATION_REACTIONS:
            raise ValueError(f"stabilisation_reaction must be one of {', '.join(STABILISATION_REACTIONS)} "
                             f"(got {spec.stabilisation_reaction!r})")
        d["bedStabilisationReaction"] = spec.stabilisation_reaction == "fluid"
    if len(spec.dem_events):
        d["demEvents"] = [{"time": float(t), "command": of.Quoted(c)} for t, c in spec.dem_events]
    return d


def _write_fluid_side(case: Path, spec: CaseSpec) -> None:
    (case / "system").mkdir(parents=True, exist_ok=True)
    (case / "system" / "blockMeshDict").write_text(
        of.foam_file("dictionary", "blockMeshDict",
                     of.box_mesh_dict(spec.lo, spec.hi, spec.cells, _mesh_patches(spec))))
    of.write_foam_file(case / "system" / "controlDict", "dictionary", "controlDict", _control_dict(spec))
    of.write_foam_file(case / "system" / "fvSchemes", "dictionary", "fvSchemes", {
        "ddtSchemes": {"default": "Euler"}, "gradSchemes": {"default": "Gauss linear"},
        "divSchemes": {"default": "Gauss linear", "div(epsPhi,U)": of.word(spec.div_scheme)},
        "laplacianSchemes": {"default": "Gauss linear corrected"},
        "interpolationSchemes": {"default": "linear"}, "snGradSchemes": {"default": "corrected"}})
    of.write_foam_file(case / "system" / "fvSolution", "dictionary", "fvSolution", {
        "solvers": {
            "p": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-12, "relTol": 0.01},
            "pFinal": {of.Raw("$p"): None, "relTol": 0},
            "U": {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-12,
                  "relTol": 0}},
        "PISO": {"nCorrectors": int(spec.n_correctors), "nNonOrthogonalCorrectors": 0,
                 "momentumPredictor": "yes", "pRefCell": 0, "pRefValue": 0}})
    of.write_foam_file(case / "system" / "decomposeParDict", "dictionary", "decomposeParDict",
                       of.decompose_par_dict(spec.foam_decomposition))
    of.write_foam_file(case / "constant" / "transportProperties", "dictionary", "transportProperties",
                       {"rho": float(spec.rho_f), "nu": float(spec.nu_f)})
    of.write_foam_file(case / "constant" / "g", "uniformDimensionedVectorField", "g",
                       {"dimensions": of.Raw("[0 1 -2 0 0 0 0]"), "value": tuple(float(spec.g * c) for c in gravity_unit(spec))})
    of.write_foam_file(case / "constant" / "couplingProperties", "dictionary", "couplingProperties",
                       _coupling_properties(spec))
    for name, dims, bc in (("U", "[0 1 -1 0 0 0 0]", _boundary_u), ("p", "[0 2 -2 0 0 0 0]", _boundary_p)):
        of.write_foam_file(case / "0" / name, "volVectorField" if name == "U" else "volScalarField",
                           name, {"dimensions": of.Raw(dims),
                                  "internalField": of.Raw("uniform (0 0 0)" if name == "U" else "uniform 0"),
                                  "boundaryField": {s: bc(spec.patch(s)) for s, _, _ in _SIDES}})


def gravity_unit(spec: CaseSpec) -> np.ndarray:
    """The unit vector of gravity of ``spec`` (``gravity_direction`` normalised)."""
    v = np.asarray(spec.gravity_direction, float)
    n = float(np.linalg.norm(v))
    if not (v.shape == (3,) and np.isfinite(n) and n > 0):
        raise ValueError(f"gravity_direction {spec.gravity_direction} must be a non-zero 3-vector")
    return v / n


def _generic_dem_files(spec: CaseSpec) -> dict[str, str]:
    """grains.data, walls.liggghts and params.liggghts of the generic LIGGGHTS side (in.coupled)."""
    lo, hi = spec.lo, spec.hi
    bc = ["p" if spec.patch(a + "min").kind == "cyclic" else "f" for a in "xyz"]
    rows = "\n".join(f"{i + 1} 1 {g[3]:.17g} {spec.density:.17g} {g[0]:.17g} {g[1]:.17g} {g[2]:.17g}"
                     for i, g in enumerate(spec.grains))
    vel = ""
    if spec.velocities is not None:
        vel = "\nVelocities\n\n" + "\n".join(
            f"{i + 1} {v[0]:.17g} {v[1]:.17g} {v[2]:.17g} 0 0 0" for i, v in enumerate(spec.velocities)) + "\n"
    grains = (f"slumplab cfddem grains\n\n{len(spec.grains)} atoms\n1 atom types\n\n"
              f"{lo[0]:.17g} {hi[0]:.17g} xlo xhi\n{lo[1]:.17g} {hi[1]:.17g} ylo yhi\n"
              f"{lo[2]:.17g} {hi[2]:.17g} zlo zhi\n\nAtoms\n\n{rows}\n{vel}")
    walls = []
    for name, axis, side in _SIDES:
        if spec.patch(name).kind == "cyclic":
            continue
        pos = (lo, hi)[side][axis]
        walls.append(f"fix w{name} all wall/gran model hertz tangential history primitive type 1 "
                     f"{'xyz'[axis]}plane {pos:.17g}")
    write_interval = spec.write_interval or spec.end_time
    params = {
        "pgrid": f'"{spec.dem_grid}"', "bc": f'"{" ".join(bc)}"', "dt": float(spec.dt_dem),
        "skin": max(0.1 * spec.d_mean, 1e-6), "E": float(spec.young_modulus), "nu": float(spec.poisson_ratio),
        "e": float(spec.restitution), "mu": float(spec.friction), "g": float(spec.g),
        **dict(zip(("gx", "gy", "gz"), map(float, gravity_unit(spec)))),
        "integrate": int(spec.integrate), "hard": hard_particles(spec.young_modulus),
        "nthermo": max(1, int(round(write_interval / spec.dt_dem))),
        "ndump": max(1, int(round((spec.dump_interval or spec.end_time) / spec.dt_dem))),
    }
    return {"grains.data": grains, "walls.liggghts": "\n".join(walls) + "\n",
            "params.liggghts": index_variables(params, "parameters of a generic coupled case",
                                               fmt=".17g", width=1)}


def write_case(case: str | Path, spec: CaseSpec) -> Path:
    """Write the OpenFOAM + LIGGGHTS case ``spec`` into the folder ``case`` (created)."""
    case = Path(case)
    for sub in ("system", "constant", "0", "post"):
        (case / sub).mkdir(parents=True, exist_ok=True)
    _write_fluid_side(case, spec)
    files = spec.dem_files if spec.dem_files is not None else _generic_dem_files(spec)
    for name, text in files.items():
        (case / name).write_text(text)
    for name in spec.dem_templates:
        shutil.copyfile(TEMPLATES / name, case / name)
    return case


def run_case(case: str | Path, nprocs: int = 1, timeout: float = 3600,
             decomposition: Sequence[int] | None = None) -> float:
    """blockMesh (+ decomposePar), then slumpCfdDemFoam on ``nprocs`` ranks; returns wall time [s]."""
    _, _, wall = of.run_application(case, SOLVER, nprocs=nprocs, timeout=timeout,
                                    log_name="log.solver", decomposition=decomposition)
    return wall
