"""The plan: the one place that decides which physics a scene needs.

From the scene's grains and fluid we form the dimensionless numbers that say how much the fluid
matters for a collapsing column, choose the engine (dry DEM, CFD-DEM, continuum) and the effects,
and give a reason for each effect, included or left out.  Engines receive the :class:`Plan`; they do
not re-decide physics.

Numbers (g = 9.81 m/s^2, d grain diameter, H0 column height, phi0 ~ 0.58 packing):

* Stokes number  St = sqrt(rho_s (rho_s - rho_f) g d^3) / (18 sqrt(2) eta)  and density ratio
  r = sqrt(rho_s / rho_f): the regime map of Courrech du Pont, Gondret, Perrin & Rabaud (2003,
  PRL 90 044301) puts avalanches in the *free-fall* regime (fluid negligible) for St > 1 and r > 1,
  in the *inertial* regime for St > 1 and r < 1 and in the *viscous* regime for St < 1 (r St < 1).
  We require a safety factor of 10 before declaring the fluid negligible (St > 10, r > 10).
* Pore-pressure ratio  (T_drain / T_fall) (dphi / phi): the excess pore pressure gradient made
  when the pile changes its volume fraction by dphi within the fall time, relative to the buoyant
  weight of the grains.  T_drain = eta H0 / (k (rho_s - rho_f) g) is the time the pore fluid needs
  to drain through a Carman-Kozeny permeability k = d^2 eps^3 / (180 (1-eps)^2), T_fall =
  sqrt(H0/g) the free-fall time (Iverson 1997; Rondon et al. 2011), dphi = 0.05 the loose-dense
  difference of Rondon et al. 2011.
* Drag-to-weight ratio of one grain in flight at sqrt(g H0) through still fluid (Schiller-Naumann).

A force is left out when it stays below 3 % of the grain weight (``_NEGLIGIBLE``), well inside
the +-15 % scatter of the published runout laws the dry runs are checked against; the flight-phase
drag concerns only the few grains that leave the pile, so it is allowed 10 % (``_FLIGHT``).
* Buoyancy ratio rho_f / rho_s; added-mass ratio rho_f / (2 rho_s); grain Reynolds number at the
  settling velocity.
"""
from __future__ import annotations

import math
from pathlib import Path
from dataclasses import dataclass, field

import yaml

from slumpcore import (G, carman_kozeny_permeability, drain_time, fall_time, schiller_naumann_drag,
                       stokes_number, terminal_velocity)

from .scene import Scene, SceneError, is_liquid

__all__ = ["Plan", "plan_physics", "dimensionless_numbers", "RUN_LIMITS", "check_size", "describe_estimate"]
_NEGLIGIBLE = 0.03         # a force below 3 % of the grain weight is left out
_FLIGHT = 0.1              # drag on grains in flight, relative to their weight
_PHI_REF = 0.58            # packing used for the permeability estimate
_DPHI = 0.05               # volume-fraction change of a dilating/compacting pile (Rondon et al. 2011)
_FLUID_ENGINES = ("cfddem",)   # the engines that carry a fluid


@dataclass(frozen=True)
class Plan:
    """What to simulate and why.

    Attributes
    ----------
    engine : str
        ``dem``, ``cfddem`` or ``continuum``.
    effects : list of str
        Effects included, in the order the engine applies them.
    excluded : list of str
        Effects considered and left out.
    reasons : dict
        Effect -> one-sentence reason (for included and excluded effects alike), plus ``engine``.
    numbers : dict
        The dimensionless numbers the decision rests on.
    closure : dict
        The granular closure of a continuum run (``mu_s``, ``mu_2``, ``I0``, ``phi_max`` when
        known, ``source``); empty for the grain engines.
    """

    engine: str
    effects: list = field(default_factory=list)
    excluded: list = field(default_factory=list)
    reasons: dict = field(default_factory=dict)
    numbers: dict = field(default_factory=dict)
    closure: dict = field(default_factory=dict)

    def includes(self, effect: str) -> bool:
        return effect in self.effects

    def to_dict(self) -> dict:
        return {"engine": self.engine, "physics": list(self.effects), "excluded": list(self.excluded),
                "physics_reasons": dict(self.reasons), "numbers": dict(self.numbers),
                **({"closure": dict(self.closure)} if self.closure else {})}


