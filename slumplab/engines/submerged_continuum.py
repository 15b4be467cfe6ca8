"""The submerged continuum engine: the mixture–Darcy solver ``slumpMixtureFoam``
(continuum_reference/mixture_solver) and its case writers.

The solver (docs/submerged-continuum.md): a divergence-free mixture velocity, the solid fraction
carried by the grains' own flux, an excess pore pressure from the skeleton's dilatancy and
compressibility with Darcy drainage, and μ(J) friction with Pailha & Pouliquen's tan ψ on the
contact pressure.

A collapse scene with ``engine: continuum`` in a liquid runs here (:func:`slumplab.engines.engine_for`
routes it when the plan's closure is immersed): φ0 is the scene's ``packing.volume_fraction``,
μ(J), φ_c and K come from the plan (:func:`slumplab.plan.immersed_continuum_closure`), the
permeability from ``fidelity.drag_law`` (the law the CFD-DEM grains feel), the mesh and solver
controls from the same ``fidelity`` keys as the dry continuum.  The raw output is the case's
solid fraction and its basal excess pore pressure probes.

:func:`write_column_case` builds the 1-D vertical column of the verification tests
(tests/integration/test_mixture_column.py): hydrostatic rest, Terzaghi consolidation and
hindered settling; :func:`write_incline_case` the periodic immersed incline (steady μ(J) flow);
:func:`write_collapse_case` the 2-D collapse in a tank.
"""
from __future__ import annotations

import math
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

from slumpcore import G, basal_probes_x, drag_blend_weight

from ..backends import openfoam as of
from ..plan import Plan
from ..scene import (IMMERSED_CONTINUUM_DEFAULTS, IMMERSED_PRESSURE_COUPLINGS, OPTIONAL, Scene,
                     continuum_fidelity, immersed_control_refused)
from . import EngineRecord, EngineRefused
from .continuum import (_block_mesh, _field, _gravity, _sig, collapse_mesh, collapse_steps_and_dumps,
                        continuum_options)

__all__ = ["NAME", "GEOMETRY", "EFFECTS", "SOLVER", "MixtureProperties", "SubmergedSetup", "setup",
           "describe", "estimate", "run", "write_column_case", "write_incline_case",
           "write_collapse_case", "BASAL_PROBES_X", "PERMEABILITY_OF_DRAG", "run_solver",
           "solver_path"]

NAME = "submerged_continuum"
GEOMETRY = "collapse"
#: plan effects this engine implements: contacts by the mu(J) rheology on the contact pressure,
#: the rough base by a no-slip wall; the liquid's drag as Darcy flow through the pile, buoyancy
#: and the pressure-gradient force in the mixture's momentum, the pore pressure by its own
#: equation.  Not added mass or lift (they matter only at St > 1), side walls or rolling resistance
EFFECTS = ("gravity", "hertz_mindlin_contacts", "base_friction", "rough_base", "fluid_drag",
           "buoyancy", "pressure_gradient", "pore_pressure")
#: effects the mixture cannot leave out: they are its equations
BUILT_IN = ("buoyancy", "pressure_gradient", "pore_pressure", "fluid_drag")
SOLVER = "slumpMixtureFoam"
#: the permeability laws of the solver: KozenyCarman (d^2 (1-phi)^3 / (A phi^2)) or the Stokes
#: limit of the CFD-DEM engine's DiFelice drag (d^2 (1-phi)^(1+chi) / (17.28 phi))
PERMEABILITY_MODELS = ("KozenyCarman", "DiFelice", "DiFeliceBeetstra")
#: scene ``fidelity.drag_law`` -> the permeability with the same dense, slow-flow limit:
#: Di Felice's own Stokes limit; Gidaspow's dense branch is Ergun, whose viscous term is
#: Kozeny–Carman with A = 150; Beetstra et al. 2007's F0 is 10 phi/(1 - phi)^2 + O((1 - phi)^2),
#: Carman's A = 180; the blend of Di Felice and Beetstra joins those two resistances with its step
PERMEABILITY_OF_DRAG = {"DiFelice": {"model": "DiFelice", "chi": 3.7},
                        "DiFeliceBeetstra": {"model": "DiFeliceBeetstra", "chi": 3.7, "A": 180.0,
                                             "phiLow": 0.50, "phiHigh": 0.55},
                        "Gidaspow": {"model": "KozenyCarman", "A": 150.0},
                        "Beetstra": {"model": "KozenyCarman", "A": 180.0}}


