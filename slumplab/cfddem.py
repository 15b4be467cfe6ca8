"""The CFD-DEM engine: cases for ``slumpCfdDemFoam`` (cfddem_cases/solver), and their runs.

A case is an OpenFOAM case folder (uniform Cartesian block mesh, ``constant/couplingProperties``)
plus the LIGGGHTS side (``in.coupled`` from ``cfddem_cases/templates``, ``params.liggghts``,
``grains.data``, ``walls.liggghts``).  :func:`write_case` writes one from a :class:`CaseSpec`,
:func:`run_case` meshes, decomposes and runs it, :func:`read_coupling_log` reads the per-step
bookkeeping the solver writes to ``postProcessing/coupling.dat``.

``run_scene`` (the engine hook of :mod:`slumplab.run`) turns a submerged collapse scene into such
a case; see its docstring.
"""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

REPO = Path(__file__).resolve().parent.parent
TEMPLATES = REPO / "cfddem_cases" / "templates"
FOAM_ENV = REPO / "tools" / "foam_env.sh"
SOLVER = REPO / "build" / "foam" / "bin" / "slumpCfdDemFoam"
G = 9.81

__all__ = ["CaseSpec", "Patch", "write_case", "run_case", "read_coupling_log", "CouplingLog",
           "build_solver", "CfdDemError", "random_grains", "max_coupling_interval",
           "bed_relaxation_time", "lattice_grains"]


class CfdDemError(RuntimeError):
    """The solver or one of the OpenFOAM tools failed."""


@dataclass
class Patch:
    """Boundary of one side of the box.

    kind : ``wall`` (no slip, zero-gradient p), ``cyclic`` (periodic; both sides of an axis),
    ``inlet`` (fixed velocity ``velocity``, zero-gradient p) or ``outlet`` (p = 0, zero-gradient
    U with backflow held at zero).
    """

    kind: str = "wall"
    velocity: tuple = (0.0, 0.0, 0.0)


@dataclass
class CaseSpec:
    """Everything a coupled case needs (SI units).

    Grains are rows ``(x, y, z, d)``; ``density`` is theirs.  ``cells`` counts cells per axis of
    the box ``lo``-``hi``; ``patches`` maps ``xmin``..``zmax`` to :class:`Patch`.
    """

    lo: tuple
    hi: tuple
    cells: tuple
    grains: np.ndarray
    density: float = 2500.0
    rho_f: float = 1000.0
    nu_f: float = 1e-6
    g: float = G
    patches: dict = field(default_factory=dict)
    dt_dem: float = 1e-5
    coupling_interval: int = 10
    end_time: float = 0.01
    write_interval: float | None = None
    drag: str = "DiFelice"
    void_fraction: str = "gaussian"
    smoothing_length: float | None = None   # [m]; default 2.5 d
    cut_off: float = 3.0
    eps_min: float = 0.2
    bed_stabilisation: float = 0.0   # c of the deferred bed drag Ke = c beta (1-eps^2)/eps^2 (0: off)
    pressure_gradient: bool = True
    viscous: bool = True
    buoyancy: bool = False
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

    @property
    def d_mean(self) -> float:
        return float(np.mean(self.grains[:, 3])) if len(self.grains) else 0.0

    def patch(self, name: str) -> Patch:
        return self.patches.get(name, Patch())


