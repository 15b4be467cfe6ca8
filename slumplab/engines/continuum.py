"""The continuum engine: the μ(I) free-surface solver ``slumpMuIFoam`` (continuum_reference/solver).

A collapse scene with ``engine: continuum`` runs here: the OpenFOAM case is written from the
scene's column and domain (a 2-D x-z mesh of square cells, ``fidelity.cells_across_length``
across L0); the granular phase takes μs, μ2, I0 from the plan (the scene's ``continuum:`` block,
its closure file, by default the one ``make calibrate`` writes: :func:`slumplab.plan.plan_physics`
decides) and its bulk density φ ρs from the scene's packing or the closure's φmax.  The
numerical controls are the scene's ``fidelity`` keys (:class:`Numerics`, docs/accuracy-cost.md).  The raw output is the
case's phase fraction; the pipeline turns it into the observables of a DEM run.

The same case writers build the steady inclined-plane check (:func:`write_incline_case`).
"""
from __future__ import annotations

import math
import os
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

from slumpcore import G

from ..backends import openfoam as of
from ..plan import Plan
from ..scene import CONTINUUM_DEFAULTS, OPTIONAL, Scene, continuum_fidelity
from . import EngineRecord, EngineRefused

__all__ = ["NAME", "GEOMETRY", "EFFECTS", "Rheology", "Numerics", "REFERENCE_NUMERICS", "REGULARISATIONS", "ContinuumSetup", "setup", "estimate",
           "describe", "run", "continuum_options", "write_incline_case", "write_collapse_case",
           "run_solver", "solver_path", "SOLVER"]

NAME = "continuum"
GEOMETRY = "collapse"
#: plan effects this engine implements: contacts are represented by the μ(I) rheology, the
#: rough base by a no-slip wall; no fluid coupling, side walls or rolling resistance
EFFECTS = ("gravity", "hertz_mindlin_contacts", "base_friction", "rough_base")
SOLVER = "slumpMuIFoam"

#: scene ``continuum.regularisation`` -> the solver's run-time selected rheology model
REGULARISATIONS = {"lagree": "capFloorMuI", "barker-gray": "partialRegularisationMuI",
                   "none": "plainMuI"}

@dataclass(frozen=True)
class Numerics:
    """Time-step and solver controls of a collapse run (scene ``fidelity.*``, see
    :data:`slumplab.scene.DEFAULTS`; the accuracy-cost study in docs/accuracy-cost.md chose the
    defaults of the scene, these are the reference values of that study).

    Attributes
    ----------
    max_courant : float
        Largest Courant number over all cells (``maxCo``).
    max_alpha_courant : float or None
        Largest Courant number in the interface cells (``maxAlphaCo``; None: ``max_courant``).
        The MULES advection is explicit: it must stay at or below 1.
    max_ambient_courant : float or None
        Largest Courant number in the ambient cells, alpha < 0.01 (``maxAmbientCo``; None:
        ``max_courant``, as over all cells).  The air is driven to several times the grains'
        speed, and its inertia is below 0.1 % of theirs (docs/accuracy-cost.md).
    max_time_step : float or None
        Largest time step [s] (``maxDeltaT``; None: half the output interval).
    outer_correctors : int
        PIMPLE outer correctors: the mu(I) viscosity is updated in each.
    pressure_correctors : int
        PISO pressure correctors per outer corrector.
    momentum_predictor : bool
        Solve the momentum equation before the pressure correctors.
    pressure_tolerance : float
        Absolute tolerance of the final p_rgh solve (relTol 0.01 before, 0 in the final one).
    pressure_coupling : str
        ``piso`` (the corrector's coefficient 1/A), ``simplec`` (1/(A - H1), PIMPLE
        ``consistent``; see continuum_reference/solver/pEqn.H) or ``projection`` (the
        incremental pressure-correction projection with the inertial coefficient deltaT/rho,
        one per outer corrector; continuum_reference/solver/pEqnProjection.H).
    pressure_solver : str
        The p_rgh solver: ``pcg`` (PCG with DIC) or ``gamg`` (GAMG, Gauss-Seidel smoother).
    ambient_density : float or None
        Density of the ambient (void) phase [kg/m3] (None: the scene fluid's).  A dry scene's
        grains have no air in the DEM; the continuum's ambient only fills the void, and its
        inertia relative to the grains' is what this sets (docs/accuracy-cost.md).
    """

    max_courant: float = 0.2
    max_alpha_courant: float | None = None
    max_ambient_courant: float | None = None
    max_time_step: float | None = None
    outer_correctors: int = 3
    pressure_correctors: int = 6
    momentum_predictor: bool = True
    pressure_tolerance: float = 1e-8
    pressure_coupling: str = "piso"
    pressure_solver: str = "pcg"
    ambient_density: float | None = None

    @classmethod
    def from_fidelity(cls, fid: dict) -> "Numerics":
        """The scene's ``fidelity`` keys of the continuum engine."""
        return cls(max_courant=float(fid["courant_number"]),
                   max_alpha_courant=_optional_float(fid["interface_courant_number"]),
                   max_ambient_courant=_optional_float(fid["ambient_courant_number"]),
                   max_time_step=_optional_float(fid["max_time_step"]),
                   outer_correctors=int(fid["outer_correctors"]),
                   pressure_correctors=int(fid["pressure_correctors"]),
                   momentum_predictor=bool(fid["momentum_predictor"]),
                   pressure_tolerance=float(fid["pressure_tolerance"]),
                   pressure_coupling=str(fid["pressure_coupling"]),
                   pressure_solver=str(fid["pressure_solver"]),
                   ambient_density=_optional_float(fid["ambient_density"]))


