r"""
Figure 4.20 — the window of suitable frequency and amplitude
============================================================

**This is the thesis' experiment for one paste** (section 4.2: one Sn/Pb paste, a 60° blade,
10 to 20 mm/s on a steel plate); another paste has another window. Figure 4.20 shades the
settings that gave a good paste roll; it survives in the thesis text only as a caption, and the
text states: the suitable frequencies run from about 80 Hz to 200 Hz and the amplitudes from
about 0.1 mm to 0.37 mm, high frequency with small amplitude; its corners (80 Hz, 0.37 mm) give
:math:`A\omega \approx 0.185` m/s, :math:`A\omega^2 \approx 93.5` m/s² and (200 Hz, 0.10 mm)
give 0.126 m/s and 158 m/s² (4.2.3 A). The ``process-window`` study reads the window as the band
where both :math:`A\omega^2` and :math:`A\omega` lie between their values at those corners
(docs/squeegee.rst, "The process window"). We compare its extent with the stated ranges, the
corner values, and its verdict with the photographs whose verdict the text states: Figures
4.13–4.17 (100 Hz 0.21 mm, 100 Hz 0.26 mm, 120 Hz 0.30 mm, 150 Hz 0.23 mm, 200 Hz 0.15 mm)
showed the liquid-rich layer, Figure 4.11 (50 Hz, 0.35 mm) a rough roll at low frequency, and
Figure 4.19 (200 Hz, 0.24 mm) paste pushed away, "not suitable".
"""

# %%
# The window at 20 mm/s over the frequencies and amplitudes the experiment tested.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

grid = solderpaste.run({
    "study": "process-window",
    "title": "Thesis Figure 4.20: process window of the vibrating squeegee (one paste)",
    "parameters": {"frequency": {"start": 30.0, "stop": 300.0, "num": pick(241, quick=61),
                                 "spacing": "log"},
                   "amplitude": {"start": 0.05e-3, "stop": 1.2e-3, "num": pick(241, quick=61),
                                 "spacing": "log"},
                   "speed": "20 mm/s"},
})

# %%
# The settings of the photographs, Figures 4.11–4.19 (captions: frequency, amplitude), and
# the verdict the text gives (1 suitable, 0 too weak, 2 too strong; None: not stated).
PHOTOS = {"4.11": (50.0, 0.35e-3, 0), "4.12": (80.0, 0.31e-3, None),
          "4.13": (100.0, 0.21e-3, 1), "4.14": (100.0, 0.26e-3, 1),
          "4.15": (120.0, 0.30e-3, 1), "4.16": (150.0, 0.23e-3, 1),
          "4.17": (200.0, 0.15e-3, 1), "4.18": (150.0, 0.38e-3, None),
          "4.19": (200.0, 0.24e-3, 2)}
fig = draw(grid, "window")
ax = fig.axes[0]
for name, (f, a, verdict) in PHOTOS.items():
    marker = {1: "o", 0: "v", 2: "^", None: "s"}[verdict]
    ax.plot(f, a * 1e3, marker, color="k", markerfacecolor="none", markersize=7)
    ax.annotate(f"Fig. {name}", (f, a * 1e3), xytext=(4, 3), textcoords="offset points",
                fontsize=6)

# %%
# Our class at each photographed setting and at the corners, from the same study.
freqs = sorted({f for f, _, _ in PHOTOS.values()} | {80.0, 200.0, 50.0})
amps = sorted({a for _, a, _ in PHOTOS.values()} | {0.37e-3, 0.10e-3, 0.8e-3})
points = solderpaste.run({"study": "process-window",
                          "parameters": {"frequency": freqs, "amplitude": amps,
                                         "speed": "20 mm/s"}})


def ours(var, f, a):
    return float(points[var].sel(frequency=f, amplitude=a))


suitable = grid["window_class"].values == 1
f_in = grid["frequency"].values[suitable.any(axis=1)]
a_in = grid["amplitude"].values[suitable.any(axis=0)]
# The band narrows to a point at each corner, so a grid finds its extent only to within a few
# of its steps (relative, log spacing).
df = 3 * float(np.max(np.diff(np.log(grid["frequency"].values))))
da = 3 * float(np.max(np.diff(np.log(grid["amplitude"].values))))
reason_var = points["window_reason"]
masks = list(np.atleast_1d(reason_var.attrs["flag_masks"]))
meanings = reason_var.attrs["flag_meanings"].split()