_SIDES = (("xmin", 0, 0), ("xmax", 0, 1), ("ymin", 1, 0), ("ymax", 1, 1), ("zmin", 2, 0), ("zmax", 2, 1))
_FACES = {  # blockMesh vertex order of each side, outward normals
    "xmin": (0, 4, 7, 3), "xmax": (1, 2, 6, 5), "ymin": (0, 1, 5, 4),
    "ymax": (3, 7, 6, 2), "zmin": (0, 3, 2, 1), "zmax": (4, 5, 6, 7),
}
_HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    object      {obj};
}}
"""


def _foam(cls: str, obj: str, body: str) -> str:
    return _HEADER.format(cls=cls, obj=obj) + body


def _vec(v) -> str:
    return "(" + " ".join(f"{float(x):.17g}" for x in v) + ")"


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
    while len(pts) < n:
        tries += 1
        if tries > max_tries:
            raise ValueError(f"could not place {n} grains of d = {d:g} in the box (placed {len(pts)})")
        p = lo + m + span * rng.random(3)
        key = tuple(int(k) for k in np.floor(p / d))
        clash = False
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for q in grid.get((key[0] + dx, key[1] + dy, key[2] + dz), ()):
                        if (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2 < dmin2:
                            clash = True
                            break
                    if clash:
                        break
                if clash:
                    break
            if clash:
                break
        if clash:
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


def _boundary_u(p: Patch) -> str:
    if p.kind == "cyclic":
        return "type cyclic;"
    if p.kind == "inlet":
        return f"type fixedValue; value uniform {_vec(p.velocity)};"
    if p.kind == "outlet":
        return "type inletOutlet; inletValue uniform (0 0 0); value uniform (0 0 0);"
    return "type noSlip;"


def _boundary_p(p: Patch) -> str:
    if p.kind == "cyclic":
        return "type cyclic;"
    if p.kind == "outlet":
        return "type fixedValue; value uniform 0;"
    return "type zeroGradient;"


def write_case(case: Path, spec: CaseSpec) -> Path:
    """Write the OpenFOAM + LIGGGHTS case ``spec`` into the folder ``case`` (created)."""
    case = Path(case)
    for sub in ("system", "constant", "0"):
        (case / sub).mkdir(parents=True, exist_ok=True)
    lo, hi, n = spec.lo, spec.hi, spec.cells
    verts = [(lo[0], lo[1], lo[2]), (hi[0], lo[1], lo[2]), (hi[0], hi[1], lo[2]), (lo[0], hi[1], lo[2]),
             (lo[0], lo[1], hi[2]), (hi[0], lo[1], hi[2]), (hi[0], hi[1], hi[2]), (lo[0], hi[1], hi[2])]
    bnd = []
    for name, axis, side in _SIDES:
        p = spec.patch(name)
        if p.kind == "cyclic":
            other = name[0] + ("max" if side == 0 else "min")
            if spec.patch(other).kind != "cyclic":
                raise ValueError(f"patch {name} is cyclic but {other} is not")
            bnd.append(f"    {name} {{ type cyclic; neighbourPatch {other}; faces ({_vec(_FACES[name])}); }}")
        else:
            kind = "wall" if p.kind == "wall" else "patch"
            bnd.append(f"    {name} {{ type {kind}; faces ({_vec(_FACES[name])}); }}")
    verts_s = "\n".join("    " + _vec(v) for v in verts)
    (case / "system" / "blockMeshDict").write_text(_foam("dictionary", "blockMeshDict", f"""
convertToMeters 1;
vertices
(
{verts_s}
);
blocks ( hex (0 1 2 3 4 5 6 7) ({n[0]} {n[1]} {n[2]}) simpleGrading (1 1 1) );
boundary
(
{chr(10).join(bnd)}
);
"""))
    write_interval = spec.write_interval or spec.end_time
    dt_cfd = spec.dt_dem * spec.coupling_interval
    probes = ""
    if len(spec.probes):
        locs = "\n".join("            " + _vec(q) for q in spec.probes)
        probes = f"""
functions
{{
    probes
    {{
        type            probes;
        libs            ("libsampling.so");
        writeControl    timeStep;
        writeInterval   1;
        fields          (p pTotal voidfraction);
        probeLocations
        (
{locs}
        );
    }}
}}
"""
    (case / "system" / "controlDict").write_text(_foam("dictionary", "controlDict", f"""
application     slumpCfdDemFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {spec.end_time:.17g};
deltaT          {dt_cfd:.17g};
writeControl    adjustableRunTime;
writeInterval   {write_interval:.17g};
purgeWrite      0;
writeFormat     ascii;
writePrecision  12;
writeCompression off;
timeFormat      general;
timePrecision   10;
runTimeModifiable false;
{probes}"""))
    (case / "system" / "fvSchemes").write_text(_foam("dictionary", "fvSchemes", f"""
ddtSchemes      {{ default Euler; }}
gradSchemes     {{ default Gauss linear; }}
divSchemes
{{
    default         Gauss linear;
    div(epsPhi,U)   {spec.div_scheme};
}}
laplacianSchemes {{ default Gauss linear corrected; }}
interpolationSchemes {{ default linear; }}
snGradSchemes   {{ default corrected; }}
"""))
    (case / "system" / "fvSolution").write_text(_foam("dictionary", "fvSolution", f"""
