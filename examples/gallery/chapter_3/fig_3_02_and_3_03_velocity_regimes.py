r"""
Figures 3.2 and 3.3 — always forward, an instantaneous stop, backward motion
============================================================================

The squeegee tip moves along the stroke as a constant speed with a vibration superposed,
(3.1) and (3.2):

.. math:: S = V_0 t + A\sin(\omega t), \qquad V_t = V_0 + A\omega\cos(\omega t),
          \qquad V_{\min} = V_0 - A\omega .

Figure 3.2 shows the velocity and Figure 3.3 the displacement for three amplitudes: with
:math:`V_0 > A\omega` the tip always moves forward (:math:`V_{\min} > 0`), with
:math:`V_0 = A\omega` it stops once a cycle (:math:`V_{\min} = 0`), with :math:`V_0 < A\omega`
it moves backward in every cycle (:math:`V_{\min} < 0`). The thesis gives no amplitudes for
these figures; we take 20 mm/s and 100 Hz (the setting of its Figures 3.12, 3.13) with
A = 0.02 mm, :math:`A = V_0/\omega` = 0.0318 mm and A = 0.15 mm. Both figures are one
computation, so they share this page. The thesis prints no number here: the check is against
the closed forms — :math:`V_{\min} = V_0 - A\omega`, and one backward stretch per cycle
(three in 30 ms at 100 Hz) only in the third regime.
"""

# %%
# One ``squeegee-stroke`` scene; the list of amplitudes becomes the ``amplitude`` dimension.
# :math:`A = V_0/\omega` is typed as the float ``3.183098861837907e-05`` m, which gives
# :math:`A\omega = V_0` exactly in floating point.
import math

import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

V0, F = 0.02, 100.0  # [m/s], [Hz]
AMPLITUDES = [0.02e-3, 3.183098861837907e-05, 0.15e-3]  # [m]
DURATION = 0.03  # [s]: three vibration cycles

ds = solderpaste.run({
    "study": "squeegee-stroke",
    "title": "Thesis Figures 3.2, 3.3: always forward, instantaneous stop, backward motion",
    "models": {"motion": {"name": "sinusoidal", "speed": "20 mm/s",
                          "amplitude": AMPLITUDES, "frequency": "100 Hz"}},
    "parameters": {"time": {"start": 0.0, "stop": DURATION, "num": pick(1201, quick=301)}},
    "outputs": {"variables": ["displacement", "velocity", "minimum_velocity",
                              "velocity_regime", "separation_time", "time_in_contact"]},
})

# %%
# Figure 3.2: the velocity. The dashed paste-roll curves are not asked for here (see
# Figure 3.4); the horizontal line is :math:`V = 0`.
fig_velocity = draw(ds, "velocity")

# %%
# Figure 3.3: the displacement — monotone in the first two regimes, falling back once a
# cycle in the third.
fig_displacement = draw(ds, "displacement")

# %%
# The closed forms beside ours. ``minimum_velocity`` is the law's exact :math:`V_{\min}`;
# the sampled minimum of the drawn curve is within :math:`A\omega(\omega\,\Delta t)^2/8` of
# it; the regime code is 0 (always
# forward), 1 (instantaneous stop) or 2 (backward); a separation of tip and paste roll happens
# at each crest that follows a backward stretch, so once a cycle in the backward regime only.
omega = 2.0 * math.pi * F
rows = []
for k, a in enumerate(AMPLITUDES):
    sub = ds.isel(amplitude=k)
    label = f"A = {a * 1e3:.4g} mm"
    closed = V0 - a * omega
    rows.append(Comparison(f"V_min [m/s], {label}", thesis=closed,
                           ours=float(sub["minimum_velocity"]), rtol=1e-12, atol=1e-15,
                           source="(3.2): V0 - A omega"))
    step = DURATION / (ds.sizes["elapsed_time"] - 1)
    rows.append(Comparison(f"sampled min of the velocity curve [m/s], {label}", thesis=closed,
                           ours=float(sub["velocity"].min()),
                           rtol=0.0, atol=a * omega * (omega * step) ** 2 / 8,
                           source="(3.2): V0 - A omega"))
    expected_regime = 0 if closed > 0 else 1 if closed == 0 else 2
    rows.append(Comparison(f"velocity regime code, {label}", thesis=expected_regime,
                           ours=int(sub["velocity_regime"]), rtol=0.0,
                           source="3.1.1, Figures 3.2, 3.3"))
    backward_cycles = int(round(DURATION * F)) if closed < 0 else 0
    separations = int(np.count_nonzero(np.isfinite(sub["separation_time"].values)))
    rows.append(Comparison(f"backward stretches in 30 ms, {label}", thesis=backward_cycles,
                           ours=separations, rtol=0.0, source="3.1.1, Figure 3.3"))
compare(rows, title="Figures 3.2, 3.3: the three V_min regimes at 100 Hz, 20 mm/s")
