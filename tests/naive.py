"""Slow reference implementations that the fast kernels are tested against."""

import math

import numpy as np
from scipy.optimize import minimize


def ellipse_points(x, y, theta, a, b, t):
    c, s = math.cos(theta), math.sin(theta)
    px, py = a * np.cos(t), b * np.sin(t)
    return x + c * px - s * py, y + s * px + c * py


def brute_force_gap(e1, e2, samples=20000):
    """Distance between two separated ellipses (x, y, theta, a, b) by sampling both boundaries and
    polishing the best pair with a local minimisation of the distance over the two parameters."""
    t = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    x1, y1 = ellipse_points(*e1, t)
    x2, y2 = ellipse_points(*e2, t)
    # coarse: nearest pair through a subsample of the second boundary
    sub = slice(None, None, 20)
    d2 = (x1[:, None] - x2[None, sub]) ** 2 + (y1[:, None] - y2[None, sub]) ** 2
    i, j = np.unravel_index(np.argmin(d2), d2.shape)

    def dist(p):
        ax, ay = ellipse_points(*e1, np.array([p[0]]))
        bx, by = ellipse_points(*e2, np.array([p[1]]))
        return float(np.hypot(ax - bx, ay - by)[0])

    res = minimize(dist, [t[i], t[sub][j]], method="Nelder-Mead",
                   options={"xatol": 1e-14, "fatol": 1e-18, "maxiter": 20000})
    ax, ay = ellipse_points(*e1, np.array([res.x[0]]))
    bx, by = ellipse_points(*e2, np.array([res.x[1]]))
    return res.fun, (ax[0], ay[0]), (bx[0], by[0])


def explicit_free_fall(y0, g, dt, steps):
    """Exact free fall: position and velocity after ``steps`` steps of dt from rest."""
    t = steps * dt
    return y0 - 0.5 * g * t * t, -g * t
