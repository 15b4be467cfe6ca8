"""Physics formulas shared by the planner, the engines, the analysis and the studies (SI units).

Each is defined here once; the callers import it.  Sources are given per function.
"""
from __future__ import annotations

import math

from .constants import BASAL_PROBES_OVER_L0, G

__all__ = ["schiller_naumann_drag", "terminal_velocity", "stokes_settling_speed",
           "carman_kozeny_permeability", "ergun_gradient", "di_felice_voidage_exponent",
           "di_felice_drag_coefficient", "beetstra_drag_coefficient", "drag_blend_weight",
           "stokes_number", "fall_time",
           "drain_time", "rayleigh_time", "basal_probes_x"]


def schiller_naumann_drag(d: float, u: float, rho_f: float, eta: float) -> float:
    """Drag force [N] on a sphere of diameter ``d`` moving at ``u`` through still fluid.

    C_D = 24/Re (1 + 0.15 Re^0.687) (Schiller & Naumann 1933) up to Re = 1000, where it meets
    Newton's C_D = 0.44 to 0.5 %; Newton's constant beyond.
    """
    re = rho_f * u * d / eta
    cd = 24.0 / re * (1.0 + 0.15 * re**0.687) if re < 1000 else 0.44
    return 0.5 * cd * rho_f * u * u * math.pi * d * d / 4.0


def terminal_velocity(d: float, rho_s: float, rho_f: float, eta: float, g: float = G) -> float:
    """Settling velocity [m/s] of one sphere: Schiller-Naumann drag = buoyant weight (bisection)."""
    w = math.pi / 6 * d**3 * (rho_s - rho_f) * g
    lo, hi = 0.0, 1e3
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if schiller_naumann_drag(d, mid, rho_f, eta) < w else (lo, mid)
    return 0.5 * (lo + hi)


def stokes_settling_speed(d: float, rho_s: float, rho_f: float, eta: float, g: float = G) -> float:
    """Stokes settling speed V_St = (rho_s - rho_f) g d^2 / (18 eta) [m/s] (Re << 1)."""
    return (rho_s - rho_f) * g * d * d / (18.0 * eta)


def carman_kozeny_permeability(d: float, phi: float) -> float:
    """Permeability k = d^2 eps^3 / (180 (1 - eps)^2) [m^2] of a bed of spheres at volume
    fraction ``phi`` (eps = 1 - phi; Carman 1937)."""
    eps = 1.0 - phi
    return d * d * eps**3 / (180.0 * (1.0 - eps) ** 2)


def ergun_gradient(eps: float, us: float, d: float, rho_f: float, eta: float) -> float:
    """Ergun (1952) frictional pressure gradient -dP/dz [Pa/m] at superficial velocity ``us``."""
    return (150 * eta * (1 - eps) ** 2 * us / (eps**3 * d * d)
            + 1.75 * rho_f * (1 - eps) * us * us / (eps**3 * d))


def di_felice_voidage_exponent(re: float) -> float:
    """Exponent chi of Di Felice's voidage function eps^(-chi) at the superficial particle
    Reynolds number ``re`` = rho_f d U / eta: chi = 3.7 - 0.65 exp(-(1.5 - log10 re)^2 / 2)
    (Di Felice 1994, Int. J. Multiphase Flow 20, 153); 3.7 at low and high re, its
    minimum 3.05 at re = 10^1.5."""
    if re <= 0.0:
        return 3.7
    return 3.7 - 0.65 * math.exp(-0.5 * (1.5 - math.log10(re)) ** 2)


def di_felice_drag_coefficient(eps: float, u_slip: float, d: float, rho_f: float,
                               eta: float) -> float:
    """Drag coefficient beta [kg/s] of one grain, F = beta (u_f - v), from Di Felice (1994).

    The paper writes the force on a grain in a suspension of void fraction ``eps`` with the
    superficial slip velocity U = eps |u_f - v|:  f = f0 eps^(-chi), f0 = C_D0 (rho_f U^2 / 2)
    (pi d^2 / 4), C_D0 = (0.63 + 4.8 / sqrt(Re))^2 (Dallavalle) with Re = rho_f d U / eta, chi of
    :func:`di_felice_voidage_exponent`.  ``u_slip`` is the interstitial slip |u_f - v| [m/s];
    beta = f / |u_f - v|.  Written with Re -> 0 kept finite:
    beta = (pi / 8) eta d eps^(1 - chi) (0.63 sqrt(Re) + 4.8)^2.
    """
    us = eps * u_slip                                  # superficial slip
    re = rho_f * d * us / eta
    chi = di_felice_voidage_exponent(re)
    if us > 0.0:
        cd0 = (0.63 + 4.8 / math.sqrt(re)) ** 2
        f = cd0 * 0.5 * rho_f * us * us * math.pi * d * d / 4.0 * eps ** (-chi)
        return f / u_slip
    return math.pi / 8.0 * eta * d * eps ** (1.0 - chi) * 4.8**2


