"""Jitted DEM kernels: forces, the implicit energy-consistent step, the explicit baseline, the run loop.

Everything inside a step is one compiled function over arrays (no Python call per body or per
contact). Which terms run is decided by the integer ``flags`` compiled from the scene's effects: a
term whose flag is off is skipped, not computed and multiplied by zero.

State: positions ``q[n, 3] = (x, y, theta)`` and velocities ``v[n, 3]``; the momenta of Eq. 12 are
``p = M v`` with the lumped mass matrix ``M = diag(m, m, I)``. Contacts are kept in sorted arrays
(pair key, tangential spring ``xi``, warm-start angle ``psi``); a contact that opens loses its
history, and one that closes starts from ``xi = 0``.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit_alloc, jit_noalloc
from ..flow import _laminar_height, _turbulent_factor
from ..hydrodynamics import drag_lift_kernel
from .contact import pair_geometry, wall_geometry

GRAVITY, BUOYANCY, DRAG, LIFT, NORMAL, FRICTION, WALLS, LOAD = 1, 2, 4, 8, 16, 32, 64, 128

# indices of the scalar parameter vector `par`
P_DT, P_KN, P_KT, P_MU, P_MUW, P_G, P_RHOF, P_NU, P_REGIME, P_LEVEL, P_Y0, P_KAPPA, P_NEWTON_TOL, P_MAXIT = range(14)
N_PAR = 14
EPS = 2.220446049250313e-16  # the unit roundoff of float64 (np.finfo(float).eps)
# counters: evaluations of drag, of lift, Newton iterations, failed steps, sub-steps, contacts
C_DRAG, C_LIFT, C_NEWTON, C_FAIL, C_SUB, C_CONTACTS = range(6)


@jit_noalloc
def fluid_force(i, q, a, b, deq, axial, broad, par, gx, gw, u_star, flags, counters):
    """Drag and lift on body i at its current pose (Eq. 2 with Eqs. 3-8 of the analytic library)."""
    th = q[i, 2]
    alpha = th - math.pi * math.floor(th / math.pi + 0.5)  # inclination in [-pi/2, pi/2)
    sa, ca = math.sin(alpha), math.cos(alpha)
    p_y = 2.0 * math.sqrt((a[i] * sa) ** 2 + (b[i] * ca) ** 2)
    delta = q[i, 1] - 0.5 * p_y - par[P_LEVEL]
    nu = par[P_NU]
    if par[P_REGIME] == 0.0:
        v = u_star * u_star * max(_laminar_height(delta, p_y), 0.0) / nu
    else:
        v = u_star * _turbulent_factor(delta, p_y, par[P_Y0], par[P_KAPPA], gx, gw)
    drag, lift = drag_lift_kernel(v, deq[i], axial[i], broad[i], alpha, par[P_RHOF], nu)
    if flags & DRAG:
        counters[C_DRAG] += 1
    else:
        drag = 0.0
    if flags & LIFT:
        counters[C_LIFT] += 1
    else:
        lift = 0.0
    return drag, lift


@jit_noalloc
def external_forces(q, dyn, a, b, mass, vol, deq, axial, broad, loaded, par, gx, gw, u_star, load_k, flags,
                    counters, out):
    """Gravity, buoyancy, fluid forces and the static load at the centroids, into ``out[n, 3]``."""
    n = q.shape[0]
    g, rho_f = par[P_G], par[P_RHOF]
    for i in range(n):
        out[i, 0] = 0.0
        out[i, 1] = 0.0
        out[i, 2] = 0.0
        if not dyn[i]:
            continue
        if flags & GRAVITY:
            out[i, 1] -= mass[i] * g
        if flags & BUOYANCY:
            out[i, 1] += rho_f * g * vol[i]
        if (flags & (DRAG | LIFT)) and loaded[i]:
            drag, lift = fluid_force(i, q, a, b, deq, axial, broad, par, gx, gw, u_star, flags, counters)
            out[i, 0] += drag
            out[i, 1] += lift
        if (flags & LOAD) and loaded[i]:
            out[i, 0] += load_k * (mass[i] - rho_f * vol[i]) * g


@jit_noalloc
def broad_phase(q, dyn, a, walls_x, walls_nx, margin, flags, keys, lo, order):
    """Candidate pairs by sweep-and-prune along x on bounding circles (radius a). Sorted pair keys.

    A key is ``i * (n + nw) + j`` with ``i < j``; ``j >= n`` is wall ``j - n``. Static pairs are skipped.
    ``lo`` is scratch of length n; ``order`` is a permutation of the bodies kept between calls (the
    sweep order of the previous step, see :func:`workspace`): bodies move little in a step, so an
    insertion sort of the previous order costs about n. The set of pairs found does not depend on the
    order, only the work does. Returns the number of keys written.
    """
    n = q.shape[0]
    nw = walls_x.shape[0]
    for i in range(n):
        lo[i] = q[i, 0] - a[i]
    for oi in range(1, n):
        i = order[oi]
        k = oi - 1
        while k >= 0 and lo[order[k]] > lo[i]:
            order[k + 1] = order[k]
            k -= 1
        order[k + 1] = i
    m = 0
    for oi in range(n):
        i = order[oi]
        hi_i = q[i, 0] + a[i] + margin
        for ok in range(oi + 1, n):
            k = order[ok]
            if lo[k] > hi_i:
                break
            if not (dyn[i] or dyn[k]):
                continue
            if abs(q[i, 1] - q[k, 1]) > a[i] + a[k] + margin:
                continue
            if m < keys.shape[0]:
                keys[m] = min(i, k) * (n + nw) + max(i, k)
                m += 1
    if flags & WALLS:
        for i in range(n):
            if not dyn[i]:
                continue
            for w in range(nw):
                if (q[i, 0] - walls_x[w]) * walls_nx[w] < a[i] + margin and m < keys.shape[0]:
                    keys[m] = i * (n + nw) + n + w
                    m += 1
    _heapsort(keys, m)
    return m


@jit_noalloc
def _heapsort(x, m):
    # in-place heapsort of x[:m] (the step kernels run without numba's allocator, see _jit.jit_noalloc)
    for start in range(m // 2 - 1, -1, -1):
        _sift(x, start, m)
    for end in range(m - 1, 0, -1):
        tmp = x[0]
        x[0] = x[end]
        x[end] = tmp
        _sift(x, 0, end)


@jit_noalloc
def _sift(x, root, end):
    while True:
        child = 2 * root + 1
        if child >= end:
            return
        if child + 1 < end and x[child + 1] > x[child]:
            child += 1
        if x[root] >= x[child]:
            return
        tmp = x[root]
        x[root] = x[child]
        x[child] = tmp
        root = child


@jit_noalloc
def _find(root, i):
    # union-find root with path halving
    while root[i] != i:
        root[i] = root[root[i]]
        i = root[i]
    return i


@jit_noalloc
def _candidates(q, v, dyn, a, walls_x, walls_nx, dt, flags, keys, lo, order):
    """Candidate contacts of a step: the broad phase with a margin that covers the step's motion."""
    vmax = 0.0
    amin = 1e300
    for i in range(q.shape[0]):
        amin = min(amin, a[i])
        if dyn[i]:
            vmax = max(vmax, abs(v[i, 0]) + abs(v[i, 1]) + abs(v[i, 2]) * a[i])
    return broad_phase(q, dyn, a, walls_x, walls_nx, 2.0 * dt * vmax + 0.25 * amin, flags, keys, lo, order)


