"""Jodrey–Tory relaxation: separate the worst overlapping pair first (thesis 5.2.2 B).

Registered as the relaxation algorithm ``jodrey-tory``. Jodrey and Tory (1985) give every
particle an *outer* radius ``f_out r_i`` (a common scale ``f_out`` of the powder's radii) and
an *inner* radius ``f_in r_i``, with ``f_in`` the smallest pair distance

.. math::

    f_{in} = \\min_{i<j} \\frac{l_{ij}}{r_i + r_j} .

The pair with the largest overlap (the smallest ``l_ij / (r_i + r_j)``, kept in a priority
queue: a binary heap) is separated symmetrically along its line of centres until it touches at
the outer radius, each particle moving by :math:`(f_{out}(r_i + r_j) - l_{ij})/2`; the queue
is updated for every pair of the two particles, and after every separation the outer scale
contracts,

.. math::

    f_{out} \\leftarrow f_{out} - \\left(\\tfrac12\\right)^{\\delta}
        \\frac{f_{out}^{0} - f_{in}^{0}}{\\tau N}, \\qquad
    \\delta = \\lfloor -\\log_{10}(f_{out} - f_{in}) \\rfloor ,

with ``tau`` the contraction rate (``contraction_rate``; per ``N`` separations — one *sweep*
— the outer scale loses ``1/tau`` of the initial gap, halved for each decade the gap has
closed). The packing is done when ``f_out - f_in <= tolerance f_in``: the outer and inner
diameters meet. The final packing has the powder's radii in the box scaled by
``1 / min(f_in, f_out)``: it has no overlap at all, and its density is that of the inner
diameter.

The history records per sweep the overlaps of the outer spheres and, as its box and
density, the box over ``f_out`` (the nominal density).

The contraction rate must exceed 1: at ``tau <= 1`` the outer scale would close the initial
gap within one sweep of ``N`` separations, before every particle has been separated once,
and the packing is little more than the random start shrunk to its closest pair (200 equal
spheres, periodic, tolerance 1e-2: density 0.0002 at ``tau = 1e-3``, 0.11 at 1). Above 1 the
density rises steadily with ``tau`` (0.23 at 3, 0.37 at 10, 0.49 at 30, 0.57 at 100, 0.62
at 1000; ``docs/relaxation.rst``), so no bound separates a fast contraction from a degenerate
one. Instead a converged packing looser than random sequential addition of equal spheres
(0.383 [4]_; walls allowed for, see :func:`random_addition_shortfall`) has the counter
``looser_than_random_addition`` 1, and :meth:`JodreyToryAlgorithm.start_advice` says so and
what to raise (the studies give it as a
:class:`~solderpaste.core.relaxation.RelaxationStartWarning`); ``converged`` stays true: the
stopping rule was met, and the packing is free of overlap.

Walls: a centre is kept at least ``f_out r_i`` from each wall (a separation that would cross
a wall stops at it). Periodic boxes take the nearest image.

The reading here. The thesis (5.2.2 B) describes the ordering and the symmetric separation;
the outer/inner diameters and the contraction are Jodrey and Tory's [2]_ (the contraction in
the form of Bezrukov et al. [3]_ for the force-biased algorithm, which took it over). Where
the papers contract the nominal density per step, the contraction here is per sweep of ``N``
steps, so that ``tau`` means the same for every ``N``. The initial outer scale makes the
nominal density ``initial_nominal_density`` (the outer spheres overlap heavily at first).

The pair list (every pair within ``(1 + skin)`` of contact at the outer scale) comes from the
shared cell lists (:meth:`solderpaste.packing._kernels.CellGrid.pairs`) and is rebuilt when a
particle moves more than ``skin f r_i`` from where the list was built; the numba kernel is
:func:`solderpaste.packing._kernels_algorithms.jt_moves`, with its plain-Python twin
:func:`jt_moves_plain` here.

References
----------
.. [1] Thesis 5.2.2 B, Figure 5.7.
.. [2] W. S. Jodrey and E. M. Tory, "Computer simulation of close random packing of equal
   spheres", Phys. Rev. A 32 (1985) 2347–2351.
.. [3] A. Bezrukov, M. Bargieł and D. Stoyan, "Statistical analysis of simulated random
   packings of spheres", Part. Part. Syst. Charact. 19 (2002) 111–118.
.. [4] S. Torquato, O. U. Uche and F. H. Stillinger, "Random sequential addition of hard
   spheres in high Euclidean dimensions", Phys. Rev. E 74 (2006) 061308 (0.38278 in 3-D).

Examples
--------
>>> import numpy as np
>>> import solderpaste
>>> from solderpaste.core.relaxation import generate_collective
>>> rng = np.random.default_rng(1)
>>> state = generate_collective(np.full(200, 1e-5), rng, boundary="periodic")
>>> final, history = solderpaste.load("relaxation", "jodrey-tory").relax(state, rng,
...                                                                     tolerance=1e-3)
>>> history.converged, 0.55 < final.packing_density < 0.68
(True, True)
"""

