r"""
Figures 6.12 and 6.13 — the forces between neighbours against the gap
=====================================================================

Section 6.2.2 A compares the lubrication forces between two equal spheres of radius
:math:`r`, a gap :math:`\epsilon r` apart, with those between an unequal pair
:math:`r_1 = \alpha r`, :math:`r_2 = \beta r` of the same total volume
(:math:`\beta = (2-\alpha^3)^{1/3}`) and centre distance (gap :math:`\Delta r`,
:math:`\Delta = 2 + \epsilon - \alpha - \beta`), all divided by :math:`\pi\eta_0 u r`:

.. math::

    \frac{F_\parallel}{\pi\eta_0 u r} = \frac{1.5}{\epsilon}\ (6.22), \qquad
    \frac{F_{\parallel 12}}{\pi\eta_0 u r} = \frac{6\alpha^2\beta^2}{(\alpha+\beta)^2\Delta}
    \ (6.29),

    \frac{F_\perp}{\pi\eta_0 u r} = -\ln\epsilon\ (6.26), \qquad
    \frac{F_{\perp 12}}{\pi\eta_0 u r} = -\frac{2\alpha\beta}{\alpha+\beta}
    \ln\left[\frac{\Delta}{2}\left(\frac1\alpha+\frac1\beta\right)\right]\ (6.30).

Figure 6.12 draws the forces along the line of centres, Figure 6.13 those across it,
against :math:`\epsilon` for :math:`\alpha = 1` and 0.8. The thesis reads: :math:`F_\parallel`
rises steeply below :math:`\epsilon = 0.2`; :math:`F_\parallel \gg F_\perp` at equal
velocities; and at :math:`\alpha = 0.8`, :math:`F_{\parallel 12} \ll F_\parallel`,
:math:`F_{\perp 12} \ll F_\perp`. It prints no values, so the thesis' curves are checked
against (6.22), (6.26), (6.29), (6.30) written out here, and the exact two-sphere
resistance (Jeffrey & Onishi 1984) is compared with them at the thesis' paste gap
:math:`\epsilon = 0.15` (the mean gap at :math:`\phi = 0.5`, chapter 5).
"""

# %%
# The scene: the thesis' asymptotes ((6.21), (6.25)) and the exact resistance, for the equal
# pair and :math:`\alpha = 0.8`, over the gap ratio.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

THESIS, EXACT = "thesis", "exact (Jeffrey & Onishi)"
gaps = np.unique(np.append(np.linspace(0.02, 0.5, pick(49, quick=13)), 0.15)).tolist()
ds = solderpaste.run({
    "study": "force-ratio",
    "title": "Thesis Figures 6.12, 6.13: effect of epsilon on F_par, F_par12, F_perp, F_perp12",
    "models": {"resistance": [{"name": "thesis-asymptote", "across": "6.25", "label": THESIS},
                              {"name": "jeffrey-onishi", "label": EXACT}]},
    "parameters": {"size_ratio": [1.0, 0.8], "gap_ratio": gaps},
    "outputs": {"variables": ["force_along_equal", "force_along_unequal",
                              "force_across_equal", "force_across_unequal",
                              "partner_size_ratio", "unequal_gap_ratio"]},
})
fig = draw(ds, "figures-6-12-6-13")