@jit_noalloc
def _geometry(key, q, a, b, walls_x, walls_nx, psi0, out, row):
    """Gap and generalized gradients of one candidate contact at positions q.

    Row ``row`` of ``out`` receives ``[g, gi0..gi2, gj0..gj2, ti0..ti2, tj0..tj2, psi, i, j]``
    (gradients of the normal gap and of the tangential displacement with respect to (x, y, theta) of
    i and of j). A row index rather than an array view, so that callers compiled with numba's reference
    counts (``forces_at``, ``energy``) make no view per contact (see :func:`incipient._jit.jit_noalloc`).
    """
    n = q.shape[0]
    nw = walls_x.shape[0]
    i = key // (n + nw)
    j = key % (n + nw)
    if j >= n:  # wall: the wall is the first body, the particle the second
        w = j - n
        g, nx, ny, px, py = wall_geometry(q[i, 0], q[i, 1], q[i, 2], a[i], b[i], walls_x[w], walls_nx[w])
        tx, ty = -ny, nx
        rx, ry = px - q[i, 0], py - q[i, 1]
        out[row, 0] = g
        for k in range(1, 7):
            out[row, k] = 0.0
        out[row, 4], out[row, 5], out[row, 6] = nx, ny, rx * ny - ry * nx
        for k in range(7, 10):
            out[row, k] = 0.0
        out[row, 10], out[row, 11], out[row, 12] = tx, ty, rx * ty - ry * tx
        out[row, 13] = 0.0
        out[row, 14] = -1.0
        out[row, 15] = i
        return True
    g, nx, ny, xx, xy, yx, yy, psi, ok = pair_geometry(q[i, 0], q[i, 1], q[i, 2], a[i], b[i],
                                                       q[j, 0], q[j, 1], q[j, 2], a[j], b[j], psi0)
    tx, ty = -ny, nx
    rix, riy = xx - q[i, 0], xy - q[i, 1]
    rjx, rjy = yx - q[j, 0], yy - q[j, 1]
    out[row, 0] = g
    out[row, 1], out[row, 2], out[row, 3] = -nx, -ny, -(rix * ny - riy * nx)
    out[row, 4], out[row, 5], out[row, 6] = nx, ny, rjx * ny - rjy * nx
    out[row, 7], out[row, 8], out[row, 9] = -tx, -ty, -(rix * ty - riy * tx)
    out[row, 10], out[row, 11], out[row, 12] = tx, ty, rjx * ty - rjy * tx
    out[row, 13] = psi
    out[row, 14] = i
    out[row, 15] = j
    return ok


@jit_noalloc
def _inv3(m):
    # in-place inverse of a 3x3 matrix by its adjugate (the diagonal blocks are far from singular)
    a, b, c = m[0, 0], m[0, 1], m[0, 2]
    d, e, f = m[1, 0], m[1, 1], m[1, 2]
    g, h, k = m[2, 0], m[2, 1], m[2, 2]
    A, B, C = e * k - f * h, -(d * k - f * g), d * h - e * g
    det = a * A + b * B + c * C
    m[0, 0], m[0, 1], m[0, 2] = A / det, -(b * k - c * h) / det, (b * f - c * e) / det
    m[1, 0], m[1, 1], m[1, 2] = B / det, (a * k - c * g) / det, -(a * f - c * d) / det
    m[2, 0], m[2, 1], m[2, 2] = C / det, -(a * h - b * g) / det, (a * e - b * d) / det


@jit_noalloc
def _solve_dense(jac, rhs):
    # Gaussian elimination with partial pivoting, in place (deterministic)
    m = rhs.shape[0]
    for c in range(m):
        p = c
        best = abs(jac[c, c])
        for r in range(c + 1, m):
            if abs(jac[r, c]) > best:
                best = abs(jac[r, c])
                p = r
        if best == 0.0:
            return False
        if p != c:
            for k in range(m):
                tmp = jac[c, k]
                jac[c, k] = jac[p, k]
                jac[p, k] = tmp
            tmp = rhs[c]
            rhs[c] = rhs[p]
            rhs[p] = tmp
        for r in range(c + 1, m):
            fac = jac[r, c] / jac[c, c]
            if fac != 0.0:
                for k in range(c, m):
                    jac[r, k] -= fac * jac[c, k]
                rhs[r] -= fac * rhs[c]
    for c in range(m - 1, -1, -1):
        s = rhs[c]
        for k in range(c + 1, m):
            s -= jac[c, k] * rhs[k]
        rhs[c] = s / jac[c, c]
    return True


@jit_noalloc
def _merge_history(keys, m, keys_prev, xi_prev, psi_prev, nprev, xi0, psi0):
    # both key lists are sorted: carry the tangential spring and the warm start of surviving contacts
    p = 0
    for c in range(m):
        while p < nprev and keys_prev[p] < keys[c]:
            p += 1
        if p < nprev and keys_prev[p] == keys[c]:
            xi0[c] = xi_prev[p]
            psi0[c] = psi_prev[p]
        else:
            xi0[c] = 0.0
            psi0[c] = np.nan