def solver_path() -> Path:
    return of.solver_path(SOLVER)


@dataclass(frozen=True)
class MixtureProperties:
    """``constant/mixtureProperties`` of ``slumpMixtureFoam``.

    Attributes
    ----------
    rho_s, rho_f, eta_f, d : float
        Grain density, liquid density [kg/m^3], liquid viscosity [Pa s], grain diameter [m].
    phi_contact : float
        Solid fraction above which the grains touch (below it no contact pressure).
    phi_max : float
        Upper bound of the solid fraction in the advection.
    compressibility : float
        The skeleton's coefficient of volume compressibility m_v [1/Pa].
    permeability : dict
        ``{"model": "KozenyCarman", "A": 150}`` or ``{"model": "DiFelice", "chi": 3.7}``.
    mu1, mu2, J0 : float
        mu(J) = mu1 + (mu2 - mu1)/(1 + J0/J).
    K, phi_c, b : float
        tan psi = K (phi - phi_c/(1 + b J^1/2)).
    eta_max : float
        Cap of the frictional viscosity [Pa s].
    c_alpha : float
        Compression of the pile's surface in the advection of phi (interFoam's cAlpha; 0 off).
    ps_min : float or None
        The contact pressure added in J = eta_f gammaDot/(p_s + ps_min) [Pa]; None: one grain
        layer's buoyant weight, phi_c (rho_s - rho_f) g d.  It keeps J finite in a liquefied
        cell (p_s = 0).
    initial_excess : str
        ``read`` (the written p_excess, 0: the buoyant weight on the contacts) or ``undrained``.
    consolidation : str
        ``coupled`` (the skeleton is also loaded by the change of the total load, m_v Dσ̄/Dt) or
        ``uncoupled`` (Terzaghi's constant total stress; the solver's ``consolidation``).
    """

    rho_s: float = 2500.0
    rho_f: float = 1010.0
    eta_f: float = 0.0121
    d: float = 225e-6
    phi_contact: float = 0.4
    phi_max: float = 0.65
    compressibility: float = 1e-6
    permeability: dict = field(default_factory=lambda: {"model": "KozenyCarman", "A": 150.0})
    mu1: float = 0.32
    mu2: float = 0.7
    J0: float = 0.005
    K: float = 0.0
    phi_c: float = 0.585
    b: float = 1.0
    eta_max: float = 1e3
    c_alpha: float = 0.0
    ps_min: float | None = None
    initial_excess: str = "read"
    consolidation: str = "coupled"
    body_acceleration: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        if self.permeability.get("model") not in PERMEABILITY_MODELS:
            raise ValueError(f"permeability.model {self.permeability.get('model')!r}: valid are "
                             f"{', '.join(PERMEABILITY_MODELS)}")
        if self.initial_excess not in ("read", "undrained"):
            raise ValueError(f"initial_excess {self.initial_excess!r}: valid are read, undrained")
        if self.consolidation not in ("coupled", "uncoupled"):
            raise ValueError(f"consolidation {self.consolidation!r}: valid are coupled, uncoupled")
        if self.ps_min is not None and not self.ps_min >= 0:
            raise ValueError(f"ps_min {self.ps_min}: valid is >= 0 [Pa] (or None: one grain layer)")
        if not 0 < self.phi_contact < self.phi_max < 1:
            raise ValueError(f"need 0 < phi_contact ({self.phi_contact}) < phi_max ({self.phi_max}) < 1")

    @property
    def contact_pressure_floor(self) -> float:
        """ps_min [Pa], or one grain layer's buoyant weight phi_c (rho_s - rho_f) g d."""
        if self.ps_min is not None:
            return self.ps_min
        return self.phi_c * (self.rho_s - self.rho_f) * G * self.d

    def permeability_over_viscosity(self, phi: float) -> float:
        """k(phi)/eta_f [m^3 s/kg], the solver's law (updatePermeability.H)."""
        a = max(phi, 0.01)
        perm = self.permeability
        kc = lambda: self.d ** 2 * (1 - a) ** 3 / (perm["A"] * a ** 2)
        df = lambda: self.d ** 2 * (1 - a) ** (1 + perm.get("chi", 3.7)) / (17.28 * a)
        if perm["model"] == "KozenyCarman":
            k = kc()
        elif perm["model"] == "DiFeliceBeetstra":
            # the drag's blend acts on the resistances 1/k
            w = drag_blend_weight(a, perm["phiLow"], perm["phiHigh"])
            k = 1.0 / ((1 - w) / df() + w / kc())
        else:
            k = df()
        return k / self.eta_f