from __future__ import annotations

import heapq
import math
from types import SimpleNamespace
from typing import ClassVar

from solderpaste.core.parameters import Parameter
from solderpaste.core.relaxation import (
    NOMINAL_CONTACTS,
    HistoryRecorder,
    PackingState,
    RelaxationAlgorithm,
)

__all__ = ["JodreyToryAlgorithm", "jt_moves_plain", "kernels", "pair_list", "relax_reading"]

DONE, CONVERGED, STALE = 0, 1, 2


# -- shared by the three algorithms: the pair list, the plain helpers ---------------------------
def pair_list(centres, radii, box, periodic: bool, scale: float, *, plain: bool):
    """Every pair ``i < j`` with ``l_ij < scale (r_i + r_j)``, in increasing ``(i, j)``:
    ``(pi, pj)``. ``plain``: an O(N^2) numpy scan; else the shared cell lists."""
    import numpy as np

    n = len(radii)
    if plain:
        d = centres[:, None, :] - centres[None, :, :]
        if periodic:
            d = d - box * np.floor(d / box + 0.5)
        l = np.sqrt((d ** 2).sum(axis=2))
        iu, ju = np.triu_indices(n, 1)
        keep = l[iu, ju] < scale * (radii[iu] + radii[ju])
        return iu[keep].astype(np.int64), ju[keep].astype(np.int64)
    from solderpaste.packing._kernels import CellGrid

    grid = CellGrid(centres, radii * scale, box, periodic=periodic, skin=0.0)
    pi, pj, _ = grid.pairs(0.0)
    order = np.lexsort((pj, pi))
    return np.ascontiguousarray(pi[order]), np.ascontiguousarray(pj[order])


def adjacency(n: int, pi, pj, *, by: str):
    """CSR of the pair list: ``by = "pair"`` lists each particle's pair indices, ``"particle"``
    its neighbours (both in increasing pair index)."""
    import numpy as np

    ends = np.concatenate([pi, pj])
    q = np.concatenate([np.arange(pi.size), np.arange(pi.size)])
    other = np.concatenate([pj, pi])
    order = np.lexsort((q, ends))
    start = np.zeros(n + 1, np.int64)
    np.add.at(start, ends + 1, 1)
    start = np.cumsum(start)
    payload = q if by == "pair" else other
    return start, np.ascontiguousarray(payload[order].astype(np.int64))


def _sep(pos, a, b, box, periodic):
    d = [pos[a, k] - pos[b, k] for k in range(3)]
    if periodic:
        d = [d[k] - box[k] * math.floor(d[k] / box[k] + 0.5) for k in range(3)]
    return d[0], d[1], d[2], math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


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


def _stale(pos, ref, i, budget, box, periodic):
    s = 0.0
    for k in range(3):
        d = pos[i, k] - ref[i, k]
        if periodic:
            d = d - box[k] * math.floor(d / box[k] + 0.5)
        s += d * d
    return s > budget * budget


