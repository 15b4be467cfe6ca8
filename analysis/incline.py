"""Depth profiles of a steady flow down a rough incline, coarse-grained from a run folder.

A run of ``geometry: incline`` (``dem_cases/templates/in.incline``) dumps, during its steady window,
``post/grains_<step>.dump`` and ``post/contacts_<step>.dump``.  The cell is periodic in x
(down-slope) and y; z is normal to the base.  Every frame is coarse-grained with
:class:`analysis.cg.CoarseGrainer` (Gaussian kernel of width w, default one grain diameter) on an
(x, z) grid spanning the periodic length with spacing w in x (grains and contacts within one
support of either end are copied to their periodic images first, so the grid sees a periodic
medium) and ``dz`` in z.  The fields are averaged over x and then over the frames of each *time
block* (the frames are split into ``n_blocks`` consecutive blocks; consecutive frames are
correlated, blocks much less so, which is what the bootstrap in ``analysis.fit`` resamples).
Additive fields are averaged (density, volume fraction, momentum, stress tensor); the others are
derived from the averages:

* down-slope velocity ``u = <p_x> / <rho>`` and shear rate ``gamma_dot = du/dz`` (the mean
  profile's shear rate; the per-frame CG shear rate would add fluctuations to it);
* normal stress ``P = sigma_zz`` and shear stress ``tau = -sigma_xz`` (compression-positive CG
  stress: ``sigma_xz < 0`` for a flow in +x), their ratio ``mu = tau / P`` and the inertial
  number ``I = gamma_dot d / sqrt(P / rho_s)`` - the definitions of GDR MiDi (2004) for inclined
  planes; also the invariant versions ``p_mean = tr(sigma) / 3``, ``mu_inv = sqrt(J2) / p_mean``
  and ``I_inv`` with ``p_mean``.

The momentum balance of a steady, uniform layer is ``d sigma_xz/dz = -rho g sin(theta)`` and
``d sigma_zz/dz = -rho g cos(theta)`` with zero stress at the free surface, so
``mu = tau / P = tan(theta)`` at every depth: the *physical* check of a run (and of the
coarse-graining) is that the bulk mu equals tan(theta).  The bulk is the layer between ``margin``
(default 4 d) above the base and below the surface: there the kernel (support 3 w) reaches
neither the base, whose contacts with the flat floor are not in the pair dump, nor the dilute
surface.

The base level ``z_b`` is the mean top of the frozen base grains (mean centre height + mean
radius); the surface ``h`` is where phi falls to half its bulk value.  ``u(z)`` is compared with the
Bagnold profile ``u = u_b + A [H^{3/2} - (H - zeta)^{3/2}]`` (``zeta = z - z_b``, ``H = h - z_b``),
fitted by linear least squares for (u_b, A) over ``0.5 d <= zeta <= H - 1 d``.
"""
from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from slumpcore import G

from ._figures import axes_grid, save_figure
from .cg import CoarseGrainer
from .contacts import iter_contact_frames
from .io import dump_files, iter_frames, read_scene

__all__ = ["InclineProfiles", "incline_profiles", "immersed_balance", "grain_fluid_shear", "bagnold_fit", "profile_columns", "bulk_mask", "bulk_points",
           "plot_incline_profiles", "plot_incline_flow", "save_incline_figures", "read_flow",
           "derive_profile"]

_ADDITIVE = ("rho", "phi", "px", "sxx", "syy", "szz", "sxz", "sxy", "syz", "szx", "p_kinetic",
             "szz_pairdump", "sxz_pairdump")
_VIRIAL = ("c_sa[1]", "c_sa[2]", "c_sa[3]", "c_sa[4]", "c_sa[5]", "c_sa[6]")   # xx yy zz xy xz yz


@dataclass
class InclineProfiles:
    """Time-averaged depth profiles of one incline run.

    Attributes
    ----------
    profile : pandas.DataFrame
        Mean profile over all frames, one row per z (columns: see :func:`derive_profile`, plus
        ``*_std``: the standard error of the block means for phi, u, mu, I).
    blocks : pandas.DataFrame
        The same derived columns per time block (column ``block``).
    info : dict
        angle_deg, tan_theta, d, rho_s, z_base, surface, bulk limits, the bulk values
        (``mu_bulk``, ``I_bulk``, ``phi_bulk``, ``mu_inv_bulk``), ``mu_error`` =
        mu_bulk / tan(theta) - 1, the weight check, the Bagnold fit and frame counts.
    """

    profile: pd.DataFrame
    blocks: pd.DataFrame
    info: dict = field(default_factory=dict)


