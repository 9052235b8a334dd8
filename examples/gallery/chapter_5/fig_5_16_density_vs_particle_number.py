r"""
Figure 5.16 — packing density against the number of particles
=============================================================

Section 5.3.4: equal spheres packed by the relocation algorithm (5.19)–(5.21) in a walled
cube, from an initial density of 0.8 down to a mean relative overlap of
:math:`d\epsilon = 10^{-4}`. The packing density (5.22),

.. math:: \rho = \frac{1}{L^3}\sum_{i=1}^{N}\frac{4}{3}\pi r_i^3,

is lower for fewer particles — more of them lie at the walls, which pack loose — and
"as the particles are more than two thousand the packing density approaches a stable
value"; the thesis packs 3000 and reports :math:`\rho = 0.602` for equal spheres
(5.4.1 A). Full settings: 100 to 5000 particles, ten seeds each (a few minutes); quick
settings: 100 to 400 particles, two seeds, :math:`d\epsilon = 10^{-3}`.

Appendix 1's *grow* step enlarges a few loose particles, so (5.22) with the final radii is
a little above the density of the powder as sampled; both are compared.
"""

# %%
# The scene: a ``packing-sweep`` over the particle number, equal spheres of radius 1 (the
# thesis' unit), ``seeds`` independent packings per number.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

numbers = pick([100, 300, 1000, 2000, 3000, 5000], quick=[100, 200, 400])
ds = solderpaste.run({
    "study": "packing-sweep",
    "seed": 516,
    "title": "Thesis Figure 5.16: packing density against particle number (equal spheres)",
    "models": {"distribution": {"name": "equal", "radius": 1.0, "label": "equal spheres"},
               "relaxation": "relocation"},
    "parameters": {"n_particles": numbers, "seeds": pick(10, quick=2),
                   "tolerance": pick(1e-4, quick=1e-3), "boundary": "walls"},
    "outputs": {"variables": ["packing_density", "powder_packing_density", "contact_number",
                              "converged", "wall_time"]},
})
fig = draw(ds, "density-vs-number")

# %%
# The density at each number, mean and standard deviation over the seeds, with the wall
# time of one packing.
one = ds.isel(distribution=0)
for n in one["n_particles"].values:
    at = one.sel(n_particles=n)
    rho, powder = at["packing_density"], at["powder_packing_density"]
    print(f"N = {int(n):5d}: rho = {float(rho.mean()):.4f} +- {float(rho.std(ddof=1)):.4f} "
          f"(sampled radii {float(powder.mean()):.4f}), contacts "
          f"{float(at['contact_number'].mean()):.2f}, converged "
          f"{int(at['converged'].sum())}/{at.sizes['seed']}, "
          f"{float(at['wall_time'].mean()):.2f} s per packing")

# %%
# The thesis beside ours, at its 3000 particles (the largest number under quick settings),
# within three standard deviations of one packing (0.0011 over ten seeds, docs/packing.rst).
# Its "stable value" from 2000 on is compared as the change of the density from 2000 to
# the largest number, against zero.
n_ref = 3000 if 3000 in numbers else max(numbers)
fewer = "" if n_ref == 3000 else (f"only {n_ref} particles (quick settings): the walls' "
                                  "loose layer is a larger share of a smaller cube")
at = one.sel(n_particles=n_ref)
final, sampled = at["packing_density"], at["powder_packing_density"]
rows = [
    Comparison(f"packing density, N = {n_ref} (final radii)", thesis=0.602,
               ours=float(final.mean()), spread=float(final.std(ddof=1)), rtol=0.0055,
               source="5.4.1 A",
               why=fewer or "Appendix 1's 'grow' step enlarges a few loose particles; the "
                            "thesis does not say which radii its density counts, and its "
                            "0.602 lies between ours with the final and the sampled radii"),
    Comparison(f"packing density, N = {n_ref} (radii as sampled)", thesis=0.602,
               ours=float(sampled.mean()), spread=float(sampled.std(ddof=1)), rtol=0.0055,
               source="5.4.1 A", why=fewer),
]
if 2000 in numbers:
    change = float(one["packing_density"].sel(n_particles=max(numbers)).mean()
                   - one["packing_density"].sel(n_particles=2000).mean())
    spread = float(np.hypot(one["packing_density"].sel(n_particles=2000).std(ddof=1),
                            one["packing_density"].sel(n_particles=max(numbers)).std(ddof=1)))
    rows.append(Comparison(
        f"density change from N = 2000 to {max(numbers)}", thesis=0.0, ours=change,
        spread=spread, rtol=0.0, atol=0.005, source="5.3.4 ('stable value')",
        why="the density keeps rising with N: the walls' loose layer weighs as N^(-1/3), "
            "and the core of a 3000-particle cube packs at 0.634 (docs/packing.rst), so a "
            "walled cube has no plateau; the thesis' 'stable value' is a reading of its "
            "figure"))
compare(rows, title="Figure 5.16: packing density of equal spheres against N")
