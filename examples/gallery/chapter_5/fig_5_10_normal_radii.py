r"""
Figure 5.10 — 3000 radii drawn from a normal distribution
=========================================================

Section 5.3.1 B draws particle radii from the normal density (5.8),

.. math:: f(r) = \frac{1}{\sqrt{2\pi}\,\sigma}\,e^{-(r-\bar r)^2/(2\sigma^2)},

with :math:`\bar r = 1` and :math:`\sigma = 0.2`, and Figure 5.10 compares the histogram of
3000 draws with the density. The thesis draws with the Box–Muller formulas (5.9), (5.10);
we draw by exact inversion of the cdf (the distribution is the normal truncated at
:math:`r > 0`, a :math:`3\times10^{-7}` effect here), so the sample is a different one
from the same distribution. The thesis prints the smallest and largest of its 3000 radii,
0.226 and 1.760. We compare those with ours, with the spread that the smallest and largest
of 3000 draws have (exact order statistics), and the sample's mean and standard deviation
and the drawn density with the closed form (5.8). 3000 draws are cheap, so the quick
settings are the full ones.
"""

# %%
# The scene: one ``size-distribution`` study, 3000 radii at a fixed seed, histogram in 30
# bins. The radius grid holds :math:`r = 1` so that the density can be read there.
import numpy as np
from scipy import integrate, stats

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

n_samples = pick(3000, quick=3000)
ds = solderpaste.run({
    "study": "size-distribution",
    "seed": 510,
    "title": "Thesis Figure 5.10: 3000 radii from the (1, 0.2^2) normal distribution",
    "models": {"distribution": {"name": "normal", "mean": 1.0, "std": 0.2}},
    "parameters": {"n_samples": n_samples, "bins": 30,
                   "radius": {"start": 0.0, "stop": 2.0, "num": 401}},
    "outputs": {"variables": ["probability_density", "sample_density",
                              "expected_bin_density", "sample_mean", "sample_std",
                              "sample_min", "sample_max", "goodness_of_fit_p_value"]},
})
fig = draw(ds, "density")

# %%
# The smallest and the largest of :math:`n` draws are random too: the smallest has the cdf
# :math:`1-(1-F(r))^n`. Its standard deviation, from that density, says how far two samples'
# minima (the thesis' and ours) lie apart; the tolerance is the 95 % range of the difference
# of two of them, :math:`1.96\sqrt 2\,s`. By symmetry the largest has the same spread.
mean, sd, n = 1.0, 0.2, n_samples


def _minimum_density(r):
    return n * stats.norm.pdf(r, mean, sd) * stats.norm.sf(r, mean, sd) ** (n - 1)


m1 = integrate.quad(lambda r: r * _minimum_density(r), 0.0, mean, points=[mean - 3.5 * sd])[0]
m2 = integrate.quad(lambda r: r * r * _minimum_density(r), 0.0, mean, points=[mean - 3.5 * sd])[0]
extreme_sd = float(np.sqrt(m2 - m1 * m1))
two_draws = 1.96 * np.sqrt(2.0) * extreme_sd


def _tol(x: float) -> float:
    """A tolerance rounded to two digits, as it is printed."""
    return float(f"{x:.2g}")

# %%
# The thesis beside ours. The Kolmogorov–Smirnov p-value of our sample is printed as well:
# the thesis only says its histogram "agrees with the theoretical distribution".
sample = {v: float(ds[v].squeeze()) for v in ("sample_mean", "sample_std", "sample_min",
                                               "sample_max", "goodness_of_fit_p_value")}
pdf_at_mean = float(ds["probability_density"].squeeze().sel(weighting="number")
                    .sel(radius=1.0, method="nearest"))
print(f"Kolmogorov-Smirnov p-value of the {n} radii against (5.8): "
      f"{sample['goodness_of_fit_p_value']:.2f}")
print(f"expected smallest of {n}: {m1:.3f} +- {extreme_sd:.3f}; "
      f"largest: {2 * mean - m1:.3f} +- {extreme_sd:.3f}")
se_mean, se_std = sd / np.sqrt(n), sd / np.sqrt(2.0 * (n - 1))
compare([
    Comparison("smallest of the 3000 radii", thesis=0.226, ours=sample["sample_min"],
               spread=extreme_sd, rtol=_tol(two_draws / 0.226), source="5.3.1 B",
               why="the extremes of 3000 draws scatter widely; the thesis' 0.226 is 3.9 "
                   "standard deviations below the mean, an unusually low minimum"),
    Comparison("largest of the 3000 radii", thesis=1.760, ours=sample["sample_max"],
               spread=extreme_sd, rtol=_tol(two_draws / 1.760), source="5.3.1 B"),
    Comparison("sample mean radius", thesis=1.0, ours=sample["sample_mean"], spread=se_mean,
               rtol=_tol(3 * se_mean), source="(5.10): E(r) = 1"),
    Comparison("sample standard deviation", thesis=0.2, ours=sample["sample_std"],
               spread=se_std, rtol=_tol(3 * se_std / 0.2), source="(5.10): sigma = 0.2"),
    Comparison("density f(1) (5.8)", thesis=1.0 / (np.sqrt(2.0 * np.pi) * sd), ours=pdf_at_mean,
               rtol=1e-6, source="(5.8), closed form"),
], title="Figure 5.10: sampling the normal distribution (5.8)")