def dimensionless_numbers(scene: Scene) -> dict:
    """The numbers that decide the physics of ``scene`` (see module docstring).

    Returns
    -------
    dict
        Empty apart from ``fluid: none`` for a vacuum scene; otherwise keys ``stokes``,
        ``density_ratio_r``, ``buoyancy_ratio``, ``added_mass_ratio``, ``drain_to_fall_time``,
        ``pore_pressure_ratio``,
        ``drag_to_weight``, ``reynolds_settling``, ``regime``.
    """
    fl = scene.fluid
    if fl is None:
        return {"fluid": "none"}
    d, rho_s = scene.diameter, scene.data["grains"]["density"]
    rho_f, eta = fl["density"], fl["viscosity"]
    h0 = scene.height_scale           # H0 of a column, the flowing depth of an incline
    drho = rho_s - rho_f
    st = stokes_number(d, rho_s, rho_f, eta)
    r = math.sqrt(rho_s / rho_f)
    k = carman_kozeny_permeability(d, _PHI_REF)
    t_drain = drain_time(eta, h0, k, rho_s, rho_f)
    t_fall = fall_time(h0)
    u = math.sqrt(G * h0)
    weight = math.pi / 6 * d**3 * drho * G
    vt = terminal_velocity(d, rho_s, rho_f, eta)
    if st > 1 and r > 1:
        regime = "free-fall"
    elif st > 1:
        regime = "inertial"
    else:
        regime = "viscous"
    return {
        "fluid": fl["name"], "stokes": st, "density_ratio_r": r, "buoyancy_ratio": rho_f / rho_s,
        "added_mass_ratio": rho_f / (2 * rho_s), "drain_to_fall_time": t_drain / t_fall,
        "pore_pressure_ratio": t_drain / t_fall * _DPHI / _PHI_REF,
        "drag_to_weight": schiller_naumann_drag(d, u, rho_f, eta) / weight,
        "terminal_velocity": vt, "reynolds_settling": rho_f * vt * d / eta, "regime": regime,
    }


