"""The scene: the one file a user writes, validated before any solver starts.

A scene is YAML in SI units.  :func:`load_scene` reads it, fills defaults, checks every key against
its valid range and returns a frozen :class:`Scene`.  Any violation raises :class:`SceneError`, whose
message names the key, the offending value and the valid range, so the command line can print it
on one line and exit with status 2.
"""
from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from slumpcore import FLUIDS, rayleigh_time

__all__ = ["Scene", "SceneError", "load_scene", "parse_yaml", "scene_from_dict", "FLUIDS", "EFFECTS", "DEFAULTS", "is_liquid",
           "INCLINE_DEFAULTS", "GEOMETRIES", "INCLINE_ANGLE_WINDOW", "CONTINUUM_DEFAULTS"]


class SceneError(ValueError):
    """A scene key holds a value outside its valid range (the message names key, value and range).

    The message is one line: the key and the value are shown as printable text cut to
    :data:`MAX_SHOWN` characters (a 5 MB value, or one with a newline, stays one short line).
    """

    def __init__(self, key: str, value: Any, valid: str):
        self.key, self.value, self.valid = key, value, valid
        super().__init__(f"scene key '{shown(key, quote=False)}' = {shown(value)} is invalid: "
                         f"{' '.join(str(valid).split())}")


#: longest text of a user's key or value in a message
MAX_SHOWN = 80


def shown(value: Any, quote: bool = True, limit: int = MAX_SHOWN) -> str:
    """``repr(value)`` (or ``str`` of a printable key with ``quote=False``) cut to ``limit``
    characters, on one line."""
    try:
        text = str(value) if (not quote and isinstance(value, str) and value.isprintable()) \
            else repr(value)
    except Exception:                      # noqa: BLE001 (a value whose repr fails)
        text = f"<{type(value).__name__}>"
    if len(text) > limit:
        text = text[:limit - 3] + "..."
    return text



#: Effects a scene may force in (true) or out (false) under ``physics:``.
EFFECTS = (
    "rolling_resistance", "sidewall_friction", "rough_base",
    "fluid_drag", "buoyancy", "pressure_gradient", "pore_pressure", "added_mass", "lift",
)

#: Defaults, merged under the user's scene.  ``None`` marks a key that must be given.
DEFAULTS: dict[str, Any] = {
    "name": None,
    "engine": "auto",
    "seed": 15485863,
    "column": {"length": None, "height": None},
    "domain": {"length": None, "height": None, "thickness": None, "sidewalls": "periodic",
               "sidewall_friction": None},
    "base": {"friction": 0.5, "rough": False},
    "grains": {"diameter": None, "size_spread": 0.1, "density": 2500.0, "young_modulus": 5.0e6,
               "poisson_ratio": 0.3, "restitution": 0.5, "friction": 0.5, "rolling_friction": 0.0},
    "packing": {},
    "fluid": "air",
    "run": {"end_time": 1.0, "output_interval": 0.01, "stop_at_rest": True},
    "fidelity": {"timestep_factor": 0.2, "stiffness_factor": 1.0, "grains_across_length": None,
                 "packing_tolerance": 0.01,
                 # CFD-DEM (engine cfddem): fluid cell size and Gaussian smoothing length in grain
                 # diameters, DEM steps per fluid step (null: the largest allowed), drag law,
                 # bed stabilisation c (deferred implicit bed drag; 0: off, the fluid step then
                 # limited to 0.36 of the bed relaxation time).  The drag law: Di Felice in
                 # suspensions, Beetstra in beds (docs/validation-cfddem.md, criteria M1-M3)
                 "cell_size": 3.0, "smoothing_length": 2.5, "coupling_interval": None,
                 "drag_law": "DiFeliceBeetstra", "bed_stabilisation": 1.0,
                 # continuum (engine continuum): square cells across L0, and the viscosity cap in
                 # units of the flow's viscosity scale phi rho_s sqrt(g H0) H0; its solver
                 # controls are the optional keys of CONTINUUM_FIDELITY
                 "cells_across_length": 20, "eta_max_factor": 1000.0},
    "physics": {},
}

#: Scene geometries: the column collapse (the default; scenes without ``geometry`` are collapses) and
#: the steady flow down a rough incline used to calibrate mu(I) and phi(I).
GEOMETRIES = ("collapse", "incline")

#: Defaults of an incline scene (``geometry: incline``).  A periodic cell (x down-slope, y across,
#: both periodic) of ``incline.length`` x ``incline.width`` on a rough base of frozen grains, filled
#: with enough grains for a flowing layer ``incline.depth`` thick; gravity is tilted by
#: ``incline.angle_deg``.  ``run.end_time`` is the longest the flow may take to become steady after
#: the tilt, ``run.sample_time`` the steady window that is dumped every ``run.output_interval``.
INCLINE_DEFAULTS: dict[str, Any] = {
    "name": None,
    "engine": "auto",
    "seed": 15485863,
    "geometry": "incline",
    "incline": {"angle_deg": None, "depth": None, "length": None, "width": None},
    "base": {"friction": 0.5, "rough": True},
    "grains": dict(DEFAULTS["grains"]),
    "fluid": "air",
    "run": {"end_time": 20.0, "sample_time": 2.0, "output_interval": 0.02, "steady_tolerance": 0.02},
    "fidelity": {"timestep_factor": 0.2, "stiffness_factor": 1.0},
    "physics": {},
}

#: Inclination window of steady dense flow [deg] for frictional spheres (grain friction ~ 0.5) on a
#: rough base: below ~20 deg a layer 10-40 d deep stops (theta_stop(h)), above ~30 deg it accelerates
#: without bound (Silbert et al. 2001, PRE 64 051302; GDR MiDi 2004, EPJE 14 341).
INCLINE_ANGLE_WINDOW = (20.0, 30.0)

#: Inclination window of an immersed incline (a liquid scene) [deg]: under a viscous liquid
#: steady flows exist between atan(mu_1) and atan(mu_2) of mu(J), about 18 to 35 deg for glass
#: beads (Cassar et al. 2005, Phys. Fluids 17 103301; Boyer et al. 2011: mu_1 0.32, mu_2 0.7),
#: and the low-J end of the calibration sits near atan(mu_1).
IMMERSED_INCLINE_ANGLE_WINDOW = (15.0, 35.0)

#: The coupled solver's fidelity keys of an immersed incline (a scene whose fluid is a liquid:
#: not none or air; merged under its ``fidelity`` so that dry incline scenes keep their YAML).
#: As in a collapse (DEFAULTS), except the bed stabilisation, off: the closures must be measured
#: without artificial terms (issue 12), so the coupling interval is held below the bed's own
#: stability limit instead.  ``drag_slip``: the drag on each grain's own slip (``grain``, the
#: usual unresolved coupling), on the slip against the kernel average of the grains' velocity
#: (``mean``), or on the grain's own slip less the kernel's bias of it (``debiased``); the first
#: adds a kernel viscosity n beta sigma^2 to a sheared bed, the second drops every drag on a grain's
#: motion about its neighbours (docs/immersed-closures.md, findings 8, 10 and 11).
IMMERSED_INCLINE_FIDELITY: dict[str, Any] = {
    "cell_size": 3.0, "smoothing_length": 2.5, "coupling_interval": None, "drag_law": "DiFeliceBeetstra",
    "bed_stabilisation": 0.0, "drag_slip": "grain",
}
#: the slip the coupled drag acts on (docs/immersed-closures.md, findings 7-11): the grain's own
#: velocity, the kernel average of the grains' velocity, or the grain's own less the kernel's bias
DRAG_SLIPS = ("grain", "mean", "debiased")      # = slumplab.backends.cfddem_case.DRAG_SLIPS

