r"""
Figures 6.8 and 6.9 — the effect of the size distribution on the viscosity
==========================================================================

The thesis takes the loose random packing density :math:`\rho` of a powder (chapter 5) as
the maximum solid fraction of its paste: :math:`\phi_m = \rho` in the modified model (6.17),
and :math:`\phi_m = \rho/1.145` in Sengun's model (6.12), scaled to its fluidity limit
0.524 for equal spheres (section 6.1.3). For powders of radius standard deviation
:math:`\sigma = 0.00, 0.22, 0.30` (mean radius 1) it quotes :math:`\rho = 0.60, 0.62, 0.63`,
so :math:`\phi_m = 0.524, 0.541, 0.550` for Sengun (Figure 6.8) and 0.60, 0.62, 0.63 for
(6.17) (Figure 6.9):

.. math::

    \eta_r = \exp\left\{5\phi_m\left[\left(1-\frac{\phi}{\phi_m}\right)^{-1/2}-1\right]\right\}
    \quad (6.17), \qquad
    \eta_r = 1 + \frac{3\pi}{8}\frac{\beta}{\beta+1}\left[\frac{3+4.5\beta+\beta^2}{\beta+1}
    - 3\left(1+\frac1\beta\right)\ln(1+\beta)\right],\ \beta = \frac{u}{1-u},
    \ u = \left(\frac{\phi}{\phi_m}\right)^{1/3} \quad (6.12).

The text reads off the figures, at :math:`\phi = 0.50`,
:math:`\eta_{0.00}/\eta_{0.22} = 1.78` and :math:`\eta_{0.00}/\eta_{0.30} = 2.28` (Sengun),
1.49 and 1.76 ((6.17)). We draw both figures with the thesis' :math:`\phi_m` and compare
those ratios; then we repeat the chain from simulated packings — each powder (log-normal,
mean radius 15 µm) packed by the relocation algorithm, 3000 particles and 10 seeds
(the thesis' setting, chapter 5) — and compare the packing densities and ratios that come
out of it.
"""

# %%
# Figure 6.8: Sengun's model with the thesis' three fluidity limits (a swept
# :math:`\phi_m` becomes a dimension of the Dataset).
from dataclasses import replace

import solderpaste
from solderpaste.gallery import Comparison, compare, pick
from solderpaste.plot import draw

num = pick(111, quick=56)
sengun = solderpaste.run({
    "study": "viscosity-curves",
    "title": "Thesis Figure 6.8: effect of the size distribution, Sengun's model (6.12)",
    "models": {"viscosity": {"name": "sengun", "label": "Sengun (6.12)"}},
    "parameters": {"phi": {"start": 0.0, "stop": 0.55, "num": num},
                   "phi_m": [0.524, 0.541, 0.550]},
})
fig8 = draw(sengun, "curves")

# %%
# Figure 6.9: (6.17) with :math:`\phi_m = \rho = 0.60, 0.62, 0.63`.
modified = solderpaste.run({
    "study": "viscosity-curves",
    "title": "Thesis Figure 6.9: effect of the size distribution, Eq. (6.17)",
    "models": {"viscosity": {"name": "modified-n", "n": 1.5, "label": "Eq. (6.17)"}},
    "parameters": {"phi": {"start": 0.0, "stop": 0.55, "num": num},
                   "phi_m": [0.60, 0.62, 0.63]},
})
fig9 = draw(modified, "curves")

# %%
# The ratios the text reads off the two figures at :math:`\phi = 0.50`. The thesis prints
# two decimals, so agreement is within half a unit of the last (0.005).
def ratio(ds, model, pm_num, pm_den, phi=0.5):
    eta = ds["relative_viscosity"].sel(model=model, phi=phi, method="nearest")
    return float(eta.sel(phi_m=pm_num) / eta.sel(phi_m=pm_den))


split = ("(6.12) gives 1.817 and 1.253 for eta_0.00/eta_0.22 and eta_0.22/eta_0.30 (Table 6.1 "
         "prints 1.78 and 1.28); their product is the reproduced 2.28, and so is the "
         "thesis' (1.78 * 1.28 = 2.28): the thesis' split of 2.28 between the two powders is "
         "not what (6.12) gives with its own phi_m")
compare([
    Comparison("Sengun eta_0.00/eta_0.22 at phi = 0.50", thesis=1.78,
               ours=ratio(sengun, "Sengun (6.12)", 0.524, 0.541), rtol=0.0, atol=0.005,
               source="6.1.3, Figure 6.8", why=split),
    Comparison("Sengun eta_0.00/eta_0.30 at phi = 0.50", thesis=2.28,
               ours=ratio(sengun, "Sengun (6.12)", 0.524, 0.550), rtol=0.0, atol=0.005,
               source="6.1.3, Figure 6.8"),
    Comparison("(6.17) eta_0.00/eta_0.22 at phi = 0.50", thesis=1.49,
               ours=ratio(modified, "Eq. (6.17)", 0.60, 0.62), rtol=0.0, atol=0.005,
               source="6.1.3, Figure 6.9"),
    Comparison("(6.17) eta_0.00/eta_0.30 at phi = 0.50", thesis=1.76,
               ours=ratio(modified, "Eq. (6.17)", 0.60, 0.63), rtol=0.0, atol=0.005,
               source="6.1.3, Figure 6.9"),
], title="Figures 6.8, 6.9 with the thesis' phi_m")

