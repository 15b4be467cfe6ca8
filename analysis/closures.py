"""The closure laws of dense granular flow, and the one closure file that carries fitted values.

Laws (plain numbers or numpy arrays in, the same out; SI units where dimensional)
---------------------------------------------------------------------------------
Dry, inertial regime (GDR MiDi 2004; Jop, Forterre & Pouliquen 2006; Pouliquen et al. 2006),
with the inertial number ``I = gamma_dot d / sqrt(P / rho_s)``::

    mu(I)  = mu_s + (mu_2 - mu_s) / (1 + I0 / I)        (mu_of_I; inverse I_of_mu)
    phi(I) = phi_max - b I                               (phi_of_I)

Immersed, viscous regime (Boyer, Guazzelli & Pouliquen 2011, PRL 107 188301), with the viscous
number ``J = eta_f gamma_dot / P``::

    mu(J)  = mu_1 + (mu_2 - mu_1) / (1 + J0 / J) + J + 2.5 phi_m J^(1/2)   (mu_of_J)
    phi(J) = phi_m / (1 + J^(1/2))                                          (phi_of_J)

Dilatancy (Roux & Radjai 1998; Pailha & Pouliquen 2009, JFM 633 115)::

    tan psi = K (phi - phi_eq(J)),  phi_eq = phi(J)                         (tan_psi_law)

Steady mu(I) flow down an incline at angle theta (Bagnold profile; GDR MiDi 2004): tau / p =
tan(theta) at every depth, so I = I(tan theta) is uniform, and with p = phi rho_s g cos(theta)
(h - z) the velocity is ``u(z) = (2/3) (I/d) sqrt(phi g cos theta) (h^1.5 - (h - z)^1.5)``
(:func:`bagnold_profile`) and the flux ``q = (2/5) (I/d) sqrt(phi g cos theta) h^2.5``
(:func:`bagnold_flux`).

The closure file
----------------
One YAML format for the dry closure (``python -m analysis fit``: mu_s, mu_2, I0, phi_max, b) and
the immersed one (``python -m analysis.viscous``: mu_1, mu_2, J0, phi_m, K)::

    schema: slumplab-closure
    version: 1
    kind: dry                    # or immersed
    closure: <the formulas, as text>
    mu_s: {value: 0.33, std: 0.008}
    ...                          # the parameters of a dry closure, then how they were measured
    immersed:                    # kind immersed: the immersed closure, each parameter
      mu_1: {value: ..., std: ..., ci: [lo, hi]}      #  {value, std, ci}, and its provenance
      ...

A file of kind ``immersed`` keeps, at its top level, the dry closure it was built from (the
immersed fit holds mu_1 at the dry mu_s, and the file is written over a copy of the dry one), so
both can be read from it (``kind="dry"``).  Files without ``schema``/``version`` (all committed
before version 1, e.g. ``docs/data/closure_*.yaml``) are version 0: the same layout without the
header, read the same way; their kind is ``immersed`` when they have an ``immersed`` entry.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from slumpcore import G, atomic_write_text

from .io import read_yaml_mapping

__all__ = ["mu_of_I", "I_of_mu", "phi_of_I", "mu_of_J", "phi_of_J", "tan_psi_law",
           "bagnold_profile", "bagnold_flux", "read_closure", "write_closure", "SCHEMA",
           "SCHEMA_VERSION", "KINDS", "DRY_PARAMS", "IMMERSED_PARAMS", "MU_PARAMS", "PHI_PARAMS",
           "MU_J_PARAMS", "PHI_J_PARAMS"]

#: Parameters of mu(I) and phi(I), in the order of the law's arguments.
MU_PARAMS = ("mu_s", "mu_2", "I0")
PHI_PARAMS = ("phi_max", "b")
#: Parameters of mu(J) (less phi_m) and phi(J).
MU_J_PARAMS = ("mu_1", "mu_2", "J0")
PHI_J_PARAMS = ("phi_m",)

SCHEMA = "slumplab-closure"
SCHEMA_VERSION = 1
KINDS = ("dry", "immersed")
#: The parameters a closure file may hold, per kind (``phi_m_dilatancy``: the phi_m of the
#: dilatancy law when fitted jointly with K).
DRY_PARAMS = MU_PARAMS + PHI_PARAMS
IMMERSED_PARAMS = MU_J_PARAMS + PHI_J_PARAMS + ("K", "phi_m_dilatancy")
_PARAMS = {"dry": DRY_PARAMS, "immersed": IMMERSED_PARAMS}
#: What :func:`read_closure` requires by default, per kind.
_REQUIRED = {"dry": MU_PARAMS, "immersed": MU_J_PARAMS + PHI_J_PARAMS + ("K",)}
_HEADER = ("schema", "version", "kind")
_IMMERSED_KEY = "immersed"


# ---- the dry laws -------------------------------------------------------------------------------
def mu_of_I(I, mu_s: float, mu_2: float, I0: float):
    """Friction coefficient mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I) (Jop et al. 2006).

    Parameters
    ----------
    I : array_like
        Inertial number(s) [-], >= 0 (mu(0) = mu_s).
    mu_s, mu_2 : float
        Friction at I -> 0 and I -> infinity [-].
    I0 : float
        Inertial number of the crossover [-], > 0.

    Returns
    -------
    numpy.ndarray
        mu, the shape of ``I``.
    """
    I = np.asarray(I, dtype=float)
    return mu_s + (mu_2 - mu_s) * I / (I + I0)


def I_of_mu(mu, mu_s: float, mu_2: float, I0: float):
    """Inverse of :func:`mu_of_I`: I = I0 (mu - mu_s) / (mu_2 - mu), for mu_s < mu < mu_2.

    Parameters
    ----------
    mu : float or array_like
        Friction coefficient(s) [-].
    mu_s, mu_2, I0 : float
        As for :func:`mu_of_I`.

    Returns
    -------
    float or numpy.ndarray
        I [-]: a float for a scalar ``mu``.

    Raises
    ------
    ValueError
        If a ``mu`` lies outside (mu_s, mu_2), where mu(I) does not reach it.
    """
    m = np.asarray(mu, dtype=float)
    if not np.all((mu_s < m) & (m < mu_2)):
        bad = float(m) if m.ndim == 0 else float(m[~((mu_s < m) & (m < mu_2))][0])
        raise ValueError(f"mu = {bad:g} outside (mu_s, mu_2) = ({mu_s:g}, {mu_2:g})")
    if m.ndim == 0:
        mf = float(m)
        return I0 * (mf - mu_s) / (mu_2 - mf)
    return I0 * (m - mu_s) / (mu_2 - m)


def phi_of_I(I, phi_max: float, b: float):
    """Volume fraction phi(I) = phi_max - b I (Pouliquen et al. 2006), the shape of ``I``."""
    return phi_max - b * np.asarray(I, dtype=float)


# ---- the immersed laws --------------------------------------------------------------------------
def _as_J(J) -> np.ndarray:
    J = np.asarray(J, dtype=float)
    if np.any(J[np.isfinite(J)] < 0):
        raise ValueError("the viscous number J must be >= 0")
    return J


def _check_phi_m(phi_m: float) -> None:
    if not (0.0 < phi_m < 1.0):
        raise ValueError(f"phi_m must lie in (0, 1) (got {phi_m})")


def mu_of_J(J, mu_1: float, mu_2: float, J0: float, phi_m: float):
    """mu(J) = mu_1 + (mu_2 - mu_1) / (1 + J0/J) + J + 2.5 phi_m J^(1/2); mu(0) = mu_1
    (Boyer et al. 2011): the contact friction plus the hydrodynamic stress ratio.

    Parameters
    ----------
    J : array_like
        Viscous number(s) eta_f gamma_dot / P [-], >= 0.
    mu_1, mu_2, J0 : float
        Contact friction at J -> 0 and J -> infinity, crossover J [-].
    phi_m : float
        Jamming volume fraction (Einstein term) [-], in (0, 1).

    Raises
    ------
    ValueError
        If J < 0, J0 <= 0 or phi_m outside (0, 1).
    """
    J = _as_J(J)
    if not J0 > 0:
        raise ValueError(f"J0 must be > 0 (got {J0})")
    _check_phi_m(phi_m)
    return mu_1 + (mu_2 - mu_1) * J / (J + J0) + J + 2.5 * phi_m * np.sqrt(J)


def phi_of_J(J, phi_m: float):
    """phi(J) = phi_m / (1 + J^(1/2)); phi(0) = phi_m: the steady ('equilibrium') phi_eq(J)."""
    J = _as_J(J)
    _check_phi_m(phi_m)
    return phi_m / (1.0 + np.sqrt(J))


def tan_psi_law(phi, J, K: float, phi_m: float):
    """Dilatancy tan psi = K (phi - phi_eq(J)) (Pailha & Pouliquen 2009), phi_eq = :func:`phi_of_J`.

    Positive (dilating) for a pile denser than its steady state; ``phi`` and ``J`` broadcast.
    """
    return K * (np.asarray(phi, dtype=float) - phi_of_J(J, phi_m))


# ---- the steady incline -------------------------------------------------------------------------
def bagnold_profile(z, h: float, angle_deg: float, mu_s: float, mu_2: float, I0: float, d: float,
                    phi: float, g: float = G):
    """Velocity u(z) [m/s] of a steady mu(I) flow of depth ``h`` down an incline (module docstring).

    Parameters
    ----------
    z : array_like
        Heights above the base [m] (clipped to [0, h]).
    h : float
        Flow depth [m].
    angle_deg : float
        Incline angle [deg]; tan(angle) must lie in (mu_s, mu_2).
    mu_s, mu_2, I0 : float
        mu(I) parameters.
    d : float
        Grain diameter [m].
    phi : float
        Bulk volume fraction [-].
    g : float
        Gravity [m/s^2].

    Returns
    -------
    numpy.ndarray
        u, the shape of ``z``; u(0) = 0.
    """
    th = math.radians(angle_deg)
    I = I_of_mu(math.tan(th), mu_s, mu_2, I0)
    z = np.clip(np.asarray(z, float), 0.0, h)
    return (2.0 / 3.0) * (I / d) * math.sqrt(phi * g * math.cos(th)) * (h**1.5 - (h - z) ** 1.5)


def bagnold_flux(h: float, angle_deg: float, mu_s: float, mu_2: float, I0: float, d: float,
                 phi: float, g: float = G) -> float:
    """Flux per unit width q = int_0^h u dz = (2/5) (I/d) sqrt(phi g cos theta) h^2.5 [m^2/s] of
    :func:`bagnold_profile` (same parameters)."""
    th = math.radians(angle_deg)
    I = I_of_mu(math.tan(th), mu_s, mu_2, I0)
    return 0.4 * (I / d) * math.sqrt(phi * g * math.cos(th)) * h**2.5


# ---- the closure file ---------------------------------------------------------------------------
def _load(path: Path) -> dict:
    return read_yaml_mapping(path, "closure file")


def _version_and_kind(path: Path, raw: Mapping) -> tuple[int, str]:
    if "schema" not in raw and "version" not in raw:
        return 0, (_IMMERSED_KEY if isinstance(raw.get(_IMMERSED_KEY), dict) else "dry")
    if raw.get("schema") != SCHEMA:
        raise ValueError(f"{path}: schema {raw.get('schema')!r}, expected {SCHEMA!r}")
    version = raw.get("version")
    if not isinstance(version, int) or not 1 <= version <= SCHEMA_VERSION:
        raise ValueError(f"{path}: closure file version {version!r} not readable (this code "
                         f"reads versions 0 to {SCHEMA_VERSION})")
    kind = raw.get("kind")
    if kind not in KINDS:
        raise ValueError(f"{path}: closure kind {kind!r}, expected one of {', '.join(KINDS)}")
    return version, kind


def _value(v: Any) -> float | None:
    if isinstance(v, Mapping):
        v = v.get("value")
    return None if v is None else float(v)


def read_closure(path: str | Path, require: Sequence[str] | None = None,
                 kind: str | None = None) -> dict:
    """The parameter values of a closure file (module docstring), versions 0 and 1.

    Parameters
    ----------
    path : str or Path
        The closure YAML.
    require : sequence of str, optional
        Parameters that must be present (default: mu_s, mu_2, I0 for ``dry``; mu_1, mu_2, J0,
        phi_m, K for ``immersed``).
    kind : {"dry", "immersed"}, optional
        Which closure to read; default: the file's kind.  ``"dry"`` reads the dry closure that an
        immersed file carries at its top level.

    Returns
    -------
    dict
        Every parameter of that kind the file holds (its ``value``, as float: for ``dry``
        among mu_s, mu_2, I0, phi_max, b; for ``immersed`` among mu_1, mu_2, J0, phi_m, K,
        phi_m_dilatancy, plus ``contact_only`` (bool: mu_1, mu_2, J0 describe the contact stress
        ratio alone)); ``grains`` (the scene ``grains`` block of the runs it was measured on)
        when the file records it; and the provenance ``source`` (``str(path)``) and ``kind``.

    Raises
    ------
    FileNotFoundError
        No such file.
    ValueError
        Not a closure file, an unknown schema, version or kind, or a required parameter
        missing (the message names the file and the key).
    """
    path = Path(path)
    raw = _load(path)
    _, file_kind = _version_and_kind(path, raw)
    kind = file_kind if kind is None else kind
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)} (got {kind!r})")
    section = raw
    if kind == _IMMERSED_KEY:
        section = raw.get(_IMMERSED_KEY)
        if not isinstance(section, Mapping):
            raise ValueError(f"{path}: no '{_IMMERSED_KEY}' closure entry")
    out: dict = {}
    for k in _PARAMS[kind]:
        v = _value(section.get(k))
        if v is not None:
            out[k] = v
    missing = [k for k in (_REQUIRED[kind] if require is None else require) if k not in out]
    if missing:
        raise ValueError(f"{path}: {kind} closure key {missing[0]!r} missing"
                         + (f" (also {', '.join(repr(m) for m in missing[1:])})" if missing[1:] else ""))
    if kind == _IMMERSED_KEY:
        out["contact_only"] = bool(section.get("contact_only", False))
    if isinstance(section.get("grains"), Mapping):        # what it was measured on (version 1)
        out["grains"] = dict(section["grains"])
    out["source"] = str(path)
    out["kind"] = kind
    return out


def _plain(obj: Any) -> Any:
    """YAML-safe copy: numpy scalars and arrays to Python numbers and lists, tuples to lists."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_plain(v) for v in obj]
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_closure(path: str | Path, kind: str, entry: Mapping[str, Any]) -> Path:
    """Write a closure file of version 1 (module docstring), atomically.

    Parameters
    ----------
    path : str or Path
        The closure YAML.
    kind : {"dry", "immersed"}
        ``dry``: the file is ``entry`` under the header (an existing file is replaced).
        ``immersed``: ``entry`` becomes the ``immersed`` entry; an existing file keeps every
        other key in its order (its dry closure), a previous ``immersed`` entry is replaced, a
        missing file is created with the header and the entry only.
    entry : mapping
        The closure, in the order to write: e.g. ``closure`` (the formulas as text), each
        parameter as ``{value, std[, ci]}`` (or a number), then how it was measured.  The
        parameters that :func:`read_closure` requires for ``kind`` must be there, finite.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        Unknown kind, a required parameter missing or not finite, or an existing file that is
        not a closure file.
    """
    import yaml

    path = Path(path)
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)} (got {kind!r})")
    entry = _plain(entry)
    for k in _REQUIRED[kind]:
        v = _value(entry.get(k))
        if v is None or not math.isfinite(v):
            raise ValueError(f"{path}: {kind} closure key {k!r} missing or not finite")
    header = {"schema": SCHEMA, "version": SCHEMA_VERSION, "kind": kind}
    if kind == "dry":
        doc = {**header, **{k: v for k, v in entry.items() if k not in _HEADER}}
    else:
        old = _load(path) if path.exists() else {}
        if old:
            _version_and_kind(path, old)
        doc = {**header, **{k: v for k, v in old.items() if k not in _HEADER and k != _IMMERSED_KEY},
               _IMMERSED_KEY: entry}
    atomic_write_text(path, yaml.safe_dump(doc, sort_keys=False))
    return path