#: Defaults of the optional ``continuum:`` block of a collapse scene (the mu(I) continuum engine,
#: slumplab/engines/continuum.py).  The block is stored only when the scene gives it, so scenes without it
#: keep their YAML (and run-folder hash).  mu_s, mu_2, I0: all three, or none (then ``closure``, a
#: fit file of ``python -m analysis fit``, by default the one ``make calibrate`` writes,
#: ``slumplab.plan.DEFAULT_DRY_CLOSURE``; a warning names each grain property in which the scene
#: differs from the grains the file was measured on);
#: ``regularisation``: lagree (viscosity cap and floor) | barker-gray (partial, Barker & Gray
#: 2017) | none; ``back_wall``: slip | noslip; ``inertial_density`` (stored only when given, see
#: OPTIONAL): grain (I with the grain density, GDR MiDi 2004) | bulk (phi rho_s).  Its numerical
#: knobs are fidelity keys like every engine's: ``fidelity.cells_across_length`` and
#: ``fidelity.eta_max_factor``.
CONTINUUM_DEFAULTS: dict[str, Any] = {
    "closure": None, "mu_s": None, "mu_2": None, "I0": None, "regularisation": "lagree",
    "back_wall": "slip",
}
CONTINUUM_REGULARISATIONS = ("lagree", "barker-gray", "none")
#: The optional ``continuum.immersed`` block of a liquid collapse scene (the mixture-Darcy engine,
#: slumplab/engines/submerged_continuum.py; stored only when given).  ``closure``: an immersed
#: closure file (``mu_1, mu_2, J0, phi_m, K``; default ``slumplab.plan.DEFAULT_IMMERSED_CLOSURE``);
#: any of ``mu_1, mu_2, J0, phi_c, K`` overrides the file's value (phi_c: its phi_m);
#: ``compressibility``: the skeleton's m_v [1/Pa]; ``phi_contact``: the solid fraction below which
#: the grains do not touch; ``consolidation``: ``coupled`` (the skeleton is also loaded by the
#: change of the total load) or ``uncoupled`` (Terzaghi's constant total stress), see
#: :data:`IMMERSED_CONSOLIDATION`.
IMMERSED_CONTINUUM_KEYS: dict[str, tuple[float, float]] = {
    "mu_1": (0.0, 2.0), "mu_2": (0.0, 3.0), "J0": (0.0, 10.0), "phi_c": (0.3, 0.74),
    "K": (0.0, 100.0), "compressibility": (0.0, 1e-2), "phi_contact": (0.05, 0.55),
}
#: ``continuum.immersed.consolidation``: the values (docs/submerged-continuum.md, "Stability on
#: fine meshes")
IMMERSED_CONSOLIDATION = ("coupled", "uncoupled")
IMMERSED_CONTINUUM_DEFAULTS = {"compressibility": 1e-6, "phi_contact": 0.4, "consolidation": "coupled"}
CONTINUUM_INERTIAL_DENSITIES = ("grain", "bulk")



