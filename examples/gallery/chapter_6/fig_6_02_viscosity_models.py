r"""
Figure 6.2 — the viscosity models of dense suspensions against each other
=========================================================================

The thesis' section 6.1.1 reviews the viscosity models of suspensions of equal spheres and
draws them together in Figure 6.2, with the loose random packing density
:math:`\phi_m = 0.6` as the maximum solid fraction of every model except Sengun's, whose
fluidity limit is :math:`\phi_m = 0.524` (Shapiro et al. 1992):

.. math::

    \text{Einstein (6.1)}\quad \eta_r = 1 + 2.5\phi, \qquad
    \text{Arrhenius (6.7)}\quad \eta_r = e^{2.5\phi}, \qquad
    \text{Mooney (6.3)}\quad \eta_r = \exp\frac{2.5\phi}{1-\phi/\phi_m},

    \text{Krieger–Dougherty (6.4)}\quad \eta_r = (1-\phi/\phi_m)^{-2.5\phi_m}, \qquad
    \text{Maron–Pierce (6.5)}\quad \eta_r = (1-\phi/\phi_m)^{-2},

    \text{Frankel–Acrivos (6.11)}\quad \eta_r = C\frac{u}{1-u},\ u = (\phi/\phi_m)^{1/3},
    \ C = 9/8,

    \text{Sengun–Probstein (6.12)}\quad \eta_r = 1 + C_1\frac{3\pi}{8}\frac{\beta}{\beta+1}
    \left[\frac{3+4.5\beta+\beta^2}{\beta+1} - 3\left(1+\frac1\beta\right)\ln(1+\beta)\right],
    \ \beta = \frac{u}{1-u},\ C_1 = 1,

    \text{Thomas (6.13)}\quad \eta_r = 1 + 2.5\phi + 10.05\phi^2 + 0.00273\,e^{16.6\phi}.

(the Ball–Richmond form (6.9) with :math:`k = 1/\phi_m` is the Krieger–Dougherty model and
is not drawn twice; Chong's (6.15), Storms' (6.16) and the thesis' own (6.14) come later in
the chapter, for bimodal powders and Figure 6.3). The thesis prints no values read off the
figure: it says the models agree reasonably below :math:`\phi = 0.3` and spread widely above
it. So each model's curve is checked at :math:`\phi = 0.5` against its closed form written
out below in plain numpy, and the spread between the models is measured at
:math:`\phi = 0.1 \dots 0.5`.
"""

# %%
# The scene: one viscosity-curves study over every model of 6.1.1; Sengun's model carries
# its own maximum solid fraction, 0.524, beside the 0.6 of the others.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

ds = solderpaste.run({
    "study": "viscosity-curves",
    "title": "Thesis Figure 6.2: comparison of viscosity models of suspensions of equal particles",
    "models": {"viscosity": [
        "einstein", "arrhenius", "mooney", "krieger-dougherty", "maron-pierce",
        "frankel-acrivos", {"name": "sengun", "phi_m": 0.524}, "thomas",
    ]},
    "parameters": {"phi": {"start": 0.0, "stop": 0.59, "num": pick(119, quick=60)},
                   "phi_m": 0.6},
})
# Mooney's model reaches 1e38 at phi = 0.59: the figure cuts its axis at 1e4 so that the
# spread of the others stays visible, and Mooney's legend entry gives its largest value
# (Frankel-Acrivos' asymptote dips below 1 when dilute, u < 0.104).
fig = draw(ds, "curves")

# %%
# Each curve at :math:`\phi = 0.5` against its closed form, evaluated here independently of
# the package (plain numpy, the formulas of the thesis as printed above).
at_half = ds["relative_viscosity"].sel(phi=0.5, method="nearest")
phi = float(at_half["phi"])
pm, pm_sengun = 0.6, 0.524
u, u_s = (phi / pm) ** (1 / 3), (phi / pm_sengun) ** (1 / 3)
beta = u_s / (1 - u_s)
closed_form = {
    "einstein": ("(6.1)", 1 + 2.5 * phi),
    "arrhenius": ("(6.7)", np.exp(2.5 * phi)),
    "mooney": ("(6.3)", np.exp(2.5 * phi / (1 - phi / pm))),
    "krieger-dougherty": ("(6.4)", (1 - phi / pm) ** (-2.5 * pm)),
    "maron-pierce": ("(6.5)", (1 - phi / pm) ** -2.0),
    "frankel-acrivos": ("(6.11)", 9 / 8 * u / (1 - u)),
    "sengun": ("(6.12)", 1 + 3 * np.pi / 8 * beta / (beta + 1) * (
        (3 + 4.5 * beta + beta**2) / (beta + 1) - 3 * (1 + 1 / beta) * np.log1p(beta))),
    "thomas": ("(6.13)", 1 + 2.5 * phi + 10.05 * phi**2 + 0.00273 * np.exp(16.6 * phi)),
}
compare([Comparison(f"eta_r of {name} at phi = {phi:.3f}", thesis=value,
                    ours=float(at_half.sel(model=name)), rtol=1e-12,
                    source=f"{eq}, closed form")
         for name, (eq, value) in closed_form.items()],
        title="Figure 6.2: each model against its closed form (the thesis prints no values)")

# %%
# The spread the thesis describes: the largest over the smallest relative viscosity of the
# models at each solid fraction. Einstein's (6.1) is a dilute limit and is left out of the
# spread of the dense-suspension models (with it, the spread at 0.3 is 4.48/1.75 = 2.6).
dense = ds["relative_viscosity"].drop_sel(model="einstein")
print("phi    smallest eta_r (model)          largest eta_r (model)       largest/smallest")
for value in (0.1, 0.2, 0.3, 0.4, 0.5):
    row = dense.sel(phi=value, method="nearest")
    lo, hi = row.argmin("model").item(), row.argmax("model").item()
    print(f"{float(row['phi']):.2f}   {float(row[lo]):8.3g} ({str(row['model'][lo].values):18s})"
          f"  {float(row[hi]):8.3g} ({str(row['model'][hi].values):18s})"
          f"  {float(row[hi] / row[lo]):8.3g}")

# %%
# Below :math:`\phi = 0.3` the dense models stay within a factor of about two of each other
# (1.3 at :math:`\phi = 0.1`, 2.1 at 0.3), which is the "reasonable agreement" of the thesis;
# at :math:`\phi = 0.5` they span a factor of about 500, from Arrhenius' 3.5 (no crowding at
# all) to Mooney's 1800 (the strongest crowding, :math:`n = 2` in (6.10)). The spread between
# Krieger–Dougherty (:math:`n = 1`) and Mooney (:math:`n = 2`) is what motivates the thesis'
# modified model (6.14) with :math:`1 < n \le 2` (Figure 6.3).
