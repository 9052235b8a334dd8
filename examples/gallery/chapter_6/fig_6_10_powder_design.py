r"""
Figure 6.10 — two narrow powders against one wide powder in the fine-pitch window
=================================================================================

Fine-pitch printing needs solder particles between 20 and 45 µm in diameter. The thesis
(section 6.1.3) packs a powder of 2400 particles of diameter :math:`N(23, 2^2)` µm with 600
of :math:`N(42, 2^2)` µm and reports: largest particle about 49 µm, smallest about 15 µm,
"less than 6 %" outside 20–45 µm, loose random packing density about 0.63, and a relative
viscosity (Sengun's (6.12) or (6.17)) near that of a log-normal powder of mean diameter
31 µm and standard deviation 9 µm — whose share of particles below 16 µm or above 46 µm is
"much higher" (Figure 6.10). The viscosity here is (6.17) at :math:`\phi = 0.5`, with
:math:`\phi_m = \rho`:

.. math:: \eta_r = \exp\left\{5\rho\left[\left(1-\frac{\phi}{\rho}\right)^{-1/2}-1\right]
          \right\}. \qquad (6.17)

Setting: 3000 particles, 5 seeds per powder, relocation to a tolerance of 1e-4 (the thesis'
3000 particles, chapter 5). The ``powder-design`` study also searches mixtures of two narrow
normal powders that stay inside the window for the lowest viscosity (beyond the thesis).
"""

# %%
# The scene. The thesis' sizes are diameters; the distributions take radii (half of them).
from dataclasses import replace

import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

mixture = {"name": "mixture", "label": "2400 N(23, 2^2) + 600 N(42, 2^2) um",
           "components": [
               {"name": "normal", "count": 2400, "mean": "11.5 um", "std": "1 um"},
               {"name": "normal", "count": 600, "mean": "21 um", "std": "1 um"}]}
lognormal = {"name": "lognormal", "label": "log-normal 31 um, 9 um",
             "mean": "15.5 um", "std": "4.5 um"}
ds = solderpaste.run({
    "study": "powder-design",
    "seed": 610,
    "title": "Thesis Figure 6.10: powder design inside the 20-45 um window",
    "models": {"distribution": [mixture, lognormal], "relaxation": "relocation",
               "viscosity": {"name": "modified-n", "n": 1.5, "label": "Eq. (6.17)"}},
    "parameters": {"n_particles": pick(3000, quick=300), "seeds": pick(5, quick=2),
                   "tolerance": pick(1e-4, quick=1e-3), "unconverged": "include",
                   "window": ["20 um", "45 um"], "target_phi": 0.5,
                   "size_ratios": pick([1.0, 1.3, 1.55], quick=[1.0, 1.5]),
                   "large_fractions": pick([0.1, 0.2, 0.3, 0.5], quick=[0.2])},
})
fig = draw(ds, "sizes")

# %%
# The sizes of one sample of the thesis' 3000 particles (the extremes the thesis quotes are
# those of its own sample), and the shares outside the window and outside 16–46 µm from
# the distributions themselves.
MIX, LOG = mixture["label"], lognormal["label"]
um = 1e-6
mix_model = solderpaste.load("distribution", "mixture", components=[
    {"name": "normal", "count": 2400, "mean": 11.5 * um, "std": 1 * um},
    {"name": "normal", "count": 600, "mean": 21 * um, "std": 1 * um}])
log_model = solderpaste.load("distribution", "lognormal", mean=15.5 * um, std=4.5 * um)
diameters = 2 * mix_model.sample(3000, np.random.default_rng(610)) / um
sample_out = float(np.mean((diameters < 20) | (diameters > 45)))
wide = {name: 1 - m.fraction_within(16 * um, 46 * um, size="diameter")
        for name, m in ((MIX, mix_model), (LOG, log_model))}
