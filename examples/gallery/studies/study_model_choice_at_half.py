"""
How much does the viscosity model matter at a metal load of 50 %?
=================================================================

Evaluates every installed viscosity model at :math:`\\phi = 0.50` for equal spheres
(:math:`\\phi_m = 0.6`, the thesis' loose random packing; Sengun's model at its fluidity
limit 0.6/1.145), prints the spread, and fits Sengun's constant :math:`C_1` so that (6.12)
follows the thesis' (6.17) — the agreement the thesis shows in Figure 6.7.

Run it as a script: ``python study_model_choice_at_half.py``.
"""

# %%
# Every model at phi = 0.5, each with phi_m from the same powder (packing density 0.60).
import numpy as np

import solderpaste
from solderpaste.plot import draw

rho = 0.6
rows = []
for entry in solderpaste.registry("viscosity"):
    if entry.name in ("power-series",):
        continue  # needs the user's coefficients
    model = solderpaste.load("viscosity", entry.name)
    phi_m = model.max_packing_from_density(rho)
    eta = model.relative_viscosity(0.5, phi_m, errors="nan")
    rows.append((entry.name, phi_m, eta))
rows.sort(key=lambda r: (np.isnan(r[2]), r[2]))
print("relative viscosity at phi = 0.50, powder of loose random packing density 0.60")
for name, phi_m, eta in rows:
    print(f"  {name:<20} phi_m = {phi_m:.4f}   eta_r = {eta:10.4g}")
finite = [r[2] for r in rows if np.isfinite(r[2])]
print(f"spread between models: a factor {max(finite) / min(finite):.3g}")

# %%
# Sengun's C1 that best follows (6.17) over the range the thesis plots in Figure 6.7.
phi = np.linspace(0.05, 0.5, 40)
target = solderpaste.load("viscosity", "modified-n").relative_viscosity(phi, rho)
sengun = solderpaste.load("viscosity", "sengun")
fitted = solderpaste.fit(sengun, phi, target, free=["coefficient"],
                         phi_m=sengun.max_packing_from_density(rho))
c1 = float(fitted["estimate"].sel(parameter="coefficient"))
se = float(fitted["standard_error"].sel(parameter="coefficient"))
print(f"Sengun's C1 that best follows (6.17): {c1:.3f} +- {se:.3f} "
      f"(rms log residual {fitted.attrs['rms_log_residual']:.3f})")

# %%
# The curves near phi = 0.5: the models part ways by orders of magnitude above 0.45.
ds = solderpaste.run({
    "study": "viscosity-curves",
    "title": "Relative viscosity near phi = 0.5 by model",
    "models": {"viscosity": ["mooney", "krieger-dougherty", "maron-pierce", "modified-n",
                             "sengun", "chong", "storms", "thomas"]},
    "parameters": {"phi": {"start": 0.3, "stop": 0.52, "num": 45},
                   "packing_density": rho},
})
fig = draw(ds)
