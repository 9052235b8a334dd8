r"""
Table 6.1 — viscosity ratios between powders of different size spread
=====================================================================

Table 6.1 of the thesis compares the relative viscosities of pastes of three powders, of
radius standard deviation :math:`\sigma = 0.00, 0.22, 0.30` (loose random packing densities
:math:`\rho = 0.60, 0.62, 0.63`), at solid fractions :math:`\phi = 0.50` and 0.48, by
Sengun's model (6.12) (:math:`C_1 = 1`, fluidity limits :math:`\phi_m = 0.524, 0.541,
0.550`) and by the modified model (6.17) (:math:`\phi_m = \rho`):

.. math::

    \frac{\eta_{0.00}}{\eta_{0.22}}, \quad \frac{\eta_{0.00}}{\eta_{0.30}}, \quad
    \frac{\eta_{0.22}}{\eta_{0.30}}, \qquad
    \eta_r = \exp\left\{5\phi_m\left[\left(1-\frac{\phi}{\phi_m}\right)^{-1/2}-1\right]
    \right\} \ (6.17).

We evaluate the table with the thesis' own :math:`\phi_m` and print each of its twelve
entries beside ours. The thesis prints two decimals, so an entry agrees when ours is within
half a unit of the last decimal (0.005).
"""

# %%
# The scene: a viscosity-ratio study; Sengun's model is given the thesis' three fluidity
# limits, (6.17) takes the packing densities themselves.
import solderpaste
from solderpaste.gallery import Comparison, compare
from solderpaste.plot import draw

powders = ["sigma=0.00", "sigma=0.22", "sigma=0.30"]
ds = solderpaste.run({
    "study": "viscosity-ratio",
    "title": "Thesis Table 6.1: viscosity of dense suspensions of different particle "
             "standard deviations",
    "models": {"viscosity": [
        {"name": "sengun", "label": "Sengun (6.12)", "phi_m": [0.524, 0.541, 0.550]},
        {"name": "modified-n", "n": 1.5, "label": "Eq. (6.17)"},
    ]},
    "parameters": {"phi": [0.50, 0.48], "packing_density": [0.60, 0.62, 0.63],
                   "powder": powders},
})
fig = draw(ds, "ratios")

# %%
# The twelve entries. Where ours and the thesis' differ, the reason is what the tests of the
# viscosity family established (tests/test_viscosity_models.py).
THESIS = {"Sengun (6.12)": {0.50: (1.78, 2.28, 1.28), 0.48: (1.46, 1.71, 1.18)},
          "Eq. (6.17)": {0.50: (1.49, 1.76, 1.18), 0.48: (1.37, 1.55, 1.14)}}
PAIRS = (("sigma=0.00", "sigma=0.22"), ("sigma=0.00", "sigma=0.30"),
         ("sigma=0.22", "sigma=0.30"))
WHY = {
    ("Sengun (6.12)", 0.50, 0): "(6.12) gives 1.817 and 1.253 for 0.00/0.22 and 0.22/0.30; "
    "their product is the reproduced 2.28, and so is the thesis' 1.78 * 1.28: the thesis "
    "splits 2.28 between the two powders differently from (6.12) with its own phi_m",
    ("Sengun (6.12)", 0.50, 2): "the other half of the same split (see 0.00/0.22)",
    ("Sengun (6.12)", 0.48, 2): "ours is 1.174, 1.17 to two decimals: one unit of the last "
    "printed decimal below the thesis (0.5 %), as if the thesis had rounded an intermediate "
    "value; the other two Sengun entries at 0.48 are reproduced",
    ("Eq. (6.17)", 0.48, 0): "the whole (6.17) row at phi = 0.48 lies 1-4 % above (6.17) with "
    "the thesis' phi_m (ours 1.329, 1.496, 1.125), and no rounding of phi_m we know of "
    "reproduces it; the row at 0.50 with the same phi_m is reproduced",
    ("Eq. (6.17)", 0.48, 1): "see the (6.17) entry 0.00/0.22 at 0.48",
    ("Eq. (6.17)", 0.48, 2): "see the (6.17) entry 0.00/0.22 at 0.48",
}
rows = []
for model, by_phi in THESIS.items():
    for phi, entries in by_phi.items():
        for col, ((num, den), thesis) in enumerate(zip(PAIRS, entries)):
            ours = float(ds["viscosity_ratio"].sel(model=model, phi=phi, numerator=num,
                                                   denominator=den))
            rows.append(Comparison(f"{model} eta_{num[-4:]}/eta_{den[-4:]} at phi = {phi:.2f}",
                                   thesis=thesis, ours=ours, rtol=0.0, atol=0.005,
                                   source="Table 6.1", why=WHY.get((model, phi, col), "")))
compare(rows, title="Table 6.1 with the thesis' phi_m")

# %%
# How sensitive the table is to the third decimal of :math:`\phi_m`: with Sengun's limits
# computed as :math:`\rho/1.145` (0.524, 0.5415, 0.5502) instead of the thesis' rounded
# 0.524, 0.541, 0.550, the first entry moves by about 1 %.
exact = solderpaste.run({"study": "viscosity-ratio",
                         "models": {"viscosity": [{"name": "sengun", "label": "Sengun"}]},
                         "parameters": {"phi": [0.50], "packing_density": [0.60, 0.62, 0.63],
                                        "powder": powders}})
moved = float(exact["viscosity_ratio"].sel(model="Sengun", phi=0.5, numerator="sigma=0.00",
                                           denominator="sigma=0.22"))
print(f"Sengun eta_0.00/eta_0.22 at phi = 0.50 with phi_m = rho/1.145: {moved:.3f} "
      f"(with the thesis' rounded phi_m: {rows[0].ours:.3f}; the thesis: 1.78)")
