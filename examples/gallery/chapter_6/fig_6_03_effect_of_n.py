"""
Figure 6.3 — the effect of the exponent n on the viscosity
==========================================================

The thesis' modified model (6.14),

.. math:: \\eta_r = \\exp\\left\\{\\frac{5\\,\\phi_m}{2(n-1)}
          \\left[\\left(1-\\frac{\\phi}{\\phi_m}\\right)^{1-n} - 1\\right]\\right\\},
          \\qquad 1 < n \\le 2,

(the thesis' text prints the factor 5 as "S", a misreading: (6.14a) and (6.17) have 5), drawn
for n = 2, 1.8, 1.6, 1.4 and 1.0 with :math:`\\phi_m = 0.60` (equal spheres, the thesis'
loose random packing). n = 2 is Mooney's model (6.3) and n → 1 is the Krieger–Dougherty
model (6.4) with [η] = 5/2; the thesis prints no values for this figure, so the check
is against those two closed forms.
"""

# %%
# The scene: one viscosity-curves study, the list of n becomes a dimension.
import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

ds = solderpaste.run({
    "study": "viscosity-curves",
    "title": "Thesis Figure 6.3: the effect of n on the viscosity of dense suspensions",
    "models": {"viscosity": {"name": "modified-n", "n": [2.0, 1.8, 1.6, 1.4, 1.0]}},
    "parameters": {"phi": {"start": 0.0, "stop": 0.59, "num": pick(119, quick=60)},
                   "phi_m": 0.6},
})
fig = draw(ds, "curves")

# %%
# The thesis beside ours: at :math:`\\phi = 0.5` the n = 2 curve is Mooney's
# :math:`\\exp(2.5\\phi/(1-\\phi/\\phi_m))` and the n = 1 curve is
# :math:`(1-\\phi/\\phi_m)^{-2.5\\phi_m}`.
phi = 0.5
at_half = ds["relative_viscosity"].sel(phi=phi, method="nearest")
phi_used = float(at_half["phi"])
ours = {n: float(at_half.sel(model="modified-n", n=n)) for n in (2.0, 1.0)}
mooney = float(solderpaste.load("viscosity", "mooney").relative_viscosity(phi_used, 0.6))
krieger = float(solderpaste.load("viscosity", "krieger-dougherty").relative_viscosity(phi_used, 0.6))
compare([
    Comparison(f"eta_r at phi = {phi_used:.3f}, n = 2 (Mooney, 6.3)", thesis=mooney, ours=ours[2.0],
               rtol=1e-12, source="(6.14) with n = 2"),
    Comparison(f"eta_r at phi = {phi_used:.3f}, n = 1 (Krieger-Dougherty, 6.4)", thesis=krieger,
               ours=ours[1.0], rtol=1e-12, source="(6.14) as n -> 1"),
], title="Figure 6.3: the limits of (6.14)")
