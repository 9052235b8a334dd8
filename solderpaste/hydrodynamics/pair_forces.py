"""Lubrication forces between every pair of neighbouring particles of a paste in affine shear.

Given a microstructure (a :class:`~solderpaste.core.relaxation.PackingState`: radii, centres,
box and boundary) in a liquid of viscosity :math:`\\mu` sheared at the rate
:math:`\\dot\\gamma`, each particle is taken to follow the affine flow

.. math::

    \\mathbf u(\\mathbf x) = \\dot\\gamma\\, y\\, \\hat{\\mathbf x},

so that sphere 1 (``first``) moves relative to sphere 2 (``second``) at
:math:`\\mathbf U = \\mathbf u(\\mathbf x_1) - \\mathbf u(\\mathbf x_2) = -\\dot\\gamma r_y
\\hat{\\mathbf x}`, with :math:`\\mathbf r = \\mathbf x_2 - \\mathbf x_1` the nearest-image
vector between the centres (a periodic box repeats with the affine flow, as in Lees-Edwards
boundaries, so the image's velocity is the flow at the image). Along the unit normal
:math:`\\hat{\\mathbf n} = \\mathbf r/|\\mathbf r|` and across it

.. math::

    U_\\parallel = \\mathbf U \\cdot \\hat{\\mathbf n}, \\qquad
    \\mathbf U_\\perp = \\mathbf U - U_\\parallel \\hat{\\mathbf n},

:math:`U_\\parallel > 0` for approach. The pair force on sphere 1 is the resistance model's
(thesis 6.21-6.26, or the exact Jeffrey & Onishi functions)

.. math::

    \\mathbf F_1 = -6\\pi\\mu a_1 \\left[ U_\\parallel X^A_{11}(\\xi, \\lambda)\\,
    \\hat{\\mathbf n} + Y^A_{11}(\\xi, \\lambda)\\, \\mathbf U_\\perp \\right], \\qquad
    \\mathbf F_2 = -\\mathbf F_1,

:math:`\\xi = 2\\delta/(a_1 + a_2)`, :math:`\\lambda = a_2/a_1`, :math:`\\delta` the surface
gap: the pairwise-additive lubrication approximation of the thesis (6.2), in which the pair
force obeys Newton's third law by construction (at leading order
:math:`a_1 X^A_{11}(\\xi, \\lambda) = a_2 X^A_{11}(\\xi, 1/\\lambda)`, so the choice of
sphere 1 does not matter; for the exact functions it changes the force by the Stokes-drag
part, O(1) against the O(1/xi) lubrication). Where :math:`\\lambda` lies outside the model's
declared size ratios but :math:`1/\\lambda` inside (Jeffrey & Onishi's series stop at
:math:`\\lambda = 20`), the pair is turned round: the model gives the force on sphere 2,
:math:`6\\pi\\mu a_2 [U_\\parallel X^A_{11}(\\xi, 1/\\lambda), |\\mathbf U_\\perp|
Y^A_{11}(\\xi, 1/\\lambda)]`, and sphere 1 feels its opposite. The approach speed
:math:`U_\\parallel` and the speed across are the same seen from either sphere, so both
components keep their sign conventions (``force_along`` > 0 pushes the spheres apart,
``force_across`` is against sphere 1's :math:`\\mathbf U_\\perp`);
:attr:`PairForces.size_ratio` is the :math:`\\lambda` the model was given.

Pairs are every two particles with a scaled gap :math:`\\xi < \\xi_{max}` (``max_gap``),
found with the packing family's O(N) multi-level cell list
(:class:`solderpaste.packing._kernels.CellGrid`), or with a plain O(N^2) scan
(:func:`neighbour_pairs_reference`) that the tests compare it against.

Walls. In a walled box the walls are excluded by default; ``walls="include"`` adds each
particle within the gap of a wall as a sphere-wall pair (radius ``inf``, scaled gap
``delta/a``), evaluated with a wall model, for the two walls the affine flow allows:

- ``y = 0`` and ``y = W`` (``second`` = -3, -4) are the plates of a plane Couette flow: each
  moves rigidly with the flow at its own plane, :math:`\\dot\\gamma y_w \\hat{\\mathbf x}`
  (the wall y = 0 at rest, y = W at :math:`\\dot\\gamma W`), the only rigid motion that
  matches the flow all along it. A particle there moves relative to its wall at
  :math:`\\dot\\gamma (y_c - y_w) \\hat{\\mathbf x}`, parallel to the wall: a force across
  only (``force_along`` = 0), the wall model's shear resistance at the gap.
- ``x = 0`` and ``x = L`` (-1, -2) stand across the flow, which passes through them
  (:math:`\\mathbf u \\cdot \\hat{\\mathbf x} = \\dot\\gamma y \\neq 0` on their planes):
  no impermeable wall, moving or not, is compatible with the affine flow, and a squeeze force
  against one would measure that contradiction, not a lubrication film. They are left out;
  the box is read as a slice of a Couette cell long in x.
- ``z = 0`` and ``z = H`` (-5, -6) are parallel to the flow and to its gradient, so the flow
  along them, :math:`\\dot\\gamma y \\hat{\\mathbf x}`, varies along them, which a rigid
  wall cannot follow. Read as sliding with the flow (a slice of a Couette cell wide in z), a
  wall is at rest relative to a particle at the foot of the particle's perpendicular, and the
  rest of the wall's motion relative to the particle, :math:`\\dot\\gamma (y - y_c)
  \\hat{\\mathbf x}`, is odd under the reflections :math:`y - y_c \\to y_c - y` and
  :math:`x - x_c \\to x_c - x` that leave the sphere and the wall in place: the Stokes force
  it gives is exactly zero. Any one rigid speed instead would drive the particles near the
  wall by their distance from the height where the wall matches the flow, an artefact of the
  choice. They are left out too (a pair given to :func:`pair_forces` explicitly with one of
  them has zero relative velocity and zero force; one with an x wall is refused).

Gaps: a pair that touches or overlaps (``delta <= 0``) is a :class:`ParameterError` (a
microstructure with overlaps is not a paste); a pair closer than the model's floor
``min_gap`` is *reported* (:attr:`PairForces.below_floor`, a
:class:`GapBelowFloorWarning`) and its force is NaN, unless the model itself clamps such gaps
(``below_min_gap = "clamp"``), in which case it is the model's value at the floor — still
flagged.

References
----------
.. [1] Thesis 6.2, equations (6.21)-(6.26).
.. [2] D. J. Jeffrey and Y. Onishi, J. Fluid Mech. 139, 261-290 (1984).
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from solderpaste.core.errors import ParameterError, one_of

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

    from solderpaste.core.relaxation import PackingState
    from solderpaste.core.resistance import PairResistance

__all__ = [
    "GapBelowFloorWarning", "NeighbourPairs", "PairForces", "UndefinedForceWarning", "WALLS",
    "WALL_NAMES", "neighbour_pairs", "neighbour_pairs_reference", "oriented_radii",
    "pair_forces", "pair_velocities", "relative_velocity", "size_class_statistics",
]

#: What to do with the walls of a walled box.
WALLS = ("exclude", "include")
#: The default largest scaled gap of a pair (the nearest neighbours of a paste at phi = 0.5
#: are at xi ~ 0.17, thesis 6.2: epsilon = 0.15).
DEFAULT_MAX_GAP = 0.5
#: The walls of a walled box by their code in ``NeighbourPairs.second``.
WALL_NAMES = {-1: "x = 0", -2: "x = L", -3: "y = 0", -4: "y = W", -5: "z = 0", -6: "z = H"}
#: The walls that can be sphere-wall pairs in the affine shear (the Couette plates).
_SHEAR_WALL_AXIS = 1


class GapBelowFloorWarning(UserWarning):
    """Some pairs are closer than the resistance model's floor ``min_gap``."""


