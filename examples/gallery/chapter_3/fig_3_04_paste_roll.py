r"""
Figure 3.4 — the tip and the paste roll
=======================================

Section 3.1.2 takes the paste roll as a point mass that moves with the tip while the tip
moves forward and stays where it is while the tip retreats (the tack force is far below the
inertial force): its displacement is the running maximum of the tip's (3.1), and its velocity
is the tip's (3.2) while they touch and zero otherwise. They part at each crest, where
:math:`V_t = 0`, i.e. (3.4) :math:`\cos(\omega t) = -V_0/(A\omega) = -\alpha`, with the tip's
acceleration there (3.5)

.. math:: a_t = -A\omega^2\sqrt{1-\alpha^2},

close to the acceleration modulus :math:`A\omega^2` for small :math:`\alpha`. The thesis gives
no setting for Figure 3.4; we take its "typical application" of 3.1.2 — 150 Hz, 0.2 mm, at
20 mm/s — for which it states :math:`A\omega^2 \approx 176` m/s², about eighteen times
:math:`g`. We compare those numbers, the separation instant (3.4) and the acceleration there
(3.5) with the exact events of the stroke.
"""

# %%
# One ``squeegee-stroke`` scene over three vibration cycles (20 ms at 150 Hz).
import math

import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

V0, A, F = 0.02, 0.2e-3, 150.0  # [m/s], [m], [Hz]
ds = solderpaste.run({
    "study": "squeegee-stroke",
    "title": "Thesis Figure 3.4: tip and paste roll at 150 Hz, 0.2 mm, 20 mm/s",
    "models": {"motion": {"name": "sinusoidal", "speed": "20 mm/s", "amplitude": "0.2 mm",
                          "frequency": "150 Hz"}},
    "parameters": {"time": {"start": 0.0, "stop": 0.02, "num": pick(1601, quick=401)}},
    "outputs": {"variables": ["displacement", "velocity", "paste_displacement",
                              "paste_velocity", "in_contact", "separation_time",
                              "recontact_time", "separation_acceleration",
                              "separation_acceleration_thesis", "acceleration_modulus",
                              "vibration_speed", "time_in_contact", "contact_fraction"]},
})

# %%
# The displacement: the paste roll (dashed) follows the tip up to each crest and waits on
# the crest's level until the tip comes forward past it again.
fig_displacement = draw(ds, "displacement")

# %%
# The velocity: the paste moves with the tip's velocity while they touch, and stands still
# from each crest until re-contact — its velocity is not a continuous function of time.
fig_velocity = draw(ds, "velocity")

# %%
# The thesis beside ours. The separation instants are the exact crests of the stroke, the
# acceleration there is the law's own (the row shows the separation farthest from (3.5));
# (3.4) and (3.5) are the closed forms. Here :math:`\alpha = 0.106 < 1/3`, so the
# acceleration at separation is within 0.6 % of the modulus, as 3.1.2 says.
omega = 2.0 * math.pi * F
alpha = V0 / (A * omega)
t_sep = ds["separation_time"].values
t_sep = t_sep[np.isfinite(t_sep)]
a_sep = ds["separation_acceleration"].values[: t_sep.size]
paste_still = ds["paste_velocity"].values[ds["in_contact"].values == 0]
compare([
    Comparison("acceleration modulus A omega^2 [m/s2]", thesis=176.0,
               ours=float(ds["acceleration_modulus"]), rtol=0.01, source="3.1.2",
               why="the thesis' own product 0.2e-3 x 300^2 pi^2 is 177.65 m/s2, which it "
               "writes as 'about 176' (and as 177.5 in 3.2.4); ours is that product"),
    Comparison("A omega^2 / g (g = 9.8 m/s2)", thesis=18.0,
               ours=float(ds["acceleration_modulus"]) / 9.8, rtol=0.02, source="3.1.2"),
    Comparison("first separation instant [s]", thesis=math.acos(-alpha) / omega,
               ours=float(t_sep[0]), rtol=1e-12, source="(3.4): cos(omega t) = -alpha"),
    Comparison("separations in 20 ms (one per cycle)", thesis=round(0.02 * F), ours=t_sep.size,
               rtol=0.0, source="3.1.2, Figure 3.4"),
    Comparison("tip acceleration at separation [m/s2]",
               thesis=-A * omega**2 * math.sqrt(1.0 - alpha**2),
               ours=float(a_sep[np.argmax(np.abs(a_sep + A * omega**2 * math.sqrt(1 - alpha**2)))]),
               rtol=1e-9, source="(3.5)"),
    Comparison("same, against the modulus A omega^2 [m/s2]", thesis=-176.0,
               ours=float(a_sep[0]), rtol=0.01, source="3.1.2 with (3.5), alpha < 1/3"),
    Comparison("largest paste-roll speed while separated [m/s]", thesis=0.0,
               ours=float(np.max(np.abs(paste_still))) if paste_still.size else 0.0,
               rtol=0.0, atol=0.0, source="3.1.2"),
], title="Figure 3.4: the paste roll at 150 Hz, 0.2 mm, 20 mm/s")