#: largest scene or batch file [bytes] and deepest nesting of mappings and lists
MAX_YAML_BYTES = 1 << 20
MAX_YAML_DEPTH = 20


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads ``5.0e6`` and ``1e-5`` as floats (YAML 1.1 wants ``5.0e+6``),
    and refuses what a scene never needs: aliases (``*name``: no alias bomb can expand), nesting
    deeper than :data:`MAX_YAML_DEPTH`, and a key given twice in one mapping (the last would
    silently win).  Each refusal is a :class:`SceneError` naming the dotted key."""

    def __init__(self, stream):
        super().__init__(stream)
        self._path: list[str] = []

    def _dotted(self) -> str:
        out = ""
        for part in self._path:
            out += part if part.startswith("[") else ("." if out else "") + part
        return out or "<scene>"

    def compose_node(self, parent, index):
        pushed = False
        if isinstance(index, yaml.ScalarNode):
            self._path.append(str(index.value)); pushed = True
        elif isinstance(index, int) and not isinstance(index, bool):
            self._path.append(f"[{index}]"); pushed = True
        try:
            if self.check_event(yaml.AliasEvent):
                ev = self.peek_event()
                raise SceneError(self._dotted(), f"*{ev.anchor}",
                                 f"YAML aliases are not allowed (line {ev.start_mark.line + 1}); "
                                 "write the value out")
            if len(self._path) > MAX_YAML_DEPTH:
                raise SceneError(self._dotted(), "...", f"nested deeper than {MAX_YAML_DEPTH} levels")
            return super().compose_node(parent, index)
        finally:
            if pushed:
                self._path.pop()

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode):
                k = key_node.value
                if k in seen:
                    raise SceneError(_node_path(self, node, k), k,
                                     f"given twice (lines {seen[k] + 1} and "
                                     f"{key_node.start_mark.line + 1}); give each key once")
                seen[k] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)
                  |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
#: a path a scene may name (a closure file): letters, digits and ``_ . - + /`` only, no space,
#: quote, ``$``, ``#``, ``;``, brace or newline, so it is safe in any input file or log line
_PATH_RE = re.compile(r"^[A-Za-z0-9_./+-]{1,255}$")


def _node_path(loader: _Loader, node, key: str) -> str:
    """Dotted path of ``key`` inside the mapping ``node`` (the composed tree is walked from the
    root to find where ``node`` sits)."""
    def walk(n, path):
        if n is node:
            return path
        if isinstance(n, yaml.MappingNode):
            for k, v in n.value:
                p = walk(v, path + [str(getattr(k, "value", "?"))])
                if p is not None:
                    return p
        elif isinstance(n, yaml.SequenceNode):
            for i, v in enumerate(n.value):
                p = walk(v, path[:-1] + [f"{path[-1] if path else ''}[{i}]"])
                if p is not None:
                    return p
        return None
    root = getattr(loader, "_root", None)
    parts = walk(root, []) if root is not None else None
    return ".".join([*(parts or []), key])


@dataclass(frozen=True)
class Scene:
    """A validated scene (all values SI).  Build it with :func:`load_scene` or :func:`scene_from_dict`.

    Attributes
    ----------
    data : dict
        The full scene with defaults filled in, as it would be written back to YAML.
    """

    data: dict = field(repr=False)

    # -- convenient derived quantities (one definition each) --------------------------------
    @property
    def name(self) -> str:
        return self.data["name"]

    @property
    def geometry(self) -> str:
        """``collapse`` (a scene without the key) or ``incline``."""
        return self.data.get("geometry", "collapse")

    @property
    def diameter(self) -> float:
        """Mean grain diameter d [m], after the ``fidelity.grains_across_length`` override."""
        n = self.data["fidelity"].get("grains_across_length")
        return self.data["column"]["length"] / n if n else self.data["grains"]["diameter"]

    @property
    def height_scale(self) -> float:
        """The height of the granular layer [m]: H0 of a column, the flowing depth of an incline."""
        if self.geometry == "incline":
            return self.data["incline"]["depth"]
        return self.data["column"]["height"]

    @property
    def young_modulus(self) -> float:
        """Young's modulus used by the contacts [Pa]: the grains' value times ``stiffness_factor``."""
        return self.data["grains"]["young_modulus"] * self.data["fidelity"]["stiffness_factor"]

    @property
    def aspect_ratio(self) -> float:
        """a = H0 / L0 [-] (NaN for an incline scene, which has no column)."""
        if self.geometry == "incline":
            return float("nan")
        return self.data["column"]["height"] / self.data["column"]["length"]

    @property
    def fluid(self) -> dict[str, float] | None:
        """Fluid properties ``{'name', 'density', 'viscosity'}`` or None for vacuum."""
        f = self.data["fluid"]
        if f == "none":
            return None
        if isinstance(f, str):
            return {"name": f, **FLUIDS[f]}
        return {"name": f.get("name", "custom"), "density": f["density"], "viscosity": f["viscosity"]}

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.data, sort_keys=False)


# ---------------------------------------------------------------------------------------------
#: keys stored only when a scene gives them (so that the scenes without them keep their YAML and
#: run-folder hash): ``fidelity.allow_large`` lifts the run-size limits of slumplab.plan;
#: ``continuum.inertial_density`` picks the density in I (see CONTINUUM_DEFAULTS)
OPTIONAL = {"fidelity.allow_large": False, "continuum.inertial_density": "grain",
            "continuum.immersed": None}

#: The continuum engine's solver controls (optional ``fidelity`` keys, stored only when given, so
#: that the grain engines' scenes keep their YAML): the viscosity floor in units of
#: phi rho_s d sqrt(g d) (Lagree et al. 2011), the Courant numbers (the granular cells; the
#: interface cells and the ambient cells, null = the same), the largest time step (null = half
#: the output interval), the PIMPLE outer and PISO pressure correctors, the momentum predictor
#: and the final p_rgh tolerance, the pressure coupling, the p_rgh solver and the ambient (void)
#: density (null: the scene fluid's).  The defaults are the rule's pick of the projection stage of
#: docs/accuracy-cost.md (``python -m studies.continuum_numerics projection``): the incremental
#: projection, 1 outer x 1 projection at Co 1 on PCG and the air's density, the cheapest row within
#: 2 % of the reference in runout and in the height at first rest whose half-Courant neighbour
#: passes and whose cap x0.1, cap x10 and floor x0.1 rows finish (0.43 of the old default's CPU; the
#: old default, PISO 3 x 6 at Co 0.5, is ``pressure_coupling: piso, outer_correctors: 3,
#: pressure_correctors: 6, courant_number: 0.5``).  The ambient Courant number and the step cap stay
#: null, against the rule of the ``ambient`` stage, as said there.
CONTINUUM_FIDELITY: dict[str, Any] = {
    "eta_min_factor": 1.0, "courant_number": 1.0, "interface_courant_number": None,
    "ambient_courant_number": None, "max_time_step": None,
    "outer_correctors": 1, "pressure_correctors": 1, "momentum_predictor": True,
    "pressure_tolerance": 1e-8, "pressure_coupling": "projection", "pressure_solver": "pcg",
    "ambient_density": None,
}
#: the continuum's numerics before the projection stage (PISO 3 x 6 at Co 0.5): the scenes and
#: studies whose committed numbers were measured on it pin these keys
PISO_FIDELITY: dict[str, Any] = {"courant_number": 0.5, "outer_correctors": 3, "pressure_correctors": 6,
                                 "pressure_coupling": "piso"}
OPTIONAL.update({f"fidelity.{k}": v for k, v in CONTINUUM_FIDELITY.items()})
#: the submerged continuum's defaults where they differ from the dry continuum's: 3 x 6 pressure
#: correctors are not converged in a liquid pile's frictional cells (runout +0.8 cm and the front
#: at 6 s +2.6 cm at 30 cells across against 3 x 12; docs/submerged-continuum.md, "The pressure
#: correctors")
#: The submerged solver's own controls are pinned here (its Courant number, outer correctors,
#: PISO coupling and PCG), so that a change of the dry defaults does not reach it untested.
IMMERSED_CONTINUUM_FIDELITY: dict[str, Any] = {"courant_number": 0.5, "outer_correctors": 3,
                                               "pressure_correctors": 12, "pressure_coupling": "piso",
                                               "pressure_solver": "pcg"}
#: the submerged continuum's controls when a liquid scene names ``pressure_coupling: projection``
#: (the incremental projection, one per outer corrector, from the hydrostatic p_rgh; its Courant
#: number stays the pinned 0.5, so that against PISO 3 x 12 the numerics differ only in the
#: coupling and its start; docs/submerged-continuum.md, "The projection on the mixture")
IMMERSED_PROJECTION_FIDELITY: dict[str, Any] = {"outer_correctors": 1, "pressure_correctors": 1,
                                                "pressure_coupling": "projection"}
#: ``fidelity.pressure_coupling``: the continuum's pressure-corrector forms
PRESSURE_COUPLINGS = ("piso", "simplec", "projection")
#: the forms the submerged continuum (slumpMixtureFoam) has
IMMERSED_PRESSURE_COUPLINGS = ("piso", "projection")
#: ``fidelity.pressure_solver``: the continuum's p_rgh solvers
PRESSURE_SOLVERS = ("pcg", "gamg")
#: ``fidelity.ambient_density``: at most this share of the bulk density phi rho_s, so that the
#: void phase of a dry continuum carries under 1 % of the grains' inertia
AMBIENT_DENSITY_MAX_SHARE = 0.01
#: the coupled drag's slip in a collapse (optional, stored only when given: the submerged scenes
#: keep their YAML and runs); immersed inclines carry it in IMMERSED_INCLINE_FIDELITY
OPTIONAL["fidelity.drag_slip"] = "grain"
#: passes of the bias removal on the debiased slip (each takes out the kernel mean of the
#: deviation the previous left; docs/immersed-closures.md, finding 11)
OPTIONAL["fidelity.debias_passes"] = 1
#: the liquid's viscosity in a bed: its own (none) or Boyer et al. 2011's hydrodynamic viscosity of
#: the suspension, eta (1 + 2.5 phi_m phi / (phi_m - phi)) (docs/immersed-closures.md, finding 12)
OPTIONAL["fidelity.suspension_viscosity"] = "none"
#: where the bed stabilisation's reaction goes: nowhere (none, the default: a force on the grains
#: alone) or to the fluid (momentum conserving: the grains' impulse over each interval is given
#: back to the fluid).  Not the default: with it the small loose collapse lost its grains at
#: 0.26 s, and it biases a sheared bed's contact load by +28 % (docs/validation-cfddem.md)
OPTIONAL["fidelity.bed_stabilisation_reaction"] = "none"
SUSPENSION_VISCOSITIES = ("none", "boyer")     # = slumplab.backends.cfddem_case.SUSPENSION_VISCOSITIES
STABILISATION_REACTIONS = ("fluid", "none")    # = slumplab.backends.cfddem_case.STABILISATION_REACTIONS
#: the submerged continuum's compression of the pile's surface in the advection of phi
#: (interFoam's cAlpha on phi/phi_max, only where a face has a side below phi_contact; 0 off):
#: without it the smeared surface slides off as a suspension (docs/submerged-continuum.md)
OPTIONAL["fidelity.surface_compression"] = 1.0
#: steps in which a loose (frictional) deposit's friction is released to the scene's before the
#: gate opens, each relaxed to rest under damping (0: at once, the protocol before issue 15;
#: docs/dry-packing.md)
OPTIONAL["fidelity.release_stages"] = 6
#: the terminal speed [m/s] of the mean grain in the rain that builds a column (one linear drag
#: gamma = m_mean g / v on every grain while it is deposited, so heavier grains fall a little
#: faster and lighter ones slower; any rain preparation, loose or dense; absent: free fall, the
#: protocol before this key).  Capping the landing speed is air pluviation's controlled drop
#: height; it loosens a short column, not a tall one (docs/dry-packing.md, predictions 8-9)
OPTIONAL["fidelity.rain_speed"] = None
#: the Stokes settling speed [m/s] of the mean grain in the ``sediment`` protocol (absent: the
#: scene's own liquid's, (rho_s - rho_f) g d^2 / (18 eta)).  A ladder that changes the grain size
#: in the experiment's liquid settles its loose piles at the speed that keeps the experiment's
#: gentle landing, V^2 / (2 g' d) (docs/submerged.md, the real-liquid ladder)
OPTIONAL["fidelity.settling_speed"] = None
#: the first preparation friction the packing search tries for a packing.volume_fraction (absent:
#: the bracket's end, 1 below phi 0.62, else 0): the q found for a similar column saves tries;
#: packing_tolerance still decides (slumplab.engines.column._search_packing)
OPTIONAL["fidelity.preparation_friction_start"] = None
#: an immersed incline's deposition friction q (grains and base; rolling friction 0.3 q), released
#: to the scene's before the tilt: 1 is the loosest bed (the column's q = 1), smaller q denser
#: (Rondon's grains and liquid in the calibration cell: phi0 0.540, 0.558, 0.573 and 0.605 at q = 1,
#: 0.5, 0.3 and 0.1; docs/immersed-closures.md, "A dense start is a hard case")
OPTIONAL["incline.preparation_friction"] = 1.0
#: the densest deposit the calibration ran stably at the default DEM step (q = 0.3, phi0 0.573);
#: denser starts need the smaller step (q = 0.1 blew up at timestep_factor 0.2, ran at 0.1)
DENSE_START_FRICTION, DENSE_START_TIMESTEP_FACTOR = 0.3, 0.1


def _merge(defaults: Mapping, user: Mapping, prefix: str) -> dict:
    """Merge ``user`` over ``defaults`` one level deep; unknown keys are errors."""
    out = copy.deepcopy(dict(defaults))
    optional = {k[len(prefix):] for k in OPTIONAL if k.startswith(prefix) and "." not in k[len(prefix):]}
    for k, v in user.items():
        key = f"{prefix}{k}"
        if k in optional:
            out[k] = v
            continue
        if k not in defaults:
            raise SceneError(key, v, "unknown key; valid keys here: "
                             + ", ".join(sorted(map(str, [*defaults, *optional]))))
        if isinstance(defaults[k], dict) and k not in ("packing", "physics"):
            if not isinstance(v, Mapping):
                raise SceneError(key, v, "must be a mapping")
            out[k] = _merge(defaults[k], v, key + ".")
        else:
            out[k] = v
    return out


def _num(d: Mapping, path: str, lo: float, hi: float, lo_open: bool = True, hi_open: bool = False,
         integer: bool = False) -> float:
    """Check the number at dotted ``path`` lies in the interval; return it."""
    node: Any = d
    for part in path.split("."):
        node = node[part]
    v = node
    lb, rb = ("(" if lo_open else "["), (")" if hi_open else "]")
    rng = f"a number in {lb}{lo:g}, {hi:g}{rb}" + (" (an integer)" if integer else "")
    if v is None:
        raise SceneError(path, v, f"required: {rng}")
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
        raise SceneError(path, v, rng)
    if not math.isfinite(v):
        raise SceneError(path, v, rng)
    if (v < lo or (lo_open and v == lo)) or (v > hi or (hi_open and v == hi)):
        raise SceneError(path, v, rng)
    return float(v)


def _choice(value: Any, key: str, options: tuple) -> Any:
    if value not in options:
        raise SceneError(key, value, "one of " + ", ".join(map(str, options)))
    return value


def scene_from_dict(raw: Mapping) -> Scene:
    """Validate a scene given as a mapping; see :func:`load_scene`."""
    if not isinstance(raw, Mapping):
        raise SceneError("<scene>", type(raw).__name__, "the scene must be a YAML mapping of keys")
    geometry = raw.get("geometry", "collapse")
    _choice(geometry, "geometry", GEOMETRIES)
    if geometry == "incline":
        return _incline_scene(raw)
    # a collapse scene is stored without the geometry key, exactly as before it existed
    raw = {k: v for k, v in raw.items() if k != "geometry"}
    continuum = raw.pop("continuum", None)
    d = _merge(DEFAULTS, raw, "")

    _check_identity(d)

    # geometry
    L0 = _num(d, "column.length", 0.0, 10.0)
    H0 = _num(d, "column.height", 0.0, 10.0)
    Lx = _num(d, "domain.length", 0.0, 100.0)
    Lz = _num(d, "domain.height", 0.0, 100.0)
    W = _num(d, "domain.thickness", 0.0, 10.0)
    if Lx <= L0:
        raise SceneError("domain.length", Lx, f"must exceed column.length = {L0:g} m")
    if Lz < H0:
        raise SceneError("domain.height", Lz, f"must be at least column.height = {H0:g} m")
    _choice(d["domain"]["sidewalls"], "domain.sidewalls", ("periodic", "frictional"))
    _num(d, "base.friction", 0.0, 2.0, lo_open=False)
    if d["domain"]["sidewall_friction"] is None:
        d["domain"]["sidewall_friction"] = d["base"]["friction"]
    _num(d, "domain.sidewall_friction", 0.0, 2.0, lo_open=False)
    _num(d, "base.friction", 0.0, 2.0, lo_open=False)
    if not isinstance(d["base"]["rough"], bool):
        raise SceneError("base.rough", d["base"]["rough"], "true or false")

    # grains
    own_diameter = d["fidelity"]["grains_across_length"] is None
    _check_grains(d, need_diameter=own_diameter)
    dg = float(d["grains"]["diameter"]) if own_diameter else None

    # packing: exactly one of volume_fraction / state
    p = d["packing"]
    target = [k for k in p if k in ("volume_fraction", "state")] if isinstance(p, Mapping) else []
    if (not isinstance(p, Mapping) or len(target) != 1
            or any(k not in ("volume_fraction", "state", "protocol") for k in p)):
        raise SceneError("packing", p, "a mapping with exactly one of volume_fraction: <0.50-0.64> "
                                       "or state: loose|dense, and optionally protocol: "
                                       + "|".join(PACKING_PROTOCOLS))
    if "volume_fraction" in p:
        _num(d, "packing.volume_fraction", 0.50, 0.64, lo_open=False)
    else:
        _choice(p["state"], "packing.state", ("loose", "dense"))
    if "protocol" in p:
        _choice(p["protocol"], "packing.protocol", PACKING_PROTOCOLS)
    if d["grains"]["friction"] == 0:
        # frictionless spheres jam at random close packing whatever the preparation (O'Hern et al.
        # 2003, PRE 68 011306): the preparation's final relaxation with the scene's friction 0
        # packs a "loose" column to 0.637-0.645
        if p.get("state") == "loose":
            raise SceneError("packing.state", "loose", "a loose packing needs friction: frictionless "
                             "grains (grains.friction: 0) relax to random close packing, phi ~ 0.64; "
                             "use state: dense, or grains.friction > 0")
        if "volume_fraction" in p and p["volume_fraction"] < PHI_FRICTIONLESS:
            raise SceneError("packing.volume_fraction", p["volume_fraction"],
                             f"at least {PHI_FRICTIONLESS:g} with grains.friction: 0 (frictionless grains "
                             "relax to random close packing, phi ~ 0.64)")

    _check_fluid(d)
    if p.get("protocol") == "sediment":
        f = d["fluid"]
        liquid = f == "water" or (isinstance(f, Mapping) and float(f["density"]) >= 100.0)
        if not liquid:
            raise SceneError("packing.protocol", "sediment", "sediment needs a liquid (fluid: water "
                             "or a mapping with density >= 100 kg/m^3); use rain in a gas")

    # run
    te = _num(d, "run.end_time", 0.0, 1e4)
    _num(d, "run.output_interval", 0.0, te)
    if not isinstance(d["run"]["stop_at_rest"], bool):
        raise SceneError("run.stop_at_rest", d["run"]["stop_at_rest"], "true or false")

    # fidelity
    _num(d, "fidelity.timestep_factor", 0.0, 0.3)
    _num(d, "fidelity.stiffness_factor", *STIFFNESS_FACTOR, lo_open=False)
    _num(d, "fidelity.packing_tolerance", 0.001, 0.05, lo_open=False)
    if "release_stages" in d["fidelity"]:
        _num(d, "fidelity.release_stages", 0, 20, lo_open=False, integer=True)
    if d["fidelity"].get("rain_speed") is not None:
        _num(d, "fidelity.rain_speed", 0.01, 100.0)
        if p.get("protocol") == "sediment":
            raise SceneError("fidelity.rain_speed", d["fidelity"]["rain_speed"],
                             "only for the rain protocol (a sediment's is fidelity.settling_speed)")
    if d["fidelity"].get("preparation_friction_start") is not None:
        _num(d, "fidelity.preparation_friction_start", 0.0, 1.0, lo_open=False)
        if "volume_fraction" not in p:
            raise SceneError("fidelity.preparation_friction_start", d["fidelity"]["preparation_friction_start"],
                             "only with packing.volume_fraction (a state: loose|dense is not searched)")
    if d["fidelity"].get("settling_speed") is not None:
        _num(d, "fidelity.settling_speed", 1e-4, 1.0)
        if p.get("protocol") != "sediment":
            raise SceneError("fidelity.settling_speed", d["fidelity"]["settling_speed"],
                             "only for packing.protocol: sediment (the rain's is fidelity.rain_speed)")
    if d["fidelity"]["grains_across_length"] is not None:
        n = _num(d, "fidelity.grains_across_length", 5, 1000, lo_open=False, integer=True)
        dg = L0 / n
    _check_engine_fidelity(d)
    _check_allow_large(d)
    assert dg is not None
    if d["engine"] != "continuum":         # the grain engines' contacts and time step
        _check_stiffness(d, H0, float(p.get("volume_fraction", 0.60)), "column.height")
        _check_output_interval(d, dg)

    # scale checks that need d
    assert dg is not None
    if L0 < 5 * dg:
        raise SceneError("column.length", L0, f"must hold at least 5 grain diameters (d = {dg:g} m)")
    if H0 < 5 * dg:
        raise SceneError("column.height", H0, f"must hold at least 5 grain diameters (d = {dg:g} m)")
    if W < 3 * dg:
        raise SceneError("domain.thickness", W,
                         f"must be at least 3 grain diameters (d = {dg:g} m) for a quasi-2D slab")
    if W > 0.5 * L0 + 1e-15 and W > 10 * dg:
        raise SceneError("domain.thickness", W,
                         f"a quasi-2D slab must be at most max(L0/2, 10 d) = {max(0.5 * L0, 10 * dg):g} m")

    # physics overrides
    ph = d["physics"]
    _check_physics_overrides(d)
    if ph.get("rough_base") is not None and ph["rough_base"] != d["base"]["rough"]:
        raise SceneError("physics.rough_base", ph["rough_base"], "set base.rough instead")
    if ph.get("sidewall_friction") and d["domain"]["sidewalls"] == "periodic":
        raise SceneError("physics.sidewall_friction", True, "needs domain.sidewalls: frictional")
    if continuum is not None:
        d["continuum"] = _check_continuum(continuum)
    return Scene(d)


#: range of fidelity.stiffness_factor (the accuracy study covers 0.1-4; below 0.01 the
#: contact-stiffness check below refuses every column of the default grains anyway)
STIFFNESS_FACTOR = (0.01, 100.0)
#: least contact stiffness E* / (phi rho_s g H) of a granular layer of height H: softer piles
#: never reach the rest threshold of the preparation (measured: tiny column fails at 40, runs at
#: 60; a column 6 L0 tall fails at 50, runs at 100; docs/reliability.md), so 100 leaves a factor 2
KAPPA_MIN = 100.0
#: least volume fraction frictionless grains can be prepared at
PHI_FRICTIONLESS = 0.63


def contact_stiffness(d: Mapping, height: float, phi: float) -> float:
    """kappa = E* / (phi rho_s g H): the contact modulus E* = E / (2 (1 - nu^2)) (E the grains'
    Young's modulus times ``fidelity.stiffness_factor``) over the pressure at the base of a layer
    ``height`` deep.  Grain overlaps under that load are about kappa^(-2/3) of a diameter."""
    g = d["grains"]
    E = float(g["young_modulus"]) * float(d["fidelity"]["stiffness_factor"])
    e_star = E / (2 * (1 - float(g["poisson_ratio"]) ** 2))
    return e_star / (phi * float(g["density"]) * 9.81 * height)


def _check_stiffness(d: Mapping, height: float, phi: float, what: str) -> None:
    kappa = contact_stiffness(d, height, phi)
    if kappa < KAPPA_MIN:
        key = "fidelity.stiffness_factor" if d["fidelity"]["stiffness_factor"] < 1 else "grains.young_modulus"
        raise SceneError(key, d["fidelity"]["stiffness_factor"] if key.startswith("fidelity")
                         else d["grains"]["young_modulus"],
                         f"grains.young_modulus x fidelity.stiffness_factor is too soft for {what} = "
                         f"{height:g} m: E*/(phi rho_s g H) = {kappa:.3g} < {KAPPA_MIN:g} (overlaps "
                         f"above ~5 % of d; the preparation never comes to rest); stiffen the grains")


def _check_output_interval(d: Mapping, dg: float) -> None:
    """run.output_interval at least the longest DEM time step the engines may take
    (``fidelity.timestep_factor`` x the Rayleigh time of the smallest grain): an interval below
    the step would silently become one dump per step."""
    g = d["grains"]
    E = float(g["young_modulus"]) * float(d["fidelity"]["stiffness_factor"])
    r_min = dg * (1 - float(g["size_spread"])) / 2
    dt_max = float(d["fidelity"]["timestep_factor"]) * rayleigh_time(r_min, float(g["density"]), E,
                                                                     float(g["poisson_ratio"]))
    oi = d["run"]["output_interval"]
    if oi < dt_max:
        raise SceneError("run.output_interval", oi, f"at least the DEM time step, up to {dt_max:.3g} s "
                         "here (fidelity.timestep_factor x the Rayleigh time of the smallest grain)")


def _check_allow_large(d: Mapping) -> None:
    if "allow_large" in d["fidelity"] and not isinstance(d["fidelity"]["allow_large"], bool):
        raise SceneError("fidelity.allow_large", d["fidelity"]["allow_large"],
                         "true (run above the machine's size limits) or false")


def _check_continuum(c: Any) -> dict:
    """The optional ``continuum:`` block (see :data:`CONTINUUM_DEFAULTS`)."""
    if not isinstance(c, Mapping):
        raise SceneError("continuum", c, "a mapping (see CONTINUUM_DEFAULTS in slumplab/scene.py)")
    for moved in ("cells_across_length", "eta_max_factor"):
        if moved in c:
            raise SceneError("continuum." + moved, c[moved], f"a fidelity key now: set fidelity.{moved}")
    out = _merge(CONTINUUM_DEFAULTS, c, "continuum.")
    w = {"continuum": out}
    _choice(out["regularisation"], "continuum.regularisation", CONTINUUM_REGULARISATIONS)
    _choice(out["back_wall"], "continuum.back_wall", ("slip", "noslip"))
    if "inertial_density" in out:
        _choice(out["inertial_density"], "continuum.inertial_density", CONTINUUM_INERTIAL_DENSITIES)
    if "immersed" in out:
        _check_immersed_continuum(out["immersed"])
    given = [k for k in ("mu_s", "mu_2", "I0") if out[k] is not None]
    if given and len(given) < 3:
        missing = sorted({"mu_s", "mu_2", "I0"} - set(given))[0]
        raise SceneError("continuum." + missing, None, "give all of mu_s, mu_2, I0 or none of them")
    if given:
        if out["closure"] is not None:
            raise SceneError("continuum.closure", out["closure"], "null when mu_s, mu_2, I0 are given")
        _num(w, "continuum.mu_s", 0.0, 2.0)
        _num(w, "continuum.mu_2", out["mu_s"], 3.0)
        _num(w, "continuum.I0", 0.0, 10.0)
    elif out["closure"] is not None:
        if not isinstance(out["closure"], str) or not _PATH_RE.fullmatch(out["closure"]):
            raise SceneError("continuum.closure", out["closure"],
                             "a file path of letters, digits and _ . - + / (no space, quote, $, #, "
                             ";, brace or newline)")
        if not Path(out["closure"]).is_file():
            raise SceneError("continuum.closure", out["closure"],
                             "an existing closure file (YAML of `python -m analysis fit`)")
    return out


def _check_immersed_continuum(m: Any) -> None:
    """The ``continuum.immersed`` block (see :data:`IMMERSED_CONTINUUM_KEYS`)."""
    if not isinstance(m, Mapping):
        raise SceneError("continuum.immersed", m, "a mapping of closure, "
                         + ", ".join(IMMERSED_CONTINUUM_KEYS))
    for k, v in m.items():
        key = f"continuum.immersed.{k}"
        if k == "closure":
            if not isinstance(v, str) or not _PATH_RE.fullmatch(v) or not Path(v).is_file():
                raise SceneError(key, v, "an existing immersed closure file (YAML with an immersed "
                                 "block: mu_1, mu_2, J0, phi_m, K), a path of letters, digits and _ . - + /")
        elif k == "consolidation":
            if v not in IMMERSED_CONSOLIDATION:
                raise SceneError(key, v, "one of " + ", ".join(IMMERSED_CONSOLIDATION))
        elif k in IMMERSED_CONTINUUM_KEYS:
            lo, hi = IMMERSED_CONTINUUM_KEYS[k]
            _num({"continuum": {"immersed": m}}, key, lo, hi,
                 lo_open=(k not in ("K", "compressibility")))
        else:
            raise SceneError(key, v, "unknown key; valid keys here: closure, consolidation, "
                             + ", ".join(IMMERSED_CONTINUUM_KEYS))
    if "mu_1" in m and "mu_2" in m and not m["mu_2"] > m["mu_1"]:
        raise SceneError("continuum.immersed.mu_2", m["mu_2"], f"a number above mu_1 = {m['mu_1']}")


#: Packing protocols (slumplab.dem.prepare_column): ``rain``, grains dropped through air behind the
#: gate; ``sediment``, grains settling through the scene's liquid under its Stokes drag and buoyant
#: weight (gentle deposition, the loose piles of Rondon et al. 2011; needs a liquid).
PACKING_PROTOCOLS = ("rain", "sediment")

#: Drag laws of the CFD-DEM solver (cfddem_cases/solver/dragModels).
DRAG_LAWS = ("DiFelice", "Beetstra", "Gidaspow", "DiFeliceBeetstra")


def _check_cfddem_fidelity(d: dict) -> None:
    """The CFD-DEM fidelity keys: cells of 2-20 d (the void fraction needs cells of about 3 d or
    more; 2 d is the stress-tested minimum), smoothing 1-10 d, coupling interval >= 1 DEM step
    (its upper limit depends on the grains and fluid: slumplab.cfddem.max_coupling_interval),
    the drag law and the bed stabilisation c."""
    _num(d, "fidelity.cell_size", 2.0, 20.0, lo_open=False)
    _num(d, "fidelity.smoothing_length", 1.0, 10.0, lo_open=False)
    if d["fidelity"]["coupling_interval"] is not None:
        _num(d, "fidelity.coupling_interval", 1, 100000, lo_open=False, integer=True)
    _choice(d["fidelity"]["drag_law"], "fidelity.drag_law", DRAG_LAWS)
    _choice(d["fidelity"].get("drag_slip", "grain"), "fidelity.drag_slip", DRAG_SLIPS)
    if "debias_passes" in d["fidelity"]:
        _num(d, "fidelity.debias_passes", 1, 10, lo_open=False, integer=True)
    _choice(d["fidelity"].get("suspension_viscosity", "none"), "fidelity.suspension_viscosity",
            SUSPENSION_VISCOSITIES)
    # c < 1 under-stabilises the 1D bed mode (stable only for c > (G - beta) / (2 beta)); c > 4
    # only adds lag
    _num(d, "fidelity.bed_stabilisation", 0.0, 4.0, lo_open=False)
    _choice(d["fidelity"].get("bed_stabilisation_reaction", OPTIONAL["fidelity.bed_stabilisation_reaction"]),
            "fidelity.bed_stabilisation_reaction",
            STABILISATION_REACTIONS)


def _check_engine_fidelity(d: dict) -> None:
    """The engines' fidelity keys: CFD-DEM (:func:`_check_cfddem_fidelity`) and the continuum's."""
    _check_cfddem_fidelity(d)
    _num(d, "fidelity.cells_across_length", 4, 400, lo_open=False, integer=True)
    _num(d, "fidelity.eta_max_factor", 10.0, 1e7, lo_open=False)
    f = {"fidelity": continuum_fidelity(d["fidelity"], liquid=is_liquid(d["fluid"]))}
    if is_liquid(d["fluid"]):
        # the submerged solver's own limits, before the couplings' general checks
        refused = immersed_control_refused(f["fidelity"])
        if refused:
            raise SceneError(*refused)
    _num(f, "fidelity.eta_min_factor", 0.0, 100.0, lo_open=False)
    # the alpha advection (MULES) is explicit: Courant numbers above 1 are unstable
    co = _num(f, "fidelity.courant_number", 0.01, 1.0, lo_open=False)
    if f["fidelity"]["interface_courant_number"] is not None:
        _num(f, "fidelity.interface_courant_number", 0.01, co, lo_open=False)
    # MULES applies the upwind flux in full wherever alpha > 0, the ambient's few-percent cells
    # too: above 1 they would go negative
    if f["fidelity"]["ambient_courant_number"] is not None:
        _num(f, "fidelity.ambient_courant_number", 0.01, 1.0, lo_open=False)
    if f["fidelity"]["max_time_step"] is not None:
        _num(f, "fidelity.max_time_step", 1e-7, 1.0)
    _num(f, "fidelity.outer_correctors", 1, 20, lo_open=False, integer=True)
    _num(f, "fidelity.pressure_correctors", 1, 20, lo_open=False, integer=True)
    if not isinstance(f["fidelity"]["momentum_predictor"], bool):
        raise SceneError("fidelity.momentum_predictor", f["fidelity"]["momentum_predictor"], "true or false")
    _num(f, "fidelity.pressure_tolerance", 1e-14, 1e-3, lo_open=False)
    coupling = _choice(f["fidelity"]["pressure_coupling"], "fidelity.pressure_coupling", PRESSURE_COUPLINGS)
    if coupling == "projection":
        if not f["fidelity"]["momentum_predictor"]:
            raise SceneError("fidelity.momentum_predictor", False,
                             "true with fidelity.pressure_coupling: projection (it corrects the predictor)")
        if f["fidelity"]["pressure_correctors"] != 1:
            raise SceneError("fidelity.pressure_correctors", f["fidelity"]["pressure_correctors"],
                             "1 with fidelity.pressure_coupling: projection (one projection per outer corrector)")
    _choice(f["fidelity"]["pressure_solver"], "fidelity.pressure_solver", PRESSURE_SOLVERS)
    if f["fidelity"]["ambient_density"] is not None:
        _check_ambient_density(d, f["fidelity"]["ambient_density"])
    if "surface_compression" in d["fidelity"]:
        _num(d, "fidelity.surface_compression", 0.0, 4.0, lo_open=False)


def continuum_fidelity(given: Mapping, liquid: bool = False) -> dict:
    """The continuum controls a run takes: CONTINUUM_FIDELITY (a liquid scene: with
    IMMERSED_CONTINUUM_FIDELITY), then, when a scene names a coupling other than its engine's
    default, that coupling's tested controls for the keys it does not give (dry, PISO or SIMPLEC:
    PISO_FIDELITY, 3 x 6 at Co 0.5; liquid, the projection: IMMERSED_PROJECTION_FIDELITY, 1 x 1),
    then the scene's own keys."""
    base = {**CONTINUUM_FIDELITY, **(IMMERSED_CONTINUUM_FIDELITY if liquid else {})}
    if not liquid and given.get("pressure_coupling") in ("piso", "simplec"):
        base = {**base, **PISO_FIDELITY}
    if liquid and given.get("pressure_coupling") == "projection":
        base = {**base, **IMMERSED_PROJECTION_FIDELITY}
    return {**base, **given}