def _properties(case: Path, mp: MixtureProperties) -> None:
    model = mp.permeability["model"]
    keys = {"KozenyCarman": ("A",), "DiFelice": ("chi",),
            "DiFeliceBeetstra": ("chi", "A", "phiLow", "phiHigh")}[model]
    perm = {"model": model, **{k: _sig(mp.permeability.get("chi", 3.7) if k == "chi" else mp.permeability[k], 10)
                               for k in keys}}
    of.write_foam_file(case / "constant" / "mixtureProperties", "dictionary", "mixtureProperties", {
        "rhoS": _sig(mp.rho_s, 10), "rhoF": _sig(mp.rho_f, 10), "etaF": _sig(mp.eta_f, 10),
        "d": _sig(mp.d, 10), "phiContact": _sig(mp.phi_contact, 10), "phiMax": _sig(mp.phi_max, 10),
        "cAlpha": _sig(mp.c_alpha, 10),
        "compressibility": _sig(mp.compressibility, 10), "initialExcessPressure": mp.initial_excess,
        "consolidation": mp.consolidation,
        "bodyAcceleration": tuple(_sig(a, 12) for a in mp.body_acceleration), "uMaxAllowed": 100,
        "permeability": perm,
        "rheology": {"mu1": _sig(mp.mu1, 10), "mu2": _sig(mp.mu2, 10), "J0": _sig(mp.J0, 10),
                     "etaMax": _sig(mp.eta_max, 10), "K": _sig(mp.K, 10),
                     "phiC": _sig(mp.phi_c, 10), "b": _sig(mp.b, 10),
                     "psMin": _sig(mp.contact_pressure_floor, 10)}})


def _system(case: Path, end_time: float, write_interval: float, max_dt: float, max_co: float,
            outer: int = 3, correctors: int = 6, functions: dict | None = None,
            pressure_coupling: str = "piso") -> None:
    """controlDict, fvSchemes and fvSolution.  ``pressure_coupling``: ``piso`` (``outer`` x
    ``correctors`` of ../solver/pEqn.H) or ``projection`` (the incremental projection of
    ../solver/pEqnProjection.H, one per outer corrector: ``correctors`` must be 1, started from
    the hydrostatic p_rgh of ../solver/hydrostaticStart.H)."""
    if pressure_coupling not in IMMERSED_PRESSURE_COUPLINGS:
        raise ValueError(f"pressure_coupling {pressure_coupling!r}: valid are {', '.join(IMMERSED_PRESSURE_COUPLINGS)}")
    if pressure_coupling == "projection" and int(correctors) != 1:
        raise ValueError(f"correctors {correctors}: the projection takes 1 (one per outer corrector)")
    of.write_foam_file(case / "system" / "controlDict", "dictionary", "controlDict", {
        **({"functions": functions} if functions else {}),
        "application": SOLVER, "startFrom": "startTime", "startTime": 0, "stopAt": "endTime",
        "endTime": _sig(end_time, 10), "deltaT": _sig(min(1e-4, max_dt), 6),
        "writeControl": "adjustableRunTime", "writeInterval": _sig(write_interval, 10),
        "purgeWrite": 0, "writeFormat": "ascii", "writePrecision": 10, "writeCompression": "off",
        "timeFormat": "general", "timePrecision": 8, "runTimeModifiable": False,
        "adjustTimeStep": "yes", "maxCo": _sig(max_co, 6), "maxDeltaT": _sig(max_dt, 6)})
    of.write_foam_file(case / "system" / "fvSchemes", "dictionary", "fvSchemes", {
        "ddtSchemes": {"default": "Euler"}, "gradSchemes": {"default": "Gauss linear"},
        "divSchemes": {"default": "none", "div(rhoPhi,U)": "Gauss linearUpwind grad(U)",
                       "div(phiUs,alpha)": "Gauss vanLeer", "div(phirb,alpha)": "Gauss linear",
                       "div(phiUs,p)": "Gauss upwind",
                       of.Raw("div((muEff*dev2(T(grad(U)))))"): "Gauss linear"},
        "laplacianSchemes": {"default": "Gauss linear corrected"},
        "interpolationSchemes": {"default": "linear"}, "snGradSchemes": {"default": "corrected"}})
    of.write_foam_file(case / "system" / "fvSolution", "dictionary", "fvSolution", {
        "solvers": {
            "alpha.solid": {"nLimiterIter": 3},
            "p_rgh": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-9, "relTol": 0.01},
            "p_rghFinal": {of.Raw("$p_rgh"): None, "relTol": 0},
            of.Raw('"(p_excess|p_excessFinal)"'): {"solver": "PBiCGStab", "preconditioner": "DILU", "tolerance": 1e-10,
                         "relTol": 0},
            of.Raw('"(U|UFinal)"'): {"solver": "PBiCGStab", "preconditioner": "DILU",
                                     "tolerance": 1e-10, "relTol": 0}},
        "PIMPLE": {"momentumPredictor": "yes", "nOuterCorrectors": int(outer),
                   "nCorrectors": int(correctors), "nNonOrthogonalCorrectors": 0,
                   # the projection starts from the hydrostatic p_rgh (hydrostaticStart.H)
                   **({"projection": "yes", "hydrostaticStart": "yes"} if pressure_coupling == "projection"
                      else {}),
                   "pRefCell": 0, "pRefValue": 0},
        "relaxationFactors": {"equations": {of.Raw('".*"'): 1}}})