def beetstra_drag_coefficient(eps: float, u_slip: float, d: float, rho_f: float,
                              eta: float) -> float:
    """Drag coefficient beta [kg/s] of one grain from Beetstra, van der Hoef & Kuipers (2007,
    AIChE J. 53, 489): beta = 3 pi eta d eps F(phi, Re), F = 10 phi/eps^2 + eps^2 (1 + 1.5
    phi^1/2) + its Re term, Re = rho_f d eps |u_f - v| / eta (the solver's dragModels/Beetstra)."""
    phi = 1.0 - eps
    re = max(eps * rho_f * u_slip * d / eta, 1e-12)
    e2 = eps * eps
    f = (10.0 * phi / e2 + e2 * (1.0 + 1.5 * math.sqrt(phi))
         + 0.413 * re / (24.0 * e2) * (1.0 / eps + 3.0 * eps * phi + 8.4 * re**-0.343)
         / (1.0 + 10.0 ** (3.0 * phi) * re ** (-0.5 * (1.0 + 4.0 * phi))))
    return 3.0 * math.pi * eta * d * eps * f


def drag_blend_weight(phi: float, phi_low: float = 0.50, phi_high: float = 0.55) -> float:
    """Beetstra's weight w in the Di Felice-Beetstra drag, beta = (1 - w) beta_DiFelice +
    w beta_Beetstra: the smooth step w = 3 s^2 - 2 s^3, s = (phi - phi_low)/(phi_high - phi_low)
    clipped to [0, 1] (docs/validation-cfddem.md; the solver's dragModels/DiFeliceBeetstra)."""
    s = min(max((phi - phi_low) / (phi_high - phi_low), 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def stokes_number(d: float, rho_s: float, rho_f: float, eta: float, g: float = G) -> float:
    """St = sqrt(rho_s (rho_s - rho_f) g d^3) / (18 sqrt(2) eta) of Courrech du Pont, Gondret,
    Perrin & Rabaud (2003, PRL 90 044301): grain inertia over viscous drag in an avalanche."""
    return math.sqrt(rho_s * (rho_s - rho_f) * g * d**3) / (18.0 * math.sqrt(2.0) * eta)


def fall_time(H: float, g: float = G) -> float:
    """Free-fall time scale sqrt(H / g) [s] of a column of height ``H`` (pass the reduced
    gravity g (rho_s - rho_f) / rho_s for the buoyant fall)."""
    return math.sqrt(H / g)


def drain_time(eta: float, H: float, k: float, rho_s: float, rho_f: float, g: float = G) -> float:
    """Darcy drainage time eta H / (k (rho_s - rho_f) g) [s]: the time the pore fluid needs to
    leave a pile of height ``H`` and permeability ``k`` under the grains' buoyant weight
    (Iverson 1997; Rondon et al. 2011)."""
    return eta * H / (k * (rho_s - rho_f) * g)


def rayleigh_time(r: float, rho: float, E: float, nu: float) -> float:
    """Rayleigh time [s] of a grain of radius ``r``: the time a shear (Rayleigh) wave takes to
    cross it, t_R = pi r sqrt(rho / G_s) / (0.1631 nu + 0.8766), G_s = E / (2 (1 + nu)); the
    usual DEM time-step scale (Li, Xu & Thornton 2005).  Used by the engines' time step and by
    the scene's output-interval check."""
    return math.pi * r * math.sqrt(rho / (E / (2 * (1 + nu)))) / (0.1631 * nu + 0.8766)


def basal_probes_x(L0: float) -> tuple:
    """The basal pore-pressure probes of a column of length ``L0`` [m] from its back wall:
    Rondon et al. 2011's 1, 2, 3 and 4.5 cm of their 6 cm column, scaled with L0
    (``slumpcore.constants.BASAL_PROBES_OVER_L0``); every submerged engine samples there."""
    return tuple(round(f * L0, 12) for f in BASAL_PROBES_OVER_L0)