def immersed_control_refused(fid: Mapping) -> tuple[str, Any, str] | None:
    """The first control of a liquid scene's resolved fidelity (:func:`continuum_fidelity`) that
    the submerged continuum, slumpMixtureFoam, does not have, as (key, value, what is valid); None
    when it has them all.  Shared by the scene check and the engine's setup."""
    if fid["pressure_coupling"] not in IMMERSED_PRESSURE_COUPLINGS:
        return ("fidelity.pressure_coupling", fid["pressure_coupling"],
                f"{' or '.join(IMMERSED_PRESSURE_COUPLINGS)} for a liquid scene (the submerged continuum, "
                "slumpMixtureFoam, has those)")
    if fid["pressure_solver"] != IMMERSED_CONTINUUM_FIDELITY["pressure_solver"]:
        return ("fidelity.pressure_solver", fid["pressure_solver"],
                f"{IMMERSED_CONTINUUM_FIDELITY['pressure_solver']} for a liquid scene (the submerged "
                "continuum, slumpMixtureFoam, has only that)")
    if fid["pressure_coupling"] == "projection" and int(fid["pressure_correctors"]) != 1:
        return ("fidelity.pressure_correctors", fid["pressure_correctors"],
                "1 with fidelity.pressure_coupling: projection (one projection per outer corrector)")
    return None


