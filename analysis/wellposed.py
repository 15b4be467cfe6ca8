"""Where plain mu(I) is well posed (Barker, Schaeffer, Bohorquez & Gray 2015, JFM 779 794).

For incompressible mu(I) in two dimensions, linear stability of the equations at short wavelength
holds where

    C(I) = 4 nu^2 - 4 nu + mu^2 (1 - nu/2)^2 < 0,     nu = I mu'(I) / mu(I),

with mu(I) = mu_s + (mu_2 - mu_s) I / (I + I0) and I mu'(I) = (mu_2 - mu_s) I I0 / (I + I0)^2.
Outside this window (very low I, where the flow creeps and the friction is almost rate
independent, and very high I) small disturbances grow without bound, the faster the shorter their
wavelength, so numerical solutions of the continuum equations do not converge with the mesh.
``well_posed_window`` returns the bounds of the window; the check for the Jop et al. (2006)
glass-bead set (mu_s 0.382, mu_2 0.643, I0 0.279: about 0.0194 < I < 0.85) is in the tests.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from .closures import mu_of_I

__all__ = ["barker_criterion", "well_posed_window", "is_well_posed"]


def barker_criterion(I, mu_s: float, mu_2: float, I0: float):
    """C(I) of Barker et al. 2015 (negative: well posed).

    Parameters
    ----------
    I : array_like
        Inertial number(s), > 0.
    mu_s, mu_2, I0 : float
        mu(I) parameters.

    Returns
    -------
    numpy.ndarray or float
    """
    I = np.asarray(I, dtype=float)
    mu = mu_of_I(I, mu_s, mu_2, I0)
    nu = (mu_2 - mu_s) * I * I0 / (I + I0) ** 2 / mu
    return 4.0 * nu ** 2 - 4.0 * nu + mu ** 2 * (1.0 - 0.5 * nu) ** 2


def well_posed_window(mu_s: float, mu_2: float, I0: float) -> tuple[float, float]:
    """``(I_lo, I_hi)``: plain mu(I) is well posed for I_lo < I < I_hi.

    Returns ``(nan, nan)`` when it is nowhere well posed (e.g. mu_2 - mu_s too small).
    """
    if not (0 <= mu_s < mu_2 and I0 > 0):
        raise ValueError(f"need 0 <= mu_s < mu_2 and I0 > 0 (got {mu_s}, {mu_2}, {I0})")
    logI = np.linspace(np.log(I0) - 16.0, np.log(I0) + 16.0, 4001)
    c = barker_criterion(np.exp(logI), mu_s, mu_2, I0)
    neg = np.flatnonzero(c < 0)
    if neg.size == 0:
        return float("nan"), float("nan")
    f = lambda x: float(barker_criterion(np.exp(x), mu_s, mu_2, I0))  # noqa: E731
    i, j = neg[0], neg[-1]
    lo = brentq(f, logI[i - 1], logI[i]) if i > 0 else logI[0]
    hi = brentq(f, logI[j], logI[j + 1]) if j < logI.size - 1 else logI[-1]
    return float(np.exp(lo)), float(np.exp(hi))


def is_well_posed(I, mu_s: float, mu_2: float, I0: float):
    """Boolean mask: True where C(I) < 0 (NaN I gives False)."""
    I = np.asarray(I, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.where(np.isfinite(I) & (I > 0), barker_criterion(np.where(I > 0, I, 1.0),
                                                                   mu_s, mu_2, I0) < 0, False)
