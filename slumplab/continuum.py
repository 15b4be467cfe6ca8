"""Continuum engine: the mu(I) free-surface solver ``slumpMuIFoam`` (continuum_reference/solver).

A scene with ``engine: continuum`` runs here: the OpenFOAM case is written from the scene's column
and domain (a 2-D x-z mesh of square cells, ``continuum.cells_across_length`` across L0), the
granular phase takes mu_s, mu_2, I0 from ``continuum:`` or from a closure file of ``python -m
analysis fit`` (docs/data/closure_incline.yaml), and its bulk density phi rho_s from the closure's
phi_max or the scene's packing.  ``slumpMuIFoam`` runs, then :mod:`analysis.foam` reads the
phase fraction and returns the same observables (and plots) as a DEM run.

The same case writers build the steady inclined-plane check (:func:`write_incline_case`) of
``tests/test_continuum.py``.
"""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import yaml

from .scene import CONTINUUM_DEFAULTS, Scene, SceneError

__all__ = ["Rheology", "REGULARISATIONS", "CONTINUUM_DEFAULTS", "continuum_options", "rheology_for",
           "read_closure", "write_incline_case", "write_collapse_case", "run_solver", "solver_path", "run_scene",
           "bagnold_profile", "bagnold_flux", "continuum_setup"]

REPO = Path(__file__).resolve().parents[1]
FOAM_ENV = REPO / "tools" / "foam_env.sh"
G = 9.81

#: scene ``continuum.regularisation`` -> the solver's run-time selected rheology model
REGULARISATIONS = {"lagree": "capFloorMuI", "barker-gray": "partialRegularisationMuI",
                   "none": "plainMuI"}

#: Largest Courant number of a collapse run (the VOF advection is explicit).
MAX_COURANT = 0.2
#: PIMPLE outer correctors of a collapse run (the viscosity is updated in each; see
#: :func:`write_collapse_case`).
N_OUTER = 3
#: PISO pressure correctors of a collapse run: with the viscosity cap the momentum matrix is
#: dominated by its viscous off-diagonal, and with 3 a pressure-velocity mode grew on 1 mm cells
#: (a = 2, 40 cells across L0) once most of the pile was at the cap.
N_CORR = 6

#: Jop, Forterre & Pouliquen 2006 glass beads: used when neither the scene nor a closure says
JOP_2006 = {"mu_s": 0.382, "mu_2": 0.643, "I0": 0.279}


def solver_path() -> Path:
    """The solver built by ``tools/build_solvers.sh`` (``make solvers``)."""
    return REPO / "build" / "foam" / "bin" / "slumpMuIFoam"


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

    @property
    def rho_bulk(self) -> float:
        return self.phi * self.rho_s

    def mu(self, I: float) -> float:
        return self.mu_s + (self.mu_2 - self.mu_s) / (1.0 + self.I0 / I)

    def I_of_mu(self, mu: float) -> float:
        """Inverse of mu(I) for mu_s < mu < mu_2."""
        if not self.mu_s < mu < self.mu_2:
            raise ValueError(f"mu = {mu:g} outside (mu_s, mu_2) = ({self.mu_s:g}, {self.mu_2:g})")
        return self.I0 * (mu - self.mu_s) / (self.mu_2 - mu)


def bagnold_profile(z, h: float, angle_deg: float, rh: Rheology):
    """Steady mu(I) flow down an incline (Bagnold profile), velocity u(z) [m/s].

    tau/p = tan(theta) at every depth, so I = I(tan theta) is uniform, p = phi rho_s g cos(theta)
    (h - z) and du/dz = I sqrt(p / rho_s) / d, which integrates from u(0) = 0 to
    u = (2/3) (I/d) sqrt(phi g cos theta) (h^1.5 - (h - z)^1.5).
    """
    th = math.radians(angle_deg)
    I = rh.I_of_mu(math.tan(th))
    z = np.clip(np.asarray(z, float), 0.0, h)
    return (2.0 / 3.0) * (I / rh.d) * math.sqrt(rh.phi * G * math.cos(th)) * (h**1.5 - (h - z) ** 1.5)