def _optional_float(v) -> float | None:
    return None if v is None else float(v)


#: The reference numerics of the accuracy-cost study (Co 0.2, 3 outer x 6 pressure correctors,
#: momentum predictor, p_rgh to 1e-8): at a = 2, 10 cells across, the runout was 3.38, 3.28,
#: 3.169, 3.169 with 1, 2, 3, 4 outer correctors, and 3 pressure correctors let a
#: pressure-velocity mode grow on 1 mm cells once most of the pile sat at the viscosity cap.
REFERENCE_NUMERICS = Numerics()


def solver_path() -> Path:
    """The solver built by ``tools/build_solvers.sh`` (``make solvers``)."""
    return of.solver_path(SOLVER)


@dataclass(frozen=True)
class Rheology:
    """Granular phase of ``slumpMuIFoam``.

    Attributes
    ----------
    mu_s, mu_2, I0 : float
        mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I).
    d : float
        Grain diameter [m].
    rho_s : float
        Grain density [kg/m^3]; the phase has the bulk density ``phi * rho_s``.
    phi : float
        Bulk solid volume fraction [-].
    regularisation : str
        ``lagree`` (cap and floor), ``barker-gray`` (partial regularisation + the same clipping) or
        ``none``.
    eta_max : float
        Viscosity cap [Pa s].
    eta_min_coeff : float
        Floor = eta_min_coeff * phi rho_s d sqrt(g d) (Lagree et al. 2011).
    inertial_density : str
        The density in I = gamma_dot d / sqrt(p / rho): ``grain`` (rho_s, GDR MiDi 2004 and Jop
        et al. 2006; the default) or ``bulk`` (phi rho_s: I larger by 1/sqrt(phi)).
    source : str
        Where mu_s, mu_2, I0 came from.
    """

    mu_s: float
    mu_2: float
    I0: float
    d: float
    rho_s: float
    phi: float
    regularisation: str = "lagree"
    eta_max: float = 1e4
    eta_min_coeff: float = 1.0
    source: str = ""
    inertial_density: str = "grain"

    @property
    def rho_bulk(self) -> float:
        return self.phi * self.rho_s


# ---- OpenFOAM case -----------------------------------------------------------------------------
# The case files carry the numbers as they did when the solver's results were validated and
# quoted (docs/validation-continuum.md): 10 significant digits for the physical coefficients,
# 12 for the geometry, 6 for the time-step controls; the faces in the same vertex order.  A
# change of the last digit moves the creeping deposit at t = 1 s by ~0.2 % in height.
def _sig(x: float, digits: int) -> float:
    return float(f"{x:.{digits}g}")


