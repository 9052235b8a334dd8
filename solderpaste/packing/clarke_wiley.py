"""Clarke–Wiley relaxation: move along the vector sum of the overlaps, then shrink (5.2.2 B).

Registered as the relaxation algorithm ``clarke-wiley``. As the thesis describes Clarke and
Wiley's model (1987) [1]_, [2]_:

1. **Moving.** One particle at a time (a random order per sweep, each seeing the others where
   they are now) moves along the vector sum of its overlaps,

   .. math::

       \\mathbf{x}_i' = \\mathbf{x}_i + a \\sum_{j:\\, l_{ij} < r_i + r_j}
           (r_i + r_j - l_{ij}) \\frac{\\mathbf{x}_i - \\mathbf{x}_j}{l_{ij}},

   with ``a = step``. The move is kept only if it lowers the particle's summed overlap and
   none of its new overlaps exceeds the largest relative overlap of the packing before the
   sweep (the thesis: "the new generated overlap values should not exceed the maximum overlap
   value"); otherwise ``a`` is halved, up to ``max_halvings`` times, and the particle stays if
   no trial helps. The largest overlap so decreases to a stable point.
2. **Shrinking.** When a sweep lowers the summed overlap by less than ``stall_fraction``
   of it (the moves no longer help) or after ``max_stage_sweeps``, the radii
   shrink by a factor depending on the average overlap, :math:`1 - g\\, \\bar e`, ``g =
   shrink_gain``, :math:`\\bar e` the mean of :math:`(r_i + r_j - l_{ij})/(r_i + r_j)` over the
   overlapping pairs — here equivalently the box and the centres grow by
   :math:`1/(1 - g \\bar e)`, so that the powder keeps its radii.
3. Steps 1 and 2 repeat until the **largest** relative overlap is below the tolerance.

The constants are this reading's (the thesis gives none and the paper's are not reproduced
here); each is a parameter. The step sets how far the moves get before the shrinks take over:
200 equal spheres (periodic, tolerance 1e-2) pack to 0.17, 0.37, 0.52, 0.59, 0.62, 0.52 and
0.37 at ``step`` = 0.01, 0.03, 0.1, 0.5, 1, 1.5 and 2, and to 0.001 at 1e-3 (converged: the
moves no longer help, every sweep stalls and shrinks, and the box grows round the random
start). A converged packing looser than random sequential addition has the counter
``looser_than_random_addition`` 1 and :meth:`ClarkeWileyAlgorithm.start_advice` says so (see
:func:`~solderpaste.packing.jodrey_tory.random_addition_shortfall`).

The pair list comes from the shared cell lists, rebuilt when a particle moves ``skin r_i``
from its list position; the kernel is
:func:`solderpaste.packing._kernels_algorithms.cw_sweep`, the plain reading
:func:`cw_sweep_plain`.

References
----------
.. [1] Thesis 5.2.2 B, Figure 5.8.
.. [2] A. S. Clarke and J. D. Wiley, "Numerical simulation of the dense random packing of a
   binary mixture of hard spheres: Amorphous metals", Phys. Rev. B 35 (1987) 7350–7356.

Examples
--------
>>> import numpy as np
>>> import solderpaste
>>> from solderpaste.core.relaxation import generate_collective
>>> rng = np.random.default_rng(1)
>>> state = generate_collective(np.full(200, 1e-5), rng, boundary="periodic")
>>> final, history = solderpaste.load("relaxation", "clarke-wiley").relax(state, rng,
...                                                                      tolerance=1e-2)
>>> history.converged, history.final_max_overlap <= 1e-2
(True, True)
"""

from __future__ import annotations

from typing import ClassVar

from solderpaste.core.parameters import Parameter
from solderpaste.core.relaxation import (
    NOMINAL_CONTACTS,
    HistoryRecorder,
    PackingState,
    RelaxationAlgorithm,
)
from solderpaste.packing.jodrey_tory import (
    RANDOM_ADDITION_DENSITY,
    random_addition_shortfall,
    skin_parameter,
    _p,
    _place,
    _sep,
    _stale,
    adjacency,
    fit_inside,
    kernels,
    pair_list,
)

__all__ = ["ClarkeWileyAlgorithm", "cw_sweep_plain"]

#: Shrink rounds in a row that reduce neither the worst nor the summed overlap, after which the
#: relaxation stops unconverged: what is left is below what rounding can remove.
STALLED_ROUNDS = 10

DONE, CONVERGED, STALE = 0, 1, 2


