r"""
Figure 5.11 — 3000 radii drawn from a log-normal distribution
=============================================================

Section 5.3.1 C draws radii whose logarithm :math:`t = \ln r` is normal; the density of
:math:`r` is (5.12),

.. math:: f(r) = \frac{1}{\sqrt{2\pi}\,\sigma_t\,r}\,e^{-(\ln r-\bar t)^2/(2\sigma_t^2)},

and Figure 5.11 compares the histogram of 3000 draws with it, for a mean radius of one and
a standard deviation of 0.25. These are taken as the mean and standard deviation of
:math:`r` (not of :math:`\ln r`): :math:`\sigma_t^2 = \ln(1 + 0.25^2)`,
:math:`\bar t = -\sigma_t^2/2`. Section 5.4.1 A adds that for this powder the probability of
a radius above :math:`E(r) + 3\sigma` is "about 0.009", about 30 of the 3000 particles. We
compare that tail with the closed form and with our sample, and the sample's mean and
standard deviation and the drawn density with (5.12). 3000 draws are cheap, so the quick
settings are the full ones.
"""

# %%
# The scene: one ``size-distribution`` study, 3000 radii at a fixed seed, histogram in 30
# bins, on a radius grid that holds :math:`r = 1`.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

n_samples = pick(3000, quick=3000)
mean, sd = 1.0, 0.25
ds = solderpaste.run({
    "study": "size-distribution",
    "seed": 511,
    "title": "Thesis Figure 5.11: 3000 radii from the log-normal distribution, mean 1, std 0.25",
    "models": {"distribution": {"name": "lognormal", "mean": mean, "std": sd}},
    "parameters": {"n_samples": n_samples, "bins": 30,
                   "radius": {"start": 0.0, "stop": 2.5, "num": 501}},
    "outputs": {"variables": ["probability_density", "sample_density",
                              "expected_bin_density", "sample_mean", "sample_std",
                              "sample_max", "goodness_of_fit_p_value"]},
})
fig = draw(ds, "density")

# %%
# The tail above :math:`E(r) + 3\sigma = 1.75`: the closed form from the model's survival
# function, and the number of 3000 radii expected above it (binomial spread), against the
# thesis' "about 30". Our sample's largest radius shows that such large particles are drawn.
model = solderpaste.load("distribution", "lognormal", mean=mean, std=sd)
tail = float(model.sf(mean + 3 * sd))
n = n_samples
expected_count = n * tail
count_sd = float(np.sqrt(n * tail * (1 - tail)))

sigma_t2 = np.log1p((sd / mean) ** 2)
t_bar = np.log(mean) - sigma_t2 / 2
f_at_1 = np.exp(-(0.0 - t_bar) ** 2 / (2 * sigma_t2)) / np.sqrt(2 * np.pi * sigma_t2)  # (5.12)
pdf_at_1 = float(ds["probability_density"].squeeze().sel(weighting="number")
                 .sel(radius=1.0, method="nearest"))
sample = {v: float(ds[v].squeeze()) for v in ("sample_mean", "sample_std", "sample_max",
                                               "goodness_of_fit_p_value")}

# %%
# The thesis beside ours. The Kolmogorov–Smirnov p-value of our sample is printed as well:
# the thesis only says the histogram "agrees well with the log-normal density function".
print(f"Kolmogorov-Smirnov p-value of the {n} radii against (5.12): "
      f"{sample['goodness_of_fit_p_value']:.2f}; largest radius {sample['sample_max']:.3f}")
se_mean = sd / np.sqrt(n)
compare([
    Comparison("P(r > E(r) + 3 sigma)", thesis=0.009, ours=tail, rtol=0.06,
               source="5.4.1 A",
               why="the exact tail of this powder is 0.0083, which rounds to 0.008; the "
                   "thesis' 'about 0.009' is a loose one-digit figure (the tests and "
                   "docs/distributions.rst take 0.0083 as the value meant)"),
    Comparison("expected radii above E(r) + 3 sigma of 3000", thesis=30, ours=expected_count,
               spread=count_sd, rtol=0.17, source="5.4.1 A ('about 30')",
               why="3000 x 0.0083 = 25; the thesis' 30 is 3000 x its 0.009, rounded up"),
    Comparison("sample mean radius", thesis=mean, ours=sample["sample_mean"], spread=se_mean,
               rtol=float(f"{3 * se_mean:.2g}"), source="5.3.1 C: mean 1"),
    # three standard errors of a sample deviation, sigma sqrt((kurtosis excess + 2)/(4n))
    Comparison("sample standard deviation", thesis=sd, ours=sample["sample_std"], rtol=0.05,
               source="5.3.1 C: sigma = 0.25"),
    Comparison("density f(1) (5.12)", thesis=float(f_at_1), ours=pdf_at_1, rtol=1e-9,
               source="(5.12), closed form"),
], title="Figure 5.11: sampling the log-normal distribution (5.12)")
