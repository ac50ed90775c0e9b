"""Parameter validation, in one place.

Every public entry point of :mod:`incipient` passes its physical and numerical parameters
through these checks before computing anything, so that bad input gives a
:class:`ValueError` that names the parameter and its allowed range, never a NaN.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "check_shape",
    "check_alpha",
    "check_positive",
    "check_range",
    "check_densities",
    "check_int",
    "check_choice",
]


def _finite(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if arr.size == 0:
        raise ValueError(f"{name} must not be empty")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or infinity), got {value!r}")
    return arr


def _scalar_or_array(arr: np.ndarray):
    # a float for scalar input, the array otherwise
    return float(arr) if arr.ndim == 0 else arr


def check_shape(f):
    """Aspect ratio f = b/a of the ellipsoid of revolution; allowed range 0 < f <= 1."""
    arr = _finite("f", f)
    if np.any(arr <= 0.0) or np.any(arr > 1.0):
        raise ValueError(f"f (aspect ratio b/a) must be in (0, 1], got {f!r}")
    return _scalar_or_array(arr)


def check_alpha(alpha_deg):
    """Inclination of the major axis in degrees; allowed range -90 <= alpha_deg <= 90."""
    arr = _finite("alpha_deg", alpha_deg)
    if np.any(np.abs(arr) > 90.0):
        raise ValueError(f"alpha_deg (inclination, degrees) must be in [-90, 90], got {alpha_deg!r}")
    return _scalar_or_array(arr)


def check_positive(name: str, value, unit: str = ""):
    """A strictly positive, finite quantity (a size, a density, a viscosity...)."""
    arr = _finite(name, value)
    if np.any(arr <= 0.0):
        u = f" {unit}" if unit else ""
        raise ValueError(f"{name} must be > 0{u} (range (0, inf)), got {value!r}")
    return _scalar_or_array(arr)


def check_range(name: str, value, lo: float, hi: float, *, lo_open=False, hi_open=False):
    """A finite quantity inside [lo, hi] (ends open where asked)."""
    arr = _finite(name, value)
    bad_lo = np.any(arr <= lo) if lo_open else np.any(arr < lo)
    bad_hi = np.any(arr >= hi) if hi_open else np.any(arr > hi)
    if bad_lo or bad_hi:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise ValueError(f"{name} must be in {left}{lo:g}, {hi:g}{right}, got {value!r}")
    return _scalar_or_array(arr)


def check_densities(rho_s, rho_f):
    """Solid and fluid densities: both > 0 and rho_s > rho_f (a sinking grain)."""
    rho_s = check_positive("rho_s", rho_s, "kg/m^3")
    rho_f = check_positive("rho_f", rho_f, "kg/m^3")
    if not rho_s > rho_f:
        raise ValueError(
            f"rho_s must be greater than rho_f (range rho_s > {rho_f:g} kg/m^3), got rho_s={rho_s!r}"
        )
    return rho_s, rho_f


def check_int(name: str, value, lo: int, hi: int | None = None) -> int:
    """An integer in [lo, hi]."""
    try:
        as_float = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an integer, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(as_float) or as_float != math.floor(as_float):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    v = int(as_float)
    if v < lo or (hi is not None and v > hi):
        rng = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
        raise ValueError(f"{name} must be an integer {rng}, got {value!r}")
    return v


def check_choice(name: str, value, choices) -> str:
    """One of a fixed set of strings."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value
