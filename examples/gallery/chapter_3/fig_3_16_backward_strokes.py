r"""
Figure 3.16 — the backward strokes and condition (3.24)
=======================================================

Figure 3.16 draws a horizontal line from the first crest of the displacement (3.1) and
numbers the backward strokes that fall below it, :math:`S(t_0) = S(t_1) = \dots = S(t_n)`
(3.20). For :math:`V_0 \ll A\omega` the thesis puts the first crest at
:math:`t_0 \approx \pi/(2\omega)` and the :math:`(n+1)`-th trough at
:math:`t' = (2n + 1.5)\pi/\omega`,

.. math:: S(t_0) = \frac{V_0\pi}{2\omega} + A \quad (3.21), \qquad
          S(t') = V_0\frac{\pi(2n+1.5)}{\omega} - A \quad (3.22),

and :math:`S(t') < S(t_0)` gives the condition for :math:`n` backward strokes everywhere,

.. math:: \frac{A\omega}{V_0\pi} > n + \frac{1}{2}. \qquad (3.24)

Exactly, the crest is at :math:`\cos(\omega t) = -\alpha` (3.4), :math:`\alpha = V_0/(A\omega)`,
and the mean number of backward strokes per position is
:math:`w = (s - \arctan s)/\pi`, :math:`s = \sqrt{1/\alpha^2 - 1}` (docs/squeegee.rst); the
thesis' approximation is :math:`w \approx A\omega/(V_0\pi) - 1/2`. The thesis gives no setting
for this figure; we take 150 Hz, 0.2 mm and 20 mm/s (its "typical application",
:math:`\alpha = 0.106`) for the crest and troughs, and sweep the amplitude at 100 Hz for the
condition, where (3.24) for one backward stroke asks :math:`A > 0.150` mm.
"""

# %%
# The stroke at 150 Hz, 0.2 mm, 20 mm/s: the exact crest (the first separation of tip and
# paste roll) and the troughs (the instants the tip turns forward again).
import math

import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

V0, A, F = 0.02, 0.2e-3, 150.0
omega = 2.0 * math.pi * F
alpha = V0 / (A * omega)
stroke = solderpaste.run({
    "study": "squeegee-stroke",
    "title": "Thesis Figure 3.16: the backward oscillation, 150 Hz, 0.2 mm, 20 mm/s",
    "models": {"motion": {"name": "sinusoidal", "speed": "20 mm/s", "amplitude": "0.2 mm",
                          "frequency": "150 Hz"}},
    "parameters": {"time": {"start": 0.0, "stop": 4.0 / F, "num": pick(1601, quick=401)}},
    "outputs": {"variables": ["displacement", "separation_time", "recontact_time"]},
})

# %%
# The figure: the displacement, the line from the first crest, the thesis' approximate crest
# and troughs (3.21, 3.22) as crosses and the exact ones as dots.
import matplotlib.pyplot as plt

law = solderpaste.load("motion", "sinusoidal", speed=V0, amplitude=A, frequency=F)
t = stroke["elapsed_time"].values
crests = law.turning_points(0.0, float(t[-1]))[0::2]
troughs = law.turning_points(0.0, float(t[-1]))[1::2]
n = np.arange(troughs.size)
t0_thesis, t_trough_thesis = math.pi / (2 * omega), (2 * n + 1.5) * math.pi / omega
fig, ax = plt.subplots(figsize=(7.0, 4.6))
ax.plot(t * 1e3, stroke["displacement"].values * 1e3, label="tip displacement (3.1)")
ax.axhline(float(law.displacement(crests[0])) * 1e3, color="0.4", linestyle=":",
           label="level of the first crest (3.20)")
ax.plot(crests * 1e3, law.displacement(crests) * 1e3, "o", color="C1", label="exact crests")
ax.plot(troughs * 1e3, law.displacement(troughs) * 1e3, "o", color="C2",
        label="exact troughs")
ax.plot([t0_thesis * 1e3], [(V0 * math.pi / (2 * omega) + A) * 1e3], "x", color="C1",
        markersize=9, label="(3.21)")
ax.plot(t_trough_thesis * 1e3, (V0 * t_trough_thesis - A) * 1e3, "x", color="C2",
        markersize=9, label="(3.22)")
for k, tk in enumerate(troughs):
    ax.annotate(str(k), (tk * 1e3, float(law.displacement(tk)) * 1e3), xytext=(0, -12),
                textcoords="offset points", ha="center")
ax.set_xlabel("time since the start of the stroke [ms]")
ax.set_ylabel(f"{stroke['displacement'].attrs['long_name']} [mm]")
ax.set_title(stroke.attrs["title"], fontsize=10)
ax.grid(True, alpha=0.3)
ax.legend(fontsize=7)
fig.tight_layout()

