r"""
Table 5.1 — statistics of one random packing
============================================

Table 5.1 gives the statistics of the packing of Figure 5.17: 3000 particles whose radii
are normal with mean 1 and standard deviation 0.15, packed by the relocation algorithm
(5.19)–(5.21) in a walled cube to a mean relative overlap of :math:`10^{-4}`. It lists the
packing density (5.22), 0.6093; the number of particles in eleven size classes of equal
width from the smallest radius, 0.51556, to the largest, 1.51673; and how many particles
have each contact number (two particles touch when their gap is below :math:`10^{-2}r`,
5.4.1 B; particles at the walls are not counted). Its contact column sums to 1306
particles, with a mean of 5.95 contacts.

The thesis gives one packing; we pack ten (different seeds) and give the mean and the
spread over them, and bin our sampled radii in the thesis' own classes. A size class of
3000 independent draws holds a binomial number of particles, so the tolerance of each is
three standard deviations of the difference of one packing from the mean of ten; for the
contact numbers the spread over our seeds stands in for the binomial one. Full settings:
3000 particles, ten seeds (about a minute); quick settings: 500 particles, two seeds,
:math:`d\epsilon = 10^{-3}` (the size classes are then scaled by 500/3000).
"""

# %%
# The ten packings: one ``packing`` scene per seed.
import dataclasses

import matplotlib.pyplot as plt
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick

n, seeds = pick(3000, quick=500), pick(10, quick=2)
runs = [solderpaste.run({
    "study": "packing",
    "seed": 5100 + k,
    "title": "Thesis Table 5.1: a random packing of normal radii, sigma = 0.15",
    "models": {"distribution": {"name": "normal", "mean": 1.0, "std": 0.15},
               "relaxation": "relocation"},
    "parameters": {"n_particles": n, "tolerance": pick(1e-4, quick=1e-3), "boundary": "walls"},
    "outputs": {"variables": ["powder_radius", "packing_density", "powder_packing_density",
                              "contact_number", "contact_frequency", "converged"]},
}) for k in range(seeds)]

# %%
# Table 5.1 as printed.
edges = np.linspace(0.51556, 1.51673, 12)
thesis_sizes = np.array([10, 55, 161, 446, 667, 711, 513, 291, 105, 33, 8])
thesis_contacts = dict(zip(range(3, 14), (80, 176, 311, 279, 233, 129, 62, 21, 13, 1, 1)))
thesis_counted = sum(thesis_contacts.values())
thesis_mean_contacts = sum(k * v for k, v in thesis_contacts.items()) / thesis_counted

# %%
# Ours: the sampled radii in the thesis' classes, and the percentage of the counted
# particles with each contact number, per seed.
sizes = np.array([np.histogram(ds["powder_radius"].values, bins=edges)[0] for ds in runs])
outside = np.array([np.sum((ds["powder_radius"].values < edges[0])
                           | (ds["powder_radius"].values > edges[-1])) for ds in runs])
k_max = max(max(thesis_contacts), *(int(ds["contacts"].max()) for ds in runs))
freq = np.zeros((seeds, k_max + 1))
for i, ds in enumerate(runs):
    freq[i, ds["contacts"].values] = ds["contact_frequency"].values
counted = freq.sum(axis=1)
percent = 100.0 * freq / counted[:, None]
rho = np.array([float(ds["packing_density"]) for ds in runs])
rho_sampled = np.array([float(ds["powder_packing_density"]) for ds in runs])
z = np.array([float(ds["contact_number"]) for ds in runs])
print(f"{seeds} packings of {n} particles, {sum(int(ds['converged']) for ds in runs)} "
      f"converged; radii outside the thesis' classes: {outside.mean():.1f} per packing")
print(f"packing density {rho.mean():.4f} +- {rho.std(ddof=1):.4f} (radii as sampled "
      f"{rho_sampled.mean():.4f}); counted particles {counted.mean():.0f}; "
      f"{percent[:, :3].sum(axis=1).mean():.2f} % have fewer than 3 contacts")

