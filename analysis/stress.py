"""Per-grain stress from LIGGGHTS dumps, and the contact forces as LIGGGHTS applied them.

What the contact dump's force is (LIGGGHTS 3.8.0 source, ``build/liggghts-src``).  ``compute
pair/gran/local`` does not store the forces of the step: when a dump asks for it, it calls
``PairGran::compute_pgl``, which runs the whole pair loop again (``pair_gran_base.h``) with
``computeflag = shearupdate = 0`` and hands each contact's ``i_forces.delta_F`` to
``ComputePairGranLocal::add_pair``.  That *is* the full Hertz force, viscous damping included
(``normal_model_hertz.h``: ``Fn = kn delta - gamman vn``; ``tangential_model_history.h``:
``Ft = -kt s - gammat vtr``, or the Coulomb-capped ``-kt s mu|Fn|/(kt|s|)`` without damping), but
re-evaluated at the end of the step, after ``nve/sphere``'s second half kick: with the end-of-step
velocities of the owned grains (ghosts still carry the half-step velocities communicated before the
force loop) and the stored shear.  The force the grains felt was evaluated with the half-step
velocities ``v - dt f/(2m)``, ``omega - dt T/(2 I)`` of all grains, and the shear update (with its
Coulomb rescaling) happened then.  The difference is therefore mostly damping (gamma times the
half-kick velocity change), plus the tangential damping of contacts whose Coulomb branch differs
between the two evaluations (measured at 0.1 s in the collapses of the tests and of
docs/accuracy-cost.md: 0.6-0.8 % of a contact force in the median, 0.14-0.3 m g per grain, 5-12 %
of |rho g| in the coarse-grained momentum balance at w = d).  At the setup step of a ``run``
command LIGGGHTS itself applies the end-of-step evaluation, so there the dump is exact
(``step_kind``).

The exact fix: ``in.collapse`` dumps the contact history (the shear ``s``), LIGGGHTS' overlap
(``delta``) and the per-grain torque (``tqx tqy tqz``); ``model_forces`` evaluates the Hertz /
history model with the run's materials (``read_materials``: kn, kt, gamma_n, gamma_t from
youngsModulus, poissonsRatio, coefficientRestitution as in ``global_properties.cpp``, the Coulomb
cap from coefficientFriction; meff = m1 m2/(m1 + m2), no ``fix freeze``), ``damping_forces`` gives
applied minus dumped force per contact and ``applied_contacts`` the ``(x_1, r_12, f_12)`` tuple for
``CoarseGrainer.compute``.  On the full-precision burst dumps the rebuilt forces close every free
grain's balance to 8e-12 m g (the floor of the printed numbers) and reproduce LIGGGHTS' per-atom
virial to 1e-13 (median), and the momentum balance to the differencing error (0.4 % at w = d);
on the default 6-digit dumps the grains close to ~1e-5 m g in the median, 0.4 m g at worst.
Reproduce: ``python -m slumplab.replay runs/cg-balance/a_2 --time 0.1 --out DIR`` (the table of
``analysis.balance.balance_table``) and ``pytest tests/test_momentum_balance.py``.

The approximate fallback, for dumps without the history (15-column contact dumps):
``compute stress/atom virial`` (the ``c_sa[1..6]`` columns) tallies the applied forces.  Both are
per-grain sums over the same contacts:

* pair-dump point stress ``T_i = 1/2 sum_{c ∋ i} sym(f_c (x) r_c)`` (f_c on grain 1 from grain 2,
  r_c = x_1 - x_2; each contact gives the same half to both grains), compression-positive;
* virial point stress ``-S_i`` with ``S_i`` LIGGGHTS' per-atom stress [Pa m^3]
  (xx, yy, zz, xy, xz, yz), ``-1/2 sum_c r_a f_b`` for those six components only (the upper
  triangle of the unsymmetrised tensor; ``pair_point_virial`` forms the dump's in the same way).

``damping_point_stress`` returns the virial point stress minus ``pair_point_virial`` of the
dumped forces, to be passed as ``point_stress`` to ``CoarseGrainer.compute``: the dumped part keeps the exact branch-integrated kernel, the
difference is smoothed at the grain centres.  That is exact for the integral of the stress but its
divergence is right only to second order in (branch length / kernel width) of the gross damping
stress: in the momentum balance of a collapse it leaves 1-11 % of |rho g| at w = 1-1.5 d, against
0.1-0.4 % with the rebuilt forces (docs/accuracy-cost.md).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from slumpcore import G

from .contacts import ContactFrame

__all__ = ["VIRIAL_COLUMNS", "TORQUE_COLUMNS", "has_virial", "virial_point_stress",
           "pair_point_virial", "damping_point_stress", "Materials",
           "read_materials", "run_timestep", "has_exact_inputs", "model_forces",
           "dumped_model_forces", "damping_forces", "grain_resultants", "applied_contacts",
           "step_kind"]

#: Columns of ``compute stress/atom virial`` in the grains dump: xx yy zz xy xz yz [Pa m^3].
VIRIAL_COLUMNS = ("c_sa[1]", "c_sa[2]", "c_sa[3]", "c_sa[4]", "c_sa[5]", "c_sa[6]")
_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def has_virial(grains: pd.DataFrame) -> bool:
    """True when the grains dump carries the per-atom virial columns."""
    return all(c in grains.columns for c in VIRIAL_COLUMNS)


def virial_point_stress(grains: pd.DataFrame) -> np.ndarray:
    """Compression-positive per-grain stress ``-S_i`` [Pa m^3] from the virial columns.

    LIGGGHTS tallies ``1/2 r_a f_b`` per contact and grain (``Pair::ev_tally_xyz``: xx yy zz
    ``r_x f_x`` ..., xy ``r_x f_y``, xz ``r_x f_z``, yz ``r_y f_z``) and stores only those six: the
    off-diagonal entries are the upper triangle of the *unsymmetrised* ``r (x) f``, which differs
    from ``sym(r (x) f)`` by the antisymmetric part of the tangential forces.  Here they are
    mirrored (verified: equal to the pair dump's ``1/2 sum r_a f_b`` to 7e-13 where the two
    forces agree, ``tests/test_momentum_balance.py``).

    Parameters
    ----------
    grains : pandas.DataFrame
        One frame of the grains dump with the ``VIRIAL_COLUMNS``.

    Returns
    -------
    numpy.ndarray (shape (n, 3, 3)), symmetric (upper triangle mirrored, see above).
    """
    if not has_virial(grains):
        missing = [c for c in VIRIAL_COLUMNS if c not in grains.columns]
        raise ValueError(f"grains dump lacks the per-atom virial columns {missing} "
                         "(compute stress/atom virial)")
    s = grains[list(VIRIAL_COLUMNS)].to_numpy(float)
    out = np.empty((len(s), 3, 3))
    for c, (a, b) in enumerate(_PAIRS):
        out[:, a, b] = out[:, b, a] = -s[:, c]
    return out


def pair_point_virial(ids: np.ndarray, contacts: ContactFrame, forces=None) -> np.ndarray:
    """The pair dump's per-grain ``1/2 sum_c r_a f_b`` in the convention of ``virial_point_stress``
    (upper triangle of the unsymmetrised tensor, mirrored), compression-positive [Pa m^3].

    ``forces`` (n_c, 3) replaces ``contacts.force``.  Contacts with a grain that is not in ``ids``
    raise ``ValueError``.
    """
    ids = np.asarray(ids, dtype=np.int64)
    n = ids.size
    out = np.zeros((n, 3, 3))
    if len(contacts) == 0:
        return out
    f = contacts.force if forces is None else np.asarray(forces, dtype=float)
    r = contacts.branch
    order = np.argsort(ids)
    sorted_ids = ids[order]
    for col in (contacts.id1, contacts.id2):
        pos = np.minimum(np.searchsorted(sorted_ids, col), n - 1)
        bad = sorted_ids[pos] != col
        if bad.any():
            raise ValueError(f"contact dump step {contacts.step}: grain ids "
                             f"{np.unique(col[bad])[:5].tolist()} are not in the grains frame")
        idx = order[pos]
        for a, b in _PAIRS:
            out[:, a, b] += np.bincount(idx, weights=0.5 * r[:, a] * f[:, b], minlength=n)
    for a, b in _PAIRS:
        out[:, b, a] = out[:, a, b]
    return out


def damping_point_stress(grains: pd.DataFrame, contacts: ContactFrame) -> np.ndarray:
    """The per-grain stress of the forces the contact dump gets wrong (approximate fallback).

    ``virial_point_stress(grains) - pair_point_virial(grains.id, contacts)`` [Pa m^3]: the
    applied minus the dumped forces, ``1/2 sum_c r_a (f_applied - f_dumped)_b`` with the upper
    triangle mirrored (LIGGGHTS stores no more), compression-positive, shape (n, 3, 3): pass it as
    ``point_stress`` to ``CoarseGrainer.compute`` together with the same ``contacts``.  Use
    ``applied_contacts`` instead when the dumps allow it (``has_exact_inputs``).

    (It used to subtract the symmetrised pair stress, and so also put the antisymmetric part of
    the tangential contact stress into the "damping".)
    """
    return virial_point_stress(grains) - pair_point_virial(grains["id"].to_numpy(), contacts)


# ---- the contact forces as LIGGGHTS applied them ----------------------------------------------

#: Per-grain torque columns of the grains dump [N m] (``tqx tqy tqz``).
TORQUE_COLUMNS = ("tqx", "tqy", "tqz")
_SQRT_5_6 = float(np.sqrt(5.0 / 6.0))
_INERTIA = 0.4          # nve/sphere: I = 0.4 m r^2
_CAP_TOL = 1e-6         # relative band in which a stored shear counts as sitting on the Coulomb cap
_CAP_TOL_6 = 2e-3       # the same for dumps at LIGGGHTS' default 6 digits (velocity rounding)


def _cap_tolerance(contacts: ContactFrame) -> float:
    """``_CAP_TOL_6`` when the contact dump was printed at 6 significant digits, else
    ``_CAP_TOL``."""
    f = contacts.force.ravel()[:300]
    f = f[f != 0]
    if f.size and all(float(f"{v:.6g}") == v for v in f):
        return _CAP_TOL_6
    return _CAP_TOL


@dataclass(frozen=True)
class Materials:
    """The material tables of a run (``materials_run.liggghts``), indexed by atom type (1-based).

    Attributes
    ----------
    youngs, poisson : numpy.ndarray (shape (nt + 1,))
        ``youngsModulus`` [Pa] and ``poissonsRatio`` per type (index 0 unused).
    restitution, friction : numpy.ndarray (shape (nt + 1, nt + 1))
        ``coefficientRestitution`` and ``coefficientFriction`` per type pair.
    """

    youngs: np.ndarray
    poisson: np.ndarray
    restitution: np.ndarray
    friction: np.ndarray

    @property
    def yeff(self) -> np.ndarray:
        """``1 / ((1 - nu_i^2)/Y_i + (1 - nu_j^2)/Y_j)`` (global_properties.cpp, createYeff)."""
        c = (1.0 - self.poisson ** 2) / np.where(self.youngs > 0, self.youngs, np.inf)
        with np.errstate(divide="ignore"):
            return 1.0 / (c[:, None] + c[None, :])      # index 0 (no type): inf

    @property
    def geff(self) -> np.ndarray:
        """``1 / (2 (2 - nu_i)(1 + nu_i)/Y_i + same for j)`` (createGeff)."""
        c = 2.0 * (2.0 - self.poisson) * (1.0 + self.poisson) / np.where(self.youngs > 0,
                                                                          self.youngs, np.inf)
        with np.errstate(divide="ignore"):
            return 1.0 / (c[:, None] + c[None, :])

    @property
    def beta(self) -> np.ndarray:
        """``ln e / sqrt(ln^2 e + pi^2)`` (createBetaEff; negative for e < 1)."""
        with np.errstate(divide="ignore"):
            le = np.log(np.where(self.restitution > 0, self.restitution, 1.0))
        return le / np.sqrt(le ** 2 + np.pi ** 2)


def read_materials(path: str | Path) -> Materials:
    """Parse the ``fix ... property/global`` lines of a LIGGGHTS materials file.

    Understands ``youngsModulus`` and ``poissonsRatio`` (``peratomtype``) and
    ``coefficientRestitution`` and ``coefficientFriction`` (``peratomtypepair N``, row-major);
    other properties (rolling friction) do not enter the contact force and are ignored.
    """
    vec, mat = {}, {}
    for line in Path(path).read_text().splitlines():
        tok = line.split("#", 1)[0].split()
        if len(tok) < 6 or tok[0] != "fix" or tok[3] != "property/global":
            continue
        name, kind = tok[4], tok[5]
        if kind == "peratomtype":
            vec[name] = np.array([0.0] + [float(v) for v in tok[6:]])
        elif kind == "peratomtypepair":
            nt = int(tok[6])
            vals = np.array([float(v) for v in tok[7:7 + nt * nt]])
            if vals.size != nt * nt:
                raise ValueError(f"{path}: {name} has {vals.size} values, expected {nt * nt}")
            m = np.zeros((nt + 1, nt + 1))
            m[1:, 1:] = vals.reshape(nt, nt)
            mat[name] = m
    need_v, need_m = ("youngsModulus", "poissonsRatio"), ("coefficientRestitution",
                                                          "coefficientFriction")
    lack = [n for n in need_v if n not in vec] + [n for n in need_m if n not in mat]
    if lack:
        raise ValueError(f"{path}: no {', '.join(lack)}")
    return Materials(youngs=vec["youngsModulus"], poisson=vec["poissonsRatio"],
                     restitution=mat["coefficientRestitution"],
                     friction=mat["coefficientFriction"])


def run_timestep(folder: str | Path) -> float | None:
    """The time step LIGGGHTS ran with, from ``variable dt index ...`` in the run folder's
    ``params.liggghts`` (None without it).  Prefer it to ``setup.json``'s dt, which is not rounded
    the same way: the rebuilt damping is proportional to dt, and 1e-10 of it shows in the per-grain
    balance."""
    path = Path(folder) / "params.liggghts"
    if not path.is_file():
        return None
    for line in path.read_text().splitlines():
        tok = line.split("#", 1)[0].split()
        if len(tok) >= 4 and tok[0] == "variable" and tok[1] == "dt" and tok[2] == "index":
            return float(tok[3])
    return None


def has_exact_inputs(grains: pd.DataFrame, contacts: ContactFrame) -> bool:
    """True when the dumps carry what ``damping_forces`` needs: the contact history (18-column
    contact dump) and the per-grain torque, force, mass, radius, velocities and type."""
    need = ("id", "type", "radius", "mass", "vx", "vy", "vz", "omegax", "omegay", "omegaz",
            "fx", "fy", "fz") + TORQUE_COLUMNS
    return getattr(contacts, "shear", None) is not None and all(c in grains.columns for c in need)


def _rows(grains: pd.DataFrame, ids: np.ndarray, step) -> np.ndarray:
    gid = grains["id"].to_numpy(np.int64)
    order = np.argsort(gid)
    pos = np.minimum(np.searchsorted(gid[order], ids), gid.size - 1)
    bad = gid[order][pos] != ids
    if bad.any():
        raise ValueError(f"contact dump step {step}: grain ids {np.unique(ids[bad])[:5].tolist()} "
                         "are not in the grains frame")
    return order[pos]


def _half_step(grains: pd.DataFrame, dt: float, flow_types) -> tuple[np.ndarray, np.ndarray]:
    """Half-step velocities ``v - dt f / (2 m)``, ``omega - dt T / (2 I)`` (undoing nve/sphere's
    second half kick; grains of types outside ``flow_types`` are not integrated)."""
    typ = grains["type"].to_numpy(np.int64)
    mass = grains["mass"].to_numpy(float)
    rad = grains["radius"].to_numpy(float)
    moving = np.isin(typ, np.asarray(flow_types))[:, None]
    f = grains[["fx", "fy", "fz"]].to_numpy(float)
    tq = grains[list(TORQUE_COLUMNS)].to_numpy(float)
    v = grains[["vx", "vy", "vz"]].to_numpy(float)
    w = grains[["omegax", "omegay", "omegaz"]].to_numpy(float)
    return (v - np.where(moving, 0.5 * dt * f / mass[:, None], 0.0),
            w - np.where(moving, 0.5 * dt * tq / (_INERTIA * mass * rad ** 2)[:, None], 0.0))


def model_forces(grains: pd.DataFrame, contacts: ContactFrame, materials: Materials, dt: float,
                 velocities: str = "half", flow_types=(1,), half2=None) -> np.ndarray:
    """The Hertz / tangential-history force on grain 1 of each contact, as LIGGGHTS 3.8 computes it.

    ``velocities="half"``: the force the grains felt in a regular step.  LIGGGHTS evaluates the
    pair forces after ``nve/sphere``'s first half kick, with the half-step velocities of all
    grains, ghosts included (``_half_step``), and updates the stored shear, rescaling it onto
    the Coulomb cap when the contact slides.  ``velocities="full"``: the force as
    ``compute pair/gran/local`` re-evaluates it when the dump is written, with the stored shear
    left alone and the end-of-step velocities of the grains the rank owns; a ghost grain 2
    (periodic image or another rank's grain, ``half2``) still has the half-step velocities that
    were communicated before the force evaluation.  A run's setup step applies the "full" force
    with every grain at its end-of-step velocities (``half2`` None).

    Model (normal_model_hertz.h, tangential_model_history.h, surface_model_default.h,
    pair_gran_base.h): with ``en = r / |r|`` (r = x1 - x2), ``delta = R1 + R2 - |r|``,
    ``reff = R1 R2 / (R1 + R2)``, ``meff = m1 m2 / (m1 + m2)`` (no ``fix freeze`` in these runs),
    ``kn = 4/3 Yeff sqrt(reff delta)``, ``kt = 8 Geff sqrt(reff delta)``,
    ``gamma_{n,t} = -2 sqrt(5/6) beta sqrt(S meff)`` with ``S = 2 Yeff sqrt(reff delta)`` (normal)
    or ``kt`` (tangential)::

        Fn = kn delta - gamma_n vn,             vn = (v1 - v2) . en
        vtr = vt + en x ((R1 - delta/2) w1 + (R2 - delta/2) w2)
        Ft = -kt s - gamma_t vtr                if kt |s| <= mu |Fn|
           = -kt s mu |Fn| / (kt |s|)           otherwise (no tangential damping when sliding)
        F  = Fn en + Ft

    ``s`` is the dumped history, the shear *after* the step's update: in a regular step a
    sliding contact was rescaled to ``kt |s| = mu |Fn|``, so the step slid iff the stored shear
    sits on the cap (to within ``_CAP_TOL``, or ``_CAP_TOL_6`` for a 6-digit dump).  The overlap
    is the dumped one when the dump has it (``delta``), else it comes from the positions.

    Returns
    -------
    numpy.ndarray (shape (n_c, 3)) [N].
    """
    if velocities not in ("half", "full"):
        raise ValueError(f"velocities must be 'half' or 'full', not {velocities!r}")
    if contacts.shear is None:
        raise ValueError(f"contact dump step {contacts.step} has no history columns "
                         "(compute pair/gran/local ... history)")
    nc = len(contacts)
    if nc == 0:
        return np.zeros((0, 3))
    i1, i2 = _rows(grains, contacts.id1, contacts.step), _rows(grains, contacts.id2, contacts.step)
    typ = grains["type"].to_numpy(np.int64)
    rad = grains["radius"].to_numpy(float)
    mass = grains["mass"].to_numpy(float)
    v = grains[["vx", "vy", "vz"]].to_numpy(float)
    w = grains[["omegax", "omegay", "omegaz"]].to_numpy(float)
    vh, wh = _half_step(grains, dt, flow_types) if (velocities == "half"
                                                   or half2 is not None) else (v, w)
    if velocities == "half":
        v1, w1, v2, w2 = vh[i1], wh[i1], vh[i2], wh[i2]
    else:
        v1, w1 = v[i1], w[i1]
        g2 = (np.zeros(nc, bool) if half2 is None else np.asarray(half2, bool))[:, None]
        v2, w2 = np.where(g2, vh[i2], v[i2]), np.where(g2, wh[i2], w[i2])
    r = contacts.branch
    dist = np.linalg.norm(r, axis=1)
    en = r / dist[:, None]
    r1, r2 = rad[i1], rad[i2]
    t1, t2 = typ[i1], typ[i2]
    # the dumped overlap (19-column dumps) is computed from the unrounded positions: at the
    # default 6-digit print the positions give it to a few per cent only
    delta = contacts.overlap if contacts.overlap is not None else r1 + r2 - dist
    # touching lattice neighbours (the rough base) print a rounding-level negative overlap
    if (delta < -1e-9 * (r1 + r2)).any():
        raise ValueError(f"contact dump step {contacts.step}: "
                         f"{int((delta < -1e-9 * (r1 + r2)).sum())} contacts without overlap")
    delta = np.maximum(delta, 0.0)
    reff = r1 * r2 / (r1 + r2)
    meff = mass[i1] * mass[i2] / (mass[i1] + mass[i2])
    root = np.sqrt(reff * delta)
    yeff, geff, beta = materials.yeff[t1, t2], materials.geff[t1, t2], materials.beta[t1, t2]
    kn = 4.0 / 3.0 * yeff * root
    kt = 8.0 * geff * root
    gn = -2.0 * _SQRT_5_6 * beta * np.sqrt(2.0 * yeff * root * meff)
    gt = -2.0 * _SQRT_5_6 * beta * np.sqrt(kt * meff)
    vr = v1 - v2
    vn = np.einsum("ij,ij->i", vr, en)
    fn = kn * delta - gn * vn
    wr = (r1 - 0.5 * delta)[:, None] * w1 + (r2 - 0.5 * delta)[:, None] * w2
    vtr = vr - vn[:, None] * en + np.cross(en, wr)
    s = contacts.shear
    ft_el = -kt[:, None] * s
    shear = kt * np.linalg.norm(s, axis=1)
    cap = materials.friction[t1, t2] * np.abs(fn)
    if velocities == "half":
        sliding = shear >= cap * (1.0 - _cap_tolerance(contacts))
        ft = np.where(sliding[:, None], ft_el, ft_el - gt[:, None] * vtr)
    else:
        sliding = shear > cap
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(shear > 0, cap / shear, 0.0)
        ft = np.where(sliding[:, None], ft_el * scale[:, None], ft_el - gt[:, None] * vtr)
    return fn[:, None] * en + ft


def dumped_model_forces(grains: pd.DataFrame, contacts: ContactFrame, materials: Materials,
                        dt: float, flow_types=(1,)) -> tuple[np.ndarray, np.ndarray]:
    """The model of the dumped force, ``model_forces(..., "full")``, with grain 2 of each contact
    taken as owned or as a ghost, whichever reproduces the dumped force (which grains were ghosts
    depends on the ranks' domains, which the dump does not record).  Returns the forces and the
    ghost mask."""
    own = model_forces(grains, contacts, materials, dt, "full", flow_types)
    ghost = model_forces(grains, contacts, materials, dt, "full", flow_types,
                         half2=np.ones(len(contacts), bool))
    g2 = (np.linalg.norm(ghost - contacts.force, axis=1)
          < np.linalg.norm(own - contacts.force, axis=1))
    return np.where(g2[:, None], ghost, own), g2


def damping_forces(grains: pd.DataFrame, contacts: ContactFrame, materials: Materials, dt: float,
                   kind: str = "regular", flow_types=(1,)) -> np.ndarray:
    """What the contact dump's force lacks: applied force minus dumped force, per contact [N].

    The applied force is ``model_forces(..., "half")``; the difference to the dumped force is
    mostly the viscous damping evaluated with the half-step instead of the end-of-step velocities
    (normal and tangential), plus the tangential damping of contacts whose sliding state differs
    between the step and the dump's re-evaluation.  Where the model of the dumped force
    (``dumped_model_forces``) reproduces it (to 1e-8, or 1e-4 for a 6-digit dump) the result is
    ``half - model of the dump``, in which the rounding of overlaps and velocities largely
    cancels; elsewhere (a tie of the Coulomb test in the re-evaluation) ``half - dumped``.
    ``kind="setup"`` (the first step of a ``run``, where LIGGGHTS applied the end-of-step forces
    itself) gives zeros; ``"auto"`` chooses by ``step_kind``.  Add the result to
    ``contacts.force`` (``applied_contacts``).
    """
    if kind == "auto":
        kind = step_kind(grains, contacts, materials, dt, flow_types=flow_types)
    if kind == "setup":
        return np.zeros((len(contacts), 3))
    if kind != "regular":
        raise ValueError(f"kind must be 'regular', 'setup' or 'auto', not {kind!r}")
    half = model_forces(grains, contacts, materials, dt, "half", flow_types)
    if len(contacts) == 0:
        return half
    full = dumped_model_forces(grains, contacts, materials, dt, flow_types)[0]
    tol = 1e-4 if _cap_tolerance(contacts) == _CAP_TOL_6 else 1e-8
    scale = np.maximum(np.linalg.norm(contacts.force, axis=1), 1e-300)
    ok = np.linalg.norm(full - contacts.force, axis=1) <= tol * scale
    return np.where(ok[:, None], half - full, half - contacts.force)


def grain_resultants(ids: np.ndarray, contacts: ContactFrame, forces=None) -> np.ndarray:
    """Per-grain sum of the contact forces (on grain 1 from 2, the opposite on 2) [N], shape (n, 3),
    rows in the order of ``ids``; ``forces`` defaults to ``contacts.force``."""
    ids = np.asarray(ids, dtype=np.int64)
    f = contacts.force if forces is None else np.asarray(forces, dtype=float)
    order = np.argsort(ids)
    out = np.zeros((ids.size, 3))
    for col, sign in ((contacts.id1, 1.0), (contacts.id2, -1.0)):
        pos = np.minimum(np.searchsorted(ids[order], col), ids.size - 1)
        idx = order[pos]
        for k in range(3):
            out[:, k] += sign * np.bincount(idx, weights=f[:, k], minlength=ids.size)
    return out


def step_kind(grains: pd.DataFrame, contacts: ContactFrame, materials: Materials, dt: float,
              gravity=(0.0, 0.0, -G), flow_types=(1,)) -> str:
    """``"regular"`` or ``"setup"``: which of the two force evaluations the grains felt.

    LIGGGHTS recomputes the forces at the setup of every ``run`` command with the full-step
    velocities, and a dump first written there (the first burst step of
    ``slumplab.dem.replay_burst``, step 0 of a collapse) holds those forces.  Decided by the
    per-grain balance ``f - m g - sum F`` of the flowing grains: its median is smaller with the
    dumped forces at a setup step and with the rebuilt ones at a regular step (walls, whose forces
    are not in the pair dump, affect the few grains that touch them in both cases alike).
    """
    ids = grains["id"].to_numpy(np.int64)
    flow = np.isin(grains["type"].to_numpy(np.int64), np.asarray(flow_types))
    rest = (grains[["fx", "fy", "fz"]].to_numpy(float)
            - grains["mass"].to_numpy(float)[:, None] * np.asarray(gravity, dtype=float))[flow]
    corr = damping_forces(grains, contacts, materials, dt, "regular", flow_types)
    as_dumped = np.median(np.linalg.norm(rest - grain_resultants(ids, contacts)[flow], axis=1))
    rebuilt = np.median(np.linalg.norm(
        rest - grain_resultants(ids, contacts, contacts.force + corr)[flow], axis=1))
    return "setup" if as_dumped < rebuilt else "regular"


def applied_contacts(grains: pd.DataFrame, contacts: ContactFrame, materials: Materials,
                     dt: float, kind: str = "auto", flow_types=(1,)):
    """``(x_1, r_12, f_12)`` with the forces as applied (dumped + ``damping_forces``), the tuple
    form of contacts that ``CoarseGrainer.compute`` takes."""
    f = contacts.force + damping_forces(grains, contacts, materials, dt, kind, flow_types)
    return contacts.x1, contacts.branch, f


def cg_contacts(grains: pd.DataFrame, contacts: ContactFrame | None,
                materials: Materials | None = None, dt: float | None = None):
    """The contact input of ``CoarseGrainer.compute`` with the forces as applied, where possible.

    Returns ``(contacts, point_stress, source)``: the rebuilt applied forces (``applied_contacts``,
    ``source = "exact"``) when the dumps, the materials and the run's time step allow it; else the
    dumped contacts with the virial difference at the grain centres (``damping_point_stress``,
    ``"virial"``); else the contacts as dumped (``"dumped"``, or ``"none"`` without contacts).
    """
    if contacts is None:
        return None, None, "none"
    if materials is not None and dt is not None and has_exact_inputs(grains, contacts):
        return applied_contacts(grains, contacts, materials, dt, kind="auto"), None, "exact"
    if has_virial(grains) and "id" in grains.columns:
        return contacts, damping_point_stress(grains, contacts), "virial"
    return contacts, None, "dumped"
