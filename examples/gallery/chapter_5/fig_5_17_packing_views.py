r"""
Figure 5.17 — three- and two-dimensional views of a random packing
==================================================================

Section 5.4.1: a random packing of 3000 particles whose radii are normal with mean 1 and
standard deviation 0.15, packed by the relocation algorithm (5.19)–(5.21) in a walled cube
from an initial density of 0.8 to a mean relative overlap of :math:`10^{-4}`. Figure 5.17
shows it in three dimensions and as a cross-section; Table 5.1 gives its packing density
(5.22),

.. math:: \rho = \frac{1}{L^3}\sum_{i=1}^{N}\frac{4}{3}\pi r_i^3 = 0.6093 .

We draw the same views from the packing's centres and radii: every particle as a point in
the cube, and the circles in which the middle plane :math:`z = H/2` cuts the spheres (a
sphere of radius :math:`r` whose centre lies :math:`d < r` from the plane is cut in a
circle of radius :math:`\sqrt{r^2-d^2}`). We compare the density with Table 5.1 and
repeat the thesis' isotropy test of 5.3.4 (the particles in eight sub-cubes of the central
region, :math:`\chi^2` against a uniform distribution). Full settings: the thesis' 3000
particles (a few seconds); quick settings: 500 particles, :math:`d\epsilon = 10^{-3}`.
"""

# %%
# The scene: one ``packing`` of the thesis' powder, radii in the thesis' unit (mean 1).
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, packing_views, pick

ds = solderpaste.run({
    "study": "packing",
    "seed": 517,
    "title": "Thesis Figure 5.17: a random packing of normal radii, sigma = 0.15",
    "models": {"distribution": {"name": "normal", "mean": 1.0, "std": 0.15},
               "relaxation": "relocation"},
    "parameters": {"n_particles": pick(3000, quick=500), "tolerance": pick(1e-4, quick=1e-3),
                   "boundary": "walls"},
    "outputs": {"variables": ["radius", "centre", "box", "packing_density",
                              "powder_packing_density", "isotropy_chi2", "isotropy_p_value",
                              "octant_count", "converged", "wall_time"]},
})

# %%
# The two views, drawn from ``centre`` and ``radius``. In 3-D each particle is a dot whose
# area grows with its radius, coloured by its height; in 2-D the circles cut by the middle
# plane.
centre, radius, box = ds["centre"].values, ds["radius"].values, ds["box"].values
fig, ax3, ax2, cut_radius = packing_views(centre, radius, box)
ax3.set_title(f"{radius.size} particles in the walled cube", fontsize=9)
area_fraction = float(np.pi * np.sum(cut_radius ** 2) / (box[0] * box[1]))
rho = float(ds["packing_density"])
ax2.set_title(f"cross-section z = H/2: {cut_radius.size} circles, area fraction "
              f"{area_fraction:.3f}; packing density {rho:.4f}", fontsize=9)
fig.tight_layout()

# %%
# The middle plane misses the loose layers at the top and bottom walls, so its area
# fraction is a little above the density of the whole cube. The isotropy test counts the
# centres in the eight sub-cubes of the central region (the thesis: 246, 241, 259, 243,
# 247, 253, 243, 252, :math:`\chi^2 = 1.07`, accepted at 95 %).
counts = ds["octant_count"].values
chi2, p = float(ds["isotropy_chi2"]), float(ds["isotropy_p_value"])
print(f"converged: {int(ds['converged'])}, {float(ds['wall_time']):.1f} s; "
      f"box {box.round(3)} mean radii")
print(f"packing density {rho:.4f} (radii as sampled "
      f"{float(ds['powder_packing_density']):.4f}); middle-plane area fraction "
      f"{area_fraction:.4f}")
print(f"octant counts {counts.tolist()}: chi2 = {chi2:.2f} (7 degrees of freedom), p = {p:.2f}")
# chi-squared with 7 degrees of freedom has mean 7 and standard deviation 3.7: the thesis'
# 1.07 (p = 0.994) is an unusually even count, not a value another packing should repeat,
# so only the verdict of the test is compared.

# %%
# The thesis beside ours. One packing's density scatters by about 0.0011 from seed to seed
# (ten seeds, docs/packing.rst), so the tolerance is three of those. The isotropy test is
# compared by its verdict.
compare([
    Comparison("packing density (5.22)", thesis=0.6093, ours=rho, rtol=0.0055,
               source="Table 5.1",
               why="" if radius.size == 3000 else
               f"{radius.size} particles only (quick settings): the walls weigh more"),
    Comparison("isotropy accepted at 95 % (1 = yes)", thesis=1.0, ours=float(p > 0.05),
               rtol=0.0, source="5.3.4"),
], title="Figure 5.17: one random packing of 3000 normal radii (sigma = 0.15)")
