r"""
Figures 5.18 and 5.19 — packing density and contact number against the spread of the radii
==========================================================================================

Section 5.4.1 A, B: powders of mean radius 1 whose radii are normal (standard deviation 0
to 0.25) or log-normal (0.15 to 0.45), 3000 particles each, packed by the relocation
algorithm (5.19)–(5.21) in a walled cube to a mean relative overlap of :math:`10^{-4}`.
The packing density (5.22),

.. math:: \rho = \frac{1}{L^3}\sum_{i=1}^{N}\frac{4}{3}\pi r_i^3,

rises with the spread — small particles fill the voids between large ones — and at the
same standard deviation the log-normal powder packs "slightly higher" than the normal one
(Figure 5.18); the mean contact number (gap below :math:`10^{-2}r`, particles at the walls
not counted) falls from 6.04 for equal spheres (Figure 5.19). The thesis prints
:math:`\rho = 0.602` for equal spheres (5.4.1 A), 0.6093 for the normal powder of
:math:`\sigma = 0.15` (Table 5.1), 0.62 and 0.63 for :math:`\sigma = 0.22` and 0.30
(6.1.3, read off Figure 5.18; it does not say which distribution) and about 0.65 for
:math:`\sigma = 0.477` (5.4.2 A, log-normal). Full settings: eleven powders, ten seeds each
(several minutes); quick settings: four powders of 300 particles, two seeds,
:math:`d\epsilon = 10^{-3}`.
"""

# %%
# The scene: a ``packing-sweep`` over the standard deviation of two families of powders;
# the two share the ``std`` dimension (NaN where a family has no such point).
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

normal_std = pick([0.0, 0.05, 0.10, 0.15, 0.22, 0.25], quick=[0.0, 0.15])
lognormal_std = pick([0.15, 0.22, 0.30, 0.40, 0.477], quick=[0.15, 0.30])
n = pick(3000, quick=300)
result = solderpaste.run({
    "study": "packing-sweep",
    "seed": 518,
    "title": "Thesis Figures 5.18, 5.19: packing against the spread of the radii",
    "models": {"distribution": [
        {"name": "normal", "mean": 1.0, "std": normal_std, "label": "normal"},
        {"name": "lognormal", "mean": 1.0, "std": lognormal_std, "label": "log-normal"}],
        "relaxation": "relocation"},
    "parameters": {"n_particles": n, "seeds": pick(10, quick=2),
                   "tolerance": pick(1e-4, quick=1e-3), "boundary": "walls"},
    "outputs": {"variables": ["packing_density", "powder_packing_density", "contact_number",
                              "radius_relative_std", "converged", "final_mean_overlap",
                              "wall_time"]},
})
ds = result.squeeze("n_particles")  # one particle number: the figures draw from ``result``

# %%
# Figure 5.18: the packing density, mean and spread over the seeds, against the measured
# relative standard deviation of the sampled radii.
fig_density = draw(result, "density")

# %%
# Figure 5.19: the mean contact number.
fig_contacts = draw(result, "contact-number")

# %%
# Each powder's numbers. The widest powders do not all reach :math:`10^{-4}` within the
# thesis' 30 rounds of Appendix 1; their final mean relative overlap stays near
# :math:`1.5\times10^{-4}` (docs/packing.rst), and they are kept.


def stats(label: str, std: float, var: str = "packing_density") -> tuple[float, float]:
    v = ds[var].sel(distribution=label, std=std)
    return float(v.mean()), float(v.std(ddof=1))


for label, values in (("normal", normal_std), ("log-normal", lognormal_std)):
    for s in values:
        at = ds.sel(distribution=label, std=s)
        print(f"{label:10s} sigma = {s:5.3f}: rho = {float(at['packing_density'].mean()):.4f}"
              f" +- {float(at['packing_density'].std(ddof=1)):.4f} (sampled "
              f"{float(at['powder_packing_density'].mean()):.4f}), contacts "
              f"{float(at['contact_number'].mean()):.3f} +- "
              f"{float(at['contact_number'].std(ddof=1)):.3f}, converged "
              f"{int(at['converged'].sum())}/{at.sizes['seed']} (final mean overlap "
              f"{float(at['final_mean_overlap'].mean()):.1e}), "
              f"{float(at['wall_time'].mean()):.1f} s per packing")

