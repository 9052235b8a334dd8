"""The thesis' relaxation algorithm: relocation, disturbance, random order, expansion, 'grow'.

Registered as the relaxation algorithm ``relocation``. This is the algorithm of thesis 5.3.2
with the schedule and constants of its program (Appendix 1), step by step:

1. **Relocation** (5.19), (5.20) — *moving*. Each particle ``i`` overlapped by ``n_i``
   neighbours moves to the mean of the ``n_i`` positions at which it would just touch each of
   them, along the current line of centres:

   .. math::

       \\mathbf{x}_{ij} = \\mathbf{x}_j + (r_i + r_j)
           \\frac{\\mathbf{x}_i - \\mathbf{x}_j}{l_{ij}}, \\qquad
       \\mathbf{x}_i' = \\frac{1}{n_i}\\sum_{j=1}^{n_i} \\mathbf{x}_{ij} .

   A sweep relocates every particle once, in the current sweep order, each seeing the others
   where they are now (Gauss-Seidel, as the program updates its array in place). A block is
   ``sweeps_per_block`` sweeps; after each block the order is drawn anew.
2. **Random sweep order** — *sequence*: ``N`` uniform numbers ``q``; the particle with the
   smallest ``q`` goes first (5.3.2 A).
3. **Disturbance** (5.21) — *vibrate*: every coordinate moves by
   :math:`\\pm d\\, R`, ``R`` uniform on (0, 1), with the modulus
   ``d = vibration_amplitude * r_mean / sqrt(i)`` decreasing with the round ``i``; a
   coordinate within ``vibration_wall_margin`` radii of a wall is left alone.
4. **Overlap check** — *check*: the mean relative overlap (see
   :mod:`solderpaste.core.relaxation`) against the tolerance ``d-epsilon`` (1e-4, 5.3.2 B).
5. **Expansion** (5.3.2 C): while the mean relative overlap ``e`` exceeds the tolerance the box
   grows by ``1/s`` in every direction, with Appendix 1's

   .. math::

       s = \\begin{cases} 1 - e^{1.2}/7 & e > 0.10 \\\\ 1 - e/5 & 0.025 < e \\le 0.10 \\\\
           1 - e^{0.93}/5 & e \\le 0.025 \\end{cases}

   and the particles are re-centred in it (walls; a periodic box is scaled with its
   particles, and so is a walled one with ``expansion = "scale"``, or with the default
   ``"auto"`` above ``expansion_scale_above`` particles).
6. **Grow** — Appendix 1's *grow*, not described in the text: from round 3 on, at the sixth
   sweep of every block but the first, each particle away from the walls with fewer than two
   overlapping neighbours grows by the sum of its four smallest gaps (each at most 0.1, 0.2,
   0.3, 0.4 of its radius) over 4.2, and is relocated with its new radius. It fills the holes
   of loose particles ('rattlers') and changes their radii.

The schedule (Appendix 1's main program): a first pass of 15 blocks, a disturbance, then rounds
``i = 1 .. 30`` of *moving* (15 blocks; 20 after round 20), *sequence*, *check*; a round whose
check fails expands the box and disturbs twice; the first round whose check passes is followed by
six settling rounds ``j = 15 .. 20`` of *vibrate* (modulus ``1/sqrt(j)``), *moving* (12 blocks),
*check* (which may still expand), and the packing is done.

Where Appendix 1 as printed is ambiguous or would fail, the choice made here is a parameter
(see each one's description; the defaults are the thesis' reading):

- the walls: the printed *moving* has lost the lines that keep a particle in the container;
  here every relocated centre is clamped to at least one radius from each wall;
- the 'grow' gaps: the printed program counts an overlap as a negative gap, so a particle with
  one deep overlap *shrinks*, and a small one inside a large one is driven to a negative
  radius and the packing blows up (SPEC hazard). ``grow_gaps = "clip"`` (default) counts an
  overlapping neighbour as a gap of zero — a contact — and the radius never decreases;
  ``"appendix"`` keeps the printed rule and stops with a :class:`ParameterError` naming the
  particle if a radius reaches zero;
- the 'grow' shifts: the printed insertion of a gap into the four smallest shifts in the wrong
  order (``dr(2)=dr(1); dr(3)=dr(2); dr(4)=dr(3)`` copies ``dr(1)`` into all three);
  ``grow_insertion = "sorted"`` (default) keeps the four smallest, ``"as-printed"`` follows
  the print;
- the 'grow' wall test: the print tests the distance from the origin, a leftover of a
  spherical container; here a particle within ``grow_wall_margin`` radii of any wall is left
  alone;
- the tolerance: the text says 1e-4, the program tests 5e-4; the tolerance is the caller's
  (``relax(..., tolerance=...)``, 1e-4 by default);
- the initial density: the text says 0.8, the program uses 0.85 (the caller's
  ``initial_density``);
- the disturbance modulus: the program adds ``0.05/sqrt(i)`` with the mean radius 1; here
  ``0.05 r_mean / sqrt(i)`` with the mean radius of the powder;
- the printed program disturbs twice after a failed check (once in the branch, once at the end
  of the loop): ``vibrations_per_round = 2``;
- the expansion: the printed ``check`` keeps every particle where it is and re-centres the
  packing in the larger box (``expansion = "recentre"``), so the new room opens at the walls
  and the relocation carries it inwards sweep by sweep. At the thesis' 3000 particles (14
  diameters across) this works and gives its values, and at 2x10^4 (27 across) it still
  relaxes; in a walled box of 10^5 particles the room stays at the walls while the core stays
  compressed, the box keeps growing and the packing ends loose (0.50) and unrelaxed.
  ``expansion = "scale"`` scales the centres with the box, as a periodic box does. The
  default ``"auto"`` re-centres (the thesis) up to ``expansion_scale_above`` particles
  (30 000) and scales beyond;
- the printed program disturbs the packing after the failed check of its last round too, and
  then returns it; here the last round ends with its check, so that a packing that did not
  reach the tolerance in ``max_rounds`` is returned relaxed, not freshly disturbed.

The numba kernels are in :mod:`solderpaste.packing._kernels` (multi-level cell lists, O(N) per
sweep); :mod:`solderpaste.packing.reference` is a plain O(N²) reading of the same algorithm,
which fed the same random numbers gives the same packing.

References
----------
.. [1] Thesis 5.3.2 (5.19)-(5.21), Figures 5.12-5.14; Appendix 1 (subroutines ``moving``,
   ``sequence``, ``vibrate``, ``check``, ``grow`` and the main programme).

Examples
--------
>>> import numpy as np
>>> import solderpaste
>>> from solderpaste.core.relaxation import generate_collective
>>> rng = np.random.default_rng(1)
>>> state = generate_collective(np.full(300, 1e-5), rng)
>>> relax = solderpaste.load("relaxation", "relocation")
>>> final, history = relax.relax(state, rng, tolerance=1e-3)
>>> history.converged, 0.5 < final.packing_density < 0.65
(True, True)
"""