@jit_noalloc
def _term(terms, nt, coef, bi, bj, u, ur, uo, w, wr, wo):
    # one rank-one Jacobian term coef u w^T over the dofs of bodies bi (< 0: a wall) and bj, with
    # u = u[ur, uo:uo + 6] and w = w[wr, wo:wo + 6]
    terms[nt, 0] = coef
    terms[nt, 1] = bi
    terms[nt, 2] = bj
    for k in range(6):
        terms[nt, 3 + k] = u[ur, uo + k]
        terms[nt, 9 + k] = w[wr, wo + k]
    return nt + 1


@jit_noalloc
def _contact_forces(cl, ncl, geo0, geo1, q0, q1, mass, inertia, didx, xi0, par, flags, fout, xi1, terms, dt, gv):
    """Energy-consistent contact forces over a step, and their Jacobian terms.

    Normal: the discrete gradient of the penalty energy ``V(g) = K_N <-g>^2 / 2``,
    ``N = -(V(g1) - V(g0)) / (g1 - g0)``, along the mean gap gradient corrected so that its work over
    the step is exactly ``V(g0) - V(g1)``: continuous in the end gap ``g1`` (V is C^1), so the step
    equations have a solution even when a contact closes or opens inside the step.
    Tangential: the spring ``K_T xi`` capped at the Coulomb force ``mu K_N <-g1>`` (return mapping),
    applied at its mean over the step. Adds the forces to ``fout``, writes the Jacobian terms and
    returns their number. ``cl[:ncl]`` are the contacts to treat; ``gv[2, 6]`` is scratch for the mean
    normal and tangential gradients.
    """
    kn, kt = par[P_KN], par[P_KT]
    nt = 0
    for ci in range(ncl):  # the contacts of the islands still iterating
        c = cl[ci]
        xi1[c] = 0.0
        g0 = geo0[c, 0]
        g1 = geo1[c, 0]
        if g0 >= 0.0 and g1 >= 0.0:
            continue
        bi = int(geo1[c, 14])
        bj = int(geo1[c, 15])
        is_wall = bi < 0
        if g0 < 0.0 and g1 < 0.0:
            nbar = -0.5 * kn * (g0 + g1)
            dn = -0.5 * kn
        elif g0 < 0.0:  # opens during the step
            nbar = 0.5 * kn * g0 * g0 / (g1 - g0)
            dn = -0.5 * kn * g0 * g0 / (g1 - g0) ** 2
        else:  # closes during the step
            nbar = -0.5 * kn * g1 * g1 / (g1 - g0)
            dn = -0.5 * kn * g1 * (g1 - 2.0 * g0) / (g1 - g0) ** 2
        for k in range(6):
            gv[0, k] = 0.5 * (geo0[c, 1 + k] + geo1[c, 1 + k])
        dqg = 0.0
        wdq = 0.0
        for k in range(3):
            mk_i = (mass[bi] if k < 2 else inertia[bi]) if not is_wall else 0.0
            mk_j = mass[bj] if k < 2 else inertia[bj]
            dqi = q1[bi, k] - q0[bi, k] if not is_wall else 0.0
            dqj = q1[bj, k] - q0[bj, k]
            dqg += gv[0, k] * dqi + gv[0, 3 + k] * dqj
            wdq += mk_i * dqi * dqi + mk_j * dqj * dqj
        defect = (g1 - g0) - dqg
        if wdq > 0.0:
            for k in range(3):
                if not is_wall:
                    gv[0, k] += defect * (mass[bi] if k < 2 else inertia[bi]) * (q1[bi, k] - q0[bi, k]) / wdq
                gv[0, 3 + k] += defect * (mass[bj] if k < 2 else inertia[bj]) * (q1[bj, k] - q0[bj, k]) / wdq
        for k in range(3):
            if not is_wall and didx[bi] >= 0:
                fout[bi, k] += nbar * gv[0, k]
            if didx[bj] >= 0:
                fout[bj, k] += nbar * gv[0, 3 + k]
        nt = _term(terms, nt, -0.5 * dt * dt * dn, bi, bj, gv, 0, 0, geo1, c, 1)
        if flags & FRICTION:
            mu = par[P_MUW] if is_wall else par[P_MU]
            ds = 0.0
            for k in range(6):
                gv[1, k] = 0.5 * (geo0[c, 7 + k] + geo1[c, 7 + k])
            for k in range(3):
                if not is_wall:
                    ds += gv[1, k] * (q1[bi, k] - q0[bi, k])
                ds += gv[1, 3 + k] * (q1[bj, k] - q0[bj, k])
            t0 = kt * xi0[c]
            t1 = t0 + kt * ds
            cap = mu * kn * max(-g1, 0.0)
            if abs(t1) <= cap:  # stick: the spring at its mean force over the step
                tbar = 0.5 * (t0 + t1)
                nt = _term(terms, nt, 0.25 * kt * dt * dt, bi, bj, gv, 1, 0, gv, 1, 0)
            else:
                # slip (return mapping): elastic part at the spring's mean force, plastic slip at the
                # capped force, so that friction never adds energy:
                # T ds = (t0 + t1)/2 dse + t1 (ds - dse),  dse = (t1 - t0)/K_T
                sgn = 1.0 if t1 > 0.0 else -1.0
                t1 = sgn * cap
                dse = (t1 - t0) / kt
                if abs(ds) > 1e-3 * abs(dse):
                    tbar = t1 - (t1 - t0) ** 2 / (2.0 * kt * ds)
                    d_ds = (t1 - t0) ** 2 / (2.0 * kt * ds * ds)
                    d_t1 = 1.0 - (t1 - t0) / (kt * ds)
                else:
                    tbar = 0.5 * (t0 + t1)
                    d_ds = 0.0
                    d_t1 = 0.5
                nt = _term(terms, nt, 0.5 * dt * dt * d_ds, bi, bj, gv, 1, 0, gv, 1, 0)
                if g1 < 0.0:
                    nt = _term(terms, nt, -0.5 * dt * dt * d_t1 * sgn * mu * kn, bi, bj, gv, 1, 0, geo1, c, 1)
            xi1[c] = t1 / kt if g1 < 0.0 else 0.0
            for k in range(3):
                if not is_wall and didx[bi] >= 0:
                    fout[bi, k] -= tbar * gv[1, k]
                if didx[bj] >= 0:
                    fout[bj, k] -= tbar * gv[1, 3 + k]
    return nt


