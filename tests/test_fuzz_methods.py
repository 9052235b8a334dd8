"""Fuzzing every public method of every registered model with hypothesis (issue 8, "Bad input").

For every model of every kind in the registry (third-party plugins included: the
``solderpaste-farris`` viscosity model when it is installed), loaded with its defaults or,
in half the examples, with parameters drawn from their declared domains (bounds included, up
to SPAN times from the default where a range is open; see ``drawn``), every
public method of its family's interface is called with nasty values -- NaN, +-inf, 0, -0,
negatives, 1e300, 1e-300, the smallest subnormal, empty arrays, 2-D arrays, arrays that do not
broadcast, strings, bytes, None, bools, complex numbers and arrays, ragged lists, dicts -- and
with valid values across the domain. Every call must give either

- a correct result: finite where the input was valid (or NaN exactly where the documented
  NaN policy says: ``errors="nan"``, or NaN in, NaN out for a distribution function), with
  the documented shape and range; or
- a :class:`~solderpaste.core.errors.SolderpasteError` whose message names the parameter;

never another exception type, a hang (every call runs under a watchdog), or a silent NaN.

The inputs tried are counted per family (``TRIED``), printed at the end of the module (run
with ``-s`` to see them) and checked: each fuzz test asserts that it tried at least its
planned number of inputs, so the figure in the summary is real. ``@pytest.mark.slow`` repeats
every fuzzer with ten times as many examples.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import math
import signal
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flow_reference
import solderpaste
from solderpaste.core.errors import SolderpasteError

KINDS = ("distribution", "relaxation", "viscosity", "motion", "flow-curve", "resistance")

#: Inputs tried, by family (each call of a public method is one input).
TRIED: collections.Counter = collections.Counter()
#: Models built from drawn parameters, by family.
DRAWN: collections.Counter = collections.Counter()

#: Examples per fuzz test; ``slow`` multiplies them by SLOW_FACTOR.
EXAMPLES = 150
SLOW_FACTOR = 10
#: A call that takes longer than this is a hang (the watchdog interrupts it).
HANG_S = 20.0

#: Models with no default for a required parameter: the smallest valid set (SI units).
REQUIRED = {
    ("distribution", "lognormal"): {"mean": 20e-6, "std": 5e-6},
    ("distribution", "empirical"): {"sizes": [20e-6, 30e-6, 45e-6], "passing": [0, 60, 100]},
    ("distribution", "mixture"): {"components": [
        {"name": "normal", "weight": 0.7, "mean": 10e-6, "std": 1e-6},
        {"name": "equal", "weight": 0.3, "radius": 20e-6}]},
}


def _load(kind: str, name: str):
    return solderpaste.load(kind, name, **REQUIRED.get((kind, name), {}))


def _names(kind: str) -> list[str]:
    return [e.name for e in solderpaste.registry(kind)]


MODELS = {kind: {name: _load(kind, name) for name in _names(kind)} for kind in KINDS}

#: Parameters drawn from their declared domains, for every model but these (structured
#: values, checked by their own tests): a model is fuzzed at its defaults and at drawn
#: parameters alike (a relaxation at drawn parameters with a cap on its sweeps, since its
#: run time grows with theirs), in every family but those in UNDRAWN_KINDS (none now).
UNDRAWN = {("distribution", "empirical"), ("distribution", "mixture")}
UNDRAWN_KINDS: set = set()
#: An unbounded side of a declared range is drawn up to this factor from the default.
SPAN = 1e6
#: Distributions take their sizes within this factor of the default (radii of 5e-324 m, say,
#: whose cube underflows, are outside what they are written for: see the note of issue 3),
#: the log-normal these values of ln r, and a bimodal a size ratio within the same factor.
SIZE_SPAN = 1e3
LOG_SIZES = {"log_mean": st.floats(-30.0, 30.0), "log_std": st.floats(0.0, 2.0),
             "size_ratio": st.floats(1e-3, 1.0)}


def parameter_values(spec, kind: str = ""):
    """Valid values of one declared parameter (a :class:`Parameter`), its bounds included
    where they are, and values up to ``SPAN`` times from its default where the range is
    open (a distribution's sizes: ``SIZE_SPAN``)."""
    if kind == "distribution" and spec.name in LOG_SIZES:
        return LOG_SIZES[spec.name]
    if kind == "distribution" and spec.units == "m":
        scale = float(spec.default) if isinstance(spec.default, float) and spec.default else 1.0
        sizes = st.floats(-3.0, 3.0).map(lambda e: scale * 10.0 ** e)
        return st.one_of(st.just(0.0), sizes) if spec.low == 0.0 and spec.low_inclusive \
            else sizes
    if spec.kind == "bool":
        return st.booleans()
    if spec.kind in ("str", "strs"):
        return st.sampled_from(spec.choices) if spec.choices else st.just(spec.default)
    default = spec.default
    if isinstance(default, str):  # a numeric parameter whose default is a word ("auto")
        numbers = parameter_values(dataclasses.replace(spec, default=spec.high or 1.0), kind)
        return st.one_of(st.just(default), numbers)
    if isinstance(default, tuple):
        default = default[0] if default else 1.0
    if default is None or default == 0:
        default = 1.0
    span = abs(float(default))
    lo = spec.low if spec.low is not None else -span * SPAN
    hi = spec.high if spec.high is not None else span * SPAN
    if spec.kind == "int":
        ints = st.integers(int(math.ceil(lo + (0 if spec.low_inclusive else 0.5))),
                           int(math.floor(min(hi, lo + 1000) - (0 if spec.high_inclusive else 0.5))))
        return ints
    inside = st.floats(lo, hi, exclude_min=not spec.low_inclusive,
                       exclude_max=not spec.high_inclusive)
    first = lo if spec.low_inclusive else math.nextafter(lo, math.inf)
    last = hi if spec.high_inclusive else math.nextafter(hi, -math.inf)
    near = st.floats(-6.0, 6.0).map(
        lambda e: min(max(float(default) * 10.0 ** e, first), last))
    values = st.one_of(inside, near)
    if spec.kind == "floats":
        return st.lists(values, min_size=1, max_size=4).map(tuple)
    return values


def drawn(data, kind: str, name: str):
    """The model at its defaults, or at parameters drawn from their domains (hypothesis
    ``data``); a set its constructor refuses (a rule between parameters) must be refused
    with an error naming one of them, and the defaults are fuzzed instead."""
    default = MODELS[kind][name]
    if (kind, name) in UNDRAWN or kind in UNDRAWN_KINDS or not default.parameters \
            or not data.draw(st.booleans(), label="drawn parameters"):
        return default
    values = data.draw(st.fixed_dictionaries(
        {p.name: (st.one_of(st.none(), parameter_values(p, kind)) if p.optional
                  else parameter_values(p, kind)) for p in default.parameters}),
        label=f"{kind} {name!r} parameters")
    values = {k: v for k, v in values.items() if v is not None}
    try:
        model = solderpaste.load(kind, name, **{**REQUIRED.get((kind, name), {}), **values})
    except SolderpasteError as exc:
        assert any(p.name in str(exc) for p in default.parameters), str(exc)
        return default
    DRAWN[kind] += 1
    return model


def fuzz_settings(examples: int):
    return settings(max_examples=examples, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


# -- the watchdog and the call oracle -----------------------------------------------------------
class Hang(BaseException):
    """A call ran past HANG_S (a BaseException, so no ``except Exception`` in a model eats it)."""


@contextlib.contextmanager
def watchdog(what: str):
    if not hasattr(signal, "SIGALRM"):  # pragma: no cover - Windows: no hang detection
        yield
        return

    def on_alarm(signum, frame):
        raise Hang(f"{what} did not return within {HANG_S:g} s")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, HANG_S)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def call(family: str, func, *args, names=(), **kwargs):
    """``(result, None)``, or ``(None, error)`` for a SolderpasteError naming one of ``names``.

    Any other exception propagates and fails the example (hypothesis then shrinks it).
    """
    TRIED[family] += 1
    with watchdog(f"{getattr(func, '__qualname__', func)!s}{args!r:.200}"), \
            warnings.catch_warnings():
        warnings.simplefilter("ignore")  # range and convergence warnings are documented
        try:
            return func(*args, **kwargs), None
        except SolderpasteError as exc:
            message = str(exc)
            assert any(n in message for n in names), \
                f"the message names none of {names}: {message}"
            return None, exc


def run_counted(family: str, check, examples: int) -> None:
    """Run the hypothesis test ``check`` and assert it tried at least ``examples`` inputs."""
    before = TRIED[family]
    check()
    assert TRIED[family] - before >= examples, (family, TRIED[family] - before)


@pytest.fixture(scope="module", autouse=True)
def report_counts():
    yield
    total = sum(TRIED.values())
    by_family = ", ".join(f"{k}: {v}" for k, v in sorted(TRIED.items()))
    print(f"\nfuzzed method inputs tried: {total} ({by_family}); models at drawn "
          f"parameters: {dict(sorted(DRAWN.items()))}")


# -- strategies ---------------------------------------------------------------------------------
SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1.0, 0.5, 1e300, -1e300, 1e-300,
           -1e-300, 5e-324, 1.7976931348623157e308]