def overlap_stats_plain(pos, rad, box, periodic, pi, pj, f, out):
    """Plain reading of :func:`~solderpaste.packing._kernels_algorithms.overlap_stats`."""
    total, worst, count, smin = 0.0, 0.0, 0, math.inf
    for q in range(len(pi)):
        i, j = int(pi[q]), int(pj[q])
        _, _, _, l = _sep(pos, i, j, box, periodic)
        s = l / (rad[i] + rad[j])
        smin = min(smin, s)
        ov = f * (rad[i] + rad[j]) - l
        if ov > 0.0:
            a, b = ov / (f * rad[i]), ov / (f * rad[j])
            total += a + b
            count += 2
            worst = max(worst, a, b)
    out[0], out[1], out[2], out[3] = total, worst, count, smin


def jt_moves_plain(pos, rad, box, periodic, pi, pj, adj_start, adj, ref, budget_scale, f_out,
                   step, tol, n_moves, out):
    """Plain reading of :func:`~solderpaste.packing._kernels_algorithms.jt_moves` (Python's
    :mod:`heapq` with the same ``(key, push order)`` ordering)."""
    npair = len(pi)
    heap = []
    cur = [0] * npair
    stamp = 0
    for q in range(npair):
        _, _, _, l = _sep(pos, pi[q], pj[q], box, periodic)
        cur[q] = stamp
        heap.append((l / (rad[pi[q]] + rad[pj[q]]), stamp, q))
        stamp += 1
    heapq.heapify(heap)
    status, done, f_in = DONE, 0, math.inf
    while done < n_moves:
        while heap and heap[0][1] != cur[heap[0][2]]:
            heapq.heappop(heap)
        if not heap:
            f_in, status = math.inf, CONVERGED
            break
        f_in = heap[0][0]
        if f_out - f_in <= tol * f_in:
            status = CONVERGED
            break
        _, _, q = heapq.heappop(heap)
        i, j = int(pi[q]), int(pj[q])
        dx, dy, dz, l = _sep(pos, i, j, box, periodic)
        ux, uy, uz = (dx / l, dy / l, dz / l) if l > 0.0 else (1.0, 0.0, 0.0)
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
                p = int(adj[t])
                _, _, _, lp = _sep(pos, pi[p], pj[p], box, periodic)
                cur[p] = stamp
                heapq.heappush(heap, (lp / (rad[pi[p]] + rad[pj[p]]), stamp, p))
                stamp += 1
        done += 1
        gap = f_out - f_in
        delta = int(math.floor(-math.log10(gap))) if gap < 1.0 else 0
        # Towards the inner scale, never past it (a small contraction_rate took it below 0).
        f_out = max(f_out - 0.5 ** delta * step, f_in)
        if _stale(pos, ref, i, budget_scale * rad[i], box, periodic) or \
                _stale(pos, ref, j, budget_scale * rad[j], box, periodic):
            status = STALE
            break
    out[0], out[1], out[2], out[3] = status, done, f_out, f_in


def kernels(plain: bool) -> SimpleNamespace:
    """The kernels of the three algorithms: numba (:mod:`._kernels_algorithms`) or the plain
    readings."""
    if plain:
        from solderpaste.packing.clarke_wiley import cw_sweep_plain
        from solderpaste.packing.force_biased import fb_step_plain

        return SimpleNamespace(plain=True, jt_moves=jt_moves_plain, cw_sweep=cw_sweep_plain,
                               fb_step=fb_step_plain, overlap_stats=overlap_stats_plain)
    from solderpaste.packing import _kernels_algorithms as k

    return SimpleNamespace(plain=False, jt_moves=k.jt_moves, cw_sweep=k.cw_sweep,
                           fb_step=k.fb_step, overlap_stats=k.overlap_stats)


