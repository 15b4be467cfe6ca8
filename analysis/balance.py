"""The coarse-grained momentum balance of a DEM run, and what it leaves unbalanced.

For grains moved by velocity Verlet (LIGGGHTS' ``nve/sphere``) the velocity change over two steps
is exactly ``m (v_{n+1} - v_{n-1}) = dt (f_{n-1} + 2 f_n + f_{n+1}) / 2``: the momentum balance
that the grains satisfy to round-off is the one with the force averaged over the three steps with
weights (1/4, 1/2, 1/4).  Coarse-grained (compression-positive stress, see ``analysis.cg``)::

    R = [p(t+dt) - p(t-dt)] / (2 dt) + div(M) + <div(sigma_c)> - <rho> g - <t_wall>

with ``p`` the momentum density, ``M = sum_i m_i v_i v_i psi = sigma_k + rho V V`` (the kinetic
stress plus the advective flux) at the middle step, ``sigma_c`` the contact stress (divergence over
its branch index b: ``d sigma_ab / d x_b``) and ``<.>`` the (1/4, 1/2, 1/4) average.  Divergences
are second-order finite differences on the grid.  The fields are averaged over the slab
thickness, so frictional side walls act as a body force everywhere: the balance is meant for
periodic slabs.  Away from walls and frozen grains
(``t_wall = 0``) R vanishes up to (i) the finite differences, (ii) the branch quadrature, (iii) the
O(dt^2) motion of the kernel centres between steps and (iv) the contact forces themselves: the
contact dump's forces are LIGGGHTS' re-evaluation with the end-of-step velocities, not the forces
the grains felt (``analysis.stress``).  With the run's materials and dumps that carry the contact
history and the per-grain torque, ``analysis.stress.applied_contacts`` rebuilds the applied
forces exactly and the contact stress is built from them (``damping="exact"``); otherwise the
difference is put back approximately at the grain centres from the per-grain virial
(``damping="virial"``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import pandas as pd

from slumpcore import G

from .cg import CoarseGrainer
from .contacts import ContactFrame
from .stress import Materials, applied_contacts, damping_point_stress, has_exact_inputs

__all__ = ["BalanceResult", "momentum_residual"]

_WEIGHTS = (0.25, 0.5, 0.25)


@dataclass
class BalanceResult:
    """Fields of the momentum balance on the grid (all shape (nx, nz, 3), [N/m^3]).

    Attributes
    ----------
    residual : R (see the module docstring).
    rate : ``dp/dt + div(M)``: the inertia of the coarse-grained flow.
    contact : ``-<div(sigma_c)>``: the contact force density.
    gravity : ``<rho> g``.
    phi : volume fraction at the middle step (shape (nx, nz)).
    support : kernel support radius [m].
    damping : how the contact forces were corrected: "none", "virial" or "exact".
    """

    residual: np.ndarray
    rate: np.ndarray
    contact: np.ndarray
    gravity: np.ndarray
    phi: np.ndarray
    support: float
    damping: str = "none"

    def relative_rms(self, mask: np.ndarray) -> float:
        """RMS of the in-plane (x, z) residual over ``mask``, divided by the RMS of ``|rho g|``."""
        r = self.residual[mask][:, [0, 2]]
        g = self.gravity[mask][:, [0, 2]]
        return float(np.sqrt(np.mean(np.sum(r ** 2, axis=1)) / np.mean(np.sum(g ** 2, axis=1))))


def _div(t: np.ndarray, gx: np.ndarray, gz: np.ndarray) -> np.ndarray:
    """``d t_ab / d x_b`` for a (nx, nz, 3, 3) field that does not depend on y."""
    return np.gradient(t[..., :, 0], gx, axis=0) + np.gradient(t[..., :, 2], gz, axis=1)


def momentum_residual(grains: Sequence[pd.DataFrame], contacts: Sequence[ContactFrame],
                      dt: float, make_cg: Callable[[], CoarseGrainer],
                      gravity: Sequence[float] = (0.0, 0.0, -G),
                      damping: bool | str = True,
                      materials: Materials | None = None) -> BalanceResult:
    """Momentum balance at the middle of three consecutive steps.

    Parameters
    ----------
    grains : three DataFrames
        Grains dumps of steps n-1, n, n+1 (columns x y z vx vy vz mass radius id, and the per-atom
        virial of ``analysis.stress`` when ``damping``), printed at full precision.
    contacts : three ContactFrame
        Contact dumps of the same steps.
    dt : float
        Time step [s].
    make_cg : callable
        Returns a fresh ``CoarseGrainer`` on the grid of the balance (uniform spacing well below
        the kernel width: the divergences are finite differences).
    gravity : 3 floats
        [m/s^2].
    damping : bool or str
        ``"exact"``: contact forces as applied (``analysis.stress.applied_contacts``; needs
        ``materials`` and dumps with the contact history and the torque columns; each frame's
        step kind, regular or run setup, is detected).  ``"virial"``: the dumped forces plus the
        per-grain virial difference smoothed at the grain centres (``damping_point_stress``).
        ``True``: "exact" when possible, else "virial".  ``False`` / ``"none"``: the dumped
        forces as they are.
    materials : analysis.stress.Materials, optional
        The run's materials (``analysis.stress.read_materials``), for "exact".

    Returns
    -------
    BalanceResult
    """
    if len(grains) != 3 or len(contacts) != 3:
        raise ValueError("the balance needs three consecutive steps of grains and contacts")
    g = np.asarray(gravity, dtype=float)
    exact_ok = materials is not None and all(has_exact_inputs(df, cf)
                                             for df, cf in zip(grains, contacts))
    if damping is True:
        damping = "exact" if exact_ok else "virial"
    elif damping is False:
        damping = "none"
    if damping not in ("none", "virial", "exact"):
        raise ValueError(f"damping must be a bool, 'none', 'virial' or 'exact'; got {damping!r}")
    if damping == "exact" and not exact_ok:
        raise ValueError("damping='exact' needs materials and dumps with the contact history "
                         "(18-column contact dump) and the torque columns tqx tqy tqz")
    cgs = []
    for df, cf in zip(grains, contacts):
        cg = make_cg()
        point = None
        if damping == "exact":
            cf = applied_contacts(df, cf, materials, dt, kind="auto")
        elif damping == "virial":
            point = damping_point_stress(df, cf)
        cg.compute(df[["x", "y", "z"]].to_numpy(float), df[["vx", "vy", "vz"]].to_numpy(float),
                   df["mass"].to_numpy(float), df["radius"].to_numpy(float), contacts=cf,
                   point_stress=point)
        cgs.append(cg)
    gx, gz = cgs[1].grid_x, cgs[1].grid_z
    mid = cgs[1]
    flux = np.nan_to_num(mid.kinetic_stress + mid.density[..., None, None]
                         * mid.velocity[..., :, None] * mid.velocity[..., None, :])
    rate = (cgs[2].momentum - cgs[0].momentum) / (2.0 * dt) + _div(flux, gx, gz)
    contact = -sum(wk * _div(c.contact_stress, gx, gz) for wk, c in zip(_WEIGHTS, cgs))
    grav = sum(wk * c.density for wk, c in zip(_WEIGHTS, cgs))[..., None] * g
    return BalanceResult(residual=rate - contact - grav, rate=rate, contact=contact, gravity=grav,
                         phi=mid.volume_fraction, support=mid.support, damping=damping)


def balance_table(post, dt: float, diameter: float, thickness: float, lx: float, lz: float,
                  widths=(1.0, 1.5, 2.0), kernel: str = "lucy") -> "pd.DataFrame":
    """Relative RMS residual of the balance of a burst folder (``slumplab.dem.replay_burst``).

    One row per kernel width (in d) and damping option ("none": the dumped contact forces;
    "virial": plus the per-grain virial difference at the grain centres; "exact": the applied
    forces rebuilt by ``analysis.stress``, when the run folder's ``materials_run.liggghts`` and the
    dumps allow it), over the interior (phi > 0.3, one support plus d/2 away from the frozen base
    grains and from the end walls).  Grid spacing w/8.
    """
    from pathlib import Path

    from .contacts import read_contact_frame
    from .io import dump_files, iter_frames
    from .stress import read_materials, run_timestep
    post = Path(post)
    files = dump_files(post, "burst_grains_")
    if len(files) != 3:
        raise ValueError(f"{post}: expected 3 burst_grains_*.dump files, found {len(files)}")
    grains = [next(iter_frames(f)).data for f in files]
    contacts = [read_contact_frame(f.parent / f.name.replace("grains", "contacts")) for f in files]
    mat_file = post.parent / "materials_run.liggghts"
    materials = read_materials(mat_file) if mat_file.is_file() else None
    dt = run_timestep(post.parent) or dt          # the value LIGGGHTS used (the damping is ∝ dt)
    options = ["none", "virial"]
    if materials is not None and all(has_exact_inputs(df, cf) for df, cf in zip(grains, contacts)):
        options.append("exact")
    mid = grains[1]
    z_base = float(mid.loc[mid["type"] != 1, "z"].max()) if (mid["type"] != 1).any() else 0.0
    rows = []
    for wd in widths:
        w = wd * diameter
        h = w / 8
        # the grid covers the grains (and the walls' exclusion band), not the empty domain
        x_hi = min(lx, float(mid["x"].max()) + 2 * diameter)
        z_hi = min(lz, float(mid["z"].max()) + 2 * diameter)
        gx, gz = np.arange(0.0, x_hi, h) + h / 2, np.arange(0.0, z_hi, h) + h / 2
        X, Z = np.meshgrid(gx, gz, indexing="ij")
        for damping in options:
            b = momentum_residual(grains, contacts, dt, lambda: CoarseGrainer(
                gx, gz, w, kernel=kernel, thickness=thickness, diameter=diameter),
                damping=damping, materials=materials)
            s = b.support
            m = (b.phi > 0.3) & (Z > z_base + diameter / 2 + s) & (X > s) & (X < lx - s)
            rows.append({"width_d": wd, "kernel": kernel, "damping": damping,
                         "n_points": int(m.sum()), "relative_rms_residual": b.relative_rms(m)})
    return pd.DataFrame(rows)
