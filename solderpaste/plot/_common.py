"""Small helpers shared by the figure modules (matplotlib is not imported here)."""

from __future__ import annotations

__all__ = ["axis_label", "label_points", "label_sparse_log", "log_floor", "not_computed",
           "not_shown", "place_legend", "plain_log_ticks"]


def axis_label(var, units: str | None = None) -> str:
    """``long_name [units]`` of a Dataset variable, for an axis."""
    return f"{var.attrs.get('long_name', var.name)} [{units or var.attrs.get('units', '')}]"


def not_computed(ax, *names: str) -> None:
    """Say on an empty axis which outputs the scene must ask for to fill it."""
    ax.text(0.5, 0.5, "not computed: add " + ", ".join(repr(n) for n in names)
            + "\nto [outputs] variables", ha="center", va="center", transform=ax.transAxes)
    ax.set_axis_off()


def not_shown(ax, count: int, what: str = "points", why: str = "undefined (NaN) or <= 0",
              details=(), *, corner: str = "lower left") -> None:
    """Say on ``ax`` how many of its ``what`` are not drawn, and ``why`` (a log axis has no
    place for values <= 0): ``"3 points undefined (NaN) or <= 0: not shown"``, followed by
    the per-curve ``details`` in brackets. Nothing where ``count`` is 0. ``corner`` is
    ``"lower left"`` or ``"lower right"``, the one the figure's curves leave free."""
    if not count:
        return
    text = f"{count} {what} {why}: not shown"
    if details:
        text += " (" + "; ".join(details) + ")"
    right = corner == "lower right"
    ax.text(0.99 if right else 0.01, 0.01, text, transform=ax.transAxes, fontsize=6,
            va="bottom", ha="right" if right else "left", color="0.3", wrap=True)


def plain_log_ticks(axis, decades: float = 2.0) -> None:
    """Plain numbers (50, 60, 90, not 5x10^1) on a log ``axis`` (``ax.xaxis`` or ``ax.yaxis``)
    spanning at most ``decades`` decades, the minor ticks labelled too where the axis spans
    less than one decade (it may hold no major tick); a wider axis keeps its powers of ten."""
    import math

    from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter

    low, high = sorted(axis.get_view_interval())
    if not (low > 0 and math.isfinite(high)) or math.log10(high / low) > decades:
        axis.set_minor_formatter(NullFormatter())  # the labelled minor ticks overlap
        return
    plain = ScalarFormatter()
    plain.set_scientific(False)
    axis.set_major_formatter(plain)
    if math.log10(high / low) < 1.0:
        axis.set_minor_locator(LogLocator(subs="all"))
        minor = ScalarFormatter()
        minor.set_scientific(False)
        axis.set_minor_formatter(minor)
    else:
        axis.set_minor_formatter(NullFormatter())


def place_legend(ax, handles=None, labels=None, *, most_inside: int = 4, fontsize=7, **kwargs):
    """The legend of ``ax`` where it covers no data: ``loc="best"`` for at most
    ``most_inside`` entries, else outside the axes, to their right. Returns the legend
    (``None`` where there is nothing to list)."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    if len(handles) <= most_inside:
        return ax.legend(handles, labels, loc="best", fontsize=fontsize, **kwargs)
    return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                     borderaxespad=0.0, fontsize=fontsize, **kwargs)


def label_sparse_log(axis, decades: float = 2.0) -> None:
    """Plain labels on the minor ticks 2, 3 and 5 of a log ``axis`` spanning at most
    ``decades`` decades (30-300 Hz otherwise shows the one power of ten 100 alone); call it
    after :func:`plain_log_ticks`. A wider axis is left as it is."""
    import math

    from matplotlib.ticker import LogLocator, ScalarFormatter

    low, high = sorted(axis.get_view_interval())
    if not (low > 0 and math.isfinite(high)) or math.log10(high / low) > decades:
        return
    axis.set_minor_locator(LogLocator(subs=(2.0, 3.0, 5.0)))
    minor = ScalarFormatter()
    minor.set_scientific(False)
    axis.set_minor_formatter(minor)


def log_floor(values):
    """A power of ten a decade below the smallest positive of ``values`` (``None`` if none
    is positive): where the exact zeros are drawn on a log axis."""
    import numpy as np

    values = np.asarray(values, dtype=float)
    positive = values[np.isfinite(values) & (values > 0)]
    if not positive.size:
        return None
    return 10.0 ** (np.floor(np.log10(positive.min())) - 1.0)


def label_points(ax, labels, x, y) -> None:
    """Label each point of a work-precision curve with its knob; points of the same value (an
    adaptive rule meeting several tolerances at its first pass) get one label,
    ``first...last``."""
    start = 0
    for k in range(1, len(labels) + 1):
        if k < len(labels) and y[k] == y[start]:
            continue
        text = labels[start] if k - 1 == start else f"{labels[start]}...{labels[k - 1]}"
        ax.annotate(text, (x[start], y[start]), fontsize=6, textcoords="offset points",
                    xytext=(3, 3), annotation_clip=False)
        start = k
