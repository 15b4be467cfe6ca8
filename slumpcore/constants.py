"""Physical constants and named fluids (SI units), defined once for the whole project."""
from __future__ import annotations

__all__ = ["G", "FLUIDS", "BASAL_PROBES_OVER_L0"]

#: Gravitational acceleration [m/s^2].
G = 9.81

#: Named fluids at 20 °C: density [kg/m^3], dynamic viscosity [Pa s].
FLUIDS: dict[str, dict[str, float]] = {
    "air": {"density": 1.204, "viscosity": 1.81e-5},
    "water": {"density": 998.2, "viscosity": 1.002e-3},
}

#: The basal pore-pressure probes of Rondon et al. 2011, 1, 2, 3 and 4.5 cm from the back wall of
#: their L0 = 6 cm column, as fractions of L0: every engine of a submerged collapse samples there
#: (issue 14, item 3; issue 13)
BASAL_PROBES_OVER_L0 = (1 / 6, 2 / 6, 3 / 6, 4.5 / 6)
