r"""
Figure 5.20 — contact-number histograms of equal and of distributed spheres
===========================================================================

Section 5.4.1 B: the percentage of particles with each contact number in a random packing
of 3000 equal spheres and in one of 3000 normally distributed spheres (mean radius 1,
standard deviation 0.1), packed by the relocation algorithm (5.19)–(5.21) in a walled cube
to a mean relative overlap of :math:`10^{-4}`. Two particles are in contact when their gap
is below :math:`10^{-2}r`; particles at the walls are not counted. "For distributed
particles the contact number has a wider range than that of equal particles", and the mean
contact number of equal spheres is 6.04. The thesis prints no percentages for this figure,
so we compare that mean and the claim, as the standard deviation of the contact number.
The thesis packs one of each; we pack ten (full settings, a few minutes) and pool their
histograms; quick settings: 400 particles, two seeds, :math:`d\epsilon = 10^{-3}`.
"""

# %%
# The scene: a ``packing-sweep`` of the two powders, asking for the contact histogram.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

n = pick(3000, quick=400)
ds = solderpaste.run({
    "study": "packing-sweep",
    "seed": 520,
    "title": "Thesis Figure 5.20: contact number histograms",
    "models": {"distribution": [
        {"name": "equal", "radius": 1.0, "label": "equal"},
        {"name": "normal", "mean": 1.0, "std": 0.1, "label": "normal, sigma = 0.1"}],
        "relaxation": "relocation"},
    "parameters": {"n_particles": n, "seeds": pick(10, quick=2),
                   "tolerance": pick(1e-4, quick=1e-3), "boundary": "walls"},
    "outputs": {"variables": ["packing_density", "contact_number", "contact_frequency"]},
})
fig = draw(ds, "contact-histogram")

# %%
# The pooled histograms in per cent, and the mean and standard deviation of the contact
# number of each powder (per packing, then mean and spread over the seeds).
freq = ds["contact_frequency"].squeeze("n_particles")
k = ds["contacts"].values
width = {}
for label in ds["distribution"].values:
    f = freq.sel(distribution=label).values  # (seed, contacts)
    pooled = f.sum(axis=0)
    print(f"{label:20s}: " + ", ".join(f"{kk}: {100 * v / pooled.sum():.1f} %"
                                       for kk, v in zip(k, pooled) if v))
    mean = (f * k).sum(axis=1) / f.sum(axis=1)
    sd = np.sqrt((f * (k - mean[:, None]) ** 2).sum(axis=1) / f.sum(axis=1))
    width[label] = (float(sd.mean()), float(sd.std(ddof=1)))
    print(f"{'':20s}  contacts {mean.mean():.3f} +- {mean.std(ddof=1):.3f}, standard "
          f"deviation {sd.mean():.3f} +- {sd.std(ddof=1):.3f}, range {k[pooled > 0].min()}"
          f"-{k[pooled > 0].max()}")

# %%
# The thesis beside ours. The mean contact number of one packing scatters by about 0.033
# over seeds (docs/packing.rst): the tolerance is three of those.
z_equal = ds["contact_number"].sel(distribution="equal").squeeze("n_particles")
wider = width["normal, sigma = 0.1"][0] > width["equal"][0]
compare([
    Comparison("mean contact number, equal spheres", thesis=6.04, ours=float(z_equal.mean()),
               spread=float(z_equal.std(ddof=1)), rtol=0.017, source="5.4.1 B",
               why="" if n == 3000 else f"{n} particles only (quick settings)"),
    Comparison("contact numbers spread wider for sigma = 0.1 (1 = yes)", thesis=1.0,
               ours=float(wider), rtol=0.0, source="5.4.1 B, Figure 5.20"),
], title="Figure 5.20: contact-number histograms")
