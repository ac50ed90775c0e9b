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

from .._jit import jit
from ..flow import _laminar_height, _turbulent_factor
from ..hydrodynamics import drag_lift_kernel
from .contact import pair_geometry, wall_geometry

GRAVITY, BUOYANCY, DRAG, LIFT, NORMAL, FRICTION, WALLS, LOAD = 1, 2, 4, 8, 16, 32, 64, 128

# indices of the scalar parameter vector `par`
P_DT, P_KN, P_KT, P_MU, P_MUW, P_G, P_RHOF, P_NU, P_REGIME, P_LEVEL, P_Y0, P_KAPPA, P_NEWTON_TOL, P_MAXIT = range(14)
N_PAR = 14
# counters: evaluations of drag, of lift, Newton iterations, failed steps, sub-steps, contacts
C_DRAG, C_LIFT, C_NEWTON, C_FAIL, C_SUB, C_CONTACTS = range(6)


@jit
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


@jit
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


@jit
def broad_phase(q, dyn, a, walls_x, walls_nx, margin, flags, keys):
    """Candidate pairs by sweep-and-prune along x on bounding circles (radius a). Sorted pair keys.

    A key is ``i * (n + nw) + j`` with ``i < j``; ``j >= n`` is wall ``j - n``. Static pairs are skipped.
    Returns the number of keys written.
    """
    n = q.shape[0]
    nw = walls_x.shape[0]
    lo = np.empty(n)
    for i in range(n):
        lo[i] = q[i, 0] - a[i]
    order = np.argsort(lo)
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
    keys[:m].sort()
    return m


@jit
def _find(root, i):
    # union-find root with path halving
    while root[i] != i:
        root[i] = root[root[i]]
        i = root[i]
    return i


@jit
def _candidates(q, v, dyn, a, walls_x, walls_nx, dt, flags, keys):
    """Candidate contacts of a step: the broad phase with a margin that covers the step's motion."""
    vmax = 0.0
    amin = 1e300
    for i in range(q.shape[0]):
        amin = min(amin, a[i])
        if dyn[i]:
            vmax = max(vmax, abs(v[i, 0]) + abs(v[i, 1]) + abs(v[i, 2]) * a[i])
    return broad_phase(q, dyn, a, walls_x, walls_nx, 2.0 * dt * vmax + 0.25 * amin, flags, keys)


