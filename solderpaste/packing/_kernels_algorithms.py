"""numba kernels of the other relaxation algorithms: Jodrey–Tory, Clarke–Wiley, force-biased.

Every kernel works on a *pair list* — the pairs ``i < j`` (in increasing ``(i, j)``) that the
shared cell lists of :mod:`solderpaste.packing._kernels` (:meth:`CellGrid.pairs`) find within a
skin of contact — and its adjacency (CSR). Each kernel has a plain-Python twin in the module of
its algorithm (:mod:`solderpaste.packing.jodrey_tory`, :mod:`~solderpaste.packing.clarke_wiley`,
:mod:`~solderpaste.packing.force_biased`) doing the same floating-point operations in the same
order, so that the two readings fed the same random numbers give the same packing to rounding.

Conventions shared with the twins: the separation ``d = x_i - x_j`` takes the nearest periodic
image as ``d - L floor(d / L + 1/2)``; a walled centre is clamped to ``[f r, L - f r]`` at the
current radius scale ``f``; a periodic centre is wrapped into ``[0, L)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from solderpaste.packing._kernels import kernel

__all__ = ["cw_sweep", "fb_step", "jt_moves", "overlap_stats"]

#: Status codes: all work done, converged, a particle left its list budget (rebuild the list).
DONE, CONVERGED, STALE = 0, 1, 2


@kernel
def _sep(pos, a, b, box, periodic):
    dx = pos[a, 0] - pos[b, 0]
    dy = pos[a, 1] - pos[b, 1]
    dz = pos[a, 2] - pos[b, 2]
    if periodic:
        dx = dx - box[0] * math.floor(dx / box[0] + 0.5)
        dy = dy - box[1] * math.floor(dy / box[1] + 0.5)
        dz = dz - box[2] * math.floor(dz / box[2] + 0.5)
    return dx, dy, dz, math.sqrt(dx * dx + dy * dy + dz * dz)


@kernel
def _place(pos, i, r, box, periodic):
    for k in range(3):
        x = pos[i, k]
        if periodic:
            x = x - box[k] * math.floor(x / box[k])
        else:
            if x < r:
                x = r
            if x > box[k] - r:
                x = box[k] - r
        pos[i, k] = x


@kernel
def _stale(pos, ref, i, budget, box, periodic):
    """Whether particle ``i`` moved more than ``budget`` from its list position."""
    s = 0.0
    for k in range(3):
        d = pos[i, k] - ref[i, k]
        if periodic:
            d = d - box[k] * math.floor(d / box[k] + 0.5)
        s += d * d
    return s > budget * budget


@kernel
def overlap_stats(pos, rad, box, periodic, pi, pj, f, out):
    """At the radius scale ``f``: ``out`` = (summed relative overlap over ordered pairs,
    maximum relative overlap, ordered overlapping pairs, smallest ``l_ij / (r_i + r_j)``)."""
    total = 0.0
    worst = 0.0
    count = 0
    smin = np.inf
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, l = _sep(pos, i, j, box, periodic)
        s = l / (rad[i] + rad[j])
        if s < smin:
            smin = s
        ov = f * (rad[i] + rad[j]) - l
        if ov > 0.0:
            a = ov / (f * rad[i])
            b = ov / (f * rad[j])
            total += a + b
            count += 2
            m = a if a > b else b
            if m > worst:
                worst = m
    out[0] = total
    out[1] = worst
    out[2] = count
    out[3] = smin


# -- Jodrey–Tory ---------------------------------------------------------------------------------
@kernel
def _less(k1, s1, k2, s2):
    return k1 < k2 or (k1 == k2 and s1 < s2)


@kernel
def _push(hk, hs, hp, size, key, stamp, pid):
    c = size
    hk[c] = key
    hs[c] = stamp
    hp[c] = pid
    while c > 0:
        p = (c - 1) // 2
        if _less(hk[c], hs[c], hk[p], hs[p]):
            hk[c], hk[p] = hk[p], hk[c]
            hs[c], hs[p] = hs[p], hs[c]
            hp[c], hp[p] = hp[p], hp[c]
            c = p
        else:
            break
    return size + 1


@kernel
def _pop(hk, hs, hp, size):
    size -= 1
    hk[0] = hk[size]
    hs[0] = hs[size]
    hp[0] = hp[size]
    c = 0
    while True:
        a = 2 * c + 1
        b = a + 1
        m = c
        if a < size and _less(hk[a], hs[a], hk[m], hs[m]):
            m = a
        if b < size and _less(hk[b], hs[b], hk[m], hs[m]):
            m = b
        if m == c:
            break
        hk[c], hk[m] = hk[m], hk[c]
        hs[c], hs[m] = hs[m], hs[c]
        hp[c], hp[m] = hp[m], hp[c]
        c = m
    return size


@njit(cache=True)
def jt_moves(pos, rad, box, periodic, pi, pj, adj_start, adj, ref, budget_scale, f_out,
             step, tol, n_moves, out):
    """Up to ``n_moves`` Jodrey–Tory separations, worst pair first (a binary heap keyed by
    ``(l_ij / (r_i + r_j), push order)``, stale entries skipped); after each the outer scale
    ``f_out`` shrinks by ``0.5^delta step``, ``delta = floor(-log10(f_out - f_in))``.

    ``out`` = (status, moves done, f_out, f_in)."""
    npair = pi.shape[0]
    cap = 2 * npair + 64
    hk = np.empty(cap)
    hs = np.empty(cap, np.int64)
    hp = np.empty(cap, np.int64)
    cur = np.empty(npair, np.int64)
    size = 0
    stamp = 0
    for q in range(npair):
        dx, dy, dz, l = _sep(pos, pi[q], pj[q], box, periodic)
        cur[q] = stamp
        size = _push(hk, hs, hp, size, l / (rad[pi[q]] + rad[pj[q]]), stamp, q)
        stamp += 1
    status = DONE
    done = 0
    f_in = np.inf
    while done < n_moves:
        while size > 0 and hs[0] != cur[hp[0]]:
            size = _pop(hk, hs, hp, size)
        if size == 0:
            f_in = np.inf
            status = CONVERGED
            break
        f_in = hk[0]
        if f_out - f_in <= tol * f_in:
            status = CONVERGED
            break
        q = hp[0]
        size = _pop(hk, hs, hp, size)
        i = pi[q]
        j = pj[q]
        dx, dy, dz, l = _sep(pos, i, j, box, periodic)
        if l > 0.0:
            ux = dx / l
            uy = dy / l
            uz = dz / l
        else:
            ux = 1.0
            uy = 0.0
            uz = 0.0
        shift = 0.5 * (f_out * (rad[i] + rad[j]) - l)
        pos[i, 0] += shift * ux
        pos[i, 1] += shift * uy
        pos[i, 2] += shift * uz
        pos[j, 0] -= shift * ux
        pos[j, 1] -= shift * uy
        pos[j, 2] -= shift * uz
        _place(pos, i, f_out * rad[i], box, periodic)
        _place(pos, j, f_out * rad[j], box, periodic)
        for e in (i, j):
            for t in range(adj_start[e], adj_start[e + 1]):
                p = adj[t]
                ex, ey, ez, lp = _sep(pos, pi[p], pj[p], box, periodic)
                if size >= cap:  # compact: keep only the live entries
                    live = 0
                    for c in range(size):
                        if hs[c] == cur[hp[c]]:
                            hk[live] = hk[c]
                            hs[live] = hs[c]
                            hp[live] = hp[c]
                            live += 1
                    size = 0
                    for c in range(live):
                        size = _push(hk, hs, hp, size, hk[c], hs[c], hp[c])
                cur[p] = stamp
                size = _push(hk, hs, hp, size, lp / (rad[pi[p]] + rad[pj[p]]), stamp, p)
                stamp += 1
        done += 1
        gap = f_out - f_in
        delta = 0
        if gap < 1.0:
            delta = int(math.floor(-math.log10(gap)))
        # Towards the inner scale, never past it (as the plain reading does).
        f_out = max(f_out - 0.5 ** delta * step, f_in)
        if _stale(pos, ref, i, budget_scale * rad[i], box, periodic) or \
                _stale(pos, ref, j, budget_scale * rad[j], box, periodic):
            status = STALE
            break
    out[0] = status
    out[1] = done
    out[2] = f_out
    out[3] = f_in


# -- Clarke–Wiley --------------------------------------------------------------------------------
@kernel
def _own_overlap(pos, rad, box, periodic, i, nbr_start, nbr):
    """Summed overlap depth [m] of particle ``i``, its largest relative overlap and the vector
    sum of its overlaps (pointing away from the neighbours)."""
    total = 0.0
    worst = 0.0
    vx = 0.0
    vy = 0.0
    vz = 0.0
    for t in range(nbr_start[i], nbr_start[i + 1]):
        j = nbr[t]
        dx, dy, dz, l = _sep(pos, i, j, box, periodic)
        ov = rad[i] + rad[j] - l
        if ov > 0.0:
            total += ov
            m = ov / min(rad[i], rad[j])
            if m > worst:
                worst = m
            if l > 0.0:
                vx += ov * dx / l
                vy += ov * dy / l
                vz += ov * dz / l
    return total, worst, vx, vy, vz


@kernel
def cw_sweep(pos, rad, box, periodic, order, start, nbr_start, nbr, ref, budget_scale, step,
             max_halvings, limit, decrease, out):
    """A Clarke–Wiley sweep from ``order[start]``: each overlapped particle tries the move
    ``step * (vector sum of its overlaps)``, halving it up to ``max_halvings`` times, and keeps
    the first trial that lowers its summed overlap without any of its overlaps exceeding
    ``limit`` (the largest relative overlap before the sweep). ``out`` = (status, next index,
    accepted moves)."""
    n = order.shape[0]
    t = start
    status = DONE
    while t < n:
        i = order[t]
        t += 1
        total, worst, vx, vy, vz = _own_overlap(pos, rad, box, periodic, i, nbr_start, nbr)
        if total <= 0.0:
            continue
        x0 = pos[i, 0]
        y0 = pos[i, 1]
        z0 = pos[i, 2]
        a = step
        for h in range(max_halvings + 1):
            pos[i, 0] = x0 + a * vx
            pos[i, 1] = y0 + a * vy
            pos[i, 2] = z0 + a * vz
            _place(pos, i, rad[i], box, periodic)
            t2, w2, ux, uy, uz = _own_overlap(pos, rad, box, periodic, i, nbr_start, nbr)
            if (t2 < total or not decrease) and w2 <= limit:
                out[2] += 1
                break
            pos[i, 0] = x0
            pos[i, 1] = y0
            pos[i, 2] = z0
            a = 0.5 * a
        if _stale(pos, ref, i, budget_scale * rad[i], box, periodic):
            status = STALE
            break
    out[0] = status
    out[1] = t


# -- force-biased --------------------------------------------------------------------------------
@kernel
def fb_step(pos, rad, box, periodic, pi, pj, f_out, eps, ref, budget_scale, disp, out):
    """One force-biased iteration (all particles at once): every pair overlapping at the
    outer scale pushes its two particles apart with ``eps p_ij d_ij / 2``,
    ``p_ij = 1 - l_ij^2 / d_ij^2``, ``d_ij = f_out (r_i + r_j)``, shared in inverse proportion to
    size. ``out[0]`` = STALE if a particle left its list budget, else DONE."""
    n = rad.shape[0]
    for i in range(n):
        disp[i, 0] = 0.0
        disp[i, 1] = 0.0
        disp[i, 2] = 0.0
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, l = _sep(pos, i, j, box, periodic)
        d = f_out * (rad[i] + rad[j])
        if l < d:
            p = 1.0 - (l * l) / (d * d)
            mag = 0.5 * eps * p * d
            if l > 0.0:
                ux = dx / l
                uy = dy / l
                uz = dz / l
            else:
                ux = 1.0
                uy = 0.0
                uz = 0.0
            wi = 2.0 * rad[j] / (rad[i] + rad[j])
            wj = 2.0 * rad[i] / (rad[i] + rad[j])
            disp[i, 0] += mag * wi * ux
            disp[i, 1] += mag * wi * uy
            disp[i, 2] += mag * wi * uz
            disp[j, 0] -= mag * wj * ux
            disp[j, 1] -= mag * wj * uy
            disp[j, 2] -= mag * wj * uz
    status = DONE
    for i in range(n):
        pos[i, 0] += disp[i, 0]
        pos[i, 1] += disp[i, 1]
        pos[i, 2] += disp[i, 2]
        _place(pos, i, f_out * rad[i], box, periodic)
        if _stale(pos, ref, i, budget_scale * rad[i], box, periodic):
            status = STALE
    out[0] = status