def reasons(f, a):
    flags = int(reason_var.sel(frequency=f, amplitude=a))
    return ", ".join(m for k, m in zip(masks, meanings) if flags & int(k))


not_in_band = ("the text says Figures 4.13-4.17 showed the liquid-rich layer, not that they "
               "lie in the shaded area; Figure 4.20 is lost and the band read from its two "
               "corners is narrow, so this setting falls outside it ({})")
rows = [
    Comparison("least suitable frequency [Hz]", thesis=80.0, ours=float(f_in.min()), rtol=df,
               source="4.2.3 A, 4.2.4"),
    Comparison("most suitable frequency [Hz]", thesis=200.0, ours=float(f_in.max()), rtol=df,
               source="4.2.3 A, 4.2.4"),
    Comparison("least suitable amplitude [m]", thesis=0.10e-3, ours=float(a_in.min()),
               rtol=da, source="4.2.3 A, 4.2.4"),
    Comparison("most suitable amplitude [m]", thesis=0.37e-3, ours=float(a_in.max()),
               rtol=da, source="4.2.3 A, 4.2.4"),
    Comparison("A omega at 80 Hz, 0.37 mm [m/s]", thesis=0.185,
               ours=ours("vibration_speed", 80.0, 0.37e-3), rtol=0.01, source="4.2.3 A"),
    Comparison("A omega^2 at 80 Hz, 0.37 mm [m/s2]", thesis=93.5,
               ours=ours("acceleration_modulus", 80.0, 0.37e-3), rtol=0.01, source="4.2.3 A"),
    Comparison("A omega at 200 Hz, 0.10 mm [m/s]", thesis=0.126,
               ours=ours("vibration_speed", 200.0, 0.10e-3), rtol=0.01, source="4.2.3 A"),
    Comparison("A omega^2 at 200 Hz, 0.10 mm [m/s2]", thesis=158.0,
               ours=ours("acceleration_modulus", 200.0, 0.10e-3), rtol=0.01, source="4.2.3 A"),
    Comparison("A omega^2 at 100 Hz, 0.35 mm [m/s2]", thesis=138.0,
               ours=ours("acceleration_modulus", 100.0, 0.35e-3), rtol=0.01, source="4.2.3 B"),
    Comparison("A omega^2 at 50 Hz, 0.8 mm [m/s2]", thesis=79.0,
               ours=ours("acceleration_modulus", 50.0, 0.8e-3), rtol=0.01, source="4.2.3 B"),
    Comparison("class at the corner 80 Hz, 0.37 mm", thesis=1,
               ours=ours("window_class", 80.0, 0.37e-3), rtol=0.0, source="4.2.3 A"),
    Comparison("class at the corner 200 Hz, 0.10 mm", thesis=1,
               ours=ours("window_class", 200.0, 0.10e-3), rtol=0.0, source="4.2.3 A"),
    Comparison("class at 50 Hz, 0.8 mm (rough roll)", thesis=0,
               ours=ours("window_class", 50.0, 0.8e-3), rtol=0.0, source="4.2.3 B"),
]
for name, (f, a, verdict) in PHOTOS.items():
    if verdict is None:
        print(f"Figure {name} ({f:g} Hz, {a * 1e3:g} mm): the text states no verdict; ours: "
              f"class {int(ours('window_class', f, a))}")
        continue
    got = ours("window_class", f, a)
    rows.append(Comparison(f"class at Figure {name}: {f:g} Hz, {a * 1e3:g} mm", thesis=verdict,
                           ours=got, rtol=0.0, source=f"Figure {name}, 4.2.3",
                           why=not_in_band.format(reasons(f, a)) if got != verdict else ""))
compare(rows, title="Figure 4.20 (the thesis' experiment for one paste) at 20 mm/s; "
                    "class 0 too weak, 1 suitable, 2 too strong")
