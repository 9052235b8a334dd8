"""The error-free product shared by the viscosity and flow-curve formulas, against exact
rational arithmetic."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from solderpaste.core.floats import two_product_error

# Factors up to 2^995 whose product stays at least 2^-969 (the documented range).
FACTORS = st.floats(min_value=2.0 ** -480, max_value=2.0 ** 480)


@settings(max_examples=500, deadline=None)
@given(FACTORS, FACTORS, st.booleans(), st.booleans())
def test_the_product_plus_its_error_is_exactly_the_product(a, b, neg_a, neg_b):
    a, b = (-a if neg_a else a), (-b if neg_b else b)
    p = a * b
    e = two_product_error(a, b, p)
    assert Fraction(p) + Fraction(e) == Fraction(a) * Fraction(b)


def test_arrays_are_taken_element_by_element():
    a, b = 9.821718891880378, np.array([0.10045073642544625, 3.0, 0.1])
    p = a * b
    e = two_product_error(a, b, p)
    for bi, pi, ei in zip(b, p, e):
        assert Fraction(pi) + Fraction(ei) == Fraction(a) * Fraction(bi)
    assert np.any(e != 0.0)