class UndefinedForceWarning(UserWarning):
    """Some pairs have no force from their resistance model (NaN): a truncated asymptote is
    no longer a positive resistance at their gap, or their size ratio is outside the model's
    range either way round."""


@dataclass(frozen=True)
class NeighbourPairs:
    """The neighbour pairs of a microstructure.

    Attributes
    ----------
    first, second : numpy.ndarray of int, shape (P,)
        Particle indices (``first < second`` for particle pairs; ``second < 0`` names a wall).
    separation : numpy.ndarray, shape (P, 3) [m]
        Nearest-image vector from the centre of ``first`` to that of ``second`` (to the
        nearest point of the wall for a wall pair).
    gap : numpy.ndarray, shape (P,) [m]
        Surface gap ``|r| - a1 - a2`` (``distance - a1`` for a wall).
    radius_1, radius_2 : numpy.ndarray, shape (P,) [m]
        Radii (``inf`` for a wall).
    """

    first: Any
    second: Any
    separation: Any
    gap: Any
    radius_1: Any
    radius_2: Any

    @property
    def n_pairs(self) -> int:
        return int(self.first.size)

    @property
    def is_wall(self):
        return self.second < 0

    @property
    def scaled_gap(self):
        """``xi = 2 delta/(a1 + a2)`` [1] (``delta/a1`` for a wall)."""
        import numpy as np

        with np.errstate(invalid="ignore"):
            return np.where(np.isinf(self.radius_2), self.gap / self.radius_1,
                            2.0 * self.gap / (self.radius_1 + np.where(
                                np.isinf(self.radius_2), 0.0, self.radius_2)))


