"""The ``RelaxationAlgorithm`` interface and the packing state it works on.

A random packing is made in two stages (thesis 5.2.2 B, 5.3.1, 5.3.2): *collective generation*
places every particle at once, uniformly at random in a box too small for them (initial density
0.8, (5.17), (5.18)), and a *relaxation algorithm* then removes the overlaps, enlarging the box
as it must. This module holds what every relaxation algorithm shares:

- :class:`PackingState` — radii [m], centres (N, 3) [m], the box (L, W, H) [m] and its boundary:
  ``"walls"`` (the thesis' rigid container) or ``"periodic"`` (bulk, free of wall effects;
  beyond the thesis);
- :func:`generate_collective` — the collective generation (5.17), (5.18);
- :class:`RelaxationHistory` — what an algorithm records per sweep: mean and maximum relative
  overlap, overlap count, box size, packing density and elapsed time;
- :class:`RelaxationAlgorithm` — the interface (registry kind ``relaxation``), a template
  method: :meth:`RelaxationAlgorithm.relax` validates, copies the state, runs the
  algorithm's :meth:`RelaxationAlgorithm._relax` with a :class:`HistoryRecorder` (which also
  drives the progress bar) and returns ``(state, history)``.

The relative overlap of particle ``i`` with ``j`` is :math:`(r_i + r_j - l_{ij})/r_i` (thesis
5.3.2 A). The **mean relative overlap** every algorithm reports and every tolerance refers to
is the thesis' "average relative overlap value" as Appendix 1 (subroutine ``check``) computes
it: the summed relative overlap of each particle, averaged over the particles and divided by
the nominal six contacts of a random packing,

.. math::

    \\bar\\varepsilon = \\frac{1}{6N} \\sum_i \\sum_{j \\ne i,\\, l_{ij} < r_i + r_j}
                       \\frac{r_i + r_j - l_{ij}}{r_i},

so that :math:`\\bar\\varepsilon < d\\epsilon = 10^{-4}` says the overlaps are below about
:math:`10^{-4} r` (5.3.2 B).

The neighbour search, the statistics and the thesis' own algorithm live in
:mod:`solderpaste.packing`; algorithms of other families (Jodrey–Tory, Clarke–Wiley,
force-biased) reuse :mod:`solderpaste.packing._kernels` (the cell lists) and
:mod:`solderpaste.packing.statistics` with this state and history.

References
----------
.. [1] Thesis 5.2.2 B (collective generation and relocation), 5.3.1 (5.17), (5.18),
   5.3.2 (5.19)-(5.21), Appendix 1 (subroutines ``generate`` and ``check``).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from solderpaste.core.errors import ParameterError, PluginError
from solderpaste.core.model import Model

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

__all__ = [
    "BOUNDARIES", "DEFAULT_INITIAL_DENSITY", "DEFAULT_TOLERANCE", "NOMINAL_CONTACTS",
    "HistoryRecorder", "PackingState", "RelaxationAlgorithm", "RelaxationConvergenceWarning",
    "RelaxationHistory", "RelaxationStartWarning", "check_box_fits", "generate_collective",
]

#: The boundaries a packing box may have.
BOUNDARIES = ("walls", "periodic")
#: The thesis' initial packing density of the collective generation (5.3.1).
DEFAULT_INITIAL_DENSITY = 0.8
#: The thesis' threshold d-epsilon on the mean relative overlap (5.3.2 B).
DEFAULT_TOLERANCE = 1e-4
#: The nominal contact number by which Appendix 1's ``check`` divides the mean summed overlap.
NOMINAL_CONTACTS = 6.0
#: A periodic box must be at least this many largest radii wide, so that the nearest image of
#: every neighbour a search can reach is unique: the widest reach, the 'grow' step's
#: 1.5 r_i + r_j <= 2.5 r_max, must stay below half the box.
PERIODIC_MIN_RADII = 5.0


def _owner(where: str | None) -> str:
    return where or "packing state"


def _as_radii(radii: Any, where: str | None = None):
    import numpy as np

    from solderpaste.core.parameters import real_array

    # real_array refuses complex radii (numpy would drop the imaginary part), strings, None
    r = np.array(real_array(radii, "radii", _owner(where), "m"), copy=True)
    if r.ndim != 1:
        raise ParameterError(f"{_owner(where)}: radii must be a 1-D array (one radius per "
                             f"particle), not of shape {r.shape}.")
    if r.size < 2:
        raise ParameterError(f"{_owner(where)}: n_particles = {r.size} is not allowed; a "
                             "packing needs at least 2 particles.")
    bad = ~(np.isfinite(r) & (r > 0.0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{_owner(where)}: radius of particle {i} = {float(r[i])!r} is not "
                             f"allowed; every radius must be finite and > 0 [m] "
                             f"({int(bad.sum())} of {r.size} are not).")
    return r


def _as_box(box: Any, where: str | None = None):
    import numpy as np

    try:
        b = np.array(box, dtype=np.float64, copy=True).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{_owner(where)}: box must be three lengths L, W, H [m]; "
                             f"{exc}.") from exc
    if b.size != 3 or not np.all(np.isfinite(b) & (b > 0.0)):
        raise ParameterError(f"{_owner(where)}: box = {b.tolist()} is not allowed; it must be "
                             "three finite lengths L, W, H > 0 [m].")
    return b


def _check_boundary(boundary: Any, where: str | None = None) -> str:
    if not isinstance(boundary, str) or boundary not in BOUNDARIES:
        raise ParameterError(f"{_owner(where)}: boundary = {boundary!r} is not allowed; it must "
                             "be 'walls' (the thesis' container) or 'periodic' (bulk).")
    return boundary


def check_box_fits(radii, box, boundary: str, *, where: str | None = None) -> None:
    """Raise :class:`ParameterError` if the box cannot hold the largest particle.

    A walled box must be at least one largest diameter wide in every direction; a periodic
    box at least :data:`PERIODIC_MIN_RADII` largest radii (two and a half diameters), so that
    every neighbour the searches reach has a unique nearest image.
    """
    import numpy as np

    r_max = float(np.max(radii))
    need = 2.0 * r_max if boundary == "walls" else PERIODIC_MIN_RADII * r_max
    side = float(np.min(box))
    if side < need:
        axis = "LWH"[int(np.argmin(box))]
        raise ParameterError(
            f"{_owner(where)}: box = {np.asarray(box).tolist()} m is too small for the largest "
            f"particle (radius {r_max:.6g} m): its side {axis} = {side:.6g} m must be at least "
            f"{need:.6g} m for a {boundary!r} boundary. Use more particles, a lower "
            "initial_density or a less elongated box_shape.")


@dataclass
class PackingState:
    """Radii, centres and box of a packing: what a relaxation algorithm reads and writes.

    Parameters
    ----------
    radii : array_like, shape (N,) [m]
        Particle radii, every one finite and > 0; ``N >= 2``.
    centres : array_like, shape (N, 3) [m]
        Particle centres. With ``"walls"`` the container is ``[0, L] x [0, W] x [0, H]``;
        with ``"periodic"`` the same box repeats in every direction.
    box : array_like, shape (3,) [m]
        The box lengths ``L, W, H``.
    boundary : {"walls", "periodic"}
        ``"walls"``: the thesis' rigid container; ``"periodic"``: a bulk packing without
        walls (beyond the thesis).

    Examples
    --------
    >>> from solderpaste.core.relaxation import PackingState
    >>> s = PackingState([1.0, 1.0], [[1.0, 1.0, 1.0], [3.0, 1.0, 1.0]], [4.0, 2.0, 2.0])
    >>> round(s.packing_density, 4)
    0.5236
    """

    radii: Any
    centres: Any
    box: Any
    boundary: str = "walls"

    def __post_init__(self) -> None:
        import numpy as np

        self.radii = _as_radii(self.radii)
        try:
            c = np.array(self.centres, dtype=np.float64, copy=True)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"packing state: centres must be an (N, 3) array [m]; "
                                 f"{exc}.") from exc
        if c.shape != (self.radii.size, 3):
            raise ParameterError(f"packing state: centres must have shape ({self.radii.size}, "
                                 f"3), one row per radius, not {c.shape}.")
        if not np.all(np.isfinite(c)):
            raise ParameterError("packing state: every centre coordinate must be finite.")
        self.centres = np.ascontiguousarray(c)
        self.box = _as_box(self.box)
        self.boundary = _check_boundary(self.boundary)
        volume = self.box_volume
        if not (volume > 0.0 and math.isfinite(self.solid_volume / volume)):
            raise ParameterError(
                f"packing state: box = {self.box.tolist()} m (volume {volume!r} m3) is not "
                f"allowed for these radii (particle volume {self.solid_volume!r} m3): the "
                "packing density would be infinite. Give every length in metres, the box "
                "large enough to hold the particles.")

    @property
    def n_particles(self) -> int:
        """Number of particles N."""
        return int(self.radii.size)

    @property
    def periodic(self) -> bool:
        return self.boundary == "periodic"

    @property
    def box_volume(self) -> float:
        """Volume of the box ``L W H`` [m3]."""
        return float(self.box[0] * self.box[1] * self.box[2])

    @property
    def solid_volume(self) -> float:
        """Total volume of the particles, ``sum 4/3 pi r^3`` [m3]."""
        import numpy as np

        return float(4.0 / 3.0 * math.pi * np.sum(self.radii ** 3))

    @property
    def packing_density(self) -> float:
        """Packing density (5.22): particle volume over box volume [1]."""
        return self.solid_volume / self.box_volume

    @property
    def mean_radius(self) -> float:
        """Mean radius [m]."""
        return float(self.radii.mean())

    def copy(self) -> PackingState:
        """An independent copy (arrays copied)."""
        return PackingState(self.radii.copy(), self.centres.copy(), self.box.copy(),
                            self.boundary)

    def check_fits(self) -> None:
        """Raise :class:`ParameterError` if the box is too small for the largest particle."""
        check_box_fits(self.radii, self.box, self.boundary)


def generate_collective(radii, rng: np.random.Generator, *,
                        initial_density: float = DEFAULT_INITIAL_DENSITY,
                        box_shape=(1.0, 1.0, 1.0), boundary: str = "walls") -> PackingState:
    """Collective generation: every centre uniform in a box of the given initial density.

    The box has the proportions ``box_shape`` and the size that makes the initial packing
    density (5.18) equal to ``initial_density``; the centres are (5.17)

    .. math::

        x_i = L R_{x,i}, \\quad y_i = W R_{y,i}, \\quad z_i = H R_{z,i}, \\qquad
        \\rho_I = \\frac{1}{LWH} \\sum_{i=1}^{N} \\frac{4}{3}\\pi r_i^3,

    with ``R`` uniform on (0, 1), drawn from ``rng`` as one ``(N, 3)`` array.

    Parameters
    ----------
    radii : array_like, shape (N,) [m]
        The particle radii (e.g. ``distribution.sample(N, rng)``), ``N >= 2``.
    rng : numpy.random.Generator
        The random stream.
    initial_density : float [1]
        The initial packing density, in (0, 1]; the thesis takes 0.8 (5.3.1; Appendix 1's
        program uses 0.85). It should exceed the final density, so that the relaxation
        starts from overlaps.
    box_shape : sequence of 3 floats [1]
        Proportions ``L : W : H`` of the box (a cube by default, as in the thesis; an
        aperture of 0.25 x 1.5 x 0.15 mm is ``(0.25, 1.5, 0.15)``).
    boundary : {"walls", "periodic"}

    Returns
    -------
    PackingState

    Raises
    ------
    ParameterError
        Fewer than 2 particles, a radius that is not positive, ``initial_density`` outside
        (0, 1], or a box too small for the largest particle.

    Examples
    --------
    >>> import numpy as np
    >>> from solderpaste.core.relaxation import generate_collective
    >>> s = generate_collective(np.ones(100), np.random.default_rng(0))
    >>> round(s.packing_density, 12)
    0.8
    """
    import numpy as np

    where = "collective generation"
    r = _as_radii(radii, where)
    if isinstance(initial_density, bool) or not isinstance(initial_density, (int, float)) \
            or not math.isfinite(initial_density) or not 0.0 < initial_density <= 1.0:
        raise ParameterError(
            f"{where}: initial_density = {initial_density!r} is not allowed; it must be in "
            "(0, 1] (0.8 in the thesis): above 1 the particles' own volume exceeds the box "
            "and the relaxation cannot start.")
    shape = _as_box(box_shape, where + " (box_shape)")
    boundary = _check_boundary(boundary, where)
    if not isinstance(rng, np.random.Generator):
        raise ParameterError(f"{where}: rng must be a numpy.random.Generator, not {rng!r}.")
    with np.errstate(over="ignore"):
        volume = 4.0 / 3.0 * math.pi * float(np.sum(r ** 3)) / float(initial_density)
        box = shape * (volume / float(np.prod(shape))) ** (1.0 / 3.0)
    if not np.all(np.isfinite(box)):
        raise ParameterError(
            f"{where}: the box for radii up to {float(r.max())!r} [m] at initial_density = "
            f"{initial_density!r} would be {volume!r} m3, beyond floating point; give radii "
            "in a unit nearer 1 (metres for a solder powder are about 1e-5) and an "
            "initial_density near the thesis' 0.8.")
    check_box_fits(r, box, boundary, where=where)
    centres = rng.random((r.size, 3)) * box
    return PackingState(r, centres, box, boundary)


@dataclass
class RelaxationHistory:
    """What a relaxation recorded, one entry per sweep, and how it ended.

    Per sweep (arrays of length ``sweeps``): ``mean_overlap`` and ``max_overlap`` (relative
    overlaps as the sweep met them, see the module docstring), ``overlap_count`` (overlapping
    neighbours met by the sweep, each overlapping pair counted from both sides), ``box``
    (shape (sweeps, 3) [m]), ``packing_density`` [1], ``elapsed_time`` (since the start [s]) and
    ``round`` (the algorithm's outer iteration the sweep belongs to).

    At the end: ``converged`` (the algorithm met its stopping rule before ``max_sweeps``),
    ``final_mean_overlap``, ``final_max_overlap`` and ``final_overlap_pairs`` measured on the
    final state (the error estimate of the packing against the tolerance), ``tolerance``,
    ``wall_time`` [s], algorithm-specific ``counters`` (e.g. expansions) and the
    ``max_sweeps`` it ran under (None: no limit).
    """

    mean_overlap: Any
    max_overlap: Any
    overlap_count: Any
    box: Any
    packing_density: Any
    elapsed_time: Any
    round: Any
    converged: bool
    final_mean_overlap: float
    final_max_overlap: float
    final_overlap_pairs: int
    tolerance: float
    wall_time: float
    counters: dict[str, int] = field(default_factory=dict)
    max_sweeps: int | None = None

    @property
    def sweeps(self) -> int:
        return int(len(self.mean_overlap))

    @property
    def stopped_at_max_sweeps(self) -> bool:
        """Whether the relaxation ran out of its ``max_sweeps`` (rather than stopping by its
        own rule)."""
        return self.max_sweeps is not None and self.sweeps >= self.max_sweeps


class RelaxationConvergenceWarning(UserWarning):
    """A relaxation ended above its tolerance (``history.converged`` False): the statistics
    of its packing describe one not yet relaxed. The studies that make packings give this
    warning once per study, with the algorithm's advice
    (:meth:`RelaxationAlgorithm.unconverged_advice`); ``relaxation-comparison``, whose point
    is how far each algorithm gets, reports it in its ``converged`` variable only."""


class RelaxationStartWarning(UserWarning):
    """A relaxation's start, not the relaxation, set the density of its packing: the thesis'
    relocation only moves particles apart, so from an initial packing at or below the density
    the powder packs to it needs no expansion and keeps the initial density (thesis 5.3.2:
    the initial density should be higher than the maximum packing density). The studies
    that make packings give this warning once per study, with the algorithm's words
    (:meth:`RelaxationAlgorithm.start_advice`)."""


class HistoryRecorder:
    """Collects the per-sweep history and drives the progress bar of one relaxation.

    An algorithm calls :meth:`record` after every sweep, :meth:`may_sweep` before one (it
    says whether ``max_sweeps`` allows another), and :meth:`finish` once at the end.
    """

    def __init__(self, state: PackingState, *, tolerance: float, max_sweeps: int | None,
                 progress: bool = False, expected_sweeps: int | None = None,
                 description: str = "relaxation") -> None:
        self._solid = state.solid_volume
        self.tolerance = float(tolerance)
        self.max_sweeps = max_sweeps
        self._rows: list[tuple[float, float, int, float, float, float, float, int]] = []
        self._times: list[float] = []
        self._start = time.perf_counter()
        self._bar = None
        if progress and sys.stderr.isatty():
            from tqdm.auto import tqdm

            total = max_sweeps if expected_sweeps is None else expected_sweeps
            if max_sweeps is not None and total is not None:
                total = min(total, max_sweeps)
            self._bar = tqdm(total=total, desc=description, unit="sweep", file=sys.stderr,
                             leave=False)
        self.history: RelaxationHistory | None = None

    @property
    def sweeps(self) -> int:
        return len(self._rows)

    def may_sweep(self) -> bool:
        """Whether ``max_sweeps`` allows one more sweep."""
        return self.max_sweeps is None or len(self._rows) < self.max_sweeps

    def record(self, *, mean_overlap: float, max_overlap: float, overlap_count: int,
               box, round_index: int) -> None:
        """Record one sweep (``box`` [m] after the sweep)."""
        vol = float(box[0] * box[1] * box[2])
        self._rows.append((float(mean_overlap), float(max_overlap), int(overlap_count),
                           float(box[0]), float(box[1]), float(box[2]), self._solid / vol,
                           int(round_index)))
        self._times.append(time.perf_counter() - self._start)
        if self._bar is not None:
            self._bar.update(1)
            if len(self._rows) % 10 == 0:
                self._bar.set_postfix(overlap=f"{mean_overlap:.2e}",
                                      density=f"{self._solid / vol:.4f}")

    def finish(self, *, converged: bool, final_mean_overlap: float, final_max_overlap: float,
               final_overlap_pairs: int, counters: dict[str, int] | None = None) -> None:
        """Close the record; :meth:`RelaxationAlgorithm.relax` returns what this builds."""
        import numpy as np

        if self._bar is not None:
            self._bar.close()
            self._bar = None
        rows = np.array(self._rows, dtype=np.float64).reshape(-1, 8)
        self.history = RelaxationHistory(
            mean_overlap=rows[:, 0].copy(), max_overlap=rows[:, 1].copy(),
            overlap_count=rows[:, 2].astype(np.int64), box=rows[:, 3:6].copy(),
            packing_density=rows[:, 6].copy(),
            elapsed_time=np.asarray(self._times, dtype=np.float64),
            round=rows[:, 7].astype(np.int64), converged=bool(converged),
            final_mean_overlap=float(final_mean_overlap),
            final_max_overlap=float(final_max_overlap),
            final_overlap_pairs=int(final_overlap_pairs), tolerance=self.tolerance,
            wall_time=time.perf_counter() - self._start, counters=dict(counters or {}),
            max_sweeps=self.max_sweeps)

    def close(self) -> None:
        """Close the progress bar, if one is open; closing twice is harmless."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


class RelaxationAlgorithm(Model):
    """A relaxation algorithm: removes the overlaps of a collectively generated packing.

    Subclasses implement :meth:`_relax`, which receives a private copy of the state, the
    random stream, the validated options and a :class:`HistoryRecorder`; it must record every
    sweep and call :meth:`HistoryRecorder.finish` once. Everything random must come from
    ``rng``, drawn in numpy (so a plain reading of the same algorithm fed the same stream gives
    the same packing).

    Attributes
    ----------
    boundaries : tuple of str
        The boundaries the algorithm supports.
    """

    kind: ClassVar[str] = "relaxation"
    boundaries: ClassVar[tuple[str, ...]] = BOUNDARIES

    # -- kernel an algorithm implements ------------------------------------------------------
    def _relax(self, state: PackingState, rng: np.random.Generator, *, tolerance: float,
               recorder: HistoryRecorder) -> PackingState:
        """Relax ``state`` (a private copy, which may be changed in place); return the final
        state."""
        raise NotImplementedError(self._missing_kernel(
            "_relax(self, state, rng, *, tolerance, recorder)", "move the particles of state "
            "(a PackingState, changed in place or replaced) until the mean relative overlap is "
            "below tolerance, recording each sweep with recorder.record(...) and ending with "
            "recorder.finish(...), and return the final PackingState (the same particles and "
            "boundary)"))

    def expected_sweeps(self, state: PackingState) -> int | None:
        """A rough number of sweeps, for the progress bar; ``None`` when unknown."""
        return None

    def unconverged_advice(self, history: RelaxationHistory) -> str:
        """What to change where a relaxation ended as ``history`` did, above its tolerance:
        a clause for :class:`RelaxationConvergenceWarning` and the studies' errors. An
        algorithm with a limit of its own (rounds, stages) says which to raise."""
        if history.stopped_at_max_sweeps:
            return (f"raise max_sweeps (it stopped at {history.max_sweeps}) or loosen the "
                    "tolerance")
        return ("loosen the tolerance, or give the algorithm more work (see the parameters "
                f"of relaxation {self.name!r} in the scene reference)")

    def start_advice(self, history: RelaxationHistory) -> str:
        """Where the start, not the relaxation, set the packing that ended as ``history``
        did: a clause for :class:`RelaxationStartWarning` saying so and what to change, or
        ``''``. Algorithms that compact their packing themselves have nothing to say."""
        return ""

    # -- public API (template method) --------------------------------------------------------
    def relax(self, state: PackingState, rng: np.random.Generator, *,
              tolerance: float = DEFAULT_TOLERANCE, max_sweeps: int | None = None,
              progress: bool = False) -> tuple[PackingState, RelaxationHistory]:
        """Relax the overlaps of ``state``; return the final state and the history.

        Parameters
        ----------
        state : PackingState
            The starting packing (e.g. from :func:`generate_collective`); not changed.
        rng : numpy.random.Generator
            The random stream (sweep orders, disturbances).
        tolerance : float [1]
            The threshold d-epsilon on the mean relative overlap (1e-4 in the thesis).
        max_sweeps : int, optional
            Stop after this many sweeps even if not converged (``history.converged`` then
            says so).
        progress : bool
            Show a progress bar over the sweeps (only when standard error is a terminal).

        Returns
        -------
        state : PackingState
        history : RelaxationHistory
        """
        import numpy as np

        where = f"relax ({self._owner()})"
        if not isinstance(state, PackingState):
            raise ParameterError(f"{where}: state must be a PackingState, not "
                                 f"{type(state).__name__}.")
        if state.boundary not in self.boundaries:
            raise ParameterError(f"{where}: boundary = {state.boundary!r} is not supported; "
                                 f"this algorithm supports {', '.join(self.boundaries)}.")
        if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) \
                or not math.isfinite(tolerance) or tolerance <= 0.0:
            raise ParameterError(f"{where}: tolerance = {tolerance!r} is not allowed; it must "
                                 "be a finite number > 0 (1e-4 in the thesis).")
        if max_sweeps is not None and (isinstance(max_sweeps, bool) or
                                       not isinstance(max_sweeps, (int, np.integer))
                                       or max_sweeps < 0):
            raise ParameterError(f"{where}: max_sweeps = {max_sweeps!r} is not allowed; it "
                                 "must be an integer >= 0 or None.")
        if not isinstance(rng, np.random.Generator):
            raise ParameterError(f"{where}: rng must be a numpy.random.Generator, not "
                                 f"{rng!r}.")
        work = state.copy()
        work.check_fits()
        recorder = HistoryRecorder(work, tolerance=float(tolerance),
                                   max_sweeps=None if max_sweeps is None else int(max_sweeps),
                                   progress=progress, expected_sweeps=self.expected_sweeps(work),
                                   description=self.name or "relaxation")
        try:
            final = self._relax(work, rng, tolerance=float(tolerance), recorder=recorder)
        finally:
            recorder.close()
        if recorder.history is None:
            raise PluginError(f"{self._kernel_owner()}: _relax returned without calling "
                              "recorder.finish(...), so there is no history; a defect of the "
                              "algorithm: end _relax with recorder.finish(converged=..., "
                              "final_mean_overlap=..., final_max_overlap=..., "
                              "final_overlap_pairs=...).")
        self._check_final(final, work)
        return final, recorder.history

    def _check_final(self, final: Any, start: PackingState) -> None:
        """Refuse a final state that is not a packing of the particles relaxed: the studies
        read its radii, centres and box (a None would fail far away, after the work)."""
        problem = None
        if not isinstance(final, PackingState):
            problem = (f"returned {type(final).__name__} ({final!r:.60}), not the final "
                       "PackingState")
        elif final.n_particles != start.n_particles:
            problem = (f"returned a PackingState of {final.n_particles} particles for a start "
                       f"of {start.n_particles}; a relaxation moves particles, it neither "
                       "adds nor removes them")
        elif final.boundary != start.boundary:
            problem = (f"returned a PackingState with boundary {final.boundary!r} for a start "
                       f"with boundary {start.boundary!r}; a relaxation keeps the boundary")
        if problem is not None:
            raise PluginError(f"{self._kernel_owner()}: _relax {problem}. A defect of the "
                              "algorithm: return the state it was given (changed in place) or "
                              "a new PackingState of the same particles and boundary.")