from __future__ import annotations

import math
from typing import ClassVar

from solderpaste.core.errors import ParameterError
from solderpaste.core.parameters import Parameter
from solderpaste.core.relaxation import (
    NOMINAL_CONTACTS,
    HistoryRecorder,
    PackingState,
    RelaxationAlgorithm,
)

__all__ = ["RelocationAlgorithm", "expansion_shrink", "grow_error", "scales_centres"]


#: The most radii one 'grow' may add to a particle: ``sum(grow_gap_caps) / grow_divisor``
#: must not exceed it (see :meth:`RelocationAlgorithm._check_parameters`).
GROW_MOST = 1.0


def expansion_shrink(mean_overlap: float, params: dict) -> float:
    """Appendix 1 ``check``: the shrink factor ``s`` (the box grows by ``1/s``) for the mean
    relative overlap ``mean_overlap`` [1], bounded so that the box grows by at most
    ``max_expansion``."""
    e = float(mean_overlap)
    if e > params["expansion_high_overlap"]:
        s = 1.0 - e ** params["expansion_high_exponent"] / params["expansion_high_divisor"]
    elif e > params["expansion_mid_overlap"]:
        s = 1.0 - e / params["expansion_mid_divisor"]
    else:
        s = 1.0 - e ** params["expansion_low_exponent"] / params["expansion_low_divisor"]
    return max(s, 1.0 / params["max_expansion"])


def scales_centres(params: dict, n_particles: int, periodic: bool) -> bool:
    """Whether an expansion scales the centres with the box (a periodic box always does; a
    walled one by the parameter ``expansion``, see the module notes) rather than re-centring
    them in it (Appendix 1)."""
    if periodic or params["expansion"] == "scale":
        return True
    return params["expansion"] == "auto" and n_particles > params["expansion_scale_above"]