def _vec12(v) -> tuple:
    return tuple(_sig(float(x), 12) for x in v)


_SLAB_FACES = {"bottom": (0, 3, 2, 1), "top": (4, 5, 6, 7), "left": (0, 4, 7, 3), "right": (2, 6, 5, 1)}


def _block_mesh(case: Path, lx: float, lz: float, nx: int, nz: int, thickness: float,
                patches: dict[str, dict]) -> None:
    """A one-block x-z mesh, one cell thick in y (``frontAndBack`` empty)."""
    full = {name: {**{k: v for k, v in p.items() if k != "sides"},
                   "faces": [_SLAB_FACES[s] for s in p["sides"]]} for name, p in patches.items()}
    full["frontAndBack"] = {"type": "empty", "faces": [(3, 7, 6, 2), (1, 5, 4, 0)]}
    of.write_foam_file(case / "system" / "blockMeshDict", "dictionary", "blockMeshDict",
                       of.box_mesh_dict((0, 0, 0), _vec12((lx, thickness, lz)), (nx, 1, nz), full))


def _field(case: Path, name: str, cls: str, dims: str, internal: str, bcs: dict[str, dict]) -> None:
    of.write_foam_file(case / "0" / name, cls, name, {
        "dimensions": of.Raw(dims), "internalField": of.Raw(internal),
        "boundaryField": {**bcs, "frontAndBack": {"type": "empty"}}})


#: scene ``fidelity.pressure_solver`` -> the p_rgh solver's entries in fvSolution
P_RGH_SOLVERS = {"pcg": {"solver": "PCG", "preconditioner": "DIC"},
                 "gamg": {"solver": "GAMG", "smoother": "GaussSeidel"}}


def _common_system(case: Path, end_time: float, write_interval: float, max_dt: float,
                   num: Numerics) -> None:
    of.write_foam_file(case / "system" / "controlDict", "dictionary", "controlDict", {
        "application": SOLVER, "startFrom": "startTime", "startTime": 0, "stopAt": "endTime",
        "endTime": _sig(end_time, 10), "deltaT": _sig(min(1e-5, max_dt), 6),
        "writeControl": "adjustableRunTime", "writeInterval": _sig(write_interval, 10), "purgeWrite": 0,
        "writeFormat": "ascii", "writePrecision": 8, "writeCompression": "off",
        "timeFormat": "general", "timePrecision": 8, "runTimeModifiable": False,
        "adjustTimeStep": "yes", "maxCo": _sig(num.max_courant, 6),
        **({} if num.max_alpha_courant is None else {"maxAlphaCo": _sig(num.max_alpha_courant, 6)}),
        **({} if num.max_ambient_courant is None
           else {"maxAmbientCo": _sig(num.max_ambient_courant, 6)}),
        "maxDeltaT": _sig(max_dt, 6)})
    of.write_foam_file(case / "system" / "fvSchemes", "dictionary", "fvSchemes", {
        "ddtSchemes": {"default": "Euler"}, "gradSchemes": {"default": "Gauss linear"},
        "divSchemes": {"default": "none", "div(rhoPhi,U)": "Gauss linearUpwind grad(U)",
                       "div(phi,alpha)": "Gauss vanLeer", "div(phirb,alpha)": "Gauss linear",
                       of.Raw("div((muEff*dev2(T(grad(U)))))"): "Gauss linear"},
        "laplacianSchemes": {"default": "Gauss linear corrected"},
        "interpolationSchemes": {"default": "linear"}, "snGradSchemes": {"default": "corrected"}})
    of.write_foam_file(case / "system" / "fvSolution", "dictionary", "fvSolution", {
        "solvers": {
            "alpha.granular": {"cAlpha": 1, "nLimiterIter": 5},
            "p_rgh": {**P_RGH_SOLVERS[num.pressure_solver],
                      "tolerance": _sig(num.pressure_tolerance, 6), "relTol": 0.01},
            "p_rghFinal": {of.Raw("$p_rgh"): None, "relTol": 0},
            of.Raw('"(U|UFinal)"'): {"solver": "PBiCGStab", "preconditioner": "DILU",
                                     "tolerance": 1e-9, "relTol": 0}},
        "PIMPLE": {"momentumPredictor": "yes" if num.momentum_predictor else "no",
                   "nOuterCorrectors": int(num.outer_correctors),
                   "nCorrectors": int(num.pressure_correctors), "nNonOrthogonalCorrectors": 0,
                   **({"consistent": "yes"} if num.pressure_coupling == "simplec" else {}),
                   **({"projection": "yes"} if num.pressure_coupling == "projection" else {}), "pRefCell": 0,
                   "pRefValue": 0},
        "relaxationFactors": {"equations": {of.Raw('".*"'): 1}}})