def _own_overlap(pos, rad, box, periodic, i, nbr_start, nbr):
    total, worst, vx, vy, vz = 0.0, 0.0, 0.0, 0.0, 0.0
    for t in range(nbr_start[i], nbr_start[i + 1]):
        j = int(nbr[t])
        dx, dy, dz, l = _sep(pos, i, j, box, periodic)
        ov = rad[i] + rad[j] - l
        if ov > 0.0:
            total += ov
            worst = max(worst, ov / min(rad[i], rad[j]))
            if l > 0.0:
                vx += ov * dx / l
                vy += ov * dy / l
                vz += ov * dz / l
    return total, worst, vx, vy, vz


def cw_sweep_plain(pos, rad, box, periodic, order, start, nbr_start, nbr, ref, budget_scale,
                   step, max_halvings, limit, decrease, out):
    """Plain reading of :func:`~solderpaste.packing._kernels_algorithms.cw_sweep`."""
    n = len(order)
    t = start
    status = DONE
    while t < n:
        i = int(order[t])
        t += 1
        total, worst, vx, vy, vz = _own_overlap(pos, rad, box, periodic, i, nbr_start, nbr)
        if total <= 0.0:
            continue
        x0, y0, z0 = pos[i, 0], pos[i, 1], pos[i, 2]
        a = step
        for _ in range(max_halvings + 1):
            pos[i, 0] = x0 + a * vx
            pos[i, 1] = y0 + a * vy
            pos[i, 2] = z0 + a * vz
            _place(pos, i, rad[i], box, periodic)
            t2, w2, _, _, _ = _own_overlap(pos, rad, box, periodic, i, nbr_start, nbr)
            if (t2 < total or not decrease) and w2 <= limit:
                out[2] += 1
                break
            pos[i, 0], pos[i, 1], pos[i, 2] = x0, y0, z0
            a = 0.5 * a
        if _stale(pos, ref, i, budget_scale * rad[i], box, periodic):
            status = STALE
            break
    out[0], out[1] = status, t


