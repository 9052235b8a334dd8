"""A plain reading of the relocation algorithm: the oracle of the numba kernels.

The same algorithm as :mod:`solderpaste.packing.relocation`, written as Appendix 1 is written —
subroutines ``sequence``, ``moving``, ``vibrate``, ``check`` and ``grow`` and the main
programme — with an O(N^2) scan over every other particle in place of the cell lists, and in
plain Python and numpy. It draws the same random numbers in the same order (one uniform per
particle for each new sweep order, one per coordinate for each disturbance), visits the
neighbours of a particle in increasing index and does the same floating-point operations, so
the two readings give the same packing and history to rounding (bit for bit on the machines we
test). Use it at small N (it costs about ``N^2`` numpy element operations per sweep); the
tests and ``benchmarks/bench_packing.py`` compare it with the numba kernels.

Examples
--------
>>> import numpy as np
>>> from solderpaste.core.relaxation import generate_collective
>>> from solderpaste.packing.reference import relax_reference
>>> from solderpaste.packing.relocation import RelocationAlgorithm
>>> rng = np.random.default_rng(0)
>>> state = generate_collective(np.ones(40), rng)
>>> final, history = relax_reference(RelocationAlgorithm(), state, rng, tolerance=1e-2,
...                                  max_sweeps=30)
>>> history.sweeps
30
"""

from __future__ import annotations

import math

import numpy as np

from solderpaste.core.relaxation import (
    NOMINAL_CONTACTS,
    HistoryRecorder,
    PackingState,
    RelaxationHistory,
)
from solderpaste.packing.relocation import (
    RelocationAlgorithm,
    expansion_shrink,
    grow_error,
    scales_centres,
)

__all__ = ["neighbours", "overlap_measure", "relax_reference"]


class _Stop(Exception):
    pass


def _image(d, length: float, periodic: bool):
    if periodic:
        return d - length * np.floor(d / length + 0.5)
    return d


def _place(x: float, r: float, length: float, periodic: bool) -> float:
    if periodic:
        return x - length * math.floor(x / length)
    return min(max(x, r), length - r)


def neighbours(x, radii, box, periodic: bool, i: int, point, reach: float, extra: float):
    """Every ``j != i`` with ``l < (reach + r_j) + extra`` from ``point``, in increasing index:
    ``(j, dx, dy, dz, l, reach + r_j)`` as arrays (the nearest-image vector from ``j``)."""
    dx = _image(point[0] - x[:, 0], box[0], periodic)
    dy = _image(point[1] - x[:, 1], box[1], periodic)
    dz = _image(point[2] - x[:, 2], box[2], periodic)
    d = np.sqrt(dx * dx + dy * dy + dz * dz)
    rr = reach + radii
    near = d < rr + extra
    near[i] = False
    j = np.flatnonzero(near)
    return j, dx[j], dy[j], dz[j], d[j], rr[j]


def overlap_measure(x, radii, box, periodic: bool) -> tuple[float, float, int]:
    """(summed relative overlap over ordered pairs, maximum relative overlap, overlapping
    pairs): Appendix 1 ``check``'s sums, in increasing index."""
    total, worst, met = 0.0, 0.0, 0
    for i in range(radii.size):
        r = float(radii[i])
        j, _, _, _, d, rr = neighbours(x, radii, box, periodic, i, x[i], r, 0.0)
        part = 0.0
        for q in range(j.size):
            rel = (float(rr[q]) - float(d[q])) / r
            part += rel
            if rel > worst:
                worst = rel
        total += part
        met += j.size
    return total, worst, met // 2


def _relocate(x, radii, box, periodic, i, r, point, stats=None):
    """Move particle ``i`` (radius ``r``) to the mean of its touching positions (5.19, 5.20)."""
    j, dx, dy, dz, d, rr = neighbours(x, radii, box, periodic, i, point, r, 0.0)
    sx = sy = sz = 0.0
    srel = 0.0
    moved = 0
    for q in range(j.size):
        dq, rq = float(d[q]), float(rr[q])
        if stats is not None:
            rel = (rq - dq) / r
            srel += rel
            if rel > stats[1]:
                stats[1] = rel
        if dq > 0.0:
            g = (rq - dq) / dq
            sx += float(dx[q]) * g
            sy += float(dy[q]) * g
            sz += float(dz[q]) * g
            moved += 1
    if stats is not None:
        stats[0] += srel
        stats[2] += j.size
    px, py, pz = float(point[0]), float(point[1]), float(point[2])
    if moved > 0:
        px = px + sx / moved
        py = py + sy / moved
        pz = pz + sz / moved
    return moved, px, py, pz