def bagnold_flux(h: float, angle_deg: float, rh: Rheology) -> float:
    """Flux per unit width q = int_0^h u dz = (2/5) (I/d) sqrt(phi g cos theta) h^2.5 [m^2/s]."""
    th = math.radians(angle_deg)
    I = rh.I_of_mu(math.tan(th))
    return 0.4 * (I / rh.d) * math.sqrt(rh.phi * G * math.cos(th)) * h**2.5


# ---- OpenFOAM dictionaries ------------------------------------------------------------------
def _header(cls: str, obj: str, location: str | None = None) -> str:
    loc = f'    location    "{location}";\n' if location else ""
    return ("FoamFile\n{\n    version     2.0;\n    format      ascii;\n"
            f"    class       {cls};\n{loc}    object      {obj};\n}}\n\n")


def _write(path: Path, cls: str, obj: str, body: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(_header(cls, obj) + body.strip() + "\n")


def _vec(v) -> str:
    return "(" + " ".join(f"{x:.12g}" for x in v) + ")"


def _block_mesh(case: Path, lx: float, lz: float, nx: int, nz: int, thickness: float,
                patches: dict[str, tuple[str, list[str]]]) -> None:
    """A one-block x-z mesh, one cell thick in y (``frontAndBack`` empty).

    ``patches`` maps name -> (type, faces), faces among ``bottom top left right``.
    """
    # x1 = x, x2 = y (the empty thickness), x3 = z
    pts = [(0, 0, 0), (lx, 0, 0), (lx, thickness, 0), (0, thickness, 0),
           (0, 0, lz), (lx, 0, lz), (lx, thickness, lz), (0, thickness, lz)]
    faces = {"bottom": "(0 3 2 1)", "top": "(4 5 6 7)", "left": "(0 4 7 3)", "right": "(2 6 5 1)"}
    bnd = []
    for name, (typ, sides) in patches.items():
        extra = ""
        if typ == "cyclic":
            extra = f"        neighbourPatch {patches[name][1][1]};\n"
            sides = sides[:1]
        bnd.append(f"    {name}\n    {{\n        type {typ};\n{extra}        faces ("
                   + " ".join(faces[s] for s in sides) + ");\n    }")
    bnd.append("    frontAndBack\n    {\n        type empty;\n        faces ((3 7 6 2) (1 5 4 0));\n    }")
    body = ("convertToMeters 1;\n\nvertices\n(\n" + "\n".join("    " + _vec(p) for p in pts) + "\n);\n\n"
            f"blocks\n(\n    hex (0 1 2 3 4 5 6 7) ({nx} 1 {nz}) simpleGrading (1 1 1)\n);\n\n"
            "edges ();\n\nboundary\n(\n" + "\n".join(bnd) + "\n);\n\nmergePatchPairs ();\n")
    _write(case / "system" / "blockMeshDict", "dictionary", "blockMeshDict", body)


def _field(case: Path, name: str, cls: str, dims: str, internal: str, bcs: dict[str, str]) -> None:
    b = "\n".join(f"    {p}\n    {{\n        {bc}\n    }}" for p, bc in bcs.items())
    b += "\n    frontAndBack\n    {\n        type empty;\n    }"
    _write(case / "0" / name, cls, name,
           f"dimensions      {dims};\n\ninternalField   {internal};\n\nboundaryField\n{{\n{b}\n}}\n")


def _common_system(case: Path, end_time: float, write_interval: float, max_co: float,
                   max_dt: float, n_outer: int = 1, n_corr: int = 3) -> None:
    _write(case / "system" / "controlDict", "dictionary", "controlDict", f"""
application     slumpMuIFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {end_time:.10g};
deltaT          {min(1e-5, max_dt):.6g};
writeControl    adjustableRunTime;
writeInterval   {write_interval:.10g};
purgeWrite      0;
writeFormat     ascii;
writePrecision  8;
writeCompression off;
timeFormat      general;
timePrecision   8;
runTimeModifiable false;
adjustTimeStep  yes;
maxCo           {max_co:g};
maxDeltaT       {max_dt:g};
""")
    _write(case / "system" / "fvSchemes", "dictionary", "fvSchemes", """
ddtSchemes      { default Euler; }
gradSchemes     { default Gauss linear; }
divSchemes
{
    default                         none;
    div(rhoPhi,U)                   Gauss linearUpwind grad(U);
    div(phi,alpha)                  Gauss vanLeer;
    div(phirb,alpha)                Gauss linear;
    div((muEff*dev2(T(grad(U)))))   Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes   { default corrected; }
""")
    _write(case / "system" / "fvSolution", "dictionary", "fvSolution", f"""
solvers
{{
    alpha.granular
    {{
        cAlpha          1;
        nLimiterIter    5;
    }}
    p_rgh
    {{
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-8;
        relTol          0.01;
    }}
    p_rghFinal
    {{
        $p_rgh;
        relTol          0;
    }}
    "(U|UFinal)"
    {{
        solver          PBiCGStab;
        preconditioner  DILU;
        tolerance       1e-9;
        relTol          0;
    }}
}}
PIMPLE
{{
    momentumPredictor   yes;
    nOuterCorrectors    {n_outer};
    nCorrectors         {n_corr};
    nNonOrthogonalCorrectors 0;
    pRefCell            0;
    pRefValue           0;
}}
relaxationFactors {{ equations {{ ".*" 1; }} }}
""")


def _granular_properties(case: Path, rh: Rheology, fluid: dict | None,
                         body_acceleration=(0.0, 0.0, 0.0), transpose_stress: bool = True) -> None:
    transpose = "on" if transpose_stress else "off"
    rho_a, mu_a = (fluid["density"], fluid["viscosity"]) if fluid else (1e-3, 1e-8)
    _write(case / "constant" / "granularProperties", "dictionary", "granularProperties", f"""
// written by slumplab.continuum (mu_s, mu_2, I0 from: {rh.source or 'given'})
rhoS            {rh.rho_s:.10g};      // grain density [kg/m3]
phiS            {rh.phi:.10g};        // bulk solid fraction: phase density phiS rhoS
d               {rh.d:.10g};          // grain diameter [m]
rhoAmbient      {rho_a:.10g};
muAmbient       {mu_a:.10g};
bodyAcceleration {_vec(body_acceleration)};
uMaxAllowed     100;
transposeStress {transpose};
rheology
{{
    model           {REGULARISATIONS[rh.regularisation]};
    {REGULARISATIONS[rh.regularisation]}Coeffs
    {{
        muS             {rh.mu_s:.10g};
        mu2             {rh.mu_2:.10g};
        I0              {rh.I0:.10g};
        etaMax          {rh.eta_max:.10g};
        etaMinCoeff     {rh.eta_min_coeff:.10g};
    }}
}}
""")


def _gravity(case: Path, g, h_ref: float) -> None:
    _write(case / "constant" / "g", "uniformDimensionedVectorField", "g",
           f"dimensions      [0 1 -2 0 0 0 0];\nvalue           {_vec(g)};\n")
    _write(case / "constant" / "hRef", "uniformDimensionedScalarField", "hRef",
           f"dimensions      [0 1 0 0 0 0 0];\nvalue           {h_ref:.12g};\n")


def write_incline_case(case: str | Path, rh: Rheology, angle_deg: float, depth: float, n_cells: int,
                       end_time: float, write_interval: float | None = None,
                       max_co: float = 0.5, max_dt: float | None = None) -> Path:
    """Steady flow down a rough incline: a periodic column one cell long, all granular.

    x (down-slope) is cyclic, the base (z = 0) no-slip, the surface (z = depth) stress-free with
    p = 0.  Gravity is split: its slope-normal part g cos(theta) goes through p_rgh, its
    down-slope part g sin(theta) is the solver's ``bodyAcceleration`` (periodic in x).
    ``max_dt`` (default end_time / 200): the viscosity is lagged by one step, so a flow starting
    from rest at the cap speeds up by about tan(theta)/mu per step; near mu_s it needs many steps.
    """
    case = Path(case)
    if case.exists():
        shutil.rmtree(case)
    th = math.radians(angle_deg)
    dz = depth / n_cells
    _block_mesh(case, 4 * dz, depth, 1, n_cells, dz,
                {"inlet": ("cyclic", ["left", "outlet"]), "outlet": ("cyclic", ["right", "inlet"]),
                 "base": ("wall", ["bottom"]), "surface": ("patch", ["top"])})
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)",
           {"inlet": "type cyclic;", "outlet": "type cyclic;", "base": "type noSlip;",
            "surface": "type slip;"})
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {"inlet": "type cyclic;", "outlet": "type cyclic;", "base": "type fixedFluxPressure;",
            "surface": "type fixedValue; value uniform 0;"})
    _field(case, "alpha.granular", "volScalarField", "[0 0 0 0 0 0 0]", "uniform 1",
           {"inlet": "type cyclic;", "outlet": "type cyclic;", "base": "type zeroGradient;",
            "surface": "type zeroGradient;"})
    _gravity(case, (0.0, 0.0, -G * math.cos(th)), depth)
    _granular_properties(case, rh, None, body_acceleration=(G * math.sin(th), 0.0, 0.0))
    # 6 pressure correctors: with the cap the momentum matrix is dominated by its viscous
    # off-diagonal and 3 let a pressure-velocity mode grow on fine meshes (80 cells over 10 d)
    _common_system(case, end_time, write_interval or end_time / 10, max_co,
                   max_dt=max_dt or end_time / 200, n_corr=6)
    return case