def _granular_properties(case: Path, rh: Rheology, fluid: dict | None,
                         body_acceleration=(0.0, 0.0, 0.0), transpose_stress: bool = True) -> None:
    rho_a, mu_a = (fluid["density"], fluid["viscosity"]) if fluid else (1e-3, 1e-8)
    model = REGULARISATIONS[rh.regularisation]
    of.write_foam_file(case / "constant" / "granularProperties", "dictionary", "granularProperties", {
        "rhoS": _sig(rh.rho_s, 10),              # grain density [kg/m3]
        "phiS": _sig(rh.phi, 10),                # bulk solid fraction: phase density phiS rhoS
        "d": _sig(rh.d, 10),                     # grain diameter [m]
        "rhoAmbient": _sig(rho_a, 10), "muAmbient": _sig(mu_a, 10),
        "bodyAcceleration": _vec12(body_acceleration), "uMaxAllowed": 100,
        "transposeStress": "on" if transpose_stress else "off",
        "rheology": {"model": model, "inertialDensity": rh.inertial_density, model + "Coeffs": {
            "muS": _sig(rh.mu_s, 10), "mu2": _sig(rh.mu_2, 10), "I0": _sig(rh.I0, 10),
            "etaMax": _sig(rh.eta_max, 10), "etaMinCoeff": _sig(rh.eta_min_coeff, 10)}}})


def _gravity(case: Path, g, h_ref: float) -> None:
    of.write_foam_file(case / "constant" / "g", "uniformDimensionedVectorField", "g",
                       {"dimensions": of.Raw("[0 1 -2 0 0 0 0]"), "value": _vec12(g)})
    of.write_foam_file(case / "constant" / "hRef", "uniformDimensionedScalarField", "hRef",
                       {"dimensions": of.Raw("[0 1 0 0 0 0 0]"), "value": _sig(h_ref, 12)})


def write_incline_case(case: str | Path, rh: Rheology, angle_deg: float, depth: float, n_cells: int,
                       end_time: float, write_interval: float | None = None,
                       max_co: float = 0.5, max_dt: float | None = None,
                       n_cells_x: int = 1, pressure_coupling: str = "piso") -> Path:
    """Steady flow down a rough incline: a periodic column one cell long, all granular.

    x (down-slope) is cyclic, the base (z = 0) no-slip, the surface (z = depth) stress-free with
    p = 0.  Gravity is split: its slope-normal part g cos(theta) goes through p_rgh, its
    down-slope part g sin(theta) is the solver's ``bodyAcceleration`` (periodic in x).
    ``max_dt`` (default end_time / 200): the viscosity is lagged by one step, so a flow starting
    from rest at the cap speeds up by about tan(theta)/mu per step; near mu_s it needs many steps.
    ``n_cells_x`` > 1: that many square cells along the slope (a 2-D periodic layer, for
    perturbations that vary along x; the steady solution is the same).  ``pressure_coupling``:
    ``piso`` (1 outer x 6 correctors) or ``projection`` (1 outer x 1 projection).
    """
    case = Path(case)
    if case.exists():
        shutil.rmtree(case)
    th = math.radians(angle_deg)
    dz = depth / n_cells
    nx = int(n_cells_x)
    _block_mesh(case, 4 * dz if nx == 1 else nx * dz, depth, nx, n_cells, dz,
                {"inlet": {"type": "cyclic", "neighbourPatch": "outlet", "sides": ["left"]},
                 "outlet": {"type": "cyclic", "neighbourPatch": "inlet", "sides": ["right"]},
                 "base": {"type": "wall", "sides": ["bottom"]},
                 "surface": {"type": "patch", "sides": ["top"]}})
    cyc = {"inlet": {"type": "cyclic"}, "outlet": {"type": "cyclic"}}
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)",
           {**cyc, "base": {"type": "noSlip"}, "surface": {"type": "slip"}})
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {**cyc, "base": {"type": "fixedFluxPressure"},
            "surface": {"type": "fixedValue", "value": of.Raw("uniform 0")}})
    _field(case, "alpha.granular", "volScalarField", "[0 0 0 0 0 0 0]", "uniform 1",
           {**cyc, "base": {"type": "zeroGradient"}, "surface": {"type": "zeroGradient"}})
    _gravity(case, (0.0, 0.0, -G * math.cos(th)), depth)
    _granular_properties(case, rh, None, body_acceleration=(G * math.sin(th), 0.0, 0.0))
    # 6 pressure correctors: with the cap the momentum matrix is dominated by its viscous
    # off-diagonal and 3 let a pressure-velocity mode grow on fine meshes (80 cells over 10 d)
    _common_system(case, end_time, write_interval or end_time / 10, max_dt=max_dt or end_time / 200,
                   num=Numerics(max_courant=max_co, outer_correctors=1,
                                pressure_correctors=1 if pressure_coupling == "projection" else 6,
                                pressure_coupling=pressure_coupling))
    return case


