"""The microstructure of a paste: separation (5.24), (5.25) and disturbance (5.26)-(5.28)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs
from scipy import integrate

from solderpaste.core.errors import ParameterError
from solderpaste.core.registry import get_registry
from solderpaste.core.relaxation import PackingState, generate_collective
from solderpaste.packing import microstructure as ms
from solderpaste.packing.paste_statistics import neighbour_pairs


def packing(n=600, *, boundary="walls", std=0.0, seed=1):
    """A relaxed random packing of radius-1 spheres (normal radii of ``std``)."""
    rng = np.random.default_rng(seed)
    reg = get_registry()
    dist = reg.load("distribution", "normal", mean=1.0, std=std) if std else \
        reg.load("distribution", "equal", radius=1.0)
    state = generate_collective(dist.sample(n, rng), rng, boundary=boundary)
    state, history = reg.load("relaxation", "relocation").relax(state, rng, tolerance=1e-4)
    return state


def two_spheres():
    return PackingState([1.0, 1.0], [[1.0, 1.0, 1.0], [3.0, 1.0, 1.0]], [4.0, 2.0, 2.0])


def test_separation_factor_is_the_cube_root_of_rho_over_phi():
    # (5.24); thesis 5.4.2 A: rho = 0.603 -> S = 1.06, rho = 0.65 -> S = 1.091
    assert ms.separation_factor(0.603, 0.5) == pytest.approx((0.603 / 0.5) ** (1 / 3))
    assert ms.separation_factor(0.603, 0.5) == pytest.approx(1.06, abs=0.005)
    assert ms.separation_factor(0.65, 0.5) == pytest.approx(1.091, abs=0.001)


def test_paste_box_side_is_5_23_with_its_pi():
    # (5.23) with pi: a cube of side L_s holds phi of particle volume
    r = np.array([1.0, 2.0, 0.5])
    side = ms.paste_box_side(r, 0.4)
    assert 4 / 3 * math.pi * np.sum(r ** 3) / side ** 3 == pytest.approx(0.4, rel=1e-14)


@pytest.mark.parametrize("phi", [0.6, 0.7, 0.52359877559829893 + 1e-9])
def test_solid_fraction_at_or_above_the_packing_density_is_refused(phi):
    state = two_spheres()  # rho = pi/6 = 0.5236
    with pytest.raises(ParameterError, match="solid_fraction"):
        ms.disperse(state, phi, np.random.default_rng(0))


def test_unknown_direction_is_refused():
    with pytest.raises(ParameterError, match="direction"):
        ms.disperse(two_spheres(), 0.3, np.random.default_rng(0), direction="uniform")


@pytest.mark.parametrize("boundary", ["walls", "periodic"])
def test_disperse_gives_the_solid_fraction_and_scales_the_box(boundary):
    state = packing(400, boundary=boundary)
    paste = ms.disperse(state, 0.5, np.random.default_rng(2))
    s = ms.separation_factor(state.packing_density, 0.5)
    assert paste.packing_density == pytest.approx(0.5, rel=1e-12)
    np.testing.assert_allclose(paste.box, state.box * s, rtol=1e-14)
    np.testing.assert_array_equal(paste.radii, state.radii)
    assert paste.boundary == boundary


@pytest.mark.parametrize("boundary", ["walls", "periodic"])
@pytest.mark.parametrize("direction", ["thesis", "isotropic"])
def test_no_two_particles_touch_after_dispersion(boundary, direction):
    state = packing(600, boundary=boundary, std=0.15)
    paste = ms.disperse(state, 0.5, np.random.default_rng(3), direction=direction)
    # every pair within a gap of 0.5 mean radii, overlaps included: the smallest is positive
    _, _, gap = neighbour_pairs(paste, 0.5)
    assert gap.size > 0 and gap.min() > 0.0
    if boundary == "walls":  # and every particle keeps clear of the walls
        assert np.all(paste.centres - paste.radii[:, None] > 0.0)
        assert np.all(paste.centres + paste.radii[:, None] < paste.box)
    else:
        assert np.all((paste.centres >= 0.0) & (paste.centres < paste.box))


def test_the_disturbance_is_at_most_0_9_r_times_s_minus_1():
    # (5.27): |delta l| = beta r (S - 1), beta in (0, 0.9)
    state = packing(300, boundary="walls", std=0.1)
    s = ms.separation_factor(state.packing_density, 0.45)
    paste = ms.disperse(state, 0.45, np.random.default_rng(4))
    moved = np.linalg.norm(paste.centres - s * state.centres, axis=1) / (state.radii * (s - 1))
    assert moved.max() < 0.9 and moved.min() >= 0.0
    assert moved.mean() == pytest.approx(0.45, abs=0.05)  # mean of U(0, 0.9)


def test_thesis_direction_law_has_mean_sin2_0_348():
    # (5.28): E[sin^2 theta2] = int_0^1 sin^2(pi/2 g^sqrt3) dg, by quadrature ~ 0.348
    exact, _ = integrate.quad(lambda g: math.sin(0.5 * math.pi * g ** math.sqrt(3)) ** 2, 0, 1)
    assert exact == pytest.approx(0.348, abs=5e-4)
    s, c = ms.direction_sines(400_000, np.random.default_rng(5), direction="thesis")
    assert np.mean(s ** 2) == pytest.approx(exact, abs=3e-3)  # 5 sigma of the mean
    np.testing.assert_allclose(s ** 2 + c ** 2, 1.0, rtol=1e-12)


def test_isotropic_direction_law_is_uniform_on_the_sphere():
    s, c = ms.direction_sines(400_000, np.random.default_rng(6), direction="isotropic")
    assert np.mean(s ** 2) == pytest.approx(1 / 3, abs=3e-3)
    hist, _ = np.histogram(s, bins=10, range=(-1, 1))  # sin theta2 ~ U(-1, 1)
    assert np.all(np.abs(hist / hist.mean() - 1) < 0.03)


def test_disperse_is_reproducible_from_the_seed():
    state = packing(200, boundary="periodic")
    a = ms.disperse(state, 0.5, np.random.default_rng(7))
    b = ms.disperse(state, 0.5, np.random.default_rng(7))
    np.testing.assert_array_equal(a.centres, b.centres)


@settings(max_examples=30, deadline=None)
@given(phi=hs.floats(0.05, 0.52), seed=hs.integers(0, 2 ** 31))
def test_two_touching_spheres_never_touch_after_dispersion(phi, seed):
    paste = ms.disperse(two_spheres(), phi, np.random.default_rng(seed))
    d = np.linalg.norm(paste.centres[0] - paste.centres[1])
    assert d > 2.0
    assert paste.packing_density == pytest.approx(phi, rel=1e-12)


def test_every_seed_of_every_powder_is_its_own_packing():
    # Regression: the tasks did not carry their seed index, so equal tasks were computed once
    # and every seed after the first repeated one packing (a spread over seeds of zero).
    import numpy as np

    import solderpaste

    ds = solderpaste.run({
        "study": "microstructure", "seed": 1,
        "models": {"distribution": ["equal", {"name": "normal", "mean": 1.0, "std": 0.1}]},
        "parameters": {"n_particles": 120, "seeds": 3, "tolerance": 1e-3},
        "outputs": {"variables": ["packing_density", "mean_gap"]},
    })
    rho = ds["packing_density"].values
    assert rho.shape == (2, 3)
    assert len(np.unique(rho)) == 6
