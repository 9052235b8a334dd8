"""Composite size distributions: the two-size (bimodal) powder and mixtures of components.

All sizes are particle **radii** [m].

References
----------
.. [1] Thesis Appendix 1, subroutine GENERATE, flag 4: a particle is small with probability
   ``ns/n``; the small radius is ``n ra / (ns ra + n - ns)`` and the large ``n / (ns ra + n -
   ns)``, so the mean radius is 1 and ``ra = rs/rl`` is the size ratio.
.. [2] Thesis section 6.1.3 and Figure 6.10: 2 400 particles of N(23, 2²) µm with 600 of
   N(42, 2²) µm. These are *diameters*: the section speaks of the 20–45 µm window of particle
   size for fine-pitch printing, a largest particle of about 49 µm and a smallest of 15 µm —
   i.e. radii N(11.5, 1²) µm and N(21, 1²) µm.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

from solderpaste.core.distribution import SizeDistribution, WeightedView, radius_power
from solderpaste.core.errors import ParameterError
from solderpaste.core.parameters import Parameter

__all__ = ["BimodalDistribution", "MixtureDistribution", "ComponentsParameter"]


class BimodalDistribution(SizeDistribution):
    """A powder of two sizes: small spheres of radius ``r_s`` and large ones of ``r_l``.

    Appendix 1's flag 4: each particle is independently small with probability
    ``number_fraction`` ``f``; the size ratio is ``size_ratio = r_s / r_l``. By default
    ``radius`` is the number-mean radius (Appendix 1 normalises it to 1):

    .. math::

        r_l = \\frac{\\bar r}{f\\,\\rho + 1 - f}, \\qquad r_s = \\rho\\, r_l,
        \\qquad \\rho = r_s / r_l ;

    with ``radius_of = "large"`` it is ``r_l`` itself. The density is two Dirac deltas
    (:meth:`atoms`). For exact particle counts use ``mixture`` with two ``equal`` components
    and ``count``.

    Parameters
    ----------
    radius : float [m]
        The mean radius (default) or the large radius, see ``radius_of`` (default 1).
    size_ratio : float [1]
        ``r_s / r_l`` in (0, 1] (default 0.5).
    number_fraction : float [1]
        Fraction of the particles that are small, in [0, 1] (default 0.5; Appendix 1's
        ``ns / n``).
    radius_of : {"mean", "large"}
        What ``radius`` is.

    Examples
    --------
    >>> from solderpaste.distributions.composite import BimodalDistribution
    >>> d = BimodalDistribution(radius=1.0, size_ratio=0.5, number_fraction=0.5)
    >>> d.small_radius, d.large_radius, d.mean
    (0.6666666666666666, 1.3333333333333333, 1.0)
    """

    name: ClassVar[str] = "bimodal"
    summary: ClassVar[str] = "Two sizes by size ratio and number fraction (Appendix 1, flag 4)"
    references: ClassVar[tuple[str, ...]] = ("Thesis Appendix 1, subroutine GENERATE, flag 4",)
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("radius", 1.0, "m", "number-mean radius (or the large radius, see "
                  "radius_of)", low=0.0, low_inclusive=False),
        Parameter("size_ratio", 0.5, "1", "radius of the small over the large particles",
                  low=0.0, high=1.0, low_inclusive=False),
        Parameter("number_fraction", 0.5, "1", "fraction of the particles that are small",
                  low=0.0, high=1.0),
        Parameter("radius_of", "mean", "", "what radius is: the number-mean radius or the "
                  "large particles' radius", kind="str", choices=("mean", "large")),
    )

    def _check_parameters(self) -> None:
        f, rho = self.number_fraction, self.size_ratio
        if self.radius_of == "mean":
            # (1 - f) apart: f rho + 1 - f would lose a small f rho to rounding, down to 0
            large = self.radius / (f * rho + (1.0 - f))
        else:
            large = self.radius
        small = rho * large
        if not (math.isfinite(large) and small > 0.0):
            raise ParameterError(
                f"{self._owner()}: parameters radius = {self.radius!r}, size_ratio = {rho!r} "
                f"and number_fraction = {f!r} give a large radius of {large!r} m and a small "
                f"one of {small!r} m; both must be finite and positive: give a size_ratio "
                "nearer 1, or a radius nearer the particles' sizes.")
        object.__setattr__(self, "_large", large)
        object.__setattr__(self, "_small", small)

    @property
    def small_radius(self) -> float:
        """``r_s`` [m]."""
        return self._small

    @property
    def large_radius(self) -> float:
        """``r_l`` [m]."""
        return self._large

    def _atoms(self):
        import numpy as np

        f = self.number_fraction
        if self._small == self._large:
            return np.array([self._large]), np.array([1.0])
        radii = [r for r, p in ((self._small, f), (self._large, 1.0 - f)) if p > 0.0]
        probs = [p for p in (f, 1.0 - f) if p > 0.0]
        return np.array(radii), np.array(probs)

    def _support(self):
        radii, _ = self._atoms()
        return float(radii[0]), float(radii[-1])

    def _has_density(self) -> bool:
        return False

    def _pdf(self, r):
        import numpy as np

        radii, _ = self._atoms()
        return np.where(np.isin(r, radii), np.inf, 0.0)

    def _cdf(self, r):  # only reached for small <= r < large: the small ones
        import numpy as np

        return np.full(np.shape(r), self.number_fraction)

    def _sf(self, r):
        import numpy as np

        return np.full(np.shape(r), 1.0 - self.number_fraction)

    def _ppf(self, q):
        import numpy as np

        low, high = self._support()
        return np.where(q <= self.number_fraction, low, high)

    def _isf(self, p):
        import numpy as np

        low, high = self._support()
        return np.where(p >= 1.0 - self.number_fraction, low, high)

    def _moment(self, k: float) -> float:
        radii, probs = self._atoms()
        return float(sum(p * radius_power(r, k) for r, p in zip(radii, probs)))

    def _partial_moment(self, k, r):
        import numpy as np

        radii, probs = self._atoms()
        out = np.zeros(np.shape(r))
        for radius, p in zip(radii, probs):
            out = out + np.where(r >= radius, p * radius_power(radius, k), 0.0)
        return out

    @property
    def variance(self) -> float:
        w = self.number_fraction * (1.0 - self.number_fraction)
        if w == 0.0:  # one size only (a float ** would raise OverflowError for a huge gap)
            return 0.0
        s = math.sqrt(w) * (self._large - self._small)
        return s * s  # inf, not an error, beyond the floats

    def _sample(self, n, rng):
        import numpy as np

        # Appendix 1: rb = random(); small if rb < ro.
        return np.where(rng.random(n) < self.number_fraction, self._small, self._large)

    def _central_radius(self) -> float:
        return self._large

    def _volume_weighted(self):
        f, rho = self.number_fraction, self.size_ratio
        small_volume = f * rho ** 3  # per particle, in units of a large one's
        large_volume = 1.0 - f
        # All small (f = 1) even where rho^3 underflows; rounded into [0, 1].
        f_v = 1.0 if large_volume == 0.0 else \
            min(1.0, small_volume / (small_volume + large_volume))
        equivalent = BimodalDistribution(radius=self._large, size_ratio=rho,
                                         number_fraction=f_v, radius_of="large")
        return WeightedView(self, 3.0, equivalent=equivalent)


class ComponentsParameter(Parameter):
    """The ``components`` of a mixture: a list of tables, each a registered distribution.

    Each component is ``{name = "<distribution>", weight = w}`` or ``{name = ..., count =
    n}`` (all components weighted or all counted), with the component's own parameters
    either inline or under ``params = {...}``, and an optional ``label``. In Python a
    component may also be ``{"distribution": <SizeDistribution>, "weight": w}``.

    A ``weight`` is the component's share of the **particles** (number fraction, normalised
    over the components) unless the mixture's ``weighting = "volume"``, when it is its share
    of the powder's **volume** (= mass for one alloy: a blend by mass); a ``count`` is a
    number of particles.
    """

    def allowed(self) -> str:
        return ("a non-empty list of tables {name = '<distribution>', weight = <w >= 0> or "
                "count = <integer >= 0>, <the distribution's parameters> or params = {...}, "
                "label = '<optional>'}, all weighted or all counted, with a positive total; a "
                "weight is the component's share of the particles (number fraction), or of "
                "the volume (= mass) with the mixture's weighting = 'volume'")

    def validate(self, value: Any, owner: str) -> Any:
        if isinstance(value, Mapping) or isinstance(value, (str, bytes)) or \
                not isinstance(value, Sequence):
            self._fail(value, owner)
        if len(value) == 0:
            raise ParameterError(f"{owner}: parameter 'components' is an empty list; a mixture "
                                 "needs at least one component, e.g. [{name = 'normal', "
                                 "weight = 1, mean = 1.0, std = 0.1}].")
        out = [self._component(i, item, owner) for i, item in enumerate(value)]
        modes = {("count" if "count" in c else "weight") for c in out}
        if len(modes) > 1:
            raise ParameterError(f"{owner}: parameter 'components' mixes weight and count; give "
                                 "every component a weight, or every component a count.")
        key = modes.pop()
        if sum(c[key] for c in out) <= 0:
            raise ParameterError(f"{owner}: parameter 'components' has total {key} 0; at least "
                                 f"one component needs a positive {key}.")
        return tuple(out)

    def _component(self, i: int, item: Any, owner: str) -> dict[str, Any]:
        where = f"{owner}: parameter 'components' entry {i}"
        if not isinstance(item, Mapping):
            raise ParameterError(f"{where} = {item!r} is not allowed; each component is a table "
                                 "{name = '<distribution>', weight = ... or count = ..., ...}.")
        item = dict(item)
        if ("weight" in item) == ("count" in item):
            got = sorted(k for k in ("weight", "count") if k in item) or "none"
            raise ParameterError(f"{where}: give exactly one of weight or count (got {got}).")
        out: dict[str, Any] = {}
        if "weight" in item:
            w = item.pop("weight")
            if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) \
                    or w < 0:
                raise ParameterError(f"{where}: weight = {w!r} is not allowed; it must be a "
                                     "finite number >= 0.")
            out["weight"] = float(w)
        else:
            c = item.pop("count")
            if isinstance(c, float) and c.is_integer():
                c = int(c)
            if isinstance(c, bool) or not isinstance(c, int) or c < 0:
                raise ParameterError(f"{where}: count = {c!r} is not allowed; it must be an "
                                     "integer >= 0.")
            out["count"] = int(c)
        label = item.pop("label", None)
        if label is not None and not isinstance(label, str):
            raise ParameterError(f"{where}: label = {label!r} must be a string.")
        instance = item.pop("distribution", None)
        if instance is not None:
            if not isinstance(instance, SizeDistribution) or not instance.name:
                raise ParameterError(f"{where}: distribution = {instance!r} is not a registered "
                                     "SizeDistribution.")
            if item:
                raise ParameterError(f"{where}: give a distribution object or a name with "
                                     f"parameters, not both (also got {sorted(item)}).")
            name, params = instance.name, dict(instance.params)
        else:
            if "name" not in item:
                raise ParameterError(f"{where} has no name; name the distribution, e.g. "
                                     "name = 'normal'.")
            name = item.pop("name")
            params = dict(item.pop("params", {}) or {})
            twice = sorted(set(params) & set(item))
            if twice:
                raise ParameterError(f"{where}: {twice[0]!r} is given both inline and under "
                                     "params; give it once.")
            params.update(item)
        from solderpaste.core.registry import get_registry

        try:
            model = get_registry().load("distribution", name, **params)
        except ParameterError as exc:
            raise ParameterError(f"{where}: {exc}") from exc
        except Exception as exc:  # an unknown name is a PluginError: say where it was
            raise ParameterError(f"{where}: {exc}") from exc
        out["name"] = name
        out["params"] = dict(model.params)
        if label is not None:
            out["label"] = label
        return out


class MixtureDistribution(SizeDistribution):
    """A mixture of components of any kind, by weight (number or mass fraction) or count.

    .. math:: f(r) = \\sum_i w_i f_i(r), \\qquad \\sum_i w_i = 1,

    with ``w_i`` the number fraction of component ``i``: a ``weight`` normalised (the default
    ``weighting = "number"``), or ``count_i / sum(count)``. A blend by mass (volume, for one
    alloy) gives each component's mass share ``m_i`` as its ``weight`` with ``weighting =
    "volume"``; its number fraction is then

    .. math:: w_i = \\frac{m_i / E_i[R^3]}{\\sum_j m_j / E_j[R^3]} ,

    so that component ``i`` holds the share ``m_i / sum(m)`` of the powder's volume
    (:attr:`volume_fractions`). With counts, :meth:`sample` draws exactly ``count_i`` particles
    of each component when ``n`` equals the total (and the largest-remainder apportionment of
    ``n`` otherwise), in random order; with weights, the component of each particle is drawn
    (multinomial counts).

    Parameters
    ----------
    components : list of tables
        ``[{name = "normal", count = 2400, mean = "11.5 um", std = "1 um"}, {name = "normal",
        count = 600, mean = "21 um", std = "1 um"}]`` -- the thesis' 6.1.3 powder (its 23 and
        42 µm are diameters). Each component's parameters may be inline or under
        ``params = {...}``; ``label`` names it in studies.
    weighting : {"number", "volume"}
        What a component's ``weight`` is a share of: the particles (the default) or the
        powder's volume (= mass, e.g. a 70/30 blend by mass). Not for a ``count``, which is
        a number of particles.

    Examples
    --------
    >>> from solderpaste.distributions.composite import MixtureDistribution
    >>> d = MixtureDistribution(components=[
    ...     {"name": "normal", "count": 2400, "mean": 11.5e-6, "std": 1e-6},
    ...     {"name": "normal", "count": 600, "mean": 21e-6, "std": 1e-6}])
    >>> round(d.mean * 1e6, 6)
    13.4

    A 70/30 blend by mass of a coarse and a fine powder: the fine one is 30 % of the mass but
    most of the particles:

    >>> blend = MixtureDistribution(weighting="volume", components=[
    ...     {"name": "normal", "weight": 0.7, "mean": 14.5e-6, "std": 1.5e-6},
    ...     {"name": "normal", "weight": 0.3, "mean": 5e-6, "std": 1e-6}])
    >>> [round(m, 12) for m in blend.volume_fractions], round(blend.weights[1], 4)
    ([0.7, 0.3], 0.9059)
    """

    name: ClassVar[str] = "mixture"
    summary: ClassVar[str] = "Weighted or counted components of any kind"
    references: ClassVar[tuple[str, ...]] = ("Thesis 6.1.3, Figure 6.10",)
    parameters: ClassVar[tuple[Parameter, ...]] = (
        ComponentsParameter("components", None, "", "the components: registered distributions "
                            "with a weight or a count each", kind="strs"),
        Parameter("weighting", "number", "", "what a component's weight is a share of: the "
                  "particles (number) or the volume (= mass: a blend by mass)", kind="str",
                  choices=("number", "volume")),
    )

    def _check_parameters(self) -> None:
        from solderpaste.core.registry import get_registry

        reg = get_registry()
        comps = self.components
        models = tuple(reg.load("distribution", c["name"], **c["params"]) for c in comps)
        counted = "count" in comps[0]
        raw = [float(c["count"] if counted else c["weight"]) for c in comps]
        if self.weighting == "volume":
            if counted:
                raise ParameterError(
                    f"{self._owner()}: parameter weighting = 'volume' is not allowed with "
                    "counts (a count is a number of particles); give each component a weight "
                    "(its share of the mass), or use weighting = 'number'.")
            raw = [self._per_particle(i, m, models[i]) for i, m in enumerate(raw)]
        total = sum(raw)
        object.__setattr__(self, "_models", models)
        object.__setattr__(self, "_weights", tuple(x / total for x in raw))
        object.__setattr__(self, "_counts", tuple(int(c["count"]) for c in comps)
                           if counted else None)
        object.__setattr__(self, "_active", tuple(i for i, x in enumerate(raw) if x > 0))

    def _per_particle(self, i: int, mass: float, model: SizeDistribution) -> float:
        """A mass share ``m_i`` as an (unnormalised) number share ``m_i / E_i[R^3]``."""
        if mass == 0.0:
            return 0.0
        volume = model.moment(3)
        if not (volume > 0.0 and math.isfinite(volume)):
            raise ParameterError(
                f"{self._owner()}: parameter weighting = 'volume' is not possible here: "
                f"component {i} has E[R^3] = {volume!r} m^3, not finite and positive, so its "
                "mass share cannot be turned into a number share; give the weights by number "
                "(weighting = 'number').")
        share = mass / volume
        if not (share > 0.0 and math.isfinite(share)):
            raise ParameterError(
                f"{self._owner()}: parameter weighting = 'volume' is not possible here: "
                f"component {i}'s weight / E[R^3] = {mass!r} / {volume!r} is not a finite "
                "positive number; give the weights by number (weighting = 'number').")
        return share

    def __hash__(self) -> int:
        return hash((type(self), self.weighting, json.dumps(self.components, sort_keys=True)))

    # -- what the mixture is made of ---------------------------------------------------------
    @property
    def component_models(self) -> tuple[SizeDistribution, ...]:
        """The component distributions, in order."""
        return self._models

    @property
    def weights(self) -> tuple[float, ...]:
        """Number fraction [1] of each component (summing to 1)."""
        return self._weights

    @property
    def volume_fractions(self) -> tuple[float, ...]:
        """Volume (= mass) fraction [1] of each component, ``w_i E_i[R^3] / E[R^3]``
        (summing to 1; the weights themselves with ``weighting = "volume"``)."""
        parts = [w * m.moment(3) if w > 0.0 else 0.0
                 for w, m in zip(self._weights, self._models)]
        total = math.fsum(parts)
        return tuple(p / total for p in parts)

    @property
    def counts(self) -> tuple[int, ...] | None:
        """The particle counts, where the components were given by count."""
        return self._counts

    @property
    def component_labels(self) -> tuple[str, ...]:
        """A distinct label per component: its ``label``, or its name (numbered if repeated)."""
        base = [c.get("label") or c["name"] for c in self.components]
        return tuple(b if base.count(b) == 1 else f"{b} {i + 1}" for i, b in enumerate(base))

    def _parts(self):
        return [(self._weights[i], self._models[i]) for i in self._active]

    # -- kernels -----------------------------------------------------------------------------
    def _support(self):
        sup = [m.support for _, m in self._parts()]
        return min(s[0] for s in sup), max(s[1] for s in sup)

    def _pdf(self, r):
        return sum(w * m._pdf_all(r) for w, m in self._parts())

    def _cdf(self, r):
        return sum(w * m._cdf_all(r) for w, m in self._parts())

    def _sf(self, r):
        return sum(w * m._sf_all(r) for w, m in self._parts())

    def _atoms(self):
        import numpy as np

        radii, probs = [], []
        for w, m in self._parts():
            a, p = m.atoms()
            radii.append(a)
            probs.append(w * p)
        radii, probs = np.concatenate(radii), np.concatenate(probs)
        order = np.argsort(radii, kind="stable")
        return radii[order], probs[order]

    def _has_density(self) -> bool:
        return any(m._has_density() for _, m in self._parts())

    def _breakpoints(self):
        points = set()
        for _, m in self._parts():
            points.update(m._breakpoints())
            points.update(x for x in m.support if math.isfinite(x))
        return tuple(sorted(points))

    def _moment(self, k: float) -> float:
        return math.fsum(w * m.moment(k) for w, m in self._parts())

    def _partial_moment(self, k, r):
        return sum(w * m._partial_moment_all(k, r) for w, m in self._parts())

    def _upper_partial_moment(self, k, r):
        # the components' own upper tails (not E[R^k] minus the partial moment): the
        # volume-weighted view's sf keeps its digits near q = 1
        return sum(w * m._upper_partial_moment_all(k, r) for w, m in self._parts())

    @property
    def variance(self) -> float:
        """Within-component plus between-component variance (no ``E[R²] - E[R]²``)."""
        mean = self.mean
        return math.fsum(w * (m.variance + (m.mean - mean) ** 2) for w, m in self._parts())

    def _central_radius(self) -> float:
        return self.mean

    def component_counts(self, n: int, rng=None):
        """How many of ``n`` particles each component gets (int array, one per component).

        With counts: exactly the counts when ``n`` is their total, else the largest-remainder
        apportionment of ``n`` (deterministic). With weights: multinomial draws from ``rng``.
        """
        import numpy as np

        weights = np.asarray(self._weights)
        if self._counts is None:
            if rng is None:
                raise ParameterError(f"component_counts of {self._owner()}: a weighted mixture "
                                     "needs rng to draw the counts.")
            return rng.multinomial(n, weights)
        counts = np.asarray(self._counts)
        if n == counts.sum():
            return counts.copy()
        quota = n * weights
        out = np.floor(quota).astype(int)
        short = n - out.sum()
        if short:
            # Hare's largest remainders; ties go to the earlier component (stable sort).
            order = np.argsort(-(quota - out), kind="stable")
            out[order[:short]] += 1
        return out

    def _sample(self, n, rng):
        import numpy as np

        counts = self.component_counts(n, rng)
        parts = [self._models[i].sample(int(c), rng) for i, c in enumerate(counts)]
        # Shuffle so that particle order says nothing about the component.
        return rng.permutation(np.concatenate(parts))
