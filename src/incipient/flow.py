"""Velocity field near the bed and its mean over the projected particle (Eqs. 7, 8).

Heights ``y`` are measured from the virtual (zero-velocity) level. The projected particle is an
ellipse of vertical extent ``p_y`` (Eq. 6) and half-width ``b``, whose lowest point is at
``y = delta_star``. Both profiles make the mean velocity a fixed multiple of a power of ``u*``
for a given pose: laminar ``V = u*^2 lam / nu``, turbulent ``V = u* Lam``. The geometric
factors ``lam`` (a height) and ``Lam`` (a number) are computed here once per pose.
"""

from __future__ import annotations

import numpy as np

from .validation import check_int, check_positive, check_range

#: von Karman constant (paper, Section 2.1).
KAPPA = 0.41

__all__ = [
    "KAPPA",
    "velocity_laminar",
    "velocity_turbulent",
    "laminar_height",
    "turbulent_factor",
    "mean_velocity_laminar",
    "mean_velocity_turbulent",
]


def velocity_laminar(y, u_star, nu):
    """Linear viscous-sublayer profile u = u*^2 y / nu, zero below the virtual level."""
    return u_star**2 * np.maximum(y, 0.0) / nu


def velocity_turbulent(y, u_star, y0, kappa=KAPPA):
    """Log profile u = (u*/kappa) ln(y/y0) (natural log, erratum 8), zero below y = y0."""
    y = np.asarray(y, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = u_star / kappa * np.log(np.where(y > y0, y, y0) / y0)
    return u


def laminar_height(delta_star, p_y):
    """Effective height lam such that the mean laminar velocity is V = u*^2 lam / nu (Eq. 7).

    The paper prints ``V = p_y u*/nu`` (dimensionally wrong, erratum 5). The area mean of the
    linear profile over the projected ellipse is its value at the centroid,
    ``lam = delta_star + p_y/2``, when the ellipse lies above the virtual level. Where part of
    the ellipse is below the level, that part carries no velocity but stays in the area S_p;
    with ``u0 = clip(-yc/h, -1, 1)``, ``h = p_y/2``, ``yc = delta_star + h``, the exact integral is

    ``lam = [yc (pi/2 - u0 sqrt(1-u0^2) - arcsin u0) + 2h/3 (1-u0^2)^(3/2)] / pi``.
    """
    p_y = check_positive("p_y", p_y, "m")
    delta_star = np.asarray(delta_star, dtype=float)
    h = 0.5 * p_y
    yc = delta_star + h
    u0 = np.clip(-yc / h, -1.0, 1.0)
    root = np.sqrt(1.0 - u0**2)
    area = 0.5 * np.pi - u0 * root - np.arcsin(u0)  # in units of b h
    moment = 2.0 / 3.0 * h * root**3  # in units of b h
    return (yc * area + moment) / np.pi


def turbulent_factor(delta_star, p_y, y0, kappa=KAPPA, nodes: int = 48):
    """Factor Lam such that the mean turbulent velocity is V = u* Lam (Eq. 8).

    ``V = 1/S_p int_eps^{delta*+p_y} (u*/kappa) ln(y/y0) 2 z(y) dy``, ``eps = max(delta*, y0)``.
    The substitution ``y = yc - h cos(theta)`` turns ``2 z dy`` into ``2 b h sin^2(theta) dtheta``
    and removes the square-root end singularities, so Gauss-Legendre with ``nodes`` points
    converges exponentially. The part of the ellipse below ``y0`` stays in ``S_p``.
    """
    p_y = check_positive("p_y", p_y, "m")
    y0 = check_positive("y0", y0, "m")
    nodes = check_int("nodes", nodes, 2, 10000)
    h = 0.5 * p_y
    yc = float(delta_star) + h
    eps = max(float(delta_star), y0)
    if eps >= yc + h:
        return 0.0
    theta0 = np.arccos(np.clip((yc - eps) / h, -1.0, 1.0))
    x, w = np.polynomial.legendre.leggauss(nodes)
    half = 0.5 * (np.pi - theta0)
    theta = theta0 + half * (x + 1.0)
    y = yc - h * np.cos(theta)
    integrand = np.log(np.maximum(y, y0) / y0) * np.sin(theta) ** 2
    return float(2.0 / (np.pi * kappa) * half * np.dot(w, integrand))


def mean_velocity_laminar(u_star, nu, delta_star, p_y):
    """Mean laminar velocity around the particle, V = u*^2 lam / nu (corrected Eq. 7)."""
    nu = check_positive("nu", nu, "m^2/s")
    return np.asarray(u_star) ** 2 * laminar_height(delta_star, p_y) / nu


def mean_velocity_turbulent(u_star, delta_star, p_y, y0, kappa=KAPPA, nodes: int = 48):
    """Mean turbulent velocity around the particle, V = u* Lam (Eq. 8 by quadrature)."""
    check_range("kappa", kappa, 0.0, 1.0, lo_open=True)
    return np.asarray(u_star) * turbulent_factor(delta_star, p_y, y0, kappa, nodes)