def plan_physics(scene: Scene) -> Plan:
    """Decide engine and effects for ``scene``, with a reason for every decision.

    Parameters
    ----------
    scene : Scene
        A validated scene.

    Returns
    -------
    Plan
    """
    sd = scene.data
    n = dimensionless_numbers(scene)
    inc: dict[str, str] = {}
    exc: dict[str, str] = {}

    inc["gravity"] = ("always: the collapse is driven by gravity" if scene.geometry == "collapse" else
                      f"always: gravity tilted by {sd.get('incline', {}).get('angle_deg')} deg drives the "
                      "steady flow down the incline")
    inc["hertz_mindlin_contacts"] = "always: Hertz-Mindlin normal and tangential contact forces"
    inc["base_friction"] = f"Coulomb friction {sd['base']['friction']:g} between grains and base"

    def decide(effect: str, wanted: bool, why_in: str, why_out: str) -> None:
        forced = sd["physics"].get(effect)
        if forced is None:
            (inc if wanted else exc)[effect] = why_in if wanted else why_out
        elif forced:
            inc[effect] = "forced in by scene physics." + effect + ("" if wanted else
                                                                    f" (would be out: {why_out})")
        else:
            exc[effect] = "forced out by scene physics." + effect + ("" if not wanted else
                                                                     f" (would be in: {why_in})")

    mr = sd["grains"]["rolling_friction"]
    decide("rolling_resistance", mr > 0, f"grains.rolling_friction = {mr:g} (CDT model)",
           "only when asked: grains.rolling_friction is 0")
    walled = sd.get("domain", {}).get("sidewalls") == "frictional"
    decide("sidewall_friction", walled,
           f"walled slab, wall friction {sd['domain']['sidewall_friction']:g}" if walled else "",
           "periodic slab: no side walls" if scene.geometry == "collapse" else
           "incline: a cell periodic in x and y, no side walls")
    if scene.geometry == "incline":
        inc["rough_base"] = ("incline: a random layer of frozen grains (no lattice, so no slip plane "
                             "and no crystallisation of the flowing layer)")
    elif sd["base"]["rough"]:
        inc["rough_base"] = "base.rough: a frozen layer of grains glued to the base"
    else:
        exc["rough_base"] = "base.rough is false: flat frictional base"

    fluid_terms = ("fluid_drag", "buoyancy", "pressure_gradient", "pore_pressure", "added_mass", "lift")
    if n.get("fluid") == "none":
        for e in fluid_terms:
            exc[e] = "no fluid (vacuum)"
        fluid_needed = False
    else:
        st, r, pp = n["stokes"], n["density_ratio_r"], n["pore_pressure_ratio"]
        dw, br = n["drag_to_weight"], n["buoyancy_ratio"]
        tag = f"St = {st:.3g}, r = {r:.3g} ({n['regime']} regime, Courrech du Pont et al. 2003)"
        free_fall = st > 10 and r > 10
        pore = pp > _NEGLIGIBLE
        drag_needed = not free_fall or dw > _FLIGHT or pore
        decide("fluid_drag", drag_needed,
               f"{tag}; flight drag/weight {dw:.3g}; pore-pressure ratio {pp:.3g}",
               f"{tag}; flight drag/weight {dw:.3g} <= {_FLIGHT}; pore-pressure ratio "
               f"{pp:.3g} <= {_NEGLIGIBLE}")
        decide("pore_pressure", pore,
               f"pore-pressure ratio {pp:.3g} > {_NEGLIGIBLE}: dilation or compaction of the pile "
               "makes pore pressure that lasts as long as the collapse",
               f"pore-pressure ratio {pp:.3g} <= {_NEGLIGIBLE}: pore pressure drains faster than "
               "it matters")
        decide("buoyancy", br > _NEGLIGIBLE,
               f"rho_f/rho_s = {br:.3g} > {_NEGLIGIBLE}; applied once, through the fluid "
               "pressure-gradient force", f"rho_f/rho_s = {br:.3g} <= {_NEGLIGIBLE}")
        decide("pressure_gradient", br > _NEGLIGIBLE or pore,
               "carries buoyancy and the pore-pressure force on the grains",
               "no buoyancy and no pore pressure to carry")
        am_needed = n["added_mass_ratio"] > 0.1 and st > 1
        decide("added_mass", am_needed,
               f"rho_f/(2 rho_s) = {n['added_mass_ratio']:.3g} > 0.1 with inertial grains (St > 1)",
               f"rho_f/(2 rho_s) = {n['added_mass_ratio']:.3g}; St = {st:.3g}: "
               + ("grain inertia is negligible" if st <= 1 else "fluid too light"))
        decide("lift", n["reynolds_settling"] > 100 and not free_fall,
               f"settling Reynolds number {n['reynolds_settling']:.3g} > 100",
               f"settling Reynolds number {n['reynolds_settling']:.3g}: lift is small next to drag "
               "in a dense pile")
        fluid_needed = any(e in inc for e in fluid_terms)

    requested = sd["engine"]
    in_gas = n.get("fluid") == "none" or n["buoyancy_ratio"] <= _NEGLIGIBLE
    if requested == "auto":
        engine = "cfddem" if fluid_needed else "dem"
        why = ("fluid effects needed: " + ", ".join(e for e in fluid_terms if e in inc)) if fluid_needed \
            else ("no fluid effect is needed: dry DEM" if n.get("fluid") == "none" else
                  f"the {n['fluid']} is negligible ({n['regime']} regime, all fluid terms left out): "
                  "dry DEM")
    else:
        engine = requested
        why = f"requested by scene engine: {requested}"
        # dry DEM asked for: the fluid effects are dropped and said so (a dry reference of a
        # submerged case is a legitimate run); the continuum drops them only in a gas, whose
        # effects are weak: in a liquid they stay in the plan and the mixture-Darcy engine
        # (slumplab.engines.submerged_continuum) carries them, since a single phase without its
        # pore liquid gets even the contact pressure at rest wrong
        if fluid_needed and (requested == "dem" or (requested not in _FLUID_ENGINES and in_gas)):
            for e in fluid_terms:
                if e in inc:
                    exc[e] = f"dropped: engine {requested} has no fluid ({inc.pop(e)})"
            why += " (fluid effects that the regime calls for are dropped; see excluded)"
    immersed = engine == "continuum" and is_liquid(scene.data["fluid"]) and not in_gas
    closure = ({} if engine != "continuum" else
               immersed_continuum_closure(scene) if immersed else continuum_closure(scene))
    reasons = {"engine": why, **inc, **exc}
    if immersed:
        reasons["engine"] += ("; in a liquid: the mixture-Darcy solver slumpMixtureFoam (pore "
                              "pressure, drag as Darcy flow, buoyancy in the mixture density)")
        reasons["rheology"] = (f"mu(J) and dilatancy closure from {closure['source']}")
        if closure["warnings"]:
            reasons["rheology"] += " (WARNING: " + "; ".join(closure["warnings"]) + ")"
    elif closure:
        reasons["rheology"] = f"mu(I) closure from {closure['source']}"
        if closure["warnings"]:
            reasons["rheology"] += " (WARNING: " + "; ".join(closure["warnings"]) + ")"
    return Plan(engine=engine, effects=list(inc), excluded=list(exc), reasons=reasons, numbers=n,
                closure=closure)


