"""Physical constants and named fluids (SI units), defined once for the whole project."""
from __future__ import annotations

__all__ = ["G", "FLUIDS"]

#: Gravitational acceleration [m/s^2].
G = 9.81

#: Named fluids at 20 °C: density [kg/m^3], dynamic viscosity [Pa s].
FLUIDS: dict[str, dict[str, float]] = {
    "air": {"density": 1.204, "viscosity": 1.81e-5},
    "water": {"density": 998.2, "viscosity": 1.002e-3},
}