def _check_ambient_density(d: dict, value: Any) -> None:
    """``fidelity.ambient_density``: the void phase of a dry continuum, from the fluid's own density
    (air: 1.204 kg/m3; none: 0) up to AMBIENT_DENSITY_MAX_SHARE of phi rho_s."""
    if is_liquid(d["fluid"]):
        raise SceneError("fidelity.ambient_density", value,
                         "null for a liquid scene (the liquid's inertia and buoyancy are physics, not a void)")
    fluid = d["fluid"]
    rho_f = 0.0 if fluid == "none" else (FLUIDS[fluid]["density"] if isinstance(fluid, str)
                                         else float(fluid["density"]))
    phi = d["packing"].get("volume_fraction") or 0.60
    hi = AMBIENT_DENSITY_MAX_SHARE * float(phi) * float(d["grains"]["density"])
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (0 < value and rho_f <= value <= hi):
        raise SceneError("fidelity.ambient_density", value,
                         f"a density in [{max(rho_f, 0):.4g}, {hi:.4g}] kg/m^3, above 0 (the fluid's own up to "
                         f"{AMBIENT_DENSITY_MAX_SHARE:g} of phi rho_s), or null for the fluid's")


def _check_identity(d: dict) -> None:
    """Name, engine and seed."""
    if not isinstance(d["name"], str) or not _NAME_RE.fullmatch(d["name"]):
        raise SceneError("name", d["name"], "1-64 characters of letters, digits, '_', '.', '-'")
    _choice(d["engine"], "engine", ("auto", "dem", "cfddem", "continuum"))
    _num(d, "seed", 10000, 2**31 - 1, lo_open=True, integer=True)


