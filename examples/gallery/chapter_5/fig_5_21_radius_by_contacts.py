r"""
Figure 5.21 — mean particle radius against the contact number
=============================================================

Section 5.4.1 B: in a random packing of distributed particles "the contact number of large
particles is higher than the contact number of small particles"; Figure 5.21 shows the
mean radius of the particles with each contact number. The thesis does not name the powder
of this figure; we take that of Figure 5.17 and Table 5.1 — 3000 particles, radii normal
with mean 1 and standard deviation 0.15, packed by the relocation algorithm (5.19)–(5.21)
in a walled cube to a mean relative overlap of :math:`10^{-4}`, contacts at gaps below
:math:`10^{-2}r`, particles at the walls not counted. The figure carries no values in the
text, so we compare its claim — the radius rises with the contact number, as a rank
correlation — and Table 5.1's mean radius of 1.000. Full settings: ten packings (a minute
or two); quick settings: 500 particles, two seeds, :math:`d\epsilon = 10^{-3}`.
"""

# %%
# The packings: one ``packing`` scene per seed, asking for each particle's contacts.
import warnings

import matplotlib.pyplot as plt
import numpy as np
from scipy import stats

import solderpaste
from solderpaste.gallery import Comparison, compare, pick

n, seeds = pick(3000, quick=500), pick(10, quick=2)
runs = [solderpaste.run({
    "study": "packing",
    "seed": 5210 + k,
    "title": "Thesis Figure 5.21: mean radius against contact number",
    "models": {"distribution": {"name": "normal", "mean": 1.0, "std": 0.15},
               "relaxation": "relocation"},
    "parameters": {"n_particles": n, "tolerance": pick(1e-4, quick=1e-3), "boundary": "walls"},
    "outputs": {"variables": ["radius", "particle_contacts", "contact_counted",
                              "mean_radius_by_contacts", "contact_frequency"]},
}) for k in range(seeds)]

# %%
# The mean radius per contact number of each packing (``mean_radius_by_contacts``), and
# over all packings pooled (weighted by the number of particles with that contact number).
k_max = max(int(ds["contacts"].max()) for ds in runs)
ks = np.arange(k_max + 1)
freq = np.zeros((seeds, k_max + 1))
mean_r = np.full((seeds, k_max + 1), np.nan)
for i, ds in enumerate(runs):
    c = ds["contacts"].values
    freq[i, c] = ds["contact_frequency"].values
    mean_r[i, c] = ds["mean_radius_by_contacts"].values
pooled = np.nansum(mean_r * freq, axis=0) / np.where(freq.sum(axis=0) > 0, freq.sum(axis=0),
                                                      np.nan)
with warnings.catch_warnings():  # a contact number held in one packing only: no spread
    warnings.simplefilter("ignore", RuntimeWarning)
    spread = np.nanstd(np.where(freq > 0, mean_r, np.nan), axis=0, ddof=1)
shown = freq.sum(axis=0) >= 5  # contact numbers held by at least five particles

fig, ax = plt.subplots(figsize=(6.4, 4.8))
ax.errorbar(ks[shown], pooled[shown], yerr=spread[shown], fmt="o-", capsize=3,
            label=f"ours: {seeds} packings, spread over packings")
ax.axhline(1.0, color="0.5", lw=0.8, ls="--", label="mean radius of the powder")
ax.set_xlabel("contact number [1]")
ax.set_ylabel("mean radius of the particles with that contact number [mean radii]")
ax.set_title(f"Figure 5.21: {n} normal radii (sigma = 0.15), walled cube", fontsize=10)
ax.grid(True, alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()

# %%
# The claim as a number: Spearman's rank correlation of radius and contact number over the
# counted particles of all packings, and the slope of the mean radius per contact.
radius = np.concatenate([ds["radius"].values[ds["contact_counted"].values == 1] for ds in runs])
contacts = np.concatenate([ds["particle_contacts"].values[ds["contact_counted"].values == 1]
                           for ds in runs])
all_radii = np.array([ds["radius"].values.mean() for ds in runs])
rho_s, p_value = stats.spearmanr(radius, contacts)
slope = np.polyfit(contacts, radius, 1)[0]
for kk in ks[shown]:
    print(f"{kk:2d} contacts: {int(freq[:, kk].sum()):5d} particles, mean radius "
          f"{pooled[kk]:.3f} +- {spread[kk]:.3f}")
print(f"Spearman rank correlation {rho_s:.3f} (p = {p_value:.1e}) over {radius.size} "
      f"particles; the radius rises {slope:.4f} per contact")

# %%
# The thesis beside ours.
compare([
    Comparison("radius rises with contact number (1 = yes)", thesis=1.0,
               ours=float(rho_s > 0 and p_value < 0.01), rtol=0.0, source="5.4.1 B"),
    Comparison("mean radius of the packing", thesis=1.000, ours=float(all_radii.mean()),
               rtol=float(f"{3 * 0.15 / np.sqrt(n):.2g}"), source="Table 5.1 (mean radius)"),
], title="Figure 5.21: mean radius against contact number")