def write_collapse_case(case: str | Path, rh: Rheology, L0: float, H0: float, Lx: float, Lz: float,
                        cells_across: int, fluid: dict | None, end_time: float,
                        write_interval: float, back_wall: str = "slip",
                        numerics: Numerics = REFERENCE_NUMERICS) -> Path:
    """A 2-D column collapse: granular block [0, L0] x [0, H0] at rest, gate removed at t = 0.

    Square cells of L0 / ``cells_across``; the base is no-slip (the rough base of the DEM runs),
    the back wall (x = 0) slip (``back_wall: slip``, a mirror plane) or no-slip, the end wall
    no-slip, the top an open atmosphere at p = 0.  ``numerics``: time step and solver controls
    (:class:`Numerics`).
    """
    case = Path(case)
    if case.exists():
        shutil.rmtree(case)
    dx = L0 / cells_across
    nx, nz = int(round(Lx / dx)), int(math.ceil(Lz / dx - 1e-9))
    _block_mesh(case, nx * dx, nz * dx, nx, nz, dx,
                {"base": {"type": "wall", "sides": ["bottom"]},
                 "backWall": {"type": "wall", "sides": ["left"]},
                 "endWall": {"type": "wall", "sides": ["right"]},
                 "atmosphere": {"type": "patch", "sides": ["top"]}})
    zero = of.Raw("uniform 0")
    back = {"type": "slip"} if back_wall == "slip" else {"type": "noSlip"}
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)",
           {"base": {"type": "noSlip"}, "backWall": back, "endWall": {"type": "noSlip"},
            "atmosphere": {"type": "pressureInletOutletVelocity", "value": of.Raw("uniform (0 0 0)")}})
    ffp = {"type": "fixedFluxPressure", "value": zero}
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {"base": ffp, "backWall": ffp, "endWall": ffp,
            "atmosphere": {"type": "totalPressure", "p0": zero, "value": zero}})
    zg = {"type": "zeroGradient"}
    _field(case, "alpha.granular", "volScalarField", "[0 0 0 0 0 0 0]", "uniform 0",
           {"base": zg, "backWall": zg, "endWall": zg,
            "atmosphere": {"type": "inletOutlet", "inletValue": zero, "value": zero}})
    box_hi = of.value(_vec12((L0 - 1e-9 * L0, 1, H0 - 1e-9 * H0)))
    of.write_foam_file(case / "system" / "setFieldsDict", "dictionary", "setFieldsDict", {
        "defaultFieldValues": of.Raw("( volScalarFieldValue alpha.granular 0 )"),
        "regions": of.Raw("(\n    boxToCell\n    {\n        box (-1 -1 -1) " + box_hi + ";\n"
                          "        fieldValues ( volScalarFieldValue alpha.granular 1 );\n    }\n)")})
    _gravity(case, (0.0, 0.0, -G), nz * dx)
    if numerics.ambient_density is not None:
        fluid = {**(fluid or {"viscosity": 1e-8}), "density": numerics.ambient_density}
    _granular_properties(case, rh, fluid)
    _common_system(case, end_time, write_interval, num=numerics,
                   max_dt=write_interval / 2 if numerics.max_time_step is None
                   else min(numerics.max_time_step, write_interval / 2))
    return case