# %%
# Condition (3.24) over the amplitude at 100 Hz and 20 mm/s: the exact mean backward strokes
# per position, the thesis' estimate and the counted fewest, most and mean over a 0.4 mm
# aperture.
level = solderpaste.run({
    "study": "aperture-levelling",
    "title": "Condition (3.24) at 100 Hz, 20 mm/s: backward strokes per position",
    "models": {"motion": {"name": "sinusoidal", "speed": "20 mm/s", "frequency": "100 Hz",
                          "amplitude": {"start": 0.05e-3, "stop": 0.35e-3,
                                        "num": pick(301, quick=31)}}},
    "parameters": {"num_positions": pick(2000, quick=200), "backward_strokes_needed": 1},
})
fig_condition = draw(level, "condition")

# %%
# The thesis beside ours. The thesis' closed forms are approximations for
# :math:`V_0 \ll A\omega`: the crest comes :math:`\arcsin(\alpha)/\omega` later than
# :math:`\pi/(2\omega)` (7 % here), while the crest and trough levels are off only by
# :math:`O(A\alpha^2)`. The amplitude where one backward stroke everywhere begins is read off
# the sweep (first amplitude whose every position got one), against (3.24)'s
# :math:`A = 1.5\,V_0\pi/\omega` and the exact :math:`w = 1`.
t0 = float(stroke["separation_time"].values[0])
s_t0 = float(law.displacement(t0))
s_trough = float(law.displacement(troughs[0]))
fall = s_t0 - s_trough
amps = level["amplitude"].values
first_counted = float(amps[np.argmax(level["fewest_backward_count"].values >= 1)])
first_exact = float(amps[np.argmax(level["fewest_backward_strokes_exact"].values >= 1)])
step = float(amps[1] - amps[0])
a_thesis = 1.5 * V0 * math.pi / (2 * math.pi * 100.0)
w_exact = float((math.sqrt(1 / alpha**2 - 1) - math.atan(math.sqrt(1 / alpha**2 - 1))) / math.pi)
fewer = "(3.24) is pessimistic: its crest and trough times ignore arcsin(alpha)/omega; " \
        "exactly, one backward stroke everywhere needs only s = tan s, A omega/V0 = 4.60, " \
        "A = 0.1465 mm (docs/squeegee.rst)"
compare([
    Comparison("first crest time t0 [s]", thesis=t0_thesis, ours=t0, rtol=0.05,
               source="3.2.4, Figure 3.16: t0 ~ pi/(2 omega)",
               why="the exact crest is at (pi/2 + arcsin alpha)/omega; alpha = 0.106 is not "
               "much smaller than 1, so the crest comes 7 % later than pi/(2 omega)"),
    Comparison("first crest level S(t0) [m]", thesis=V0 * math.pi / (2 * omega) + A, ours=s_t0,
               rtol=0.01, source="(3.21)"),
    Comparison("first trough level S(t') [m], n = 0", thesis=1.5 * V0 * math.pi / omega - A,
               ours=s_trough, rtol=0.02, source="(3.22)"),
    Comparison("backward distance crest to trough [m]", thesis=2 * A - V0 * math.pi / omega,
               ours=fall, rtol=0.01, source="(3.21) - (3.22)"),
    Comparison("backward strokes per position, 150 Hz, 0.2 mm",
               thesis=A * omega / (V0 * math.pi) - 0.5, ours=w_exact, rtol=0.01,
               source="(3.24): A omega/(V0 pi) - 1/2"),
    Comparison("fewest backward strokes, 150 Hz, 0.2 mm",
               thesis=math.ceil(A * omega / (V0 * math.pi) - 0.5) - 1,
               ours=int(solderpaste.run({
                   "study": "aperture-levelling",
                   "models": {"motion": {"name": "sinusoidal", "speed": V0, "amplitude": A,
                                         "frequency": F}},
                   "parameters": {"num_positions": pick(2000, quick=200)},
                   "outputs": {"variables": ["fewest_backward_count"]}})["fewest_backward_count"]),
               rtol=0.0, source="(3.24), largest n"),
    Comparison("least A for 1 backward stroke everywhere, counted [m]", thesis=a_thesis,
               ours=first_counted, rtol=0.01, source="(3.24) at 100 Hz", why=fewer),
    Comparison("least A for 1 backward stroke everywhere, exact w [m]", thesis=a_thesis,
               ours=first_exact, rtol=0.01, source="(3.24) at 100 Hz", why=fewer),
    Comparison("same, against the exact 0.1465 mm [m]", thesis=0.1465e-3, ours=first_counted,
               rtol=0.0, atol=step, source="exact w = 1 (docs/squeegee.rst)"),
], title="Figure 3.16 and (3.24)")