def grow_error(owner: str, particle: int, radius: float) -> ParameterError:
    """The error of the printed 'grow' rule driving a radius to zero or below."""
    return ParameterError(
        f"{owner}: the Appendix 1 'grow' step as printed (grow_gaps = 'appendix') drove the "
        f"radius of particle {particle} to {radius:.6g} m: it counts an overlap as a negative "
        "gap, so a particle deep inside another shrinks. Use grow_gaps = 'clip' (the "
        "default), which counts an overlapping neighbour as a contact.")


def _p(name, default, description, **kw) -> Parameter:
    return Parameter(name, default, kw.pop("units", "1"), description, **kw)


class RelocationAlgorithm(RelaxationAlgorithm):
    """The thesis' relocation algorithm (5.19)-(5.21) with Appendix 1's schedule and 'grow'.

    Parameters
    ----------
    first_pass_blocks : int
        Blocks of the first *moving*, before the rounds (Appendix 1: 15).
    sweeps_per_block : int
        Sweeps between two draws of the sweep order (Appendix 1: 10).
    blocks_per_round : int
        Blocks of *moving* per round (Appendix 1: ``n1 = 15``).
    long_round, long_round_blocks : int
        After round ``long_round`` the next round has ``long_round_blocks`` blocks
        (Appendix 1: 20 and 20).
    max_rounds : int
        The most rounds of moving, check and expansion (Appendix 1: 30).
    vibrations_per_round : int
        Disturbances after an expansion (Appendix 1 as printed: 2).
    vibration_amplitude : float [1]
        The disturbance modulus of (5.21) in mean radii, divided by ``sqrt(i)`` in round ``i``
        (Appendix 1: 0.05).
    vibration_wall_margin : float [1]
        A coordinate within this many radii of a wall is not disturbed (Appendix 1: 1.5).
    settle_rounds, settle_blocks, settle_first_index : int
        After the first passed check: ``settle_rounds`` rounds of disturbance, ``settle_blocks``
        blocks of moving and a check, with the disturbance index from ``settle_first_index``
        (Appendix 1: 6, 12 and 15).
    expansion_high_overlap, expansion_high_exponent, expansion_high_divisor : float [1]
        ``s = 1 - e^1.2 / 7`` above ``e = 0.10`` (Appendix 1 ``check``).
    expansion_mid_overlap, expansion_mid_divisor : float [1]
        ``s = 1 - e / 5`` above ``e = 0.025``.
    expansion_low_exponent, expansion_low_divisor : float [1]
        ``s = 1 - e^0.93 / 5`` below.
    max_expansion : float [1]
        A guard beyond Appendix 1: the box grows by at most this factor per check (the printed
        formula gives ``s <= 0`` above ``e = 5``, which only very wide powders reach).
    expansion : {"auto", "recentre", "scale"}
        How a walled box grows (see the module notes): Appendix 1 re-centres the particles,
        ``"scale"`` scales their centres with the box; ``"auto"`` re-centres up to
        ``expansion_scale_above`` particles and scales beyond.
    expansion_scale_above : int
        With ``expansion = "auto"``, walled packings of more particles scale (30 000: the
        thesis' re-centring relaxes 2x10^4 particles, not 10^5).
    grow : bool
        Whether to apply the 'grow' step.
    grow_first_round : int
        'grow' acts from this round on (Appendix 1: ``i > 2``).
    grow_sweep : int
        The sweep of a block after which 'grow' acts (Appendix 1: ``il = 6``).
    grow_skip_blocks : int
        'grow' skips this many first blocks of each moving (Appendix 1: ``k > 1``).
    grow_max_contacts : int
        Particles with at most this many overlapping neighbours grow (Appendix 1: 1).
    grow_search : float [1]
        Gaps are sought among neighbours closer than ``grow_search r_i + r_j`` (Appendix 1:
        1.5).
    grow_gap_caps : list of 4 floats [1]
        The initial four smallest gaps, in radii (Appendix 1: 0.1, 0.2, 0.3, 0.4).
    grow_divisor : float [1]
        The radius grows by the sum of the four gaps over this (Appendix 1: 4.2).
    grow_wall_margin : float [1]
        A particle within this many radii of a wall does not grow (see the module notes).
    grow_gaps : {"clip", "appendix"}
        How an overlapping neighbour's gap counts (see the module notes: the hazard guard).
    grow_insertion : {"sorted", "as-printed"}
        How a gap enters the four smallest (see the module notes).
    """

    name: ClassVar[str] = "relocation"
    summary: ClassVar[str] = ("The thesis' relaxation: relocation to the mean touching position, "
                              "disturbance, random order, expansion and 'grow' (5.19-5.21)")
    references: ClassVar[tuple[str, ...]] = (
        "Thesis 5.3.2, (5.19)-(5.21), Figures 5.12-5.14; Appendix 1",)
    parameters: ClassVar[tuple[Parameter, ...]] = (
        _p("first_pass_blocks", 15, "blocks of the first moving, before the rounds "
           "(Appendix 1: 15)", kind="int", low=0),
        _p("sweeps_per_block", 10, "sweeps between two draws of the sweep order "
           "(Appendix 1: 10)", kind="int", low=1),
        _p("blocks_per_round", 15, "blocks of moving per round (Appendix 1: n1 = 15)",
           kind="int", low=1),
        _p("long_round", 20, "after this round the next has long_round_blocks blocks "
           "(Appendix 1: 20)", kind="int", low=1),
        _p("long_round_blocks", 20, "blocks of the round after long_round (Appendix 1: 20)",
           kind="int", low=1),
        _p("max_rounds", 30, "the most rounds of moving, check and expansion "
           "(Appendix 1: 30)", kind="int", low=1),
        _p("vibrations_per_round", 2, "disturbances after an expansion (Appendix 1 as "
           "printed: 2)", kind="int", low=0),
        _p("vibration_amplitude", 0.05, "disturbance modulus of (5.21) in mean radii, over "
           "sqrt(round) (Appendix 1: 0.05)", low=0.0),
        _p("vibration_wall_margin", 1.5, "coordinates within this many radii of a wall are "
           "not disturbed (Appendix 1: 1.5)", low=0.0),
        _p("settle_rounds", 6, "rounds of vibrate, moving and check after the first passed "
           "check (Appendix 1: j = 15..20)", kind="int", low=0),
        _p("settle_blocks", 12, "blocks of moving per settling round (Appendix 1: n1 = 12)",
           kind="int", low=1),
        _p("settle_first_index", 15, "disturbance index of the first settling round "
           "(Appendix 1: 15)", kind="int", low=1),
        _p("expansion_high_overlap", 0.10, "above this mean overlap e, s = 1 - e^a/b "
           "(Appendix 1: 0.10)", low=0.0),
        _p("expansion_high_exponent", 1.2, "exponent a above expansion_high_overlap "
           "(Appendix 1: 1.2)", low=0.0, low_inclusive=False),
        _p("expansion_high_divisor", 7.0, "divisor b above expansion_high_overlap "
           "(Appendix 1: 7)", low=0.0, low_inclusive=False),
        _p("expansion_mid_overlap", 0.025, "above this mean overlap e, s = 1 - e/b "
           "(Appendix 1: 0.025)", low=0.0),
        _p("expansion_mid_divisor", 5.0, "divisor b between the mid and high overlaps "
           "(Appendix 1: 5)", low=0.0, low_inclusive=False),
        _p("expansion_low_exponent", 0.93, "exponent a below expansion_mid_overlap, "
           "s = 1 - e^a/b (Appendix 1: 0.93)", low=0.0, low_inclusive=False),
        _p("expansion_low_divisor", 5.0, "divisor b below expansion_mid_overlap "
           "(Appendix 1: 5)", low=0.0, low_inclusive=False),
        _p("max_expansion", 1.5, "guard beyond Appendix 1: the largest growth of the box "
           "per check", low=1.0, low_inclusive=False),
        Parameter("expansion", "auto", "", "how a walled box grows: 'recentre' (Appendix "
                  "1: the particles keep their places, re-centred in the larger box), "
                  "'scale' (their centres scale with the box, as a periodic box does) or "
                  "'auto' (recentre up to expansion_scale_above particles, scale beyond)",
                  kind="str", choices=("auto", "recentre", "scale")),
        _p("expansion_scale_above", 30_000, "with expansion = 'auto', walled packings of "
           "more particles scale their centres with the box (the re-centring of Appendix 1 "
           "leaves 10^5 unrelaxed)", kind="int", low=1),
        Parameter("grow", True, "", "whether to apply Appendix 1's 'grow' step", kind="bool"),
        _p("grow_first_round", 3, "'grow' acts from this round on (Appendix 1: i > 2)",
           kind="int", low=0),
        _p("grow_sweep", 6, "the sweep of a block after which 'grow' acts (Appendix 1: "
           "il = 6)", kind="int", low=1),
        _p("grow_skip_blocks", 1, "'grow' skips this many first blocks of each moving "
           "(Appendix 1: k > 1)", kind="int", low=0),
        _p("grow_max_contacts", 1, "particles with at most this many overlapping neighbours "
           "grow (Appendix 1: contact < 2)", kind="int", low=0),
        _p("grow_search", 1.5, "gaps are sought among neighbours closer than "
           "grow_search r_i + r_j (Appendix 1: 1.5)", low=1.0),
        _p("grow_gap_caps", (0.1, 0.2, 0.3, 0.4), "the initial four smallest gaps in radii "
           "(Appendix 1: 0.1, 0.2, 0.3, 0.4)", kind="floats", low=0.0),
        _p("grow_divisor", 4.2, "the radius grows by the sum of the four smallest gaps over "
           "this (Appendix 1: 4.2); with grow_gap_caps, sum(caps)/divisor must be at most 1",
           low=0.0, low_inclusive=False),
        _p("grow_wall_margin", 1.5, "particles within this many radii of a wall do not grow "
           "(Appendix 1: 1.5)", low=0.0),
        Parameter("grow_gaps", "clip", "", "'clip': an overlapping neighbour counts as a gap "
                  "of zero (the guard); 'appendix': as printed, a negative gap (can drive a "
                  "radius negative)", kind="str", choices=("clip", "appendix")),
        Parameter("grow_insertion", "sorted", "", "'sorted': keep the four smallest gaps; "
                  "'as-printed': Appendix 1's shifts as printed", kind="str",
                  choices=("sorted", "as-printed")),
    )

    def _check_parameters(self) -> None:
        caps = self._params["grow_gap_caps"]
        if len(caps) != 4:
            raise ParameterError(f"{self._owner()}: parameter 'grow_gap_caps' = {list(caps)} "
                                 "is not allowed; it must be four gaps in radii (Appendix 1: "
                                 "0.1, 0.2, 0.3, 0.4).")
        # One 'grow' adds at most sum(caps)/divisor radii (0.24 in Appendix 1). Beyond one
        # radius a grow outruns the relaxation: at grow_divisor = 0.01, 200 equal spheres
        # ended at a "density" of 1.38 (51 at 1e-6), deep in each other, with nothing said.
        most = float(sum(caps)) / self._params["grow_divisor"]
        if most > GROW_MOST:
            raise ParameterError(
                f"{self._owner()}: parameters grow_gap_caps = {list(caps)} and grow_divisor = "
                f"{self._params['grow_divisor']!r} are not allowed together: one 'grow' could "
                f"add sum(grow_gap_caps)/grow_divisor = {most:.4g} radii to a particle, and at "
                f"most {GROW_MOST:g} is allowed (a particle at most doubles per grow; Appendix "
                "1: 1.0/4.2 = 0.24); raise grow_divisor or lower the caps.")

    def expected_sweeps(self, state: PackingState) -> int:
        p = self._params
        # About a dozen rounds from the thesis' initial density 0.8 (5.3.2 C: "ten to twelve
        # expansions").
        return p["sweeps_per_block"] * (p["first_pass_blocks"] + 12 * p["blocks_per_round"]
                                        + p["settle_rounds"] * p["settle_blocks"])

    def unconverged_advice(self, history) -> str:
        """Raise ``max_rounds`` where every round ran and no check passed (10^5 particles and
        more need more than the thesis' 30), else the generic advice."""
        if history.stopped_at_max_sweeps:
            return super().unconverged_advice(history)
        rounds = self._params["max_rounds"]
        return (f"raise the relaxation's max_rounds (all {rounds} ran without a passing "
                "check; a walled box of 10^5 equal spheres took 35; in a scene, [models] "
                f'relaxation = {{name = "relocation", max_rounds = {2 * rounds}}}) or loosen '
                "the tolerance (the expansion after the last failed check lowers "
                "final_mean_overlap without a check: it may read below the tolerance)")

    def start_advice(self, history) -> str:
        """A packing whose checks passed without one expansion kept the box it started in
        (a loose start, or a tolerance above the start's overlaps):
        the relocation only moves particles apart, so its density is the start's, and 'grow'
        enlarged loose particles (in one packing of 500 equal spheres from an initial density
        of 0.4, 234 of them, by up to 1.5 times in radius; from 0.8, 139, by up to 1.1). The
        thesis starts above the maximum packing density (5.3.2; at 0.8)."""
        if not history.converged or history.counters.get("expansions", 1) > 0:
            return ""
        return ("passed their overlap check without expanding the box once, so they keep the "
                "density they started at: the relocation only moves particles apart, and packs "
                "only from a start denser than the powder packs to at the tolerance (thesis "
                "5.3.2: the initial density should be higher than the maximum packing "
                "density), while 'grow' enlarged their loose particles; raise initial_density "
                "(0.8 in the thesis) or tighten the tolerance")

    def _relax(self, state: PackingState, rng, *, tolerance: float,
               recorder: HistoryRecorder) -> PackingState:
        import numpy as np

        from solderpaste.packing._kernels import CellGrid

        p = self._params
        n = state.n_particles
        grid = CellGrid(state.centres, state.radii, state.box, periodic=state.periodic)
        mean_radius = state.mean_radius
        counters = {"rounds": 0, "expansions": 0, "grown": 0, "completed": 0}
        norm = NOMINAL_CONTACTS * n

        class _Stop(Exception):
            pass

        def sequence():
            return np.argsort(rng.random(n))

        def vibrate(index: int) -> None:
            u = rng.random((n, 3))
            amp = p["vibration_amplitude"] * mean_radius / math.sqrt(index)
            delta = amp * (1.0 - 2.0 * u)
            x = grid.centres()
            if state.periodic:
                x = x + delta
                x = x - grid.box * np.floor(x / grid.box)
            else:
                lim = p["vibration_wall_margin"] * grid.radii()[:, None]
                keep = (x < lim) | (x > grid.box - lim)
                x = np.where(keep, x, x + delta)
            grid.displace(x)

        def check() -> bool:
            total, _, _ = grid.measure()
            mean = total / norm
            counters["last_check_overlap"] = mean  # what decided (see unconverged_advice)
            if mean <= tolerance:
                return True
            shrink = expansion_shrink(mean, p)
            x = grid.centres()
            box = grid.box
            if scales_centres(p, n, state.periodic):
                grid.set_centres(x / shrink, box / shrink)
            else:
                new_box = box / shrink
                grid.set_centres(x + (new_box - box) / 2.0, new_box)
            counters["expansions"] += 1
            return False

        def moving(order, blocks: int, index: int, round_index: int):
            for k in range(1, blocks + 1):
                for il in range(1, p["sweeps_per_block"] + 1):
                    if not recorder.may_sweep():
                        raise _Stop
                    total, worst, met = grid.sweep(order)
                    recorder.record(mean_overlap=total / norm, max_overlap=worst,
                                    overlap_count=met, box=grid.box, round_index=round_index)
                    if p["grow"] and index >= p["grow_first_round"] \
                            and k > p["grow_skip_blocks"] and il == p["grow_sweep"]:
                        grown, bad = grid.grow(
                            order, caps=p["grow_gap_caps"], search=p["grow_search"],
                            divisor=p["grow_divisor"], max_contacts=p["grow_max_contacts"],
                            wall_margin=p["grow_wall_margin"],
                            clip_gaps=p["grow_gaps"] == "clip",
                            sorted_insert=p["grow_insertion"] == "sorted")
                        counters["grown"] += grown
                        if bad >= 0:
                            raise grow_error(self._owner(), bad, float(grid.radii()[bad]))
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
                    if i < p["max_rounds"]:  # the last round returns the packing undisturbed
                        blocks = p["long_round_blocks"] if i == p["long_round"] \
                            else p["blocks_per_round"]
                        for _ in range(p["vibrations_per_round"]):
                            vibrate(i)
                    continue
                converged = True
                order = sequence()
                for j in range(p["settle_first_index"],
                               p["settle_first_index"] + p["settle_rounds"]):
                    vibrate(j)
                    order = moving(order, p["settle_blocks"], j, i)
                    check()
                break
            counters["completed"] = 1
        except _Stop:
            pass  # max_sweeps reached: converged says whether a check had passed
        total, worst, pairs = grid.measure()
        recorder.finish(converged=converged, final_mean_overlap=total / norm,
                        final_max_overlap=worst, final_overlap_pairs=pairs, counters=counters)
        return PackingState(grid.radii(), grid.centres(), grid.box.copy(), state.boundary)