def _check_grains(d: dict, need_diameter: bool = True) -> None:
    """Grain properties (the diameter only when no fidelity override sets it)."""
    g = "grains."
    if need_diameter:
        _num(d, g + "diameter", 1e-6, 0.1)
    _num(d, g + "size_spread", 0.0, 0.5, lo_open=False, hi_open=True)
    _num(d, g + "density", 100.0, 25000.0, lo_open=False)
    _num(d, g + "young_modulus", 1e4, 1e12, lo_open=False)
    _num(d, g + "poisson_ratio", 0.0, 0.5, hi_open=True)
    _num(d, g + "restitution", 0.05, 1.0)
    _num(d, g + "friction", 0.0, 2.0, lo_open=False)
    _num(d, g + "rolling_friction", 0.0, 1.0, lo_open=False)


def _check_fluid(d: dict) -> None:
    """none | air | water | {density, viscosity} lighter than the grains."""
    f = d["fluid"]
    if isinstance(f, str):
        _choice(f, "fluid", ("none", *FLUIDS))
    elif isinstance(f, Mapping):
        extra = set(f) - {"density", "viscosity", "name"}
        if extra:
            raise SceneError("fluid." + sorted(extra)[0], f[sorted(extra)[0]],
                             "unknown key; valid keys: density, viscosity, name")
        if "name" in f and (not isinstance(f["name"], str) or not _NAME_RE.fullmatch(f["name"])):
            raise SceneError("fluid.name", f["name"], "1-64 characters of letters, digits, '_', '.', '-'")
        for k in ("density", "viscosity"):
            if k not in f:
                raise SceneError("fluid." + k, None, "required in a fluid mapping "
                                 "({density: <kg/m^3>, viscosity: <Pa s>})")
        _num(d, "fluid.density", 0.0, 20000.0)
        _num(d, "fluid.viscosity", 0.0, 1e3)
        if f["density"] >= d["grains"]["density"]:
            raise SceneError("fluid.density", f["density"],
                             f"must be below grains.density = {d['grains']['density']:g} kg/m^3 "
                             "(the pile would float)")
    else:
        raise SceneError("fluid", f, "none, air, water or {density: <kg/m^3>, viscosity: <Pa s>}")