# %%
# The thesis beside ours. A four-digit thesis value is compared within three standard
# deviations of one packing (0.0011 in density, 0.033 in contacts, over ten seeds); a
# two-digit one (0.62, 0.63, 0.65) within its rounding, 0.005.
quick_note = "" if n == 3000 else f"{n} particles only (quick settings): the walls weigh more"
rows = []


def row(quantity, thesis, label, std, var="packing_density", source="", why="", **tol):
    if std not in (normal_std if label == "normal" else lognormal_std):
        return
    mean, spread = stats(label, std, var)
    if quick_note:  # under quick settings the small cube explains any difference first
        why = quick_note + (f"; {why}" if why else "")
    rows.append(Comparison(quantity, thesis=thesis, ours=mean, spread=spread, source=source,
                           why=why, **tol))


grow = ("Appendix 1's 'grow' step enlarges a few loose particles: with the radii as "
        "sampled the density is {:.4f}; the thesis does not say which radii its density "
        "counts, and its 0.602 lies between the two")
if 0.0 in normal_std:
    sampled = float(ds["powder_packing_density"].sel(distribution="normal", std=0.0).mean())
    row("rho, equal spheres", 0.602, "normal", 0.0, source="5.4.1 A", rtol=0.0055,
        why=grow.format(sampled))
row("rho, normal sigma = 0.15", 0.6093, "normal", 0.15, source="Table 5.1", rtol=0.0055)
why_022 = ("the thesis does not say whether its sigma = 0.22 powder is normal or "
           "log-normal; the log-normal one packs denser (docs/microstructure.rst)")
row("rho, normal sigma = 0.22", 0.62, "normal", 0.22, source="6.1.3", rtol=0.0, atol=0.005,
    why=why_022)
row("rho, log-normal sigma = 0.22", 0.62, "log-normal", 0.22, source="6.1.3", rtol=0.0,
    atol=0.005, why=why_022)
row("rho, log-normal sigma = 0.30", 0.63, "log-normal", 0.30, source="6.1.3", rtol=0.0,
    atol=0.005, why="our density rises less with the spread than the thesis' two-digit "
                    "readings of its Figure 5.18")
row("rho, log-normal sigma = 0.477", 0.65, "log-normal", 0.477, source="5.4.2 A ('about')",
    rtol=0.0, atol=0.005)
row("contact number, equal spheres", 6.04, "normal", 0.0, var="contact_number",
    source="5.4.1 B", rtol=0.017)
# "Slightly higher" for the log-normal powder is compared as its density excess over the
# normal one at the same sigma, beyond two standard errors of the difference of the means.
common = sorted(set(normal_std) & set(lognormal_std))
n_seeds = ds.sizes["seed"]
for s in common:
    (m_log, s_log), (m_norm, s_norm) = stats("log-normal", s), stats("normal", s)
    excess, se = m_log - m_norm, float(np.hypot(s_log, s_norm) / np.sqrt(n_seeds))
    print(f"sigma = {s:g}: log-normal minus normal density {excess:+.4f} +- {se:.4f}")
    rows.append(Comparison(
        f"log-normal denser than normal at sigma = {s:g} (1 = yes)", thesis=1.0,
        ours=float(excess > 2 * se), rtol=0.0, source="5.4.1 A",
        why=f"at this sigma the two pack alike within the noise ({excess:+.4f} +- {se:.4f})"
        if excess <= 2 * se else ""))
z = ds["contact_number"].mean("seed")
fewer = float(z.sel(distribution="log-normal", std=max(lognormal_std))) < \
    float(z.sel(distribution="normal", std=0.0))
rows.append(Comparison(f"fewer contacts at sigma = {max(lognormal_std):g} than for equal "
                       "spheres (1 = yes)", thesis=1.0, ours=float(fewer), rtol=0.0,
                       source="5.4.1 B"))
compare(rows, title="Figures 5.18, 5.19: packing density and contact number against sigma")