def write_collapse_case(case: str | Path, rh: Rheology, L0: float, H0: float, Lx: float, Lz: float,
                        cells_across: int, fluid: dict | None, end_time: float,
                        write_interval: float, max_co: float = 0.2, back_wall: str = "slip",
                        n_outer: int = N_OUTER, n_corr: int = N_CORR) -> Path:
    """A 2-D column collapse: granular block [0, L0] x [0, H0] at rest, gate removed at t = 0.

    Square cells of L0 / ``cells_across``; the base is no-slip (the rough base of the DEM runs),
    the back wall (x = 0) slip (``back_wall: slip``, a mirror plane) or no-slip, the end wall
    no-slip, the top an open atmosphere at p = 0.  ``n_outer`` PIMPLE outer correctors update the
    mu(I) viscosity within each step (at a = 2, 10 cells across: runout 3.38, 3.28, 3.169, 3.169
    with 1, 2, 3, 4, so 3 by default).
    """
    case = Path(case)
    if case.exists():
        shutil.rmtree(case)
    dx = L0 / cells_across
    nx, nz = int(round(Lx / dx)), int(math.ceil(Lz / dx - 1e-9))
    _block_mesh(case, nx * dx, nz * dx, nx, nz, dx,
                {"base": ("wall", ["bottom"]), "backWall": ("wall", ["left"]),
                 "endWall": ("wall", ["right"]), "atmosphere": ("patch", ["top"])})
    back = "type slip;" if back_wall == "slip" else "type noSlip;"
    _field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)",
           {"base": "type noSlip;", "backWall": back, "endWall": "type noSlip;",
            "atmosphere": "type pressureInletOutletVelocity; value uniform (0 0 0);"})
    _field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0",
           {"base": "type fixedFluxPressure; value uniform 0;",
            "backWall": "type fixedFluxPressure; value uniform 0;",
            "endWall": "type fixedFluxPressure; value uniform 0;",
            "atmosphere": "type totalPressure; p0 uniform 0; value uniform 0;"})
    _field(case, "alpha.granular", "volScalarField", "[0 0 0 0 0 0 0]", "uniform 0",
           {"base": "type zeroGradient;", "backWall": "type zeroGradient;",
            "endWall": "type zeroGradient;",
            "atmosphere": "type inletOutlet; inletValue uniform 0; value uniform 0;"})
    _write(case / "system" / "setFieldsDict", "dictionary", "setFieldsDict", f"""
defaultFieldValues ( volScalarFieldValue alpha.granular 0 );
regions
(
    boxToCell
    {{
        box (-1 -1 -1) ({L0 - 1e-9 * L0:.12g} 1 {H0 - 1e-9 * H0:.12g});
        fieldValues ( volScalarFieldValue alpha.granular 1 );
    }}
);
""")
    _gravity(case, (0.0, 0.0, -G), nz * dx)
    _granular_properties(case, rh, fluid)
    _common_system(case, end_time, write_interval, max_co, max_dt=write_interval / 2,
                   n_outer=n_outer, n_corr=n_corr)
    return case