def _loop(pressure_coupling: str, outer: int | None, correctors: int | None) -> tuple[int, int]:
    """The PIMPLE loop of a case writer: the given counts, else the coupling's (PISO 3 x 6, the
    writers' long-standing default; the projection 1 x 1)."""
    if pressure_coupling == "projection":
        return (1 if outer is None else outer), (1 if correctors is None else correctors)
    return (3 if outer is None else outer), (6 if correctors is None else correctors)


def _periodic_column(case: Path, height: float, n_cells: int) -> dict:
    """A column of ``n_cells`` square cells, one wide and cyclic in x, base ``base`` (wall) and
    top ``top``; returns the cyclic patches' boundary conditions."""
    dz = height / n_cells
    _block_mesh(case, dz, height, 1, n_cells, dz,
                {"left": {"type": "cyclic", "neighbourPatch": "right", "sides": ["left"]},
                 "right": {"type": "cyclic", "neighbourPatch": "left", "sides": ["right"]},
                 "base": {"type": "wall", "sides": ["bottom"]},
                 "top": {"type": "patch", "sides": ["top"]}})
    return {"left": {"type": "cyclic"}, "right": {"type": "cyclic"}}


def write_column_case(case: str | Path, mp: MixtureProperties, height: float, bed_height: float,
                      phi0: float, n_cells: int, end_time: float, write_interval: float,
                      max_dt: float | None = None, max_co: float = 0.5,
                      pressure_coupling: str = "piso") -> Path:
    """A 1-D vertical column of liquid, ``height`` high, one cell wide (cyclic in x), holding a
    uniform layer of solid fraction ``phi0`` from the base to ``bed_height``.

    The base is an impermeable no-slip wall; the top is the liquid's open surface (p = 0, the
    excess pore pressure 0, grains cannot enter).  Gravity is -z.
    """
    case = Path(case)
    if case.exists():
        shutil.rmtree(case)
    if not 0 < bed_height <= height:
        raise ValueError(f"bed_height {bed_height} must be in (0, height = {height}]")
    dz = height / n_cells
    cyc = _periodic_column(case, height, n_cells)
    zero = of.Raw("uniform 0")
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)",
           {**cyc, "base": {"type": "noSlip"},
            "top": {"type": "pressureInletOutletVelocity", "value": of.Raw("uniform (0 0 0)")}})
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {**cyc, "base": {"type": "fixedFluxPressure", "value": zero},
            "top": {"type": "totalPressure", "p0": zero, "value": zero}})
    _field(case, "p_excess", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {**cyc, "base": {"type": "zeroGradient"}, "top": {"type": "fixedValue", "value": zero}})
    # the layer: whole cells below bed_height, the cut cell by its filled fraction
    n_full = int(bed_height // dz)
    frac = bed_height / dz - n_full
    values = [phi0] * n_full + ([phi0 * frac] if n_full < n_cells and frac > 1e-12 else [])
    values += [0.0] * (n_cells - len(values))
    internal = (f"nonuniform List<scalar> {n_cells}\n(\n"
                      + "\n".join(f"{v:.12g}" for v in values) + "\n)")
    _field(case, "alpha.solid", "volScalarField", "[0 0 0 0 0 0 0]", internal,
           {**cyc, "base": {"type": "zeroGradient"},
            "top": {"type": "inletOutlet", "inletValue": zero, "value": zero}})
    _gravity(case, (0.0, 0.0, -G), height)
    _properties(case, mp)
    outer, correctors = _loop(pressure_coupling, None, None)
    _system(case, end_time, write_interval, max_dt=max_dt or write_interval / 4, max_co=max_co,
            outer=outer, correctors=correctors, pressure_coupling=pressure_coupling)
    return case


def write_incline_case(case: str | Path, mp: MixtureProperties, angle_deg: float, depth: float,
                       phi0: float, n_cells: int, end_time: float, write_interval: float,
                       max_dt: float | None = None, max_co: float = 0.5,
                       liquid_above: float = 0.0, outer: int | None = None, correctors: int | None = None,
                       probe_base: bool = False, pressure_coupling: str = "piso") -> Path:
    """A periodic layer of solid fraction ``phi0`` and ``depth`` on a rough incline under
    ``liquid_above`` of clear liquid (``n_cells`` across the layer, square cells): x (down-slope)
    cyclic, the base no-slip and impermeable, the top stress-free and drained (p = 0, p_e = 0).
    With no liquid above, grains that the drift carries through the top are lost: a layer that
    dilates or compacts needs liquid above it.  Gravity is split as in the dry incline: g cos(theta) through p_rgh, and
    g sin(theta) as the solver's bodyAcceleration, which acts on the excess density rho - rho_f
    only (the liquid's share is the mean pressure gradient of a closed tilted tank).  ``outer``
    x ``correctors``: the PIMPLE loop (default 3 x 6; fine meshes need more pressure correctors,
    docs/submerged-continuum.md, "Stability on fine meshes"); ``pressure_coupling: projection``
    takes the incremental projection instead (default and only ``correctors``: 1).  ``probe_base``: sample
    p_excess in the bottom cell at every time step (``postProcessing/probes/0/p_excess``)."""
    case = Path(case)
    if case.exists():
        shutil.rmtree(case)
    th = math.radians(angle_deg)
    dz = depth / n_cells
    n_total = n_cells + int(math.ceil(liquid_above / dz - 1e-9))
    height = n_total * dz
    cyc = _periodic_column(case, height, n_total)
    zero = of.Raw("uniform 0")
    zg = {"type": "zeroGradient"}
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)",
           {**cyc, "base": {"type": "noSlip"}, "top": {"type": "slip"}})
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {**cyc, "base": {"type": "fixedFluxPressure", "value": zero},
            "top": {"type": "fixedValue", "value": zero}})
    _field(case, "p_excess", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {**cyc, "base": zg, "top": {"type": "fixedValue", "value": zero}})
    layer = [phi0] * n_cells + [0.0] * (n_total - n_cells)
    _field(case, "alpha.solid", "volScalarField", "[0 0 0 0 0 0 0]",
           f"nonuniform List<scalar> {n_total}\n(\n" + "\n".join(f"{v:.12g}" for v in layer) + "\n)",
           {**cyc, "base": zg, "top": {"type": "inletOutlet", "inletValue": zero, "value": zero}})
    _gravity(case, (0.0, 0.0, -G * math.cos(th)), height)
    mp = MixtureProperties(**{**mp.__dict__, "body_acceleration": (G * math.sin(th), 0.0, 0.0)})
    _properties(case, mp)
    functions = None
    if probe_base:
        functions = {"probes": {
            "type": "probes", "libs": of.Raw('("libsampling.so")'), "writeControl": "timeStep",
            "writeInterval": 1, "fields": of.Raw("(p_excess)"),
            "probeLocations": of.Raw(f"(({_sig(0.5 * dz, 12)} {_sig(0.5 * dz, 12)} {_sig(0.5 * dz, 12)}))")}}
    _system(case, end_time, write_interval, max_dt=max_dt or write_interval / 4, max_co=max_co,
            **dict(zip(("outer", "correctors"), _loop(pressure_coupling, outer, correctors))),
            functions=functions, pressure_coupling=pressure_coupling)
    return case