solvers
{{
    p
    {{
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-12;
        relTol          0.01;
    }}
    pFinal
    {{
        $p;
        relTol          0;
    }}
    U
    {{
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-12;
        relTol          0;
    }}
}}
PISO
{{
    nCorrectors     {spec.n_correctors};
    nNonOrthogonalCorrectors 0;
    momentumPredictor yes;
    pRefCell        0;
    pRefValue       0;
}}
"""))
    nd = spec.foam_decomposition
    (case / "system" / "decomposeParDict").write_text(_foam("dictionary", "decomposeParDict", f"""
numberOfSubdomains {int(np.prod(nd))};
method          simple;
coeffs          {{ n ({nd[0]} {nd[1]} {nd[2]}); }}
"""))
    (case / "constant" / "transportProperties").write_text(_foam("dictionary", "transportProperties", f"""
rho             {spec.rho_f:.17g};
nu              {spec.nu_f:.17g};
"""))
    (case / "constant" / "g").write_text(_foam("uniformDimensionedVectorField", "g", f"""
dimensions      [0 1 -2 0 0 0 0];
value           (0 0 {-spec.g:.17g});
"""))
    sl = spec.smoothing_length if spec.smoothing_length is not None else 2.5 * spec.d_mean
    events = ""
    if len(spec.dem_events):
        events = "demEvents\n(\n" + "".join(
            f'    {{ time {t:.17g}; command "{c}"; }}\n' for t, c in spec.dem_events) + ");\n"
    # the solver's coupling-force models (constant/couplingProperties forceModels)
    force_models = [name for name, on in (("pressureGradient", spec.pressure_gradient),
                                          ("viscousStress", spec.viscous),
                                          ("buoyancy", spec.buoyancy),
                                          ("bedStabilisation", spec.bed_stabilisation != 0)) if on]
    stabilisation = ""
    if spec.bed_stabilisation != 0:
        stabilisation = ("bedStabilisationCoeffs\n{\n"
                         f"    coefficient     {spec.bed_stabilisation:.17g};\n"
                         f"    grainDensity    {spec.density:.17g};\n}}\n")
    models = "".join(f"    {name}\n" for name in force_models)
    (case / "constant" / "couplingProperties").write_text(_foam("dictionary", "couplingProperties", f"""
liggghtsInput     in.coupled;
couplingInterval  {int(spec.coupling_interval)};
dragModel         {spec.drag};
voidFractionModel {spec.void_fraction};
gaussianCoeffs
{{
    smoothingLength {sl:.17g};
    cutOff          {spec.cut_off:.17g};
}}
epsMin            {spec.eps_min:.17g};
forceModels
(
{models});
{stabilisation}{events}"""))
    ub = "\n".join(f"    {name} {{ {_boundary_u(spec.patch(name))} }}" for name, _, _ in _SIDES)
    pb = "\n".join(f"    {name} {{ {_boundary_p(spec.patch(name))} }}" for name, _, _ in _SIDES)
    (case / "0" / "U").write_text(_foam("volVectorField", "U", f"""
dimensions      [0 1 -1 0 0 0 0];
internalField   uniform (0 0 0);
boundaryField
{{
{ub}
}}
"""))
    (case / "0" / "p").write_text(_foam("volScalarField", "p", f"""