def _check_state(state: PackingState, max_gap: float, walls: str, where: str) -> float:
    # Any real number (numpy's float32 and int64 too), but not a bool, which is one by accident.
    if not (isinstance(max_gap, numbers.Real) and not isinstance(max_gap, bool)
            and math.isfinite(max_gap) and max_gap > 0):
        raise ParameterError(f"{where}: max_gap = {max_gap!r} is not allowed; the largest "
                             "scaled gap xi = 2 delta/(a1 + a2) of a pair must be a finite "
                             "number > 0 (e.g. 0.5).")
    if not isinstance(walls, str) or walls not in WALLS:
        raise ParameterError(f"{where}: walls = {walls!r} is not allowed; "
                             f"{one_of(str(walls), WALLS)}")
    if state.periodic:
        state.check_fits()
    return float(max_gap)


def _wall_pairs(state: PackingState, max_gap: float):
    """Sphere-wall pairs of a walled box with ``delta/a < max_gap``, with the walls y = 0 and
    y = W only (the module's Walls: the others have no lubrication force in the affine shear).
    """
    import numpy as np

    c, r, box = state.centres, state.radii, state.box
    first, second, sep, gap = [], [], [], []
    for axis in (_SHEAR_WALL_AXIS,):
        for side in range(2):
            distance = c[:, axis] if side == 0 else box[axis] - c[:, axis]
            d = distance - r
            hit = np.flatnonzero(d < max_gap * r)
            v = np.zeros((hit.size, 3))
            v[:, axis] = -distance[hit] if side == 0 else distance[hit]
            first.append(hit)
            second.append(np.full(hit.size, -(2 * axis + side + 1), np.int64))
            sep.append(v)
            gap.append(d[hit])
    return (np.concatenate(first), np.concatenate(second), np.concatenate(sep),
            np.concatenate(gap))


def _assemble(state, i, j, max_gap, walls):
    import numpy as np

    c, r = state.centres, state.radii
    sep = c[j] - c[i]
    if state.periodic:
        sep -= state.box * np.floor(sep / state.box + 0.5)
    gap = np.sqrt(np.einsum("ij,ij->i", sep, sep)) - r[i] - r[j]
    keep = 2.0 * gap < max_gap * (r[i] + r[j])
    i, j, sep, gap = i[keep], j[keep], sep[keep], gap[keep]
    order = np.lexsort((j, i))
    i, j, sep, gap = i[order], j[order], sep[order], gap[order]
    r2 = r[j]
    if walls == "include" and not state.periodic:
        wi, wj, wsep, wgap = _wall_pairs(state, max_gap)
        i, j = np.concatenate([i, wi]), np.concatenate([j, wj])
        sep, gap = np.concatenate([sep, wsep]), np.concatenate([gap, wgap])
        r2 = np.concatenate([r2, np.full(wi.size, np.inf)])
    return NeighbourPairs(i.astype(np.int64), j.astype(np.int64), sep, gap, r[i], r2)