def run_solver(case: str | Path, log_name: str = "log.slumpMuIFoam", timeout: float | None = None,
               pre: tuple[str, ...] = ("blockMesh",), nprocs: int = 1) -> tuple[int, str, float]:
    """The ``pre`` tools, then ``slumpMuIFoam`` in ``case`` (reconstructed after a parallel run).

    Returns
    -------
    (int, str, float)
        The solver's exit status, its log text and its wall time [s].
    """
    return of.run_application(case, SOLVER, nprocs=nprocs, pre=pre, timeout=timeout,
                              reconstruct=True, log_name=log_name, check=False)


# ---- the engine ------------------------------------------------------------------------------
def collapse_mesh(scene: Scene) -> tuple[int, float, int, int]:
    """The collapse mesh of both continuum engines: (cells across L0, cell size [m], nx, nz)."""
    s = scene.data
    n = int(s["fidelity"]["cells_across_length"])
    dx = float(s["column"]["length"]) / n
    return n, dx, int(round(float(s["domain"]["length"]) / dx)), int(math.ceil(float(s["domain"]["height"]) / dx - 1e-9))


def collapse_steps_and_dumps(scene: Scene, max_courant: float, dx: float) -> tuple[int, int]:
    """Time steps at ``max_courant`` with the free-fall speed sqrt(2 g H0) (an upper bound), and
    written times, of a continuum collapse run."""
    s = scene.data
    u = math.sqrt(2 * G * float(s["column"]["height"]))
    steps = int(math.ceil(float(s["run"]["end_time"]) / (max_courant * dx / u)))
    dumps = int(math.ceil(float(s["run"]["end_time"]) / float(s["run"]["output_interval"]))) + 1
    return steps, dumps


def continuum_options(scene: Scene) -> dict:
    """The scene's ``continuum:`` block with its defaults (a scene may leave it out)."""
    return {**CONTINUUM_DEFAULTS, "inertial_density": OPTIONAL["continuum.inertial_density"],
            **scene.data.get("continuum", {})}


@dataclass(frozen=True)
class ContinuumSetup:
    """Numbers of a continuum collapse derived from the scene and the plan's closure."""

    rheology: Rheology
    rho_bulk: float
    cells_across_length: int
    cell_size_m: float
    cell_size_d: float
    n_cells: int
    nx: int
    nz: int
    back_wall: str
    numerics: Numerics
    solver: str

    def to_dict(self) -> dict:
        return asdict(self)


def setup(scene: Scene, plan: Plan) -> ContinuumSetup:
    """The granular phase and the mesh (raises before any folder exists).

    φ (bulk density φ ρs): ``packing.volume_fraction`` when the scene gives one, else the
    closure's φmax (the dense limit of φ(I)), else 0.60.  The cap is ``fidelity.eta_max_factor`` x
    φ ρs sqrt(g H0) H0, the viscosity scale of a flow of depth H0 (μ p / γ̇ with p ~ ρ g H0
    and γ̇ ~ sqrt(g / H0)).
    """
    if scene.geometry != GEOMETRY:
        raise EngineRefused("engine continuum runs collapse scenes (geometry: collapse)")
    if not solver_path().is_file():
        raise EngineRefused(f"{solver_path()} is missing: run `make solvers`")
    s = scene.data
    c = continuum_options(scene)
    mu = plan.closure
    phi = s["packing"].get("volume_fraction") or mu.get("phi_max") or 0.60
    rho_s = float(s["grains"]["density"])
    H0 = float(s["column"]["height"])
    eta_max = float(s["fidelity"]["eta_max_factor"]) * phi * rho_s * math.sqrt(G * H0) * H0
    fid = continuum_fidelity(s["fidelity"])
    rh = Rheology(mu_s=mu["mu_s"], mu_2=mu["mu_2"], I0=mu["I0"], d=scene.diameter, rho_s=rho_s,
                  phi=float(phi), regularisation=c["regularisation"], eta_max=eta_max,
                  eta_min_coeff=float(fid["eta_min_factor"]), source=mu["source"],
                  inertial_density=c["inertial_density"])
    n, dx, nx, nz = collapse_mesh(scene)
    return ContinuumSetup(rheology=rh, rho_bulk=rh.rho_bulk, cells_across_length=n, cell_size_m=dx,
                          cell_size_d=dx / rh.d, n_cells=nx * nz, nx=nx, nz=nz,
                          back_wall=c["back_wall"], numerics=Numerics.from_fidelity(fid),
                          solver=str(solver_path()))