def _grow(x, radii, box, periodic, order, p) -> tuple[int, int]:
    """Appendix 1 ``grow``; returns (particles grown, index of a non-positive radius or -1)."""
    grown = 0
    caps = p["grow_gap_caps"]
    search = p["grow_search"]
    clip = p["grow_gaps"] == "clip"
    sorted_insert = p["grow_insertion"] == "sorted"
    for i in order:
        r = float(radii[i])
        if not periodic:
            lim = p["grow_wall_margin"] * r
            if np.any(x[i] < lim) or np.any(x[i] > box - lim):
                continue
        j, _, _, _, d, rr = neighbours(x, radii, box, periodic, i, x[i], r, (search - 1.0) * r)
        contact = int(np.count_nonzero(d < rr))
        if contact > p["grow_max_contacts"]:
            continue
        dr = [caps[0] * r, caps[1] * r, caps[2] * r, caps[3] * r]
        for q in range(j.size):
            gap = float(d[q]) - float(rr[q])
            if clip and gap < 0.0:
                gap = 0.0
            if sorted_insert:
                for slot in range(4):
                    if gap < dr[slot]:
                        dr[slot + 1:] = dr[slot:3]
                        dr[slot] = gap
                        break
            elif gap < dr[0]:  # the shifts in the printed order: dr(2..4) all become dr(1)
                dr[1] = dr[0]
                dr[2] = dr[1]
                dr[3] = dr[2]
                dr[0] = gap
            elif gap < dr[1]:
                dr[2] = dr[1]
                dr[3] = dr[2]
                dr[1] = gap
            elif gap < dr[2]:
                dr[3] = dr[2]
                dr[2] = gap
            elif gap < dr[3]:
                dr[3] = gap
        r_new = r + (dr[0] + dr[1] + dr[2] + dr[3]) / p["grow_divisor"]
        if not r_new > 0.0:
            radii[i] = r_new
            return grown, int(i)
        radii[i] = r_new
        moved, px, py, pz = _relocate(x, radii, box, periodic, i, r_new, x[i])
        if moved > 0:
            x[i] = (_place(px, r_new, box[0], periodic), _place(py, r_new, box[1], periodic),
                    _place(pz, r_new, box[2], periodic))
        grown += 1
    return grown, -1


def relax_reference(algorithm: RelocationAlgorithm, state: PackingState, rng, *,
                    tolerance: float = 1e-4, max_sweeps: int | None = None
                    ) -> tuple[PackingState, RelaxationHistory]:
    """Relax ``state`` with ``algorithm``'s parameters, the plain way.

    Same arguments and results as :meth:`RelocationAlgorithm.relax` (without a progress bar).
    """
    p = algorithm.params
    x = state.centres.copy()
    radii = state.radii.copy()
    box = state.box.copy()
    periodic = state.periodic
    n = radii.size
    norm = NOMINAL_CONTACTS * n
    mean_radius = float(radii.mean())
    recorder = HistoryRecorder(state, tolerance=tolerance, max_sweeps=max_sweeps)
    counters = {"rounds": 0, "expansions": 0, "grown": 0, "completed": 0}

    def sequence():
        return np.argsort(rng.random(n))

    def vibrate(index):
        nonlocal x
        u = rng.random((n, 3))
        amp = p["vibration_amplitude"] * mean_radius / math.sqrt(index)
        delta = amp * (1.0 - 2.0 * u)
        if periodic:
            x = x + delta
            x = x - box * np.floor(x / box)
        else:
            lim = p["vibration_wall_margin"] * radii[:, None]
            keep = (x < lim) | (x > box - lim)
            x = np.where(keep, x, x + delta)

    def check():
        nonlocal x, box
        total, _, _ = overlap_measure(x, radii, box, periodic)
        mean = total / norm
        counters["last_check_overlap"] = mean  # what decided (see unconverged_advice)
        if mean <= tolerance:
            return True
        shrink = expansion_shrink(mean, p)
        if scales_centres(p, n, periodic):
            x, box = x / shrink, box / shrink
        else:
            new_box = box / shrink
            x, box = x + (new_box - box) / 2.0, new_box
        counters["expansions"] += 1
        return False

    def moving(order, blocks, index, round_index):
        for k in range(1, blocks + 1):
            for il in range(1, p["sweeps_per_block"] + 1):
                if not recorder.may_sweep():
                    raise _Stop
                stats = [0.0, 0.0, 0]
                for i in order:
                    r = float(radii[i])
                    moved, px, py, pz = _relocate(x, radii, box, periodic, i, r, x[i], stats)
                    x[i] = (_place(px, r, box[0], periodic), _place(py, r, box[1], periodic),
                            _place(pz, r, box[2], periodic))
                recorder.record(mean_overlap=stats[0] / norm, max_overlap=stats[1],
                                overlap_count=stats[2], box=box, round_index=round_index)
                if p["grow"] and index >= p["grow_first_round"] \
                        and k > p["grow_skip_blocks"] and il == p["grow_sweep"]:
                    grown, bad = _grow(x, radii, box, periodic, order, p)
                    counters["grown"] += grown
                    if bad >= 0:
                        raise grow_error(algorithm._owner(), bad, float(radii[bad]))
            order = sequence()
        return order

    converged = False
    try:
        order = sequence()
        order = moving(order, p["first_pass_blocks"], 1, 0)
        vibrate(1)
        blocks = p["blocks_per_round"]
        for i in range(1, p["max_rounds"] + 1):
            counters["rounds"] = i
            order = moving(order, blocks, i, i)
            order = sequence()
            if not check():
                if i < p["max_rounds"]:
                    blocks = p["long_round_blocks"] if i == p["long_round"] \
                        else p["blocks_per_round"]
                    for _ in range(p["vibrations_per_round"]):
                        vibrate(i)
                continue
            converged = True
            order = sequence()
            for j in range(p["settle_first_index"], p["settle_first_index"] + p["settle_rounds"]):
                vibrate(j)
                order = moving(order, p["settle_blocks"], j, i)
                check()
            break
        counters["completed"] = 1
    except _Stop:
        pass
    total, worst, pairs = overlap_measure(x, radii, box, periodic)
    recorder.finish(converged=converged, final_mean_overlap=total / norm,
                    final_max_overlap=worst, final_overlap_pairs=pairs, counters=counters)
    return PackingState(radii, x, box, state.boundary), recorder.history