def neighbour_pairs(state: PackingState, *, max_gap: float = DEFAULT_MAX_GAP,
                    walls: str = "exclude") -> NeighbourPairs:
    """Every pair of particles with a scaled gap ``xi = 2 delta/(a1 + a2) < max_gap``.

    O(N) for any size distribution of bounded radius ratio: the packing family's multi-level
    cell list (:class:`~solderpaste.packing._kernels.CellGrid`) finds every pair with
    ``delta < max_gap r_max`` and the scaled-gap test keeps those wanted.

    Parameters
    ----------
    state : PackingState
        The microstructure.
    max_gap : float [1]
        Largest scaled gap of a pair.
    walls : {"exclude", "include"}
        For a walled box, whether the sphere-wall pairs (``delta/a < max_gap``) with the walls
        y = 0 and y = W (``second`` = -3, -4) are added; the walls x = 0, L and z = 0, H have
        no lubrication force in the affine shear (the module's Walls) and are never pairs.

    Returns
    -------
    NeighbourPairs
        Sorted by ``(first, second)``, particle pairs first, then wall pairs.

    Examples
    --------
    >>> from solderpaste.core.relaxation import PackingState
    >>> s = PackingState([1.0, 1.0], [[1.0, 1.0, 1.0], [3.1, 1.0, 1.0]], [5.0, 2.0, 2.0])
    >>> p = neighbour_pairs(s, max_gap=0.2)
    >>> p.first.tolist(), p.second.tolist(), [round(float(g), 12) for g in p.gap]
    ([0], [1], [0.1])
    """
    import numpy as np

    from solderpaste.packing._kernels import CellGrid

    max_gap = _check_state(state, max_gap, walls, "neighbour_pairs")
    r = state.radii
    # The grid keeps every pair with delta < extra; the largest xi-gap of a pair of radii
    # a1 + a2 <= 2 r_max is max_gap r_max.
    extra = max_gap * float(r.max())
    centres = state.centres
    if state.periodic:
        centres = centres - state.box * np.floor(centres / state.box)
    grid = CellGrid(centres, r, state.box, periodic=state.periodic, skin=0.0)
    i, j, _ = grid.pairs(extra)
    return _assemble(state, i, j, max_gap, walls)


def neighbour_pairs_reference(state: PackingState, *, max_gap: float = DEFAULT_MAX_GAP,
                              walls: str = "exclude") -> NeighbourPairs:
    """The plain reading of :func:`neighbour_pairs`: an O(N^2) scan of every pair, for the
    tests (the same pairs, in the same order)."""
    import numpy as np

    max_gap = _check_state(state, max_gap, walls, "neighbour_pairs_reference")
    n = state.n_particles
    i, j = np.triu_indices(n, k=1)
    return _assemble(state, i.astype(np.int64), j.astype(np.int64), max_gap, walls)


def relative_velocity(separation, shear_rate: float):
    """Affine-shear velocity of sphere 1 relative to sphere 2, along and across their line.

    With ``u = shear_rate y x`` and ``r = x2 - x1``: ``U = -shear_rate r_y x``,
    ``U_par = U . n`` (positive for approach), ``U_perp = U - U_par n``.

    Parameters
    ----------
    separation : array_like, shape (P, 3) [m]
        Vectors from the centre of sphere 1 to that of sphere 2.
    shear_rate : float or str [1/s]
        Shear rate, > 0 (a string with a unit, e.g. ``"10 1/s"``, is converted).

    Returns
    -------
    normal : numpy.ndarray, shape (P,) [m/s]
        ``U_par``.
    tangential : numpy.ndarray, shape (P, 3) [m/s]
        ``U_perp``.

    Examples
    --------
    >>> n, t = relative_velocity([[1.0, 1.0, 0.0]], 2.0)
    >>> round(float(n[0]), 12), [round(float(v), 12) for v in t[0]]
    (-1.414213562373, [-1.0, 1.0, 0.0])
    """
    import numpy as np

    rate = _positive(shear_rate, "shear_rate", "1/s", "relative_velocity")
    r = np.asarray(separation, dtype=float).reshape(-1, 3)
    length = np.sqrt(np.einsum("ij,ij->i", r, r))
    if np.any(length <= 0):
        raise ParameterError("relative_velocity: a separation of zero length has no line of "
                             "centres.")
    n = r / length[:, None]
    u = np.zeros_like(r)
    u[:, 0] = -rate * r[:, 1]
    normal = np.einsum("ij,ij->i", u, n)
    return normal, u - normal[:, None] * n


