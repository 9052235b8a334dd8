"""numba kernels of the packing family: a multi-level cell list and the relaxation sweeps.

The neighbour search
--------------------
Particles are put into *levels* by radius: level ``k`` holds the radii in
``(r_max / 2^(k+1), r_max / 2^k]`` (the last level everything smaller). Each level has its own
grid of cells at least one largest diameter of that level wide (wider where the level is
sparse, so that there are never more cells than particles). A search around a point with a
reach ``a`` (e.g. ``a = r_i`` for the overlaps of particle ``i``) visits, on every level ``k``,
the cells within ``a + r_max,k`` of the point: every particle ``j`` of that level with
``l_ij < a + r_j`` is found, however large or small ``i`` is against ``j`` — a large particle
sees every small one it overlaps, and a small one never scans the cells of the large. For equal
spheres there is one level and the search is the usual 27 cells. The cost of a sweep is O(N)
for any distribution whose number of levels is bounded (at most :data:`MAX_LEVELS`; a size
ratio of 4000 is twelve levels).

The cells are kept exact while the particles move: a relocated particle that leaves its cell is
moved to its new one at once (the sweeps are Gauss-Seidel: each particle sees the others where
they are now). At every rebuild (after a box expansion) the particle arrays are re-sorted by
level and cell, the cells of a level along a Z-order (Morton) curve, so that the particles of
a cell lie together in memory and its neighbours in every direction lie near; :class:`CellGrid`
hides this order (*slots*) behind the particles' own indices (*ids*), which stay the caller's.

Neighbour lists
---------------
Late in a relaxation the particles move by 1e-4 radii per sweep while every one still touches
several others, so a sweep would spend its time searching cells for the same few neighbours.
When the moves are small the grid also keeps a Verlet list per particle, built at the list
positions ``x_L``: every ``j`` with ``l_ij < (r_i + r_j)(1 + h)``, ``h = skin / 2``, in
increasing id. A particle may move ``b_i = h r_i`` (a Euclidean distance) from its list
position; while every particle is within its budget the lists hold every pair that can
overlap, since ``|l_ij - l_L,ij| <= |x_i - x_L,i| + |x_j - x_L,j|``. A particle that overshoots its
budget, or grows, is *re-listed*: its list is made anew where it is (with the margin
``b_i + 2 b_j`` for the neighbours' own remaining budgets) and it is inserted into its
neighbours' lists, which have some spare room. Where that fails (a list is full), the particle
*escapes*: it and every particle it may come near (*marked*) search the cells instead, until
the lists are rebuilt. Which way a particle finds its neighbours changes nothing in the result:
both ways find exactly the particles it overlaps, and sum them in increasing id.

The sweep order, memory and two threads
---------------------------------------
The thesis sweeps the particles in a random order (5.3.2 A), and so does every sweep here:
the result is that of the random order. Executed in that order, though, each particle is a
jump to another place in memory, and above about 10^4 particles the sweep waits on memory
more than it computes. A large packing whose lists are in use and whose moves are small
therefore runs each sweep along a *plan* (:func:`_plan_parts`, :func:`_sweep_part`): a
particle reads only the particles of its list (the lists are kept symmetric), so it may run
as soon as those of them that come before it in the random order have run and before those
that come after it, wherever the others are; the plan takes the particles in slot (spatial)
order under that rule. Every particle then reads exactly the centres it reads in the random
order, and the packing is the same to the last bit. The plan is made once for a sweep order
and reused while the lists stay as they are (the ten sweeps of a block share their order); a
particle about to leave its list budget, which could make its list miss a neighbour, makes
the sweep give up, put the centres back and run in the random order.

From :attr:`CellGrid.THREAD_MIN_N` particles on, where two processors are free
(:func:`sweep_threads`, ``SOLDERPASTE_THREADS``), the plan may have two parts, the two halves
of the box across its longest side, and two threads run them at once. Whether a block of
sweeps does is measured, not assumed (:class:`~solderpaste.packing._threads.ThreadChoice`):
on some machines the second thread does not pay, and the blocks then run in one;
``SOLDERPASTE_THREADS`` = 1 or 2 fixes the count. A particle with a
predecessor in the other half waits until that one is done (a flag per particle, written with
release and read with acquire ordering). The second thread is kept from sweep to sweep
(:class:`_SweepServer`): it waits for its next part spinning in a kernel that holds no GIL,
for half a millisecond, before it sleeps, so that handing it a part costs about a
microsecond instead of a sleeping thread's wake-up. Up to :attr:`CellGrid.SWEEP_ORDER_MAX_N` particles
each half runs in the random order itself (:func:`_rank_parts`): no walk to plan, only a mark
(``cross``) on each particle listed across the seam, which a re-listing keeps up to date
instead of asking for a plan anew; beyond, where the data no longer fit in the caches, the two
halves are walks through space planned side by side. The two never wait for each other at
once: in the random order, each thread waits only for an earlier particle than the one it has
reached, and the other, which has done all its own earlier ones, waits for none of them; a
walk's order of all the particles is itself a valid sweep order. The
centres each particle reads are still exactly those of the random order: the packing does not
depend on the number of threads, nor on how the threads are scheduled.

The 'grow' step, in the random order too, first marks in slot order the few particles it
can act on (away from the walls, with at most ``max_contacts`` overlaps); a particle that
grows marks its neighbourhood, and the unmarked particles are passed over without a look
at their data, with the result a look would give. :func:`_measure` visits the particles in
slot order and adds their sums in increasing id.

Branches
--------
Near its tolerance about half of a particle's listed neighbours overlap it, and whether the
next one does is a coin toss to the processor's branch predictor: a mispredicted test cost a
sweep of 3000 particles more than its arithmetic (perf, on the JIT code). The sweeps' list
sums (:func:`_list_sums`) therefore compute every listed neighbour's terms, or exact zeros,
in a loop without a branch that the compiler vectorises (from a copy of the neighbours'
centres side by side, without which it may not), and add them up in list order afterwards;
the cell search keeps its near candidates by moving a write position instead of testing,
and short neighbour sets are sorted by id by counting ranks. Each gives the plain reading's
values to the bit.

Agreement with the plain reading
--------------------------------
Every kernel sums the contributions of a particle's neighbours in increasing id, exactly as
:mod:`solderpaste.packing.reference` does with its O(N^2) scan, and uses the same
floating-point operations in the same order (no ``fastmath``; a term of a neighbour that does
not overlap is an exact zero, which changes no sum), so the two readings, fed the same random
numbers, give the same packing to the last bit on the machines we test (and to rounding in
any case).
"""

from __future__ import annotations

import math
import os
import platform
import threading
import time
import weakref

import numpy as np
from llvmlite import ir as llvm_ir
from numba import njit
from numba.core import cgutils, types
from numba.extending import intrinsic

__all__ = ["CellGrid", "MAX_LEVELS", "sweep_threads"]


def _borrowing_options() -> dict:
    """numba options of the kernels that allocate nothing: compiled without the runtime's
    reference counts (numba's ``_nrt=False``) where this numba has the option.

    Every kernel here only borrows the arrays it is given. Compiled with reference counts, a
    kernel that takes arrays (or tuples of them) increments and decrements each one's count
    on every call, and inside loops wherever the compiler's pruning cannot pair them (a cell
    search paid some 40 a particle): atomic instructions, each a barrier to the memory
    accesses around it, contended where two threads sweep. Measured at 2x10^4 particles,
    they took a quarter of a sweep that searches the cells (perf) and made 'grow''s screen
    15 times as slow."""
    try:
        from numba.core.cpu import CPUTargetOptions
    except ImportError:  # pragma: no cover - another numba layout
        return {}
    return {"_nrt": False} if hasattr(CPUTargetOptions, "_nrt") else {}


#: The decorator of every kernel that allocates no array (see :func:`_borrowing_options`);
#: :func:`_build`, which allocates the grid, keeps plain ``njit``. Inlined helpers
#: (``inline="always"``) take the setting of the kernel they are inlined into.
kernel = njit(cache=True, **_borrowing_options())
#: The same, releasing the GIL (the kernels a second thread runs).
kernel_nogil = njit(cache=True, nogil=True, **_borrowing_options())
#: The sweeps: as :data:`kernel` and :data:`kernel_nogil`, with numpy's error model (a float
#: division by zero gives inf or nan instead of raising: every division of theirs is guarded,
#: and without the check the branch-free list sums compile to a vector loop).
sweep_kernel = njit(cache=True, error_model="numpy", **_borrowing_options())
sweep_kernel_nogil = njit(cache=True, nogil=True, error_model="numpy", **_borrowing_options())


def threads_setting() -> int | None:
    """The thread count ``SOLDERPASTE_THREADS`` fixes (at least 1; 1 where it is not a
    number), or None where it is unset: then the grid chooses (:class:`CellGrid`)."""
    value = os.environ.get("SOLDERPASTE_THREADS", "").strip()
    if not value:
        return None
    try:
        return max(1, int(value))
    except ValueError:
        return 1