#: Rondon et al. 2011's basal pore-pressure probes, distance from the back wall [m] (issue 13):
#: slumpcore.BASAL_PROBES_OVER_L0 of their L0 = 6 cm; a scene's column scales them (basal_probes_x)
BASAL_PROBES_X = basal_probes_x(0.06)


def write_collapse_case(case: str | Path, mp: MixtureProperties, L0: float, H0: float, phi0: float,
                        Lx: float, liquid_above: float, cells_across: int, end_time: float,
                        write_interval: float, probes_x=BASAL_PROBES_X, max_co: float = 0.5,
                        outer: int | None = None, correctors: int | None = None, back_wall: str = "slip",
                        pressure_coupling: str = "piso") -> Path:
    """A 2-D collapse in a tank of liquid: a block [0, L0] x [0, H0] of solid fraction ``phi0``
    at rest (its buoyant weight on the contacts, p_e = 0), the gate removed at t = 0.

    Square cells of L0 / ``cells_across``.  The base is a no-slip impermeable wall (Rondon's
    glued beads), the back wall (x = 0) a slip mirror, the end wall (x = ``Lx``) no-slip, and the
    top, ``liquid_above`` over the block, the liquid's open surface (p = 0, p_e = 0: the tank's
    liquid is much deeper than the grains' reach; what this leaves out is in the doc).  The
    basal excess pore pressure is sampled at ``probes_x`` (half a cell above the base) by
    OpenFOAM's ``probes`` function object, every time step.  ``back_wall: noslip`` makes the
    back wall no-slip.  ``outer`` x ``correctors``: the PIMPLE loop of ``pressure_coupling``
    (``piso``, default 3 x 6, or ``projection``, 1 x 1).
    """
    case = Path(case)
    if case.exists():
        shutil.rmtree(case)
    if not (0 < H0 and 0 < L0 < Lx and liquid_above > 0):
        raise ValueError(f"need 0 < L0 ({L0}) < Lx ({Lx}), H0 ({H0}) > 0, liquid_above ({liquid_above}) > 0")
    if not mp.phi_contact < phi0 <= mp.phi_max:
        raise ValueError(f"phi0 {phi0}: valid is (phi_contact {mp.phi_contact}, phi_max {mp.phi_max}]")
    dx = L0 / cells_across
    nx, nz = int(round(Lx / dx)), int(math.ceil((H0 + liquid_above) / dx - 1e-9))
    _block_mesh(case, nx * dx, nz * dx, nx, nz, dx,
                {"base": {"type": "wall", "sides": ["bottom"]},
                 "backWall": {"type": "wall", "sides": ["left"]},
                 "endWall": {"type": "wall", "sides": ["right"]},
                 "surface": {"type": "patch", "sides": ["top"]}})
    zero = of.Raw("uniform 0")
    zg = {"type": "zeroGradient"}
    walls = ("base", "backWall", "endWall")
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)",
           {"base": {"type": "noSlip"}, "backWall": {"type": "slip" if back_wall == "slip" else "noSlip"},
            "endWall": {"type": "noSlip"},
            "surface": {"type": "pressureInletOutletVelocity", "value": of.Raw("uniform (0 0 0)")}})
    ffp = {"type": "fixedFluxPressure", "value": zero}
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {**{w: ffp for w in walls}, "surface": {"type": "totalPressure", "p0": zero, "value": zero}})
    _field(case, "p_excess", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {**{w: zg for w in walls}, "surface": {"type": "fixedValue", "value": zero}})
    # the block by cell centres, as the dry writer; the cells are square and L0, H0 whole or cut
    values = []
    for k in range(nz):
        zc = (k + 0.5) * dx
        for i in range(nx):
            xc = (i + 0.5) * dx
            values.append(phi0 if (xc < L0 and zc < H0) else 0.0)
    _field(case, "alpha.solid", "volScalarField", "[0 0 0 0 0 0 0]",
           f"nonuniform List<scalar> {len(values)}\n(\n" + "\n".join(f"{v:.12g}" for v in values) + "\n)",
           {**{w: zg for w in walls},
            "surface": {"type": "inletOutlet", "inletValue": zero, "value": zero}})
    _gravity(case, (0.0, 0.0, -G), nz * dx)
    _properties(case, mp)
    probes = of.Raw("(" + " ".join(f"({_sig(x, 12)} {_sig(0.5 * dx, 12)} {_sig(0.5 * dx, 12)})"
                                   for x in probes_x) + ")")
    _system(case, end_time, write_interval, max_dt=write_interval / 4, max_co=max_co,
            **dict(zip(("outer", "correctors"), _loop(pressure_coupling, outer, correctors))),
            pressure_coupling=pressure_coupling, functions={"probes": {
                "type": "probes", "libs": of.Raw('("libsampling.so")'), "writeControl": "timeStep",
                "writeInterval": 1, "fields": of.Raw("(p_excess p_contact)"),
                "probeLocations": probes}})
    return case