#: The dry closure a continuum scene uses when it names none: the one ``make calibrate`` writes
#: (``python -m analysis fit`` of the incline batch dem_cases/batches/incline_calibration.yaml).
DEFAULT_DRY_CLOSURE = Path(__file__).resolve().parents[1] / "docs" / "data" / "closure_incline.yaml"

#: grain properties that change mu(I) (the friction, the rolling resistance, the restitution, the
#: size spread), compared between a continuum scene and the grains its closure was measured on;
#: the diameter and density do not enter (mu(I) is scale-free, I carries d and rho_s)
CLOSURE_GRAIN_KEYS = ("friction", "rolling_friction", "restitution", "size_spread")


#: The immersed closure a liquid continuum scene uses when it names none: mu(J), phi(J) and K from
#: the coarse-grained CFD-DEM collapses (docs/data/closure_immersed.yaml; issue 12 measures it on
#: the experiment's own grains)
DEFAULT_IMMERSED_CLOSURE = Path(__file__).resolve().parents[1] / "docs" / "data" / "closure_immersed.yaml"


def immersed_continuum_closure(scene: Scene) -> dict:
    """The mu(J)-dilatancy closure of a liquid continuum run: ``mu_1, mu_2, J0, phi_c, K`` from
    ``continuum.immersed.closure`` (default :data:`DEFAULT_IMMERSED_CLOSURE`), each overridden by
    the same key of ``continuum.immersed``; ``source`` says which came from where.

    ``warnings``: a file that fits the total stress ratio (the solver adds the liquid's own
    viscous stress to the contact part).
    """
    from analysis.closures import read_closure

    m = dict(scene.data.get("continuum", {}).get("immersed") or {})
    keys = ("mu_1", "mu_2", "J0", "phi_c", "K")
    out: dict = {}
    given = [k for k in keys if k in m]
    warnings: list[str] = []
    path = m.get("closure")
    if len(given) < len(keys):
        path = path or str(DEFAULT_IMMERSED_CLOSURE)
        try:
            vals = read_closure(path, require=("mu_1", "mu_2", "J0", "phi_m", "K"), kind="immersed")
        except (ValueError, TypeError, OSError, yaml.YAMLError) as exc:
            raise SceneError("continuum.immersed.closure", path,
                             f"a readable immersed closure file ({type(exc).__name__}: {exc})") from None
        out = {"mu_1": vals["mu_1"], "mu_2": vals["mu_2"], "J0": vals["J0"], "phi_c": vals["phi_m"],
               "K": vals["K"]}
        if vals.get("contact_only") is False:
            warnings.append(f"closure {path} fits the total stress ratio; the solver adds the "
                            "liquid's own viscous stress to it")
    out.update({k: float(m[k]) for k in given})
    if not out["mu_2"] > out["mu_1"]:
        raise SceneError("continuum.immersed.mu_2", out["mu_2"], f"a number above mu_1 = {out['mu_1']:g}")
    parts = [f"closure {path}"] if len(given) < len(keys) else []
    if given:
        parts.append("scene continuum.immersed." + "/".join(given))
    source = "; ".join(parts)
    return {**{k: float(v) for k, v in out.items()}, "kind": "immersed", "source": source,
            "warnings": warnings}