def sweep_threads() -> int:
    """Threads a large packing's planned sweeps may use: ``SOLDERPASTE_THREADS`` where set
    (1 turns the second thread off; the packing is the same to the bit either way), else
    the processors this process may run on, at most 2."""
    fixed = threads_setting()
    if fixed is not None:
        return fixed
    try:
        return min(2, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on every platform
        return min(2, os.cpu_count() or 1)

#: The most radius levels of a cell list (radius ratio 2 per level).
MAX_LEVELS = 12
#: A rejection test that is cheap and never rejects a true overlap: a pair with
#: ``sqrt(d2) < rr`` has ``d2 < rr^2 (1 + 4 eps)``.
_REJECT = 1.0 + 1e-9
#: Listed neighbours a sweep's list sums take per run (the length of their scratch).
LIST_RUN = 64
#: Neighbour sets up to this size are sorted by id by counting ranks (see _sort_by_id).
SORT_RANK_MAX = 24
#: Status codes of the kernels.
OK, OVERFLOW, NONPOSITIVE, ABORTED, WAITING = 0, 1, 2, 3, 4
#: Turns a thread of a planned sweep spins on a neighbour in the other part before it
#: gives the processor away (and tries again).
SPIN_LIMIT = 1 << 18
#: Particle modes with lists: listed, marked (searches the cells), escaped (searches the cells
#: and marks the particles it comes near).
LISTED, MARKED, ESCAPED = 0, 1, 2
#: A sweep counts the moves longer than this fraction of the list budget (stats[4]).
QUARTER = 0.25
#: How many places ahead a random-order sweep asks for a particle's own data, its list and
#: its neighbours' centres.
PREFETCH_FAR, PREFETCH_MID, PREFETCH_NEAR = 24, 16, 8


# -- grid construction --------------------------------------------------------------------------
@njit(cache=True)
def _build(pos, rad, box, max_levels, room, room_fraction, morton):
    """Levels, cells and the slot order (by level, then cell) of a new grid."""
    n = rad.shape[0]
    r_max = rad.max()
    r_min = rad.min()
    n_lev = 1
    if r_max > r_min:
        n_lev = min(max_levels, int(math.floor(math.log2(r_max / r_min))) + 1)
    level = np.empty(n, np.int64)
    for i in range(n):
        k = int(math.floor(math.log2(r_max / rad[i])))
        level[i] = min(max(k, 0), n_lev - 1)
    lvl_rmax = np.zeros(n_lev)
    lvl_count = np.zeros(n_lev, np.int64)
    for i in range(n):
        k = level[i]
        lvl_count[k] += 1
        if rad[i] > lvl_rmax[k]:
            lvl_rmax[k] = rad[i]
    volume = box[0] * box[1] * box[2]
    lvl_inv = np.empty((n_lev, 3))
    lvl_n = np.empty((n_lev, 3), np.int64)
    lvl_off = np.zeros(n_lev + 1, np.int64)
    for k in range(n_lev):
        width = 2.0 * lvl_rmax[k]
        if lvl_count[k] > 0:
            # A sparse level gets wider cells: never more cells than particles.
            width = max(width, (volume / lvl_count[k]) ** (1.0 / 3.0))
        cells = 1
        for a in range(3):
            m = 1
            if width > 0.0:
                m = max(1, int(math.floor(box[a] / width)))
            lvl_n[k, a] = m
            lvl_inv[k, a] = m / box[a]  # the inverse cell width
            cells *= m
        lvl_off[k + 1] = lvl_off[k] + cells
    total = lvl_off[n_lev]
    cell_of = np.empty(n, np.int64)
    counts = np.zeros(total, np.int64)
    for i in range(n):
        c = _cell_index(level[i], pos[i, 0], pos[i, 1], pos[i, 2], lvl_inv, lvl_n, lvl_off)
        cell_of[i] = c
        counts[c] += 1
    # The slots go cell by cell along a Z-order (Morton) curve of each level's cells: the
    # neighbours of a particle then sit near it in memory in all three directions, not only
    # along x (a scan in slot order keeps a small neighbourhood in the caches).
    key = np.empty(total, np.int64)
    for k in range(n_lev):
        m0, m1 = lvl_n[k, 0], lvl_n[k, 1]
        for c in range(lvl_off[k + 1] - lvl_off[k]):
            ix = c % m0
            iy = (c // m0) % m1
            iz = c // (m0 * m1)
            key[lvl_off[k] + c] = ((k << 60) | _morton(ix, iy, iz)) if morton else lvl_off[k] + c
    cell_order = np.argsort(key)
    start = np.zeros(total + 1, np.int64)  # the first slot of each cell
    p = 0
    for q in range(total):
        c = cell_order[q]
        start[c] = p
        p += counts[c]
    start[total] = p
    fill = start[:total].copy()
    perm = np.empty(n, np.int64)  # perm[new slot] = old slot
    for i in range(n):
        c = cell_of[i]
        perm[fill[c]] = i
        fill[c] += 1
    cap = 1
    for c in range(total):
        if counts[c] > cap:
            cap = counts[c]
    cap = cap + max(room, int(room_fraction * cap))  # room to move in before a rebuild
    members = np.full((total, cap), -1, np.int32)
    new_cell = np.empty(n, np.int64)
    new_level = np.empty(n, np.int64)
    for s in range(n):
        i = perm[s]
        c = cell_of[i]
        members[c, s - start[c]] = s
        new_cell[s] = c
        new_level[s] = level[i]
    return perm, new_level, new_cell, members, counts, lvl_rmax, lvl_inv, lvl_n, lvl_off


@kernel
def _morton(ix, iy, iz):
    """The Z-order key of a cell: the bits of its three indices (each below 2^20)
    interleaved."""
    key = 0
    for b in range(20):
        key |= ((ix >> b) & 1) << (3 * b)
        key |= ((iy >> b) & 1) << (3 * b + 1)
        key |= ((iz >> b) & 1) << (3 * b + 2)
    return key


@njit(cache=True, inline="always")
def _largest(a):
    """``a.max()`` of a non-empty 1-d array, as a loop: numpy's ``max`` in numba iterates
    through ``np.nditer``, which allocates, and so does not compile in a kernel without the
    runtime's reference counts (it did only where a kernel with them had compiled it before
    in the same process)."""
    top = a[0]
    for k in range(1, a.shape[0]):
        if a[k] > top:
            top = a[k]
    return top


@njit(cache=True, inline="always")
def _cell_index(k, x, y, z, lvl_inv, lvl_n, lvl_off):
    # x * (1/w) is monotone in x like x / w, which is all the searches need, and cheaper.
    ix = int(math.floor(x * lvl_inv[k, 0]))
    iy = int(math.floor(y * lvl_inv[k, 1]))
    iz = int(math.floor(z * lvl_inv[k, 2]))
    # Clamped: a walled box holds every centre in [0, L]; periodic centres are wrapped.
    ix = min(max(ix, 0), lvl_n[k, 0] - 1)
    iy = min(max(iy, 0), lvl_n[k, 1] - 1)
    iz = min(max(iz, 0), lvl_n[k, 2] - 1)
    return lvl_off[k] + ix + lvl_n[k, 0] * (iy + lvl_n[k, 1] * iz)


@njit(cache=True, inline="always")
def _range(x, reach, inverse_width, m, periodic):
    lo = int(math.floor((x - reach) * inverse_width))
    hi = int(math.floor((x + reach) * inverse_width))
    if periodic:
        if hi - lo + 1 >= m:  # the reach wraps the whole box: each cell once
            return 0, m - 1
        return lo, hi
    return max(lo, 0), min(hi, m - 1)


@njit(cache=True, inline="always")
def _search_block(k, x, y, z, reach, grid, periodic):
    """The block of level ``k``'s cells that a search within ``reach + r_j`` of ``(x, y, z)``
    looks in: the index ranges along each axis, the level's cell counts and its first cell.
    Shared by the search (:func:`_gather_body`) and the prefetch of the cells it will read
    (:func:`_ask_cells`), which must walk the same cells."""
    lvl_rmax, lvl_inv, lvl_n, lvl_off = grid[0], grid[1], grid[2], grid[3]
    a = reach + lvl_rmax[k]
    m0, m1, m2 = lvl_n[k, 0], lvl_n[k, 1], lvl_n[k, 2]
    lo0, hi0 = _range(x, a, lvl_inv[k, 0], m0, periodic)
    lo1, hi1 = _range(y, a, lvl_inv[k, 1], m1, periodic)
    lo2, hi2 = _range(z, a, lvl_inv[k, 2], m2, periodic)
    return lo0, hi0, lo1, hi1, lo2, hi2, m0, m1, m2, lvl_off[k]


@njit(cache=True, inline="always")
def _gather_body(x, y, z, reach, grid, periodic, cand):
    """Slots of every particle ``j`` that may lie within ``reach + r_j`` of ``(x, y, z)``."""
    lvl_rmax, members, counts = grid[0], grid[4], grid[5]
    nc = 0
    for k in range(lvl_rmax.shape[0]):
        lo0, hi0, lo1, hi1, lo2, hi2, m0, m1, m2, base = _search_block(k, x, y, z, reach,
                                                                       grid, periodic)
        for c2 in range(lo2, hi2 + 1):
            i2 = c2 % m2
            for c1 in range(lo1, hi1 + 1):
                row = base + m0 * ((c1 % m1) + m1 * i2)
                for c0 in range(lo0, hi0 + 1):
                    cell = row + c0 % m0
                    for q in range(counts[cell]):
                        cand[nc] = members[cell, q]
                        nc += 1
    return nc


@kernel
def _gather(x, y, z, reach, grid, periodic, cand):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _gather_body(x, y, z, reach, grid, True, cand)
    return _gather_body(x, y, z, reach, grid, False, cand)


@njit(cache=True, inline="always")
def _image(d, length, periodic):
    """The nearest image of a separation ``d`` along a side ``length``.

    Every kernel that reads it is compiled apart for walls and for a periodic box (a wrapper
    passes ``periodic`` on as a constant): with ``periodic`` only known at run time, the
    compiler computes the periodic branch — a division and a rounding per coordinate — and
    then selects, which made a wall-bounded pass over the particles some 40 times slower."""
    if periodic:
        return d - length * math.floor(d / length + 0.5)
    return d


@njit(cache=True, inline="always")
def _place(x, r, length, periodic):
    """A coordinate after a move: inside the walls (centre at least r from each), or wrapped."""
    if periodic:
        return x - length * math.floor(x / length)
    return min(max(x, r), length - r)


@kernel
def _move_to_cell(s, new, cell_of, members, counts):
    """Move slot ``s`` to cell ``new``; False (nothing changed) if that cell is full and the
    grid must be rebuilt."""
    old = cell_of[s]
    if counts[new] >= members.shape[1]:
        return False
    for q in range(counts[old]):
        if members[old, q] == s:
            last = counts[old] - 1
            members[old, q] = members[old, last]
            members[old, last] = -1
            counts[old] = last
            break
    members[new, counts[new]] = s
    counts[new] += 1
    cell_of[s] = new
    return True


@njit(cache=True, inline="always")
def _sift_down(key, order, top, end):
    """Restore the max-heap of ``order[:end]`` by ``key`` below ``top``."""
    v = order[top]
    k = key[v]
    while True:
        child = 2 * top + 1
        if child >= end:
            break
        if child + 1 < end and key[order[child + 1]] > key[order[child]]:
            child += 1
        if key[order[child]] <= k:
            break
        order[top] = order[child]
        top = child
    order[top] = v


@kernel
def _sort_by_id(ov_id, m, order):
    """``order[:m]`` = the indices 0..m-1 sorted by ``ov_id`` (ids are distinct): by rank up
    to :data:`SORT_RANK_MAX`, by insertion up to 32, by a heap sort in place beyond (a large
    particle among many small ones), allocating nothing."""
    if m <= SORT_RANK_MAX:
        # Each one's place is the count of smaller ids: m * m comparisons without a branch
        # (a vector loop) instead of an insertion sort's unpredictable ones.
        for q in range(m):
            key = ov_id[q]
            rank = 0
            for p in range(m):
                rank += 1 if ov_id[p] < key else 0
            order[rank] = q
        return
    for q in range(m):
        order[q] = q
    if m > 32:
        for top in range(m // 2 - 1, -1, -1):
            _sift_down(ov_id, order, top, m)
        for end in range(m - 1, 0, -1):
            order[0], order[end] = order[end], order[0]
            _sift_down(ov_id, order, 0, end)
        return
    for q in range(1, m):
        v = order[q]
        key = ov_id[v]
        p = q - 1
        while p >= 0 and ov_id[order[p]] > key:
            order[p + 1] = order[p]
            p -= 1
        order[p + 1] = v


@njit(cache=True, inline="always")
def _collect_body(s, x, y, z, reach, extra, parts, grid, box, periodic, bufs):
    """Neighbours ``j`` of slot ``s`` at ``(x, y, z)`` with ``l < (reach + r_j) + extra``.

    Fills ``ov_id`` (their ids), ``cand`` (their slots, in the same order) and ``ov_v`` rows
    ``(dx, dy, dz, l, reach + r_j)`` where ``(dx, dy, dz)`` is the nearest-image vector from
    ``j`` to the point; returns how many.
    """
    pos, rad, ids, where = parts
    cand, ov_id, ov_v, order = bufs
    nc = _gather_body(x, y, z, reach + extra, grid, periodic, cand)
    m = 0
    for q in range(nc):
        # Without a branch (whether a candidate is near is a coin toss to the processor):
        # each one is written at m, and m moves on past the near ones only.
        c = cand[q]
        dx = _image(x - pos[c, 0], box[0], periodic)
        dy = _image(y - pos[c, 1], box[1], periodic)
        dz = _image(z - pos[c, 2], box[2], periodic)
        d2 = dx * dx + dy * dy + dz * dz
        rr = reach + rad[c]
        lim = rr + extra
        d = math.sqrt(d2)
        near = (c != s) & (d2 < lim * lim * _REJECT) & (d < lim)
        cand[m] = c  # m <= q: overwrites only candidates already looked at
        ov_id[m] = ids[c]
        ov_v[m, 0] = dx
        ov_v[m, 1] = dy
        ov_v[m, 2] = dz
        ov_v[m, 3] = d
        ov_v[m, 4] = rr
        m += 1 if near else 0
    return m


@kernel
def _collect(s, x, y, z, reach, extra, parts, grid, box, periodic, bufs):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _collect_body(s, x, y, z, reach, extra, parts, grid, box, True, bufs)
    return _collect_body(s, x, y, z, reach, extra, parts, grid, box, False, bufs)


# -- lists ----------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _build_lists_body(lo, hi, parts, grid, box, periodic, bufs, half_skin, slack, lists, nbr):
    """Verlet lists (slots, in increasing id) with ``slack`` spare entries each for the slots
    ``lo .. hi-1``: every ``j`` with ``l < (r_i + r_j)(1 + half_skin)``, written into ``nbr``
    from its start (``nbr_start`` counted from there). Returns the entries used, or -1 if
    ``nbr`` is too short."""
    pos, rad, ids, where = parts
    cand, ov_id, ov_v, order = bufs
    nbr_start, nbr_len, x_list, mode = lists[0], lists[1], lists[3], lists[4]
    r_top = _largest(grid[0])
    p = 0
    for s in range(lo, hi):
        r = rad[s]
        m = _collect(s, pos[s, 0], pos[s, 1], pos[s, 2], r, half_skin * (r + r_top), parts,
                     grid, box, periodic, bufs)
        _sort_by_id(ov_id, m, order)
        nbr_start[s] = p
        kept = 0
        for q in range(m):
            v = order[q]
            if ov_v[v, 3] < ov_v[v, 4] * (1.0 + half_skin):
                if p + kept >= nbr.shape[0]:
                    return -1
                nbr[p + kept] = cand[v]
                kept += 1
        nbr_len[s] = kept
        p += kept + slack
        x_list[s, 0] = pos[s, 0]
        x_list[s, 1] = pos[s, 1]
        x_list[s, 2] = pos[s, 2]
        mode[s] = LISTED
    return p


@kernel_nogil
def _build_lists(lo, hi, parts, grid, box, periodic, bufs, half_skin, slack, lists, nbr):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _build_lists_body(lo, hi, parts, grid, box, True, bufs, half_skin, slack,
                                 lists, nbr)
    return _build_lists_body(lo, hi, parts, grid, box, False, bufs, half_skin, slack, lists,
                             nbr)


@kernel
def _join_lists(nbr_start, nbr, half, n, used, tail, tail_used):
    """Put the second part's lists (``tail``, counted from its start) behind the first
    part's ``used`` entries; False if ``nbr`` is too short."""
    if used + tail_used > nbr.shape[0]:
        return False
    for q in range(tail_used):
        nbr[used + q] = tail[q]
    for s in range(half, n):
        nbr_start[s] += used
    nbr_start[n] = used + tail_used
    return True


@kernel
def _mark(x, y, z, reach, grid, periodic, bufs, lists):
    """Every listed particle that may come within reach of ``(x, y, z)`` searches the cells."""
    cand = bufs[0]
    mode, marked = lists[4], lists[5]
    nc = _gather(x, y, z, reach, grid, periodic, cand)
    for q in range(nc):
        c = cand[q]
        if mode[c] == LISTED:
            mode[c] = MARKED
            marked[0] += 1


@kernel
def _escape(s, reach, parts, grid, periodic, bufs, lists):
    pos = parts[0]
    mode, marked = lists[4], lists[5]
    if mode[s] == LISTED:
        marked[0] += 1
    mode[s] = ESCAPED
    _mark(pos[s, 0], pos[s, 1], pos[s, 2], reach, grid, periodic, bufs, lists)


@kernel
def _insert(j, s, sid, ids, lists):
    """Put slot ``s`` (id ``sid``) into the list of ``j``, in id order; False if it is full."""
    nbr_start, nbr_len, nbr = lists[0], lists[1], lists[2]
    a = nbr_start[j]
    n_j = nbr_len[j]
    at = n_j
    for q in range(n_j):
        other = ids[nbr[a + q]]
        if other == sid:
            return True
        if other > sid:
            at = q
            break
    if a + n_j >= nbr_start[j + 1]:
        return False
    for q in range(n_j, at, -1):
        nbr[a + q] = nbr[a + q - 1]
    nbr[a + at] = s
    nbr_len[j] = n_j + 1
    return True


@kernel
def _remove(j, s, lists):
    """Take slot ``s`` out of the list of ``j`` (the order of the others kept)."""
    nbr_start, nbr_len, nbr = lists[0], lists[1], lists[2]
    a = nbr_start[j]
    n_j = nbr_len[j]
    for q in range(n_j):
        if nbr[a + q] == s:
            for u in range(q, n_j - 1):
                nbr[a + u] = nbr[a + u + 1]
            nbr_len[j] = n_j - 1
            return


@kernel
def _relist(s, half_skin, parts, grid, box, periodic, bufs, lists, mark_extra):
    """Make the list of slot ``s`` anew where it is and keep its neighbours' lists symmetric
    with it; escape where that does not fit.

    The old and the new list, both in increasing id, are merged: ``s`` leaves the lists of
    the neighbours it lost and enters those of the ones it gained, and the many it keeps are
    left alone (a drifted particle keeps most of its neighbours; taking it out of each list
    and putting it back cost most of a re-listing)."""
    pos, rad, ids, where = parts
    cand, ov_id, ov_v, order = bufs
    nbr_start, nbr_len, nbr, x_list, mode, marked = lists
    a = nbr_start[s]
    n_old = nbr_len[s]
    r = rad[s]
    r_top = _largest(grid[0])
    # The neighbours keep moving within their own budgets b_j: reach b_s + 2 b_j beyond touch.
    m = _collect(s, pos[s, 0], pos[s, 1], pos[s, 2], r, half_skin * (r + 2.0 * r_top), parts,
                 grid, box, periodic, bufs)
    _sort_by_id(ov_id, m, order)
    kept = 0
    for q in range(m):  # the new list, in increasing id, into ov_id (no longer read)
        v = order[q]
        if ov_v[v, 3] < ov_v[v, 4] + half_skin * (r + 2.0 * rad[cand[v]]):
            ov_id[kept] = cand[v]
            kept += 1
    if kept > nbr_start[s + 1] - a:
        for q in range(n_old):  # the lists stay symmetric: out of the old neighbours' lists
            _remove(nbr[a + q], s, lists)
        nbr_len[s] = 0
        _escape(s, r + mark_extra, parts, grid, periodic, bufs, lists)
        return
    sid = ids[s]
    i = 0
    j = 0
    while i < n_old or j < kept:
        if j == kept:
            _remove(nbr[a + i], s, lists)
            i += 1
            continue
        c = ov_id[j]
        if i < n_old:
            old = nbr[a + i]
            if old == c:
                i += 1
                j += 1
                continue
            if ids[old] < ids[c]:
                _remove(old, s, lists)
                i += 1
                continue
        if not _insert(c, s, sid, ids, lists):
            if mode[c] == LISTED:
                mode[c] = MARKED
                marked[0] += 1
        j += 1
    for q in range(kept):
        nbr[a + q] = ov_id[q]
    nbr_len[s] = kept
    x_list[s, 0] = pos[s, 0]
    x_list[s, 1] = pos[s, 1]
    x_list[s, 2] = pos[s, 2]


@kernel
def _repair(s, half_skin, parts, grid, box, periodic, bufs, lists, mark_extra):
    """Slot ``s`` moved beyond its list budget or changed radius: re-list it, or escape."""
    rad = parts[1]
    mode = lists[4]
    if mode[s] == LISTED:
        _relist(s, half_skin, parts, grid, box, periodic, bufs, lists, mark_extra)
    elif mode[s] == MARKED:  # a marked particle's own list is not trusted: it escapes
        _escape(s, rad[s] + mark_extra, parts, grid, periodic, bufs, lists)
    else:
        pos = parts[0]
        _mark(pos[s, 0], pos[s, 1], pos[s, 2], rad[s] + mark_extra, grid, periodic, bufs,
              lists)


@kernel
def _cell_sums(s, x, y, z, r, worst, parts, grid, box, periodic, bufs):
    """The sums of a relocation (5.19), (5.20) over the particles that slot ``s`` at
    ``(x, y, z)`` overlaps, found in the cells and taken in increasing id: ``(sx, sy, sz,
    summed relative overlap, maximum relative overlap so far, overlaps, moves)``. Out of the
    sweep's loop, which lists keep lean."""
    cand, ov_id, ov_v, order = bufs
    m = _collect(s, x, y, z, r, 0.0, parts, grid, box, periodic, bufs)
    _sort_by_id(ov_id, m, order)
    sx = 0.0
    sy = 0.0
    sz = 0.0
    srel = 0.0
    moved = 0
    for q in range(m):
        v = order[q]
        sx, sy, sz, srel, worst, moved = _add_touch(ov_v[v, 0], ov_v[v, 1], ov_v[v, 2],
                                                    ov_v[v, 3], r, ov_v[v, 4], sx, sy, sz,
                                                    srel, worst, moved)
    return sx, sy, sz, srel, worst, m, moved


@njit(cache=True, inline="always")
def _add_touch(dx, dy, dz, d, r, rr, sx, sy, sz, srel, worst, moved):
    """Add an overlapping neighbour at ``(dx, dy, dz)`` from the centre, at distance ``d``
    below the contact distance ``rr``, to a relocation's sums (5.19), (5.20): the relative
    overlap, the largest, and the move to where the two would just touch."""
    rel = (rr - d) / r
    srel += rel
    if rel > worst:
        worst = rel
    if d > 0.0:  # coincident centres give no direction to move in (Appendix 1)
        g = (rr - d) / d
        sx += dx * g
        sy += dy * g
        sz += dz * g
        moved += 1
    return sx, sy, sz, srel, worst, moved


@njit(cache=True, inline="always")
def _list_sums(s, x, y, z, r, worst, pos, rad, nbr_start, nbr_len, nbr, box0, box1, box2,
               periodic, scratch):
    """The sums of :func:`_cell_sums` over the neighbour list of slot ``s``: the list is in
    increasing id, so the sums are taken as it comes, as the plain reading does. Shared by
    the sweep in the sweep order, the planned sweep and the overlap measure (inlined).

    The list is taken in runs of up to :data:`LIST_RUN` entries (``scratch`` has shape
    (8, LIST_RUN), one per thread). A first loop copies the run's centres and radii into
    rows 4-7 of the scratch; a second, without a branch, computes from those rows every
    entry's terms — its relative overlap and move, or exact zeros where it does not overlap
    — into rows 0-3; a third sums them in list order (a zero changes no sum: none of them
    can be -0.0), so the sums are the plain reading's to the bit. In a packing near its
    tolerance about half of the listed neighbours overlap, and a loop that tested each one
    lost more to the branch predictor than computing every entry costs. The copy is what
    makes the second loop a vector loop (8 entries at a time with AVX-512, compiled with
    numpy's error model as the sweeps are): computing straight from ``pos[nbr[q]]``, the
    compiler could not rule out that a store into the scratch changes a centre it reads
    (it cannot check indirect reads), and left the loop scalar, a square root and two
    divisions per entry in turn. With the copy (the same packing to the bit), a sweep of a
    relaxed 3000-particle packing in one thread took 0.81-0.91 of its time (median 0.87 of
    four alternating pairs), whole relaxations of 3000 in one thread 0.84-0.99 (median
    0.88), and of 2x10^4 0.86-0.96 (median 0.89 of three).
    """
    sx = 0.0
    sy = 0.0
    sz = 0.0
    srel = 0.0
    met = 0
    moved = 0
    a = nbr_start[s]
    end = a + nbr_len[s]
    while a < end:
        b = min(a + LIST_RUN, end)
        m = b - a
        # The run's centres and radii, side by side (what lets the next loop be a vector
        # loop).
        for k in range(m):
            c = nbr[a + k]
            scratch[4, k] = pos[c, 0]
            scratch[5, k] = pos[c, 1]
            scratch[6, k] = pos[c, 2]
            scratch[7, k] = rad[c]
        # Every entry of the run, without a branch (a vector loop): its terms, or zeros.
        for k in range(m):
            dx = _image(x - scratch[4, k], box0, periodic)
            dy = _image(y - scratch[5, k], box1, periodic)
            dz = _image(z - scratch[6, k], box2, periodic)
            d2 = dx * dx + dy * dy + dz * dz
            rr = r + scratch[7, k]
            d = math.sqrt(d2)
            hit = (d2 < rr * rr * _REJECT) & (d < rr)
            away = hit & (d > 0.0)
            ov = rr - d
            rel = ov / r if hit else 0.0
            g = ov / d if away else 0.0
            scratch[0, k] = rel
            scratch[1, k] = dx * g
            scratch[2, k] = dy * g
            scratch[3, k] = dz * g
            met += 1 if hit else 0
            moved += 1 if away else 0
        # The sums in list order: a miss adds an exact zero.
        for k in range(m):
            rel = scratch[0, k]
            srel += rel
            if rel > worst:
                worst = rel
            sx += scratch[1, k]
            sy += scratch[2, k]
            sz += scratch[3, k]
        a = b
    return sx, sy, sz, srel, worst, met, moved


@njit(cache=True, inline="always")
def _ask_ahead(t, end, seq, pos, rad, lists, a, b, c):
    """A sweep through the slots ``seq`` in a random order jumps through memory: ask for the
    data of the particles a few places on from ``t`` (up to ``end``), in three steps (each
    one's place in the lists and its own rows of ``a``, ``b``, ``c``; the list; the centres
    it reads), so that they are in the caches when their turn comes."""
    nbr_start, nbr_len, nbr, x_list = lists[0], lists[1], lists[2], lists[3]
    if t + PREFETCH_FAR < end:
        f = seq[t + PREFETCH_FAR]
        _prefetch(pos, f)
        _prefetch(nbr_start, f)
        _prefetch(nbr_len, f)
        _prefetch(x_list, f)
        _prefetch(a, f)
        _prefetch(b, f)
        _prefetch(c, f)
    if t + PREFETCH_MID < end:
        _prefetch(nbr, nbr_start[seq[t + PREFETCH_MID]])
    if t + PREFETCH_NEAR < end:
        f = seq[t + PREFETCH_NEAR]
        for q in range(nbr_start[f], nbr_start[f] + nbr_len[f]):
            _prefetch(pos, nbr[q])
            _prefetch(rad, nbr[q])


@njit(cache=True, inline="always")
def _ask_cells(f, pos, rad, ids, grid, periodic, deep):
    """The cells slot ``f`` will search (those of :func:`_gather_body`): ask for their counts
    and member rows, or (``deep``, a few places later, when those are in) for the centre,
    radius and id of each of their members, which the search reads (:func:`_collect_body`).
    Asking for the first member's centre only (the slots follow the cells after a rebuild,
    but particles leave their cells in the dense start) gained half as much."""
    lvl_rmax, members, counts = grid[0], grid[4], grid[5]
    x = pos[f, 0]
    y = pos[f, 1]
    z = pos[f, 2]
    r = rad[f]
    for k in range(lvl_rmax.shape[0]):
        lo0, hi0, lo1, hi1, lo2, hi2, m0, m1, m2, base = _search_block(k, x, y, z, r, grid,
                                                                       periodic)
        for c2 in range(lo2, hi2 + 1):
            i2 = c2 % m2
            for c1 in range(lo1, hi1 + 1):
                row = base + m0 * ((c1 % m1) + m1 * i2)
                for c0 in range(lo0, hi0 + 1):
                    cell = row + c0 % m0
                    if deep:
                        for q in range(counts[cell]):
                            c = members[cell, q]
                            _prefetch(pos, c)
                            _prefetch(rad, c)
                            _prefetch(ids, c)
                    else:
                        _prefetch(counts, cell)
                        _prefetch(members, cell)


@njit(cache=True, inline="always")
def _ask_ahead_cells(t, end, seq, pos, rad, ids, grid, periodic):
    """:func:`_ask_ahead` for a sweep that searches the cells (no lists: the dense start):
    the centre and radius of the particle :data:`PREFETCH_FAR` places on, then the cells it
    will search, then their members' centres."""
    if t + PREFETCH_FAR < end:
        f = seq[t + PREFETCH_FAR]
        _prefetch(pos, f)
        _prefetch(rad, f)
    if t + PREFETCH_MID < end:
        _ask_cells(seq[t + PREFETCH_MID], pos, rad, ids, grid, periodic, False)
    if t + PREFETCH_NEAR < end:
        _ask_cells(seq[t + PREFETCH_NEAR], pos, rad, ids, grid, periodic, True)


@njit(cache=True, inline="always")
def _keep(stats, a, b, c, d, e):
    """``stats[0:5] = a, b, c, d, e``: a sweep's counts, kept for the next call."""
    stats[0] = a
    stats[1] = b
    stats[2] = c
    stats[3] = d
    stats[4] = e


# -- the relocation sweep (5.19), (5.20) ---------------------------------------------------------
@sweep_kernel
def _sweep(start, order_slots, parts, grid, box, periodic, bufs, stats, half_skin, use_lists,
           lists, mark_extra, ahead, scratch):
    """One Gauss-Seidel sweep (see :func:`_sweep_body`), compiled apart for walls and for a
    periodic box: the boundary test then folds away from the inner loops."""
    if periodic:
        return _sweep_body(start, order_slots, parts, grid, box, True, bufs, stats, half_skin,
                           use_lists, lists, mark_extra, ahead, scratch)
    return _sweep_body(start, order_slots, parts, grid, box, False, bufs, stats, half_skin,
                       use_lists, lists, mark_extra, ahead, scratch)


@njit(cache=True, inline="always")
def _sweep_body(start, order_slots, parts, grid, box, periodic, bufs, stats, half_skin,
                use_lists, lists, mark_extra, ahead, scratch):
    """One Gauss-Seidel sweep in ``order_slots`` (the sweep order, as slots) from ``start``.

    Each particle moves to the mean of the positions at which it would just touch each
    particle it overlaps (5.19), (5.20). ``stats`` accumulates (summed relative overlap,
    maximum relative overlap, overlaps met, moves longer than the list budget, moves longer
    than a quarter of it). With ``ahead`` (and lists) it asks for the data of the particles
    a few places on as it goes (a hint to the caches; nothing else changes). Returns
    ``(next position, status)``: status OVERFLOW means a cell was full and the grid must be
    rebuilt before going on from there.
    """
    pos, rad, ids, where = parts
    cand, ov_id, ov_v, order = bufs
    nbr_start, nbr_len, nbr, x_list, mode, marked = lists
    lvl_rmax, lvl_inv, lvl_n, lvl_off, members, counts, cell_of, level_of = grid
    n = order_slots.shape[0]
    box0 = box[0]  # in registers: the compiler cannot know that box is not written
    box1 = box[1]
    box2 = box[2]
    total = stats[0]
    worst = stats[1]
    met = stats[2]
    far = stats[3]
    longest = stats[4]
    status = OK
    stop = n
    ahead_cells = ahead and not use_lists
    ahead = use_lists and ahead
    for t in range(start, n):
        if ahead:
            _ask_ahead(t, n, order_slots, pos, rad, lists, cell_of, level_of, mode)
        elif ahead_cells:
            _ask_ahead_cells(t, n, order_slots, pos, rad, ids, grid, periodic)
        s = order_slots[t]
        x = pos[s, 0]
        y = pos[s, 1]
        z = pos[s, 2]
        r = rad[s]
        if use_lists and mode[s] == LISTED:
            sx, sy, sz, srel, worst, m, moved = _list_sums(s, x, y, z, r, worst, pos, rad,
                                                           nbr_start, nbr_len, nbr, box0,
                                                           box1, box2, periodic, scratch)
            met += m
        else:
            sx, sy, sz, srel, worst, m, moved = _cell_sums(s, x, y, z, r, worst, parts, grid,
                                                           box, periodic, bufs)
            met += m
        total += srel
        if moved > 0:
            x = x + sx / moved
            y = y + sy / moved
            z = z + sz / moved
        x = _place(x, r, box0, periodic)
        y = _place(y, r, box1, periodic)
        z = _place(z, r, box2, periodic)
        step = max(abs(_image(x - pos[s, 0], box0, periodic)),
                   abs(_image(y - pos[s, 1], box1, periodic)),
                   abs(_image(z - pos[s, 2], box2, periodic)))
        if step == 0.0:
            continue
        pos[s, 0] = x
        pos[s, 1] = y
        pos[s, 2] = z
        b = half_skin * r
        if step > b:
            far += 1
        if step > QUARTER * b:
            longest += 1
        if use_lists:
            # Inline and cheap in the common case: the particle is within its budget. The
            # budget is Euclidean: the lists rest on |l - l_L| <= |x - x_L| + |x_j - x_L,j|.
            gx = _image(x - x_list[s, 0], box0, periodic)
            gy = _image(y - x_list[s, 1], box1, periodic)
            gz = _image(z - x_list[s, 2], box2, periodic)
            if mode[s] == ESCAPED or gx * gx + gy * gy + gz * gz > b * b:
                _repair(s, half_skin, parts, grid, box, periodic, bufs, lists, mark_extra)
        new = _cell_index(level_of[s], x, y, z, lvl_inv, lvl_n, lvl_off)
        if new != cell_of[s] and not _move_to_cell(s, new, cell_of, members, counts):
            status = OVERFLOW
            stop = t + 1
            break
    _keep(stats, total, worst, met, far, longest)
    return stop, status


@njit(cache=True, inline="always")
def _drifted(s, pos, rad, x_list, mode, box0, box1, box2, periodic, limit):
    """Whether listed slot ``s`` is farther than ``limit`` radii from its list position."""
    gx = _image(pos[s, 0] - x_list[s, 0], box0, periodic)
    gy = _image(pos[s, 1] - x_list[s, 1], box1, periodic)
    gz = _image(pos[s, 2] - x_list[s, 2], box2, periodic)
    b = limit * rad[s]
    return mode[s] == LISTED and gx * gx + gy * gy + gz * gz > b * b


@njit(cache=True, inline="always")
def _relist_drifted_body(parts, grid, box, periodic, bufs, half_skin, lists, mark_extra, limit,
                         most, keep_cross, own, cross, noted, n_noted):
    """Re-list every listed slot farther than ``limit`` radii from its list position (only the
    lists change, not the packing, whatever the order) and return how many; but if there are
    more than ``most``, none, and return ``-how many`` (all the lists are cheaper made anew
    than that many one by one, as after a disturbance). With ``n_noted >= 0`` only the slots
    ``noted[:n_noted]`` are looked at (the planned sweep notes every particle it takes beyond
    ``limit``: the others cannot be), else all of them. With ``keep_cross``, ``cross``
    (:func:`_cross_parts`) stays true for the parts ``own``: a pair a re-listing makes across
    them sets it for both (a pair it drops leaves it set, which costs a look, not a
    result)."""
    pos, rad = parts[0], parts[1]
    x_list, mode = lists[3], lists[4]
    box0 = box[0]
    box1 = box[1]
    box2 = box[2]
    every = n_noted < 0
    looks = pos.shape[0] if every else n_noted
    count = 0
    for q in range(looks):
        s = q if every else noted[q]
        if _drifted(s, pos, rad, x_list, mode, box0, box1, box2, periodic, limit):
            count += 1
    if count > most:
        return -count
    if count > 0:
        nbr_start, nbr_len, nbr = lists[0], lists[1], lists[2]
        for q in range(looks):
            s = q if every else noted[q]
            if _drifted(s, pos, rad, x_list, mode, box0, box1, box2, periodic, limit):
                _relist(s, half_skin, parts, grid, box, periodic, bufs, lists, mark_extra)
                if keep_cross and mode[s] == LISTED:
                    hs = own[s]
                    for p in range(nbr_start[s], nbr_start[s] + nbr_len[s]):
                        c = nbr[p]
                        d = own[c] ^ hs
                        cross[s] |= d
                        cross[c] |= d
    return count


@kernel
def _relist_drifted(parts, grid, box, periodic, bufs, half_skin, lists, mark_extra, limit, most,
                    keep_cross, own, cross, noted, n_noted):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _relist_drifted_body(parts, grid, box, True, bufs, half_skin, lists, mark_extra,
                                    limit, most, keep_cross, own, cross, noted, n_noted)
    return _relist_drifted_body(parts, grid, box, False, bufs, half_skin, lists, mark_extra, limit,
                                most, keep_cross, own, cross, noted, n_noted)


def _item_pointer(context, builder, sig, args):
    """The address of ``ary[i]`` for the intrinsics below (``args[0:2]`` = ary, i)."""
    aryty = sig.args[0]
    arr = context.make_array(aryty)(context, builder, args[0])
    idx = context.cast(builder, args[1], sig.args[1], types.intp)
    return cgutils.get_item_pointer(context, builder, aryty, arr, [idx])


def _integer_item(ary, i) -> bool:
    return (isinstance(ary, types.Array) and ary.ndim == 1
            and isinstance(ary.dtype, types.Integer) and isinstance(i, types.Integer))


def _atomic_load(name: str, ordering: str, doc: str):
    """An intrinsic ``name(ary, i)``: ``ary[i]`` of a 1-D integer array, read atomically
    with the LLVM ``ordering``."""
    def load(typingctx, ary, i):
        if not _integer_item(ary, i):
            return None

        def codegen(context, builder, sig, args):
            ptr = _item_pointer(context, builder, sig, args)
            return builder.load_atomic(ptr, ordering, sig.args[0].dtype.bitwidth // 8)

        return ary.dtype(ary, i), codegen

    load.__name__ = load.__qualname__ = name
    load.__doc__ = doc
    return intrinsic(load)


def _atomic_store(name: str, ordering: str, doc: str):
    """An intrinsic ``name(ary, i, value)``: ``ary[i] = value`` for a 1-D integer array,
    written atomically with the LLVM ``ordering``."""
    def store(typingctx, ary, i, value):
        if not (_integer_item(ary, i) and isinstance(value, types.Integer)):
            return None

        def codegen(context, builder, sig, args):
            ptr = _item_pointer(context, builder, sig, args)
            dtype = sig.args[0].dtype
            val = context.cast(builder, args[2], sig.args[2], dtype)
            builder.store_atomic(val, ptr, ordering, dtype.bitwidth // 8)
            return context.get_dummy_value()

        return types.none(ary, i, value), codegen

    store.__name__ = store.__qualname__ = name
    store.__doc__ = doc
    return intrinsic(store)


_load_acquire = _atomic_load(
    "_load_acquire", "acquire",
    """``ary[i]`` read with acquire ordering: what the writer stored before its release
    store is seen after it (a flag another thread sets).""")
_store_release = _atomic_store(
    "_store_release", "release",
    """``ary[i] = value`` with release ordering: every store before it is seen by a thread
    that reads ``value`` with :func:`_load_acquire`.""")
_load_seq = _atomic_load(
    "_load_seq", "seq_cst",
    """``ary[i]`` read in the single total order of every sequentially consistent access:
    with :func:`_store_seq`, of two threads that each store to one flag and then read the
    other's, at least one sees the other's store.""")
_store_seq = _atomic_store(
    "_store_seq", "seq_cst", """``ary[i] = value``, sequentially consistent (see
    :func:`_load_seq`).""")


_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")


@intrinsic
def _pause(typingctx):
    """A spin loop's turn: the x86 ``pause`` hint (the processor eases off the loop and leaves
    its core's resources to the other thread on it), nothing elsewhere."""

    def codegen(context, builder, sig, args):
        if _X86:
            fnty = llvm_ir.FunctionType(llvm_ir.VoidType(), [])
            builder.call(cgutils.get_or_insert_function(builder.module, fnty,
                                                        "llvm.x86.sse2.pause"), [])
        return context.get_dummy_value()

    return types.none(), codegen


@intrinsic
def _prefetch(typingctx, ary, i):
    """A hint to bring the cache line of ``ary[i]`` (of row ``i`` of a 2-D array) in: the
    data of a particle a random-order sweep reaches a few particles later."""
    if not (isinstance(ary, types.Array) and isinstance(i, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        aryty = sig.args[0]
        arr = context.make_array(aryty)(context, builder, args[0])
        idx = context.cast(builder, args[1], sig.args[1], types.intp)
        zero = context.get_constant(types.intp, 0)
        ptr = cgutils.get_item_pointer(context, builder, aryty, arr,
                                       [idx] + [zero] * (aryty.ndim - 1))
        i8p = llvm_ir.PointerType(llvm_ir.IntType(8))
        i32 = llvm_ir.IntType(32)
        fnty = llvm_ir.FunctionType(llvm_ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        # read, keep in every cache level, data
        builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(3), i32(1)])
        return context.get_dummy_value()

    return types.none(ary, i), codegen


@njit(cache=True, inline="always")
def _plan_ready(s, rank, done, nbr_start, nbr_len, nbr):
    """Whether every particle of the list of ``s`` that comes before it in the sweep order
    is in the plan."""
    rs = rank[s]
    for p in range(nbr_start[s], nbr_start[s] + nbr_len[s]):
        c = nbr[p]
        if rank[c] < rs and done[c] == 0:
            return False
    return True


@njit(cache=True, inline="always")
def _plan_next(h, n, own, npred, done, stack, top, bottom, front):
    """The next particle of part ``h`` that is ready for the plan: one its scan released
    (its stack, ``stack[bottom:top]``), else the next of its own in slot order from
    ``front`` whose predecessors are all in (``npred == 0``: the lists are symmetric, so
    the count is of the very particles that read it and that it reads); -1 when its scan is
    over. Returns ``(slot, top, front)``: the cursors are the caller's locals, in registers."""
    while True:
        if top > bottom:
            top -= 1
            s = stack[top]
        elif front < n:
            s = front
            front += 1
            if own[s] != h or npred[s] != 0:
                continue
        else:
            return -1, top, front
        if done[s] == 0:
            return s, top, front


@njit(cache=True, inline="always")
def _plan_put(s, at, rank, npred, done, own, nbr_start, nbr_len, nbr, stack, plan, top0, top1,
              front0, front1):
    """Put ``s`` into the plan at ``at``, and release onto its part's stack each later
    neighbour behind that part's scan whose last predecessor it was. Returns the two
    stacks' tops."""
    done[s] = 1
    plan[at] = s
    rs = rank[s]
    for p in range(nbr_start[s], nbr_start[s] + nbr_len[s]):
        c = nbr[p]
        later = 1 if rank[c] > rs else 0  # no branch: the outcome is random
        left = npred[c] - later
        npred[c] = left
        if later == 1 and left == 0:
            if own[c] == 0:
                if c < front0:
                    stack[top0] = c
                    top0 += 1
            elif c < front1:
                stack[top1] = c
                top1 += 1
    return top0, top1


@kernel
def _plan_parts(order_slots, nbr_start, nbr_len, nbr, own, rank, npred, done, stack, plan,
                cross):
    """An order of execution for a sweep in ``order_slots`` (slots) that gives the sweep's
    result, walks through memory and may be shared by two threads: ``plan`` (slots), the
    particles of part 0 (``own == 0``) first, then those of part 1; returns how many are of
    part 0. ``rank[slot]`` is the place of each in the sweep order, ``cross[slot]`` whether
    it must wait for a particle of the other part.

    Particle ``s`` reads the centres of its list only and writes its own, and the lists are
    symmetric, so two updates commute unless the two particles are in each other's lists.
    ``s`` enters the plan only when every particle of its list that comes before it in the
    sweep order is in: in the plan every particle reads exactly the centres it reads in the
    sweep order. The two parts are planned side by side, a particle each in turn: each part
    scans its slots (a curve through space) and takes the particles whose predecessors are
    in, and right after each the particles behind its scan that it was the last predecessor
    of; a few passes over the leftovers finish. The plan's order of all the particles is a
    sweep order too, so two threads, each running its part's plan and waiting where a
    particle has a predecessor in the other part, never wait for each other at once.
    """
    n = order_slots.shape[0]
    for t in range(n):
        rank[order_slots[t]] = t
    n0 = 0
    for s in range(n):
        done[s] = 0
        rs = rank[s]
        hs = own[s]
        k = 0
        other = 0
        for p in range(nbr_start[s], nbr_start[s] + nbr_len[s]):
            c = nbr[p]
            before = 1 if rank[nbr[p]] < rs else 0  # no branch: the outcome is random
            k += before
            other |= before & (1 if own[c] != hs else 0)
        npred[s] = k
        cross[s] = other
        n0 += 1 if hs == 0 else 0
    # Each part's plan, and its stack, start at 0 and n0.
    top0, front0, fill0 = 0, 0, 0
    top1, front1, fill1 = n0, 0, n0
    while True:
        a, top0, front0 = _plan_next(0, n, own, npred, done, stack, top0, 0, front0)
        if a >= 0:
            top0, top1 = _plan_put(a, fill0, rank, npred, done, own, nbr_start, nbr_len, nbr,
                                   stack, plan, top0, top1, front0, front1)
            fill0 += 1
        b, top1, front1 = _plan_next(1, n, own, npred, done, stack, top1, n0, front1)
        if b >= 0:
            top0, top1 = _plan_put(b, fill1, rank, npred, done, own, nbr_start, nbr_len, nbr,
                                   stack, plan, top0, top1, front0, front1)
            fill1 += 1
        if a < 0 and b < 0:
            break
    # With symmetric lists there are none left; with a list that is not, the earliest left
    # is always ready.
    while fill0 + fill1 - n0 < n:
        for s in range(n):
            if done[s] == 0 and _plan_ready(s, rank, done, nbr_start, nbr_len, nbr):
                if own[s] == 0:
                    top0, top1 = _plan_put(s, fill0, rank, npred, done, own, nbr_start,
                                           nbr_len, nbr, stack, plan, top0, top1, n, n)
                    fill0 += 1
                else:
                    top0, top1 = _plan_put(s, fill1, rank, npred, done, own, nbr_start,
                                           nbr_len, nbr, stack, plan, top0, top1, n, n)
                    fill1 += 1
    return n0


@kernel
def _rank_parts(order_slots, own, rank, plan):
    """The plan of :func:`_plan_parts` without its walk through space: each part's particles
    in the sweep order itself (``plan[:n0]`` those of part 0, ``plan[n0:]`` those of part 1),
    and ``rank[slot]`` the place of each in the sweep order. Returns ``n0``.

    Each part then runs in the sweep order, so it reads its own part's centres as the sweep
    does; a particle with a neighbour across (``cross``, :func:`_cross_parts`) waits for
    those of them that come before it, and those that come after it wait for it (the lists
    are symmetric: planned sweeps run only while every particle is listed), so the two parts
    give the sweep's result. It costs a pass over the order instead of a plan's walk (a walk
    cost about twice a sweep of two threads at 2x10^4), and it does not depend on the lists:
    only ``cross`` must be made again when they change."""
    n = order_slots.shape[0]
    n0 = 0
    for s in range(n):
        n0 += 1 - own[s]
    fill0 = 0
    fill1 = n0
    for t in range(n):
        s = order_slots[t]
        rank[s] = t
        h = own[s]
        at = fill0 + h * (fill1 - fill0)  # no branch: the part is random along the order
        plan[at] = s
        fill0 += 1 - h
        fill1 += h
    return n0


@kernel
def _cross_parts(nbr_start, nbr_len, nbr, own, cross):
    """``cross[slot]``: whether the list of the particle holds one of the other part."""
    n = own.shape[0]
    for s in range(n):
        hs = own[s]
        other = 0
        for p in range(nbr_start[s], nbr_start[s] + nbr_len[s]):
            other |= own[nbr[p]] ^ hs
        cross[s] = other


@sweep_kernel_nogil
def _sweep_part(base, lo, hi, parts, grid, box, periodic, stats, half_skin, lists, work,
                epoch, scratch, ahead):
    """:func:`_sweep_part_body`, compiled apart for walls and for a periodic box."""
    if periodic:
        return _sweep_part_body(base, lo, hi, parts, grid, box, True, stats, half_skin, lists,
                                work, epoch, scratch, ahead)
    return _sweep_part_body(base, lo, hi, parts, grid, box, False, stats, half_skin, lists,
                            work, epoch, scratch, ahead)


@njit(cache=True, inline="always")
def _sweep_part_body(base, lo, hi, parts, grid, box, periodic, stats, half_skin, lists,
                     work, epoch, scratch, ahead):
    """The sweep of :func:`_sweep` (list path) for the particles ``plan[lo:hi]`` of the part
    of the plan that starts at ``base`` (:func:`_plan_parts`), in its order: with the other
    part run at the same time by another thread (or before or after it), the result of the
    sweep, with the data streaming through the caches.

    A particle with a predecessor in the other part (``cross``: in a walk, one that has; in
    the sweep order, one listed across at all) first waits for its predecessors to be
    done (``finished[c] == epoch``, read with acquire ordering; each centre is published
    with a release store). The plan holds while every particle is listed and within its
    list budget: a particle that would leave its budget raises the shared flag, and both
    parts stop (ABORTED; the caller puts the centres back from ``backup``). Cell moves are
    only noted (``pending``), for the caller to make once both parts are done. A wait longer
    than ``SPIN_LIMIT`` turns returns WAITING with the place to go on from, so that the
    caller can give the processor away. ``stats[0:4]``: maximum relative overlap, overlaps
    met, moves beyond the budget and beyond a quarter of it, and ``stats[4]`` the pending
    cell moves; the summed overlaps go into ``srel[rank]`` for the caller to add up in the
    sweep order. A particle it takes farther from its list position than ``sqrt(stats[7])``
    of its budget is noted (``noted``, in this part's own stretch, ``stats[8]`` of them), so
    that the re-listing of the drifted before the next sweep need not look at every one.
    Returns ``(next place, status)``.
    """
    # Every array is taken out of its tuple once, here.
    pos = parts[0]
    rad = parts[1]
    nbr_start = lists[0]
    nbr_len = lists[1]
    nbr = lists[2]
    x_list = lists[3]
    lvl_inv = grid[1]
    lvl_n = grid[2]
    lvl_off = grid[3]
    cell_of = grid[6]
    level_of = grid[7]
    rank = work[0]
    plan = work[3]
    srel_t = work[5]
    backup = work[6]
    cross = work[7]
    finished = work[8]
    flag = work[9]
    pending = work[10]
    noted = work[12]
    box0 = box[0]
    box1 = box[1]
    box2 = box[2]
    worst = stats[0]
    met = int(stats[1])
    far = int(stats[2])
    longish = int(stats[3])
    n_pending = int(stats[4])
    note = stats[7]
    n_noted = int(stats[8])
    status = OK
    stop = hi
    for t in range(lo, hi):
        if ahead:  # each half in the sweep order (_rank_parts)
            _ask_ahead(t, hi, plan, pos, rad, lists, rank, cross, backup)
        s = plan[t]
        rs = rank[s]
        if cross[s]:
            spins = 0
            for p in range(nbr_start[s], nbr_start[s] + nbr_len[s]):
                c = nbr[p]
                if rank[c] < rs:
                    while _load_acquire(finished, c) != epoch:
                        spins += 1
                        if spins > SPIN_LIMIT or _load_acquire(flag, 0) != 0:
                            break
                    if spins > SPIN_LIMIT or _load_acquire(flag, 0) != 0:
                        break
            if _load_acquire(flag, 0) != 0:
                status = ABORTED
                stop = t
                break
            if spins > SPIN_LIMIT:
                status = WAITING
                stop = t
                break
        backup[s, 0] = pos[s, 0]
        backup[s, 1] = pos[s, 1]
        backup[s, 2] = pos[s, 2]
        x = pos[s, 0]
        y = pos[s, 1]
        z = pos[s, 2]
        r = rad[s]
        sx, sy, sz, srel, worst, m, moved = _list_sums(s, x, y, z, r, worst, pos, rad,
                                                       nbr_start, nbr_len, nbr, box0, box1,
                                                       box2, periodic,
                                                       scratch[0 if base == 0 else 1])
        met += m
        srel_t[rs] = srel
        if moved > 0:
            x = x + sx / moved
            y = y + sy / moved
            z = z + sz / moved
        x = _place(x, r, box0, periodic)
        y = _place(y, r, box1, periodic)
        z = _place(z, r, box2, periodic)
        step = max(abs(_image(x - pos[s, 0], box0, periodic)),
                   abs(_image(y - pos[s, 1], box1, periodic)),
                   abs(_image(z - pos[s, 2], box2, periodic)))
        if step > 0.0:
            gx = _image(x - x_list[s, 0], box0, periodic)
            gy = _image(y - x_list[s, 1], box1, periodic)
            gz = _image(z - x_list[s, 2], box2, periodic)
            b = half_skin * r
            g2 = gx * gx + gy * gy + gz * gz
            if g2 > b * b:
                _store_release(flag, 0, 1)  # its list may miss a particle it would overlap
                status = ABORTED
                stop = t
                break
            if g2 > note * (b * b):
                noted[base + n_noted] = s
                n_noted += 1
            pos[s, 0] = x
            pos[s, 1] = y
            pos[s, 2] = z
            if step > b:
                far += 1
            if step > QUARTER * b:
                longish += 1
            if _cell_index(level_of[s], x, y, z, lvl_inv, lvl_n, lvl_off) != cell_of[s]:
                pending[base + n_pending] = s  # in this part's own stretch of plan
                n_pending += 1
        _store_release(finished, s, epoch)
    _keep(stats, worst, met, far, longish, n_pending)
    stats[8] = n_noted
    return stop, status


@kernel
def _finish_parts(pos, grid, stats, work, n0, status):
    """After both parts of a planned sweep: make their noted cell moves and add the summed
    overlaps up in the sweep order (OK; OVERFLOW if a cell was full: the caller rebuilds),
    or put every centre back (ABORTED). The second part's noted particles join the first's
    (``work[12][:stats[0, 8]]``)."""
    n = pos.shape[0]
    plan, srel_t, backup, pending, noted = work[3], work[5], work[6], work[10], work[12]
    done_upto = (int(stats[0, 5]), int(stats[1, 5]))
    if status == ABORTED:
        for h in range(2):
            lo = 0 if h == 0 else n0
            for t in range(lo, done_upto[h]):
                s = plan[t]
                pos[s, 0] = backup[s, 0]
                pos[s, 1] = backup[s, 1]
                pos[s, 2] = backup[s, 2]
        return ABORTED
    lvl_rmax, lvl_inv, lvl_n, lvl_off, members, counts, cell_of, level_of = grid
    status = OK
    for h in range(2):
        lo = 0 if h == 0 else n0
        for q in range(lo, lo + int(stats[h, 4])):
            s = pending[q]
            new = _cell_index(level_of[s], pos[s, 0], pos[s, 1], pos[s, 2], lvl_inv, lvl_n,
                              lvl_off)
            if not _move_to_cell(s, new, cell_of, members, counts):
                status = OVERFLOW  # it stays in its old cell until the caller rebuilds
    k0 = int(stats[0, 8])
    for q in range(int(stats[1, 8])):  # k0 <= n0: a copy down, in order
        noted[k0 + q] = noted[n0 + q]
    stats[0, 8] = k0 + int(stats[1, 8])
    total = 0.0
    for t in range(n):
        total += srel_t[t]
    stats[0, 6] = total
    return status


# -- the second thread's server -----------------------------------------------------------------
#: The words of a server's control array (int64): the last job posted and done, the binding
#: the last job was posted for, whether a server is serving, the job (lo, hi, epoch, ahead) and
#: its status.
POSTED, DONE, JOB_BINDING, SERVING, JOB_LO, JOB_HI, JOB_EPOCH, JOB_AHEAD, JOB_STATUS = range(9)
#: Results of :func:`_serve`: idle too long; a job for another binding came.
IDLE, REBIND = 0, 1


@sweep_kernel_nogil
def _serve(ctl, binding, stats, parts, grid, box, periodic, half_skin, lists, work, scratch,
           idle_turns):
    """:func:`_serve_body`, compiled apart for walls and for a periodic box."""
    if periodic:
        return _serve_body(ctl, binding, stats, parts, grid, box, True, half_skin, lists, work,
                           scratch, idle_turns)
    return _serve_body(ctl, binding, stats, parts, grid, box, False, half_skin, lists, work,
                       scratch, idle_turns)


@njit(cache=True, inline="always")
def _serve_body(ctl, binding, stats, parts, grid, box, periodic, half_skin, lists, work,
                scratch, idle_turns):
    """Run the second part of planned sweeps as they are posted (:func:`_post`), spinning
    between them, without going back to Python: a job is the sweep of ``plan[lo:hi]``
    (:func:`_sweep_part_body`) on these arrays, its place reached in ``stats[5]``, its status
    in ``ctl[JOB_STATUS]``, and ``ctl[DONE]`` = its number, stored with release ordering.

    Returns IDLE after ``idle_turns`` turns without a job (having said so in ``ctl[SERVING]``
    and found none posted since), or REBIND, leaving it undone, at a job posted for another
    binding than ``binding`` (other arrays: the caller serves it with those)."""
    done = _load_acquire(ctl, DONE)
    turns = 0
    _store_seq(ctl, SERVING, 1)
    while True:
        job = _load_seq(ctl, POSTED)
        if job == done:
            turns += 1
            if turns <= idle_turns:
                _pause()
                continue
            _store_seq(ctl, SERVING, 0)
            if _load_seq(ctl, POSTED) == done:  # none came while it said so: let it go
                return IDLE
            _store_seq(ctl, SERVING, 1)
            continue
        if ctl[JOB_BINDING] != binding:
            _store_seq(ctl, SERVING, 0)
            return REBIND
        turns = 0
        lo = ctl[JOB_LO]
        hi = ctl[JOB_HI]
        epoch = ctl[JOB_EPOCH]
        ahead = ctl[JOB_AHEAD] != 0
        t = lo
        status = WAITING
        while status == WAITING:  # the other part stops it if it must (work[9])
            t, status = _sweep_part_body(lo, t, hi, parts, grid, box, periodic, stats,
                                         half_skin, lists, work, epoch, scratch, ahead)
        stats[5] = t
        ctl[JOB_STATUS] = status
        _store_release(ctl, DONE, job)
        done = job


@kernel
def _post(ctl, binding, lo, hi, epoch, ahead):
    """Post a job for :func:`_serve` and return its number, negative if no server was
    serving (the caller then wakes one)."""
    ctl[JOB_BINDING] = binding
    ctl[JOB_LO] = lo
    ctl[JOB_HI] = hi
    ctl[JOB_EPOCH] = epoch
    ctl[JOB_AHEAD] = 1 if ahead else 0
    job = ctl[POSTED] + 1
    _store_seq(ctl, POSTED, job)
    return job if _load_seq(ctl, SERVING) != 0 else -job


@kernel_nogil
def _await(ctl, job, turns):
    """Whether job ``job`` is done, spinning up to ``turns`` turns for it."""
    for _ in range(turns):
        if _load_acquire(ctl, DONE) == job:
            return True
        _pause()
    return _load_acquire(ctl, DONE) == job


@njit(cache=True, inline="always")
def _displace_body(new_pos, parts, grid, box, periodic, bufs, half_skin, use_lists, lists,
                   mark_extra):
    """Move every slot to ``new_pos`` (slot order), keeping cells and lists true. Returns
    False if a cell overflowed (the caller rebuilds)."""
    pos, rad = parts[0], parts[1]
    x_list, mode = lists[3], lists[4]
    lvl_rmax, lvl_inv, lvl_n, lvl_off, members, counts, cell_of, level_of = grid
    n = pos.shape[0]
    for s in range(n):
        x = new_pos[s, 0]
        y = new_pos[s, 1]
        z = new_pos[s, 2]
        pos[s, 0] = x
        pos[s, 1] = y
        pos[s, 2] = z
        if use_lists:
            gx = _image(x - x_list[s, 0], box[0], periodic)
            gy = _image(y - x_list[s, 1], box[1], periodic)
            gz = _image(z - x_list[s, 2], box[2], periodic)
            b = half_skin * rad[s]
            if mode[s] == ESCAPED or gx * gx + gy * gy + gz * gz > b * b:
                _repair(s, half_skin, parts, grid, box, periodic, bufs, lists, mark_extra)
        new = _cell_index(level_of[s], x, y, z, lvl_inv, lvl_n, lvl_off)
        if new != cell_of[s] and not _move_to_cell(s, new, cell_of, members, counts):
            return False
    return True


@kernel
def _displace(new_pos, parts, grid, box, periodic, bufs, half_skin, use_lists, lists, mark_extra):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _displace_body(new_pos, parts, grid, box, True, bufs, half_skin, use_lists, lists,
                              mark_extra)
    return _displace_body(new_pos, parts, grid, box, False, bufs, half_skin, use_lists, lists,
                          mark_extra)


@njit(cache=True, inline="always")
def _measure_body(parts, grid, box, periodic, bufs, stats, part, use_lists, lists, scratch):
    """The overlaps of the whole state: stats = (summed relative overlap over ordered pairs,
    maximum relative overlap, overlapping pairs).

    The particles are visited in slot (spatial) order, each one's overlaps summed in
    increasing id into ``part[id]`` (from its list where it is listed: the list holds every
    particle it can overlap, in increasing id; else from the cells); the parts are then added
    in increasing id, as the plain reading adds them.
    """
    pos, rad, ids, where = parts
    cand, ov_id, ov_v, order = bufs
    nbr_start, nbr_len, nbr, mode = lists[0], lists[1], lists[2], lists[4]
    box0 = box[0]
    box1 = box[1]
    box2 = box[2]
    n = where.shape[0]
    worst = 0.0
    met = 0
    for s in range(n):
        r = rad[s]
        total = 0.0
        if use_lists and mode[s] == LISTED:
            # The sums of a relocation (its move left unused): the test and the sum of the
            # cells' path below, in the same order.
            _, _, _, total, worst, m, _ = _list_sums(s, pos[s, 0], pos[s, 1], pos[s, 2], r,
                                                     worst, pos, rad, nbr_start, nbr_len, nbr,
                                                     box0, box1, box2, periodic, scratch)
            met += m
        else:
            m = _collect(s, pos[s, 0], pos[s, 1], pos[s, 2], r, 0.0, parts, grid, box,
                         periodic, bufs)
            _sort_by_id(ov_id, m, order)
            for q in range(m):
                v = order[q]
                rel = (ov_v[v, 4] - ov_v[v, 3]) / r
                total += rel
                if rel > worst:
                    worst = rel
            met += m
        part[ids[s]] = total
    total = 0.0
    for i in range(n):
        total += part[i]
    stats[0] = total
    stats[1] = worst
    stats[2] = met // 2


@kernel
def _measure(parts, grid, box, periodic, bufs, stats, part, use_lists, lists, scratch):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _measure_body(parts, grid, box, True, bufs, stats, part, use_lists, lists,
                             scratch)
    return _measure_body(parts, grid, box, False, bufs, stats, part, use_lists, lists,
                         scratch)


# -- the Appendix 1 'grow' step -----------------------------------------------------------------
@njit(cache=True, inline="always")
def _grow_contacts(s, x, y, z, r, parts, grid, box, periodic, bufs, wall_margin, use_lists,
                   lists):
    """The overlaps 'grow' counts for slot ``s`` at ``(x, y, z)`` with radius ``r`` (from its
    list where it is listed, else from the cells), or -1 for a particle within
    ``wall_margin`` radii of a wall, which does not grow."""
    if not periodic:
        lim = wall_margin * r
        if x < lim or y < lim or z < lim or x > box[0] - lim or y > box[1] - lim \
                or z > box[2] - lim:
            return -1
    if not (use_lists and lists[4][s] == LISTED):
        return _collect(s, x, y, z, r, 0.0, parts, grid, box, periodic, bufs)
    pos, rad = parts[0], parts[1]
    nbr_start, nbr_len, nbr = lists[0], lists[1], lists[2]
    contact = 0
    a = nbr_start[s]
    for q in range(a, a + nbr_len[s]):
        c = nbr[q]
        dx = _image(x - pos[c, 0], box[0], periodic)
        dy = _image(y - pos[c, 1], box[1], periodic)
        dz = _image(z - pos[c, 2], box[2], periodic)
        if math.sqrt(dx * dx + dy * dy + dz * dz) < r + rad[c]:
            contact += 1
    return contact


@njit(cache=True, inline="always")
def _grow_screen_body(parts, grid, box, periodic, bufs, max_contacts, wall_margin,
                      use_lists, lists, flag):
    """``flag[id]`` = 1 for the particles that 'grow' must look at, as the packing is now:
    away from the walls, with at most ``max_contacts`` overlaps. In slot (spatial) order."""
    pos, rad, ids = parts[0], parts[1], parts[2]
    n = rad.shape[0]
    for s in range(n):
        flag[ids[s]] = 0
        # The count of _grow, the same way.
        contact = _grow_contacts(s, pos[s, 0], pos[s, 1], pos[s, 2], rad[s], parts, grid, box,
                                 periodic, bufs, wall_margin, use_lists, lists)
        if 0 <= contact <= max_contacts:
            flag[ids[s]] = 1


@kernel
def _grow_screen(parts, grid, box, periodic, bufs, max_contacts, wall_margin, use_lists, lists,
                 flag):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _grow_screen_body(parts, grid, box, True, bufs, max_contacts, wall_margin,
                                 use_lists, lists, flag)
    return _grow_screen_body(parts, grid, box, False, bufs, max_contacts, wall_margin, use_lists,
                             lists, flag)


@kernel
def _flag_near(x, y, z, reach, grid, periodic, bufs, ids, flag):
    """``flag[id]`` = 1 for every particle that may lie within ``reach + r_j`` of a point."""
    cand = bufs[0]
    nc = _gather(x, y, z, reach, grid, periodic, cand)
    for q in range(nc):
        flag[ids[cand[q]]] = 1


@njit(cache=True, inline="always")
def _grow_body(start, order_ids, parts, grid, box, periodic, bufs, caps, search, divisor,
               max_contacts, wall_margin, clip_gaps, sorted_insert, out, half_skin, use_lists,
               lists, mark_extra, flag):
    """Appendix 1 ``grow``: enlarge each particle with at most ``max_contacts`` overlaps by the
    sum of its four smallest gaps (capped by ``caps`` r) over ``divisor``, then relocate it.

    ``flag`` (by id, from :func:`_grow_screen`) marks the particles to look at: a particle
    that was near a wall or had more overlaps when the step began keeps them until a
    particle near it grows and moves, which flags its neighbourhood. The others are passed
    over without touching their data (most are; the few that grow are near few), with the
    result of looking at them.

    ``out`` = (particles grown, status, id of a particle whose radius became non-positive).
    Returns the next position in ``order_ids`` (status OVERFLOW: rebuild and go on).
    """
    pos, rad, ids, where = parts
    cand, ov_id, ov_v, order = bufs
    nbr_start, nbr_len, nbr, x_list, mode, marked = lists
    lvl_rmax, level_of = grid[0], grid[7]
    n = order_ids.shape[0]
    for t in range(start, n):
        if flag[order_ids[t]] == 0:
            continue
        s = where[order_ids[t]]
        r = rad[s]
        x = pos[s, 0]
        y = pos[s, 1]
        z = pos[s, 2]
        # Count the overlaps first, the cheap way: most particles have more than a few.
        contact = _grow_contacts(s, x, y, z, r, parts, grid, box, periodic, bufs, wall_margin,
                                 use_lists, lists)
        if contact < 0 or contact > max_contacts:
            continue
        # Neighbours within (search - 1) r of touching: gaps below the caps.
        m = _collect(s, x, y, z, r, (search - 1.0) * r, parts, grid, box, periodic, bufs)
        _sort_by_id(ov_id, m, order)
        dr1 = caps[0] * r
        dr2 = caps[1] * r
        dr3 = caps[2] * r
        dr4 = caps[3] * r
        for q in range(m):
            v = order[q]
            gap = ov_v[v, 3] - ov_v[v, 4]
            if clip_gaps and gap < 0.0:
                gap = 0.0  # an overlapping neighbour is a contact: no room, but no shrinking
            if sorted_insert:
                if gap < dr1:
                    dr4 = dr3
                    dr3 = dr2
                    dr2 = dr1
                    dr1 = gap
                elif gap < dr2:
                    dr4 = dr3
                    dr3 = dr2
                    dr2 = gap
                elif gap < dr3:
                    dr4 = dr3
                    dr3 = gap
                elif gap < dr4:
                    dr4 = gap
            else:  # the shifts in the order Appendix 1 prints them
                if gap < dr1:
                    dr2 = dr1
                    dr3 = dr2
                    dr4 = dr3
                    dr1 = gap
                elif gap < dr2:
                    dr3 = dr2
                    dr4 = dr3
                    dr2 = gap
                elif gap < dr3:
                    dr4 = dr3
                    dr3 = gap
                elif gap < dr4:
                    dr4 = gap
        r_new = r + (dr1 + dr2 + dr3 + dr4) / divisor
        rad[s] = r_new
        if not r_new > 0.0:
            out[1] = NONPOSITIVE
            out[2] = ids[s]
            return t + 1
        k = level_of[s]
        if r_new > lvl_rmax[k]:
            lvl_rmax[k] = r_new  # searches reach further until the next rebuild
        # Relocated with its new radius, as a sweep relocates it (5.19), (5.20).
        sx, sy, sz, _, _, _, moved = _cell_sums(s, x, y, z, r_new, 0.0, parts, grid, box,
                                                periodic, bufs)
        # Who overlapped it before, or may overlap it now, must be looked at again.
        _flag_near(x, y, z, r, grid, periodic, bufs, ids, flag)
        if moved > 0:
            x = _place(x + sx / moved, r_new, box[0], periodic)
            y = _place(y + sy / moved, r_new, box[1], periodic)
            z = _place(z + sz / moved, r_new, box[2], periodic)
            pos[s, 0] = x
            pos[s, 1] = y
            pos[s, 2] = z
        _flag_near(x, y, z, r_new, grid, periodic, bufs, ids, flag)
        out[0] += 1
        if use_lists:  # a new radius: the lists that hold it were made for the old one
            # The budgets scale with the radii: reach as far as the largest radius now.
            extra = max(mark_extra, 2.0 * half_skin * _largest(lvl_rmax))
            if mode[s] == LISTED:
                _relist(s, half_skin, parts, grid, box, periodic, bufs, lists, extra)
            else:
                _escape(s, r_new + extra, parts, grid, periodic, bufs, lists)
        new = _cell_index(level_of[s], x, y, z, grid[1], grid[2], grid[3])
        if new != grid[6][s] and not _move_to_cell(s, new, grid[6], grid[4], grid[5]):
            out[1] = OVERFLOW
            return t + 1
    return n


@kernel
def _grow(start, order_ids, parts, grid, box, periodic, bufs, caps, search, divisor, max_contacts,
          wall_margin, clip_gaps, sorted_insert, out, half_skin, use_lists, lists, mark_extra,
          flag):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _grow_body(start, order_ids, parts, grid, box, True, bufs, caps, search, divisor,
                          max_contacts, wall_margin, clip_gaps, sorted_insert, out, half_skin,
                          use_lists, lists, mark_extra, flag)
    return _grow_body(start, order_ids, parts, grid, box, False, bufs, caps, search, divisor,
                      max_contacts, wall_margin, clip_gaps, sorted_insert, out, half_skin,
                      use_lists, lists, mark_extra, flag)


# -- contacts -------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _contacts_body(parts, grid, box, periodic, bufs, gap, out):
    """``out[id]`` = neighbours of each particle with a gap below ``gap`` times its radius."""
    pos, rad, ids, where = parts
    n = where.shape[0]
    for s in range(n):  # in slot (spatial) order
        r = rad[s]
        out[ids[s]] = _collect(s, pos[s, 0], pos[s, 1], pos[s, 2], r, gap * r, parts, grid,
                               box, periodic, bufs)


@kernel
def _contacts(parts, grid, box, periodic, bufs, gap, out):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _contacts_body(parts, grid, box, True, bufs, gap, out)
    return _contacts_body(parts, grid, box, False, bufs, gap, out)


@njit(cache=True, inline="always")
def _pair_list_body(parts, grid, box, periodic, bufs, extra, out_i, out_j, out_gap):
    """Every pair (i < j) with a gap below ``extra``; returns how many (or -1 if the output
    arrays are too short)."""
    pos, rad, ids, where = parts
    cand, ov_id, ov_v, order = bufs
    n = where.shape[0]
    p = 0
    for i in range(n):
        s = where[i]
        r = rad[s]
        m = _collect(s, pos[s, 0], pos[s, 1], pos[s, 2], r, extra, parts, grid, box, periodic,
                     bufs)
        for q in range(m):
            j = ov_id[q]
            if j > i:
                if p >= out_i.shape[0]:
                    return -1
                out_i[p] = i
                out_j[p] = j
                out_gap[p] = ov_v[q, 3] - ov_v[q, 4]
                p += 1
    return p


@kernel
def _pair_list(parts, grid, box, periodic, bufs, extra, out_i, out_j, out_gap):
    # compiled apart for walls and for a periodic box (see _image)
    if periodic:
        return _pair_list_body(parts, grid, box, True, bufs, extra, out_i, out_j, out_gap)
    return _pair_list_body(parts, grid, box, False, bufs, extra, out_i, out_j, out_gap)


class _SweepServer:
    """The second thread of the planned sweeps, kept from one sweep to the next.

    Handing each sweep's second part to a pool thread cost 51 us of a 748 us sweep at 2x10^4
    particles and 194 us of a 380 us one at 6000 (the sleeping thread's wake-up, and the
    first part's wait for its particles meanwhile; steady sweeps of a relaxed packing, one
    run). This thread instead waits for the next part in a
    kernel that spins without the GIL (:func:`_serve`) for :attr:`IDLE_TURNS` turns, and
    only then sleeps until it is woken. A *binding* is the set of a grid's arrays it serves;
    a grid that has made new arrays (a rebuild), or another grid, binds anew, and each job
    names the binding it is for, so that no job runs on arrays it was not posted for. One per
    process (a forked child makes its own); it holds a grid's arrays only while it serves
    them."""

    #: Turns (each a ``pause``, some tens of ns) a server spins without a job before it
    #: sleeps: longer than the main thread's work between two planned sweeps.
    IDLE_TURNS = 20_000
    #: Turns the main thread spins for the second part to be done before it looks at the
    #: thread and gives the processor away.
    AWAIT_TURNS = 1 << 16

    def __init__(self) -> None:
        self.ctl = np.zeros(16, np.int64)
        self.pid = os.getpid()
        self.error: BaseException | None = None
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._key: tuple = ()
        self._binding = 0
        self._item = None  # (binding, the kernel's arguments) for the thread to serve
        self._thread = threading.Thread(target=self._loop, name="solderpaste-sweep",
                                        daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        try:
            while True:
                self._wake.wait()
                with self._lock:
                    self._wake.clear()
                    item = self._item
                if item is None:
                    continue
                if _serve(self.ctl, item[0], *item[1], self.IDLE_TURNS) == IDLE:
                    with self._lock:  # let the arrays go, unless it was woken meanwhile
                        if self._item is item and not self._wake.is_set():
                            self._item = None
                            self._key = ()  # (the next part binds anew)
                del item
        except BaseException as exc:  # pragma: no cover - a failed compilation, say
            self.error = exc

    def failed(self) -> bool:
        """Whether the thread has stopped (its error in :attr:`error`)."""
        return not self._thread.is_alive()

    def done(self, job: int) -> bool:
        """Whether job ``job`` is done (a read with acquire ordering)."""
        return _await(self.ctl, job, 0)

    def start(self, key: tuple, args: tuple, lo: int, hi: int, epoch: int,
              ahead: bool) -> int:
        """Start the part ``plan[lo:hi]`` on the arrays ``args`` (the grid's, identified by
        the objects ``key``); returns the job's number for :meth:`wait`."""
        if len(key) != len(self._key) or any(a is not b for a, b in zip(key, self._key)):
            with self._lock:
                self._binding += 1
                self._key = key
                self._item = (self._binding, args)
                self._wake.set()
        job = _post(self.ctl, self._binding, lo, hi, epoch, ahead)
        if job < 0:  # asleep, or going to sleep: wake it with these arrays
            with self._lock:
                if self._item is None or self._item[0] != self._binding:
                    self._item = (self._binding, args)
                self._wake.set()
        return abs(job)

    def wait(self, job: int) -> int:
        """Wait for job ``job``; returns its status."""
        while not _await(self.ctl, job, self.AWAIT_TURNS):
            if self.failed():
                raise RuntimeError("the second sweep thread stopped; set SOLDERPASTE_THREADS=1 "
                                   "to sweep in one thread") from self.error
            time.sleep(0)
        return int(self.ctl[JOB_STATUS])


_SERVER: _SweepServer | None = None
_SERVER_LOCK = threading.Lock()


def _sweep_server() -> _SweepServer:
    """This process's :class:`_SweepServer`, started on first use."""
    global _SERVER
    with _SERVER_LOCK:
        if _SERVER is None or _SERVER.pid != os.getpid() or _SERVER.failed():
            _SERVER = _SweepServer()
        return _SERVER


class CellGrid:
    """A multi-level cell list over a packing, with the relaxation kernels that use it.

    The grid keeps its own copies of the centres and radii, in its own (spatial) order;
    :meth:`centres` and :meth:`radii` return them by particle index, :meth:`set_centres`
    replaces them (and the box) and rebuilds.

    Parameters
    ----------
    centres : array, shape (N, 3) [m]
    radii : array, shape (N,) [m]
    box : array, shape (3,) [m]
    periodic : bool
    max_levels : int
        The most radius levels (factor two in radius each).
    skin : float [1]
        Verlet-list skin in radii: a list holds the neighbours closer than
        ``(r_i + r_j)(1 + skin / 2)``; 0 turns the lists off.

    Examples
    --------
    >>> import numpy as np
    >>> from solderpaste.packing._kernels import CellGrid
    >>> grid = CellGrid(np.array([[1.0, 1, 1], [2.5, 1, 1]]), np.ones(2), np.array([4.0, 2, 2]),
    ...                 periodic=False)
    >>> total, worst, pairs = grid.measure()
    >>> round(total, 12), round(worst, 12), pairs
    (1.0, 0.5, 1)
    """

    #: Keep the lists while at most this fraction of the particles search the cells.
    LIST_MARKED_LIMIT = 0.05
    #: Build lists when at most this fraction of the particles moved more than their budget
    #: in the last sweep.
    LIST_CALM_LIMIT = 0.02
    #: Spare entries of each list, for particles that are re-listed near it.
    LIST_SLACK = 4
    #: Where more than this fraction of the particles has drifted to be re-listed, every
    #: list is made anew instead (one by one costs some three times as much per particle).
    LIST_RELIST_FRACTION = 0.1
    #: Spare places in each cell (at least CELL_ROOM, or this fraction of the fullest cell)
    #: before a particle moving in forces a rebuild.
    CELL_ROOM = 4
    CELL_ROOM_FRACTION = 0.5
    #: Sweeps of at least this many particles run in the memory-friendly order where they
    #: may (see :func:`_sweep_part`) in one thread; below, the data are near enough in the
    #: caches for the plans not to pay...
    SCHEDULE_MIN_N = 50_000
    #: ... (and from THREAD_MIN_N on in two threads, below SWEEP_ORDER_MAX_N in the sweep
    #: order itself), if no move of the last sweep was longer
    #: than a quarter of the list budget, after re-listing the particles that drifted beyond
    #: this fraction of their budget (beyond the smaller fraction when a new walk is made).
    SCHEDULE_DRIFT = 0.75
    SCHEDULE_PLAN_DRIFT = 0.4
    #: Planned sweeps may run in two threads from this many particles on, where
    #: :func:`sweep_threads` allows: each thread sweeps half the box, the second one kept
    #: waiting for its parts (:class:`_SweepServer`). Whole runs in two threads took 1.04 of
    #: the time of one at 1000 particles, 0.88 at 2000 and 0.84 at 3000 on one machine; on
    #: another, 1.0-2.3 at 3000, hence the choice per block by measurement
    #: (:class:`~solderpaste.packing._threads.ThreadChoice`).
    THREAD_MIN_N = 2000
    #: Below this many particles, the two threads' plan is the sweep order itself, each
    #: thread taking its half of the box (:func:`_rank_parts`; from PREFETCH_MIN_N on asking
    #: for the data a few places on); from it on, a walk through space (:func:`_plan_parts`),
    #: as in one thread. Whole runs in the sweep order took 0.84-0.91 of the walk's time at
    #: 2x10^4, 0.95 at 4x10^4, 0.90 at 10^5 and 1.07 at 3x10^5 (where the data no longer fit
    #: in the caches, the walk's locality pays for its plans).
    SWEEP_ORDER_MAX_N = 150_000
    #: The axis the two halves are cut across (None: the box's longest side; at 2x10^4 in a
    #: cube the axis made no measurable difference).
    SPLIT_AXIS = None
    #: From this many particles on, the cells are laid out along a Z-order curve (for the
    #: planned sweeps), below in rows (a random-order sweep finds a particle's neighbours
    #: in fewer runs of memory).
    MORTON_MIN_N = 50_000
    #: 'grow' marks the particles it can act on first from this many particles on.
    GROW_SCREEN_MIN_N = 8000
    #: A sweep in the random order with lists asks for the data of the particles a few places
    #: on (:data:`PREFETCH_FAR` ...) from this many particles on, where they outgrow a core's
    #: own caches (1-2 MiB): such a sweep took 0.8 of its time at 10^5; at 2x10^4 it made no
    #: difference on a machine whose shared cache held the data, and took 0.71 of the time
    #: (0.91 at 10^4, 0.99 at 3000) on one where a random read of 4 MiB took 123 ns.
    PREFETCH_MIN_N = 5_000
    #: A sweep that searches the cells (the dense start, before lists) asks for the cells and
    #: the data of their members a few particles on from this many particles on
    #: (:func:`_ask_ahead_cells`): such a sweep took 0.52 of its time at 10^6 and 0.53 at
    #: 3x10^5, about the same at 5x10^4 and 10^5 (0.96-1.0, within the noise), and 1.15 at
    #: 2x10^4, whose data are in the caches (identical packings).
    CELL_PREFETCH_MIN_N = 150_000

    def __init__(self, centres, radii, box, *, periodic: bool,
                 max_levels: int = MAX_LEVELS, skin: float = 0.1) -> None:
        self.periodic = bool(periodic)
        self.max_levels = int(max_levels)
        self.half_skin = 0.5 * float(skin)
        self.box = np.ascontiguousarray(box, dtype=np.float64).copy()
        n = np.asarray(radii).size
        # Each particle's centre and radius side by side: one cache line holds both.
        self.pos = np.empty((n, 4))
        self.pos[:, :3] = centres
        self.pos[:, 3] = radii
        self.rad = self.pos[:, 3]
        if n and not (np.all(np.isfinite(self.rad)) and self.rad.min() > 0.0):
            # The kernels index the cells by radius level: a radius <= 0 made no level at all
            # and wrote out of bounds (a crash, found by the fuzz tests through a contraction
            # that drove force-biased's outer scale below zero).
            raise ValueError(f"CellGrid: every radius must be finite and > 0, not "
                             f"{self.rad.min()!r} (a caller scaled them wrongly)")
        self.ids = np.arange(n, dtype=np.int64)
        self.where = np.arange(n, dtype=np.int64)
        self._bufs = (np.empty(n, np.int64), np.empty(n, np.int64), np.empty((n, 5)),
                      np.empty(n, np.int64))
        self._lists = (np.zeros(n + 1, np.int64), np.zeros(n, np.int64),
                       np.empty(16 * n, np.int32), np.empty((n, 3)), np.zeros(n, np.int8),
                       np.zeros(1, np.int64))
        self.lists = False
        self.calm = False  # whether the last sweep moved few particles beyond their budget
        self._scratch = np.zeros((2, 8, LIST_RUN))  # the sweeps' list sums', per thread
        self.list_builds = 0
        self.rebuilds = -1
        self.schedule = True  # whether sweeps may run in the memory-friendly order
        self.scheduled = 0  # sweeps run that way
        self.aborted = 0  # sweeps that gave it up (a particle left its budget)
        self.plans = 0  # plans made for them (a new order or walk; not a new 'cross' alone)
        self._plan_for = None  # the sweep order (particle indices) the plan is made for
        # k >= 0: every listed particle beyond SCHEDULE_DRIFT of its budget is among
        # _work[12][:k] (the last planned sweep noted them, nothing else moved since); -1:
        # unknown, look at every one
        self._noted = -1
        self.long_moves = n  # the last sweep's moves beyond a quarter of the list budget
        self._work = None
        self._own_for = None  # (rebuild, parts) the plans' parts were drawn for
        self._plan_parts = 0  # the parts the plan is made for
        self._ranked = None  # (sweep order, parts' draw) of a plan in the sweep order
        self._n0 = n  # the particles of its first part
        self._epoch = 0  # planned sweeps run (the marks of the particles done)
        self._executor = None  # the second thread of a list build
        self._choice = None  # the thread count of each block, by measurement (ThreadChoice)
        self._choice_order = None  # the sweep order of the current block
        self._halves = None  # a planned sweep's counts, per part
        self._bufs2 = None  # that thread's scratch, where it makes lists
        self._part = np.empty(n)  # per particle, by id (measure)
        self._flag = np.empty(n, np.int8)  # per particle, by id (grow)
        self._slots_of = None  # the sweep order _slots is made for, at rebuild _slots_at
        self._slots = None
        self._slots_at = -1
        self.rebuild()

    @property
    def n_particles(self) -> int:
        return int(self.rad.size)

    @property
    def n_levels(self) -> int:
        return int(self._grid[0].size)

    @property
    def marked(self) -> int:
        """Particles that search the cells instead of their lists."""
        return int(self._lists[5][0])

    @property
    def _parts(self):
        return (self.pos, self.rad, self.ids, self.where)

    def rebuild(self) -> None:
        """Rebuild levels and cells from the current centres and radii (drops the lists)."""
        perm, level, cell, members, counts, rmax, inv, cells, off = _build(
            self.pos, self.rad, self.box, self.max_levels, self.CELL_ROOM,
            self.CELL_ROOM_FRACTION, self.n_particles >= self.MORTON_MIN_N)
        self.pos = np.ascontiguousarray(self.pos[perm])
        self.rad = self.pos[:, 3]
        self.ids = np.ascontiguousarray(self.ids[perm])
        self.where[self.ids] = np.arange(self.ids.size)
        self._grid = (rmax, inv, cells, off, members, counts, cell, level)
        self.lists = False
        self.rebuilds += 1
        self._plan_for = None
        self._noted = -1

    def _build_lists(self) -> None:
        n = self.n_particles
        two = self.threads == 2
        while True:
            nbr = self._lists[2]
            args = (self._parts, self._grid, self.box, self.periodic)
            rest = (self.half_skin, self.LIST_SLACK, self._lists)
            if two:  # each half in a thread, the second into a list of its own, then joined
                half = n // 2
                if self._bufs2 is None or self._bufs2[0].size != n:
                    self._bufs2 = tuple(np.empty_like(b) for b in self._bufs)
                tail = np.empty(nbr.size // 2 + 16, np.int32)
                future = self._pool().submit(_build_lists, half, n, *args, self._bufs2, *rest,
                                             tail)
                used = _build_lists(0, half, *args, self._bufs, *rest, nbr)
                tail_used = future.result()
                ok = used >= 0 and tail_used >= 0 and _join_lists(
                    self._lists[0], nbr, half, n, used, tail, tail_used)
            else:
                used = _build_lists(0, n, *args, self._bufs, *rest, nbr)
                ok = used >= 0
                if ok:
                    self._lists[0][n] = used
            if ok:
                break
            old = self._lists
            self._lists = (old[0], old[1], np.empty(2 * old[2].size, np.int32), old[3],
                           old[4], old[5])
        self._lists[5][0] = 0  # none marked
        self.lists = True
        self.list_builds += 1
        self._plan_for = None
        self._noted = 0  # every particle is at its list position

    @property
    def _mark_extra(self) -> float:
        return 2.0 * self.half_skin * float(self._grid[0].max())

    # -- by particle index --------------------------------------------------------------------
    def centres(self):
        """The centres [m] by particle index (a copy)."""
        out = np.empty((self.n_particles, 3))
        out[self.ids] = self.pos[:, :3]
        return out

    def radii(self):
        """The radii [m] by particle index (a copy)."""
        out = np.empty_like(self.rad)
        out[self.ids] = self.rad
        return out

    def set_centres(self, centres, box=None) -> None:
        """Replace the centres (by particle index) and optionally the box; rebuild."""
        if box is not None:
            self.box = np.ascontiguousarray(box, dtype=np.float64).copy()
        self.pos[:, :3] = np.asarray(centres, dtype=np.float64)[self.ids]
        self.rebuild()

    def displace(self, centres) -> None:
        """Move the particles to ``centres`` (by particle index, same box) without a rebuild:
        small moves (a disturbance) keep the lists."""
        new = np.ascontiguousarray(np.asarray(centres, dtype=np.float64)[self.ids])
        self._plan_for = None  # it may re-list particles
        self._noted = -1
        if not _displace(new, self._parts, self._grid, self.box, self.periodic, self._bufs,
                         self.half_skin, self.lists, self._lists, self._mark_extra):
            self.pos[:, :3] = new
            self.rebuild()

    # -- kernels ------------------------------------------------------------------------------
    def sweep(self, order_ids) -> tuple[float, float, int]:
        """One relocation sweep in the order ``order_ids`` (particle indices); returns the
        summed and the maximum relative overlap and the overlaps the sweep met.

        A new order is a new array: while the same array comes back (the sweeps of a block),
        the grid reuses what it derived from it (the order in slots, the plan)."""
        if order_ids is not self._choice_order:  # a new block: its thread count
            self._choice_order = order_ids
            if self._choice is not None:
                self._choice.next_block()
        if self.lists and self._choice is not None:
            start = time.perf_counter()
            result = self._sweep_once(order_ids)
            self._choice.record(time.perf_counter() - start)
            return result
        return self._sweep_once(order_ids)

    def _sweep_once(self, order_ids) -> tuple[float, float, int]:
        n = self.n_particles
        if self.half_skin > 0.0:
            if self.lists and self.marked > self.LIST_MARKED_LIMIT * n:
                self.lists = False
            if not self.lists and self.calm:
                self._build_lists()
        # In slots: the sweep reads its order in sequence, not through a random lookup.
        order_slots = self._order_slots(order_ids)
        stats = np.zeros(5)
        if self._may_schedule(order_ids, order_slots):
            status, planned = self._sweep_planned()
            if status != ABORTED:
                self.scheduled += 1
                if status == OVERFLOW:
                    self.rebuild()
                    self._build_lists()
                return self._finish_sweep(planned)
            self.aborted += 1  # the centres are as they were: sweep in the sweep order
        self._plan_for = None  # the sweep may re-list particles: plan anew
        self._noted = -1  # and it notes no drifts
        t = 0
        while t < n:
            ahead = n >= (self.PREFETCH_MIN_N if self.lists else self.CELL_PREFETCH_MIN_N)
            t, status = _sweep(t, order_slots, self._parts, self._grid, self.box,
                               self.periodic, self._bufs, stats, self.half_skin, self.lists,
                               self._lists, self._mark_extra, ahead, self._scratch[0])
            if status == OVERFLOW:
                lists = self.lists
                self.rebuild()
                order_slots = self._order_slots(order_ids)
                if lists:  # the lists hold slots: make them anew in the new order
                    self._build_lists()
        return self._finish_sweep(stats)

    def _order_slots(self, order_ids):
        """The sweep order in slots: a gather through the whole of ``where``, made once per
        order and per rebuild (which moves the slots), not once per sweep."""
        if self._slots_of is not order_ids or self._slots_at != self.rebuilds:
            self._slots = self.where[order_ids]
            self._slots_of = order_ids
            self._slots_at = self.rebuilds
        return self._slots

    def _finish_sweep(self, stats) -> tuple[float, float, int]:
        n = self.n_particles
        self.calm = stats[3] <= self.LIST_CALM_LIMIT * n
        self.long_moves = int(stats[4])
        return float(stats[0]), float(stats[1]), int(stats[2])

    @property
    def threads(self) -> int:
        """Threads a planned sweep of this grid uses: 1 below :attr:`THREAD_MIN_N` particles,
        where :func:`sweep_threads` allows one, or where the packing runs in a thread of its
        own (as a dask worker runs it: one of several already); else 2 where
        ``SOLDERPASTE_THREADS`` says so, and otherwise the count that was faster in the last
        blocks of sweeps (:class:`~solderpaste.packing._threads.ThreadChoice`)."""
        if self.n_particles < self.THREAD_MIN_N:
            return 1
        if threading.current_thread() is not threading.main_thread():
            return 1
        allowed = min(2, sweep_threads())
        if allowed < 2 or threads_setting() is not None:
            return allowed
        if self._choice is None:
            from solderpaste.packing._threads import ThreadChoice

            self._choice = ThreadChoice()
        return self._choice.threads

    def _may_schedule(self, order_ids, order_slots) -> bool:
        """Whether the next sweep may run in parts (:func:`_sweep_part`: lists in use, every
        particle listed, the last sweep's moves well inside the budgets), after re-listing
        the drifted particles and making the plan where it is not made for this sweep order
        and these lists.

        In two threads below :attr:`SWEEP_ORDER_MAX_N` the plan is the sweep order itself, cut
        into the two halves of the box (:func:`_rank_parts`): the data are in the caches, so
        a walk through space gains nothing there, and a re-listing only adds to ``cross``
        instead of asking for a plan anew."""
        if not (self.schedule and self.lists):
            return False
        n = self.n_particles
        parts = self.threads
        if n < self.SCHEDULE_MIN_N and parts == 1:
            return False
        if self.long_moves > 0:
            return False
        ranked = parts == 2 and n < self.SWEEP_ORDER_MAX_N
        if self._work is None:
            # rank, npred, stack, plan, done, summed overlaps by rank, centres before,
            # cross, finished (epoch), abort flag, pending cell moves, part, noted drifts
            self._work = (np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n, np.int64),
                          np.empty(n, np.int64), np.empty(n, np.int8), np.empty(n),
                          np.empty((n, 3)), np.empty(n, np.int8), np.zeros(n, np.int64),
                          np.zeros(1, np.int64), np.empty(n, np.int64), np.zeros(n, np.int8),
                          np.empty(n, np.int64))
        w = self._work
        current = self._plan_for is order_ids and self._plan_parts == parts
        # A new walk through space re-lists the particles beyond SCHEDULE_PLAN_DRIFT of their
        # budgets; the sweeps that reuse it only those beyond SCHEDULE_DRIFT (moves below a
        # quarter of the budget take many sweeps to get there), so that a plan usually lasts
        # its block.
        drift = self.SCHEDULE_DRIFT if (ranked or current) else self.SCHEDULE_PLAN_DRIFT
        relisted = 0
        # The sweep-order plan's sweeps note what they take beyond SCHEDULE_DRIFT: where the
        # last one did (and nothing else moved since), only those are looked at, and where it
        # noted none (two sweeps in three at 2x10^4), there is nothing to do.
        noted = self._noted if ranked else -1
        if self.marked == 0 and noted != 0:
            keep_cross = ranked and current
            relisted = _relist_drifted(self._parts, self._grid, self.box, self.periodic,
                                       self._bufs, self.half_skin, self._lists,
                                       self._mark_extra, drift * self.half_skin,
                                       int(self.LIST_RELIST_FRACTION * n), keep_cross, w[11],
                                       w[7], w[12], noted)
            if relisted and not keep_cross:
                self._plan_for = None
            self._noted = 0 if ranked else -1  # none is beyond the drift now
        if self.marked > 0 or relisted < 0:  # a re-listing did not fit, or too many drifted
            self._build_lists()
        if self._plan_for is not order_ids or self._plan_parts != parts:
            own = w[11]
            # The parts are drawn once per rebuild (which moves the slots), not per plan: any
            # split gives the same sweep, and the particles move little between rebuilds
            # (the median cost a third of a plan at 2x10^4).
            if self._own_for != (self.rebuilds, parts):
                if parts == 2:  # two halves of the box across its longest side
                    axis = int(np.argmax(self.box)) if self.SPLIT_AXIS is None \
                        else self.SPLIT_AXIS
                    x = self.pos[:, axis]
                    own[:] = x >= np.median(x)
                else:
                    own[:] = 0
                self._own_for = (self.rebuilds, parts)
            if ranked:
                # 'cross' depends on the lists and the parts, not on the order: a plan for
                # another order that nothing has made void since (every change of the lists
                # but a re-listing that keeps 'cross' sets _plan_for to None) leaves it true.
                cross_holds = self._plan_for is not None and self._ranked is not None \
                    and self._ranked[1] == self._own_for
                if self._ranked is None or self._ranked[0] is not order_ids \
                        or self._ranked[1] != self._own_for:
                    self._n0 = _rank_parts(order_slots, own, w[0], w[3])
                    self._ranked = (order_ids, self._own_for)
                    self.plans += 1
                # else the same order in the same parts: only the lists changed
                if not cross_holds:
                    _cross_parts(self._lists[0], self._lists[1], self._lists[2], own, w[7])
            else:
                self._n0 = _plan_parts(order_slots, self._lists[0], self._lists[1],
                                       self._lists[2], own, w[0], w[1], w[4], w[2], w[3], w[7])
                self._ranked = None
                self.plans += 1
            self._plan_for = order_ids
            self._plan_parts = parts
        return True

    def _run_part(self, lo: int, hi: int, stats, server=None, job: int = 0) -> int:
        """Run ``plan[lo:hi]`` (:func:`_sweep_part`), giving the processor away while it
        waits long for the other part (job ``job`` of ``server``: if its thread stopped,
        this part stops too); ``stats[5]`` = where it stopped."""
        t = lo
        while True:
            other_done = server is not None and server.done(job)
            t, status = _sweep_part(lo, t, hi, self._parts, self._grid, self.box, self.periodic,
                                    stats, self.half_skin, self._lists, self._work,
                                    self._epoch, self._scratch,
                                    self._ranked is not None
                                    and self.n_particles >= self.PREFETCH_MIN_N)
            if status != WAITING:
                stats[5] = t
                return status
            if other_done:  # it waited a whole round for a part that was done before it
                raise RuntimeError("a planned sweep waited for a particle the other part "
                                   "never did: a bug; set SOLDERPASTE_THREADS=1 to sweep "
                                   "in one thread")
            if server is not None and server.failed():
                self._work[9][0] = 1  # it stopped short: so do we
            time.sleep(0)

    def _sweep_planned(self):
        """One sweep along the plan, in two threads where the plan has two parts. Returns
        (status, stats as :func:`_sweep` leaves them)."""
        n = self.n_particles
        n0 = self._n0
        self._epoch += 1
        self._work[9][0] = 0
        if self._halves is None:
            self._halves = np.zeros((2, 9))
        part = self._halves
        part[:] = 0.0
        # In the sweep order the particles it takes beyond SCHEDULE_DRIFT are noted (walks
        # re-list at two drifts, so they look at every particle).
        noting = self._ranked is not None
        part[:, 7] = self.SCHEDULE_DRIFT ** 2 if noting else np.inf
        if self._plan_parts == 2 and 0 < n0 < n:
            server = _sweep_server()
            args = (part[1], self._parts, self._grid, self.box, self.periodic, self.half_skin,
                    self._lists, self._work, self._scratch)
            key = (part, self.pos, self.rad, self._grid, self.box, self._lists, self._work,
                   self._scratch, self.periodic, self.half_skin)
            job = server.start(key, args, n0, n, self._epoch,
                               self._ranked is not None and n >= self.PREFETCH_MIN_N)
            try:
                first = self._run_part(0, n0, part[0], server, job)
            except BaseException:  # interrupted: stop the other thread before going
                self._work[9][0] = 1
                server.wait(job)
                raise
            try:
                second = server.wait(job)
            except RuntimeError:  # the thread stopped: put back what the first part moved
                part[1, 5] = n0
                _finish_parts(self.pos, self._grid, part, self._work, n0, ABORTED)
                raise
            status = ABORTED if ABORTED in (first, second) else OK
        else:
            part[1, 5] = n0
            status = self._run_part(0, n0, part[0])
            if n0 < n:
                status = max(status, self._run_part(n0, n, part[1]))
        status = _finish_parts(self.pos, self._grid, part, self._work, n0, status)
        self._noted = int(part[0, 8]) if noting and status != ABORTED else -1
        stats = np.array([part[0, 6], part[:, 0].max(), part[:, 1].sum(), part[:, 2].sum(),
                          part[:, 3].sum()])
        return status, stats

    def _pool(self):
        if self._executor is None:
            from concurrent.futures import ThreadPoolExecutor

            self._executor = ThreadPoolExecutor(1, thread_name_prefix="solderpaste-lists")
            weakref.finalize(self, self._executor.shutdown, wait=False)
        return self._executor

    def measure(self) -> tuple[float, float, int]:
        """(summed relative overlap over ordered pairs, maximum relative overlap,
        overlapping pairs) of the current state."""
        stats = np.zeros(3)
        _measure(self._parts, self._grid, self.box, self.periodic, self._bufs, stats,
                 self._part, self.lists, self._lists, self._scratch[0])
        return float(stats[0]), float(stats[1]), int(stats[2])

    def grow(self, order_ids, *, caps, search: float, divisor: float, max_contacts: int,
             wall_margin: float, clip_gaps: bool, sorted_insert: bool) -> tuple[int, int]:
        """The Appendix 1 'grow' step in the order ``order_ids``; returns (particles grown,
        id of a particle whose radius became non-positive or -1)."""
        out = np.zeros(3, np.int64)
        out[2] = -1
        caps = np.ascontiguousarray(caps, dtype=np.float64)
        self._plan_for = None  # it re-lists the particles it grows
        self._noted = -1
        t = 0
        n = self.n_particles
        if n >= self.GROW_SCREEN_MIN_N:  # below, the data are in the caches anyway
            _grow_screen(self._parts, self._grid, self.box, self.periodic, self._bufs,
                         int(max_contacts), float(wall_margin), self.lists, self._lists,
                         self._flag)
        else:
            self._flag[:] = 1
        while t < n:
            out[1] = OK
            t = _grow(t, order_ids, self._parts, self._grid, self.box, self.periodic,
                      self._bufs, caps, float(search), float(divisor), int(max_contacts),
                      float(wall_margin), bool(clip_gaps), bool(sorted_insert), out,
                      self.half_skin, self.lists, self._lists, self._mark_extra, self._flag)
            if out[1] == NONPOSITIVE:
                return int(out[0]), int(out[2])
            if out[1] == OVERFLOW:
                self.rebuild()
        return int(out[0]), -1

    def contacts(self, gap: float):
        """Number of neighbours of each particle (by index) whose gap is below ``gap`` times
        the particle's own radius (overlaps included)."""
        out = np.zeros(self.n_particles, np.int64)
        _contacts(self._parts, self._grid, self.box, self.periodic, self._bufs, float(gap), out)
        return out

    def pairs(self, gap: float):
        """Every pair ``i < j`` whose gap ``l_ij - r_i - r_j`` is below ``gap`` [m]: arrays
        ``(i, j, gap)``."""
        size = max(16, 8 * self.n_particles)
        while True:
            out_i = np.empty(size, np.int64)
            out_j = np.empty(size, np.int64)
            out_g = np.empty(size)
            p = _pair_list(self._parts, self._grid, self.box, self.periodic, self._bufs,
                           float(gap), out_i, out_j, out_g)
            if p >= 0:
                return out_i[:p].copy(), out_j[:p].copy(), out_g[:p].copy()
            size *= 4
