r"""
Figure 6.7 — the modified model (6.17) against Sengun's model (6.12)
====================================================================

With the exponent fitted to :math:`n = 1.5` the thesis' modified model (6.14) becomes

.. math:: \eta_r = \exp\left\{5\phi_m\left[\left(1-\frac{\phi}{\phi_m}\right)^{-1/2}
          - 1\right]\right\}, \qquad (6.17)

and Figure 6.7 shows its "excellent agreement" with Sengun and Probstein's model (6.12)
(:math:`C_1 = 1`) for equal spheres. Both are given the powder's loose random packing
density :math:`\rho = 0.6`: (6.17) takes :math:`\phi_m = \rho`, Sengun's model its
fluidity limit :math:`\rho/1.145 = 0.524` (section 6.1.3). The thesis prints no values for
the figure; we compare the ratio of the two models with the 1 that "excellent agreement"
reads as, and each curve with its closed form.
"""

# %%
# The scene: the two models given the same packing density; each takes its own
# :math:`\phi_m` from it.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

ds = solderpaste.run({
    "study": "viscosity-curves",
    "title": "Thesis Figure 6.7: the agreement between Eq. (6.17) and Eq. (6.12)",
    "models": {"viscosity": [{"name": "modified-n", "n": 1.5, "label": "Eq. (6.17)"},
                             {"name": "sengun", "label": "Sengun (6.12)"}]},
    "parameters": {"phi": {"start": 0.0, "stop": 0.52, "num": pick(105, quick=53)},
                   "packing_density": 0.6},
})
fig = draw(ds, "curves")

# %%
# The maximum solid fractions each model took from :math:`\rho = 0.6`, and each curve at
# :math:`\phi = 0.5` against its closed form written out here in numpy.
eta = ds["relative_viscosity"]
pm = ds["max_solid_fraction"]
phi = float(eta["phi"].sel(phi=0.5, method="nearest"))
pm_s = 0.6 / 1.145
u = (phi / pm_s) ** (1 / 3)
beta = u / (1 - u)
sengun = 1 + 3 * np.pi / 8 * beta / (beta + 1) * (
    (3 + 4.5 * beta + beta**2) / (beta + 1) - 3 * (1 + 1 / beta) * np.log1p(beta))
modified = np.exp(5 * 0.6 * ((1 - phi / 0.6) ** -0.5 - 1))
rows = [
    Comparison("phi_m of Sengun's model", thesis=0.524, ours=float(pm.sel(model="Sengun (6.12)")),
               atol=5e-4, rtol=0.0, source="6.1.3 (rho/1.145)"),
    Comparison("phi_m of (6.17)", thesis=0.6, ours=float(pm.sel(model="Eq. (6.17)")),
               rtol=1e-12, source="6.1.3 (rho)"),
    Comparison(f"eta_r (6.17) at phi = {phi:.2f}", thesis=modified,
               ours=float(eta.sel(model="Eq. (6.17)", phi=phi)), rtol=1e-12,
               source="(6.17), closed form"),
    Comparison(f"eta_r Sengun at phi = {phi:.2f}", thesis=sengun,
               ours=float(eta.sel(model="Sengun (6.12)", phi=phi)), rtol=1e-12,
               source="(6.12), closed form"),
]

# %%
# "Excellent agreement": the ratio of the two models at the solid fractions of a paste.
# On the thesis' logarithmic axis (three decades) a 10 % difference is what the eye cannot
# tell apart, so that is the tolerance.
why = ("(this row and the next two) (6.17) lies 19-32 % above Sengun's (6.12) with C1 = 1 "
       "from phi = 0.1 to 0.5 (0.08-0.12 of a decade on the thesis' log axis, which reads as "
       "agreement); the two curves part only near Sengun's fluidity limit 0.524, where (6.12) "
       "diverges first")
ratio = eta.sel(model="Eq. (6.17)") / eta.sel(model="Sengun (6.12)")
for value in (0.3, 0.4, 0.5):
    r = ratio.sel(phi=value, method="nearest")
    rows.append(Comparison(f"eta_r (6.17) / eta_r Sengun at phi = {float(r['phi']):.2f}",
                           thesis=1.0, ours=float(r), rtol=0.1,
                           source="Figure 6.7 ('excellent agreement')",
                           why=why if value == 0.3 else ""))
compare(rows, title="Figure 6.7: (6.17) against Sengun's model")

# %%
# The ratio over the whole range: the shapes of the two models agree (the ratio stays
# between 1.19 and 1.32 from :math:`\phi = 0.1` to 0.5) although their values differ by
# a fifth to a third; the thesis' Table 6.1 uses both only for ratios between powders, in
# which a factor common to the powders cancels.
import matplotlib.pyplot as plt

fig2, ax = plt.subplots(figsize=(6.4, 3.6))
ax.plot(ratio["phi"], ratio, "-")
ax.axhline(1.0, color="grey", lw=0.8, ls=":")
ax.set_xlabel(f"{ds['phi'].attrs['long_name']} [{ds['phi'].attrs['units']}]")
ax.set_ylabel("eta_r (6.17) / eta_r (6.12) [1]")
ax.set_ylim(0.0, 1.6)
ax.grid(True, alpha=0.3)
ax.set_title("Ratio of the two models of Figure 6.7", fontsize=10)
fig2.tight_layout()