@jit_noalloc
def _first_kink(cl, ncl, geo0, geo1, q0, q1, delta, didx, xi0, par, flags, dt, lam_body):
    """Per body, the fraction in (0, 1] of its Newton step up to the first kink of its contact forces.

    The forces are smooth except where an end gap changes sign or a spring reaches its Coulomb cap.
    A body's Newton step that would cross such a kink stops on it (the next step starts on the other
    side with the right Jacobian): this removes the cycling of plain Newton on these piecewise-smooth
    equations. Per body, so that the kinks of many independent contacts do not slow each other down.
    The caller resets ``lam_body`` of the bodies concerned to 1.
    """
    kn, kt = par[P_KN], par[P_KT]
    for ci in range(ncl):
        c = cl[ci]
        bi = int(geo1[c, 14])
        bj = int(geo1[c, 15])
        dg = 0.0
        dsd = 0.0
        for k in range(3):
            if bi >= 0 and didx[bi] >= 0:
                dg += geo1[c, 1 + k] * dt * delta[3 * didx[bi] + k]
                dsd += 0.5 * (geo0[c, 7 + k] + geo1[c, 7 + k]) * dt * delta[3 * didx[bi] + k]
            if didx[bj] >= 0:
                dg += geo1[c, 4 + k] * dt * delta[3 * didx[bj] + k]
                dsd += 0.5 * (geo0[c, 10 + k] + geo1[c, 10 + k]) * dt * delta[3 * didx[bj] + k]
        g1 = geo1[c, 0]
        lam = 1.0
        if dg != 0.0 and (g1 < 0.0) != (g1 + dg < 0.0):
            lc = -g1 / dg
            if 1e-6 < lc < lam:
                lam = lc
        if (flags & FRICTION) and g1 < 0.0:
            mu = par[P_MUW] if bi < 0 else par[P_MU]
            ds = 0.0
            for k in range(3):
                if bi >= 0:
                    ds += 0.5 * (geo0[c, 7 + k] + geo1[c, 7 + k]) * (q1[bi, k] - q0[bi, k])
                ds += 0.5 * (geo0[c, 10 + k] + geo1[c, 10 + k]) * (q1[bj, k] - q0[bj, k])
            tr = kt * (xi0[c] + ds)
            dtr = kt * dsd
            cap = -mu * kn * g1
            dcap = -mu * kn * dg
            for sgn in (1.0, -1.0):  # |tr + l dtr| = cap + l dcap, on either side
                before = sgn * tr - cap
                den = sgn * dtr - dcap
                if den != 0.0 and (before < 0.0) != (before + den < 0.0):
                    lc = -before / den
                    if 1e-6 < lc < lam:
                        lam = lc
        if bi >= 0:
            lam_body[bi] = min(lam_body[bi], lam)
        lam_body[bj] = min(lam_body[bj], lam)


@jit_noalloc
def _apply_terms(terms, nt, didx, x, y):
    # y += sum_t coef u (w . x), over the dynamic degrees of freedom
    for t in range(nt):
        bi = int(terms[t, 1])
        bj = int(terms[t, 2])
        s = 0.0
        if bi >= 0 and didx[bi] >= 0:
            for k in range(3):
                s += terms[t, 9 + k] * x[3 * didx[bi] + k]
        if didx[bj] >= 0:
            for k in range(3):
                s += terms[t, 12 + k] * x[3 * didx[bj] + k]
        s *= terms[t, 0]
        if bi >= 0 and didx[bi] >= 0:
            for k in range(3):
                y[3 * didx[bi] + k] += s * terms[t, 3 + k]
        if didx[bj] >= 0:
            for k in range(3):
                y[3 * didx[bj] + k] += s * terms[t, 6 + k]


@jit_noalloc
def _dot(x, y, m):
    # sequential dot product of the first m entries (fixed order: bit-reproducible)
    t = 0.0
    for k in range(m):
        t += x[k] * y[k]
    return t


@jit_noalloc
def _block_apply(blocks, x, y, nb):
    # y = blockdiag(blocks) x, one 3x3 block per body
    for d in range(nb):
        for r in range(3):
            y[3 * d + r] = (blocks[d, r, 0] * x[3 * d] + blocks[d, r, 1] * x[3 * d + 1]
                            + blocks[d, r, 2] * x[3 * d + 2])


@jit_noalloc
def _operator(terms, nt, didx, mdiag, x, y, m):
    # y = (M + sum of rank-one terms) x
    for k in range(m):
        y[k] = mdiag[k] * x[k]
    _apply_terms(terms, nt, didx, x, y)


