"""Force-biased relaxation (Mościński and Bargieł 1989; Bezrukov, Bargieł and Stoyan 2002).

Registered as the relaxation algorithm ``force-biased``. Like Jodrey–Tory's algorithm
(:mod:`solderpaste.packing.jodrey_tory`) it has an outer radius scale ``f_out`` that
contracts and an inner scale ``f_in`` (the smallest ``l_ij / (r_i + r_j)``), but instead of
separating one pair at a time it moves **every** particle at once by the sum of repulsive
"forces" from the outer spheres it overlaps (Mościński, Bargieł, Rycerz and Jacobs [2]_, in
the form of Bezrukov et al. [3]_):

.. math::

    \\Delta\\mathbf{x}_i = \\sum_{j:\\, l_{ij} < d_{ij}} \\frac{\\varepsilon}{2}\\, p_{ij}\\,
        d_{ij}\\, w_{ij} \\frac{\\mathbf{x}_i - \\mathbf{x}_j}{l_{ij}}, \\qquad
    p_{ij} = 1 - \\frac{l_{ij}^2}{d_{ij}^2}, \\quad d_{ij} = f_{out}(r_i + r_j), \\quad
    w_{ij} = \\frac{2 r_j}{r_i + r_j},

(``eps = force_scale``; the weight ``w`` moves a small particle more than a large one and is 1
for equal spheres). After each iteration the outer scale contracts as in Jodrey–Tory,
:math:`f_{out} \\leftarrow f_{out} - (1/2)^{\\delta}(f_{out}^0 - f_{in}^0)/\\tau`,
:math:`\\delta = \\lfloor -\\log_{10}(f_{out} - f_{in}) \\rfloor`; the packing is done when
``f_out - f_in <= tolerance f_in``, and is returned with the powder's radii in the box scaled
by ``1 / min(f_in, f_out)``: no overlap is left.

The contraction rate must exceed 1: at ``tau <= 1`` the first iteration takes the outer scale
to the inner one, and the packing is the random start with one move (200 equal spheres,
periodic, tolerance 1e-2: density 0.005 for every ``tau`` from 1e-9 to 1). Above 1 the
density rises steadily with ``tau`` (0.03 at 1.5, 0.24 at 10, 0.41 at 30, 0.51 at 100, 0.60
at 1000), and a converged packing looser than random sequential addition is said as
Jodrey-Tory's is (:func:`~solderpaste.packing.jodrey_tory.contraction_advice`).

The history records per sweep the overlaps of the outer spheres and, as its box and
density, the box over ``f_out`` (the nominal density).

The thesis (5.2.2 B) reviews Nolan and Kavanagh's (1993) force-based model; the force-biased
algorithm chosen here is its relative that Bezrukov et al. compare with Jodrey–Tory. The
contraction is per iteration (one iteration moves every particle: one *sweep*). Walls keep a
centre ``f_out r_i`` from each wall (the initial centres are mapped inside, see
:func:`~solderpaste.packing.jodrey_tory.fit_inside`); in walls the collective moves over-fill
the layer at the walls (see ``docs/relaxation.rst``): prefer periodic boxes. The kernel is
:func:`solderpaste.packing._kernels_algorithms.fb_step`, its plain reading
:func:`fb_step_plain`.

References
----------
.. [1] Thesis 5.2.2 B (the force-based relaxation of Nolan and Kavanagh 1993).
.. [2] J. Mościński, M. Bargieł, Z. A. Rycerz and P. W. M. Jacobs, "The force-biased
   algorithm for the irregular close packing of equal hard spheres", Molecular Simulation 3
   (1989) 201–212.
.. [3] A. Bezrukov, M. Bargieł and D. Stoyan, "Statistical analysis of simulated random
   packings of spheres", Part. Part. Syst. Charact. 19 (2002) 111–118.

Examples
--------
>>> import numpy as np
>>> import solderpaste
>>> from solderpaste.core.relaxation import generate_collective
>>> rng = np.random.default_rng(1)
>>> state = generate_collective(np.full(200, 1e-5), rng, boundary="periodic")
>>> final, history = solderpaste.load("relaxation", "force-biased").relax(state, rng,
...                                                                      tolerance=1e-3)
>>> history.converged, 0.55 < final.packing_density < 0.68
(True, True)
"""

from __future__ import annotations

import math
from typing import ClassVar

from solderpaste.core.parameters import Parameter
from solderpaste.core.relaxation import (
    NOMINAL_CONTACTS,
    HistoryRecorder,
    PackingState,
    RelaxationAlgorithm,
)
from solderpaste.packing.jodrey_tory import (
    NOMINAL,
    skin_parameter,
    _p,
    _place,
    _sep,
    _stale,
    contraction_advice,
    finish_scaled,
    fit_inside,
    initial_outer_scale,
    kernels,
    pair_list,
)

__all__ = ["ForceBiasedAlgorithm", "fb_step_plain"]