def run_solver(case: str | Path, timeout: float | None = 600) -> tuple[int, str, float]:
    """blockMesh, then ``slumpMixtureFoam`` in ``case``: (exit status, log, wall time [s])."""
    return of.run_application(case, SOLVER, nprocs=1, pre=("blockMesh",), timeout=timeout,
                              reconstruct=False, log_name=f"log.{SOLVER}", check=False)


# ---- the engine ------------------------------------------------------------------------------
@dataclass(frozen=True)
class SubmergedSetup:
    """Numbers of a submerged continuum collapse derived from the scene and the plan."""

    mixture: MixtureProperties
    phi0: float
    liquid_above_m: float
    cells_across_length: int
    cell_size_m: float
    cell_size_d: float
    nx: int
    nz: int
    n_cells: int
    back_wall: str
    max_courant: float
    outer_correctors: int
    pressure_correctors: int
    pressure_coupling: str
    closure_source: str
    solver: str

    def to_dict(self) -> dict:
        return asdict(self)


def setup(scene: Scene, plan: Plan) -> SubmergedSetup:
    """The mixture, the mesh and the solver controls (raises before any folder exists).

    The viscosity cap is ``fidelity.eta_max_factor`` times φ0 ρs sqrt(g H0) H0, as in the dry
    continuum; ``fidelity.surface_compression`` (default 1) is the solver's cAlpha.  The solver
    controls are the dry continuum's but for :data:`slumplab.scene.IMMERSED_CONTINUUM_FIDELITY`
    (PISO 3 x 12 at Co 0.5), or with ``fidelity.pressure_coupling: projection`` for
    :data:`slumplab.scene.IMMERSED_PROJECTION_FIDELITY` (1 x 1); see
    :func:`slumplab.scene.continuum_fidelity`.
    """
    if scene.geometry != GEOMETRY:
        raise EngineRefused("the submerged continuum runs collapse scenes (geometry: collapse)")
    s = scene.data
    for e in BUILT_IN:
        if s["physics"].get(e) is False:
            raise EngineRefused(f"physics.{e}: false, but the submerged continuum cannot leave {e} "
                                "out (it is one of its equations): remove the key, or use engine: dem "
                                "for a dry reference")
    if not solver_path().is_file():
        raise EngineRefused(f"{solver_path()} is missing: run `make solvers`")
    phi0 = s["packing"].get("volume_fraction")
    imm = {**IMMERSED_CONTINUUM_DEFAULTS, **(s.get("continuum", {}).get("immersed") or {})}
    phi_contact = float(imm["phi_contact"])
    phi_max = 0.65
    if phi0 is None or not phi_contact < float(phi0) < phi_max:
        raise EngineRefused(f"packing.volume_fraction = {phi0}: a liquid continuum scene needs its "
                            f"initial solid fraction in ({phi_contact:g}, {phi_max:g}), above "
                            "continuum.immersed.phi_contact (Rondon et al. 2011: loose 0.55, dense 0.60)")
    phi0 = float(phi0)
    fluid = scene.fluid
    c = continuum_options(scene)
    fid = continuum_fidelity(s["fidelity"], liquid=True)
    refused = immersed_control_refused(fid)     # a scene edited past the scene check
    if refused:
        key, value, valid = refused
        raise EngineRefused(f"{key} = {value}: valid is {valid}")
    H0 = float(s["column"]["height"])
    liquid_above = float(s["domain"]["height"]) - H0
    if liquid_above <= 0:
        raise EngineRefused(f"domain.height = {s['domain']['height']} m: it must exceed column.height "
                            f"({H0} m): the liquid stands above the pile in the tank")
    rho_s = float(s["grains"]["density"])
    mu = plan.closure
    mp = MixtureProperties(
        rho_s=rho_s, rho_f=float(fluid["density"]), eta_f=float(fluid["viscosity"]),
        d=scene.diameter, phi_contact=phi_contact, phi_max=phi_max,
        compressibility=float(imm["compressibility"]), consolidation=str(imm["consolidation"]),
        permeability=dict(PERMEABILITY_OF_DRAG[s["fidelity"]["drag_law"]]),
        mu1=mu["mu_1"], mu2=mu["mu_2"], J0=mu["J0"], K=mu["K"], phi_c=mu["phi_c"],
        eta_max=float(s["fidelity"]["eta_max_factor"]) * phi0 * rho_s * math.sqrt(G * H0) * H0,
        c_alpha=float(s["fidelity"].get("surface_compression", OPTIONAL["fidelity.surface_compression"])))
    n, dx, nx, nz = collapse_mesh(scene)
    return SubmergedSetup(mixture=mp, phi0=phi0, liquid_above_m=liquid_above, cells_across_length=n,
                          cell_size_m=dx, cell_size_d=dx / mp.d, nx=nx, nz=nz, n_cells=nx * nz,
                          back_wall=c["back_wall"], max_courant=float(fid["courant_number"]),
                          outer_correctors=int(fid["outer_correctors"]),
                          pressure_correctors=int(fid["pressure_correctors"]),
                          pressure_coupling=str(fid["pressure_coupling"]),
                          closure_source=mu["source"], solver=str(solver_path()))