print(f"one sample of 3000: {diameters.min():.1f} to {diameters.max():.1f} um, "
      f"{100 * sample_out:.1f} % outside 20-45 um")
outside = ds["fraction_outside"]
print(f"outside 20-45 um: mixture {100 * float(outside.sel(distribution=MIX)):.1f} %, "
      f"log-normal {100 * float(outside.sel(distribution=LOG)):.1f} %")
print(f"outside 16-46 um (the shadows of Figure 6.10): mixture {100 * wide[MIX]:.2f} %, "
      f"log-normal {100 * wide[LOG]:.1f} %")

# %%
# The thesis beside ours. The mixture's share outside the window is, exactly,
# :math:`P(|z| > 1.5) = 6.68\,\%` for both of its normal powders (each mean lies 1.5
# standard deviations inside the window); a sample of 3000 spreads by
# :math:`\sqrt{0.067 \cdot 0.933/3000} = 0.5\,\%` around it.
rho = ds["mean_packing_density"]
eta = ds["relative_viscosity"]
packing_rows = [
    Comparison("packing density of the mixture", thesis=0.63,
               ours=float(rho.sel(distribution=MIX)),
               spread=float(ds["packing_density_standard_error"].sel(distribution=MIX)),
               rtol=0.0, atol=0.01, source="6.1.3 ('about 0.63')"),
    Comparison("eta_r (6.17) at phi = 0.5, mixture / log-normal", thesis=1.0,
               ours=float(eta.sel(distribution=MIX) / eta.sel(distribution=LOG)), rtol=0.1,
               source="6.1.3 ('near the value')"),
]
if not all(r.agrees for r in packing_rows):  # small packings: the quick settings
    packing_rows[0] = replace(packing_rows[0], why=(
        f"{ds.attrs['n_particles']} particles in a walled box pack looser than the thesis' "
        "3000, and the viscosity at phi = 0.5 follows the packing density steeply; with "
        "3000 particles and 5 seeds both agree"))
compare([
    Comparison("largest diameter of 3000 [um]", thesis=49.0, ours=float(diameters.max()),
               rtol=0.05, source="6.1.3"),
    Comparison("smallest diameter of 3000 [um]", thesis=15.0, ours=float(diameters.min()),
               rtol=0.10, source="6.1.3",
               why="the extremes of one sample: the smallest of 2400 N(23, 2^2) um lies "
                   "about 3.3 standard deviations below the mean, 16.4 um on average; the "
                   "thesis' 15 um (4 standard deviations) comes up in about 7 % of samples"),
    Comparison("fraction of the mixture outside 20-45 um", thesis=0.06,
               ours=float(outside.sel(distribution=MIX)), rtol=0.0, atol=0.005,
               source="6.1.3 ('less than 6 %')",
               why="the thesis' own two normals put 6.68 % outside (each mean is 1.5 standard "
                   "deviations inside the window); 'less than 6 %' is below even what a "
                   "sample of 3000 usually gives (6.7 +- 0.5 %)"),
    packing_rows[0], packing_rows[1],
], title="Figure 6.10: two narrow normal powders against one log-normal powder")

# %%
# Beyond the thesis: mixtures of two narrow normal powders (relative standard deviation
# 2/23, as the thesis' own) placed two standard deviations inside the window, over a grid
# of diameter ratios and number fractions of the large powder. Mixtures whose viscosity is
# within twice the best one's packing noise cannot be told apart by these packings.
fig_design = draw(ds, "design")
print(f"lowest eta_r at phi = 0.5: {ds.attrs['best_viscosity']:.3g} "
      f"(diameter ratio {ds.attrs['best_size_ratio']:g}, large fraction "
      f"{ds.attrs['best_large_fraction']:g}; packing noise {ds.attrs['design_noise']:.2g}); "
      f"indistinguishable from it: {int(ds['indistinguishable'].sum())} of "
      f"{int(np.isfinite(ds['design_viscosity']).sum())} mixtures")
