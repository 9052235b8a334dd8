"""A size distribution from a measured cumulative curve (thesis 5.3.1 A, Figure 5.9).

The thesis represents a measured "probability accumulation function" by linear or polynomial
pieces and draws radii by inverting it (Figure 5.9). Here the curve is interpolated by a
monotone piecewise-cubic (PCHIP, Fritsch–Carlson) or by straight lines, and inverted exactly.

Powder data come in three kinds, all tables of a size against the cumulative percentage
below it:

- **sieve analysis** -- cumulative *mass* % passing each sieve opening (a sieve opening is a
  particle *diameter*);
- **laser diffraction** -- cumulative *volume* % undersize at each channel's diameter;
- **counting** (microscopy, Coulter counter) -- cumulative *number* %.

For one alloy mass and volume fractions are equal, so the first two are **volume-weighted**:
the number density a packing needs is

.. math:: f(r) = \\frac{g(r)\\, r^{-3}}{\\int g(s)\\, s^{-3}\\, ds}, \\qquad g = G',

where ``G`` is the interpolated volume-cumulative curve. Integrals of ``s^m g(s)`` are done
by Gauss–Legendre quadrature on a geometric refinement of each table interval (exact to
rounding for the polynomial pieces of ``g`` times any power of ``s``: moments of orders -0.5 to
63.5 within 6e-16 of the pieces integrated exactly in mpmath, as long as ``s^m`` is no
subnormal float), with ``g`` evaluated about the nearer end of its piece; the sf sums the cells
above ``r``, so that it keeps its digits near ``q = 1``.

References
----------
.. [1] Thesis section 5.3.1 A and Figure 5.9.
.. [2] F. N. Fritsch and R. E. Carlson, Monotone piecewise cubic interpolation, SIAM J.
   Numer. Anal. 17 (1980) 238–246 (``scipy.interpolate.PchipInterpolator``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

from solderpaste.core.distribution import SizeDistribution, WeightedView
from solderpaste.core.errors import ParameterError
from solderpaste.core.parameters import Parameter

__all__ = ["EmpiricalDistribution"]

#: Largest ratio between neighbouring nodes of the quadrature grid inside a table interval.
_GRID_RATIO = 1.02
_NEWTON_STEPS = 40


def _about_right_ends(coefficients, knots):
    """The pieces ``sum_n c_n (s - x_i)^n`` of a piecewise polynomial (``coefficients`` as
    :class:`scipy.interpolate.PPoly` holds them, highest power first) re-expanded about each
    piece's right end, ``sum_l b_l (s - x_{i+1})^l``, in exact rational arithmetic and then
    rounded (the same polynomial, to an ulp of each coefficient)."""
    import numpy as np
    from fractions import Fraction

    degree = coefficients.shape[0] - 1
    out = np.empty(coefficients.shape)
    for i in range(coefficients.shape[1]):
        a = [Fraction(float(v)) for v in coefficients[::-1, i]]  # lowest power first
        h = Fraction(float(knots[i + 1])) - Fraction(float(knots[i]))
        for l in range(degree + 1):
            b = sum((a[n] * math.comb(n, l) * h ** (n - l) for n in range(l, degree + 1)),
                    Fraction(0))
            out[degree - l, i] = float(b)
    return out


class EmpiricalDistribution(SizeDistribution):
    """A measured cumulative size curve, interpolated monotonically.

    Parameters
    ----------
    sizes : list of float [m]
        The sizes of the table's rows, strictly increasing: diameters or radii (``size``).
        Engineering strings such as ``"20 um"`` are accepted.
    passing : list of float [percent]
        Cumulative percentage at or below each size, non-decreasing from exactly 0 (the first
        row: the size below which nothing passes) to exactly 100 (the last row).
    size : {"diameter", "radius"}
        What ``sizes`` measure; sieve openings and laser-diffraction channels are diameters
        (the default).
    weighting : {"volume", "number"}
        What ``passing`` counts: volume (= mass) for sieve analysis and laser diffraction (the
        default), number for particle counts. A volume table is converted to the number
        distribution of radii that every other method describes; :meth:`volume_weighted`
        gives the table back.
    interpolation : {"pchip", "linear"}
        Monotone cubic (smooth density) or straight lines (a piecewise constant density).

    Raises
    ------
    ParameterError
        For a table whose sizes do not increase, whose percentages fall, leave [0, 100] or do
        not start at 0 and end at 100 -- naming the row.

    Examples
    --------
    A type-4 powder by laser diffraction (cumulative volume % undersize against diameter):

    >>> from solderpaste.distributions.empirical import EmpiricalDistribution
    >>> d = EmpiricalDistribution(sizes=[15e-6, 20e-6, 25e-6, 30e-6, 38e-6, 45e-6],
    ...                           passing=[0, 5, 30, 65, 97, 100])
    >>> round(d.volume_weighted().cdf(12.5e-6), 12)   # radius 12.5 um = diameter 25 um
    0.3
    >>> d.powder_type().type
    4
    """

    name: ClassVar[str] = "empirical"
    summary: ClassVar[str] = "A measured cumulative curve: sieve, laser diffraction or count"
    references: ClassVar[tuple[str, ...]] = ("Thesis 5.3.1 A, Figure 5.9",)
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("sizes", None, "m", "the table's sizes (diameters or radii, see size), "
                  "strictly increasing", kind="floats"),
        Parameter("passing", None, "percent", "cumulative percentage at or below each size, "
                  "from 0 to 100", kind="floats"),
        Parameter("size", "diameter", "", "what the sizes measure", kind="str",
                  choices=("diameter", "radius")),
        Parameter("weighting", "volume", "", "what the percentages count: volume (= mass: "
                  "sieve, laser diffraction) or number (counting)", kind="str",
                  choices=("volume", "number")),
        Parameter("interpolation", "pchip", "", "monotone cubic or linear interpolation of "
                  "the cumulative curve", kind="str", choices=("pchip", "linear")),
    )

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_classes(cls, edges: Sequence[Any], amounts: Sequence[float], *,
                     size: str = "diameter", weighting: str = "volume",
                     interpolation: str = "pchip") -> EmpiricalDistribution:
        """From amounts per size class: the masses retained on a stack of sieves, or the
        percentages in the channels of a laser-diffraction report.

        Parameters
        ----------
        edges : list of float [m]
            The class boundaries, increasing, one more than ``amounts``: for a sieve stack the
            openings from the finest (with the pan's lower size first, e.g. the smallest
            particle seen) to the coarsest that retained nothing.
        amounts : list of float [any unit]
            The amount in each class ``[edges[i], edges[i+1]]`` (any unit: grams, %), >= 0;
            only their ratios to the total are used.
        size : {"diameter", "radius"}
            What ``edges`` measure (sieve openings are diameters, the default).
        weighting : {"volume", "number"}
            What ``amounts`` count: volume (= mass, the default) or number.
        interpolation : {"pchip", "linear"}
            How the cumulative curve is interpolated between the edges, as for the class.

        Returns
        -------
        EmpiricalDistribution
        """
        import numpy as np

        amounts = np.asarray(amounts, dtype=float)
        if len(edges) != amounts.size + 1:
            raise ParameterError(f"{cls._owner()}.from_classes: {len(edges)} edges for "
                                 f"{amounts.size} classes; give one edge more than classes.")
        bad = np.flatnonzero(~(np.isfinite(amounts) & (amounts >= 0)))
        if bad.size:
            i = int(bad[0])
            raise ParameterError(f"{cls._owner()}.from_classes: class {i} has amount "
                                 f"{amounts[i]!r}; amounts must be finite and >= 0.")
        total = amounts.sum()
        if total <= 0:
            raise ParameterError(f"{cls._owner()}.from_classes: the amounts sum to 0.")
        passing = np.concatenate([[0.0], 100.0 * np.cumsum(amounts) / total])
        passing[-1] = 100.0
        return cls(sizes=list(edges), passing=passing.tolist(), size=size,
                   weighting=weighting, interpolation=interpolation)

    def _check_parameters(self) -> None:
        import numpy as np

        sizes = np.asarray(self.sizes, dtype=float)
        passing = np.asarray(self.passing, dtype=float)
        owner = self._owner()
        unit = "m"
        if sizes.size != passing.size:
            raise ParameterError(f"{owner}: sizes has {sizes.size} rows but passing has "
                                 f"{passing.size}; give one percentage per size.")
        if sizes.size < 2:
            raise ParameterError(f"{owner}: the table has {sizes.size} row; it needs at least "
                                 "two (0 % and 100 %).")

        def row(i: int) -> str:
            return f"row {i} (size {sizes[i]:g} {unit}, passing {passing[i]:g} %)"

        for i in range(sizes.size):
            if sizes[i] < 0:
                raise ParameterError(f"{owner}: parameter 'sizes': {row(i)} has a negative "
                                     "size.")
            if not 0.0 <= passing[i] <= 100.0:
                raise ParameterError(f"{owner}: parameter 'passing': {row(i)} is outside "
                                     "[0, 100] %.")
            if i and sizes[i] <= sizes[i - 1]:
                raise ParameterError(f"{owner}: parameter 'sizes': {row(i)} is not larger than "
                                     f"{row(i - 1)}; sizes must increase strictly.")
            if i and passing[i] < passing[i - 1]:
                raise ParameterError(f"{owner}: parameter 'passing': {row(i)} is below "
                                     f"{row(i - 1)}; a cumulative curve cannot fall (is the "
                                     "table in % retained rather than % passing?).")
        if passing[0] != 0.0:
            raise ParameterError(f"{owner}: parameter 'passing': {row(0)} must be 0 %; add a "
                                 "first row with the size below which nothing passes.")
        if passing[-1] != 100.0:
            hint = ("add a last row with the size everything passes." if passing[-1] > 1.0
                    else "is the table in fractions rather than percent? Then multiply it "
                    "by 100 (1 -> 100 %); otherwise add a last row with the size everything "
                    "passes.")
            raise ParameterError(f"{owner}: parameter 'passing': {row(sizes.size - 1)} must "
                                 f"be 100 %; {hint}")
        # The support: from the last 0 % row to the first 100 % row.
        first = int(np.flatnonzero(passing == 0.0)[-1])
        last = int(np.flatnonzero(passing == 100.0)[0])
        factor = 0.5 if self.size == "diameter" else 1.0
        knots = sizes[first:last + 1] * factor
        cumulative = passing[first:last + 1] / 100.0
        if self.weighting == "volume" and knots[0] <= 0.0:
            raise ParameterError(f"{owner}: parameter 'sizes': {row(first)} is 0, but a "
                                 "volume-weighted table needs a smallest size > 0 (the number "
                                 "of particles below it would be infinite).")
        object.__setattr__(self, "_knots", knots)
        object.__setattr__(self, "_cum", cumulative)

    # -- the interpolated table --------------------------------------------------------------
    def _tables(self) -> dict[str, Any]:
        cache = self._moment_cache()
        if "tables" in cache:
            return cache["tables"]
        import numpy as np
        from scipy import interpolate

        x, y = self._knots, self._cum
        if self.interpolation == "pchip":
            curve = interpolate.PchipInterpolator(x, y, extrapolate=False)
        else:
            slopes = np.diff(y) / np.diff(x)
            curve = interpolate.PPoly(np.vstack([slopes, y[:-1]]), x, extrapolate=False)
        density = curve.derivative()
        # A geometric refinement of each interval: Gauss-Legendre on pieces whose ends differ by
        # at most 2 % integrates s^m (quadratic) to rounding, for any real m -- 16 points for
        # the whole cells, 4 for the part of a cell up to r (error ~ 0.01^8 of the cell).
        grid = [x[:1]]
        for a, b in zip(x[:-1], x[1:]):
            pieces = max(4, math.ceil(math.log(b / a) / math.log(_GRID_RATIO))) if a > 0 else 64
            if a > 0:
                grid.append(np.geomspace(a, b, pieces + 1)[1:])
            else:
                grid.append(np.linspace(a, b, pieces + 1)[1:])
        grid = np.concatenate(grid)
        grid[-1] = x[-1]
        nodes16, weights16 = np.polynomial.legendre.leggauss(16)
        nodes4, weights4 = np.polynomial.legendre.leggauss(4)
        tables = {"curve": curve, "density": density, "grid": grid,
                  "right": _about_right_ends(density.c, x),
                  "gl16": (nodes16, weights16), "gl4": (nodes4, weights4), "cumulative": {}}
        cache["tables"] = tables
        return tables

    def _table_density(self, s, top=None, below=None, piece=None):
        """``g(s) = G'(s)`` [1/m]: the density of the table's own weighting, from each
        piece's polynomial about its nearer end: about the left end alone it cancels near the
        right one where ``g`` falls to 0 there (``1e-11`` absolute, all of ``g`` an ulp before
        the table's last size, and the sf near ``q = 1`` with it). Quadrature passes its
        nodes as ``s = top - below`` and the ``piece`` they lie in: the offsets from the
        piece's ends, ``(top - x_i) - below``, then keep their digits where the cell is tiny
        (``s`` itself is rounded to an ulp of the radius: 6e-12 of a cell of 5e-10 m)."""
        import numpy as np

        tables = self._tables()
        x = self._knots
        s = np.asarray(s, dtype=float)
        if top is None:
            top, below = s, np.zeros(s.shape)
        if piece is None:
            piece = np.searchsorted(x, s, side="right") - 1
        i = np.clip(piece, 0, x.size - 2)
        left_offset = (top - x[i]) - below
        right_offset = (top - x[i + 1]) - below
        right = -right_offset < left_offset
        offset = np.where(right, right_offset, left_offset)
        g = np.zeros(s.shape)
        for row_left, row_right in zip(tables["density"].c, tables["right"]):
            # Horner, highest power first
            g = g * offset + np.where(right, row_right[i], row_left[i])
        inside = (s >= x[0]) & (s <= x[-1])
        return np.where(inside, np.clip(g, 0.0, None), 0.0)

    def _gauss(self, m: float, a, b, rule: str):
        import numpy as np

        nodes, weights = self._tables()[rule]
        half = 0.5 * (b - a)
        # the nodes as offsets below b (see _table_density), in the piece of the cell's middle
        below = half[..., None] * (1.0 - nodes)
        top = np.broadcast_to(np.asarray(b, dtype=float)[..., None], below.shape)
        s = top - below
        piece = np.searchsorted(self._knots, 0.5 * (b + a), side="right") - 1
        piece = np.broadcast_to(np.asarray(piece)[..., None], below.shape)
        with np.errstate(divide="ignore", invalid="ignore"):
            vals = np.where(s > 0, s ** m, 0.0) * self._table_density(s, top, below, piece)
        return half * (vals @ weights)

    def _grid_integral(self, m: float):
        """``∫_{x0}^{g_j} s^m g(s) ds`` at every grid node ``g_j``."""
        tables = self._tables()
        cum = tables["cumulative"]
        if m not in cum:
            import numpy as np

            grid = tables["grid"]
            pieces = self._gauss(m, grid[:-1], grid[1:], "gl16")
            cum[m] = np.concatenate([[0.0], np.cumsum(pieces)])
        return cum[m]

    def _integral(self, m: float, r):
        """``J_m(r) = ∫_{x0}^r s^m g(s) ds`` for radii ``x0 <= r <= x_end``."""
        import numpy as np

        grid = self._tables()["grid"]
        r = np.asarray(r, dtype=float)
        j = np.clip(np.searchsorted(grid, r, side="right") - 1, 0, grid.size - 2)
        return self._grid_integral(m)[j] + self._gauss(m, grid[j], r, "gl4")

    def _upper_integral(self, m: float, r):
        """``∫_r^{x_end} s^m g(s) ds`` for radii ``x0 <= r <= x_end``, from the grid's cells
        above ``r`` summed from the top (not the whole integral minus :meth:`_integral`,
        which loses the upper tail's digits)."""
        import numpy as np

        tables = self._tables()
        grid = tables["grid"]
        upper = tables.setdefault("upper", {})
        if m not in upper:
            pieces = self._gauss(m, grid[:-1], grid[1:], "gl16")  # (not cumulative's diff)
            upper[m] = np.concatenate([np.cumsum(pieces[::-1])[::-1], [0.0]])
        r = np.asarray(r, dtype=float)
        j = np.clip(np.searchsorted(grid, r, side="right") - 1, 0, grid.size - 2)
        return upper[m][j + 1] + self._gauss(m, r, grid[j + 1], "gl4")

    @property
    def _shift(self) -> float:
        """The power of ``r`` that turns the table's density into the number density."""
        return -3.0 if self.weighting == "volume" else 0.0

    @property
    def _normaliser(self) -> float:
        cache = self._moment_cache()
        if "normaliser" not in cache:
            cache["normaliser"] = (1.0 if self.weighting == "number" else
                                   float(self._grid_integral(-3.0)[-1]))
        return cache["normaliser"]

    # -- kernels -----------------------------------------------------------------------------
    def _support(self):
        return float(self._knots[0]), float(self._knots[-1])

    def _breakpoints(self):
        return tuple(float(x) for x in self._knots)

    def _pdf(self, r):
        import numpy as np

        g = self._table_density(r)
        if self.weighting == "number":
            return g
        return g * np.asarray(r, dtype=float) ** -3.0 / self._normaliser

    def _cdf(self, r):
        import numpy as np

        if self.weighting == "number":
            return np.nan_to_num(self._tables()["curve"](r), nan=1.0)
        return self._integral(-3.0, r) / self._normaliser

    def _sf(self, r):
        if self.weighting == "number":
            return self._table_sf(r)
        return self._upper_integral(-3.0, r) / self._normaliser

    def _table_sf(self, r):
        """``1 - G(r)`` of a table of its own weighting: ``1 - G`` at the knot above ``r``
        (exact for levels from 1/2 up: a quantile at a table's level, on a flat step, is the
        step's start as from the cdf) plus ``∫_r^{knot} g(s) ds`` from the grid's cells up
        to that knot (not ``1 - G(r)``, which loses the upper tail's digits)."""
        import numpy as np

        tables = self._tables()
        grid, x = tables["grid"], self._knots
        if "within" not in tables:
            pieces = self._gauss(0.0, grid[:-1], grid[1:], "gl16")
            knot = np.searchsorted(x, 0.5 * (grid[:-1] + grid[1:]), side="right") - 1
            within = np.zeros(grid.size)
            for c in range(pieces.size - 1, -1, -1):  # summed from the top of each piece
                same = c + 1 < pieces.size and knot[c + 1] == knot[c]
                within[c] = pieces[c] + (within[c + 1] if same else 0.0)
            tables["within"] = within
        r = np.asarray(r, dtype=float)
        j = np.clip(np.searchsorted(grid, r, side="right") - 1, 0, grid.size - 2)
        i = np.clip(np.searchsorted(x, r, side="right") - 1, 0, x.size - 2)
        # the cells above r's cell up to r's knot above, and r's cell from r on
        above = np.where(grid[j + 1] < x[i + 1], tables["within"][j + 1], 0.0)
        return (1.0 - self._cum[i + 1]) + (above + self._gauss(0.0, r, grid[j + 1], "gl4"))

    def _partial_moment(self, k, r):
        return self._integral(k + self._shift, r) / self._normaliser

    def _upper_partial_moment(self, k, r):
        return self._upper_integral(k + self._shift, r) / self._normaliser

    def _moment(self, k: float) -> float:
        return float(self._grid_integral(k + self._shift)[-1]) / self._normaliser

    def _ppf(self, q):
        """Invert the cdf: the grid cell that holds ``q``, then safeguarded Newton steps; above
        the median the sf at ``1 - q`` (exact there), so that ``q`` near 1 keeps its tail."""
        import numpy as np

        q = np.asarray(q, dtype=float)
        upper = q > 0.5
        out = np.empty(q.shape)
        if (~upper).any():
            out[~upper] = self._newton_quantile(q[~upper], upper=False)
        if upper.any():
            out[upper] = self._newton_quantile(1.0 - q[upper], upper=True)
        return out

    def _isf(self, p):
        import numpy as np

        p = np.asarray(p, dtype=float)
        lower = p >= 0.5
        out = np.empty(p.shape)
        if lower.any():
            out[lower] = self._newton_quantile(1.0 - p[lower], upper=False)
        if (~lower).any():
            out[~lower] = self._newton_quantile(p[~lower], upper=True)
        return out

    def _newton_quantile(self, q, *, upper: bool):
        """The smallest radius with ``F(r) >= q`` (``upper``: with ``S(r) <= q``): the grid
        cell that holds it, then safeguarded Newton steps."""
        import numpy as np

        grid = self._tables()["grid"]
        if upper:
            # the sf at the nodes, from the cells above: negated, it increases as the cdf
            sign = -1.0
            cell = -self._sf(grid[:-1])
            cell = np.concatenate([cell, [0.0]])
            value = self._sf
        else:
            sign = 1.0
            if self.weighting == "number":
                cell = np.nan_to_num(self._tables()["curve"](grid), nan=1.0)
            else:
                cell = self._grid_integral(-3.0) / self._normaliser
            value = self._cdf
        target = sign * q
        cell = np.maximum.accumulate(cell)
        j = np.clip(np.searchsorted(cell, target, side="left") - 1, 0, grid.size - 2)
        lo, hi = grid[j].copy(), grid[j + 1].copy()
        f_lo, f_hi = cell[j], cell[j + 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(f_hi > f_lo, lo + (target - f_lo) / (f_hi - f_lo) * (hi - lo), hi)
        x = np.clip(x, lo, hi)
        # Newton from the linear guess inside a 2 % cell converges in a few steps; only the
        # radii not yet converged are iterated on.
        active = np.flatnonzero(f_hi > f_lo)
        tol = 4 * np.finfo(float).eps
        for _ in range(_NEWTON_STEPS):
            if not active.size:
                break
            xa, qa = x[active], target[active]
            fx = sign * value(xa)
            below = fx < qa
            lo[active] = np.where(below, xa, lo[active])
            hi[active] = np.where(below, hi[active], xa)
            dens = self._pdf(xa)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = xa - (fx - qa) / dens  # (sign S)' = f: the same step
            la, ha = lo[active], hi[active]
            nxt = np.where((dens > 0) & (step >= la) & (step <= ha), step, 0.5 * (la + ha))
            exact = fx == qa
            # F(xa) = q exactly: xa is the quantile (the smallest r with F(r) >= q inside
            # this cell, where F increases); stepping on would leave it, e.g. into the flat
            # step that starts there.
            nxt = np.where(exact, xa, nxt)
            x[active] = nxt
            done = (np.abs(nxt - xa) <= tol * np.abs(xa)) | (ha - la <= tol * ha) | exact
            active = active[~done]
        return x

    def _central_radius(self) -> float:
        return float(self._knots[len(self._knots) // 2])

    def _volume_weighted(self):
        if self.weighting == "volume":
            # The table itself, read as a distribution of its own weighting: exact.
            equivalent = EmpiricalDistribution(sizes=list(self._knots),
                                               passing=list(100.0 * self._cum),
                                               size="radius", weighting="number",
                                               interpolation=self.interpolation)
            return WeightedView(self, 3.0, equivalent=equivalent)
        return WeightedView(self, 3.0)

    # -- the table ---------------------------------------------------------------------------
    @property
    def table_radii(self):
        """The table's sizes inside the support, as radii [m]."""
        return self._knots.copy()

    @property
    def table_cumulative(self):
        """The table's cumulative fractions [1] at :attr:`table_radii`."""
        return self._cum.copy()