#: rough cost per cell and time step of slumpMuIFoam [s]: PISO 3 outer x 6 pressure correctors
#: cost 1.8e-5 on the default scene, the projection 1 x 1 (the default) 3.6e-6, writes included
#: (docs/accuracy-cost.md, projection stage); kept at PISO's as an upper bound
CELL_STEP_S = 2e-5
#: bytes per cell of one written time (alpha, U, p_rgh and the rheology fields, ASCII)
WRITE_BYTES_PER_CELL = 200


def estimate(scene: Scene, setup: ContinuumSetup, nprocs: int) -> dict:
    """Cells, time steps (the Courant number ``fidelity.courant_number`` at the free-fall speed sqrt(2 g H0)),
    written times, disk and wall time (rough)."""
    steps, dumps = collapse_steps_and_dumps(scene, setup.numerics.max_courant, setup.cell_size_m)
    return {"grains": None, "cells": setup.n_cells, "steps": steps, "dumps": dumps,
            "disk_bytes": dumps * setup.n_cells * WRITE_BYTES_PER_CELL,
            "wall_time_s": steps * setup.n_cells * CELL_STEP_S / max(1, min(nprocs, os.cpu_count() or 1))}


def describe(scene: Scene, setup: ContinuumSetup, nprocs: int) -> str:
    rh = setup.rheology
    return (f"  {SOLVER}, {setup.nx} x {setup.nz} cells of {setup.cell_size_m:.3g} m "
            f"({setup.cells_across_length} across L0), mu_s {rh.mu_s:.4g}, mu_2 {rh.mu_2:.4g}, "
            f"I0 {rh.I0:.4g} ({rh.source}), regularisation {rh.regularisation}, {nprocs} rank(s)")


def run(folder: Path, scene: Scene, plan: Plan, setup: ContinuumSetup, nprocs: int,
        log: Callable[[str], None], measure=None) -> EngineRecord:
    """Write ``case/`` and run ``slumpMuIFoam`` (blockMesh, setFields, the solver)."""
    s = scene.data
    rh = setup.rheology
    case = write_collapse_case(folder / "case", rh, float(s["column"]["length"]),
                               float(s["column"]["height"]), float(s["domain"]["length"]),
                               float(s["domain"]["height"]), setup.cells_across_length,
                               scene.fluid, end_time=float(s["run"]["end_time"]),
                               write_interval=float(s["run"]["output_interval"]),
                               back_wall=setup.back_wall, numerics=setup.numerics)
    rc, text, solver_time = run_solver(case, pre=("blockMesh", "setFields"), nprocs=nprocs)
    if rc != 0:
        fatal = text[text.find("FOAM FATAL"):][:600] if "FOAM FATAL" in text else text[-600:]
        raise of.FoamError(f"{SOLVER} failed (exit {rc}) in {case}: {fatal.strip()}")
    return EngineRecord(
        output="foam", raw=case,
        timing={"solver_time_s": solver_time},
        values={"d": rh.d, "rho_bulk": rh.rho_bulk, "phi": rh.phi, "ke_rest_J": None,
                "rheology": asdict(rh),
                "front_margin_m": 2 * setup.cell_size_m, "front_threshold": rh.d / (4 * rh.phi),
                "solver_log": text},
        summary={"n_cells": setup.n_cells, "cells_across_length": setup.cells_across_length,
                 "cell_size_m": setup.cell_size_m})