class ClarkeWileyAlgorithm(RelaxationAlgorithm):
    """Clarke–Wiley (1987): move along the vector sum of the overlaps, then shrink the radii.

    Parameters
    ----------
    step : float [1]
        ``a``: the move is ``a`` times the vector sum of the overlaps.
    max_halvings : int
        Trials with ``a`` halved before a particle stays put.
    stall_fraction : float [1]
        A sweep lowering the summed overlap by less than this fraction ends the moving stage.
    max_stage_sweeps : int
        The most sweeps of one moving stage.
    shrink_gain : float [1]
        ``g``: the radii shrink by ``1 - g e`` with ``e`` the mean pair overlap.
    acceptance : {"max-overlap", "decrease"}
        ``"max-overlap"`` (the default, the thesis' reading): a move is kept if none of the
        particle's new overlaps exceeds the largest before the sweep; ``"decrease"``: its
        summed overlap must also decrease.
    skin : float [1]
        Pair-list skin (radii).
    """

    name: ClassVar[str] = "clarke-wiley"
    summary: ClassVar[str] = ("Clarke-Wiley (1987): move each particle along the vector sum of "
                              "its overlaps, then shrink the radii")
    references: ClassVar[tuple[str, ...]] = (
        "Thesis 5.2.2 B, Figure 5.8",
        "A. S. Clarke and J. D. Wiley, Phys. Rev. B 35 (1987) 7350")
    parameters: ClassVar[tuple[Parameter, ...]] = (
        _p("step", 1.0, "a: the move is a times the vector sum of the overlaps", low=0.0,
           low_inclusive=False, high=2.0),
        _p("max_halvings", 3, "trials with the step halved before a particle stays",
           kind="int", low=0, high=30),
        _p("stall_fraction", 0.01, "a sweep lowering the summed overlap by less than this "
           "fraction ends the moving stage", low=0.0, high=1.0, high_inclusive=False),
        _p("max_stage_sweeps", 100, "the most sweeps of one moving stage", kind="int", low=1),
        _p("shrink_gain", 0.2, "g: the radii shrink by 1 - g e, e the mean pair overlap",
           low=0.0, low_inclusive=False, high=1.0),
        Parameter("acceptance", "max-overlap", "", "'max-overlap': a move is kept if none of "
                  "the particle's new overlaps exceeds the largest before the sweep (the "
                  "thesis' reading); 'decrease': also its summed overlap must decrease",
                  kind="str", choices=("max-overlap", "decrease")),
        skin_parameter(1.0),
    )

    def start_advice(self, history) -> str:
        """A converged packing looser than random sequential addition (the counter
        ``looser_than_random_addition``): the moves did not separate the particles, and the
        shrinks (box enlargements) did."""
        if not history.converged or not history.counters.get("looser_than_random_addition"):
            return ""
        return (f"of relaxation {self.name!r} ended looser than spheres placed at random "
                f"without ever moving (random sequential addition: {RANDOM_ADDITION_DENSITY}; "
                "in walls allowing for their looser layer): its moves did not separate the "
                "particles, so its shrinks enlarged the box round the random start instead; "
                f"bring step ({self._params['step']:g} here) nearer 1, the default (200 equal "
                "spheres, periodic, pack to about 0.17, 0.37, 0.52, 0.62 and 0.37 at 0.01, "
                "0.03, 0.1, 1 and 2)")

    def _relax(self, state, rng, *, tolerance, recorder):
        return self._run(state, rng, tolerance=tolerance, recorder=recorder, k=kernels(False))

    def _run(self, state: PackingState, rng, *, tolerance: float, recorder: HistoryRecorder,
             k) -> PackingState:
        import numpy as np

        p = self._params
        n, rad, per = state.n_particles, state.radii, state.periodic
        box = state.box.copy()
        skin = p["skin"]
        pos = state.centres.copy()
        fit_inside(pos, rad, box, 1.0, per)
        stats = np.zeros(4)
        out = np.zeros(3)
        counters = {"accepted": 0, "shrinks": 0, "list_builds": 0}
        converged = False

        def build():
            pi, pj = pair_list(pos, rad, box, per, 1.0 + skin, plain=k.plain)
            counters["list_builds"] += 1
            return pi, pj

        pi, pj = build()
        k.overlap_stats(pos, rad, box, per, pi, pj, 1.0, stats)
        worst, total = stats[1], stats[0]
        stage = 0
        round_index = 0
        stalled = 0
        while True:
            if worst <= tolerance:
                pi, pj = build()  # confirm on a fresh list
                k.overlap_stats(pos, rad, box, per, pi, pj, 1.0, stats)
                worst = stats[1]
                if worst <= tolerance:
                    converged = True
                    break
            if not recorder.may_sweep():
                break
            order = np.argsort(rng.random(n)).astype(np.int64)
            start_nbr, nbr = adjacency(n, pi, pj, by="particle")
            ref = pos.copy()
            t = 0
            out[2] = 0.0
            while t < n:
                k.cw_sweep(pos, rad, box, per, order, t, start_nbr, nbr, ref, skin, p["step"],
                           p["max_halvings"], worst, p["acceptance"] == "decrease", out)
                t = int(out[1])
                if int(out[0]) == STALE:
                    pi, pj = build()
                    start_nbr, nbr = adjacency(n, pi, pj, by="particle")
                    ref = pos.copy()
            counters["accepted"] += int(out[2])
            k.overlap_stats(pos, rad, box, per, pi, pj, 1.0, stats)
            recorder.record(mean_overlap=stats[0] / (NOMINAL_CONTACTS * n),
                            max_overlap=stats[1], overlap_count=int(stats[2]), box=box,
                            round_index=round_index)
            stage += 1
            new_worst, new_total = stats[1], stats[0]
            if new_total > (1.0 - p["stall_fraction"]) * total or out[2] == 0 \
                    or stage >= p["max_stage_sweeps"]:
                mean_pair = _mean_pair_overlap(pos, rad, box, per, pi, pj)
                if mean_pair > 0.0:
                    c = 1.0 / (1.0 - p["shrink_gain"] * mean_pair)
                    pos *= c
                    box = box * c
                    counters["shrinks"] += 1
                    pi, pj = build()
                    k.overlap_stats(pos, rad, box, per, pi, pj, 1.0, stats)
                    new_worst, new_total = stats[1], stats[0]
                stage = 0
                round_index += 1
                # Rounds that leave both the worst and the summed overlap where they were mean
                # the overlaps left are below what rounding can remove (a tolerance near 1e-16
                # or less): stop unconverged rather than loop for ever.
                stalled = stalled + 1 if new_worst >= worst and new_total >= total else 0
                if stalled >= STALLED_ROUNDS:
                    break
            worst, total = new_worst, new_total
        k.overlap_stats(pos, rad, box, per, pi, pj, 1.0, stats)
        final = PackingState(rad, pos, box, state.boundary)
        counters["looser_than_random_addition"] = int(converged
                                                      and random_addition_shortfall(final) > 0)
        recorder.finish(converged=converged,
                        final_mean_overlap=stats[0] / (NOMINAL_CONTACTS * n),
                        final_max_overlap=stats[1], final_overlap_pairs=int(stats[2]) // 2,
                        counters=counters)
        return final


def _mean_pair_overlap(pos, rad, box, periodic, pi, pj) -> float:
    """Mean of ``(r_i + r_j - l_ij) / (r_i + r_j)`` over the overlapping pairs (numpy; the same
    for both readings)."""
    import numpy as np

    if pi.size == 0:
        return 0.0
    d = pos[pi] - pos[pj]
    if periodic:
        d = d - box * np.floor(d / box + 0.5)
    l = np.sqrt((d ** 2).sum(axis=1))
    e = 1.0 - l / (rad[pi] + rad[pj])
    e = e[e > 0.0]
    return float(e.mean()) if e.size else 0.0