def _check_physics_overrides(d: dict) -> None:
    """``physics:`` maps known effects to booleans; rolling resistance needs a coefficient and
    fluid effects a fluid."""
    ph = d["physics"]
    if not isinstance(ph, Mapping):
        raise SceneError("physics", ph, "a mapping of effect: true|false")
    for k, v in ph.items():
        if k not in EFFECTS:
            raise SceneError("physics." + str(k), v, "unknown effect; valid: " + ", ".join(EFFECTS))
        if not isinstance(v, bool):
            raise SceneError("physics." + k, v, "true (force in) or false (force out)")
    if ph.get("rolling_resistance") and d["grains"]["rolling_friction"] == 0.0:
        raise SceneError("physics.rolling_resistance", True,
                         "needs grains.rolling_friction in (0, 1]; it is 0")
    if d["fluid"] == "none":
        for k in ("fluid_drag", "buoyancy", "pressure_gradient", "pore_pressure", "added_mass", "lift"):
            if ph.get(k):
                raise SceneError("physics." + k, True, "needs a fluid (fluid is none)")


def _common_checks(d: dict) -> None:
    """Name, engine, seed, grains and fluid: the same rules for every geometry."""
    _check_identity(d)
    _check_grains(d)
    _check_fluid(d)


def is_liquid(fluid: Any) -> bool:
    """True for a scene ``fluid`` that is a liquid for the scene format: anything but none, air
    and a mapping lighter than 10 kg/m^3 (the planner still decides which of its effects count)."""
    if isinstance(fluid, str):
        return fluid not in ("none", "air")
    if isinstance(fluid, Mapping):
        rho = fluid.get("density")
        return not (isinstance(rho, (int, float)) and rho < 10.0)
    return False