@jit_noalloc
def _solve_newton(terms, nt, didx, mdiag, rhs, jac, blocks, kry):
    """Solve (M + sum of rank-one terms) x = rhs in place of rhs: dense Gaussian elimination for small
    systems (``jac`` is the work matrix), BiCGSTAB otherwise (``blocks[n, 3, 3]`` and ``kry[9, 3 n]``
    are its scratch)."""
    ndof = rhs.shape[0]
    if ndof <= 90:
        for r in range(ndof):
            for k in range(ndof):
                jac[r, k] = 0.0
            jac[r, r] = mdiag[r]
        for t in range(nt):
            c = terms[t, 0]
            for sr in range(2):
                br = int(terms[t, 1 + sr])
                if br < 0 or didx[br] < 0:
                    continue
                for sc in range(2):
                    bc = int(terms[t, 1 + sc])
                    if bc < 0 or didx[bc] < 0:
                        continue
                    for r in range(3):
                        ur = c * terms[t, 3 + 3 * sr + r]
                        for k in range(3):
                            jac[3 * didx[br] + r, 3 * didx[bc] + k] += ur * terms[t, 9 + 3 * sc + k]
        return _solve_dense(jac, rhs)
    # BiCGSTAB, preconditioned by the inverse 3x3 diagonal blocks (one per body) of M + terms
    nb = ndof // 3
    for d in range(nb):
        for r in range(3):
            for k in range(3):
                blocks[d, r, k] = mdiag[3 * d + k] if r == k else 0.0
    for t in range(nt):
        for side in range(2):
            b = int(terms[t, 1 + side])
            if b >= 0 and didx[b] >= 0:
                d = didx[b]
                for r in range(3):
                    for k in range(3):
                        blocks[d, r, k] += terms[t, 0] * terms[t, 3 + 3 * side + r] * terms[t, 9 + 3 * side + k]
    for d in range(nb):
        _inv3(blocks[d])
    x, r, rhat, vv, p, ph, sh, s, tt = kry[0], kry[1], kry[2], kry[3], kry[4], kry[5], kry[6], kry[7], kry[8]
    for k in range(ndof):
        x[k] = 0.0
        r[k] = rhs[k]
        rhat[k] = rhs[k]
        vv[k] = 0.0
        p[k] = 0.0
    rho = alpha = omega = 1.0
    bnorm = math.sqrt(_dot(rhs, rhs, ndof))
    if bnorm == 0.0:
        return True
    rnorm = bnorm
    for _ in range(4 * ndof + 50):
        rho_new = _dot(rhat, r, ndof)
        if rho_new == 0.0:
            break
        beta = (rho_new / rho) * (alpha / omega)
        rho = rho_new
        for k in range(ndof):
            p[k] = r[k] + beta * (p[k] - omega * vv[k])
        _block_apply(blocks, p, ph, nb)
        _operator(terms, nt, didx, mdiag, ph, vv, ndof)
        alpha = rho / _dot(rhat, vv, ndof)
        for k in range(ndof):
            s[k] = r[k] - alpha * vv[k]
        _block_apply(blocks, s, sh, nb)
        _operator(terms, nt, didx, mdiag, sh, tt, ndof)
        tts = _dot(tt, tt, ndof)
        omega = _dot(tt, s, ndof) / tts if tts > 0.0 else 0.0
        for k in range(ndof):
            x[k] += alpha * ph[k] + omega * sh[k]
            r[k] = s[k] - omega * tt[k]
        rnorm = math.sqrt(_dot(r, r, ndof))
        if rnorm <= 1e-13 * bnorm or omega == 0.0:
            break
    for k in range(ndof):
        rhs[k] = x[k]
    return rnorm <= 1e-9 * bnorm


@jit_noalloc
def _all_geometry(m, keys, q, a, b, walls_x, walls_nx, psi_in, geo):
    ok = True
    for c in range(m):
        if not _geometry(keys[c], q, a, b, walls_x, walls_nx, psi_in[c], geo, c):
            ok = False
    return ok


@jit_alloc
def _sweep_order(q, a):
    # bodies sorted by the lower end of their bounding interval along x
    return np.argsort(q[:, 0] - a)


@jit_alloc
def workspace(q, a, cap):
    """Scratch arrays of :func:`advance` and :func:`implicit_step` for the bodies at positions q with
    bounding radii a, and up to ``cap`` candidate contacts.

    Allocated once per run, not once per step, so that the step kernels run without numba's
    allocator and its atomic reference counts (see :func:`incipient._jit.jit_noalloc`). Layout:
    ``vec3[4, n, 3]``: external forces, mid-step velocity w, end positions q1, forces;
    ``body[6, n]``: kink fraction, island |w|, island residual, island update, broad-phase lower ends,
    island rounding floor;
    ``ibody[5, n]``: kink stops, island root, live bodies, live index, sweep order;
    ``bbody[3, n]``: island done, island stopped at a kink, body near a contact;
    ``cont[4, cap]``: xi0, psi0, warm-start psi, xi1; ``geo[2, cap, 16]``: geometry at q0 and q1;
    ``icont[2, cap]``: candidate keys, live contacts; ``terms[3 cap + 1, 15]``: Jacobian terms;
    ``dof[2, 3 n]``: right-hand side, mass diagonal; ``jac``: the dense work matrix; ``small[2, 6]``:
    the mean normal and tangential gradients of a contact; ``blocks[n, 3, 3]`` and ``kry[9, 3 n]``:
    the Krylov solver's; ``save3[2, n, 3]``, ``isave[cap + 1]``, ``fsave[2, cap]``: the state saved
    for sub-step retries.
    """
    n = q.shape[0]
    nd = min(3 * n, 90)
    ibody = np.empty((5, n), dtype=np.int64)
    ibody[4] = _sweep_order(q, a)
    # np.empty, not zeros: every entry is written before it is read, and untouched pages of a large
    # scene's contact arrays then cost nothing
    return (np.empty((4, n, 3)), np.empty((6, n)), ibody, np.empty((3, n), dtype=np.bool_),
            np.empty((4, cap)), np.empty((2, cap, 16)), np.empty((2, cap), dtype=np.int64),
            np.empty((3 * cap + 1, 15)), np.empty((2, 3 * n)), np.empty((nd, nd)), np.empty((2, 6)),
            np.empty((n, 3, 3)), np.empty((9, 3 * n)), np.empty((2, n, 3)), np.empty(cap + 1, dtype=np.int64),
            np.empty((2, cap)))