def relax_reading(algorithm: RelaxationAlgorithm, state: PackingState, rng, *,
                  tolerance: float, max_sweeps: int | None = None, plain: bool = True):
    """Run ``algorithm`` with the plain readings (``plain=True``) or the numba kernels: the
    test of their agreement. Returns ``(state, history)`` like :meth:`relax`."""
    work = state.copy()
    work.check_fits()
    recorder = HistoryRecorder(work, tolerance=float(tolerance), max_sweeps=max_sweeps)
    final = algorithm._run(work, rng, tolerance=float(tolerance), recorder=recorder,
                           k=kernels(plain))
    return final, recorder.history


def fit_inside(pos, rad, box, f: float, periodic: bool) -> None:
    """Bring the initial centres inside the walls at the radius scale ``f``, in place: each
    coordinate maps affinely from ``[0, L]`` onto ``[f r_i, L - f r_i]``, so the centres stay
    uniform. (Clamping them instead would press every centre within ``f r_i`` of a wall onto
    one plane, a third of the particles of a 1000-particle box, a layer that the collective
    moves of Clarke-Wiley and the force-biased algorithm never undo.) Periodic: wrap only."""
    import numpy as np

    if periodic:
        pos[:] = pos - box * np.floor(pos / box)
        return
    margin = f * rad[:, None]
    pos[:] = margin + pos * ((box - 2.0 * margin) / box)


def initial_outer_scale(state: PackingState, nominal_density: float) -> float:
    """The outer scale giving the nominal density ``nominal_density``, capped so that the outer
    spheres still fit the box and have unique periodic images.

    The cap is on the outer spheres alone, not on the pair list's reach (the list skin): the
    cell lists find every pair by its nearest image at any reach. (A cap with the skin,
    ``side / (4.5 r_max (1 + skin))``, started small periodic boxes and wide powders at a
    nominal density below what they pack to, which then capped their packing: 0.17 for 30
    equal spheres, 0.16 for 1000 of a log-normal powder with sigma(ln r) = 0.5, both
    Jodrey-Tory's, converged; and made the skin change the result.)"""
    import numpy as np

    f = (nominal_density / state.packing_density) ** (1.0 / 3.0)
    r_max = float(np.max(state.radii))
    side = float(np.min(state.box))
    cap = side / (2.0 * r_max) if not state.periodic else side / (4.5 * r_max)
    return min(f, cap)


def random_addition_shortfall(state: PackingState) -> float:
    """How far ``state`` falls short of random sequential addition's density [4]_:
    ``1 - rho_eff / RANDOM_ADDITION_DENSITY``, negative where it is denser.

    ``rho_eff`` is the packing density, in a walled box divided by
    :math:`\\prod_k (1 - \\bar r / (2 L_k))` for the looser layer at each wall (``r``
    the mean radius, ``L`` the box): 0.875 and 0.889 for 200 and 300 equal spheres, whose
    walled packings by Jodrey-Tory are 0.875 and 0.89 of the periodic ones (force-biased:
    0.85). With it, every walled packing of 2-10 equal spheres at the default contraction
    (density 0.26-0.52, mostly wall) stays above random addition: 0.41 and more."""
    import numpy as np

    rho = state.packing_density
    if not state.periodic:
        rho /= float(np.prod(1.0 - state.mean_radius / (2.0 * state.box)))
    return 1.0 - rho / RANDOM_ADDITION_DENSITY