any_float = st.one_of(st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True))


class Junk:
    """A value that is not a real number (or array of them): it must be refused."""

    def __init__(self, value):
        self.value = value

    def __repr__(self) -> str:
        return f"Junk({self.value!r})"


JUNK = [None, "abc", "1.5", "20 um", "", b"1", 1 + 2j, True, False, {"a": 1}, object(),
        [1.0, [2.0, 3.0]], [None, 1.0], ["a", "b"], np.array([1 + 1j, 2.0]),
        np.array(["x", "y"]), np.array([True, False]), np.array([1.0, None], dtype=object),
        complex("nan+1j"), np.complex128(0.5)]
junk = st.sampled_from(JUNK).map(Junk)


def real_arrays(elements, *, max_side: int = 4):
    """A float, a list, a 1-D or 2-D array (possibly empty) of ``elements``."""
    return st.one_of(
        elements,
        st.lists(elements, max_size=max_side),
        st.lists(elements, min_size=0, max_size=max_side).map(np.array),
        st.tuples(st.integers(1, 3), st.lists(elements, min_size=1, max_size=3)).map(
            lambda p: np.array(p[1] * p[0]).reshape(p[0], len(p[1]))),
        st.integers(-3, 3),
    )


def maybe_junk(valid):
    """``valid`` values, nasty floats and junk."""
    return st.one_of(valid, real_arrays(any_float), junk)


def unwrap(x):
    return x.value if isinstance(x, Junk) else x


def is_junk(*xs) -> bool:
    return any(isinstance(x, Junk) for x in xs)


def as_array(x):
    return np.asarray(x, dtype=float)


def broadcasts(*xs) -> bool:
    try:
        np.broadcast_shapes(*(np.shape(x) for x in xs))
    except ValueError:
        return False
    return True


def policy_ok(errors) -> bool:
    return isinstance(errors, str) and errors in ("raise", "nan")


def errors_policy():
    return st.one_of(st.sampled_from(["raise", "nan"]), st.sampled_from(["Raise", "", None, 1, np.array(["raise", "nan"])]))


def extended(test):
    """The same fuzzer with SLOW_FACTOR times the examples, marked slow."""
    return pytest.param(EXAMPLES * SLOW_FACTOR, marks=pytest.mark.slow, id="extended")


SIZES = [pytest.param(EXAMPLES, id="quick"), extended(None)]


# == viscosity ===================================================================================
VISCOSITY = sorted(MODELS["viscosity"])
unit_floats = st.floats(min_value=0.0, max_value=1.0)


@pytest.mark.parametrize("examples", SIZES)
def test_viscosity_methods(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(VISCOSITY), maybe_junk(real_arrays(unit_floats)),
           st.one_of(st.none(), maybe_junk(real_arrays(st.floats(0.3, 1.0)))),
           errors_policy(), st.booleans(), st.data())
    def check(name, phi, phi_m, errors, log, data):
        model = drawn(data, "viscosity", name)
        method = model.log_relative_viscosity if log else model.relative_viscosity
        out, err = call("viscosity", method, unwrap(phi), unwrap(phi_m), errors=errors,
                        names=("phi", "errors"))
        if isinstance(phi_m, Junk) and phi_m.value is None:
            phi_m = None  # None is phi_m's documented default, not junk
        if not policy_ok(errors) or is_junk(phi, phi_m) \
                or not broadcasts(phi, phi_m if phi_m is not None else 0.0):
            assert err is not None, f"{name} accepted {phi!r}, {phi_m!r}, errors={errors!r}"
            return
        if err is not None:
            return  # a value outside the domain, named: checked by test_fuzz and below
        out = np.asarray(out)
        shape = np.broadcast_shapes(np.shape(phi), np.shape(phi_m) if phi_m is not None else ())
        assert out.shape == shape
        if errors == "raise":
            assert not np.isnan(out).any(), "a silent NaN under errors='raise'"
        pm = as_array(phi_m) if phi_m is not None else None
        if pm is not None and not np.all((pm > 0) & (pm <= 1)):
            return
        limit = model.max_solid_fraction(pm)
        p = np.broadcast_to(as_array(phi), shape)
        low_ok = p > 0 if not model.min_solid_fraction_inclusive else p >= 0
        inside = low_ok & ((p < limit) if limit is not None else (p <= 1.0))
        if not model.may_be_undefined:
            assert not np.isnan(out[np.broadcast_to(inside, shape)]).any()
        if log:
            assert not np.isinf(out[np.broadcast_to(inside, shape)]).any() or name == "sudduth"

    run_counted("viscosity", check, examples)


@pytest.mark.parametrize("examples", SIZES)
def test_viscosity_hooks(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(VISCOSITY), st.floats(min_value=1e-3, max_value=1.0),
           st.floats(min_value=0.3, max_value=0.74), st.data())
    def check(name, phi_m, density, data):
        model = drawn(data, "viscosity", name)
        limit, err = call("viscosity", model.max_solid_fraction, phi_m, names=("phi_m",))
        assert err is None
        if model.uses_max_packing:
            assert limit is not None and math.isfinite(limit) and limit > 0, limit
        got, err = call("viscosity", model.max_packing_from_density, density,
                        names=("packing_density",))
        assert err is None and 0.0 < got <= 1.0, got

    run_counted("viscosity", check, examples)


# == distributions ==============================================================================
DISTRIBUTIONS = sorted(MODELS["distribution"])


def distribution(name: str, volume: bool, data):
    d = drawn(data, "distribution", name)
    if not volume:
        return d
    try:
        return d.volume_weighted()
    except SolderpasteError as exc:  # r^3 under- or overflows at drawn extremes: said so
        assert "weighted view" in str(exc) and "not finite and positive" in str(exc), str(exc)
        return d


radii_like = real_arrays(st.one_of(st.sampled_from(SPECIAL),
                                   st.floats(min_value=0.0, max_value=60e-6),
                                   st.floats(min_value=0.0, max_value=3.0)))


@pytest.mark.parametrize("examples", SIZES)
def test_distribution_functions(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(DISTRIBUTIONS), st.booleans(),
           st.sampled_from(["pdf", "cdf", "sf"]), st.one_of(radii_like, junk), st.data())
    def check(name, volume, method, r, data):
        d = distribution(name, volume, data)
        out, err = call("distribution", getattr(d, method), unwrap(r), names=("r =", "radius"))
        if is_junk(r):
            assert err is not None, f"{method} accepted {r!r}"
            return
        assert err is None, err
        out, r = np.asarray(out), as_array(r)
        assert out.shape == r.shape
        # NaN in, NaN out (as scipy.stats); nowhere else.
        assert np.array_equal(np.isnan(out), np.isnan(r))
        ok = ~np.isnan(r)
        if method == "pdf":
            assert np.all(out[ok] >= 0)
            atoms = d.atoms()[0]
            assert np.all(np.isfinite(out[ok]) | np.isin(r[ok], atoms))
        else:
            assert np.all((out[ok] >= 0) & (out[ok] <= 1))

    run_counted("distribution", check, examples)


probabilities = real_arrays(st.one_of(st.sampled_from([0.0, 1.0, 0.5, 1e-300, 5e-324, 1e-12,
                                                       1 - 1e-16]),
                                      st.floats(min_value=0.0, max_value=1.0)))


@pytest.mark.parametrize("examples", SIZES)
def test_distribution_quantiles(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(DISTRIBUTIONS), st.booleans(), st.booleans(),
           maybe_junk(probabilities), st.data())
    def check(name, volume, upper, q, data):
        d = distribution(name, volume, data)
        method = d.isf if upper else d.ppf
        out, err = call("distribution", method, unwrap(q), names=("p =",) if upper else ("q =",))
        if is_junk(q):
            assert err is not None, f"accepted {q!r}"
            return
        qa = as_array(q)
        valid = np.all((qa >= 0) & (qa <= 1))
        assert (err is None) == bool(valid), (q, err)
        if err is not None:
            return
        out = np.asarray(out)
        assert out.shape == qa.shape
        low, high = d.support
        assert np.all((out >= low) & (out <= high))
        end = (qa == 0.0) if upper else (qa == 1.0)
        assert np.all(np.isfinite(out[~end])), "a non-finite quantile inside (0, 1)"

    run_counted("distribution", check, examples)


orders = st.one_of(st.sampled_from([0, 1, 2, 3, 1.5, -1, 0.5, 6, math.nan, math.inf, -math.inf,
                                    40.0, -7.5, 1e300, -1e300]),
                   st.floats(min_value=-2.0, max_value=6.0))