# %%
# The thesis' curves against its formulas, at :math:`\epsilon = 0.15` and
# :math:`\alpha = 0.8`.
eps, alpha = 0.15, 0.8
beta = (2 - alpha**3) ** (1 / 3)
delta = 2 + eps - alpha - beta
formula = {  # variable: (quantity, equation, the thesis' formula)
    "force_along_equal": ("F_par, equal pair", "(6.22)", 1.5 / eps),
    "force_along_unequal": ("F_par12, alpha = 0.8", "(6.29)",
                            6 * alpha**2 * beta**2 / ((alpha + beta)**2 * delta)),
    "force_across_equal": ("F_perp, equal pair", "(6.26)", -np.log(eps)),
    "force_across_unequal": ("F_perp12, alpha = 0.8", "(6.30)", -2 * alpha * beta / (alpha + beta)
                             * np.log(delta / 2 * (1 / alpha + 1 / beta))),
}
at = {"gap_ratio": eps, "size_ratio": alpha}
rows = [Comparison(f"{label} /(pi eta u r), epsilon = 0.15, thesis model",
                   thesis=value, ours=float(ds[var].sel(model=THESIS, **at)), rtol=1e-12,
                   source=f"{eq}, closed form")
        for var, (label, eq, value) in formula.items()]

# %%
# The exact resistance against the thesis' asymptotes at the same gap. The thesis' forms are
# the leading singular terms of lubrication theory alone: along the line of centres they
# miss the :math:`\ln(1/\xi)` term and the O(1) constant of :math:`X^A_{11}`, across it the
# O(1) constant of :math:`Y^A_{11}`, which at a paste's gaps is most of the force (the exact
# force also includes the sphere's own Stokes drag, 6 in these units far apart).
why = {
    "force_along_equal": "leading term 1/(4 xi) only: at xi = 0.15 the exact X11A is 1.87 "
                         "times it (the log term and the constant the thesis leaves out)",
    "force_across_equal": "leading term ln(1/xi)/6 only: the O(1) constant of Y11A "
                          "(and the Stokes drag) is most of the exact force at xi = 0.15",
    "force_along_unequal": "as for the equal pair, at the unequal pair's wider scaled gap "
                           f"xi = 2 Delta/(alpha + beta) = {2 * delta / (alpha + beta):.3f}",
    "force_across_unequal": "as for the equal pair",
}
for var, (label, eq, value) in formula.items():
    rows.append(Comparison(f"{label} /(pi eta u r), epsilon = 0.15, exact",
                           thesis=value, ours=float(ds[var].sel(model=EXACT, **at)),
                           rtol=0.05, source=eq, why=why[var]))
compare(rows, title="Figures 6.12, 6.13 at the paste gap epsilon = 0.15")

# %%
# The thesis' three readings of the figures, by each model: how steeply
# :math:`F_\parallel` rises below :math:`\epsilon = 0.2`, how much larger it is than
# :math:`F_\perp`, and how much smaller the unequal pair's forces are.
for model in (THESIS, EXACT):
    f = ds.sel(model=model)
    along = f["force_along_equal"].sel(size_ratio=1.0)
    across = f["force_across_equal"].sel(size_ratio=1.0)
    steep = float(along.sel(gap_ratio=0.02, method="nearest")
                  / along.sel(gap_ratio=0.2, method="nearest"))
    at_gap = {"gap_ratio": eps}
    par_over_perp = float(along.sel(at_gap) / across.sel(at_gap))
    unequal_par = float(f["force_along_unequal"].sel(**at) / along.sel(at_gap))
    unequal_perp = float(f["force_across_unequal"].sel(**at) / across.sel(at_gap))
    print(f"{model}: F_par(0.02)/F_par(0.2) = {steep:.3g}; F_par/F_perp at 0.15 = "
          f"{par_over_perp:.3g}; F_par12/F_par = {unequal_par:.3g}, F_perp12/F_perp = "
          f"{unequal_perp:.3g} at epsilon = 0.15, alpha = 0.8")

# %%
# Both models agree with the thesis' qualitative readings: the force along the line of
# centres grows steeply as the gap closes and exceeds the force across it (by a factor 5 in
# the thesis' forms, 2.3 exactly), and the unequal pair feels less force than the equal pair
# of the same volume and centre distance — by the thesis' forms 36 % and 25 % less at
# :math:`\epsilon = 0.15`, exactly 31 % and 22 % less (Figure 6.14 follows this ratio over
# :math:`\alpha`).
