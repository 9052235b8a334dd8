r"""
Figure 3.13 — the effect of frequency on the squeegee displacement
==================================================================

The displacement (3.1) :math:`S = V_0 t + A\sin(\omega t)` at 20 mm/s and A = 0.15 mm for
100 Hz and 150 Hz. The thesis draws two horizontal lines *a* and *b*, two positions in an
aperture, and counts how often each curve crosses them: 0.15 mm crosses *a* once and *b* three
times, 150 Hz crosses *a* three times and *b* five times — a higher frequency, more backward
strokes in a given time (3.2.4). The thesis does not say where *a* and *b* lie, so we count the
crossings of many lines across the first 0.35 mm of the stroke (exactly, at the analytic
turning points) and compare the fewest crossings a line gets with the thesis' *a* and the
most common count with its *b* (a line drawn by eye lands on the common count: the others
are narrow bands), and their increase from 100 to 150 Hz. Last, the worked example closing 3.2.4: the same vibration
speed :math:`A\omega` with a higher frequency gives a larger acceleration modulus
:math:`A\omega^2`. The exact mean number of backward strokes per
position is :math:`w = (s - \arctan s)/\pi`, :math:`s = \sqrt{(A\omega/V_0)^2 - 1}`
(docs, "Aperture levelling"), so a line is crossed :math:`1 + 2\lfloor w\rfloor` or
:math:`1 + 2\lceil w\rceil` times.
"""

# %%
# One ``squeegee-stroke`` scene; the frequencies become a dimension, the lines are the
# ``reference_positions``.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

lines = np.linspace(0.005e-3, 0.35e-3, pick(351, quick=70))  # [m]
ds = solderpaste.run({
    "study": "squeegee-stroke",
    "title": "Thesis Figure 3.13: effect of frequency at 0.15 mm, 20 mm/s",
    "models": {"motion": {"name": "sinusoidal", "speed": "20 mm/s",
                          "amplitude": "0.15 mm", "frequency": ["100 Hz", "150 Hz"]}},
    "parameters": {"time": {"start": 0.0, "stop": 0.04, "num": pick(801, quick=401)},
                   "reference_positions": lines.tolist()},
    "outputs": {"variables": ["displacement", "forward_crossings", "backward_crossings"]},
})
crossings = ds["forward_crossings"] + ds["backward_crossings"]

# %%
# Lines *a* and *b*: we draw, for the higher frequency, the lowest line with the fewest
# crossings (near the start of the stroke) and the lowest with the most common count (the
# thesis places its lines by eye).


def modal(c):
    values, counts = np.unique(c, return_counts=True)
    return int(values[np.argmax(counts)])


large = crossings.isel(frequency=1).values
a_line = int(np.argmax(large == large.min()))
b_line = int(np.argmax(large == modal(large)))
fig = draw(ds.isel(reference_position=[a_line, b_line]), "displacement")
ax = fig.axes[0]
for k, name in ((a_line, "a"), (b_line, "b")):
    ax.annotate(name, (0.5, lines[k] * 1e3), xytext=(2, 2), textcoords="offset points")

# %%
# The thesis' counts beside ours. Each line's count is exact; the share of lines with each
# count follows from :math:`w`.
thesis = {100.0: (1, 3), 150.0: (3, 5)}  # 3.2.4, Figure 3.13: (line a, line b)
rows, fewest, most = [], {}, {}
for k, freq in enumerate(ds["frequency"].values):
    c = crossings.isel(frequency=k).values
    fewest[freq], most[freq] = int(c.min()), modal(c)
    shares = ", ".join(f"{n}: {np.mean(c == n):.0%}" for n in np.unique(c))
    print(f"f = {freq:g} Hz: crossings per line {shares}")
    ta, tb = thesis[float(freq)]
    why = ("" if fewest[freq] == ta else
           "no position is crossed only once at 100 Hz, not even at the start of the stroke: "
           "the first trough is at -3.4 um, so every position is passed forward, backward and "
           "forward again (exactly w = 1.03 backward strokes per position). 0.15 mm sits "
           "exactly on the n = 1 border of (3.24), A omega/(V0 pi) = 1.5; the thesis' line a "
           "is a sketch")
    rows += [Comparison(f"crossings of line a (fewest), f = {freq:g} Hz", thesis=ta,
                        ours=fewest[freq], rtol=0.0, source="Figure 3.13", why=why),
             Comparison(f"crossings of line b (most common), f = {freq:g} Hz", thesis=tb,
                        ours=most[freq], rtol=0.0, source="Figure 3.13")]
lo, hi = ds["frequency"].values
rows += [Comparison("more crossings of a from 100 to 150 Hz", thesis=2,
                    ours=fewest[hi] - fewest[lo], rtol=0.0, source="Figure 3.13",
                    why="follows from line a at 100 Hz (above)"),
         Comparison("more crossings of b from 100 to 150 Hz", thesis=2,
                    ours=most[hi] - most[lo], rtol=0.0, source="Figure 3.13")]

# %%
# 3.2.4's worked example: 0.3 mm at 100 Hz against 0.2 mm at 150 Hz, the same vibration
# speed, accelerations 118.4 and 177.5 m/s² ("1.5 times").
slow = solderpaste.load("motion", "sinusoidal", speed="20 mm/s", amplitude="0.3 mm",
                        frequency="100 Hz")
fast = solderpaste.load("motion", "sinusoidal", speed="20 mm/s", amplitude="0.2 mm",
                        frequency="150 Hz")
rows += [
    Comparison("A omega [m/s], 0.3 mm at 100 Hz", thesis=0.1884, ours=slow.vibration_speed,
               rtol=1e-3, source="3.2.4"),
    Comparison("A omega [m/s], 0.2 mm at 150 Hz", thesis=0.1884, ours=fast.vibration_speed,
               rtol=1e-3, source="3.2.4"),
    Comparison("A omega^2 [m/s2], 0.3 mm at 100 Hz", thesis=118.4,
               ours=slow.acceleration_modulus, rtol=1e-3, source="3.2.4"),
    Comparison("A omega^2 [m/s2], 0.2 mm at 150 Hz", thesis=177.5,
               ours=fast.acceleration_modulus, rtol=1e-3, source="3.2.4"),
    Comparison("ratio of the two moduli", thesis=1.5,
               ours=fast.acceleration_modulus / slow.acceleration_modulus, rtol=1e-9,
               source="3.2.4"),
]
compare(rows, title="Figure 3.13: crossings of horizontal lines at 0.15 mm, 20 mm/s; 3.2.4")