@jit_noalloc
def implicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
                  par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k, ws):
    """One step of the implicit energy-consistent midpoint scheme (Eq. 12), solved by Newton.

    Unknown: the mid-step velocity ``w``; ``q1 = q0 + dt w``, ``v1 = 2 w - v0`` and
    ``M w = M v0 + dt/2 F`` with F the discrete-gradient contact forces over the step, the spring or
    Coulomb friction, and the gravity, buoyancy, fluid and load forces at the start of the step (smooth,
    not stiff). Newton steps stop at the kinks of the piecewise-smooth contact forces. Without friction
    and fluid the step conserves the total energy to the Newton tolerance. ``ws`` is the scratch of
    :func:`workspace`. Returns True on convergence; the state changes only then.
    """
    n = q.shape[0]
    vec3, body, ibody, bbody, cont, geo, icont, terms, dof, jac_all, small, blocks, kry = ws[:13]
    fext, w, q1, f = vec3[0], vec3[1], vec3[2], vec3[3]
    lam_body, isl_w, isl_r, isl_d, lo, isl_p = body[0], body[1], body[2], body[3], body[4], body[5]
    kinks_body, root, live, didx_l, order = ibody[0], ibody[1], ibody[2], ibody[3], ibody[4]
    done, isl_k, near = bbody[0], bbody[1], bbody[2]
    xi0, psi0, psi_warm, xi1 = cont[0], cont[1], cont[2], cont[3]
    geo0, geo1 = geo[0], geo[1]
    keys, livec = icont[0], icont[1]
    rhs_all, mdiag_all = dof[0], dof[1]
    external_forces(q, dyn, a, b, mass, vol, deq, axial, broad, loaded, par, gx, gw, u_star, load_k, flags,
                    counters, fext)
    contacts_on = (flags & NORMAL) != 0
    m = 0
    if contacts_on:
        m = _candidates(q, v, dyn, a, walls_x, walls_nx, dt, flags, keys, lo, order)
    _merge_history(keys, m, ckeys, cxi, cpsi, cn[0], xi0, psi0)
    _all_geometry(m, keys, q, a, b, walls_x, walls_nx, psi0, geo0)
    for c in range(m):
        psi_warm[c] = geo0[c, 13]
        xi1[c] = 0.0
    for i in range(n):
        kinks_body[i] = 0
        lam_body[i] = 1.0
        root[i] = i
        didx_l[i] = -1
        for k in range(3):
            w[i, k] = 0.0  # quasi-static start: resting contacts ring at the step rate, w stays small
            q1[i, k] = q[i, k]
            f[i, k] = 0.0
    nterm = 0
    tol = par[P_NEWTON_TOL]
    vscale = par[P_G] * dt
    converged = False
    # islands: dynamic bodies joined by candidate contacts; their step equations do not couple, so
    # an island that has converged is frozen while the others iterate
    for c in range(m):
        bi, bj = int(geo0[c, 14]), int(geo0[c, 15])
        if bi >= 0 and dyn[bi] and dyn[bj]:
            ri, rj = _find(root, bi), _find(root, bj)
            if ri != rj:
                root[max(ri, rj)] = min(ri, rj)
    for i in range(n):
        root[i] = _find(root, i)
    for i in range(n):  # indexed by island root
        done[i] = not dyn[i]
        isl_k[i] = False
    # the bodies and contacts still iterating, compacted as islands converge, so that the last
    # iterations of a few slow islands cost in proportion to them, not to the scene
    nl = 0
    for i in range(n):
        if dyn[i]:
            live[nl] = i
            nl += 1
    for c in range(m):
        livec[c] = c
    nlc = m
    for it in range(int(par[P_MAXIT])):
        counters[C_NEWTON] += 1
        # compact the live lists
        k2 = 0
        for li in range(nl):
            i = live[li]
            if not done[root[i]]:
                live[k2] = i
                k2 += 1
            else:
                didx_l[i] = -1
        nl = k2
        for li in range(nl):
            didx_l[live[li]] = li
        k2 = 0
        for ci in range(nlc):
            c = livec[ci]
            bi, bj = int(geo0[c, 14]), int(geo0[c, 15])
            if not (done[root[bj]] and (bi < 0 or done[root[bi]])):
                livec[k2] = c
                k2 += 1
        nlc = k2
        for li in range(nl):
            i = live[li]
            for k in range(3):
                q1[i, k] = q[i, k] + dt * w[i, k]
                f[i, k] = fext[i, k]
        for ci in range(nlc):
            c = livec[ci]
            _geometry(keys[c], q1, a, b, walls_x, walls_nx, psi_warm[c], geo1, c)
        nterm = 0
        if contacts_on:
            nterm = _contact_forces(livec, nlc, geo0, geo1, q, q1, mass, inertia, didx_l, xi0, par, flags, f, xi1,
                                    terms, dt, small)
        ndl = 3 * nl
        rhs_l = rhs_all[:ndl]
        mdiag_l = mdiag_all[:ndl]
        for li in range(nl):
            r_i = root[live[li]]
            isl_w[r_i] = 0.0
            isl_r[r_i] = 0.0
            isl_d[r_i] = 0.0
            isl_p[r_i] = 0.0
            isl_k[r_i] = False
        for li in range(nl):
            i = live[li]
            d = 3 * li
            mdiag_l[d] = mass[i]
            mdiag_l[d + 1] = mass[i]
            mdiag_l[d + 2] = inertia[i]
            for k in range(3):
                rhs_l[d + k] = -(mdiag_l[d + k] * (w[i, k] - v[i, k]) - 0.5 * dt * f[i, k])
            r_i = root[i]
            isl_w[r_i] = max(isl_w[r_i], abs(w[i, 0]) + abs(w[i, 1]) + abs(w[i, 2]) * a[i])
            # the velocity that moves the body by a few rounding units of its position in one step: the
            # gaps, and so the Newton updates, are not known more precisely than that (a floor that
            # matters only for steps far below the paper's)
            isl_p[r_i] = max(isl_p[r_i], 8.0 * EPS * (abs(q[i, 0]) + abs(q[i, 1]) + a[i]) / dt)
            # the residual as a velocity (the step equations scaled by the mass)
            isl_r[r_i] = max(isl_r[r_i], (abs(rhs_l[d]) + abs(rhs_l[d + 1])) / mdiag_l[d]
                             + abs(rhs_l[d + 2]) / mdiag_l[d + 2] * a[i])
        all_done = True
        for li in range(nl):
            i = live[li]
            r_i = root[i]
            if r_i == i and not done[r_i]:
                if it > 0 and isl_r[r_i] <= tol * max(isl_w[r_i], vscale):
                    done[r_i] = True  # its last update already satisfies its step equations
                else:
                    all_done = False
        if all_done:
            converged = True
            break
        for li in range(nl):
            if done[root[live[li]]]:
                for k in range(3):
                    rhs_l[3 * li + k] = 0.0
        jac_l = jac_all[:ndl, :ndl] if ndl <= 90 else jac_all
        if not _solve_newton(terms, nterm, didx_l, mdiag_l, rhs_l, jac_l, blocks, kry):
            break
        if contacts_on:
            # stop just past the first kink, so that the next Jacobian is the one of the far side;
            # each body has a budget of such stops, after which it takes full Newton steps
            for li in range(nl):
                lam_body[live[li]] = 1.0
            _first_kink(livec, nlc, geo0, geo1, q, q1, rhs_l, didx_l, xi0, par, flags, dt, lam_body)
            for li in range(nl):
                i = live[li]
                if lam_body[i] < 1.0:
                    if kinks_body[i] < 24:
                        kinks_body[i] += 1
                        isl_k[root[i]] = True
                    else:
                        lam_body[i] = 1.0
        finite = True
        for li in range(nl):
            i = live[li]
            if done[root[i]]:
                continue
            d = 3 * li
            lb = min(1.0, 1.05 * lam_body[i])
            for k in range(3):
                w[i, k] += lb * rhs_l[d + k]
            step = abs(rhs_l[d]) + abs(rhs_l[d + 1]) + abs(rhs_l[d + 2]) * a[i]
            if not math.isfinite(step):
                finite = False
            isl_d[root[i]] = max(isl_d[root[i]], step)
        if not finite:
            break
        all_done = True
        for li in range(nl):
            i = live[li]
            r_i = root[i]
            if r_i == i and not done[r_i]:
                if not isl_k[r_i] and isl_d[r_i] <= max(tol * max(isl_w[r_i], vscale), isl_p[r_i]):
                    done[r_i] = True
                else:
                    all_done = False
        if all_done:
            converged = True
            break
    if converged and m > 0:
        # a step may not carry a body through another: a body near others that moves more than a
        # quarter of its minor semi-axis in one step is retried with sub-steps
        for i in range(n):
            near[i] = False
        for c in range(m):
            if geo0[c, 14] >= 0:
                near[int(geo0[c, 14])] = True
            near[int(geo0[c, 15])] = True
        for i in range(n):
            if dyn[i] and near[i] and (dt * math.hypot(w[i, 0], w[i, 1]) > 0.25 * b[i] or dt * abs(w[i, 2]) > 0.25):
                converged = False
    if not converged:
        counters[C_FAIL] += 1
        return False
    for i in range(n):
        if dyn[i]:
            for k in range(3):
                q1[i, k] = q[i, k] + dt * w[i, k]
    _all_geometry(m, keys, q1, a, b, walls_x, walls_nx, psi_warm, geo1)
    if contacts_on:
        for i in range(n):
            for k in range(3):
                f[i, k] = fext[i, k]
        for c in range(m):
            livec[c] = c
        _contact_forces(livec, m, geo0, geo1, q, q1, mass, inertia, didx, xi0, par, flags, f, xi1, terms, dt, small)
    for i in range(n):
        if dyn[i]:
            for k in range(3):
                q[i, k] = q1[i, k]
                v[i, k] = 2.0 * w[i, k] - v[i, k]
    nc = 0
    active = 0
    for c in range(m):
        ckeys[nc] = keys[c]
        cxi[nc] = xi1[c]
        cpsi[nc] = geo1[c, 13]
        nc += 1
        if geo1[c, 0] < 0.0:
            active += 1
    cn[0] = nc
    counters[C_CONTACTS] = active
    return True