def _positive(value, name, units, where) -> float:
    """``value`` as a float > 0 in SI ``units``: a number (numpy's scalars too) or a string
    with a unit, converted as a scene's are (:func:`solderpaste.core.units.to_si`)."""
    if isinstance(value, str):
        from solderpaste.core.units import to_si

        v = to_si(value, units, name=name, owner=where)
    else:
        try:
            if isinstance(value, bool):
                raise TypeError
            v = float(value)
        except (TypeError, ValueError):
            raise ParameterError(
                f"{where}: {name} = {value!r} must be a number in SI units [{units}] or a "
                f"string with a unit (e.g. '10 {units}').") from None
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{where}: {name} = {v!r} [{units}] is not allowed; it must be "
                             "finite and > 0.")
    return v


@dataclass(frozen=True)
class PairForces:
    """The pairs of a microstructure and their lubrication forces.

    Attributes
    ----------
    pairs : NeighbourPairs
    normal_velocity : numpy.ndarray (P,) [m/s]
        ``U_par`` of sphere 1 relative to sphere 2, positive for approach.
    tangential_velocity : numpy.ndarray (P, 3) [m/s]
        ``U_perp``.
    force_along : numpy.ndarray (P,) [N]
        ``6 pi mu a1 U_par X11A``: the force on sphere 1 along ``-n`` (positive: pushed apart);
        NaN where the model has no value (:attr:`defined`).
    force_across : numpy.ndarray (P,) [N]
        ``6 pi mu a1 |U_perp| Y11A``: the magnitude of the force on sphere 1 against
        ``U_perp``; NaN where the model has no value.
    force : numpy.ndarray (P, 3) [N]
        Force vector on sphere 1; sphere 2 feels ``-force``.
    below_floor : numpy.ndarray of bool (P,)
        Pairs closer than the model's ``min_gap``.
    size_ratio : numpy.ndarray (P,) [1], optional
        The ``lam`` the model was evaluated at: ``a2/a1``, or ``a1/a2`` for a pair turned
        round to the model's range of size ratios (``inf`` for a wall).
    """

    pairs: NeighbourPairs
    normal_velocity: Any
    tangential_velocity: Any
    force_along: Any
    force_across: Any
    force: Any
    below_floor: Any
    size_ratio: Any = None

    @property
    def tangential_speed(self):
        import numpy as np

        return np.sqrt(np.einsum("ij,ij->i", self.tangential_velocity, self.tangential_velocity))

    @property
    def defined(self):
        """Pairs whose forces along and across are both numbers (not NaN): bool (P,). A mean
        over the pairs is a mean over these; the rest are below the model's floor
        (:attr:`below_floor`) or where the model gives no resistance."""
        import numpy as np

        return np.isfinite(self.force_along) & np.isfinite(self.force_across)

    def particle_forces(self, n_particles: int):
        """Net lubrication force [N] on each particle, shape (N, 3) (wall pairs count on
        their particle only)."""
        import numpy as np

        out = np.zeros((n_particles, 3))
        f = np.nan_to_num(self.force)
        for k in range(3):
            out[:, k] = np.bincount(self.pairs.first, f[:, k], minlength=n_particles)
            mine = self.pairs.second >= 0
            out[:, k] -= np.bincount(self.pairs.second[mine], f[mine, k],
                                     minlength=n_particles)
        return out


def _load(model, where):
    if isinstance(model, str):
        from solderpaste.core.registry import get_registry

        return get_registry().load("resistance", model)
    from solderpaste.core.resistance import PairResistance

    if not isinstance(model, PairResistance):
        raise ParameterError(f"{where}: model = {model!r} must be a resistance model or its "
                             "registry name (e.g. 'thesis-asymptote', 'jeffrey-onishi').")
    return model