@pytest.mark.parametrize("examples", SIZES)
def test_distribution_moments(examples):
    @fuzz_settings(max(examples // 3, 30))
    @given(st.sampled_from(DISTRIBUTIONS), st.booleans(), st.one_of(orders, junk),
           st.one_of(st.none(), radii_like, junk), st.data())
    def check(name, volume, k, r, data):
        d = distribution(name, volume, data)
        k_ok = not is_junk(k) and math.isfinite(float(unwrap(k)))
        if r is None:
            out, err = call("distribution", d.moment, unwrap(k), names=("k =",))
            if not k_ok:
                assert err is not None
                return
            assert err is None and not math.isnan(out) and out >= 0, (out, err)
            # (not k = -1: E[R^-1] is inf where the density is positive at r = 0, the normal's)
            if -1 < k <= 6:
                assert math.isfinite(out), out
            return
        out, err = call("distribution", d.partial_moment, unwrap(k), unwrap(r),
                        names=("k =", "r =", "radius"))
        if not k_ok or is_junk(r):
            assert err is not None
            return
        assert err is None, err
        out, r = np.asarray(out), as_array(r)
        assert out.shape == r.shape
        assert np.array_equal(np.isnan(out), np.isnan(r))
        assert np.all(out[~np.isnan(r)] >= 0)
        if 0 <= k <= 6:
            assert np.all(np.isfinite(out[~np.isnan(r)]))

    run_counted("distribution", check, max(examples // 3, 30))


counts = st.one_of(st.integers(0, 40), st.sampled_from([-1, 10**30, 2**63, 2.5, 3.0]),
                   st.integers(0, 40).map(np.int64))


@pytest.mark.parametrize("examples", SIZES)
def test_distribution_sampling_and_summaries(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(DISTRIBUTIONS), st.booleans(), st.one_of(counts, junk),
           st.one_of(st.just("rng"), junk), st.one_of(st.none(), counts),
           st.one_of(st.none(), st.floats(0.0, 1.0), st.sampled_from([0.0, 1.0, 1.5, -0.1]),
                     junk), st.data())
    def check(name, volume, n, rng, n_max, quantile, data):
        d = distribution(name, volume, data)
        generator = np.random.default_rng(7) if rng == "rng" else unwrap(rng)
        out, err = call("distribution", d.sample, unwrap(n), generator, names=("n =", "rng ="))
        n_ok = isinstance(n, (int, np.integer)) and 0 <= n <= 40
        if not n_ok or rng != "rng":
            assert err is not None or (isinstance(n, int) and n > 40 and rng == "rng")
        else:
            assert err is None, err
            assert out.shape == (n,) and np.all(np.isfinite(out) & (out > 0))
            low, high = d.support
            assert np.all((out >= low) & (out <= high))
        q = unwrap(quantile)
        out, err = call("distribution", d.max_radius, unwrap(n_max), quantile=q,
                        names=("n =", "quantile ="))
        q_ok = q is None or (isinstance(q, float) and 0.0 < q <= 1.0)
        # (numpy's integers are integers too, as in sample's n above)
        n_ok = q is not None or n_max is None or (isinstance(n_max, (int, np.integer))
                                                  and n_max >= 1)
        assert (err is None) == (q_ok and n_ok), (n_max, quantile, err)
        if err is None:
            assert out >= d.support[0] and not math.isnan(out)
            assert math.isfinite(out) or q == 1.0
        for attr in ("mean", "std", "variance", "median", "support", "weighted_by"):
            value, err = call("distribution", getattr, d, attr, names=(attr,))
            assert err is None
            if attr not in ("support", "weighted_by"):
                assert math.isfinite(value) and value >= 0, (attr, value)
        radii, probs = d.atoms()
        assert np.all(np.isfinite(radii)) and np.all((probs > 0) & (probs <= 1))

    run_counted("distribution", check, examples)


windows = real_arrays(st.one_of(st.sampled_from(SPECIAL), st.floats(0.0, 100e-6),
                                st.floats(0.0, 3.0)), max_side=3)


@pytest.mark.parametrize("examples", SIZES)
def test_distribution_fraction_within(examples):
    @fuzz_settings(max(examples // 2, 30))
    @given(st.sampled_from(DISTRIBUTIONS), st.one_of(windows, junk), st.one_of(windows, junk),
           st.one_of(st.sampled_from(["radius", "diameter"]), junk),
           st.one_of(st.sampled_from(["number", "volume"]), junk), st.data())
    def check(name, low, high, size, weighting, data):
        d = drawn(data, "distribution", name)
        out, err = call("distribution", d.fraction_within, unwrap(low), unwrap(high),
                        size=unwrap(size), weighting=unwrap(weighting),
                        names=("low", "high", "size", "weighting"))
        if is_junk(low, high, size, weighting) or not broadcasts(low, high):
            assert err is not None
            return
        lo, hi = np.broadcast_arrays(as_array(low), as_array(high))
        valid = np.all(lo <= hi) and np.all(lo >= 0)
        assert (err is None) == bool(valid), (low, high, err)
        if err is None:
            out = np.asarray(out)
            assert out.shape == lo.shape and np.all((out >= 0) & (out <= 1))

    run_counted("distribution", check, max(examples // 2, 30))


@pytest.mark.parametrize("examples", SIZES)
def test_distribution_powder_practice(examples):
    @fuzz_settings(max(examples // 3, 30))
    @given(st.sampled_from(DISTRIBUTIONS),
           st.one_of(st.sampled_from(["number", "volume"]), junk),
           st.one_of(st.floats(0.0, 1.0), st.sampled_from(SPECIAL), junk),
           st.one_of(st.floats(1e-6, 1e-3), st.sampled_from(SPECIAL), junk),
           st.one_of(st.floats(0.5, 1.0), st.sampled_from(SPECIAL), junk), st.data())
    def check(name, weighting, fraction, thickness, quantile, data):
        d = drawn(data, "distribution", name)
        w = unwrap(weighting)
        result, err = call("distribution", d.powder_type, weighting=w,
                           required_fraction=unwrap(fraction),
                           names=("weighting", "required_fraction"))
        f = unwrap(fraction)
        valid = not is_junk(weighting, fraction) and 0.0 < f <= 1.0
        if not valid:
            assert err is not None
        result, err = call("distribution", d.morris_rule, unwrap(thickness),
                           quantile=unwrap(quantile), weighting=w,
                           names=("stencil_thickness", "quantile", "weighting"))
        t, q = unwrap(thickness), unwrap(quantile)
        valid = not is_junk(weighting, thickness, quantile) and 0 < t < math.inf \
            and 0 < q <= 1
        if not valid:
            assert err is not None, (thickness, quantile, result)
        elif err is None:
            assert bool(result) in (True, False)

    run_counted("distribution", check, max(examples // 3, 30))


# == motion =====================================================================================
MOTIONS = sorted(MODELS["motion"])
#: Strokes with more turning points than this go no further than turning_points (see below).
BIG_STROKE = 200_000
times = st.one_of(st.sampled_from(SPECIAL), st.floats(-1.0, 1.0), st.floats(-1e3, 1e3))


@pytest.mark.parametrize("examples", SIZES)
def test_motion_kinematics(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(MOTIONS), st.sampled_from(["displacement", "velocity",
                                                      "acceleration"]),
           st.one_of(real_arrays(times), junk), st.data())
    def check(name, method, t, data):
        law = drawn(data, "motion", name)
        out, err = call("motion", getattr(law, method), unwrap(t), names=("t =",))
        if is_junk(t):
            assert err is not None
            return
        ta = as_array(t)
        if err is not None and np.all(np.isfinite(ta)):
            # |t| beyond 1e305 s: the phase omega t is inf; beyond largest_resolved_time (at
            # 150 Hz, 32768 s): the phase is not resolved to PHASE_TOLERANCE
            assert "overflows" in str(err) or "not resolved" in str(err), err
            return
        assert (err is None) == bool(np.all(np.isfinite(ta))), err
        if err is None:
            out = np.asarray(out)
            assert out.shape == ta.shape and np.all(np.isfinite(out))
        for hook in ("minimum_velocity",):
            value, err = call("motion", getattr(law, hook), names=(hook,))
            assert err is None and (value is None or math.isfinite(value))

    run_counted("motion", check, examples)


@pytest.mark.parametrize("examples", SIZES)
def test_motion_strokes(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(MOTIONS), st.one_of(times, junk), st.one_of(times, junk),
           st.one_of(st.floats(-1e-2, 2e-2), st.sampled_from(SPECIAL), junk),
           st.one_of(real_arrays(st.floats(-1e-2, 2e-2)), junk), st.data())
    def check(name, t0, t1, position, positions, data):
        law = drawn(data, "motion", name)
        a, b, x = unwrap(t0), unwrap(t1), unwrap(position)
        interval_ok = not is_junk(t0, t1) and math.isfinite(a) and math.isfinite(b) and a <= b
        names = ("t0", "t1", "interval", "t =")
        tp, err = call("motion", law.turning_points, a, b, names=names)
        if interval_ok and err is not None:
            # An interval too long to hold, or too far from t = 0 to resolve, the turning
            # points: refused, and said so.
            assert "turning points" in str(err) or "overflows" in str(err), err
            interval_ok = False
        assert (err is None) == interval_ok, err
        if err is None:
            assert np.all(np.diff(tp) > 0) and np.all((tp >= a) & (tp <= b))
            if tp.size > BIG_STROKE:
                # Allowed up to MAX_TURNING_POINTS (2e7), but seconds per call: a drawn
                # 27.6 MHz vibration over 0.25 s (1.4e7 turning points) took 2-7 s for each
                # method below, 18 s in all, near the watchdog on a slower machine. Such
                # strokes are tested in test_motion (2e5 turning points, and the refusal).
                return
        pieces, err = call("motion", law.pieces, a, b, names=names)
        if interval_ok and err is not None:
            # The displacement at an end beyond the floats (2 m/s for 1e308 s), or a phase
            # there not resolved (a drawn 10 MHz law from 0.5 s): refused too.
            assert "overflows" in str(err) or "not resolved" in str(err), err
            interval_ok = False
        # (an empty interval t0 == t1 has one breakpoint and needs no turning points)
        assert (err is None) == (interval_ok or (err is None and a == b)), err
        position_ok = not is_junk(position) and math.isfinite(x)
        found, err = call("motion", law.crossings, x, a, b, names=names + ("position",))
        assert (err is None) == (position_ok and (interval_ok or (err is None and a == b))), err
        if err is None:
            ts, directions = found
            assert np.all((ts >= a) & (ts <= b)) and np.all(np.diff(ts) >= 0)
            assert np.all(np.abs(directions) == 1) and np.all(np.diff(directions) != 0)
            # The instants are exact to a few ulps of t: S(t) to a few ulps times the speed.
            # (the root finder's tolerance is a few ulps of the bracket, within [t0, t1]).
            frequency = law.params.get("frequency", 0.0)
            amplitude = law.params.get("amplitude", 0.0)
            with np.errstate(over="ignore"):
                # A factor of 0 gives no term: 2 pi f overflows to inf for f ~ 1e308, and the
                # spacing of the largest float is inf, so inf * 0 made the bound NaN, with a
                # RuntimeWarning (hypothesis seeds 119 and 137, a stroke at rest ending there).
                vibration = 2 * np.pi * frequency * amplitude if frequency and amplitude \
                    else 0.0
                speed = abs(law.minimum_velocity()) + vibration + law.speed
                atol = 16 * speed * np.spacing(max(abs(a), abs(b), 1e-300)) if speed else 0.0
            assert np.all(np.abs(law.displacement(ts) - x) <= atol + 1e-12 * abs(x))
        counted, err = call("motion", law.crossing_counts, unwrap(positions), a, b,
                            names=names + ("position",))
        positions_ok = not is_junk(positions) and np.all(np.isfinite(as_array(positions)))
        assert (err is None) == (positions_ok and (interval_ok or (err is None and a == b))), err
        if err is None:
            forward, backward = counted
            assert forward.shape == np.shape(positions)
            assert np.all((forward >= 0) & (backward >= 0))
            assert np.all(np.abs(forward - backward) <= 1)
        if interval_ok and pieces.count:
            # time_at on brackets known to hold their level: inside each monotone piece.
            lo, hi = pieces.breakpoints[:-1], pieces.breakpoints[1:]
            va, vb = pieces.displacements[:-1], pieces.displacements[1:]
            level = 0.5 * va + 0.5 * vb  # (vb - va may overflow)
            t, err = call("motion", law.time_at, level, lo, hi, names=("level", "lo", "hi"))
            assert err is None, err
            assert np.all((t >= lo) & (t <= hi)) and np.all(np.isfinite(t))
        bound, err = call("motion", law.passage_bound, x, names=("position",))
        assert (err is None) == position_ok, err
        if err is None:
            assert bound is None or not math.isnan(bound)

    run_counted("motion", check, examples)


@pytest.mark.parametrize("examples", SIZES)
def test_motion_time_at_refuses_bad_brackets(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(MOTIONS), maybe_junk(real_arrays(times, max_side=3)),
           maybe_junk(real_arrays(times, max_side=3)), maybe_junk(real_arrays(times, max_side=3)), st.data())
    def check(name, level, lo, hi, data):
        law = drawn(data, "motion", name)
        out, err = call("motion", law.time_at, unwrap(level), unwrap(lo), unwrap(hi),
                        names=("level", "lo", "hi", "bracket"))
        if is_junk(level, lo, hi) or not broadcasts(level, lo, hi):
            assert err is not None
            return
        if err is None:
            lv, a, b = np.broadcast_arrays(as_array(level), as_array(lo), as_array(hi))
            out = np.asarray(out)
            assert out.shape == lv.shape
            assert np.all((out >= a) & (out <= b)) and np.all(np.isfinite(out))

    run_counted("motion", check, examples)


# == flow curves ================================================================================
FLOW_CURVES = sorted(MODELS["flow-curve"])
rates = real_arrays(st.one_of(st.sampled_from(SPECIAL), st.floats(-1e4, 1e4),
                              st.floats(allow_nan=False)))


@pytest.mark.parametrize("examples", SIZES)
def test_flow_curve_methods(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(FLOW_CURVES), st.booleans(), st.one_of(rates, junk),
           errors_policy(), st.data())
    def check(name, stress, rate, errors, data):
        curve = drawn(data, "flow-curve", name)
        method = curve.shear_stress if stress else curve.viscosity
        out, err = call("flow-curve", method, unwrap(rate), errors=errors,
                        names=("shear_rate", "errors"))
        if is_junk(rate) or not policy_ok(errors):
            assert err is not None, f"accepted {rate!r}, errors={errors!r}"
            return
        r = as_array(rate)
        finite = np.isfinite(r)
        assert (err is None) == bool(errors == "nan" or finite.all()), err
        if err is not None:
            return
        out = np.asarray(out)
        assert out.shape == r.shape
        assert np.array_equal(np.isnan(out), ~finite), "NaN where the rate was finite"
        moderate = finite & (np.abs(r) >= 1e-200) & (np.abs(r) <= 1e200)
        # Finite at moderate rates, but for a drawn curve whose stress there is beyond the
        # floats (a power law of index 1025 at 2/s): inf exactly where the exact value is.
        for where in np.flatnonzero(moderate & ~np.isfinite(out)):
            want = flow_reference.exact(curve, abs(float(r.flat[where])), stress)
            assert want is not None and want > flow_reference.MAX, (out.flat[where], want)
        if stress:
            assert np.all(np.sign(out[finite & (r != 0)]) == np.sign(r[finite & (r != 0)])) \
                or curve.yield_stress == 0.0  # odd, and of the rate's sign
        else:
            assert np.all(out[finite] >= 0)
        for prop in ("yield_stress", "zero_shear_viscosity"):
            value, err = call("flow-curve", getattr, curve, prop, names=(prop,))
            assert err is None and value >= 0 and not math.isnan(value)
        kinks, err = call("flow-curve", curve.kinks, names=("kinks",))
        assert err is None and all(math.isfinite(k) for k in kinks)

    run_counted("flow-curve", check, examples)


# == pair resistance ============================================================================
RESISTANCES = sorted(MODELS["resistance"])
gaps = st.one_of(st.sampled_from(SPECIAL + [1e-6, 1e-5]), st.floats(1e-6, 10.0))
ratios = st.one_of(st.sampled_from(SPECIAL + [20.0, 20.000001]), st.floats(1e-3, 20.0))


def _valid_pairs(model, xi, lam):
    xi, lam = np.broadcast_arrays(as_array(xi), as_array(lam))
    floor = model.params.get("min_gap", 0.0)
    ok_xi = (xi >= floor) if model.params.get("below_min_gap") != "clamp" else (xi > 0)
    if model.wall_only:
        ok_lam = lam == np.inf
    else:
        ok_lam = (lam > model.min_size_ratio) & (lam <= model.max_size_ratio)
    return ok_xi & ok_lam


@pytest.mark.parametrize("examples", SIZES)
def test_resistance_functions(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(RESISTANCES), st.sampled_from(["squeeze", "shear", "error"]),
           maybe_junk(real_arrays(gaps, max_side=3)), maybe_junk(real_arrays(ratios, max_side=3)),
           errors_policy(), st.one_of(st.sampled_from(["squeeze", "shear"]), junk), st.data())
    def check(name, method, xi, lam, errors, which, data):
        model = drawn(data, "resistance", name)
        names = ("xi", "lam", "errors", "which", "terms")
        if method == "error":
            out, err = call("resistance", model.error_estimate, unwrap(xi), unwrap(lam),
                            which=unwrap(which), errors=errors, names=names)
        else:
            out, err = call("resistance", getattr(model, method), unwrap(xi), unwrap(lam),
                            errors=errors, names=names)
        bad_which = method == "error" and is_junk(which)
        if is_junk(xi, lam) or not policy_ok(errors) or bad_which \
                or not broadcasts(xi, lam):
            assert err is not None, f"accepted {xi!r}, {lam!r}, {errors!r}, {which!r}"
        else:
            valid = _valid_pairs(model, xi, lam)
            # Where the model at its defaults declares itself fit (and the drawn one too), an
            # asymptote is a resistance; beyond, one that turns non-positive is refused.
            fit = valid & MODELS["resistance"][name].in_declared_range(
                unwrap(xi), unwrap(lam), which=method if method != "error" else "squeeze")
            asymptote = method != "error" and model.lubrication_limit(method) is not None
            if errors == "raise" and valid.all() and model.params.get("beyond_max_gap") != "raise":
                # (a series may be set to raise where it has not converged: drawn terms = 8)
                assert err is None or (model.params.get("unconverged") == "raise"
                                       and "has not converged" in str(err)) \
                    or (asymptote and not fit.all() and method != "error"
                        and "not a positive resistance" in str(err)), err
            if err is None:
                out = np.asarray(out)
                assert out.shape == valid.shape
                if method != "error":
                    # Inside the declared range: finite and positive. Beyond an asymptote's
                    # max_gap it is evaluated anyway with a warning (the default policy), or
                    # NaN (beyond_max_gap="nan", or a formula no longer positive there with
                    # errors="nan"); never a non-positive number. NaN exactly outside the
                    # domain (errors="nan").
                    declared = fit & model.in_declared_range(unwrap(xi), unwrap(lam),
                                                             which=method)
                    assert np.all(np.isfinite(out[declared]) & (out[declared] > 0))
                    beyond_nan = model.params.get("beyond_max_gap") == "nan" or (
                        asymptote and errors == "nan")
                    assert beyond_nan or not np.isnan(out[valid]).any()
                    assert np.all(np.isnan(out[valid]) | (out[valid] >= 0))
                    assert np.all(np.isnan(out[~valid]))
                elif method == "error":
                    assert np.all(np.isnan(out[valid]) | (out[valid] >= 0))
        ok, err = call("resistance", model.in_declared_range, unwrap(xi), unwrap(lam),
                       which=unwrap(which), names=names)
        if is_junk(xi, lam, which) or not broadcasts(xi, lam):
            assert err is not None, f"in_declared_range accepted {xi!r}, {lam!r}, {which!r}"
        else:
            assert err is None and np.asarray(ok).dtype == bool
        limit, err = call("resistance", model.lubrication_limit, "squeeze", names=("which",))
        assert err is None and (limit is None or limit > 0)

    run_counted("resistance", check, examples)


lengths = st.one_of(st.sampled_from(SPECIAL), st.floats(1e-7, 1e-4))


@pytest.mark.parametrize("examples", SIZES)
def test_resistance_forces(examples):
    @fuzz_settings(examples)
    @given(st.sampled_from(RESISTANCES), st.booleans(),
           maybe_junk(real_arrays(lengths, max_side=2)),
           st.one_of(st.just(math.inf), maybe_junk(real_arrays(lengths, max_side=2))),
           maybe_junk(real_arrays(st.one_of(lengths, st.floats(1e-11, 1e-7)), max_side=2)),
           maybe_junk(real_arrays(st.one_of(st.sampled_from(SPECIAL), st.floats(-1.0, 1.0)),
                                  max_side=2)),
           maybe_junk(real_arrays(st.one_of(st.sampled_from(SPECIAL), st.floats(1e-3, 1e3)),
                                  max_side=2)), st.data())
    def check(name, along, r1, r2, gap, velocity, mu, data):
        model = drawn(data, "resistance", name)
        method = model.force_along if along else model.force_across
        args = [unwrap(a) for a in (r1, r2, gap, velocity, mu)]
        out, err = call("resistance", method, *args,
                        names=("radius_1", "radius_2", "gap", "velocity", "viscosity", "xi",
                               "lam"))
        if is_junk(r1, r2, gap, velocity, mu) or not broadcasts(*args):
            assert err is not None
            return
        if err is not None:
            return
        a1, a2, d, u, m = np.broadcast_arrays(*(as_array(a) for a in args))
        out = np.asarray(out)
        assert out.shape == a1.shape
        nan_beyond = model.params.get("beyond_max_gap") == "nan"  # NaN there by design
        assert not np.isnan(out).any() or nan_beyond
        moderate = np.all([(np.abs(x) <= 1e100) & ((np.abs(x) >= 1e-100) | (x == 0))
                           for x in (a1, d, u, m)], axis=0) & (a2 <= 1e100)
        assert np.all(np.isfinite(out[moderate]) | (nan_beyond & np.isnan(out[moderate])))
        if name == "jeffrey-onishi":  # exact at every gap: directed against the velocity
            assert np.all(out[moderate & (u > 0)] >= 0) and np.all(out[moderate & (u < 0)] <= 0)

    run_counted("resistance", check, examples)


# == relaxation =================================================================================
RELAXATIONS = sorted(MODELS["relaxation"])


@pytest.mark.parametrize("examples", SIZES)
def test_relaxation_relax(examples):
    from solderpaste.core.relaxation import PackingState, generate_collective

    n_examples = max(examples // 5, 25)
    # Compile each algorithm's numba kernels outside the watchdog (a compile on a loaded
    # machine can take longer than HANG_S; it is not a hang).
    for algorithm in MODELS["relaxation"].values():
        rng = np.random.default_rng(0)
        algorithm.relax(generate_collective(np.ones(4), rng, initial_density=0.3), rng,
                        max_sweeps=2)

    @fuzz_settings(n_examples)
    @given(st.sampled_from(RELAXATIONS), st.integers(2, 6), st.sampled_from(["walls", "periodic"]),
           st.floats(0.05, 0.9), st.integers(0, 2**32 - 1),
           st.one_of(st.sampled_from([1e-4, 1e-2, 0.5, 1e-300, 1e300]), st.floats(1e-6, 1.0),
                     st.sampled_from([0.0, -1.0, math.nan, math.inf]), junk),
           st.one_of(st.integers(0, 12), st.sampled_from([-1, 2.5]), junk),
           st.one_of(st.just("rng"), junk), st.booleans(), st.data())
    def check(name, n, boundary, density, seed, tolerance, max_sweeps, rng, junk_state, data):
        algorithm = drawn(data, "relaxation", name)
        r = np.random.default_rng(seed)
        radii = 1.0 + 0.2 * r.random(n)
        state, err = call("relaxation", generate_collective, radii, r, initial_density=density,
                          boundary=boundary, names=("box", "radii", "n_particles"))
        if err is not None:
            return  # a periodic box too small for so few particles: named
        if junk_state:
            state = Junk(radii)
        generator = r if rng == "rng" else unwrap(rng)
        tol, sweeps = unwrap(tolerance), unwrap(max_sweeps)
        if sweeps is None and algorithm is not MODELS["relaxation"][name]:
            # Drawn parameters may ask for 3e7 rounds, or a contraction that never ends: a cap.
            sweeps = max_sweeps = 50
        if sweeps is None and not (isinstance(tol, float) and tol >= 1e-6):
            # No cap with a tolerance below what rounding reaches: clarke-wiley never stopped
            # (fixed: test_clarke_wiley_stops_with_a_tolerance_below_rounding); the cap keeps
            # each example short.
            sweeps = max_sweeps = 50
        out, err = call("relaxation", algorithm.relax, unwrap(state), generator,
                        tolerance=tol, max_sweeps=sweeps,
                        names=("state", "tolerance", "max_sweeps", "rng", "boundary"))
        valid = not is_junk(tolerance, rng, state) \
            and (sweeps is None or not is_junk(max_sweeps)) \
            and isinstance(tol, float) and math.isfinite(tol) and tol > 0 \
            and (sweeps is None or (isinstance(sweeps, int) and sweeps >= 0)) \
            and boundary in algorithm.boundaries
        assert (err is None) == valid, err
        if err is None:
            final, history = out
            assert isinstance(final, PackingState)
            if algorithm.params.get("grow"):
                # Appendix 1's 'grow' enlarges loose particles, by at most one radius a time
                # (from a loose start it may inflate them: hypothesis drew 3 spheres at 0.0625
                # whose second grew from 1.054 to 1.305); with clipped gaps it never shrinks.
                assert np.all(np.isfinite(final.radii) & (final.radii > 0))
                if algorithm.params.get("grow_gaps") == "clip":
                    assert np.all(final.radii >= radii)
            else:
                np.testing.assert_array_equal(final.radii, radii)
            assert np.all(np.isfinite(final.centres)) and np.all(np.isfinite(final.box))
            assert sweeps is None or history.sweeps <= sweeps
            assert math.isfinite(history.final_mean_overlap) and history.final_mean_overlap >= 0
        if not is_junk(state):
            expected, err = call("relaxation", algorithm.expected_sweeps, state, names=("state",))
            assert err is None and (expected is None or expected >= 0)

    run_counted("relaxation", check, n_examples)


@pytest.mark.parametrize("examples", SIZES)
def test_packing_state_and_collective_generation(examples):
    from solderpaste.core.relaxation import PackingState, generate_collective

    @fuzz_settings(examples)
    @given(st.one_of(real_arrays(st.one_of(st.sampled_from(SPECIAL), st.floats(0.1, 2.0))),
                     st.sampled_from(JUNK).map(Junk)),
           maybe_junk(real_arrays(st.floats(-1.0, 5.0))),
           maybe_junk(real_arrays(st.one_of(st.sampled_from(SPECIAL), st.floats(0.5, 20.0)),
                                  max_side=3)),
           st.one_of(st.sampled_from(["walls", "periodic"]), junk),
           st.one_of(st.floats(0.0, 1.2), st.sampled_from(SPECIAL), junk))
    def check(radii, centres, box, boundary, density):
        state, err = call("relaxation", PackingState, unwrap(radii), unwrap(centres),
                          unwrap(box), unwrap(boundary),
                          names=("radii", "radius", "n_particles", "centres", "centre", "box",
                                 "boundary"))
        if is_junk(radii, centres, box, boundary):
            assert err is not None, (radii, centres, box, boundary)
        if err is None:
            assert state.radii.ndim == 1 and state.radii.size >= 2
            assert math.isfinite(state.packing_density) or state.box_volume == math.inf
        state, err = call("relaxation", generate_collective, unwrap(radii),
                          np.random.default_rng(1), initial_density=unwrap(density),
                          boundary=unwrap(boundary),
                          names=("radii", "radius", "n_particles", "initial_density",
                                 "boundary", "box"))
        if is_junk(radii, density, boundary):
            assert err is not None, (radii, density, boundary)
        if err is None:
            assert np.all(np.isfinite(state.centres)) and np.all(np.isfinite(state.box))
            assert state.packing_density == pytest.approx(unwrap(density), rel=1e-9) \
                or not math.isfinite(state.solid_volume)

    run_counted("relaxation", check, examples)


# == regressions: the exact inputs the fuzzers found ===========================================
def _mixture_volume():
    return MODELS["distribution"]["mixture"].volume_weighted()


def _model(kind, name):
    return MODELS[kind][name]


#: (what was called, a word the message must contain). Before the fix each raised a raw
#: numpy/Python exception (ValueError, TypeError, OverflowError), a PluginError naming no
#: argument, or returned a silent NaN / a value for a non-number.
REFUSED = {
    "viscosity phi='abc' (ValueError)":
        (lambda: _model("viscosity", "arrhenius").relative_viscosity("abc"), "phi ="),
    "viscosity phi_m='abc' (ValueError)":
        (lambda: _model("viscosity", "arrhenius").relative_viscosity(0.0, "abc"), "phi_m ="),
    "viscosity phi=None, errors='nan' (silent NaN)":
        (lambda: _model("viscosity", "arrhenius").relative_viscosity(None, errors="nan"),
         "phi ="),
    "viscosity errors=array (ValueError: truth value)":
        (lambda: _model("viscosity", "arrhenius").relative_viscosity(
            0.0, errors=np.array(["raise", "nan"])), "errors ="),
    "viscosity phi (3,) against phi_m (2,) (ValueError: shape mismatch)":
        (lambda: _model("viscosity", "mooney").relative_viscosity([0.1, 0.2, 0.3], [0.6, 0.7]),
         "phi_m"),
    "distribution pdf('abc') (ValueError)":
        (lambda: _model("distribution", "bimodal").pdf("abc"), "r ="),
    "distribution pdf(None) (silent NaN)":
        (lambda: _model("distribution", "bimodal").pdf(None), "r ="),
    "distribution ppf(-1) (message named no argument)":
        (lambda: _model("distribution", "bimodal").ppf(-1), "q ="),
    "distribution sample(10**30) of mixture (OverflowError)":
        (lambda: _model("distribution", "mixture").sample(10**30, np.random.default_rng(7)),
         "n ="),
    "distribution sample(10**30) of equal (ValueError: maximum dimension)":
        (lambda: _model("distribution", "equal").sample(10**30, np.random.default_rng(7)),
         "n ="),
    "distribution fraction_within(weighting=complex array) (ValueError: truth value)":
        (lambda: _model("distribution", "bimodal").fraction_within(
            math.nan, math.nan, weighting=np.array([1 + 1j, 2.0])), "weighting ="),
    "distribution fraction_within low (2,) high (3,) (ValueError: shape mismatch)":
        (lambda: _model("distribution", "normal").fraction_within([0.5, 1.0], [1.0, 2.0, 3.0]),
         "low"),
    "motion displacement(nan) (message named no argument)":
        (lambda: _model("motion", "constant").displacement(math.nan), "t ="),
    "motion t1='1.5' (parsed as a number)":
        (lambda: _model("motion", "constant").turning_points(0.0, "1.5"), "t1 ="),
    "motion sinusoidal turning_points(0, 1.8e308) (OverflowError)":
        (lambda: _model("motion", "sinusoidal").turning_points(0.0, 1.7976931348623157e308),
         "interval"),
    "motion sinusoidal turning_points(1e300, 1e300) (PluginError: a time twice)":
        (lambda: _model("motion", "sinusoidal").turning_points(1e300, 1e300), "interval"),
    "motion sinusoidal displacement(1.8e308) (silent NaN)":
        (lambda: _model("motion", "sinusoidal").displacement(1.7976931348623157e308), "t ="),
    "motion passage_bound(None) (TypeError)":
        (lambda: _model("motion", "sinusoidal").passage_bound(None), "position ="),
    "motion passage_bound(nan) of constant (silent NaN)":
        (lambda: _model("motion", "constant").passage_bound(math.nan), "position ="),
    "motion crossing_counts('abc') (ValueError)":
        (lambda: _model("motion", "constant").crossing_counts("abc", 0.0, 0.0), "positions ="),
    "motion crossing_counts(1+2j) (accepted)":
        (lambda: _model("motion", "constant").crossing_counts(1 + 2j, 0.0, 0.0),
         "positions ="),
    "flow-curve viscosity(None, errors='nan') (silent NaN)":
        (lambda: _model("flow-curve", "carreau").viscosity(None, errors="nan"), "shear_rate ="),
    "flow-curve viscosity('1.5') (parsed as a number)":
        (lambda: _model("flow-curve", "carreau").viscosity("1.5"), "shear_rate ="),
    "flow-curve complex array (imaginary part dropped)":
        (lambda: _model("flow-curve", "newtonian").shear_stress(np.array([1 + 1j, 2.0])),
         "shear_rate ="),
    "resistance squeeze('abc', nan) (ValueError)":
        (lambda: _model("resistance", "jeffrey-onishi").squeeze(math.nan, "abc"), "lam ="),
    "resistance squeeze(1+2j, nan) (TypeError)":
        (lambda: _model("resistance", "jeffrey-onishi").squeeze(1 + 2j, math.nan), "xi ="),
    "resistance squeeze([], [None, 1.0]) (ValueError: shape mismatch)":
        (lambda: _model("resistance", "jeffrey-onishi").squeeze([], [None, 1.0]), "lam ="),
    "resistance in_declared_range(which=None) (accepted)":
        (lambda: _model("resistance", "jeffrey-onishi").in_declared_range(
            math.nan, math.nan, which=None), "which ="),
    "resistance in_declared_range(which=complex array) (ValueError: truth value)":
        (lambda: _model("resistance", "sphere-wall").in_declared_range(
            math.nan, math.nan, which=np.array([1 + 1j, 2.0])), "which ="),
    "resistance error_estimate(which=complex array) (ValueError: truth value)":
        (lambda: _model("resistance", "jeffrey-onishi").error_estimate(
            math.nan, math.nan, which=np.array([1 + 1j, 2.0])), "which ="),
    "resistance force_along radius (2,) against gap (3,) (ValueError: broadcast)":
        (lambda: _model("resistance", "jeffrey-onishi").force_along(
            [1e-5, 2e-5], 1e-5, [1e-6, 2e-6, 3e-6], 1.0, 1.0), "gap"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_regression_refused_with_a_named_parameter(case):
    func, word = REFUSED[case]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(SolderpasteError) as info:
            func()
    assert word in str(info.value)


@pytest.mark.filterwarnings("error::RuntimeWarning")  # (r - mu)/sigma = inf is no overflow
def test_regression_volume_weighted_mixture_density_at_the_largest_floats_is_zero():
    # Was NaN: r**3 * f(r) = inf * 0 for r = inf and r = 1.8e308 (the density has underflowed).
    out = _mixture_volume().pdf([math.inf, 1.7976931348623157e308])
    np.testing.assert_array_equal(out, [0.0, 0.0])


@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_regression_partial_moment_at_the_largest_float_is_the_whole_moment():
    # Was NaN: the normal's recurrence took r**j * f(r) = inf * 0 at r = 1.8e308.
    d = _mixture_volume()
    assert d.partial_moment(0, 1.7976931348623157e308) == pytest.approx(1.0, rel=1e-12)
    normal = MODELS["distribution"]["normal"]
    assert normal.partial_moment(3, 1.7976931348623157e308) == \
        pytest.approx(normal.moment(3), rel=1e-12)


# -- found at drawn parameters ------------------------------------------------------------------
def test_regression_bimodal_whose_large_radius_overflows_is_refused_by_name():
    with pytest.raises(SolderpasteError, match="size_ratio"):
        solderpaste.load("distribution", "bimodal", radius=1.0, size_ratio=5e-324,
                         number_fraction=1.0)  # f rho + 1 - f rounded to 0: a ZeroDivision
    with pytest.raises(SolderpasteError, match="size_ratio"):
        solderpaste.load("distribution", "bimodal", radius=1e300, size_ratio=1e-10,
                         number_fraction=1.0)  # an infinite large radius


@pytest.mark.parametrize("f", [1.0, 1 - 1e-16, 1 - 2e-16, 1 - 1e-15, 0.9999999])
@pytest.mark.parametrize("rho", [1.0, 0.999, 1e-50, 1e-110])
def test_regression_bimodal_volume_view_has_a_fraction_in_the_unit_interval(f, rho):
    # never a fraction rounded above 1; all small where there are no large ones (where the
    # small ones' r^3 underflows too, there is no volume to weight by: said so, not 0/0)
    d = solderpaste.load("distribution", "bimodal", radius=1.0, size_ratio=rho,
                         number_fraction=f, radius_of="large")
    if f == 1.0 and rho == 1e-110:
        with pytest.raises(SolderpasteError, match="weighted view"):
            d.volume_weighted()
        return
    view = d.volume_weighted()
    assert 0.0 <= view.equivalent.number_fraction <= 1.0
    if f == 1.0:
        assert view.equivalent.number_fraction == 1.0


def test_regression_bimodal_of_one_size_and_a_huge_ratio_has_no_spread():
    # all small, the large radius 4.5e307 m: (large - small) ** 2 raised OverflowError
    d = solderpaste.load("distribution", "bimodal", radius=1.0,
                         size_ratio=2.2250738585072014e-308, number_fraction=1.0)
    assert d.variance == 0.0 and d.std == 0.0 and d.mean == pytest.approx(1.0)
    both = solderpaste.load("distribution", "bimodal", radius=1e200, size_ratio=1e-10,
                            number_fraction=0.5, radius_of="large")
    assert both.variance == math.inf  # 0.25 (1e200)^2, beyond the floats: inf, not an error


def test_regression_lognormal_of_a_huge_relative_spread_is_built():
    # (std/mean)^2 overflowed; ln(1 + x^2) is 2 ln x + ln(1 + 1/x^2) there
    d = solderpaste.load("distribution", "lognormal", mean=1e-200, std=1e-40)
    assert d.log_scale == pytest.approx(math.sqrt(2 * math.log(1e160)), rel=1e-14)
    assert d.mean == pytest.approx(1e-200, rel=1e-9)


def test_regression_normal_far_from_its_truncation_has_its_parents_spread():
    d = solderpaste.load("distribution", "normal", mean=1.0, std=5e-324)
    assert d.std == 0.0 or d.std == 5e-324  # a = -inf gave nan
    assert solderpaste.load("distribution", "normal", mean=1.0, std=1e-3).std == \
        pytest.approx(1e-3, rel=1e-15)


def test_regression_normal_negative_moments_diverge_however_small_its_density_at_zero():
    # the density at 0 is positive but underflows beyond mean/std ~ 38: the moments of
    # order <= -1 diverge all the same (they came out finite, or raised OverflowError)
    for std in (0.2, 0.02):
        d = solderpaste.load("distribution", "normal", mean=1.0, std=std)
        assert d.moment(-1.0) == math.inf and d.moment(-1e300) == math.inf
        assert math.isfinite(d.moment(-0.5))


def test_regression_lognormal_density_far_in_its_tail_is_zero_not_nan():
    d = solderpaste.load("distribution", "lognormal", mean=1.0, std=5e-6)
    assert d.pdf(5e-324) == 0.0 and d.pdf(0.5) == 0.0 and d.pdf(1.0) > 0.0


def test_regression_a_lone_atoms_volume_weight_is_one():
    d = solderpaste.load("distribution", "lognormal", mean=17.78279410038923, std=0.0)
    radii, probs = d.volume_weighted().atoms()
    assert radii.size == 1 and probs[0] == 1.0  # r^3 / E[R^3] rounded above 1


def test_regression_a_volume_weighting_that_cannot_be_made_names_weighting():
    d = solderpaste.load("distribution", "equal", radius=1e-120)  # r^3 underflows
    with pytest.raises(SolderpasteError, match="weighting = 'volume'"):
        d.fraction_within(0.0, 1.0, weighting="volume")
    with pytest.raises(SolderpasteError, match="weighting = 'volume'"):
        d.morris_rule(1e-4, weighting="volume")
    assert d.fraction_within(0.0, 1.0) == 1.0


def test_regression_sengun_fluidity_ratio_below_one_is_refused():
    # rho / fluidity_ratio is the fluidity limit: a ratio below 1 put it above the loose
    # packing (2.0 for rho = 0.5 and a ratio of 0.25)
    with pytest.raises(SolderpasteError, match="fluidity_ratio"):
        solderpaste.load("viscosity", "sengun", fluidity_ratio=0.25)
    model = solderpaste.load("viscosity", "sengun", fluidity_ratio=1.0)
    assert model.max_packing_from_density(0.6) == 0.6


def test_regression_thomas_beyond_the_floats_is_not_nan_and_its_log_is_finite():
    import mpmath

    silent = solderpaste.load("viscosity", "thomas", a2=0.0, b=0.0, c=710.0)
    assert silent.relative_viscosity(1.0) == 3.5  # 0 * exp(710) was NaN
    steep = solderpaste.load("viscosity", "thomas", a2=3.0, b=1e-10, c=720.0)
    for phi in (0.5, 1.0):  # b exp(c phi) finite though exp(c phi) overflows; its log finite
        exact = mpmath.log(1 + 2.5 * phi + 3.0 * phi ** 2 + 1e-10 * mpmath.e ** (720.0 * phi))
        assert steep.log_relative_viscosity(phi) == pytest.approx(float(exact), rel=1e-14)
    assert steep.relative_viscosity(1.0) == pytest.approx(
        float(mpmath.mpf(1e-10) * mpmath.e ** 720 + 6.5), rel=1e-12)


def test_regression_a_degenerate_lognormal_quantile_is_its_atom():
    d = solderpaste.load("distribution", "lognormal", mean=0.31622776601683794, std=0.0)
    atom = d.support[0]
    assert d.ppf(0.5) == atom and d.isf(0.3) == atom and d.median == atom


def test_regression_partial_moment_near_zero_is_not_negative():
    # Was -2.38e-42: the recurrence's rounding near r = 0 (an integral of s^k f(s) >= 0).
    out = _mixture_volume().partial_moment(0, [1.380649e-23])
    assert out.shape == (1,) and out[0] >= 0.0


@pytest.mark.parametrize("name", ["jeffrey-onishi-near-field", "sphere-wall", "thesis-asymptote",
                                  "jeffrey-onishi"])
def test_regression_an_isolated_pair_has_stokes_drag(name):
    # xi = inf is an isolated pair (core/resistance.py): X = Y = 1. Was -inf (near-field
    # squeeze), NaN (near-field shear), and a ParameterError naming the internal 'gap_ratio'
    # (sphere-wall shear).
    model = MODELS["resistance"][name]
    lam = math.inf if model.wall_only else 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert model.squeeze(math.inf, lam) == 1.0
        assert model.shear(math.inf, lam) == 1.0
        assert model.error_estimate(math.inf, lam) == 0.0


def test_regression_thesis_asymptote_at_a_huge_size_ratio_is_the_wall_limit():
    # Was NaN under errors="raise": lam**2/(1 + lam)**3 = inf/inf at lam = 1.8e308.
    model = MODELS["resistance"]["thesis-asymptote"]
    lam = 1.7976931348623157e308
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        squeeze = model.squeeze(1.0, lam)
        # (6.23): the factor tends to 8/15 and ln(1/epsilon) to ln 4 - ln lam - ln xi, which
        # is negative, so no resistance: refused, or NaN with errors="nan".
        with pytest.raises(SolderpasteError, match="not a positive resistance"):
            model.shear(1.0, lam)
        assert np.isnan(model.shear(1.0, lam, errors="nan"))
    # (6.21): X11A -> 2/((1 + lam) xi), a vanishing sphere-1 force.
    assert squeeze == pytest.approx(2.0 / lam, rel=1e-12)


def test_regression_a_pair_at_rest_feels_no_force_even_when_mu_a_overflows():
    # Was NaN: 6 pi mu a1 = inf for mu = a1 = 1e300, times velocity 0.
    model = MODELS["resistance"]["jeffrey-onishi"]
    assert model.force_along(1e300, 1e300, 1e299, 0.0, 1e300) == 0.0


# Regression: with max_sweeps=None and a tolerance below what rounding reaches (1e-300),
# the shrink factor 1/(1 - 0.2 mean_overlap) rounded to 1.0 and the loop never ended.
def test_clarke_wiley_stops_with_a_tolerance_below_rounding():
    from solderpaste.core.relaxation import generate_collective

    rng = np.random.default_rng(0)
    state = generate_collective(1.0 + 0.2 * rng.random(4), rng, initial_density=0.5)
    algorithm = MODELS["relaxation"]["clarke-wiley"]
    global HANG_S
    saved, HANG_S = HANG_S, 5.0
    try:
        out, err = call("relaxation", algorithm.relax, state, rng, tolerance=1e-300,
                        names=("tolerance",))
    finally:
        HANG_S = saved
    assert err is not None or not out[1].converged


# Regression (found by this fuzz; was a raw or unnamed error in core/relaxation.py).
def test_collective_generation_refuses_complex_radii():
    from solderpaste.core.relaxation import generate_collective

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(SolderpasteError, match="radii"):
            generate_collective(np.array([1 + 1j, 2.0]), np.random.default_rng(1))


# Regression (found by this fuzz; was a raw or unnamed error in core/relaxation.py).
def test_collective_generation_refuses_a_subnormal_density_by_name():
    from solderpaste.core.relaxation import generate_collective

    with pytest.raises(SolderpasteError, match="initial_density"):
        generate_collective([1.0, 1.0], np.random.default_rng(1), initial_density=5e-324)


# Regression (found by this fuzz; was a raw or unnamed error in core/relaxation.py).
def test_packing_state_refuses_an_array_boundary():
    from solderpaste.core.relaxation import generate_collective

    with pytest.raises(SolderpasteError, match="boundary"):
        generate_collective([1.0, 1.0], np.random.default_rng(1),
                            boundary=np.array([1 + 1j, 2.0]))


# Regression (found by this fuzz; was a raw or unnamed error in core/relaxation.py).
def test_collective_generation_refuses_radii_whose_volume_overflows_by_name():
    from solderpaste.core.relaxation import generate_collective

    with pytest.raises(SolderpasteError, match="radi"):
        generate_collective([1e300, 1e300], np.random.default_rng(1))


@pytest.mark.parametrize("k,r", [(1e300, None), (-1e300, None), (-7.5, 1e-300)])
def test_regression_a_moment_that_overflows_is_inf(k, r):
    # Was a raw OverflowError from the quadrature's Python s ** k (normal.moment(+-1e300);
    # mixture.partial_moment(-7.5, 1e-300)): E[R^k] is inf there (the density is positive
    # at 0 and beyond 1 m).
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if r is None:
            assert MODELS["distribution"]["normal"].moment(k) == math.inf
        else:
            assert not math.isnan(MODELS["distribution"]["mixture"].partial_moment(k, r))


def test_regression_mixture_moment_of_a_huge_negative_order_is_inf():
    # Was a raw OverflowError: equal's Python float power 2e-5 ** -1e300 (the mixture's atom).
    # E[R^k] = inf: the mixture's normal component has a density > 0 at r = 0.
    assert MODELS["distribution"]["mixture"].moment(-1e300) == math.inf
    assert MODELS["distribution"]["equal"].moment(-1e300) == 1.0  # radius 1: 1^k
    assert MODELS["distribution"]["equal"].replace(radius=2e-5).moment(-1e300) == math.inf
    out = MODELS["distribution"]["equal"].replace(radius=2e-5).partial_moment(-1e300, [0.0, 1.0])
    np.testing.assert_array_equal(out, [0.0, math.inf])


def test_regression_lognormal_moment_that_overflows_is_inf():
    # Was a raw OverflowError from math.exp(k t + k^2 s^2/2) (k = 700: exponent ~ 1e3).
    d = MODELS["distribution"]["lognormal"]
    assert d.moment(700.0) == math.inf and d.moment(-700.0) == math.inf
    assert d.moment(1.7976931348623157e308) == math.inf  # not -inf + inf = NaN


@pytest.mark.parametrize("k", [-1.0, -4.5, -7.5])
def test_regression_a_divergent_negative_moment_is_inf_not_a_quadrature_number(k):
    # E[R^k] = int_0 s^k f(s) ds diverges for k <= -1 where f(0) > 0 (the truncated normal:
    # f(0) = 7.4e-6 for N(1, 0.2^2)). Quadrature returned 1.047 (k = -1) and -6.1e22
    # (k = -4.5: the volume-weighted normal's moment(-7.5) was negative).
    normal = MODELS["distribution"]["normal"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert normal.moment(k) == math.inf
        assert normal.volume_weighted().moment(k - 3.0) == math.inf
        np.testing.assert_array_equal(normal.partial_moment(k, [0.0, 1e-300, 1.0]),
                                      [0.0, math.inf, math.inf])


def test_regression_partial_moment_of_a_negative_order_at_the_smallest_subnormal():
    # Was NaN: s^k overflows to inf for s = 5e-324, k = -0.5 (inf * f = NaN in quad). Near 0
    # the integral is f(0) r^(k+1)/(k+1) (f flat there), f(0) = pdf(0).
    normal = MODELS["distribution"]["normal"]
    f0 = float(normal.pdf(0.0))
    for k in (-0.5, -0.999):
        got = normal.partial_moment(k, [5e-324, 1e-300])
        np.testing.assert_allclose(got, f0 * np.array([5e-324, 1e-300]) ** (k + 1) / (k + 1),
                                   rtol=1e-6)


def test_regression_sphere_wall_force_at_the_largest_gap_is_stokes_drag():
    # Was a hang (PairResistance.force_along(2, inf, 1.8e308, 2, 2), test_resistance_forces):
    # Brenner's series at delta/a = 9e307 took sinh(alpha) = inf, so every term was NaN and
    # the loop never met its tolerance. Far from the wall F* -> 1: 6 pi mu a U.
    model = MODELS["resistance"]["sphere-wall"]
    out, err = call("resistance", model.force_along, 2, math.inf, 1.7976931348623157e308, 2, 2,
                    names=("gap",))
    assert err is None and out == pytest.approx(6.0 * math.pi * 2 * 2 * 2, rel=1e-15)


def test_regression_brenner_series_far_from_the_wall_is_lorentzs_reflection():
    # Was rounding noise: sinh(alpha) times a difference of nearly equal numbers gave
    # F* = 0.98 at delta/a = 1e8 (so (F* - 1)(1 + e) = -1.6, not 9/8), 1.18 at 1e16 and 0.0
    # at 1e50. Lorentz (1907): F* = 1 + (9/8) a/h + O((a/h)^2), h = a (1 + delta/a).
    from solderpaste.hydrodynamics.wall import normal_resistance_exact

    e = 1e8
    assert (normal_resistance_exact(e) - 1.0) * (1.0 + e) == pytest.approx(9 / 8, rel=1e-6)
    for e in (1e16, 1e50, 1e200, 1.7976931348623157e308):
        assert normal_resistance_exact(e) == 1.0


def test_regression_a_force_whose_prefactor_overflows_is_not_nan():
    # Was NaN (test_resistance_forces): 6 pi mu a1 U = -inf for mu = 1.8e308, a1 = 1e300,
    # times X11A = 2 lam^2/((1 + lam)^3 xi) = 0 (lam = 1e-307: it underflows). The product is
    # now taken in log space where it over- or underflows: 0 here (the resistance is 0 in
    # float64), and a finite force where only the partial product overflowed.
    model = MODELS["resistance"]["thesis-asymptote"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = model.force_along([1e300], 1e-7, 1e300, -1.0, 1.7976931348623157e308)
        assert out.shape == (1,) and out[0] == 0.0
        jo = MODELS["resistance"]["jeffrey-onishi"]
        # the same xi = 0.1, lam = 1: 6 pi mu a1 = 6 pi 1e300 1e10 overflowed, times U = 1e-20
        ref = jo.force_along(1e-5, 1e-5, 1e-6, 1.0, 1.0)
        assert jo.force_along(1e10, 1e10, 1e9, 1e-20, 1e300) == pytest.approx(ref * 1e295,
                                                                               rel=1e-12)


# == the figure ==================================================================================
#: The planned minimum per family of a quick run (the sum of the run_counted targets; each
#: call of a method counts once, so the counts are well above these).
PLANNED = {"viscosity": 2 * EXAMPLES, "distribution": 4 * EXAMPLES, "motion": 3 * EXAMPLES,
           "flow-curve": EXAMPLES, "resistance": 2 * EXAMPLES, "relaxation": EXAMPLES}


def test_every_family_was_fuzzed_and_the_counts_reached_the_plan(request):
    ran = {item.name for item in request.session.items}
    if not all(f"{t}[quick]" in ran for t in ("test_viscosity_methods", "test_motion_strokes",
                                               "test_relaxation_relax")):
        pytest.skip("runs with the whole module only")
    for family, planned in PLANNED.items():
        assert TRIED[family] >= planned, (family, TRIED[family], planned)
    # every family but those left out was fuzzed at drawn parameters too, a good share
    for family in set(KINDS) - UNDRAWN_KINDS:
        assert DRAWN[family] >= 0.2 * EXAMPLES, (family, DRAWN[family])