def _incline_scene(raw: Mapping) -> Scene:
    """Validate a ``geometry: incline`` scene (see :data:`INCLINE_DEFAULTS`); in a liquid
    (:func:`is_liquid`) with the coupled solver's keys :data:`IMMERSED_INCLINE_FIDELITY` and the
    angle window :data:`IMMERSED_INCLINE_ANGLE_WINDOW`."""
    immersed = is_liquid(raw.get("fluid", INCLINE_DEFAULTS["fluid"])) if isinstance(raw, Mapping) else False
    defaults = INCLINE_DEFAULTS
    if immersed:
        defaults = copy.deepcopy(INCLINE_DEFAULTS)
        defaults["fidelity"].update(IMMERSED_INCLINE_FIDELITY)
    d = _merge(defaults, raw, "")
    _common_checks(d)
    dg = d["grains"]["diameter"]
    lo, hi = IMMERSED_INCLINE_ANGLE_WINDOW if immersed else INCLINE_ANGLE_WINDOW
    _num(d, "incline.angle_deg", lo, hi, lo_open=False)
    depth = _num(d, "incline.depth", 0.0, 10.0)
    length = _num(d, "incline.length", 0.0, 10.0)
    width = _num(d, "incline.width", 0.0, 10.0)
    if depth < 10 * dg - 1e-15:
        raise SceneError("incline.depth", depth, f"must be at least 10 grain diameters (d = {dg:g} m) "
                         "for a bulk away from base and surface")
    if depth > 200 * dg:
        raise SceneError("incline.depth", depth, f"at most 200 grain diameters (d = {dg:g} m)")
    if length < 10 * dg - 1e-15:
        raise SceneError("incline.length", length, f"the periodic cell must be at least 10 grain "
                         f"diameters long (d = {dg:g} m)")
    if width < 3 * dg - 1e-15:
        raise SceneError("incline.width", width, f"the periodic cell must be at least 3 grain "
                         f"diameters wide (d = {dg:g} m)")
    if length * width * depth > 2e5 * (math.pi / 6 * dg**3) / 0.6:
        raise SceneError("incline.depth", depth, "length x width x depth must hold at most 200,000 grains")
    _num(d, "base.friction", 0.0, 2.0, lo_open=False)
    if d["base"]["rough"] is not True:
        raise SceneError("base.rough", d["base"]["rough"], "true: steady flow on an incline needs a "
                         "rough base of frozen grains (a flat base lets the layer slide)")
    te = _num(d, "run.end_time", 0.0, 1e4)
    ts = _num(d, "run.sample_time", 0.0, 1e4)
    _num(d, "run.output_interval", 0.0, ts / 5)
    _num(d, "run.steady_tolerance", 0.001, 0.1, lo_open=False)
    del te
    _num(d, "fidelity.timestep_factor", 0.0, 0.3)
    _num(d, "fidelity.stiffness_factor", *STIFFNESS_FACTOR, lo_open=False)
    if immersed:
        _check_cfddem_fidelity(d)
        _choice(d["fidelity"]["drag_slip"], "fidelity.drag_slip", DRAG_SLIPS)
    if "preparation_friction" in d["incline"]:
        if not immersed:
            raise SceneError("incline.preparation_friction", d["incline"]["preparation_friction"],
                             "only for an immersed incline (a liquid fluid): a dry incline is "
                             "deposited with the scene's friction")
        q = _num(d, "incline.preparation_friction", 0.0, 1.0)
        if q < DENSE_START_FRICTION and d["fidelity"]["timestep_factor"] > DENSE_START_TIMESTEP_FACTOR:
            # the q = 0.1 bed (phi0 0.605) blew up within 1 ms at factor 0.2 and ran at 0.1
            raise SceneError("incline.preparation_friction", q,
                             f"below {DENSE_START_FRICTION:g} (a bed denser than phi ~ 0.57) needs "
                             f"fidelity.timestep_factor <= {DENSE_START_TIMESTEP_FACTOR:g}: at 0.2 the "
                             "coupled dense bed grew an oscillation and lost grains "
                             "(docs/immersed-closures.md)")
    _check_allow_large(d)
    _check_stiffness(d, depth, 0.58, "incline.depth")
    _check_output_interval(d, dg)
    ph = d["physics"]
    _check_physics_overrides(d)
    if ph.get("rough_base") is False:
        raise SceneError("physics.rough_base", False, "an incline always has a rough base")
    if ph.get("sidewall_friction"):
        raise SceneError("physics.sidewall_friction", True, "an incline cell is periodic in y: no side walls")
    return Scene(d)


def parse_yaml(text: str, what: str = "<file>") -> Any:
    """Parse YAML safely, reading ``5.0e6``-style numbers as floats (what users write).

    Refused, each with a one-line :class:`SceneError`: more than :data:`MAX_YAML_BYTES`, aliases,
    nesting deeper than :data:`MAX_YAML_DEPTH`, a key given twice, and any YAML error (``what``
    names the file in the message).
    """
    if len(text) > MAX_YAML_BYTES:
        raise SceneError(what, f"{len(text)} characters", f"at most {MAX_YAML_BYTES} bytes of YAML")
    loader = None
    try:
        loader = _Loader(text)
        node = loader.get_single_node()
        loader._root = node
        return None if node is None else loader.construct_document(node)
    except SceneError:
        raise
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or getattr(exc, "reason", None) or type(exc).__name__
        raise SceneError(what, "<text>", f"valid YAML (parse error{where}: {problem})") from None
    except (ValueError, TypeError, OverflowError, RecursionError, MemoryError) as exc:
        raise SceneError(what, "<text>", f"valid YAML ({type(exc).__name__}: {shown(str(exc), quote=False)})") from None
    finally:
        if loader is not None:
            loader.dispose()


def read_yaml_file(path: str | Path, what: str = "<file>") -> Any:
    """Read and parse a scene or batch file: it must exist, be at most :data:`MAX_YAML_BYTES`
    and be UTF-8 text (then :func:`parse_yaml`)."""
    path = Path(path)
    try:
        if not path.is_file():
            raise SceneError(what, str(path), "an existing YAML file")
        if path.stat().st_size > MAX_YAML_BYTES:
            raise SceneError(what, str(path), f"at most {MAX_YAML_BYTES} bytes "
                             f"({path.stat().st_size} given)")
        data = path.read_bytes()
    except OSError as exc:
        raise SceneError(what, str(path), f"a readable file ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(what, str(path), f"UTF-8 text (byte {exc.start} is not)") from None
    return parse_yaml(text, what)


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file.

    Parameters
    ----------
    path : str or Path
        A YAML file in SI units (see README, "The scene").

    Returns
    -------
    Scene
        The validated scene with defaults filled in.

    Raises
    ------
    SceneError
        If a key is unknown, missing, or outside its valid range (the message names it).
    """
    return scene_from_dict(read_yaml_file(path, "<file>"))