def _wall_velocity(state, pairs, wall, rate, where):
    """Velocity [m/s] of each wall pair's particle relative to its wall (the module's Walls):
    ``rate (y_c - y_w) x`` for the plates y = 0, W; zero for the walls z = 0, H; the walls
    x = 0, L (which the flow passes through) are refused."""
    import numpy as np

    code = pairs.second[wall]
    bad = (code < -6) | (code >= -2)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        c = int(code[k])
        named = f" (the wall {WALL_NAMES[c]})" if c in WALL_NAMES else ""
        raise ParameterError(
            f"{where}: the pair ({int(pairs.first[wall][k])}, {c}){named} is not allowed "
            f"({int(bad.sum())} such wall pairs); the affine flow u = shear_rate y x passes "
            "through the walls x = 0 and x = L (-1, -2), so no lubrication force with them is "
            "defined: a sphere-wall pair names the wall y = 0, y = W, z = 0 or z = H "
            "(-3 ... -6). Leave those pairs out (neighbour_pairs(..., walls='include') "
            "never makes them).")
    u = np.zeros((code.size, 3))
    plate = (code == -3) | (code == -4)
    y_wall = np.where(code == -4, float(state.box[1]), 0.0)
    u[plate, 0] = rate * (state.centres[pairs.first[wall][plate], 1] - y_wall[plate])
    return u


def pair_velocities(state: PackingState, pairs: NeighbourPairs, shear_rate: float, *,
                    where: str = "pair_velocities"):
    """The relative velocities [m/s] of every pair in the affine shear ``u = shear_rate y x``:
    ``(normal, tangential)``, the component along the line of centres (shape ``(P,)``) and
    the rest (``(P, 3)``). A particle pair moves apart by :func:`relative_velocity`; a wall
    pair's particle moves relative to its wall, which moves with the flow at its own plane
    (the module's Walls). What :func:`pair_forces` gives each pair.
    """
    import numpy as np

    if not pairs.n_pairs:
        return np.zeros(0), np.zeros((0, 3))
    normal, tangential = relative_velocity(pairs.separation, shear_rate)
    wall = pairs.is_wall
    if wall.any():
        u = _wall_velocity(state, pairs, wall, shear_rate, where)
        n = pairs.separation[wall] / np.linalg.norm(pairs.separation[wall], axis=1)[:, None]
        normal[wall] = np.einsum("ij,ij->i", u, n)
        tangential[wall] = u - normal[wall][:, None] * n
    return normal, tangential


def oriented_radii(radius_1, radius_2, model: PairResistance):
    """The radii ``(a1, a2)`` [m] of particle pairs as :func:`pair_forces` gives them to
    ``model``: turned round (``a1 <-> a2``) where only ``a1/a2``, not ``a2/a1``, is in the
    model's size-ratio range (``U_par`` and ``|U_perp|`` are the same seen from sphere 2, and
    ``F1 = -F2`` keeps both signs: the module's docstring)."""
    import numpy as np

    a1, a2 = np.asarray(radius_1, dtype=float), np.asarray(radius_2, dtype=float)
    turn = ~model._valid_size_ratio(a2 / a1) & model._valid_size_ratio(a1 / a2)
    return np.where(turn, a2, a1), np.where(turn, a1, a2)