@jit_alloc
def forces_at(q, v, dyn, a, b, mass, vol, deq, axial, broad, loaded, walls_x, walls_nx, par, gx, gw, flags,
              counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k, f, keys, geo, tspring):
    """Forces at one pose (no step): external forces plus penalty ``K_N <-g>`` and capped spring friction.

    Used by the explicit baseline and by ``Scene.evaluate``. Fills ``f[n, 3]``, the candidate keys,
    their geometry and spring forces; returns the number of candidates.
    """
    external_forces(q, dyn, a, b, mass, vol, deq, axial, broad, loaded, par, gx, gw, u_star, load_k, flags,
                    counters, f)
    m = 0
    if flags & NORMAL:
        m = _candidates(q, v, dyn, a, walls_x, walls_nx, dt, flags, keys, np.empty(q.shape[0]), _sweep_order(q, a))
    xi0 = np.empty(m)
    psi0 = np.empty(m)
    _merge_history(keys, m, ckeys, cxi, cpsi, cn[0], xi0, psi0)
    _all_geometry(m, keys, q, a, b, walls_x, walls_nx, psi0, geo)
    kn, kt = par[P_KN], par[P_KT]
    for c in range(m):
        tspring[c] = 0.0
        g = geo[c, 0]
        if g >= 0.0:
            continue
        bi, bj = int(geo[c, 14]), int(geo[c, 15])
        nrm = -kn * g
        t = kt * xi0[c]
        if flags & FRICTION:
            mu = par[P_MUW] if bi < 0 else par[P_MU]
            if abs(t) > mu * nrm:
                t = math.copysign(mu * nrm, t)
        else:
            t = 0.0
        tspring[c] = t
        for k in range(3):
            if bi >= 0:
                f[bi, k] += nrm * geo[c, 1 + k] - t * geo[c, 7 + k]
            f[bj, k] += nrm * geo[c, 4 + k] - t * geo[c, 10 + k]
    return m


@jit_alloc
def explicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
                  par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k):
    """One step of the explicit baseline (symplectic Euler): forces at q0, then v1, then q1 = q0 + dt v1.

    Stable only for ``dt < 2 sqrt(m / K_N)``; kept to show why the implicit scheme is needed.
    """
    n = q.shape[0]
    cap = ckeys.shape[0]
    f = np.zeros((n, 3))
    keys = np.empty(cap, dtype=np.int64)
    geo = np.empty((cap, 16))
    tspring = np.empty(cap)
    m = forces_at(q, v, dyn, a, b, mass, vol, deq, axial, broad, loaded, walls_x, walls_nx, par, gx, gw, flags,
                  counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k, f, keys, geo, tspring)
    kn, kt = par[P_KN], par[P_KT]
    q0 = q.copy()
    for i in range(n):
        if dyn[i]:
            v[i, 0] += dt * f[i, 0] / mass[i]
            v[i, 1] += dt * f[i, 1] / mass[i]
            v[i, 2] += dt * f[i, 2] / inertia[i]
            for k in range(3):
                q[i, k] += dt * v[i, k]
    nc = 0
    active = 0
    for c in range(m):
        g = geo[c, 0]
        bi, bj = int(geo[c, 14]), int(geo[c, 15])
        ds = 0.0
        for k in range(3):
            if bi >= 0:
                ds += geo[c, 7 + k] * (q[bi, k] - q0[bi, k])
            ds += geo[c, 10 + k] * (q[bj, k] - q0[bj, k])
        xi = 0.0
        if g < 0.0:
            active += 1
            if flags & FRICTION:
                mu = par[P_MUW] if bi < 0 else par[P_MU]
                lim = mu * (-kn * g) / kt
                xi = min(max(tspring[c] / kt + ds, -lim), lim)
        ckeys[nc] = keys[c]
        cxi[nc] = xi
        cpsi[nc] = geo[c, 13]
        nc += 1
    cn[0] = nc
    counters[C_CONTACTS] = active
    counters[C_NEWTON] += 1
    for i in range(n):
        for k in range(3):
            if not math.isfinite(q[i, k]) or not math.isfinite(v[i, k]):
                return False
    return True