def continuum_closure(scene: Scene) -> dict:
    """The mu(I) closure of a continuum run: ``continuum.mu_s/mu_2/I0`` when the scene gives
    them, else its ``continuum.closure`` file, else :data:`DEFAULT_DRY_CLOSURE` (each read by
    :func:`analysis.closures.read_closure`).  There is no silent fallback: a missing default
    file is a :class:`SceneError` that says how to make it.

    The returned dict carries ``warnings``: one line per grain property (:data:`CLOSURE_GRAIN_KEYS`)
    in which the scene's grains differ from those the closure file says it was measured on.
    """
    from analysis.closures import read_closure

    c = scene.data.get("continuum", {})
    if c.get("mu_s") is not None:
        return {**{k: float(c[k]) for k in ("mu_s", "mu_2", "I0")},
                "source": "scene continuum.mu_s/mu_2/I0", "warnings": []}
    path = c.get("closure")
    if path is None:
        if not DEFAULT_DRY_CLOSURE.is_file():
            raise SceneError("continuum.closure", None,
                             f"a closure file: the default {DEFAULT_DRY_CLOSURE} is missing (make "
                             "calibrate writes it), or give continuum.mu_s, mu_2 and I0")
        path = str(DEFAULT_DRY_CLOSURE)
    try:
        vals = read_closure(path, require=("mu_s", "mu_2", "I0"), kind="dry")
    except (ValueError, TypeError, OSError, yaml.YAMLError) as exc:
        raise SceneError("continuum.closure", path,
                         f"a readable dry closure file ({type(exc).__name__}: {exc})") from None
    out = {k: float(vals[k]) for k in ("mu_s", "mu_2", "I0")}
    if vals.get("phi_max") is not None:
        out["phi_max"] = float(vals["phi_max"])
    _check_closure_values(path, out)
    warnings = []
    measured = vals.get("grains")
    if measured is None:
        warnings.append(f"closure {path} does not say which grains it was measured on (a version-0 "
                        "file): make calibrate writes one that does")
    else:
        grains = scene.data["grains"]
        for k in CLOSURE_GRAIN_KEYS:
            if k in measured and not math.isclose(float(grains[k]), float(measured[k]), rel_tol=1e-9,
                                                  abs_tol=1e-12):
                warnings.append(f"grains.{k} = {grains[k]:g}, but closure {path} was measured on "
                                f"grains with {k} {measured[k]:g}")
    return {**out, "source": f"closure {path}", "warnings": warnings}


