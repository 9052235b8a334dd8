r"""
Figure 5.22 — the microstructure of a paste of solid fraction 0.5
=================================================================

Section 5.4.2: the random packing of Figure 5.17 (3000 particles, radii normal with mean 1
and standard deviation 0.15, walled cube, Table 5.1's :math:`\rho = 0.6093`) is turned into
a dense suspension of solid volume fraction :math:`\phi = 0.5`. Every coordinate is
multiplied by the separation factor (5.24), (5.25),

.. math:: S = \frac{L_s}{L} = \left(\frac{\rho}{\phi}\right)^{1/3},
          \qquad x_{si} = S\,x_i,

so that the box of side :math:`L_s` (5.23) holds the particles at :math:`\phi`, and each
particle is then moved a distance :math:`\delta l_i = \beta_i r_i (S-1)`,
:math:`\beta_i \sim U(0, 0.9)`, in a random direction (5.26)–(5.28), which "ensures that,
after disturbance, the particles are still separated from each other without contact or
overlap". Figure 5.22 shows the result in three dimensions and as the central
cross-section. We draw both from the paste's centres and radii and compare the dry
packing's density and the separation factor with Table 5.1's, the paste's solid fraction
with (5.23), and count the pairs that touch after the disturbance. Full settings: ten
seeds of 3000 particles (one to two minutes); quick settings: 500 particles, two seeds,
:math:`d\epsilon = 10^{-3}`.
"""

# %%
# The scene: a ``microstructure`` study of the thesis' powder at :math:`\phi = 0.5` over
# ten seeds. The particle variables are those of the first paste.
import numpy as np
from scipy.spatial import cKDTree

import solderpaste
from solderpaste.gallery import Comparison, compare, packing_views, pick
from solderpaste.plot import draw

n, seeds = pick(3000, quick=500), pick(10, quick=2)
summary = ["mean_neighbour_number", "mean_gap", "packing_density", "separation_factor",
           "gap_density", "converged"]
ds = solderpaste.run({
    "study": "microstructure",
    "seed": 5220,
    "title": "Thesis Figure 5.22: microstructure of a paste of solid fraction 0.5",
    "models": {"distribution": {"name": "normal", "mean": 1.0, "std": 0.15,
                                "label": "normal sigma = 0.15"},
               "relaxation": "relocation"},
    "parameters": {"n_particles": n, "solid_fraction": 0.5, "boundary": "walls",
                   "seeds": seeds, "tolerance": pick(1e-4, quick=1e-3),
                   "neighbour_threshold": [0.3]},
    "outputs": {"variables": ["radius", "centre", "box"] + summary},
})

# %%
# The two views of the first paste: every particle as a dot in the box (area growing with
# the radius, coloured by height) and the circles cut by the middle plane :math:`z = H/2`.
centre, radius, box = ds["centre"].values, ds["radius"].values, ds["box"].values
fig, ax3, ax2, cut_radius = packing_views(centre, radius, box, shade="0.7")
ax3.set_title(f"{radius.size} particles, solid fraction 0.5", fontsize=9)
ax2.set_title(f"central cross-section: {cut_radius.size} particles cut", fontsize=9)
fig.tight_layout()

# %%
# The gaps between neighbours (closer than 0.3 mean radii), pooled over the seeds.
fig_gaps = draw(ds, "gaps")

# %%
# Checks on the first paste: its solid fraction (5.23), and the pairs of particles that
# touch or overlap after the disturbance (gap :math:`\le 0`), and the particles that cross a
# wall.
solid_fraction = float(np.sum(4.0 / 3.0 * np.pi * radius ** 3) / np.prod(box))
tree = cKDTree(centre)
pairs = np.array(sorted(tree.query_pairs(2.0 * radius.max())))
gaps = np.linalg.norm(centre[pairs[:, 0]] - centre[pairs[:, 1]], axis=1) \
    - radius[pairs[:, 0]] - radius[pairs[:, 1]]
touching = int(np.sum(gaps <= 0.0))
outside = int(np.sum((centre - radius[:, None] < 0) | (centre + radius[:, None] > box)))
rho = ds["packing_density"].squeeze("distribution")
s_factor = ds["separation_factor"].squeeze("distribution")
z = ds["mean_neighbour_number"].squeeze("distribution").sel(neighbour_threshold=0.3)
gap = ds["mean_gap"].squeeze("distribution").sel(neighbour_threshold=0.3)
print(f"{int(ds['converged'].sum())}/{ds.sizes['seed']} packings converged; dry density "
      f"{float(rho.mean()):.4f} +- {float(rho.std(ddof=1)):.4f}, S = "
      f"{float(s_factor.mean()):.4f}")
print(f"first paste: solid fraction {solid_fraction:.6f}; smallest gap {gaps.min():.2e} "
      f"mean radii; {touching} touching pairs; {outside} particles across a wall")
print(f"neighbours (gap < 0.3 mean radii): {float(z.mean()):.2f} +- {float(z.std(ddof=1)):.2f}"
      f", mean gap {float(gap.mean()):.4f} +- {float(gap.std(ddof=1)):.4f}")

# %%
# The thesis beside ours. The dry density of one packing scatters by about 0.0011 over
# seeds (docs/packing.rst): the tolerance is three of those, and a third of that for
# :math:`S`, which goes as :math:`\rho^{1/3}`.
quick_note = "" if n == 3000 else f"{n} particles only (quick settings): the walls weigh more"
compare([
    Comparison("dry packing density", thesis=0.6093, ours=float(rho.mean()),
               spread=float(rho.std(ddof=1)), rtol=0.0055, source="Table 5.1",
               why=quick_note),
    Comparison("separation factor S (5.24)", thesis=(0.6093 / 0.5) ** (1 / 3),
               ours=float(s_factor.mean()), spread=float(s_factor.std(ddof=1)), rtol=0.0019,
               source="(5.24) with Table 5.1's rho", why=quick_note),
    Comparison("solid fraction of the paste (5.23)", thesis=0.5, ours=solid_fraction,
               rtol=1e-9, source="(5.23)"),
    Comparison("touching or overlapping pairs after (5.26)-(5.28)", thesis=0.0,
               ours=float(touching), rtol=0.0, atol=0.0, source="5.3.3"),
], title="Figure 5.22: microstructure of a paste of solid fraction 0.5")