dimensions      [0 2 -2 0 0 0 0];
internalField   uniform 0;
boundaryField
{{
{pb}
}}
"""))
    # ---- LIGGGHTS ----
    shutil.copy(TEMPLATES / "in.coupled", case / "in.coupled")
    bc = []
    for axis, a in enumerate("xyz"):
        bc.append("p" if spec.patch(a + "min").kind == "cyclic" else "f")
    rows = "\n".join(f"{i + 1} 1 {g[3]:.17g} {spec.density:.17g} {g[0]:.17g} {g[1]:.17g} {g[2]:.17g}"
                     for i, g in enumerate(spec.grains))
    vel = ""
    if spec.velocities is not None:
        vel = "\nVelocities\n\n" + "\n".join(
            f"{i + 1} {v[0]:.17g} {v[1]:.17g} {v[2]:.17g} 0 0 0" for i, v in enumerate(spec.velocities)) + "\n"
    (case / "grains.data").write_text(
        f"slumplab cfddem grains\n\n{len(spec.grains)} atoms\n1 atom types\n\n"
        f"{lo[0]:.17g} {hi[0]:.17g} xlo xhi\n{lo[1]:.17g} {hi[1]:.17g} ylo yhi\n"
        f"{lo[2]:.17g} {hi[2]:.17g} zlo zhi\n\nAtoms\n\n{rows}\n{vel}")
    (case / "post").mkdir(exist_ok=True)
    walls = []
    for name, axis, side in _SIDES:
        if spec.patch(name).kind == "cyclic":
            continue
        a = "xyz"[axis]
        pos = (lo, hi)[side][axis]
        walls.append(f"fix w{name} all wall/gran model hertz tangential history primitive type 1 "
                     f"{a}plane {pos:.17g}")
    (case / "walls.liggghts").write_text("\n".join(walls) + "\n")
    skin = max(0.1 * spec.d_mean, 1e-6)
    params = {
        "pgrid": f'"{spec.dem_grid}"', "bc": f'"{" ".join(bc)}"', "dt": spec.dt_dem, "skin": skin,
        "E": spec.young_modulus, "nu": spec.poisson_ratio, "e": spec.restitution, "mu": spec.friction,
        "g": spec.g, "integrate": int(spec.integrate),
        "nthermo": max(1, int(round(write_interval / spec.dt_dem))),
        "ndump": max(1, int(round((spec.dump_interval or spec.end_time) / spec.dt_dem))),
    }
    (case / "params.liggghts").write_text(
        "".join(f"variable {k} index {v if isinstance(v, str) else f'{v:.17g}'}\n"
                for k, v in params.items()))
    return case


def bed_relaxation_time(d: float, rho_s: float, rho_f: float, mu: float, phi: float = 0.64) -> float:
    """Momentum relaxation time m / beta [s] of a grain in a bed of volume fraction ``phi``.

    beta is the Ergun drag coefficient per grain at zero slip (Gidaspow's dense branch),
    V (150 phi mu / (eps d^2)): the densest bed gives the shortest time.  ``rho_f`` is unused
    at zero slip and kept for the signature's sake.
    """
    eps = 1.0 - phi
    beta = math.pi / 6 * d**3 * 150.0 * phi * mu / (eps * d * d)
    return rho_s * math.pi / 6 * d**3 / beta


def max_coupling_interval(dt_dem: float, d: float, rho_s: float, rho_f: float, mu: float) -> int:
    """Largest number of DEM steps per fluid step we allow: eps tau of the densest bed
    (phi = 0.64, eps = 0.36, tau = bed_relaxation_time).

    The drag is implicit on both sides, but the pressure-gradient force on the grains is explicit,
    held over the fluid step: when a dense bed moves through the fluid, d(eps)/dt makes the pore
    pressure that resists it, a collective drag of about beta / eps per grain that lags one fluid
    step.  Explicit Euler on dv/dt = -v / (eps tau) is stable below 2 eps tau; we allow eps tau.
    (A dense 1400-grain collapse at tau grew an oscillation and lost grains; at tau / 2 it did not.)
    """
    eps = 1.0 - 0.64
    return max(1, int(eps * bed_relaxation_time(d, rho_s, rho_f, mu) / dt_dem))


def _env() -> dict:
    env = dict(os.environ)
    env["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
    env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    return env


def foam(cmd: str, cwd: Path, log_name: str, timeout: float = 3600) -> str:
    """Run ``cmd`` in the OpenFOAM environment (tools/foam_env.sh), niced; raise on failure."""
    script = f'source "{FOAM_ENV}" && nice -n 5 {cmd}'
    proc = subprocess.run(["bash", "-c", script], cwd=cwd, env=_env(), stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=timeout)
    (Path(cwd) / log_name).write_text(proc.stdout)
    if proc.returncode != 0:
        raise CfdDemError(f"`{cmd}` failed (exit {proc.returncode}) in {cwd}:\n{proc.stdout[-4000:]}")
    return proc.stdout


def build_solver() -> Path:
    """Build the solvers with tools/build_solvers.sh (incremental) and return the executable."""
    proc = subprocess.run(["bash", str(REPO / "tools" / "build_solvers.sh")], cwd=REPO, env=_env(),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=3600)
    if proc.returncode != 0 or not SOLVER.is_file():
        raise CfdDemError(f"tools/build_solvers.sh failed:\n{proc.stdout[-6000:]}")
    return SOLVER


def run_case(case: Path, nprocs: int = 1, timeout: float = 3600) -> float:
    """blockMesh (+ decomposePar), then slumpCfdDemFoam on ``nprocs`` ranks; returns wall time [s]."""
    case = Path(case)
    foam("blockMesh", case, "log.blockMesh")
    t0 = time.perf_counter()
    if nprocs > 1:
        foam("decomposePar -force", case, "log.decomposePar")
        foam(f'mpirun --oversubscribe -np {nprocs} "{SOLVER}" -parallel', case, "log.solver",
             timeout=timeout)
    else:
        foam(f'"{SOLVER}"', case, "log.solver", timeout=timeout)
    return time.perf_counter() - t0


@dataclass
class CouplingLog:
    """``postProcessing/coupling.dat``: one row per exchange (the first at t = 0)."""

    data: dict

    def __getitem__(self, key: str) -> np.ndarray:
        return self.data[key]

    def vec(self, key: str) -> np.ndarray:
        return np.column_stack([self.data[f"{key}_{c}"] for c in "xyz"])

    def __len__(self) -> int:
        return len(self.data["time"])


def read_coupling_log(case: Path) -> CouplingLog:
    """Read the solver's per-exchange bookkeeping of ``case``."""
    path = Path(case) / "postProcessing" / "coupling.dat"
    lines = path.read_text().splitlines()
    names = lines[0].lstrip("#").split()
    rows = np.array([[float(x) for x in ln.split()] for ln in lines[1:] if ln.strip()])
    rows = rows.reshape(-1, len(names))
    return CouplingLog({k: rows[:, i] for i, k in enumerate(names)})


# ---- the engine: a submerged collapse ----------------------------------------------------------
@dataclass(frozen=True)
class CollapseSetup:
    """Numbers of a coupled collapse derived from the scene (SI units)."""

    dem: dict                 # slumplab.dem.DemSetup as a dict
    cell_size: float          # fluid cell size requested [m]
    cells: tuple              # cells per axis
    smoothing_length: float   # [m]
    coupling_interval: int    # DEM steps per fluid step
    max_coupling_interval: int
    bed_stabilisation: float  # c of the deferred implicit bed drag (0: off)
    fluid_dt: float           # [s]
    drag: str
    forces: dict              # solver switches: pressureGradient, viscous, buoyancy
    probes_x: tuple           # basal probe positions [m]
    hold_time: float          # the column stands in the fluid behind the gate this long [s]
    end_time: float           # fluid end time: hold_time + run.end_time [s]


def collapse_setup(scene) -> CollapseSetup:
    """Check that ``scene`` can run coupled and derive its numbers; raise before any folder exists."""
    from . import dem
    from .physics import plan_physics
    from .run import EngineUnavailable as Refused   # the CLI prints it on one line

    if scene.geometry != "collapse":
        raise Refused("engine cfddem runs column collapses only (geometry: collapse)")
    fl = scene.fluid
    if fl is None:
        raise Refused("engine cfddem needs a fluid (fluid: none given)")
    plan = plan_physics(scene)
    for effect in ("added_mass", "lift"):
        if plan.includes(effect):
            raise Refused(f"the plan includes {effect}, which slumpCfdDemFoam does not model yet: "
                              f"{plan.reasons[effect]}")
    ds = dem.dem_setup(scene)
    s = scene.data
    f = s["fidelity"]
    d = ds.d_mean
    rho_s = s["grains"]["density"]
    # two limits on the fluid step: the dense bed's explicit pressure coupling
    # (max_coupling_interval) and a fluid Courant number of 0.5 at the free-fall speed
    # sqrt(2 g H0) of the column
    c = f["cell_size"] * d
    u_ref = math.sqrt(2 * G * s["column"]["height"])
    n_cfl = max(1, int(0.5 * c / u_ref / ds.dt))
    # With the bed stabilisation on (fidelity.bed_stabilisation > 0, the default) the bed limit
    # is lifted and only the Courant limit stays; measured in docs/accuracy-cost.md
    stab = float(f["bed_stabilisation"])
    n_bed = max_coupling_interval(ds.dt, d, rho_s, fl["density"], fl["viscosity"])
    n_max = n_cfl if stab > 0 else min(n_bed, n_cfl)
    n = f["coupling_interval"] if f["coupling_interval"] is not None else n_max
    if n > n_max:
        why = (f"a Courant number of 0.5 at sqrt(2 g H0)" if stab > 0 else
               f"0.36 x the bed relaxation time "
               f"{bed_relaxation_time(d, rho_s, fl['density'], fl['viscosity']):.3g} s (no "
               f"fidelity.bed_stabilisation) or a Courant number of 0.5 at sqrt(2 g H0)")
        raise Refused(f"fidelity.coupling_interval = {n} exceeds the limit {n_max} DEM steps: the "
                          f"fluid step would exceed {why}")
    Lx, W, Lz = s["domain"]["length"], s["domain"]["thickness"], s["domain"]["height"]
    cells = tuple(max(1, int(round(L / c))) for L in (Lx, W, Lz))
    L0 = s["column"]["length"]
    probes = tuple(x for x in (0.25 * L0, 0.5 * L0, 0.75 * L0, 1.5 * L0, 2.5 * L0) if x < Lx)
    forces = {"pressureGradient": plan.includes("pressure_gradient"),
              "viscous": plan.includes("fluid_drag"),
              "buoyancy": plan.includes("buoyancy") and not plan.includes("pressure_gradient")}
    # behind the gate the fluid settles around the column (the contacts were relaxed to the
    # buoyant load beforehand: in.collapse_coupled) for twice the grain-scale time sqrt(d/g), at
    # least 20 fluid steps
    dt_f = n * ds.dt
    hold = dt_f * max(20, math.ceil(2 * math.sqrt(d / G) / dt_f))
    return CollapseSetup(dem=dem.setup_dict(ds), cell_size=c, cells=cells,
                         smoothing_length=f["smoothing_length"] * d, coupling_interval=int(n),
                         max_coupling_interval=n_max, bed_stabilisation=stab, fluid_dt=dt_f, drag=f["drag_law"],
                         forces=forces, probes_x=probes, hold_time=hold,
                         end_time=hold + s["run"]["end_time"])


def _collapse_setup_dict(setup: CollapseSetup) -> dict:
    from dataclasses import asdict
    return asdict(setup)


def _read_probes(case: Path) -> tuple[np.ndarray, np.ndarray] | None:
    """Times and values of ``postProcessing/probes/0/p`` (kinematic pressure less hydrostatic)."""
    path = Path(case) / "postProcessing" / "probes" / "0" / "p"
    if not path.is_file():
        return None
    rows = [ln.split() for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    a = np.array(rows, float)
    return a[:, 0], a[:, 1:]


def run_scene(scene, plan, out, nprocs: int = 1, force: bool = False,
              log: Callable[[str], None] = print) -> dict:
    """Run a submerged collapse with slumpCfdDemFoam into the run folder ``out``; return the summary.

    The column is prepared dry by the DEM engine (``slumplab.dem.prepare_column``: the same
    packing protocol and volume-fraction search), then ``cfd/`` holds the coupled case: the fluid
    box is the scene's domain (periodic or walled sides as the scene says, walls at back, end and
    base, an open top at p = hydrostatic), cells of ``fidelity.cell_size`` d, and LIGGGHTS reads
    the prepared column (``cfddem_cases/templates/in.collapse_coupled``), holds the gate, removes
    it, and the solver runs ``run.end_time``.  ``summary.json`` has the keys of a dry run (front,
    height, ...), the force terms the solver applied (from the plan), the basal excess pore
    pressure at the probes, and the coupling's bookkeeping (worst force and volume imbalance).
    """
    from analysis.collapse import collapse_history, final_observables
    from analysis.plots import plot_collapse

    from . import dem
    from .rundir import atomic_write_text
    from .run import finish_run, open_run

    t_start = time.perf_counter()
    plan, setup, run = open_run(scene, out, force, collapse_setup, _collapse_setup_dict, plan=plan)
    s = scene.data
    fl = scene.fluid
    ds = dem.DemSetup(**setup.dem)
    L0, H0, W = s["column"]["length"], s["column"]["height"], s["domain"]["thickness"]
    Lx, Lz = s["domain"]["length"], s["domain"]["height"]
    log(f"slumplab: {scene.name}: engine cfddem ({plan.reasons['engine']})")
    log(f"  {ds.n_grains} grains, d = {ds.d_mean:.4g} m, DEM dt = {ds.dt:.3g} s, fluid dt = "
        f"{setup.fluid_dt:.3g} s ({setup.coupling_interval} DEM steps, limit "
        f"{setup.max_coupling_interval}), cells {setup.cells}, drag {setup.drag}, {nprocs} rank(s)")
    prep = dem.prepare_column(run, scene, plan, ds, nprocs, log)

    case = run / "cfd"
    if case.exists():
        shutil.rmtree(case)
    patches = {"xmin": Patch("wall"), "xmax": Patch("wall"), "zmin": Patch("wall"),
               "zmax": Patch("outlet")}
    side = "cyclic" if s["domain"]["sidewalls"] == "periodic" else "wall"
    patches.update({"ymin": Patch(side), "ymax": Patch(side)})
    probes = [(x, W / 2, 0.5 * Lz / setup.cells[2]) for x in setup.probes_x]
    spec = CaseSpec(lo=(0, 0, 0), hi=(Lx, W, Lz), cells=setup.cells, grains=np.zeros((0, 4)),
                    density=s["grains"]["density"], rho_f=fl["density"], nu_f=fl["viscosity"] / fl["density"], patches=patches,
                    dt_dem=ds.dt, coupling_interval=setup.coupling_interval,
                    end_time=setup.end_time, write_interval=s["run"]["output_interval"] * 10,
                    drag=setup.drag, smoothing_length=setup.smoothing_length,
                    bed_stabilisation=setup.bed_stabilisation, pressure_gradient=setup.forces["pressureGradient"],
                    viscous=setup.forces["viscous"], buoyancy=setup.forces["buoyancy"],
                    foam_decomposition=(nprocs, 1, 1), probes=probes,
                    dem_events=[(setup.hold_time, "include in.release")])
    write_case(case, spec)
    # the LIGGGHTS side: the prepared column, not write_case's generic grains
    for name in ("in.coupled", "grains.data", "walls.liggghts"):
        (case / name).unlink()
    for name in ("in.collapse_coupled", "in.release"):
        shutil.copy(TEMPLATES / name, case / name)
    text = (case / "constant" / "couplingProperties").read_text()
    (case / "constant" / "couplingProperties").write_text(
        text.replace("liggghtsInput     in.coupled;", "liggghtsInput     in.collapse_coupled;"))
    buoyant = setup.forces["pressureGradient"] or setup.forces["buoyancy"]
    g_hold = G * (1 - fl["density"] / s["grains"]["density"]) if buoyant else G
    atomic_write_text(case / "materials_run.liggghts", dem._run_materials(scene, plan, ds))
    atomic_write_text(case / "params.liggghts", dem._params(
        scene, plan, ds, {"hold_steps": ds.nout, "nprocs": nprocs,
                          "restart_in": "../prepared.restart", "g_hold": g_hold}))
    log(f"  coupled: {setup.hold_time:.3g} s behind the gate, then {s['run']['end_time']:g} s of "
        f"collapse; {int(round(setup.end_time / setup.fluid_dt))} fluid steps")
    wall_coupled = run_case(case, nprocs=nprocs, timeout=48 * 3600)

    t_an = time.perf_counter()
    hist = collapse_history(case / "post", ds.dt, ds.d_mean, W, x_max=Lx, first_step=0)
    obs = final_observables(hist, L0)
    hist.series.to_csv(run / "timeseries.csv", index=False)
    plot_collapse(hist, L0, H0, run, title=scene.name)
    ser = hist.series
    n0 = int(ser["n"].iloc[0])
    clog = read_coupling_log(case)
    rows = clog["dragScale"] > 0
    force_err = float(np.max(np.linalg.norm(clog.vec("dragGrains") - clog.vec("takenFluid"), axis=1)[rows]
                             / clog["dragScale"][rows])) if rows.any() else 0.0
    vol_err = float(np.max(np.abs(clog["volGrains"] + clog["volFluid"] - clog["volCells"])
                           / clog["volCells"]))
    basal: dict = {"x_m": list(setup.probes_x)}
    pr = _read_probes(case)
    if pr is not None:
        t, p = pr
        t = t - setup.hold_time                   # t = 0 at the gate removal
        excess = p * fl["density"]                # Pa, pressure less hydrostatic
        np.savetxt(run / "basal_pressure.csv", np.column_stack([t, excess]), delimiter=",",
                   header="t_s," + ",".join(f"p_excess_Pa_x{x:.4g}" for x in setup.probes_x), comments="")
        weight = (s["grains"]["density"] - fl["density"]) * G * H0 * prep["volume_fraction"]
        at_release = int(np.argmin(np.abs(t)))
        basal.update({"at_gate_removal_Pa": excess[at_release].tolist(),
                      "max_Pa": excess[t >= 0].max(axis=0).tolist(),
                      "min_Pa": excess[t >= 0].min(axis=0).tolist(),
                      "final_Pa": excess[-1].tolist(), "buoyant_column_weight_Pa": weight,
                      "min_normalized": (excess[t >= 0].min(axis=0) / weight).tolist(),
                      "max_normalized": (excess[t >= 0].max(axis=0) / weight).tolist()})
    analysis_time = time.perf_counter() - t_an
    wall = time.perf_counter() - t_start
    ke = ser["ke"].to_numpy()
    summary = {
        "scene": scene.name, "engine": plan.engine, "physics": plan.effects,
        "physics_reasons": plan.reasons, "physics_excluded": plan.excluded,
        "dimensionless_numbers": plan.numbers,
        "force_terms": {"drag": setup.drag if plan.includes("fluid_drag") else None,
                        "pressure_gradient_with_buoyancy": setup.forces["pressureGradient"],
                        "explicit_buoyancy": setup.forces["buoyancy"],
                        "fluid_stress_divergence": setup.forces["viscous"],
                        "added_mass": False, "lift": False,
                        "formulation": "set II (Zhou et al. 2010), PISO, d(eps)/dt in continuity, "
                                       "semi-implicit drag (fluid), implicit drag (grains)"},
        "n_particles": n0, "initial_volume_fraction": prep["volume_fraction"],
        "target_volume_fraction": s["packing"].get("volume_fraction"),
        "packing_state": s["packing"].get("state"), "initial_height_m": prep["height_m"],
        "aspect_ratio": scene.aspect_ratio, "runout_m": obs["runout_m"],
        "runout_normalized": obs["runout_normalized"], "final_height_m": obs["final_height_m"],
        "final_height_normalized": obs["final_height_normalized"], "duration_s": obs["duration_s"],
        "simulated_time_s": float(ser["t"].iloc[-1]), "timestep_s": ds.dt,
        "fluid_timestep_s": setup.fluid_dt, "hold_time_s": setup.hold_time, "coupling_interval": setup.coupling_interval,
        "cells": list(setup.cells), "grain_diameter_m": ds.d_mean,
        "basal_pressure": basal,
        "coupling_force_imbalance_max": force_err, "coupling_volume_error_max": vol_err,
        "void_fraction_min": float(clog["epsMin"].min()), "cells_floored_max": int(clog["nClipped"].max()),
        "non_finite": int(clog["nonFinite"].max()),
        "grains_lost": n0 - int(ser["n"].iloc[-1]),
        "mass_relative_change": float(abs(ser["mass"].iloc[-1] - ser["mass"].iloc[0]) / ser["mass"].iloc[0]),
        "kinetic_energy_peak_J": float(ke.max()), "kinetic_energy_final_J": float(ke[-1]),
        "at_rest": bool(ke[-1] < ds.ke_rest),
        "front_reached_end_wall": bool(obs["runout_m"] > Lx - 2 * ds.d_mean),
        "mpi_ranks": nprocs, "wall_time_s": wall, "coupled_time_s": wall_coupled,
        "preparation_time_s": prep["wall_time_s"], "analysis_time_s": analysis_time,
        "completed": True,
    }
    finish_run(run, summary, wall)
    log(f"  done: runout (L-L0)/L0 = {obs['runout_normalized']:.3f}, H/L0 = "
        f"{obs['final_height_normalized']:.3f}, phi0 = {prep['volume_fraction']:.4f}, wall {wall:.0f} s "
        f"-> {run}/summary.json")
    return summary