@jit_alloc
def energy(q, v, dyn, a, b, mass, inertia, vol, walls_x, walls_nx, par, flags, ckeys, cxi, cpsi, cn):
    """Total mechanical energy: kinetic, gravity minus buoyancy, penalty springs, tangential springs."""
    n = q.shape[0]
    e = 0.0
    for i in range(n):
        if dyn[i]:
            e += 0.5 * mass[i] * (v[i, 0] ** 2 + v[i, 1] ** 2) + 0.5 * inertia[i] * v[i, 2] ** 2
            if flags & GRAVITY:
                e += mass[i] * par[P_G] * q[i, 1]
            if flags & BUOYANCY:
                e -= par[P_RHOF] * vol[i] * par[P_G] * q[i, 1]
    geo = np.empty((1, 16))
    for c in range(cn[0]):
        _geometry(ckeys[c], q, a, b, walls_x, walls_nx, cpsi[c], geo, 0)
        if geo[0, 0] < 0.0 and (flags & NORMAL):
            e += 0.5 * par[P_KN] * geo[0, 0] ** 2
        e += 0.5 * par[P_KT] * cxi[c] ** 2
    return e


@jit_noalloc
def advance(implicit, q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
            par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k, max_depth, ws):
    """One step of size dt; if Newton fails, retry as 2, 4, ... sub-steps (up to 2**max_depth).

    Never accepts a step that did not converge: returns False (state unchanged) if every retry fails.
    ``ws``: the scratch of :func:`workspace` (unused by the explicit scheme).
    """
    if not implicit:
        return explicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x,
                             walls_nx, par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k)
    if implicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
                     par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k, ws):
        return True
    save3, isave, fsave = ws[13], ws[14], ws[15]
    nk = ckeys.shape[0]
    for i in range(q.shape[0]):
        for k in range(3):
            save3[0, i, k] = q[i, k]
            save3[1, i, k] = v[i, k]
    for c in range(nk):
        isave[c] = ckeys[c]
        fsave[0, c] = cxi[c]
        fsave[1, c] = cpsi[c]
    isave[nk] = cn[0]
    for depth in range(1, max_depth + 1):
        nsub = 2**depth
        ok = True
        counters[C_SUB] += 1
        for s in range(nsub):
            if not implicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x,
                                 walls_nx, par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt / nsub, u_star,
                                 load_k, ws):
                ok = False
                break
        if ok:
            return True
        for i in range(q.shape[0]):
            for k in range(3):
                q[i, k] = save3[0, i, k]
                v[i, k] = save3[1, i, k]
        for c in range(nk):
            ckeys[c] = isave[c]
            cxi[c] = fsave[0, c]
            cpsi[c] = fsave[1, c]
        cn[0] = isave[nk]
    return False


@jit_alloc
def step(implicit, q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
         par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k, max_depth):
    """:func:`advance` with its own workspace (one step called from Python)."""
    ws = workspace(q, a, ckeys.shape[0])
    return advance(implicit, q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x,
                   walls_nx, par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k, max_depth, ws)


@jit_alloc
def run(implicit, q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
        par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, n_steps, u0, u_rate, u_max, k0, k_rate, k_max, watch,
        x_stop, onset_dist, onset_rot, stride, record, max_depth):
    """Advance up to ``n_steps`` steps with ramps ``u* = min(u0 + u_rate t, u_max)`` and
    ``K = min(k0 + k_rate t, k_max)`` (a load ramped up and then held avoids the ringing of a sudden load).

    Body ``watch`` (>= 0) is watched: the first step where its centroid moved ``onset_dist`` or turned
    ``onset_rot`` from its start is the onset; the run stops when its centroid passes ``x_stop``
    (overpass). Every ``stride`` steps a row ``(t, x, y, theta, kinetic energy, contacts)`` of the
    watched body goes to ``record``. Returns ``(status, steps, onset_step, rows, onset_contacts)``:
    status 0 ran out of steps, 1 overpass, 2 a step failed even with sub-steps, 3 non-finite state or
    left the bed; ``onset_contacts`` the number of touching contacts at the onset step.
    """
    dt = par[P_DT]
    ws = workspace(q, a, ckeys.shape[0])
    x0 = q[watch, 0] if watch >= 0 else 0.0
    y0 = q[watch, 1] if watch >= 0 else 0.0
    t0 = q[watch, 2] if watch >= 0 else 0.0
    onset = -1
    onset_contacts = -1
    rows = 0
    for s in range(n_steps):
        t = (s + 0.5) * dt
        ok = advance(implicit, q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x,
                     walls_nx, par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, min(u0 + u_rate * t, u_max),
                     min(k0 + k_rate * t, k_max), max_depth, ws)
        if not ok:
            return 2, s, onset, rows, onset_contacts
        if watch >= 0:
            x, y, th = q[watch, 0], q[watch, 1], q[watch, 2]
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(th)) or y < -10.0 * a[watch]:
                return 3, s + 1, onset, rows, onset_contacts
            if onset < 0 and (math.hypot(x - x0, y - y0) >= onset_dist or abs(th - t0) >= onset_rot):
                onset = s + 1
                onset_contacts = counters[C_CONTACTS]
            if stride > 0 and (s % stride == 0) and rows < record.shape[0]:
                record[rows, 0] = (s + 1) * dt
                record[rows, 1] = x
                record[rows, 2] = y
                record[rows, 3] = th
                record[rows, 4] = 0.5 * mass[watch] * (v[watch, 0] ** 2 + v[watch, 1] ** 2)
                record[rows, 5] = counters[C_CONTACTS]
                rows += 1
            if x >= x_stop:
                return 1, s + 1, onset, rows, onset_contacts
    return 0, n_steps, onset, rows, onset_contacts
