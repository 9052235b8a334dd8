"""
Which vibration settings for a given print speed?
=================================================

A printer maker's comparative study. For a print speed :math:`V_0`, map the thesis' process
window (Figure 4.20) over frequency and amplitude, keep the settings that are "suitable"
there, then check each candidate's aperture levelling: every position of a 0.4 mm aperture
should be levelled backward at least twice (the thesis' argument for the backward stroke,
3.24). Among the candidates that pass, the one with the smallest acceleration modulus
:math:`A\\omega^2` shakes the paste least.

The window is the thesis' experiment for one paste: another paste has another window.
"""

# %%
# The window at 20 mm/s.
import numpy as np

import solderpaste
from solderpaste.gallery import pick
from solderpaste.plot import draw

SPEED = "20 mm/s"
window = solderpaste.run({
    "study": "process-window",
    "parameters": {"frequency": {"start": 50.0, "stop": 250.0, "num": pick(41, quick=21)},
                   "amplitude": {"start": 0.05e-3, "stop": 0.5e-3, "num": pick(46, quick=24)},
                   "speed": SPEED},
})
suitable = window["window_class"] == 1
stacked = window.where(suitable).stack(setting=("frequency", "amplitude"))
stacked = stacked.dropna("setting", subset=["acceleration_modulus"])
order = np.argsort(stacked["acceleration_modulus"].values)
candidates = [(float(stacked["frequency"].values[i]), float(stacked["amplitude"].values[i]))
              for i in order[:: max(1, len(order) // 8)][:8]]
print(f"print speed {SPEED}: {int(suitable.sum())} of {suitable.size} settings lie in "
      f"the thesis' window; checking the levelling of {len(candidates)} of them")
fig = draw(window)

# %%
# The levelling of each candidate: how often is the fewest-levelled position passed backward?
rows = []
for f, a in candidates:
    ds = solderpaste.run({
        "study": "aperture-levelling",
        "models": {"motion": {"name": "sinusoidal", "speed": SPEED, "amplitude": a,
                              "frequency": f}},
        "parameters": {"aperture_start": "2 mm", "aperture_width": "0.4 mm",
                       "num_positions": pick(200, quick=50), "backward_strokes_needed": 2},
    })
    fewest = int(ds["fewest_backward_count"].values.min())
    modulus = a * (2 * np.pi * f) ** 2
    rows.append((modulus, f, a, fewest, ds))
print(f"{'frequency':>10} {'amplitude':>10} {'A w^2 [m/s2]':>13} {'fewest backward':>16}")
rows.sort(key=lambda r: r[0])
for modulus, f, a, fewest, _ in rows:
    print(f"{f:8.0f} Hz {a * 1e3:7.3f} mm {modulus:13.1f} {fewest:16d}")
passing = [r for r in rows if r[3] >= 2]
if passing:
    modulus, f, a, fewest, levelling = passing[0]
    print(f"choice: {f:.0f} Hz at {a * 1e3:.3f} mm (A w^2 = {modulus:.0f} m/s2, every "
          f"position levelled backward at least {fewest} times)")
else:
    levelling = rows[0][4]
    print("no candidate levels every position backward twice: raise the frequency or "
          "lower the print speed")

# %%
# The levelling counts of the chosen setting along the aperture.
fig = draw(levelling)