def pair_forces(state: PackingState, model: PairResistance | str, *, shear_rate: float,
                viscosity: float, max_gap: float = DEFAULT_MAX_GAP, walls: str = "exclude",
                wall_model: PairResistance | str = "sphere-wall",
                pairs: NeighbourPairs | None = None) -> PairForces:
    """Lubrication force on every neighbour pair of ``state`` in the affine shear flow.

    .. math::

        \\mathbf F_1 = -6\\pi\\mu a_1 [U_\\parallel X^A_{11} \\hat{\\mathbf n}
        + Y^A_{11} \\mathbf U_\\perp], \\qquad \\mathbf F_2 = -\\mathbf F_1

    Parameters
    ----------
    state : PackingState
        The microstructure (e.g. :func:`solderpaste.packing.microstructure.disperse`).
    model : PairResistance or str
        The resistance model (kind ``resistance``) or its registry name.
    shear_rate : float or str [1/s]
        ``gamma-dot`` of the affine flow ``u = gamma-dot y x``, > 0: a number in 1/s (numpy's
        scalars too) or a string with a unit (``"10 1/s"``).
    viscosity : float or str [Pa s]
        Liquid (flux) viscosity, > 0 (``"0.1 Pa s"``, ``"100 mPa s"`` are converted).
    max_gap : float [1]
        Largest scaled gap ``xi`` of a pair.
    walls : {"exclude", "include"}
        Sphere-wall pairs of a walled box with the plates y = 0 (at rest) and y = W (moving
        at ``shear_rate W``), evaluated with ``wall_model``; the module's Walls says why the
        other four walls have none.
    wall_model : PairResistance or str
        The model of the sphere-wall pairs (``lam = inf``).
    pairs : NeighbourPairs, optional
        Pairs already found (``max_gap`` and ``walls`` are then not used).

    Returns
    -------
    PairForces

    Raises
    ------
    ParameterError
        Non-positive shear rate or viscosity, a pair that touches or overlaps, or a wall pair
        with a wall x = 0 or x = L.

    Warns
    -----
    GapBelowFloorWarning
        Pairs closer than the model's floor (NaN forces unless the model clamps them).
    UndefinedForceWarning
        Pairs above the floor where the model has no value (NaN forces): a truncated
        asymptote beyond where it is a resistance (the thesis' ``ln(1/epsilon)`` past
        ``epsilon = 1``), or a size ratio outside the model's range either way round.
    LubricationRangeWarning
        From the models: pairs beyond an asymptote's declared range.

    Examples
    --------
    >>> from solderpaste.core.relaxation import PackingState
    >>> s = PackingState([1e-5, 1e-5], [[2e-5, 2e-5, 2e-5], [2e-5, 4.1e-5, 2e-5]],
    ...                  [8e-5, 8e-5, 8e-5])
    >>> out = pair_forces(s, "thesis-asymptote", shear_rate=10.0, viscosity=0.1)
    >>> out.normal_velocity.tolist(), round(float(out.force_across[0]) * 1e9, 4)
    ([0.0], 1.5191)
    """
    import numpy as np

    where = "pair_forces"
    rate = _positive(shear_rate, "shear_rate", "1/s", where)
    mu = _positive(viscosity, "viscosity", "Pa s", where)
    model = _load(model, where)
    if pairs is None:
        pairs = neighbour_pairs(state, max_gap=max_gap, walls=walls)
    else:
        max_gap = None
    if np.any(pairs.gap <= 0):
        bad = int(np.flatnonzero(pairs.gap <= 0)[0])
        raise ParameterError(
            f"{where}: the pair ({int(pairs.first[bad])}, {int(pairs.second[bad])}) has a gap "
            f"= {float(pairs.gap[bad])!r} m; {int((pairs.gap <= 0).sum())} of {pairs.n_pairs} "
            "pairs touch or overlap (gap <= 0), which no lubrication film allows: relax the "
            "packing further or disperse it to a lower solid fraction.")
    # A wall moves with the flow at its own plane (the module's Walls), not at rest.
    normal, tangential = pair_velocities(state, pairs, rate, where=where)
    wall = pairs.is_wall
    speed = np.sqrt(np.einsum("ij,ij->i", tangential, tangential))
    along = np.full(pairs.n_pairs, np.nan)
    across = np.full(pairs.n_pairs, np.nan)
    lam = np.full(pairs.n_pairs, np.nan)
    below = np.zeros(pairs.n_pairs, bool)
    models = ((~wall, model), (wall, _load(wall_model, where) if wall.any() else None))
    for mask, m in models:
        if not mask.any():
            continue
        a1, a2, d = pairs.radius_1[mask], pairs.radius_2[mask], pairs.gap[mask]
        if mask is models[0][0]:
            # Turn a pair round where only 1/lam is in the model's range.
            a1, a2 = oriented_radii(a1, a2, m)
        lam[mask] = a2 / a1
        xi = pairs.scaled_gap[mask]
        below[mask] = xi < m.params.get("min_gap", 0.0)
        along[mask] = m.force_along(a1, a2, d, normal[mask], mu, errors="nan")
        across[mask] = m.force_across(a1, a2, d, speed[mask], mu, errors="nan")
    undefined = ~(np.isfinite(along) & np.isfinite(across)) & ~below
    if undefined.any():
        names = " and ".join(sorted({m._owner() for mask, m in models
                                     if m is not None and (mask & undefined).any()}))
        xi_bad = pairs.scaled_gap[undefined]
        gap_advice = (f"a smaller max_gap (now {max_gap:g})" if max_gap is not None
                      else "fewer, closer pairs (a smaller max_gap)")
        warnings.warn(
            f"{where}: {int(undefined.sum())} of {undefined.size} pairs have no force from "
            f"{names} (NaN along at {int(np.isnan(along[undefined]).sum())}, across at "
            f"{int(np.isnan(across[undefined]).sum())}; their scaled gaps "
            f"{float(xi_bad.min()):.3g} ... {float(xi_bad.max()):.3g}): the model is no "
            "positive resistance there (an asymptote beyond its range) or their size ratio is "
            "outside its range either way round. PairForces.defined marks the pairs with both "
            f"forces, and a mean over the pairs must leave these out: choose {gap_advice}, "
            "or a model valid at every gap (e.g. 'jeffrey-onishi').",
            UndefinedForceWarning, stacklevel=2)
    if below.any():
        clamp = model.params.get("below_min_gap") == "clamp"
        warnings.warn(
            f"{where}: {int(below.sum())} of {below.size} pairs are closer than the model's "
            f"floor min_gap (smallest xi = {float(pairs.scaled_gap[below].min()):.3g}); "
            + ("the model evaluates them at the floor (below_min_gap='clamp')" if clamp else
               "their forces are NaN (set the model's below_min_gap='clamp' to evaluate them "
               "at the floor)") + "; PairForces.below_floor marks them.",
            GapBelowFloorWarning, stacklevel=2)
    n_hat = pairs.separation / np.linalg.norm(pairs.separation, axis=1)[:, None] \
        if pairs.n_pairs else np.zeros((0, 3))
    with np.errstate(invalid="ignore", divide="ignore"):
        t_hat = np.where(speed[:, None] > 0, tangential / speed[:, None], 0.0)
    force = -(along[:, None] * n_hat + across[:, None] * t_hat)
    return PairForces(pairs, normal, tangential, along, across, force, below, lam)