# %%
# The chain from simulated packings: powder → packing density → :math:`\phi_m` of each
# model → :math:`\eta_r(\phi)`, with the band of the packing noise (the standard error of
# :math:`\rho` over the seeds). The thesis does not say whether its powders are normal or
# log-normal; its densities fit our log-normal packings better (docs: microstructure).
# The log-normal packings mostly stop at the relocation's round limit before meeting the
# tolerance; they are used (``unconverged = "include"``) and flagged in ``converged``.
powders = solderpaste.run({
    "study": "powder-viscosity",
    "seed": 61,
    "title": "Thesis Figures 6.8, 6.9 from simulated packings",
    "models": {
        "distribution": [
            {"name": "equal", "radius": "15 um", "label": "sigma=0.00"},
            {"name": "lognormal", "mean": "15 um", "std": "3.3 um", "label": "sigma=0.22"},
            {"name": "lognormal", "mean": "15 um", "std": "4.5 um", "label": "sigma=0.30"},
        ],
        "relaxation": "relocation",
        "viscosity": [{"name": "sengun", "label": "Sengun (6.12)"},
                      {"name": "modified-n", "n": 1.5, "label": "Eq. (6.17)"}],
    },
    "parameters": {"n_particles": pick(3000, quick=300), "seeds": pick(10, quick=2),
                   "tolerance": pick(1e-4, quick=1e-3), "unconverged": "include",
                   "phi": {"start": 0.0, "stop": 0.55, "num": pick(56, quick=23)},
                   "compare_phi": [0.50]},
})
fig_sim = draw(powders, "curves")
print("converged packings per powder:",
      {str(k): int(v) for k, v in zip(powders["distribution"].values,
                                      powders["converged"].sum("seed").values)},
      "of", powders.sizes["seed"])

# %%
# The thesis beside the simulated chain: the densities within 0.01 (the thesis quotes two
# digits) and the ratios at :math:`\phi = 0.50` within 5 %. Small packings (the quick
# settings) are looser, because of the walls, than the thesis' 3000 particles.
rho = powders["mean_packing_density"]
se = powders["packing_density_standard_error"]
r = powders["viscosity_ratio"].sel(compare_phi=0.5, numerator="sigma=0.00")
re = powders["viscosity_ratio_error"].sel(compare_phi=0.5, numerator="sigma=0.00")
rise = float(rho.sel(distribution="sigma=0.30") - rho.sel(distribution="sigma=0.00"))
steep = (f"the ratios are steep in phi_m: our packing density rises by {rise:.3f} from equal "
         "spheres to sigma = 0.30, the thesis' two-digit values by 0.03 (0.60 -> 0.63), and "
         "each model's viscosity at phi = 0.50 changes fast with phi_m (most of all Sengun's, "
         "whose phi_m = rho/1.145 lies close to 0.50), so the ratios follow our densities, "
         "not the thesis' rounded ones")
n = powders.attrs["n_particles"]
rows = []
for lab, value in (("sigma=0.00", 0.60), ("sigma=0.22", 0.62), ("sigma=0.30", 0.63)):
    row = Comparison(f"packing density rho, {lab}", thesis=value,
                     ours=float(rho.sel(distribution=lab)),
                     spread=float(se.sel(distribution=lab)), rtol=0.0, atol=0.01,
                     source="6.1.3 (rho)")
    if not row.agrees and not any(r.why for r in rows):  # said once
        row = replace(row, why=f"{n} particles in a walled box pack looser than the thesis' "
                      "3000 (a larger share of them lies near the walls); at 3000 they are "
                      "within 0.01")
    rows.append(row)
limits = powders["max_solid_fraction"]
for model, thesis in (("Sengun (6.12)", (1.78, 2.28)), ("Eq. (6.17)", (1.49, 1.76))):
    if float(limits.sel(model=model).min()) <= 0.5:
        # small packings (quick settings) are looser near the walls: phi_m below 0.50
        print(f"{model}: phi_m = {limits.sel(model=model).values.round(3).tolist()} does not "
              "reach phi = 0.50 for these packings, so it has no ratio there")
        continue
    for den, value in zip(("sigma=0.22", "sigma=0.30"), thesis):
        rows.append(Comparison(f"{model} eta_0.00/eta_{den[-4:]} at phi = 0.50, simulated",
                               thesis=value, ours=float(r.sel(model=model, denominator=den)),
                               spread=float(re.sel(model=model, denominator=den)),
                               rtol=0.05, source="6.1.3, Figures 6.8, 6.9",
                               why=steep if len(rows) == 3 else ""))  # said once
compare(rows, title="Figures 6.8, 6.9 from simulated packings")