def run_solver(case: str | Path, log_name: str = "log.slumpMuIFoam", timeout: float | None = None,
               pre: tuple[str, ...] = ("blockMesh",), nprocs: int = 1) -> tuple[int, str, float]:
    """blockMesh (and ``pre`` tools), then ``slumpMuIFoam`` in ``case``, nice'd.

    Returns
    -------
    (int, str, float)
        The solver's exit status, its log text and its wall time [s].
    """
    case = Path(case)
    exe = solver_path()
    if not exe.is_file():
        raise FileNotFoundError(f"{exe} is missing: run `make solvers` (bash tools/build_solvers.sh)")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    for tool in pre:
        p = subprocess.run(["bash", "-c", f'source "{FOAM_ENV}" && {tool}'], cwd=case, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        (case / f"log.{tool.split()[0]}").write_text(p.stdout)
        if p.returncode != 0:
            raise RuntimeError(f"{tool} failed in {case}:\n{p.stdout[-3000:]}")
    if nprocs > 1:
        # slabs along x, as the DEM runs (Debian's scotch decomposition is a stub)
        _write(case / "system" / "decomposeParDict", "dictionary", "decomposeParDict",
               f"numberOfSubdomains {nprocs};\nmethod simple;\n"
               f"simpleCoeffs {{ n ({nprocs} 1 1); delta 0.001; }}\n")
        p = subprocess.run(["bash", "-c", f'source "{FOAM_ENV}" && decomposePar -force'], cwd=case,
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        (case / "log.decomposePar").write_text(p.stdout)
        if p.returncode != 0:
            raise RuntimeError(f"decomposePar failed in {case}:\n{p.stdout[-3000:]}")
        cmd = f'mpirun --oversubscribe -np {nprocs} nice "{exe}" -parallel'
    else:
        cmd = f'nice "{exe}"'
    t0 = time.perf_counter()
    p = subprocess.run(["bash", "-c", f'source "{FOAM_ENV}" && {cmd}'], cwd=case, env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    (case / log_name).write_text(p.stdout)
    if nprocs > 1 and p.returncode == 0:
        r = subprocess.run(["bash", "-c", f'source "{FOAM_ENV}" && reconstructPar -withZero'], cwd=case,
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        (case / "log.reconstructPar").write_text(r.stdout)
    return p.returncode, p.stdout, wall


# ---- the engine ------------------------------------------------------------------------------
def continuum_options(scene: Scene) -> dict:
    """The scene's ``continuum:`` block with its defaults (a scene may leave it out)."""
    return {**CONTINUUM_DEFAULTS, **scene.data.get("continuum", {})}


def read_closure(path: str | Path) -> dict:
    """mu_s, mu_2, I0 (and phi_max when there) of a closure file of ``python -m analysis fit``."""
    raw = yaml.safe_load(Path(path).read_text())
    out = {}
    for k in ("mu_s", "mu_2", "I0", "phi_max"):
        v = raw.get(k)
        if isinstance(v, dict):
            v = v.get("value")
        if v is not None:
            out[k] = float(v)
    missing = {"mu_s", "mu_2", "I0"} - set(out)
    if missing:
        raise SceneError("continuum.closure", str(path), "a closure file with mu_s, mu_2, I0 "
                         f"(missing: {', '.join(sorted(missing))})")
    return out


def rheology_for(scene: Scene) -> Rheology:
    """The granular phase of a collapse scene.

    mu_s, mu_2, I0 from ``continuum.mu_s/mu_2/I0``, else the ``continuum.closure`` file, else the
    glass beads of Jop et al. 2006.  phi (bulk density phi rho_s): ``packing.volume_fraction``
    when the scene gives one, else the closure's phi_max (the dense limit of phi(I)), else 0.60.
    The cap is ``eta_max_factor`` x phi rho_s sqrt(g H0) H0, the viscosity scale of a flow of
    depth H0 (mu p / gammaDot with p ~ rho g H0 and gammaDot ~ sqrt(g / H0)).
    """
    s = scene.data
    c = continuum_options(scene)
    if c["mu_s"] is not None:
        mu = {k: float(c[k]) for k in ("mu_s", "mu_2", "I0")}
        source = "scene continuum.mu_s/mu_2/I0"
    elif c["closure"] is not None:
        mu = read_closure(c["closure"])
        source = f"closure {c['closure']}"
    else:
        mu = dict(JOP_2006)
        source = "Jop et al. 2006 glass beads (no closure given)"
    phi = s["packing"].get("volume_fraction") or mu.get("phi_max") or 0.60
    rho_s = float(s["grains"]["density"])
    H0 = float(s["column"]["height"])
    eta_max = float(c["eta_max_factor"]) * phi * rho_s * math.sqrt(G * H0) * H0
    return Rheology(mu_s=mu["mu_s"], mu_2=mu["mu_2"], I0=mu["I0"], d=scene.diameter, rho_s=rho_s,
                    phi=float(phi), regularisation=c["regularisation"], eta_max=eta_max,
                    source=source)


def continuum_setup(scene: Scene) -> dict:
    """Everything derived from the scene before a folder is opened (raises on what cannot run)."""
    if scene.geometry != "collapse":
        raise SceneError("geometry", scene.geometry, "the continuum engine runs collapse scenes")
    if not solver_path().is_file():
        raise FileNotFoundError(f"{solver_path()} is missing: run `make solvers`")
    s = scene.data
    c = continuum_options(scene)
    rh = rheology_for(scene)
    n = int(c["cells_across_length"])
    L0 = float(s["column"]["length"])
    dx = L0 / n
    nx = int(round(float(s["domain"]["length"]) / dx))
    nz = int(math.ceil(float(s["domain"]["height"]) / dx - 1e-9))
    return {"rheology": asdict(rh), "rho_bulk": rh.rho_bulk, "cells_across_length": n,
            "cell_size_m": dx, "cell_size_d": dx / rh.d, "n_cells": nx * nz, "nx": nx, "nz": nz,
            "back_wall": c["back_wall"], "max_courant": MAX_COURANT, "outer_correctors": N_OUTER,
            "pressure_correctors": N_CORR,
            "solver": str(solver_path())}


def run_scene(scene: Scene, plan, out: str | Path, nprocs: int = 1, force: bool = False,
              log: Callable[[str], None] = print) -> dict:
    """Run a collapse scene with ``slumpMuIFoam`` into the run folder ``out``; return its summary.

    The folder gets ``scene.yaml``, ``plan.json``, ``setup.json``, the OpenFOAM case ``case/``
    (with ``log.slumpMuIFoam``), ``timeseries.csv``, the plots of a DEM run, ``summary.json``
    (the DEM keys, plus the continuum's) and, last, ``DONE``.
    """
    from analysis import foam
    from analysis.plots import plot_collapse

    from .run import finish_run, open_run

    t_start = time.perf_counter()
    plan, setup, run = open_run(scene, out, force, continuum_setup, setup_to_dict=lambda x: x,
                                plan=plan)
    s = scene.data
    L0, H0 = float(s["column"]["length"]), float(s["column"]["height"])
    W = float(s["domain"]["thickness"])
    rh = Rheology(**setup["rheology"])
    log(f"slumplab: {scene.name}: engine continuum ({plan.reasons['engine']})")
    log(f"  slumpMuIFoam, {setup['nx']} x {setup['nz']} cells of {setup['cell_size_m']:.3g} m "
        f"({setup['cells_across_length']} across L0), mu_s {rh.mu_s:.4g}, mu_2 {rh.mu_2:.4g}, "
        f"I0 {rh.I0:.4g} ({rh.source}), regularisation {rh.regularisation}, {nprocs} rank(s)")
    case = write_collapse_case(run / "case", rh, L0, H0, float(s["domain"]["length"]),
                               float(s["domain"]["height"]), setup["cells_across_length"],
                               scene.fluid, end_time=float(s["run"]["end_time"]),
                               write_interval=float(s["run"]["output_interval"]),
                               max_co=MAX_COURANT, back_wall=setup["back_wall"])
    rc, text, solver_time = run_solver(case, pre=("blockMesh", "setFields"), nprocs=nprocs)
    vals = foam.solver_log_values(text)
    if rc != 0:
        fatal = text[text.find("FOAM FATAL"):][:600] if "FOAM FATAL" in text else text[-600:]
        raise RuntimeError(f"slumpMuIFoam failed (exit {rc}) in {case}: {fatal.strip()}")

    t_an = time.perf_counter()
    hist = foam.collapse_history(case, rh.rho_bulk, W, front_threshold=rh.d / (4 * rh.phi))
    obs = foam.final_observables(hist, L0)
    hist.series.to_csv(run / "timeseries.csv", index=False)
    plot_collapse(hist, L0, H0, run, title=scene.name + " (continuum)")
    ser = hist.series
    ke = ser["ke"].to_numpy()
    mass = ser["mass"].to_numpy()
    analysis_time = time.perf_counter() - t_an
    wall = time.perf_counter() - t_start
    window = vals.get("wellPosedModel", [float("nan"), float("nan")])
    summary = {
        "scene": scene.name,
        "engine": "continuum",
        "physics": plan.effects,
        "physics_reasons": plan.reasons,
        "physics_excluded": plan.excluded,
        "dimensionless_numbers": plan.numbers,
        "n_particles": None,
        "n_cells": setup["n_cells"],
        "cells_across_length": setup["cells_across_length"],
        "cell_size_m": setup["cell_size_m"],
        "initial_volume_fraction": rh.phi,
        "target_volume_fraction": s["packing"].get("volume_fraction"),
        "packing_state": s["packing"].get("state"),
        "initial_height_m": float(ser["wall_height"].iloc[0]),
        "aspect_ratio": scene.aspect_ratio,
        "runout_m": obs["runout_m"],
        "runout_normalized": obs["runout_normalized"],
        "final_height_m": obs["final_height_m"],
        "final_height_normalized": obs["final_height_normalized"],
        "duration_s": obs["duration_s"],
        "simulated_time_s": float(ser["t"].iloc[-1]),
        "grain_diameter_m": rh.d,
        "grains_lost": None,
        "mass_relative_change": float(abs(mass[-1] - mass[0]) / mass[0]),
        "kinetic_energy_peak_J": float(ke.max()),
        "kinetic_energy_final_J": float(ke[-1]),
        # at rest: the kinetic energy fell below 1e-4 of its peak (the mu(I) fluid creeps)
        "at_rest": bool(ke[-1] < 1e-4 * ke.max()),
        "front_reached_end_wall": bool(obs["runout_m"] > float(s["domain"]["length"]) - 2 * setup["cell_size_m"]),
        "rheology": {"model": vals.get("rheology"), "mu_s": rh.mu_s, "mu_2": rh.mu_2, "I0": rh.I0,
                     "source": rh.source, "regularisation": rh.regularisation,
                     "eta_max_Pa_s": rh.eta_max, "eta_min_Pa_s": vals.get("etaMin"),
                     "phi": rh.phi, "rho_bulk": rh.rho_bulk},
        "well_posed_window": window,
        "ill_posed_fraction": vals.get("illPosedFraction"),
        "well_posedness_warnings": vals.get("warnings"),
        "mpi_ranks": nprocs,
        "wall_time_s": wall,
        "solver_time_s": solver_time,
        "analysis_time_s": analysis_time,
        "outside_solver_fraction": 1.0 - solver_time / wall,
        "completed": True,
    }
    if summary["front_reached_end_wall"]:
        log("  WARNING: the front reached the end wall: domain.length is too short for this runout")
    if vals.get("warnings"):
        log(f"  note: I left the well-posed window {window[0]:.3g} < I < {window[1]:.3g} "
            f"(Barker et al. 2015) in {100 * (vals.get('illPosedFraction') or 0):.0f} % of the "
            "granular volume-time (static zones sit below it; see case/log.slumpMuIFoam)")
    finish_run(run, summary, wall)
    log(f"  done: runout (L-L0)/L0 = {obs['runout_normalized']:.3f}, H/L0 = "
        f"{obs['final_height_normalized']:.3f}, solver {solver_time:.0f} s, wall {wall:.0f} s "
        f"-> {run}/summary.json")
    return summary
