"""Contact geometry of rigid ellipses, circles and walls in the plane (paper, Section 3).

The normal gap ``g_N`` of two convex bodies is found from their common normal. With ``s_k(psi)``
the boundary point of body k whose outward normal is ``n(psi)`` (:func:`incipient.ellipse.support_point`),
the points ``X = c_i + s_i(psi)`` and ``Y = c_j + s_j(psi + pi)`` have antiparallel normals; they are
the contact (or closest) points when ``Y - X`` is along ``n``, i.e. when

``f(psi) = (D - h(psi)) . t(psi) = 0``, ``D = c_j - c_i``, ``h = s_i(psi) - s_j(psi + pi)``.

Since ``dh/dpsi = (rho_i + rho_j) t``, ``f'(psi) = -(rho_i + rho_j + g)`` with the gap
``g = (D - h) . n``: Newton's method on the single angle psi, warm-started from the previous step,
converges in a few iterations, whether the bodies are nearly parallel (large rho) or nearly circular.
The same function serves circles (a = b); walls are half-planes.
"""

from __future__ import annotations

import math

from .._jit import jit_noalloc
from ..ellipse import support_point, support_point_cs

__all__ = ["pair_geometry", "wall_geometry"]


@jit_noalloc
def pair_geometry(xi, yi, ti, ai, bi, xj, yj, tj, aj, bj, psi0):
    """Gap, normal and contact points of bodies i and j (ellipses; a circle has a = b).

    Returns ``(g, nx, ny, Xx, Xy, Yx, Yy, psi, ok)``: the signed normal gap (negative when they
    overlap), the unit normal from i to j, the contact points on i and on j, the normal angle (the
    warm start for the next call) and whether Newton converged.
    """
    dx, dy = xj - xi, yj - yi
    if ai == bi and aj == bj:  # two circles: closed form
        dist = math.hypot(dx, dy)
        if dist > 0.0:
            nx, ny = dx / dist, dy / dist
        else:
            nx, ny = 1.0, 0.0
        return (dist - ai - aj, nx, ny, xi + ai * nx, yi + ai * ny, xj - aj * nx, yj - aj * ny,
                math.atan2(ny, nx), True)
    psi = psi0
    if not math.isfinite(psi):
        psi = math.atan2(dy, dx)
    # orientations (unused for a circle: its support point does not depend on it)
    ci, si = (math.cos(ti), math.sin(ti)) if ai != bi else (1.0, 0.0)
    cj, sj = (math.cos(tj), math.sin(tj)) if aj != bj else (1.0, 0.0)
    scale = max(ai, aj)
    ok = False
    fresh = False  # whether the support points below are those of the current psi
    for _ in range(60):
        c, s = math.cos(psi), math.sin(psi)
        sx_i, sy_i, rho_i = support_point_cs(c, s, ai, bi, ci, si)
        sx_j, sy_j, rho_j = support_point_cs(-c, -s, aj, bj, cj, sj)  # normal psi + pi
        ex, ey = dx - sx_i + sx_j, dy - sy_i + sy_j
        f = -ex * s + ey * c
        g = ex * c + ey * s
        den = rho_i + rho_j + g
        if abs(f) <= 1e-15 * scale:
            ok = True
            fresh = True
            break
        if den > 0.0:
            step = f / den
        else:  # outside Newton's basin (deep overlap): a bounded step in the right direction
            step = 0.5 * math.copysign(1.0, f)
        if step > 0.5:
            step = 0.5
        elif step < -0.5:
            step = -0.5
        psi += step
        if abs(step) <= 1e-15:
            ok = True
            break
    if not fresh:
        c, s = math.cos(psi), math.sin(psi)
        sx_i, sy_i, _ = support_point_cs(c, s, ai, bi, ci, si)
        sx_j, sy_j, _ = support_point_cs(-c, -s, aj, bj, cj, sj)
        g = (dx - sx_i + sx_j) * c + (dy - sy_i + sy_j) * s
    return g, c, s, xi + sx_i, yi + sy_i, xj + sx_j, yj + sy_j, psi, ok


@jit_noalloc
def wall_geometry(x, y, t, a, b, wall_x, wall_nx):
    """Gap of a body to the vertical wall ``x = wall_x`` whose normal ``(wall_nx, 0)`` points into the domain.

    Returns ``(g, nx, ny, Xx, Xy)``: gap, normal (from the wall to the body) and the body's nearest point.
    """
    psi = 0.0 if wall_nx < 0.0 else math.pi  # the body's outward normal faces the wall
    sx, sy, _ = support_point(psi, a, b, t)
    px, py = x + sx, y + sy
    return (px - wall_x) * wall_nx, wall_nx, 0.0, px, py
