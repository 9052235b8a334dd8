"""Support for the example gallery: quick settings and the thesis' value beside ours.

Every example under ``examples/gallery/`` reproduces one figure or table of the thesis. It
runs with full settings by default; with the environment variable ``SOLDERPASTE_QUICK=1``
(set by CI and by the test suite) it runs with smaller settings (fewer particles, seeds or
grid points) so the whole gallery stays within a few minutes. :func:`pick` chooses between
the two, and :func:`compare` prints the thesis' value beside ours with a plain verdict.

This module imports only the standard library (numpy and matplotlib where it draws); it is
not needed by any study.

Examples
--------
>>> from solderpaste.gallery import Comparison, compare
>>> table = compare([Comparison("packing density", thesis=0.602, ours=0.6066, rtol=0.01,
...                             source="5.4.1 A")], echo=False)
>>> "agrees" in table
True
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TypeVar

__all__ = ["QUICK_VARIABLE", "Comparison", "compare", "packing_views", "pick", "quick"]

#: The environment variable that selects the quick settings.
QUICK_VARIABLE = "SOLDERPASTE_QUICK"

T = TypeVar("T")


def quick() -> bool:
    """True when the gallery runs with quick settings (``SOLDERPASTE_QUICK`` is set to a
    true value: ``1``, ``true``, ``yes`` or ``on``, in any case)."""
    return os.environ.get(QUICK_VARIABLE, "").strip().lower() in {"1", "true", "yes", "on"}


def pick(full: T, quick: T) -> T:  # noqa: A002 - the keyword reads as the mode it is for
    """``full`` normally, ``quick`` under quick settings (see :func:`quick`).

    Examples
    --------
    >>> n_particles = pick(3000, quick=500)
    """
    return quick if _quick_mode() else full


_quick_mode = quick


@dataclass(frozen=True)
class Comparison:
    """One value of the thesis beside ours.

    Parameters
    ----------
    quantity : str
        What is compared, with its unit where it has one ("packing density", "A omega^2
        [m/s2]").
    thesis : float
        The thesis' value, in the units named in ``quantity``.
    ours : float
        Our value, in the same units.
    spread : float, optional
        The standard deviation of ours over seeds, where ours is a mean over seeds.
    rtol : float
        Relative difference within which the two are said to agree.
    atol : float
        Absolute difference within which the two are said to agree (for values near zero).
    source : str
        Where in the thesis the value is printed ("Table 5.1", "Figure 5.18", "(3.12)").
    why : str
        Why the two differ where they do: the reading of the thesis that explains it.
    """

    quantity: str
    thesis: float
    ours: float
    spread: float | None = None
    rtol: float = 0.01
    atol: float = 0.0
    source: str = ""
    why: str = ""

    @property
    def difference(self) -> float:
        """``ours - thesis``."""
        return float(self.ours) - float(self.thesis)

    @property
    def relative_difference(self) -> float:
        """``(ours - thesis) / |thesis|``; nan where the thesis' value is zero."""
        thesis = float(self.thesis)
        return self.difference / abs(thesis) if thesis != 0.0 else math.nan

    @property
    def agrees(self) -> bool:
        """Whether ``|ours - thesis| <= atol + rtol |thesis|`` (never for a non-finite ours)."""
        if not math.isfinite(float(self.ours)):
            return False
        return abs(self.difference) <= self.atol + self.rtol * abs(float(self.thesis))

    def row(self) -> tuple[str, str, str, str, str, str]:
        """The printed row: quantity, source, thesis, ours, difference, verdict (a relative
        difference below 0.1 % is printed as a plain fraction, e.g. ``+2.0e-16``)."""
        ours = _number(self.ours)
        if self.spread is not None:
            ours += f" ± {_number(self.spread)}"
        rel = self.relative_difference
        if not math.isfinite(rel):
            diff = f"{self.difference:+.3g}"
        elif abs(rel) >= 1e-3:
            diff = f"{100 * rel:+.1f} %"
        else:
            diff = f"{rel:+.1e}"
        tol = f"{100 * self.rtol:g} %" if self.rtol else f"{self.atol:g}"
        verdict = f"agrees (within {tol})" if self.agrees else f"differs (beyond {tol})"
        return self.quantity, self.source, _number(self.thesis), ours, diff, verdict


def _number(value: float) -> str:
    value = float(value)
    if not math.isfinite(value):
        return str(value)
    return f"{value:.4g}"


def compare(rows: Iterable[Comparison], *, title: str = "", echo: bool = True) -> str:
    """Print (``echo``) and return a table of the thesis' values beside ours.

    Each row says whether the two agree within the row's tolerance; the rows that differ
    are followed by their explanation (``why``). Under quick settings the table says so,
    since fewer particles or seeds widen the spread.

    Parameters
    ----------
    rows : iterable of Comparison
        The values compared.
    title : str
        A heading printed above the table.
    echo : bool
        Print the table as well as returning it.

    Returns
    -------
    str
        The table as text.
    """
    rows = list(rows)
    header = ("quantity", "source", "thesis", "ours", "difference", "verdict")
    cells = [header, *(r.row() for r in rows)]
    widths = [max(len(c[i]) for c in cells) for i in range(len(header))]
    lines = [title] if title else []
    if _quick_mode():
        lines.append(f"(quick settings, {QUICK_VARIABLE}=1: fewer particles, seeds or points "
                     "than the full run, so a wider spread)")
    for i, c in enumerate(cells):
        lines.append("  ".join(v.ljust(w) for v, w in zip(c, widths)).rstrip())
        if i == 0:
            lines.append("  ".join("-" * w for w in widths))
    notes = [r for r in rows if r.why]
    for r in notes:
        lines.append(f"* {r.quantity}: {r.why}")
    text = "\n".join(lines)
    if echo:
        print(text)
    return text


def packing_views(centre, radius, box, *, shade: str = "0.75"):
    """The two views of a packing the chapter 5 pages draw: every particle as a dot in the
    box (area growing with its radius, coloured by height), and the circles the middle plane
    ``z = H/2`` cuts, in the box's outline.

    Parameters
    ----------
    centre : array_like, shape (N, 3) [any length unit]
        Particle centres, in the unit of ``radius`` (mean radii on the pages).
    radius : array_like, shape (N,) [as centre]
        Particle radii.
    box : array_like, shape (3,) [as centre]
        Box lengths ``L, W, H``.
    shade : str
        Grey level of the cut circles.

    Returns
    -------
    fig, ax3, ax2, cut_radius
        The figure, its 3-D and 2-D axes (for their titles) and the radii of the cut circles
        (in the unit of ``radius``).
    """
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.patches import Circle, Rectangle

    centre, radius, box = np.asarray(centre), np.asarray(radius), np.asarray(box)
    fig = plt.figure(figsize=(12, 5.6))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.scatter(*centre.T, s=6 * radius ** 2, c=centre[:, 2], cmap="viridis", linewidths=0)
    ax3.set_box_aspect(tuple(box))  # a copy: matplotlib scales the array in place
    for axis in "xyz":
        getattr(ax3, f"set_{axis}label")(f"{axis} [mean radii]")
    ax2 = fig.add_subplot(1, 2, 2)
    d = centre[:, 2] - box[2] / 2.0
    cut = np.abs(d) < radius
    cut_radius = np.sqrt(radius[cut] ** 2 - d[cut] ** 2)
    for (x, y, _), r in zip(centre[cut], cut_radius):
        ax2.add_patch(Circle((x, y), r, facecolor=shade, edgecolor="0.2", linewidth=0.5))
    ax2.add_patch(Rectangle((0, 0), box[0], box[1], fill=False, edgecolor="k"))
    ax2.set_xlim(-0.02 * box[0], 1.02 * box[0])
    ax2.set_ylim(-0.02 * box[1], 1.02 * box[1])
    ax2.set_aspect("equal")
    ax2.set_xlabel("x [mean radii]")
    ax2.set_ylabel("y [mean radii]")
    return fig, ax3, ax2, cut_radius