def finish_scaled(state: PackingState, pos, f: float, recorder: HistoryRecorder, k, *,
                  converged: bool, counters: dict) -> PackingState:
    """Scale the packing by ``1 / f`` (the powder's radii, box and centres over ``f``), measure
    its overlaps on a fresh pair list and close the history. A converged packing looser than
    random sequential addition (:func:`random_addition_shortfall` > 0) has the counter
    ``looser_than_random_addition`` 1 (else 0), which :func:`contraction_advice` reads."""
    import numpy as np

    centres, box = pos / f, state.box / f
    pi, pj = pair_list(centres, state.radii, box, state.periodic, 1.0, plain=k.plain)
    stats = np.zeros(4)
    k.overlap_stats(centres, state.radii, box, state.periodic, pi, pj, 1.0, stats)
    final = PackingState(state.radii, centres, box, state.boundary)
    counters["looser_than_random_addition"] = int(converged
                                                  and random_addition_shortfall(final) > 0.0)
    recorder.finish(converged=converged,
                    final_mean_overlap=stats[0] / (NOMINAL_CONTACTS * state.n_particles),
                    final_max_overlap=stats[1], final_overlap_pairs=int(stats[2]) // 2,
                    counters=counters)
    return final


def contraction_advice(algorithm: RelaxationAlgorithm, history, measured: str) -> str:
    """The :meth:`~solderpaste.core.relaxation.RelaxationAlgorithm.start_advice` of the
    outer-inner algorithms: where a converged packing ended looser than random sequential
    addition (the counter ``looser_than_random_addition``), the outer diameter met the inner
    one before the particles rearranged, and the packing is little more than the random start
    shrunk to its closest pair; say so, and what to raise. ``measured``: the densities that
    ``contraction_rate`` gives (an algorithm's own measurements)."""
    if not history.converged or not history.counters.get("looser_than_random_addition"):
        return ""
    p = algorithm._params
    said = (f"of relaxation {algorithm.name!r} ended looser than spheres placed at random "
            f"without ever moving (random sequential addition: {RANDOM_ADDITION_DENSITY}; in "
            "walls allowing for their looser layer): its outer diameter met the inner one "
            "before the particles rearranged, so each packing is little more than the random "
            "start shrunk to its closest pair; raise contraction_rate "
            f"({p['contraction_rate']:g} here; it must exceed 1; {measured})")
    nominal = p["initial_nominal_density"]
    if nominal < RANDOM_CLOSE_DENSITY:
        said += (f" and initial_nominal_density ({nominal:g} here, 1 by default: the packing "
                 "is no denser than it)")
    return said


def _p(name, default, description, **kw) -> Parameter:
    return Parameter(name, default, kw.pop("units", "1"), description, **kw)


def skin_parameter(default: float) -> Parameter:
    """The pair-list skin (it changes the run time, never the result)."""
    return _p("skin", default, "pair-list skin: pairs within (1 + skin) of contact are "
              "listed; a particle moving skin r_i from its list position rebuilds the list",
              low=0.0, low_inclusive=False, high=2.0)
#: The saturation density of the random sequential addition of equal spheres (Torquato,
#: Uche and Stillinger 2006: 0.38278): spheres placed one by one where they fit, never moved.
#: A relaxation that ends looser than this has not relaxed.
RANDOM_ADDITION_DENSITY = 0.383
#: The random close packing of equal spheres (Scott and Kilgour 1969): a nominal start below
#: it caps the packing of any powder below it.
RANDOM_CLOSE_DENSITY = 0.64
NOMINAL = _p("initial_nominal_density", 1.0, "nominal density of the initial outer spheres "
             "(Jodrey-Tory: above any packing, so they overlap)", low=0.0, low_inclusive=False,
             high=10.0)


