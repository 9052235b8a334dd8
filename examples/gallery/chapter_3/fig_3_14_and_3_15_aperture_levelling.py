r"""
Figures 3.14 and 3.15 — how often each position of an aperture is levelled
==========================================================================

The schematics 3.14 (amplitude 0.15 mm as :math:`S_1` against 0.25 mm as :math:`S_2`, at
100 Hz) and 3.15 (0.15 mm at 100 Hz against 150 Hz), all at 20 mm/s, show the tip passing
over an aperture forward and backward: each pass levels the paste beneath it. The thesis
states (3.2.4) that for :math:`S_1` position *a* is levelled once and *b* three times (two
forward, one backward); for :math:`S_2` both are levelled five times (three forward, two
backward); and that a higher frequency levels more. Both figures are one computation, the
``aperture-levelling`` study over the grid amplitude × frequency: exact forward and backward
passes of every position of a 0.4 mm aperture, and the exact mean number of backward
strokes per position

.. math:: w = \frac{s - \arctan s}{\pi}, \qquad s = \sqrt{(A\omega/V_0)^2 - 1},

which the counted mean must reproduce (every position gets :math:`\lceil w\rceil - 1` or
:math:`\lceil w\rceil` backward strokes).
"""

# %%
# The scene: the aperture from 2 mm to 2.4 mm along the stroke, well past its start.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

ds = solderpaste.run({
    "study": "aperture-levelling",
    "title": "Thesis Figures 3.14, 3.15: aperture levelling at 20 mm/s",
    "models": {"motion": {"name": "sinusoidal", "speed": "20 mm/s",
                          "amplitude": ["0.15 mm", "0.25 mm"],
                          "frequency": ["100 Hz", "150 Hz"]}},
    "parameters": {"aperture_start": "2 mm", "aperture_width": "0.4 mm",
                   "num_positions": pick(4000, quick=400), "backward_strokes_needed": 1},
})

# %%
# Forward, backward and total levellings across the aperture, one panel per setting:
# Figure 3.14 is the 100 Hz pair, Figure 3.15 the 0.15 mm pair.
fig = draw(ds, "counts")

# %%
# The thesis beside ours: the most common levelling of the aperture (a position marked by
# eye lands on it) and its split into forward and backward passes, the fewest levellings
# anywhere, and the counted mean backward strokes against the exact :math:`w`.


def modal(values):
    u, n = np.unique(values, return_counts=True)
    return int(u[np.argmax(n)]), float(n.max() / values.size)


def at(amplitude, frequency):
    return ds.sel(amplitude=amplitude, frequency=frequency)


s1, s2, fast = at(0.15e-3, 100.0), at(0.25e-3, 100.0), at(0.15e-3, 150.0)
rows = []
for name, sub, thesis_total, thesis_fwd, thesis_bwd in (
        ("S1 (0.15 mm, 100 Hz) position b", s1, 3, 2, 1),
        ("S2 (0.25 mm, 100 Hz) positions a, b", s2, 5, 3, 2)):
    total, share = modal(sub["levelling_count"].values)
    where = sub["levelling_count"].values == total
    rows += [Comparison(f"levellings, {name} ({share:.0%} of the aperture)",
                        thesis=thesis_total, ours=total, rtol=0.0, source="Figure 3.14"),
             Comparison(f"forward levellings, {name}", thesis=thesis_fwd,
                        ours=modal(sub["forward_count"].values[where])[0], rtol=0.0,
                        source="Figure 3.14"),
             Comparison(f"backward levellings, {name}", thesis=thesis_bwd,
                        ours=modal(sub["backward_count"].values[where])[0], rtol=0.0,
                        source="Figure 3.14")]
rows.append(Comparison("fewest levellings, S1 (position a)", thesis=1,
                       ours=int(s1["levelling_count"].min()), rtol=0.0, source="Figure 3.14",
                       why="every position is passed backward at least once: exactly "
                       "w = 1.03 > 1 backward strokes per position at 0.15 mm and 100 Hz, "
                       "which sits on the n = 1 border of (3.24), A omega/(V0 pi) = 1.5 (the "
                       "thesis' approximation gives w = 1.0); a position levelled only once "
                       "would need no backward stroke"))
rows.append(Comparison("mean levellings, 150 Hz over 100 Hz at 0.15 mm (> 1: more)",
                       thesis=float(fast["strokes_per_position_exact"] * 2 + 1)
                       / float(s1["strokes_per_position_exact"] * 2 + 1),
                       ours=float(fast["levelling_count"].mean() / s1["levelling_count"].mean()),
                       rtol=0.01, source="Figure 3.15 (closed form 1 + 2w)"))
for (a, f) in ((0.15e-3, 100.0), (0.25e-3, 100.0), (0.15e-3, 150.0), (0.25e-3, 150.0)):
    sub = at(a, f)
    rows.append(Comparison(f"mean backward strokes, {a * 1e3:g} mm, {f:g} Hz",
                           thesis=float(sub["strokes_per_position_exact"]),
                           ours=float(sub["mean_backward_count"]),
                           # the aperture spans whole cycles (V0/f = 0.2, 0.133 mm), so
                           # the counted mean is off only by the cells at the band edges
                           rtol=4.0 / ds.sizes["position"],
                           source="closed form w = (s - arctan s)/pi"))
compare(rows, title="Figures 3.14, 3.15: levellings of a 0.4 mm aperture at 20 mm/s")
