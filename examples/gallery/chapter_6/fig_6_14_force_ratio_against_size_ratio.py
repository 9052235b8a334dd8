r"""
Figure 6.14 — the force ratios against the size ratio
=====================================================

At the mean gap of a paste of equal spheres at :math:`\phi = 0.5`, :math:`\epsilon = 0.15`
(chapter 5), the thesis divides the forces on an unequal pair :math:`r_1 = \alpha r`,
:math:`r_2 = \beta r` by those on an equal pair of the same total volume and centre
distance (section 6.2.2 B):

.. math::

    f_\parallel = \frac{F_{\parallel 12}}{F_\parallel}
    = \frac{4\alpha^2\beta^2\epsilon}{(\alpha+\beta)^2\Delta}\ (6.31), \qquad
    f_\perp = \frac{F_{\perp 12}}{F_\perp} = \frac{2\alpha\beta}{\alpha+\beta}
    \frac{\ln\left[\frac{\Delta}{2}\left(\frac1\alpha+\frac1\beta\right)\right]}{\ln\epsilon}
    \ (6.32),

with :math:`\Delta = 2 + \epsilon - \alpha - \beta`. It reads off Figure 6.14
:math:`f_\parallel \approx 0.88`, :math:`f_\perp \approx 0.92` at :math:`\alpha = 0.9` and
0.64, 0.74 at :math:`\alpha = 0.8`. The thesis prints :math:`\beta = (2-\alpha^2)^{1/3}`;
equal volume needs :math:`\beta = (2-\alpha^3)^{1/3}`, and the figure was drawn with the
cube. We compare the readings with (6.31), (6.32) and with the exact two-sphere resistance
(Jeffrey & Onishi 1984), which keeps the trend but weakens it.
"""

# %%
# The scene: the thesis' model ((6.21) along, (6.25) across) and the exact resistance over
# the size ratio.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

THESIS, EXACT = "thesis (6.21), (6.25)", "exact (Jeffrey & Onishi)"
alphas = np.unique(np.append(np.linspace(0.5, 1.0, pick(51, quick=11)), [0.8, 0.9])).tolist()
ds = solderpaste.run({
    "study": "force-ratio",
    "title": "Thesis Figure 6.14: effect of alpha on f_perp and f_par (epsilon = 0.15)",
    "models": {"resistance": [{"name": "thesis-asymptote", "across": "6.25", "label": THESIS},
                              {"name": "jeffrey-onishi", "label": EXACT}]},
    "parameters": {"size_ratio": alphas, "gap_ratio": 0.15},
})
fig = draw(ds, "figure-6-14")

# %%
# The thesis' readings beside (6.31), (6.32) (through the study) and beside the exact
# resistance. The readings are of a small printed figure, to two decimals: 0.015 is the
# tolerance. (The exact rows after the first that differs share its explanation.)
eps = 0.15
f_par = ds["force_ratio_along"].sel(gap_ratio=eps)
f_perp = ds["force_ratio_across"].sel(gap_ratio=eps)
exact_why = ("the exact resistance (sphere 1 = alpha r moving, sphere 2 held) keeps the "
             "O(1) terms the thesis' leading-order forms leave out, which depend less steeply "
             "on the gap: away from alpha = 1 the ratios fall less (f_par 0.69 against 0.64 "
             "at alpha = 0.8, 0.28 against 0.18 at 0.5); across the line of centres the O(1) "
             "part dominates and scales with the moving sphere's radius, so near alpha = 1 "
             "f_perp falls about like alpha itself (0.90 at 0.9), slightly faster than (6.32)")
rows = []
for alpha, read_par, read_perp in ((0.9, 0.88, 0.92), (0.8, 0.64, 0.74)):
    for name, var, reading in (("f_par", f_par, read_par), ("f_perp", f_perp, read_perp)):
        rows.append(Comparison(f"{name} at alpha = {alpha}, thesis model", thesis=reading,
                               ours=float(var.sel(model=THESIS, size_ratio=alpha)),
                               rtol=0.0, atol=0.015, source="Figure 6.14, 6.2.2 B"))
for alpha, read_par, read_perp in ((0.9, 0.88, 0.92), (0.8, 0.64, 0.74)):
    for name, var, reading in (("f_par", f_par, read_par), ("f_perp", f_perp, read_perp)):
        rows.append(Comparison(f"{name} at alpha = {alpha}, exact", thesis=reading,
                               ours=float(var.sel(model=EXACT, size_ratio=alpha)),
                               rtol=0.0, atol=0.015, source="Figure 6.14, 6.2.2 B",
                               why=exact_why if (alpha, name) == (0.9, "f_perp") else ""))

# %%
# (6.31) written out here, once with the cube (equal volume) and once with the square the
# thesis prints: only the cube meets the figure.
def f_par_formula(alpha, beta):
    delta = 2 + eps - alpha - beta
    return 4 * alpha**2 * beta**2 * eps / ((alpha + beta) ** 2 * delta)


rows.append(Comparison("f_par at alpha = 0.9, (6.31) with beta = (2 - alpha^3)^(1/3)",
                       thesis=0.88, ours=f_par_formula(0.9, (2 - 0.9**3) ** (1 / 3)),
                       rtol=0.0, atol=0.015, source="Figure 6.14"))
rows.append(Comparison("f_par at alpha = 0.9, (6.31) with beta = (2 - alpha^2)^(1/3) as printed",
                       thesis=0.88, ours=f_par_formula(0.9, (2 - 0.9**2) ** (1 / 3)),
                       rtol=0.0, atol=0.015, source="Figure 6.14, 6.2.2 A",
                       why="the printed beta is a misprint: (2 - alpha^2)^(1/3) does not keep "
                           "the volume, and the figure was drawn with the cube"))
compare(rows, title="Figure 6.14 at epsilon = 0.15")

# %%
# Beta and the unequal pair's gap, from the Dataset, against equal volume and equal centre
# distance, and the study's ratios against (6.31) over the whole range of alpha.
beta = ds["partner_size_ratio"]
big_delta = ds["unequal_gap_ratio"].sel(gap_ratio=eps)
a = ds["size_ratio"]
print(f"largest |alpha^3 + beta^3 - 2| = {float(abs(a**3 + beta**3 - 2).max()):.1e}; "
      f"largest |alpha + beta + Delta - 2 - epsilon| = "
      f"{float(abs(a + beta + big_delta - 2 - eps).max()):.1e}")
closed = f_par_formula(a.values, beta.values)
print(f"largest relative difference of f_par from (6.31): "
      f"{float(np.max(np.abs(f_par.sel(model=THESIS).values / closed - 1))):.1e}")