@jit
def _geometry(key, q, a, b, walls_x, walls_nx, psi0, out):
    """Gap and generalized gradients of one candidate contact at positions q.

    ``out`` receives ``[g, gi0..gi2, gj0..gj2, ti0..ti2, tj0..tj2, psi, i, j]`` (gradients of the
    normal gap and of the tangential displacement with respect to (x, y, theta) of i and of j).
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
        out[0] = g
        for k in range(1, 7):
            out[k] = 0.0
        out[4], out[5], out[6] = nx, ny, rx * ny - ry * nx
        for k in range(7, 10):
            out[k] = 0.0
        out[10], out[11], out[12] = tx, ty, rx * ty - ry * tx
        out[13] = 0.0
        out[14] = -1.0
        out[15] = i
        return True
    g, nx, ny, xx, xy, yx, yy, psi, ok = pair_geometry(q[i, 0], q[i, 1], q[i, 2], a[i], b[i],
                                                       q[j, 0], q[j, 1], q[j, 2], a[j], b[j], psi0)
    tx, ty = -ny, nx
    rix, riy = xx - q[i, 0], xy - q[i, 1]
    rjx, rjy = yx - q[j, 0], yy - q[j, 1]
    out[0] = g
    out[1], out[2], out[3] = -nx, -ny, -(rix * ny - riy * nx)
    out[4], out[5], out[6] = nx, ny, rjx * ny - rjy * nx
    out[7], out[8], out[9] = -tx, -ty, -(rix * ty - riy * tx)
    out[10], out[11], out[12] = tx, ty, rjx * ty - rjy * tx
    out[13] = psi
    out[14] = i
    out[15] = j
    return ok


@jit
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


@jit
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


@jit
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


@jit
def _term(terms, nt, coef, bi, bj, u, w):
    # one rank-one Jacobian term coef * u w^T over the dofs of bodies bi (< 0: a wall) and bj
    terms[nt, 0] = coef
    terms[nt, 1] = bi
    terms[nt, 2] = bj
    for k in range(6):
        terms[nt, 3 + k] = u[k]
        terms[nt, 9 + k] = w[k]
    return nt + 1


@jit
def _contact_forces(cl, geo0, geo1, q0, q1, mass, inertia, didx, xi0, par, flags, fout, xi1, terms, nterm_out, dt):
    """Energy-consistent contact forces over a step, and their Jacobian terms.

    Normal: the discrete gradient of the penalty energy ``V(g) = K_N <-g>^2 / 2``,
    ``N = -(V(g1) - V(g0)) / (g1 - g0)``, along the mean gap gradient corrected so that its work over
    the step is exactly ``V(g0) - V(g1)``: continuous in the end gap ``g1`` (V is C^1), so the step
    equations have a solution even when a contact closes or opens inside the step.
    Tangential: the spring ``K_T xi`` capped at the Coulomb force ``mu K_N <-g1>`` (return mapping),
    applied at its mean over the step.
    """
    kn, kt = par[P_KN], par[P_KT]
    nt = 0
    gbar = np.empty(6)
    gt = np.empty(6)
    for c in cl:  # the contacts of the islands still iterating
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
            gbar[k] = 0.5 * (geo0[c, 1 + k] + geo1[c, 1 + k])
        dqg = 0.0
        wdq = 0.0
        for k in range(3):
            mk_i = (mass[bi] if k < 2 else inertia[bi]) if not is_wall else 0.0
            mk_j = mass[bj] if k < 2 else inertia[bj]
            dqi = q1[bi, k] - q0[bi, k] if not is_wall else 0.0
            dqj = q1[bj, k] - q0[bj, k]
            dqg += gbar[k] * dqi + gbar[3 + k] * dqj
            wdq += mk_i * dqi * dqi + mk_j * dqj * dqj
        defect = (g1 - g0) - dqg
        if wdq > 0.0:
            for k in range(3):
                if not is_wall:
                    gbar[k] += defect * (mass[bi] if k < 2 else inertia[bi]) * (q1[bi, k] - q0[bi, k]) / wdq
                gbar[3 + k] += defect * (mass[bj] if k < 2 else inertia[bj]) * (q1[bj, k] - q0[bj, k]) / wdq
        for k in range(3):
            if not is_wall and didx[bi] >= 0:
                fout[bi, k] += nbar * gbar[k]
            if didx[bj] >= 0:
                fout[bj, k] += nbar * gbar[3 + k]
        nt = _term(terms, nt, -0.5 * dt * dt * dn, bi, bj, gbar, geo1[c, 1:7])
        if flags & FRICTION:
            mu = par[P_MUW] if is_wall else par[P_MU]
            ds = 0.0
            for k in range(6):
                gt[k] = 0.5 * (geo0[c, 7 + k] + geo1[c, 7 + k])
            for k in range(3):
                if not is_wall:
                    ds += gt[k] * (q1[bi, k] - q0[bi, k])
                ds += gt[3 + k] * (q1[bj, k] - q0[bj, k])
            t0 = kt * xi0[c]
            t1 = t0 + kt * ds
            cap = mu * kn * max(-g1, 0.0)
            if abs(t1) <= cap:  # stick: the spring at its mean force over the step
                tbar = 0.5 * (t0 + t1)
                nt = _term(terms, nt, 0.25 * kt * dt * dt, bi, bj, gt, gt)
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
                nt = _term(terms, nt, 0.5 * dt * dt * d_ds, bi, bj, gt, gt)
                if g1 < 0.0:
                    nt = _term(terms, nt, -0.5 * dt * dt * d_t1 * sgn * mu * kn, bi, bj, gt, geo1[c, 1:7])
            xi1[c] = t1 / kt if g1 < 0.0 else 0.0
            for k in range(3):
                if not is_wall and didx[bi] >= 0:
                    fout[bi, k] -= tbar * gt[k]
                if didx[bj] >= 0:
                    fout[bj, k] -= tbar * gt[3 + k]
    nterm_out[0] = nt


@jit
def _first_kink(cl, geo0, geo1, q0, q1, delta, didx, xi0, par, flags, dt, lam_body):
    """Per body, the fraction in (0, 1] of its Newton step up to the first kink of its contact forces.

    The forces are smooth except where an end gap changes sign or a spring reaches its Coulomb cap.
    A body's Newton step that would cross such a kink stops on it (the next step starts on the other
    side with the right Jacobian): this removes the cycling of plain Newton on these piecewise-smooth
    equations. Per body, so that the kinks of many independent contacts do not slow each other down.
    The caller resets ``lam_body`` of the bodies concerned to 1.
    """
    kn, kt = par[P_KN], par[P_KT]
    for c in cl:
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


@jit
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


@jit
def _solve_newton(terms, nt, didx, mdiag, rhs, jac):
    """Solve (M + sum of rank-one terms) x = rhs: dense for small systems (``jac`` is the work
    matrix), BiCGSTAB otherwise."""
    ndof = rhs.shape[0]
    if ndof <= 90:
        jac[:, :] = 0.0
        for d in range(ndof):
            jac[d, d] = mdiag[d]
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
    blocks = np.zeros((nb, 3, 3))
    for d in range(nb):
        for k in range(3):
            blocks[d, k, k] = mdiag[3 * d + k]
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

    x = np.zeros(ndof)
    r = rhs.copy()
    rhat = r.copy()
    rho = alpha = omega = 1.0
    vv = np.zeros(ndof)
    p = np.zeros(ndof)
    ph = np.zeros(ndof)
    sh = np.zeros(ndof)
    bnorm = math.sqrt(np.sum(rhs * rhs))
    if bnorm == 0.0:
        rhs[:] = 0.0
        return True
    for _ in range(4 * ndof + 50):
        rho_new = np.sum(rhat * r)
        if rho_new == 0.0:
            break
        beta = (rho_new / rho) * (alpha / omega)
        rho = rho_new
        p = r + beta * (p - omega * vv)
        for d in range(nb):
            ph[3 * d:3 * d + 3] = blocks[d] @ p[3 * d:3 * d + 3]
        vv = mdiag * ph
        _apply_terms(terms, nt, didx, ph, vv)
        alpha = rho / np.sum(rhat * vv)
        s = r - alpha * vv
        for d in range(nb):
            sh[3 * d:3 * d + 3] = blocks[d] @ s[3 * d:3 * d + 3]
        tt = mdiag * sh
        _apply_terms(terms, nt, didx, sh, tt)
        tts = np.sum(tt * tt)
        omega = np.sum(tt * s) / tts if tts > 0.0 else 0.0
        x += alpha * ph + omega * sh
        r = s - omega * tt
        if math.sqrt(np.sum(r * r)) <= 1e-13 * bnorm:
            rhs[:] = x
            return True
        if omega == 0.0:
            break
    rhs[:] = x
    return math.sqrt(np.sum(r * r)) <= 1e-9 * bnorm


@jit
def _all_geometry(m, keys, q, a, b, walls_x, walls_nx, psi_in, geo):
    ok = True
    for c in range(m):
        if not _geometry(keys[c], q, a, b, walls_x, walls_nx, psi_in[c], geo[c]):
            ok = False
    return ok


@jit
def implicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
                  par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k):
    """One step of the implicit energy-consistent midpoint scheme (Eq. 12), solved by Newton.

    Unknown: the mid-step velocity ``w``; ``q1 = q0 + dt w``, ``v1 = 2 w - v0`` and
    ``M w = M v0 + dt/2 F`` with F the discrete-gradient contact forces over the step, the spring or
    Coulomb friction, and the gravity, buoyancy, fluid and load forces at the start of the step (smooth,
    not stiff). Newton steps stop at the kinks of the piecewise-smooth contact forces. Without friction and fluid the step conserves the total energy to the
    Newton tolerance. Returns True on convergence; the state changes only then.
    """
    n = q.shape[0]
    fext = np.zeros((n, 3))
    external_forces(q, dyn, a, b, mass, vol, deq, axial, broad, loaded, par, gx, gw, u_star, load_k, flags,
                    counters, fext)
    contacts_on = (flags & NORMAL) != 0
    m = 0
    cap = ckeys.shape[0]
    keys = np.empty(cap, dtype=np.int64)
    if contacts_on:
        m = _candidates(q, v, dyn, a, walls_x, walls_nx, dt, flags, keys)
    xi0 = np.empty(m)
    psi0 = np.empty(m)
    _merge_history(keys, m, ckeys, cxi, cpsi, cn[0], xi0, psi0)
    geo0 = np.empty((m, 16))
    geo1 = np.empty((m, 16))
    _all_geometry(m, keys, q, a, b, walls_x, walls_nx, psi0, geo0)
    psi_warm = np.empty(m)
    for c in range(m):
        psi_warm[c] = geo0[c, 13]
    w = np.zeros_like(v)  # quasi-static start: resting contacts ring at the step rate, w stays small
    q1 = q.copy()
    xi1 = np.zeros(m)
    terms = np.zeros((3 * m + 1, 15))
    nterm = np.zeros(1, dtype=np.int64)
    f = np.zeros((n, 3))
    tol = par[P_NEWTON_TOL]
    vscale = par[P_G] * dt
    converged = False
    kinks_body = np.zeros(n, dtype=np.int64)
    lam_body = np.ones(n)
    # islands: dynamic bodies joined by candidate contacts; their step equations do not couple, so
    # an island that has converged is frozen while the others iterate
    root = np.arange(n)
    for c in range(m):
        bi, bj = int(geo0[c, 14]), int(geo0[c, 15])
        if bi >= 0 and dyn[bi] and dyn[bj]:
            ri, rj = _find(root, bi), _find(root, bj)
            if ri != rj:
                root[max(ri, rj)] = min(ri, rj)
    for i in range(n):
        root[i] = _find(root, i)
    done = np.zeros(n, dtype=np.bool_)  # indexed by island root
    for i in range(n):
        if not dyn[i]:
            done[i] = True
    isl_w = np.zeros(n)
    isl_r = np.zeros(n)
    isl_d = np.zeros(n)
    isl_k = np.zeros(n, dtype=np.bool_)
    # the bodies and contacts still iterating, compacted as islands converge, so that the last
    # iterations of a few slow islands cost in proportion to them, not to the scene
    live = np.empty(n, dtype=np.int64)
    nl = 0
    for i in range(n):
        if dyn[i]:
            live[nl] = i
            nl += 1
    livec = np.arange(m)
    nlc = m
    didx_l = np.full(n, -1, dtype=np.int64)
    rhs_all = np.empty(3 * nl)
    mdiag_all = np.empty(3 * nl)
    jac_all = np.empty((min(3 * nl, 90), min(3 * nl, 90)))  # the dense path, once few bodies are left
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
        cl = livec[:nlc]
        for li in range(nl):
            i = live[li]
            for k in range(3):
                q1[i, k] = q[i, k] + dt * w[i, k]
                f[i, k] = fext[i, k]
        for c in cl:
            _geometry(keys[c], q1, a, b, walls_x, walls_nx, psi_warm[c], geo1[c])
        nterm[0] = 0
        if contacts_on:
            _contact_forces(cl, geo0, geo1, q, q1, mass, inertia, didx_l, xi0, par, flags, f, xi1, terms, nterm, dt)
        ndl = 3 * nl
        rhs_l = rhs_all[:ndl]
        mdiag_l = mdiag_all[:ndl]
        for li in range(nl):
            r_i = root[live[li]]
            isl_w[r_i] = 0.0
            isl_r[r_i] = 0.0
            isl_d[r_i] = 0.0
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
        if not _solve_newton(terms, nterm[0], didx_l, mdiag_l, rhs_l, jac_l):
            break
        if contacts_on:
            # stop just past the first kink, so that the next Jacobian is the one of the far side;
            # each body has a budget of such stops, after which it takes full Newton steps
            for li in range(nl):
                lam_body[live[li]] = 1.0
            _first_kink(cl, geo0, geo1, q, q1, rhs_l, didx_l, xi0, par, flags, dt, lam_body)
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
                if not isl_k[r_i] and isl_d[r_i] <= tol * max(isl_w[r_i], vscale):
                    done[r_i] = True
                else:
                    all_done = False
        if all_done:
            converged = True
            break
    if converged and m > 0:
        # a step may not carry a body through another: a body near others that moves more than a
        # quarter of its minor semi-axis in one step is retried with sub-steps
        near = np.zeros(n, dtype=np.bool_)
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
        _contact_forces(livec, geo0, geo1, q, q1, mass, inertia, didx, xi0, par, flags, f, xi1, terms, nterm, dt)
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


@jit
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
        m = _candidates(q, v, dyn, a, walls_x, walls_nx, dt, flags, keys)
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


@jit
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


@jit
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
    geo = np.empty(16)
    for c in range(cn[0]):
        _geometry(ckeys[c], q, a, b, walls_x, walls_nx, cpsi[c], geo)
        if geo[0] < 0.0 and (flags & NORMAL):
            e += 0.5 * par[P_KN] * geo[0] ** 2
        e += 0.5 * par[P_KT] * cxi[c] ** 2
    return e


@jit
def advance(implicit, q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
            par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k, max_depth):
    """One step of size dt; if Newton fails, retry as 2, 4, ... sub-steps (up to 2**max_depth).

    Never accepts a step that did not converge: returns False (state unchanged) if every retry fails.
    """
    if not implicit:
        return explicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x,
                             walls_nx, par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k)
    if implicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x, walls_nx,
                     par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt, u_star, load_k):
        return True
    q_save, v_save = q.copy(), v.copy()
    k_save, x_save, p_save, n_save = ckeys.copy(), cxi.copy(), cpsi.copy(), cn[0]
    for depth in range(1, max_depth + 1):
        nsub = 2**depth
        ok = True
        counters[C_SUB] += 1
        for s in range(nsub):
            if not implicit_step(q, v, dyn, didx, a, b, mass, inertia, vol, deq, axial, broad, loaded, walls_x,
                                 walls_nx, par, gx, gw, flags, counters, ckeys, cxi, cpsi, cn, dt / nsub, u_star,
                                 load_k):
                ok = False
                break
        if ok:
            return True
        q[:] = q_save
        v[:] = v_save
        ckeys[:] = k_save
        cxi[:] = x_save
        cpsi[:] = p_save
        cn[0] = n_save
    return False


@jit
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
                     min(k0 + k_rate * t, k_max), max_depth)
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