class JodreyToryAlgorithm(RelaxationAlgorithm):
    """Jodrey–Tory (1985): the worst overlapping pair first, outer and inner diameters meet.

    Parameters
    ----------
    contraction_rate : float [1]
        ``tau`` > 1: per sweep of ``N`` separations the outer scale shrinks by ``1/tau`` of
        the initial gap ``f_out^0 - f_in^0``, halved for each decade the gap closed. Slower
        contraction (larger ``tau``) packs denser and takes longer; at ``tau <= 1`` the gap
        would close within the first sweep.
    initial_nominal_density : float [1]
        The nominal density of the initial outer spheres.
    skin : float [1]
        Pair-list skin (radii).
    """

    name: ClassVar[str] = "jodrey-tory"
    summary: ClassVar[str] = ("Jodrey-Tory (1985): separate the worst overlapping pair first "
                              "while outer and inner diameters converge")
    references: ClassVar[tuple[str, ...]] = (
        "Thesis 5.2.2 B, Figure 5.7",
        "W. S. Jodrey and E. M. Tory, Phys. Rev. A 32 (1985) 2347",
        "A. Bezrukov, M. Bargiel and D. Stoyan, Part. Part. Syst. Charact. 19 (2002) 111")
    parameters: ClassVar[tuple[Parameter, ...]] = (
        _p("contraction_rate", 1000.0, "tau: sweeps of N separations per initial gap of the "
           "outer scale (halved per decade closed); at 1 or less the gap closes within the "
           "first sweep", low=1.0, low_inclusive=False),
        NOMINAL, skin_parameter(1.0),
    )

    def start_advice(self, history) -> str:
        """A converged packing looser than random sequential addition: the contraction was too
        fast (or the nominal start too loose) for the particles to rearrange."""
        return contraction_advice(self, history, "200-500 equal spheres, periodic, pack to "
                                  "about 0.37, 0.49, 0.57 and 0.62 at 10, 30, 100 and 1000, "
                                  "the default")

    def _relax(self, state, rng, *, tolerance, recorder):
        return self._run(state, rng, tolerance=tolerance, recorder=recorder, k=kernels(False))

    def _run(self, state: PackingState, rng, *, tolerance: float, recorder: HistoryRecorder,
             k) -> PackingState:
        import numpy as np

        p = self._params
        n, rad, box, per = state.n_particles, state.radii, state.box, state.periodic
        skin = p["skin"]
        pos = state.centres.copy()
        f_out = initial_outer_scale(state, p["initial_nominal_density"])
        fit_inside(pos, rad, box, f_out, per)
        stats = np.zeros(4)
        out = np.zeros(4)
        counters = {"moves": 0, "list_builds": 0}
        step = None
        f_in = 0.0
        converged = False
        sweep_left = n
        stopped = False
        while not stopped:
            pi, pj = pair_list(pos, rad, box, per, f_out * (1.0 + skin), plain=k.plain)
            counters["list_builds"] += 1
            start, adj = adjacency(n, pi, pj, by="pair")
            ref = pos.copy()
            if step is None:
                k.overlap_stats(pos, rad, box, per, pi, pj, f_out, stats)
                f_in0 = min(stats[3], f_out)
                step = (f_out - f_in0) / (p["contraction_rate"] * n)
            f_list = f_out
            status = DONE
            while True:
                if not recorder.may_sweep():
                    stopped = True
                    break
                k.jt_moves(pos, rad, box, per, pi, pj, start, adj, ref, skin * f_list, f_out,
                           step, tolerance, sweep_left, out)
                status, done, f_out, f_in = int(out[0]), int(out[1]), out[2], out[3]
                counters["moves"] += done
                sweep_left -= done
                if sweep_left <= 0 or status == CONVERGED:
                    k.overlap_stats(pos, rad, box, per, pi, pj, f_out, stats)
                    recorder.record(mean_overlap=stats[0] / (NOMINAL_CONTACTS * n),
                                    max_overlap=stats[1], overlap_count=int(stats[2]),
                                    box=box / f_out, round_index=0)
                    sweep_left = n
                if status != DONE:
                    break
            if status == CONVERGED:
                # a fresh list confirms it (the inner diameter over every pair)
                pi, pj = pair_list(pos, rad, box, per, f_out * (1.0 + skin), plain=k.plain)
                k.overlap_stats(pos, rad, box, per, pi, pj, f_out, stats)
                f_in = stats[3]
                if f_out - f_in <= tolerance * f_in:
                    converged = True
                    break
        k.overlap_stats(pos, rad, box, per, pi, pj, f_out, stats)
        f = min(stats[3], f_out)
        return finish_scaled(state, pos, f, recorder, k, converged=converged,
                             counters=counters)
