r"""
Figures 5.23 and 5.24 — neighbour number and gap against the spread of the radii
================================================================================

Section 5.4.2: pastes of solid fraction :math:`\phi = 0.5` made from random packings of
3000 particles of mean radius 1 (walled cube, relocation algorithm to a mean relative
overlap of :math:`10^{-4}`), separated by :math:`S = (\rho/\phi)^{1/3}` (5.24), (5.25) and
disturbed (5.26)–(5.28). Two particles are neighbours when their gap is below 0.3 mean
radii; Figure 5.23 shows the mean neighbour number and Figure 5.24 the mean gap between
neighbours against the standard deviation of the radii, from equal spheres to 0.477. The
thesis prints: equal spheres have "above seven" neighbours (against about six contacts)
and a mean gap of 0.147; at :math:`\sigma = 0.477` the gap is "about 0.215"; the dry
densities 0.603 and about 0.65 give :math:`S = 1.06` and 1.091. The thesis' log-normal
powders span 0.15 to 0.45 and its 0.477 powder is log-normal (5.4.1 A), so the spread
powders here are log-normal. Full settings: six powders, ten seeds each (a few minutes);
quick settings: three powders of 300 particles, two seeds, :math:`d\epsilon = 10^{-3}`.
"""

# %%
# The scene: a ``microstructure`` study over six powders, ten seeds each. The widest
# powders do not all reach :math:`10^{-4}` within Appendix 1's 30 rounds (their mean
# relative overlap stays near :math:`1.5\times10^{-4}`, far below the
# :math:`0.1(S-1) \approx 6\times10^{-3}` that the separation needs), so unconverged
# packings are included and flagged.
import numpy as np

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

spreads = pick([0.15, 0.22, 0.30, 0.40, 0.477], quick=[0.22, 0.477])
n, seeds = pick(3000, quick=300), pick(10, quick=2)
powders = [{"name": "equal", "radius": 1.0, "label": "equal"}] + [
    {"name": "lognormal", "mean": 1.0, "std": s, "label": f"log-normal {s:g}"} for s in spreads]
ds = solderpaste.run({
    "study": "microstructure",
    "seed": 5230,
    "title": "Thesis Figures 5.23, 5.24: neighbours and gaps against the spread of the radii",
    "models": {"distribution": powders, "relaxation": "relocation"},
    "parameters": {"n_particles": n, "solid_fraction": 0.5, "boundary": "walls",
                   "seeds": seeds, "tolerance": pick(1e-4, quick=1e-3),
                   "neighbour_threshold": [0.3], "unconverged": "include"},
    "outputs": {"variables": ["mean_neighbour_number", "mean_gap", "radius_relative_std",
                              "packing_density", "separation_factor", "converged"]},
})

# %%
# Figures 5.23 (left) and 5.24 (right): mean and spread over the seeds against the
# measured relative standard deviation of the radii.
fig = draw(ds, "neighbours")

# %%
# Each powder's numbers.
at = ds.sel(neighbour_threshold=0.3)


def stat(var: str, label: str) -> tuple[float, float]:
    v = at[var].sel(distribution=label)
    return float(v.mean()), float(v.std(ddof=1))


for label in ds["distribution"].values:
    z, gap, rho, s = (stat(v, label) for v in ("mean_neighbour_number", "mean_gap",
                                                "packing_density", "separation_factor"))
    print(f"{label:16s} sigma {stat('radius_relative_std', label)[0]:.3f}: neighbours "
          f"{z[0]:.2f} +- {z[1]:.2f}, gap {gap[0]:.4f} +- {gap[1]:.4f}, dry rho {rho[0]:.4f},"
          f" S {s[0]:.4f}, converged {int(at['converged'].sel(distribution=label).sum())}"
          f"/{ds.sizes['seed']}")

# %%
# The thesis beside ours. A three-digit thesis value is compared within three standard
# deviations of one paste of ours (from the spread over seeds), a value it calls "about"
# within 0.005, and its separation factors within their last printed digit.
quick_note = "" if n == 3000 else f"{n} particles only (quick settings)"
wide = f"log-normal {max(spreads):g}"
gap_rise = stat("mean_gap", wide)[0] - stat("mean_gap", "equal")[0]
gap_why = ("not from how the mean is taken: over pairs or over particles, with or without "
           "the particles at the walls, gaps over the pair's own mean radius, or an "
           "isotropic disturbance instead of (5.28) move one of our pastes by at most 0.006 "
           "(checked at 3000 particles); the thesis' gap rises more steeply with sigma "
           f"(0.068 from 0 to {max(spreads):g}, ours {gap_rise:.3f}), and the cause is not "
           "found")


def three_sd(label: str, var: str, thesis: float) -> float:
    return float(f"{3 * stat(var, label)[1] * np.sqrt(1 + 1 / ds.sizes['seed']) / thesis:.2g}")


def note(why: str) -> str:
    return quick_note + (f"; {why}" if why and quick_note else why)


z_equal, gap_equal = stat("mean_neighbour_number", "equal"), stat("mean_gap", "equal")
rows = [
    Comparison("neighbours above 7, equal spheres (1 = yes)", thesis=1.0,
               ours=float(z_equal[0] > 7.0), rtol=0.0, source="5.4.2 A", why=note("")),
    Comparison("mean gap, equal spheres", thesis=0.147, ours=gap_equal[0], spread=gap_equal[1],
               rtol=three_sd("equal", "mean_gap", 0.147), source="5.4.2 B",
               why=note(gap_why)),
    Comparison(f"mean gap, {wide}", thesis=0.215, ours=stat("mean_gap", wide)[0],
               spread=stat("mean_gap", wide)[1], rtol=0.0, atol=0.005,
               source="5.4.2 B ('about')", why=note(gap_why)),
    Comparison("dry density, equal spheres", thesis=0.603,
               ours=stat("packing_density", "equal")[0],
               spread=stat("packing_density", "equal")[1], rtol=0.0055, source="5.4.2 A",
               why=note("with the final radii, after Appendix 1's 'grow' step; the "
                        "thesis itself gives 0.602 for the same powder in 5.4.1 A")),
    Comparison(f"dry density, {wide}", thesis=0.65, ours=stat("packing_density", wide)[0],
               spread=stat("packing_density", wide)[1], rtol=0.0, atol=0.005,
               source="5.4.2 A ('about')", why=note("")),
    Comparison("separation factor S, equal spheres", thesis=1.06,
               ours=stat("separation_factor", "equal")[0], rtol=0.0, atol=0.005,
               source="5.4.2 A", why=note(f"(5.24) from our density, "
                                          f"{stat('packing_density', 'equal')[0]:.4f} "
                                          "against the thesis' 0.603")),
    Comparison(f"separation factor S, {wide}", thesis=1.091,
               ours=stat("separation_factor", wide)[0], rtol=0.0, atol=0.0005,
               source="5.4.2 A", why=note(f"(5.24) from our density, "
                                          f"{stat('packing_density', wide)[0]:.4f} "
                                          "against the thesis' 'about 0.65'")),
]
compare(rows, title="Figures 5.23, 5.24: neighbour number and gap at solid fraction 0.5")