def size_class_statistics(values, radius_1, radius_2, second, edges, quantiles):
    """Mean and quantiles of ``values`` per size class of the particles of each pair.

    Each particle pair counts once for each of its two particles (in the class of that
    particle's radius); a wall pair counts for its particle.

    Parameters
    ----------
    values : array_like (P,)
        One value per pair (NaN values are left out).
    radius_1, radius_2 : array_like (P,) [m]
    second : array_like of int (P,)
        Negative for a wall pair.
    edges : array_like (K + 1,) [m]
        Class edges of the radius, increasing; a class is ``[edges[k], edges[k + 1])``.
    quantiles : array_like (Q,) [1]

    Returns
    -------
    count : numpy.ndarray (K,)
    mean : numpy.ndarray (K,)
    quantile : numpy.ndarray (K, Q)
        NaN for an empty class.
    """
    import numpy as np

    values = np.asarray(values, dtype=float)
    particle = second >= 0
    v = np.concatenate([values, values[particle]])
    r = np.concatenate([radius_1, radius_2[particle]])
    cls = np.searchsorted(edges, r, side="right") - 1
    k = len(edges) - 1
    q = np.asarray(quantiles, dtype=float)
    count = np.zeros(k, np.int64)
    mean = np.full(k, np.nan)
    quant = np.full((k, q.size), np.nan)
    for c in range(k):
        sel = v[(cls == c) & np.isfinite(v)]
        count[c] = sel.size
        if sel.size:
            mean[c] = sel.mean()
            quant[c] = np.quantile(sel, q)
    return count, mean, quant
