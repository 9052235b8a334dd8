"""Error-free transformations of floats shared by the models' extreme-case formulas."""

from __future__ import annotations

__all__ = ["two_product_error"]

#: Veltkamp's splitting constant ``2^27 + 1``.
SPLIT = 134217729.0


def two_product_error(a, b, p):
    """The rounding error ``a b - p`` of ``p = fl(a b)``, exactly (Dekker's two-product, by
    Veltkamp's split of each factor into 26-bit halves): ``a b = p + e``.

    Exact where neither factor exceeds about ``2^995`` (the split overflows beyond) and ``|p|``
    is at least about ``2^-969`` (the partial products underflow below); floats or arrays,
    element by element. The caller keeps to that range, or ignores ``e`` outside it.
    """
    ah = a * SPLIT
    ah = ah - (ah - a)
    al = a - ah
    bh = b * SPLIT
    bh = bh - (bh - b)
    bl = b - bh
    return ((ah * bh - p) + ah * bl + al * bh) + al * bl