# ---- the size of a run: what the machine holds --------------------------------------------------
#: Limits of one run on the development machine (2 cores, 24 GiB RAM, about 75 GB of free disk
#: shared with others).  Above any of them a run is refused before a folder exists, unless the
#: scene says ``fidelity.allow_large: true``.
#:
#: * grains 1e6: a LIGGGHTS rank holds about 1 kB per grain (neighbour lists, contact history),
#:   and the analysis reads one frame at a time (1e6 grains and their 3e6 contacts: ~0.7 GB in
#:   pandas), well inside 24 GiB;
#: * steps 2e7: 2e7 DEM steps is a day of wall time even for a few hundred grains (the fixed
#:   cost of ~1e-4 s per step of a small LIGGGHTS run) and 5 h for real glass (E = 6.3e10 Pa,
#:   dt ~ 2e-7 s) over 1.5 s of the default collapse: that one fits;
#: * dumps 5000: three files a frame (grains, contacts, VTK), 15,000 files to analyse;
#: * disk 20 GiB: a quarter of the free disk for one run's dumps;
#: * wall time 24 h of the estimate (see each engine's ``estimate``).
RUN_LIMITS = {"grains": 1_000_000, "steps": 20_000_000, "dumps": 5_000, "disk_bytes": 20 * 2**30,
              "wall_time_s": 24 * 3600.0}
_UNITS = {"grains": ("grains", 1), "steps": ("steps", 1), "dumps": ("dumps", 1),
          "disk_bytes": ("GiB of dumps", 2**30), "wall_time_s": ("h of wall time", 3600)}


def describe_estimate(est: dict) -> str:
    """One line: the estimated grains (or cells), steps, dumps, disk and wall time."""
    what = f"{est['grains']:.3g} grains" if est.get("grains") else f"{est.get('cells', 0):.3g} cells"
    return (f"  estimate: {what}, {est['steps']:.3g} steps, {est['dumps']:.3g} dumps, "
            f"{est['disk_bytes'] / 2**30:.3g} GiB, about {est['wall_time_s'] / 60:.3g} min of wall time "
            f"(at most; limits: {RUN_LIMITS['steps']:.3g} steps, {RUN_LIMITS['wall_time_s'] / 3600:g} h)")


def check_size(est: dict, scene: Scene) -> None:
    """Refuse a run whose estimate ``est`` exceeds :data:`RUN_LIMITS`, naming the quantity and
    the way out, unless ``fidelity.allow_large`` is true.  Raises :class:`SceneError` (exit 2)."""
    if scene.data.get("fidelity", {}).get("allow_large") is True:
        return
    for k, limit in RUN_LIMITS.items():
        v = est.get(k)
        if v is not None and v > limit:
            unit, scale = _UNITS[k]
            raise SceneError("fidelity.allow_large", False,
                             f"the run is too large for this machine: about {v / scale:.3g} {unit}, "
                             f"the limit is {limit / scale:.3g} (slumplab.plan.RUN_LIMITS); set "
                             "fidelity.allow_large: true to run it anyway, or make it smaller")


#: ranges of closure-file values, the same as the scene's continuum.mu_s, mu_2, I0 (mu_2 above
#: mu_s) and a volume fraction between a very loose and the densest random packing
CLOSURE_RANGES = {"mu_s": (0.0, 2.0), "mu_2": (0.0, 3.0), "I0": (0.0, 10.0), "phi_max": (0.3, 0.74)}


def _check_closure_values(path: str, vals: dict) -> None:
    for k, (lo, hi) in CLOSURE_RANGES.items():
        v = vals.get(k)
        if v is None:
            continue
        if not math.isfinite(v) or not lo < v <= hi:
            raise SceneError("continuum.closure", path, f"its {k} = {v!r} must be a number in "
                             f"({lo:g}, {hi:g}]")
    if not vals["mu_2"] > vals["mu_s"]:
        raise SceneError("continuum.closure", path, f"its mu_2 = {vals['mu_2']!r} must exceed its "
                         f"mu_s = {vals['mu_s']!r} (mu(I) rises from mu_s to mu_2)")
