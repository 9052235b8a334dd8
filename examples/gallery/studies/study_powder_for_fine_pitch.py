"""
Which powder for a 50 % metal load at 0.4 mm pitch?
===================================================

A paste maker's comparative study. Candidates: J-STD-005 type 3, 4 and 5 powders (normal
diameter distributions whose 80 % band is the type's nominal band). For a 0.4 mm pitch the
stencil is typically 0.10 mm thick with 0.20 mm wide apertures. Each powder is checked
against

- the Morris rule (thesis 2.1.1): largest particle at most half the stencil thickness;
- the industry's five-ball rule of thumb (not in the thesis): at least five of the largest
  particles across the aperture width;

and its viscosity at :math:`\\phi = 0.50` is taken from a simulated packing: :math:`\\phi_m =
\\rho` in the thesis' (6.17) and :math:`\\rho/1.145` in Sengun's model (6.12). The lowest
viscosity that passes both rules wins.

Full settings pack 3 000 particles per powder (the thesis' setting); quick settings 400.
"""

# %%
# The candidates and the stencil.
import solderpaste
from solderpaste.gallery import pick
from solderpaste.plot import draw

#: Nominal 80 % bands of J-STD-005 by diameter [m], and a normal powder inside each: mean in
#: the middle, std so that +-1.4 std spans the band (84 % of the particles inside).
TYPES = {3: (25e-6, 45e-6), 4: (20e-6, 38e-6), 5: (15e-6, 25e-6)}
STENCIL_THICKNESS = 0.10e-3  # m
APERTURE_WIDTH = 0.20e-3  # m
PHI = 0.50
PARTICLES = pick(3000, quick=400)


def powder(low: float, high: float) -> dict:
    mean_diameter, std_diameter = (low + high) / 2, (high - low) / 2 / 1.4
    return {"name": "normal", "mean": mean_diameter / 2, "std": std_diameter / 2}


# %%
# Each powder: the two rules, its simulated packing density and the viscosity it gives.
rows = []
for kind, (low, high) in TYPES.items():
    spec = powder(low, high)
    dist = solderpaste.load("distribution", "normal", mean=spec["mean"], std=spec["std"])
    morris = dist.morris_rule(STENCIL_THICKNESS)
    largest = morris.largest_diameter
    five_ball = APERTURE_WIDTH / largest >= 5.0
    packing = solderpaste.run({
        "study": "packing", "seed": 2026,
        "models": {"distribution": spec, "relaxation": "relocation"},
        "parameters": {"n_particles": PARTICLES, "tolerance": 1e-3, "boundary": "periodic"},
        "outputs": {"variables": ["packing_density", "converged"]},
    })
    rho = float(packing["packing_density"])
    eta = {}
    for model in ("modified-n", "sengun"):
        m = solderpaste.load("viscosity", model)
        eta[model] = float(m.relative_viscosity(PHI, m.max_packing_from_density(rho)))
    # J-STD-005 counts mass; by mass the coarse tail weighs more, so a powder 84 % in band
    # by number can miss its type by mass: both are shown.
    by_number = dist.powder_type(weighting="number").type
    by_mass = dist.powder_type(weighting="volume").type
    rows.append((kind, f"{by_number}/{by_mass}", largest, bool(morris), five_ball, rho, eta))

print(f"stencil {STENCIL_THICKNESS * 1e3:.2f} mm, aperture {APERTURE_WIDTH * 1e3:.2f} mm, "
      f"phi = {PHI}, {PARTICLES} particles per packing (periodic box)")
print(f"{'type':>4} {'no./mass':>10} {'d_max [um]':>10} {'Morris':>7} {'5-ball':>7} "
      f"{'rho':>6} {'eta (6.17)':>11} {'eta Sengun':>11}")
for kind, classified, largest, morris, five, rho, eta in rows:
    print(f"{kind:>4} {classified!s:>10} {largest * 1e6:10.1f} {str(morris):>7} "
          f"{str(five):>7} {rho:6.3f} {eta['modified-n']:11.1f} {eta['sengun']:11.1f}")
passing = [r for r in rows if r[3] and r[4]]
if passing:
    best = min(passing, key=lambda r: r[6]["modified-n"])
    # The seed-to-seed spread of rho is about 0.005 at 400 particles and 0.001 at 3000
    # (the packing benchmarks); eta_r moves by about 10 % per 0.005 of rho at phi = 0.5.
    print(f"choice: type {best[0]} (eta_r = {best[6]['modified-n']:.1f} by (6.17))")
else:
    print("no powder passes both rules: use a thicker stencil or a finer powder")

# %%
# The viscosity curves of the three powders, each with its own simulated phi_m.
ds = solderpaste.run({
    "study": "viscosity-curves",
    "title": "Relative viscosity by powder type, phi_m from simulated packings",
    "models": {"viscosity": [{"name": "modified-n", "phi_m": r[5],
                              "label": f"type {r[0]} (rho = {r[5]:.3f})"} for r in rows]},
    "parameters": {"phi": {"start": 0.30, "stop": 0.56, "num": 53}},
})
fig = draw(ds)