#: cost per cell and time step of slumpMixtureFoam [s] (3 outer x 12 pressure correctors and the
#: pore-pressure equation; measured at 3 x 6: 559 steps of 2,340 cells in 52 s on one core,
#: Rondon's loose pile at 20 across; 3 x 12 took 1.0-2.6 times as long on the same runs (beside other jobs),
#: docs/data/submerged_continuum_correctors.csv).  The estimate's step count, at the free-fall
#: speed, is an upper bound
CELL_STEP_S = 7e-5
#: bytes per cell of one written time (the solver's fields, ASCII)
WRITE_BYTES_PER_CELL = 300


def estimate(scene: Scene, setup: SubmergedSetup, nprocs: int) -> dict:
    """Cells, time steps (the Courant number at the free-fall speed sqrt(2 g H0), an upper bound
    in a liquid), written times, disk and wall time (rough)."""
    steps, dumps = collapse_steps_and_dumps(scene, setup.max_courant, setup.cell_size_m)
    return {"grains": None, "cells": setup.n_cells, "steps": steps, "dumps": dumps,
            "disk_bytes": dumps * setup.n_cells * WRITE_BYTES_PER_CELL,
            "wall_time_s": steps * setup.n_cells * CELL_STEP_S}


def describe(scene: Scene, setup: SubmergedSetup, nprocs: int) -> str:
    mp = setup.mixture
    return (f"  {SOLVER}, {setup.nx} x {setup.nz} cells of {setup.cell_size_m:.3g} m "
            f"({setup.cells_across_length} across L0, {setup.cell_size_d:.3g} d), phi0 {setup.phi0:.4g}, "
            f"mu(J) {mp.mu1:.4g}/{mp.mu2:.4g}/{mp.J0:.4g}, phi_c {mp.phi_c:.4g}, K {mp.K:.4g} "
            f"({setup.closure_source}), permeability {mp.permeability['model']}, "
            f"m_v {mp.compressibility:.3g} 1/Pa ({mp.consolidation} consolidation), surface compression {mp.c_alpha:g}, 1 rank" + (f" (of {nprocs} asked: the solver runs "
                                                             "serial)" if nprocs > 1 else ""))