DONE, CONVERGED, STALE = 0, 1, 2


def fb_step_plain(pos, rad, box, periodic, pi, pj, f_out, eps, ref, budget_scale, disp, out):
    """Plain reading of :func:`~solderpaste.packing._kernels_algorithms.fb_step`."""
    n = len(rad)
    disp[:] = 0.0
    for q in range(len(pi)):
        i, j = int(pi[q]), int(pj[q])
        dx, dy, dz, l = _sep(pos, i, j, box, periodic)
        d = f_out * (rad[i] + rad[j])
        if l < d:
            p = 1.0 - (l * l) / (d * d)
            mag = 0.5 * eps * p * d
            ux, uy, uz = (dx / l, dy / l, dz / l) if l > 0.0 else (1.0, 0.0, 0.0)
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


class ForceBiasedAlgorithm(RelaxationAlgorithm):
    """The force-biased algorithm: all particles pushed apart at once, outer diameter contracts.

    Parameters
    ----------
    contraction_rate : float [1]
        ``tau`` > 1: per iteration the outer scale shrinks by ``1/tau`` of the initial gap,
        halved for each decade the gap closed; at ``tau <= 1`` the first iteration closes it.
    force_scale : float [1]
        ``eps``, the scale of the displacements.
    initial_nominal_density : float [1]
        The nominal density of the initial outer spheres.
    skin : float [1]
        Pair-list skin (radii).
    """

    name: ClassVar[str] = "force-biased"
    summary: ClassVar[str] = ("Force-biased algorithm (Moscinski-Bargiel 1989): repulsion of "
                              "the overlapping outer spheres while the outer diameter contracts")
    references: ClassVar[tuple[str, ...]] = (
        "Thesis 5.2.2 B",
        "J. Moscinski, M. Bargiel, Z. A. Rycerz and P. W. M. Jacobs, Mol. Simul. 3 (1989) 201",
        "A. Bezrukov, M. Bargiel and D. Stoyan, Part. Part. Syst. Charact. 19 (2002) 111")
    parameters: ClassVar[tuple[Parameter, ...]] = (
        _p("contraction_rate", 3000.0, "tau: iterations per initial gap of the outer scale "
           "(halved per decade closed); at 1 or less the first iteration closes the gap",
           low=1.0, low_inclusive=False),
        _p("force_scale", 0.5, "eps: the scale of the displacements", low=0.0,
           low_inclusive=False, high=2.0),
        NOMINAL, skin_parameter(0.5),
    )

    def start_advice(self, history) -> str:
        """A converged packing looser than random sequential addition: the contraction was too
        fast (or the nominal start too loose) for the particles to rearrange."""
        return contraction_advice(self, history, "200-500 equal spheres, periodic, pack to "
                                  "about 0.23, 0.41, 0.50, 0.60 and 0.62 at 10, 30, 100, 1000 "
                                  "and 3000, the default")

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
        out = np.zeros(1)
        disp = np.zeros((n, 3))
        counters = {"iterations": 0, "list_builds": 0}

        def build():
            counters["list_builds"] += 1
            return pair_list(pos, rad, box, per, f_out * (1.0 + skin), plain=k.plain)

        pi, pj = build()
        ref, f_list = pos.copy(), f_out
        k.overlap_stats(pos, rad, box, per, pi, pj, f_out, stats)
        step = (f_out - min(stats[3], f_out)) / p["contraction_rate"]
        converged = False
        while True:
            f_in = stats[3]
            if f_out - f_in <= tolerance * f_in:
                pi, pj = build()  # confirm on a fresh list
                ref, f_list = pos.copy(), f_out
                k.overlap_stats(pos, rad, box, per, pi, pj, f_out, stats)
                if f_out - stats[3] <= tolerance * stats[3]:
                    converged = True
                    break
                continue
            if not recorder.may_sweep():
                break
            k.fb_step(pos, rad, box, per, pi, pj, f_out, p["force_scale"], ref, skin * f_list,
                      disp, out)
            counters["iterations"] += 1
            if int(out[0]) == STALE:
                pi, pj = build()
                ref, f_list = pos.copy(), f_out
            k.overlap_stats(pos, rad, box, per, pi, pj, f_out, stats)
            recorder.record(mean_overlap=stats[0] / (NOMINAL_CONTACTS * n),
                            max_overlap=stats[1], overlap_count=int(stats[2]),
                            box=box / f_out, round_index=0)
            gap = f_out - stats[3]
            delta = int(math.floor(-math.log10(gap))) if 0.0 < gap < 1.0 else 0
            # The outer scale contracts towards the inner one, never past it: a step of a
            # fast contraction (a small contraction_rate) would take it below zero.
            f_out = max(f_out - 0.5 ** delta * step, stats[3])
        f = min(stats[3], f_out)
        return finish_scaled(state, pos, f, recorder, k, converged=converged,
                             counters=counters)