def profile_columns() -> list[str]:
    return ["z", "zeta_d", "rho", "phi", "u", "gamma_dot", "P", "tau", "mu", "I", "p_mean",
            "mu_inv", "I_inv", "sxx", "syy", "szz", "sxz", "p_kinetic"]


def derive_profile(z: np.ndarray, acc: dict, d: float, rho_s: float, z_base: float,
                   phi_min: float = 0.1) -> pd.DataFrame:
    """Derived depth profile from averaged additive fields ``acc`` (each an array over z)."""
    rho, phi = acc["rho"], acc["phi"]
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(rho > 0, acc["px"] / np.where(rho > 0, rho, 1.0), np.nan)
    gdot = np.gradient(u, z)
    s = np.zeros(z.shape + (3, 3))
    for (a, b), key in {(0, 0): "sxx", (1, 1): "syy", (2, 2): "szz", (0, 1): "sxy",
                        (0, 2): "sxz", (1, 2): "syz"}.items():
        s[:, a, b] = s[:, b, a] = acc[key]
    P = acc["szz"]
    tau = -acc["sxz"]
    pm = np.trace(s, axis1=1, axis2=2) / 3.0
    dev = s - pm[:, None, None] * np.eye(3)
    j2 = np.sqrt(0.5 * np.einsum("kab,kab->k", dev, dev))
    ok = (phi >= phi_min) & (P > 0) & (pm > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mu = np.where(ok, tau / np.where(ok, P, 1.0), np.nan)
        I = np.where(ok, np.abs(gdot) * d / np.sqrt(np.where(ok, P, 1.0) / rho_s), np.nan)
        mu_inv = np.where(ok, j2 / np.where(ok, pm, 1.0), np.nan)
        I_inv = np.where(ok, np.abs(gdot) * d / np.sqrt(np.where(ok, pm, 1.0) / rho_s), np.nan)
    return pd.DataFrame({"z": z, "zeta_d": (z - z_base) / d, "rho": rho, "phi": phi, "u": u,
                         "gamma_dot": gdot, "P": P, "tau": tau, "mu": mu, "I": I, "p_mean": pm,
                         "mu_inv": mu_inv, "I_inv": I_inv, "sxx": acc["sxx"], "syy": acc["syy"],
                         "szz": acc["szz"], "sxz": acc["sxz"], "p_kinetic": acc["p_kinetic"],
                         "mu_pairdump": _ratio(-acc.get("sxz_pairdump", acc["sxz"]),
                                               acc.get("szz_pairdump", acc["szz"]), ok)})


def _ratio(a: np.ndarray, b: np.ndarray, ok: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ok & (b > 0), a / np.where(b > 0, b, 1.0), np.nan)


def _surface(z: np.ndarray, phi: np.ndarray, z_base: float, d: float) -> float:
    """Height where phi falls to half its bulk (median above the base) value [m]."""
    above = z > z_base + 2 * d
    if not np.any(above):
        return float("nan")
    ref = float(np.median(phi[above & (phi > 0.3)])) if np.any(above & (phi > 0.3)) else float(
        np.max(phi[above]))
    half = 0.5 * ref
    idx = np.where(above & (phi >= half))[0]
    if idx.size == 0:
        return float("nan")
    k = idx[-1]
    if k + 1 >= z.size:
        return float(z[k])
    # linear interpolation between z[k] (phi >= half) and z[k+1] (phi < half)
    f = (phi[k] - half) / (phi[k] - phi[k + 1]) if phi[k] != phi[k + 1] else 0.0
    return float(z[k] + f * (z[k + 1] - z[k]))


def bulk_mask(z: np.ndarray, z_base: float, surface: float, d: float,
              margin_d: float = 4.0) -> tuple[np.ndarray, float, float]:
    """Points ``margin`` away from base and surface (the margin shrinks in a thin layer so that at
    least one diameter remains); returns (mask, z_lo, z_hi)."""
    margin = min(margin_d * d, max(0.5 * (surface - z_base - d), 0.0))
    lo, hi = z_base + margin, surface - margin
    return (z >= lo) & (z <= hi), lo, hi


def bagnold_fit(z: np.ndarray, u: np.ndarray, z_base: float, surface: float, d: float) -> dict:
    """Least-squares Bagnold profile ``u_b + A [H^1.5 - (H - zeta)^1.5]`` (see module docstring).

    Returns ``{"u_base", "A", "r2", "rms_rel"}``: ``r2`` is the coefficient of determination,
    ``rms_rel`` the rms residual relative to the largest fitted velocity.
    """
    H = surface - z_base
    zeta = z - z_base
    m = (zeta >= 0.5 * d) & (zeta <= H - d) & np.isfinite(u)
    if m.sum() < 3 or H <= 0:
        return {"u_base": float("nan"), "A": float("nan"), "r2": float("nan"), "rms_rel": float("nan")}
    basis = H ** 1.5 - (H - zeta[m]) ** 1.5
    X = np.column_stack([np.ones(m.sum()), basis])
    coef, *_ = np.linalg.lstsq(X, u[m], rcond=None)
    pred = X @ coef
    res = u[m] - pred
    ss_tot = float(np.sum((u[m] - u[m].mean()) ** 2))
    r2 = 1.0 - float(np.sum(res**2)) / ss_tot if ss_tot > 0 else float("nan")
    umax = float(np.max(np.abs(pred))) or 1.0
    return {"u_base": float(coef[0]), "A": float(coef[1]), "r2": r2,
            "rms_rel": float(np.sqrt(np.mean(res**2)) / umax)}


def _periodic_copies(x: np.ndarray, length: float, reach: float) -> np.ndarray:
    """Indices and shifts of the points within ``reach`` of x = 0 or x = length (their images)."""
    lo = np.where(x < reach)[0]
    hi = np.where(x > length - reach)[0]
    idx = np.concatenate([lo, hi])
    shift = np.concatenate([np.full(lo.size, length), np.full(hi.size, -length)])
    return idx, shift


def _frame_fields(cg: CoarseGrainer, gdf: pd.DataFrame, cf, length: float, reach: float,
                  rho_s: float) -> dict:
    """x-averaged additive fields (arrays over z) of one frame, periodic in x."""
    pos = gdf[["x", "y", "z"]].to_numpy(float)
    pos[:, 0] = np.mod(pos[:, 0], length)
    vel = gdf[["vx", "vy", "vz"]].to_numpy(float)
    m = gdf["mass"].to_numpy(float)
    r = gdf["radius"].to_numpy(float)
    idx, sh = _periodic_copies(pos[:, 0], length, reach)
    pimg = pos[idx].copy()
    pimg[:, 0] += sh
    P = np.vstack([pos, pimg])
    V = np.vstack([vel, vel[idx]])
    M = np.concatenate([m, m[idx]])
    R = np.concatenate([r, r[idx]])
    contacts = None
    if cf is not None and len(cf):
        x1 = cf.x1.copy()
        x1[:, 0] = np.mod(x1[:, 0], length)
        br = cf.branch                      # minimum image along the periodic x and y
        f = cf.force
        ci, cs = _periodic_copies(x1[:, 0], length, reach)
        x1i = x1[ci].copy()
        x1i[:, 0] += cs
        contacts = (np.vstack([x1, x1i]), np.vstack([br, br[ci]]), np.vstack([f, f[ci]]))
    cg.compute(P, V, M, R, contacts=contacts, density=rho_s)
    inside = (cg.grid_x >= 0) & (cg.grid_x < length)
    sig_pairdump = cg.stress[inside].mean(axis=0)
    if all(c in gdf.columns for c in _VIRIAL):
        # contact stress from the per-grain virial (forces as applied, damping included):
        # sigma = -sum_i S_i psi(r - r_i), S_i = LIGGGHTS' per-atom stress [Pa m^3]
        S = gdf[list(_VIRIAL)].to_numpy(float)
        S = np.vstack([S, S[idx]])
        sm = cg.smooth(P[:, [0, 2]], -S)[inside].mean(axis=0)
        sig_c = np.zeros(sm.shape[:1] + (3, 3))
        for c, (a, b) in enumerate(((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))):
            sig_c[:, a, b] = sig_c[:, b, a] = sm[:, c]
        sig = cg.kinetic_stress[inside].mean(axis=0) + sig_c
    else:
        sig = sig_pairdump
    out = {"rho": cg.density[inside].mean(axis=0), "phi": cg.volume_fraction[inside].mean(axis=0),
           "px": cg.momentum[inside, :, 0].mean(axis=0),
           "sxx": sig[:, 0, 0], "syy": sig[:, 1, 1], "szz": sig[:, 2, 2],
           "sxz": 0.5 * (sig[:, 0, 2] + sig[:, 2, 0]), "sxy": 0.5 * (sig[:, 0, 1] + sig[:, 1, 0]),
           "syz": 0.5 * (sig[:, 1, 2] + sig[:, 2, 1]), "szx": sig[:, 2, 0],
           "p_kinetic": np.trace(cg.kinetic_stress[inside].mean(axis=0), axis1=1, axis2=2) / 3.0,
           "szz_pairdump": sig_pairdump[:, 2, 2], "sxz_pairdump": sig_pairdump[:, 0, 2]}
    return out


def _run_params(run: Path) -> dict:
    scene = read_scene(run / "scene.yaml")
    setup = json.loads((run / "setup.json").read_text())
    inc = scene["incline"]
    return {"angle_deg": float(inc["angle_deg"]), "length": float(inc["length"]),
            "width": float(inc["width"]), "depth": float(inc["depth"]),
            "rho_s": float(scene["grains"]["density"]), "d": float(setup["d_mean"]),
            "dt": float(setup["dt"])}


def coarse_grained_frames(gfiles, prm: dict, z_top: float, width_d: float = 1.0,
                          dz_d: float = 0.25) -> tuple[np.ndarray, list[dict], float]:
    """Coarse-grain the dump frames ``gfiles`` of an incline run (module docstring): returns the
    grid heights, each frame's x-averaged additive fields (:data:`_ADDITIVE`) with ``vz_flow``
    (the flowing grains' mean normal velocity) and the mean base level z_b over the frames.  ``prm``: :func:`_run_params`; ``z_top``: the grid's top [m]."""
    d, rho_s, Lx, W = prm["d"], prm["rho_s"], prm["length"], prm["width"]
    w = width_d * d
    nx = max(int(round(Lx / w)), 4)
    gx = (np.arange(nx) + 0.5) * Lx / nx
    gz = np.arange(0.0, z_top, dz_d * d)
    cg = CoarseGrainer(gx, gz, w, kernel="gauss", thickness=W, diameter=d)
    reach = cg.support + 1.5 * d
    per_frame: list[dict] = []
    z_base_vals = []
    for gf in gfiles:
        gdf = next(iter_frames(gf), None)
        if gdf is None:
            raise ValueError(f"{gf}: an empty dump file")
        gdf = gdf.data
        cfile = gf.parent / gf.name.replace("grains_", "contacts_")
        cf = next(iter_contact_frames(cfile)) if cfile.is_file() else None
        base = gdf[gdf["type"] == 2]
        z_base_vals.append(float((base["z"] + base["radius"]).mean()))
        fields = _frame_fields(cg, gdf, cf, Lx, reach, rho_s)
        # the flowing grains' mean velocity normal to the base, d(mean z)/dt of the layer
        fields["vz_flow"] = float(gdf.loc[gdf["type"] == 1, "vz"].mean())
        per_frame.append(fields)
    return gz, per_frame, float(np.mean(z_base_vals))


def incline_profiles(run: str | Path, n_blocks: int = 5, width_d: float = 1.0, dz_d: float = 0.25,
                     margin_d: float = 4.0, max_frames: int | None = None,
                     rho_f: float = 0.0) -> InclineProfiles:
    """Coarse-grain the steady window of an incline run folder (see the module docstring).

    ``rho_f``: the density of a liquid that carries part of the weight by buoyancy (an immersed
    incline), so that the weight check compares P with the buoyant weight (rho_s - rho_f) g
    cos(theta) * integral of phi; 0 for a dry run.
    """
    run = Path(run)
    prm = _run_params(run)
    d, rho_s = prm["d"], prm["rho_s"]
    gfiles = dump_files(run / "post", "grains_")
    if max_frames:
        gfiles = gfiles[-max_frames:]
    if len(gfiles) < n_blocks:
        raise ValueError(f"{run}: {len(gfiles)} frames in post/, fewer than the {n_blocks} time blocks")
    first = next(iter_frames(gfiles[0])).data
    virial = all(c in first.columns for c in _VIRIAL)
    gz, per_frame, z_base = coarse_grained_frames(gfiles, prm, float(first["z"].max()) + 4 * width_d * d,
                                                  width_d, dz_d)

    nf = len(per_frame)
    edges = np.linspace(0, nf, n_blocks + 1).round().astype(int)
    mean_acc = {k: np.mean([f[k] for f in per_frame], axis=0) for k in _ADDITIVE}
    prof = derive_profile(gz, mean_acc, d, rho_s, z_base)
    blocks = []
    for b in range(n_blocks):
        sl = per_frame[edges[b]:edges[b + 1]]
        acc = {k: np.mean([f[k] for f in sl], axis=0) for k in _ADDITIVE}
        df = derive_profile(gz, acc, d, rho_s, z_base)
        df.insert(0, "block", b)
        blocks.append(df)
    blocks_df = pd.concat(blocks, ignore_index=True)
    for col in ("phi", "u", "mu", "I"):
        piv = blocks_df.pivot(index="z", columns="block", values=col).to_numpy()
        with warnings.catch_warnings():          # all-NaN rows above the surface
            warnings.simplefilter("ignore", RuntimeWarning)
            prof[col + "_std"] = np.nanstd(piv, axis=1, ddof=1) / math.sqrt(n_blocks)

    surface = _surface(gz, prof["phi"].to_numpy(), z_base, d)
    mask, zlo, zhi = bulk_mask(gz, z_base, surface, d, margin_d)
    tan_t = math.tan(math.radians(prm["angle_deg"]))
    bulk = prof[mask]
    mu_b = float(bulk["mu"].mean())
    # weight check: P at the bulk's bottom against rho_s g cos(theta) * integral of phi above it
    th = math.radians(prm["angle_deg"])
    above = gz >= zlo
    ph_a, z_a = prof["phi"].to_numpy()[above], gz[above]
    weight = (rho_s - rho_f) * G * math.cos(th) * float(np.sum(0.5 * (ph_a[1:] + ph_a[:-1]) * np.diff(z_a)))
    p_lo = float(np.interp(zlo, gz, prof["P"].to_numpy()))
    bag = bagnold_fit(gz, prof["u"].to_numpy(), z_base, surface, d)
    block_mu = blocks_df[np.tile(mask, n_blocks)].groupby("block")["mu"].mean().to_numpy()
    info = {
        "angle_deg": prm["angle_deg"], "tan_theta": tan_t, "d": d, "rho_s": rho_s,
        "n_frames": nf, "n_blocks": n_blocks, "kernel_width_d": width_d,
        "z_base": z_base, "surface": surface, "flow_depth_d": (surface - z_base) / d,
        "bulk_z_lo": zlo, "bulk_z_hi": zhi, "bulk_points": int(mask.sum()),
        "mu_bulk": mu_b, "mu_bulk_std": float(np.std(block_mu, ddof=1) / math.sqrt(n_blocks)),
        "mu_error": mu_b / tan_t - 1.0,
        "mu_inv_bulk": float(bulk["mu_inv"].mean()),
        "mu_pairdump_bulk": float(bulk["mu_pairdump"].mean()),
        "stress_source": "per-grain virial" if virial else "contact dump (no damping forces)",
        "I_bulk": float(bulk["I"].mean()), "I_inv_bulk": float(bulk["I_inv"].mean()),
        "phi_bulk": float(bulk["phi"].mean()),
        "u_surface": float(np.interp(surface, gz, prof["u"].to_numpy())),
        "weight_ratio": p_lo / weight if weight > 0 else float("nan"),
        "normal_velocity_m_s": float(np.mean([f["vz_flow"] for f in per_frame])),
        "bagnold": bag,
    }
    return InclineProfiles(profile=prof, blocks=blocks_df, info=info)


_COUPLING_COLUMNS = ("f_Ksl", "f_uf[1]", "f_uf[3]", "f_dragforce[1]", "f_dragforce[3]")


def grain_fluid_shear(run: str | Path, z: np.ndarray, rho_f: float,
                      max_frames: int | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    """The liquid's shares ``(tau_fluid, p_fluid)`` of the load above each height ``z`` [Pa],
    from the grains.

    The coupling's force on each grain as LIGGGHTS applies it, ``Ksl (uf_x - vx) +
    dragforce_x`` (implicit drag and the explicit forces: pressure gradient, buoyancy included,
    and viscous stress), less the grain's buoyancy along the slope ``-rho_f V g_x``, summed over
    the flowing grains whose centre is above z, per unit base area, averaged over the frames,
    with the sign of a resisting stress: ``tau_fluid(z) = -sum / A`` (positive where the liquid
    holds the grains back).  In a steady layer the contacts carry the rest:
    ``tau_c + tau_fluid = tan(theta) W_n``.  ``p_fluid(z)`` is the liquid's normal share: the
    same sum along z, less the buoyancy ``+rho_f V g cos(theta)``, with the sign of a compressive
    load (positive where the liquid pushes the grains onto the base, e.g. a dilating layer
    drawing liquid in), so that ``P = W_n + p_fluid``.  None when the dumps lack the coupling
    columns (a dry run, or an immersed run from before they were dumped).
    """
    run = Path(run)
    prm = _run_params(run)
    th = math.radians(prm["angle_deg"])
    gx, gz = G * math.sin(th), -G * math.cos(th)
    area = prm["length"] * prm["width"]
    files = dump_files(run / "post", "grains_")
    if max_frames:
        files = files[-max_frames:]
    acc = np.zeros(len(z))
    acc_n = np.zeros(len(z))
    n = 0
    for f in files:
        g = next(iter_frames(f)).data
        if not all(c in g.columns for c in _COUPLING_COLUMNS):
            return None
        fl = g[g["type"] == 1]
        vol = 4.0 / 3.0 * math.pi * fl["radius"].to_numpy() ** 3
        fx = (fl["f_Ksl"].to_numpy() * (fl["f_uf[1]"].to_numpy() - fl["vx"].to_numpy())
              + fl["f_dragforce[1]"].to_numpy() + rho_f * vol * gx)
        fz = (fl["f_Ksl"].to_numpy() * (fl["f_uf[3]"].to_numpy() - fl["vz"].to_numpy())
              + fl["f_dragforce[3]"].to_numpy() + rho_f * vol * gz)
        zi = fl["z"].to_numpy()
        order = np.argsort(zi)
        k = np.searchsorted(zi[order], z, side="right")
        for f_i, a in ((fx, acc), (fz, acc_n)):
            above = np.concatenate([np.cumsum(f_i[order][::-1])[::-1], [0.0]])   # z_j above z
            a += -above[k] / area
        n += 1
    return acc / max(n, 1), acc_n / max(n, 1)


def immersed_balance(prof: InclineProfiles, layers: pd.DataFrame, rho_f: float, eta_f: float,
                     tau_fluid: np.ndarray | None = None, p_fluid: np.ndarray | None = None) -> dict:
    """The momentum balance of an immersed incline and its viscous numbers (adds columns).

    In a closed tilted tank (the periodic cell), the down-slope force on the grains above a
    height z is their buoyant weight, phi (rho_s - rho_f) g sin(theta) per unit volume, plus the
    liquid's other forces on them; the contacts carry the rest.  So ``tau_c + tau_fluid = tan(theta)
    W_n`` at every depth of a steady layer, with ``W_n(z) = (rho_s - rho_f) g cos(theta)
    integral_z^top phi`` the buoyant normal load (which the contact pressure P carries when the
    excess pore pressure is zero) and ``tau_fluid`` the liquid's share: ``tau_fluid`` from the
    grains (:func:`grain_fluid_shear`, the forces as applied) when given, else from the fluid's
    cell layers, ``-integral_z^top f_drag`` of :func:`analysis.cfddem.fluid_layers`.  The latter
    is the drag as the fluid sees it, spread by the void-fraction kernel: over a layer a few
    kernel widths deep it smears out the transfer between upper and lower grains, so it is kept
    as a diagnostic.

    Adds to ``prof.profile`` (and the J column to ``prof.blocks``): ``J = eta_f gamma_dot / P``,
    ``tau_fluid``, ``W_n`` and ``mu_mixture = (tau + tau_fluid) / P``.  Returns the bulk means:
    ``J_bulk``, ``mu_mixture_bulk``, ``fluid_shear_share`` (tau_fluid / (tau + tau_fluid)),
    ``buoyant_load_ratio`` (P / W_n), ``balance_ratio`` ((tau + tau_fluid) / (W_n tan theta));
    with ``p_fluid`` (the liquid's normal share, :func:`grain_fluid_shear`) also
    ``normal_balance_ratio`` (P / (W_n + p_fluid)) and the column ``p_fluid``.
    """
    info, pf = prof.info, prof.profile
    z = pf["z"].to_numpy()
    th = math.radians(info["angle_deg"])
    rho_s = info["rho_s"]
    phi = np.nan_to_num(pf["phi"].to_numpy())
    # integrals from the top of the CG grid down to z (trapezoid, cumulative from above)
    def from_top(f):
        seg = 0.5 * (f[1:] + f[:-1]) * np.diff(z)
        return np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
    W_n = (rho_s - rho_f) * G * math.cos(th) * from_top(phi)
    zl, fl = layers["z"].to_numpy(), layers["f_drag"].to_numpy()
    # the drag profile is piecewise constant per cell layer: integrate it exactly from the top
    dzl = float(zl[1] - zl[0]) if len(zl) > 1 else float(2 * zl[0])
    top = zl[-1] + dzl / 2
    cum_above = np.concatenate([np.cumsum((fl * dzl)[::-1])[::-1], [0.0]])   # at layer bottoms
    bottoms = np.concatenate([zl - dzl / 2, [top]])
    tau_fluid_cells = -np.interp(z, bottoms, cum_above)
    from_grains = tau_fluid is not None
    if not from_grains:
        tau_fluid = tau_fluid_cells
    P, tau, gdot = pf["P"].to_numpy(), pf["tau"].to_numpy(), pf["gamma_dot"].to_numpy()
    ok = (P > 0) & np.isfinite(pf["mu"].to_numpy())
    with np.errstate(invalid="ignore", divide="ignore"):
        pf["J"] = np.where(ok, eta_f * np.abs(gdot) / np.where(ok, P, 1.0), np.nan)
        pf["tau_fluid"] = tau_fluid
        pf["tau_fluid_cells"] = tau_fluid_cells
        if p_fluid is not None:
            pf["p_fluid"] = p_fluid
        pf["W_n"] = W_n
        pf["mu_mixture"] = np.where(ok, (tau + tau_fluid) / np.where(ok, P, 1.0), np.nan)
        bl = prof.blocks
        okb = bl["P"].to_numpy() > 0
        bl["J"] = np.where(okb, eta_f * np.abs(bl["gamma_dot"].to_numpy()) / np.where(okb, bl["P"], 1.0),
                           np.nan)
    mask = (z >= info["bulk_z_lo"]) & (z <= info["bulk_z_hi"]) & ok
    b = pf[mask]
    out = {"J_bulk": float(b["J"].mean()), "mu_mixture_bulk": float(b["mu_mixture"].mean()),
           "fluid_shear_share": float((b["tau_fluid"] / (b["tau"] + b["tau_fluid"])).mean()),
           "buoyant_load_ratio": float((b["P"] / b["W_n"]).mean()),
           "balance_ratio": float(((b["tau"] + b["tau_fluid"]) / (b["W_n"] * math.tan(th))).mean()),
           "stokes_bulk": float((rho_s * np.abs(b["gamma_dot"]) * info["d"] ** 2 / eta_f).mean()),
           **({} if p_fluid is None else {"normal_balance_ratio": float(
               (b["P"] / (b["W_n"] + b["p_fluid"])).mean())}),
           "fluid_share_source": "grains (coupling forces as applied)" if from_grains
           else "fluid cell layers (kernel-spread drag)"}
    info.update(out)
    return out


def bulk_points(prof: InclineProfiles, spacing_d: float = 1.0, invariant: bool = False) -> dict:
    """Per-block (I, mu, phi) at bulk depths ``spacing_d`` apart: arrays of shape (n_blocks, n_z).

    ``invariant``: mu and I from the invariants (``mu_inv = sqrt(J2) / p_mean``, ``I_inv`` with
    ``p_mean``: the form a tensorial continuum model uses) instead of the plane's
    ``-sigma_xz / sigma_zz`` and ``sigma_zz``.
    """
    info = prof.info
    d = info["d"]
    z = prof.profile["z"].to_numpy()
    mask = (z >= info["bulk_z_lo"]) & (z <= info["bulk_z_hi"])
    zs = z[mask]
    if zs.size == 0:
        raise ValueError("no bulk points")
    step = max(int(round(spacing_d * d / (zs[1] - zs[0]))) if zs.size > 1 else 1, 1)
    pick = zs[::step]
    out = {}
    cols = {"I": "I_inv", "mu": "mu_inv", "phi": "phi"} if invariant else \
        {"I": "I", "mu": "mu", "phi": "phi"}
    for key, col in cols.items():
        if col not in prof.blocks.columns:
            raise ValueError(f"the time-block profiles have no column {col!r}")
        piv = prof.blocks.pivot(index="z", columns="block", values=col)
        out[key] = piv.loc[pick].to_numpy().T
    out["z"] = pick
    return out


def plot_incline_profiles(prof: InclineProfiles, axes=None, title: str = ""):
    """Depth profiles of a steady incline run: phi, u (with the Bagnold fit), gamma_dot, P and
    tau, mu, I against (z - z_base) / d, the bulk shaded.

    Parameters
    ----------
    prof : InclineProfiles
        From :func:`incline_profiles` (or read back from a run folder).
    axes : sequence of 6 matplotlib Axes sharing y, optional
        Default: a new 16 x 4.2 in figure of 6 panels.
    title : str
        Prefix of the figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, grid = axes_grid(axes, 1, 6, (16, 4.2), "plot_incline_profiles", sharey=True)
    ax = grid[0]
    p, info = prof.profile, prof.info
    d, zb = info["d"], info["z_base"]
    zeta = p["zeta_d"].to_numpy()
    m = p["phi"].to_numpy() > 0.05
    ax[0].plot(p["phi"][m], zeta[m]); ax[0].set_xlabel("phi")
    ax[1].plot(p["u"][m], zeta[m], label="CG")
    bag = info["bagnold"]
    if np.isfinite(bag["A"]):
        H = info["surface"] - zb
        zz = np.clip(p["z"].to_numpy() - zb, 0, H)
        ax[1].plot(bag["u_base"] + bag["A"] * (H ** 1.5 - (H - zz) ** 1.5), zeta, "--",
                   label=f"Bagnold, R2 = {bag['r2']:.3f}")
    ax[1].set_xlabel("u [m/s]"); ax[1].legend(fontsize=7)
    ax[2].plot(p["gamma_dot"][m], zeta[m]); ax[2].set_xlabel("gamma_dot [1/s]")
    ax[3].plot(p["P"][m], zeta[m], label="P = s_zz"); ax[3].plot(p["tau"][m], zeta[m], label="tau = -s_xz")
    ax[3].set_xlabel("stress [Pa]"); ax[3].legend(fontsize=7)
    ax[4].plot(p["mu"][m], zeta[m], label="tau/P"); ax[4].plot(p["mu_inv"][m], zeta[m], ":", label="|tau|/p")
    ax[4].axvline(info["tan_theta"], color="k", lw=0.8, label="tan theta")
    ax[4].set_xlim(0, 1.0); ax[4].set_xlabel("mu"); ax[4].legend(fontsize=7)
    ax[5].plot(p["I"][m], zeta[m]); ax[5].set_xlabel("I"); ax[5].set_xlim(0, None)
    for a in ax:
        a.axhspan((info["bulk_z_lo"] - zb) / d, (info["bulk_z_hi"] - zb) / d, color="0.9", zorder=0)
    ax[0].set_ylabel("(z - z_base) / d")
    fig.suptitle(f"{title}  theta = {info['angle_deg']:g} deg: bulk mu = {info['mu_bulk']:.4f}, "
                 f"tan theta = {info['tan_theta']:.4f} ({100 * info['mu_error']:+.1f} %), "
                 f"I = {info['I_bulk']:.3f}, phi = {info['phi_bulk']:.3f}  (grey: bulk)")
    return fig


def plot_incline_flow(flow: pd.DataFrame, axes=None, title: str = ""):
    """Mean down-slope velocity [m/s] and kinetic energy [J] against the time after the tilt [s]
    (the table of :func:`read_flow`); ``axes``: two Axes (default: a new 9 x 3.5 in figure).
    Returns the Figure."""
    fig, grid = axes_grid(axes, 1, 2, (9, 3.5), "plot_incline_flow")
    ax = grid[0]
    ax[0].plot(flow["t"], flow["vx_mean"]); ax[0].set_xlabel("t after tilt [s]")
    ax[0].set_ylabel("mean down-slope velocity [m/s]")
    ax[1].semilogy(flow["t"], flow["ke_trans"]); ax[1].set_xlabel("t after tilt [s]")
    ax[1].set_ylabel("kinetic energy [J]")
    fig.suptitle(title)
    return fig


def save_incline_figures(prof: InclineProfiles, folder: str | Path, flow: pd.DataFrame | None = None,
                         title: str = "") -> list[Path]:
    """Write ``incline_profiles.png`` and, given a non-empty flow table, ``incline_flow.png``
    into ``folder`` (a run folder); the figures are closed.  Returns the files written."""
    folder = Path(folder)
    files = [save_figure(lambda: plot_incline_profiles(prof, title=title), folder / "incline_profiles.png")]
    if flow is not None and len(flow):
        files.append(save_figure(lambda: plot_incline_flow(flow, title=title), folder / "incline_flow.png"))
    return files


def read_flow(path: str | Path) -> pd.DataFrame:
    """The flow time series written by ``in.incline`` (t from the tilt, ke_trans, ke_rot, vx_mean)."""
    return pd.read_csv(path, sep=r"\s+", comment="#", header=None,
                       names=["t", "ke_trans", "ke_rot", "vx_mean"])