def run(folder: Path, scene: Scene, plan: Plan, setup: SubmergedSetup, nprocs: int,
        log: Callable[[str], None], measure=None) -> EngineRecord:
    """Write ``case/`` and run ``slumpMixtureFoam`` (blockMesh, the solver), serial."""
    s = scene.data
    mp = setup.mixture
    probes = basal_probes_x(float(s["column"]["length"]))
    case = write_collapse_case(folder / "case", mp, float(s["column"]["length"]),
                               float(s["column"]["height"]), setup.phi0, float(s["domain"]["length"]),
                               setup.liquid_above_m, setup.cells_across_length,
                               end_time=float(s["run"]["end_time"]),
                               write_interval=float(s["run"]["output_interval"]),
                               max_co=setup.max_courant, outer=setup.outer_correctors,
                               correctors=setup.pressure_correctors, back_wall=setup.back_wall,
                               pressure_coupling=setup.pressure_coupling, probes_x=probes)
    rc, text, solver_time = run_solver(case, timeout=None)
    if rc != 0:
        fatal = text[text.find("FOAM FATAL"):][:600] if "FOAM FATAL" in text else text[-600:]
        raise of.FoamError(f"{SOLVER} failed (exit {rc}) in {case}: {fatal.strip()}")
    return EngineRecord(
        output="mixture", raw=case, timing={"solver_time_s": solver_time},
        values={"d": mp.d, "phi0": setup.phi0, "rho_s": mp.rho_s, "rho_f": mp.rho_f,
                "ke_rest_J": None, "probes_x": list(probes), "mixture": asdict(mp),
                "front_margin_m": 2 * setup.cell_size_m, "front_threshold": mp.d / 4},
        summary={"n_cells": setup.n_cells, "cells_across_length": setup.cells_across_length,
                 "cell_size_m": setup.cell_size_m, "closure_source": setup.closure_source})