# %%
# The table beside ours, drawn: size classes (scaled to 3000 particles) and the contact
# number histogram in per cent of the counted particles.
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
mid = 0.5 * (edges[1:] + edges[:-1])
scale = 3000 / n
ax1.bar(mid, sizes.mean(axis=0) * scale, width=0.8 * np.diff(edges),
        yerr=sizes.std(axis=0, ddof=1) * scale, capsize=3, color="0.7",
        label=f"ours, mean and spread of {seeds} packings")
ax1.plot(mid, thesis_sizes, "ko", label="Table 5.1")
ax1.set_xlabel("particle radius [mean radii]")
ax1.set_ylabel("particles per size class [1] (of 3000)")
ax1.legend(fontsize=8)
ks = np.arange(k_max + 1)
ax2.bar(ks, percent.mean(axis=0), yerr=percent.std(axis=0, ddof=1), capsize=3, color="0.7",
        label="ours")
ax2.plot(list(thesis_contacts), 100.0 * np.array(list(thesis_contacts.values()))
         / thesis_counted, "ko", label="Table 5.1")
ax2.set_xlabel("contact number [1]")
ax2.set_ylabel("counted particles [%]")
ax2.legend(fontsize=8)
fig.suptitle(f"Table 5.1: {n} normal radii (sigma = 0.15), walled cube", fontsize=10)
fig.tight_layout()

# %%
# The comparison, row by row. A size class of :math:`n` draws with probability :math:`p`
# has the binomial standard deviation :math:`\sqrt{np(1-p)}`.
spread_factor = np.sqrt(1.0 + 1.0 / seeds)  # one packing (the thesis') against our mean
shape_why = ("the thesis' histogram leans to fewer contacts than ours (6.1 % with 3 "
             "contacts against our 1.3 %), though its mean is close; the low shares hang on "
             "the contact gap: with Appendix 1's absolute 0.005 instead of the text's "
             "1e-2 r one of our packings has 4.6 % with 3 contacts and a mean of 5.62, so "
             "the thesis' count may lie between the two; the wall margin does not change the "
             "shares (checked at 3.4 radii)")
quick_note = "" if n == 3000 else f"{n} particles only (quick settings)"
rows = [
    Comparison("packing density (5.22)", thesis=0.6093, ours=rho.mean(),
               spread=rho.std(ddof=1), rtol=0.0055, source="Table 5.1", why=quick_note),
    Comparison("mean contact number", thesis=thesis_mean_contacts, ours=z.mean(),
               spread=z.std(ddof=1), rtol=0.017, source="Table 5.1 (from its column)",
               why=quick_note),
    Comparison("counted particles (away from the walls)", thesis=thesis_counted,
               ours=counted.mean() * scale, spread=counted.std(ddof=1) * scale, rtol=0.05,
               source="Table 5.1 (column sum)",
               why="we leave out particles within 1.75 own radii of a wall (Appendix 1's "
                   "test); the thesis' 1306 of 3000 amounts to a margin of about 3.4 radii "
                   "(which gives 1338 in one of our packings), so its contact statistics "
                   "come from a smaller central region"),
]
for c in range(11):
    p = thesis_sizes[c] / 3000
    sd = np.sqrt(n * p * (1 - p))
    rows.append(Comparison(
        f"radii {edges[c]:.5f}-{edges[c + 1]:.5f}", thesis=thesis_sizes[c],
        ours=sizes[:, c].mean() * scale, spread=sizes[:, c].std(ddof=1) * scale,
        rtol=float(f"{3 * sd * spread_factor / (p * n):.2g}"), source="Table 5.1"))
for k, v in thesis_contacts.items():
    p = v / thesis_counted
    s = max(float(percent[:, k].std(ddof=1)) / 100.0, np.sqrt(p * (1 - p) / counted.mean()))
    row = Comparison(
        f"{k} contacts [% of counted]", thesis=100 * p, ours=percent[:, k].mean(),
        spread=percent[:, k].std(ddof=1), rtol=float(f"{3 * s * spread_factor / p:.2g}"),
        source="Table 5.1")
    if not row.agrees:
        row = dataclasses.replace(row, why=quick_note or shape_why)
    rows.append(row)
compare(rows, title=f"Table 5.1: {seeds} packings of {n} normal radii (sigma = 0.15)")
