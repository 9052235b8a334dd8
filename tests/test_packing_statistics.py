"""Packing statistics: density (5.22), exact volumes in a box, contacts, histograms, the
chi-squared test of 5.3.4 and the density near the walls."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs
from scipy import integrate

from solderpaste.core.errors import ParameterError
from solderpaste.core.relaxation import PackingState
from solderpaste.packing import statistics as st

SPHERE = 4.0 / 3.0 * math.pi


def cap(r, h):
    """Volume of a spherical cap of height h (closed form)."""
    return math.pi * h * h * (3.0 * r - h) / 3.0


def lattice(n, spacing, radius, *, fcc=False):
    """A simple cubic (or face-centred cubic) lattice filling [0, n spacing]^3."""
    g = (np.arange(n) + 0.5) * spacing
    base = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    if not fcc:
        return base, np.full(len(base), radius), np.full(3, n * spacing)
    shifts = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) * spacing
    pts = (base[:, None, :] - 0.25 * spacing + shifts[None]).reshape(-1, 3)
    return pts, np.full(len(pts), radius), np.full(3, n * spacing)


# -- density----------------------------------------------------------------------------------------
def test_packing_density_is_particle_volume_over_box_volume():
    state = PackingState([1.0, 2.0], [[1, 1, 1], [5, 5, 5]], [8.0, 8.0, 8.0])
    assert st.packing_density(state) == pytest.approx(SPHERE * 9.0 / 512.0, rel=1e-15)  # (5.22)


def test_the_powder_density_counts_the_sampled_radii():
    state = PackingState([1.1, 2.0], [[1, 1, 1], [5, 5, 5]], [8.0, 8.0, 8.0])
    assert st.powder_packing_density([1.0, 2.0], state) == pytest.approx(SPHERE * 9 / 512)


# -- exact volume of spheres in a box---------------------------------------------------------------
LO, HI = np.zeros(3), np.array([3.0, 2.5, 2.0])


@pytest.mark.parametrize("centre, radius, expected", [
    ((1.5, 1.25, 1.0), 0.9, SPHERE * 0.729),        # wholly inside
    ((0.0, 1.25, 1.0), 0.8, SPHERE * 0.512 / 2),    # centre on a face: half
    ((1.5, 0.0, 0.0), 0.7, SPHERE * 0.343 / 4),     # on an edge: a quarter
    ((3.0, 2.5, 2.0), 0.6, SPHERE * 0.216 / 8),     # on a corner: an eighth
    ((1.5, 1.25, 5.0), 0.5, 0.0),                   # outside
])
def test_sphere_box_volume_of_symmetric_cuts(centre, radius, expected):
    got = st.sphere_box_volume(np.array([centre]), np.array([radius]), LO, HI)[0]
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_sphere_box_volume_of_a_cap_in_every_direction(axis):
    r, h = 0.7, 0.25  # the sphere sticks out of the face by h
    centre = np.array([1.5, 1.25, 1.0])
    centre[axis] = HI[axis] - r + h
    got = st.sphere_box_volume(centre[None], np.array([r]), LO, HI)[0]
    assert got == pytest.approx(SPHERE * r ** 3 - cap(r, h), rel=1e-13)


def test_sphere_box_volume_cut_by_two_faces_whose_edge_misses_it():
    # Inclusion-exclusion: the two caps do not meet (the edge is outside the sphere), so the
    # volume is the sphere less both caps, in closed form; the y-z cut goes through the
    # numerical path (a disc cut by two sides of its rectangle).
    r = 0.6
    centre = np.array([[1.5, 0.4, 0.45]])  # 0.2 past y = 0, 0.15 past z = 0; 0.4^2+0.45^2 > r^2
    got = st.sphere_box_volume(centre, np.array([r]), LO, HI)[0]
    assert got == pytest.approx(SPHERE * r ** 3 - cap(r, 0.2) - cap(r, 0.15), rel=1e-12)


def reference_volume(c, r, lo, hi):
    """Independent reference: integrate over x the area of the disc in the rectangle, that area
    itself by quadrature of chord lengths (no closed forms shared with the code)."""
    def area(x):
        rho2 = r * r - (x - c[0]) ** 2
        if rho2 <= 0:
            return 0.0
        rho = math.sqrt(rho2)

        def chord(y):
            h2 = rho2 - (y - c[1]) ** 2
            if h2 <= 0:
                return 0.0
            h = math.sqrt(h2)
            return max(0.0, min(hi[2], c[2] + h) - max(lo[2], c[2] - h))

        a, b = max(lo[1], c[1] - rho), min(hi[1], c[1] + rho)
        if b <= a:
            return 0.0
        pts = [p for p in (c[1] - math.sqrt(max(rho2 - (lo[2] - c[2]) ** 2, 0)),
                           c[1] + math.sqrt(max(rho2 - (lo[2] - c[2]) ** 2, 0)),
                           c[1] - math.sqrt(max(rho2 - (hi[2] - c[2]) ** 2, 0)),
                           c[1] + math.sqrt(max(rho2 - (hi[2] - c[2]) ** 2, 0))) if a < p < b]
        return integrate.quad(chord, a, b, points=pts or None, epsabs=1e-14, epsrel=1e-12,
                              limit=200)[0]

    a, b = max(lo[0], c[0] - r), min(hi[0], c[0] + r)
    return integrate.quad(area, a, b, epsabs=1e-13, epsrel=1e-11, limit=400)[0]


@pytest.mark.parametrize("centre, radius", [
    ((0.3, 0.2, 1.0), 0.8),      # near an edge: cut by two faces whose edge crosses it
    ((0.25, 0.35, 0.3), 0.9),    # near a corner: three faces
    ((2.8, 2.3, 0.1), 0.5),      # the opposite corner region
])
def test_sphere_box_volume_near_edges_and_corners_matches_quadrature(centre, radius):
    got = st.sphere_box_volume(np.array([centre]), np.array([radius]), LO, HI)[0]
    want = reference_volume(np.array(centre), radius, LO, HI)
    assert got == pytest.approx(want, rel=1e-7, abs=1e-10 * SPHERE * radius ** 3)


def test_disc_rectangle_area_where_a_chord_runs_near_the_disc_edge():
    # Found by the property test below: an edge 6e-8 from the disc's centre line and another
    # tangent to it; the arcsine form lost half its digits there (3e-9 off). The value is
    # mpmath's, at 40 digits.
    got = float(st.disc_rectangle_area(1.5, 0.0, 1.5, 0.0, 1.0, -5.960464477539063e-08,
                                       1.0 - 5.960464477539063e-08))
    assert got == pytest.approx(0.879960630397231411, rel=1e-14)


def quad_disc_rectangle(cy, cz, radius, y0, y1, z0, z1):
    """Independent reference: the chord length inside [z0, z1] integrated over y, with
    y = cy + R sin(t) so that the square-root ends of the chord are smooth in t."""
    def chord(t):
        h = radius * math.cos(t)
        return max(0.0, min(z1, cz + h) - max(z0, cz - h)) * radius * math.cos(t)

    lo = math.asin(max(-1.0, min(1.0, (y0 - cy) / radius)))
    hi = math.asin(max(-1.0, min(1.0, (y1 - cy) / radius)))
    # The chord's ends cross z = z0 and z = z1 where R cos t = |z - cz|.
    kinks = [sign * math.acos(abs(z - cz) / radius) for z in (z0, z1)
             if abs(z - cz) < radius for sign in (-1, 1)]
    kinks = [k for k in kinks if lo < k < hi] or None
    return integrate.quad(chord, lo, hi, points=kinks, limit=200, epsabs=1e-14)[0] \
        if hi > lo else 0.0


@settings(max_examples=60, deadline=None)
@given(cy=hs.floats(-1.5, 1.5), cz=hs.floats(-1.5, 1.5), radius=hs.floats(0.05, 2.0),
       y0=hs.floats(-2, 0), dy=hs.floats(0.01, 3), z0=hs.floats(-2, 0), dz=hs.floats(0.01, 3))
def test_disc_rectangle_area_matches_quadrature(cy, cz, radius, y0, dy, z0, dz):
    y1, z1 = y0 + dy, z0 + dz
    got = float(st.disc_rectangle_area(cy, cz, radius, y0, y1, z0, z1))
    want = quad_disc_rectangle(cy, cz, radius, y0, y1, z0, z1)
    assert got == pytest.approx(want, abs=1e-10 * radius ** 2)


@pytest.mark.parametrize("margin", [2.0, 3.0])
def test_core_density_of_a_simple_cubic_lattice_is_pi_over_6(margin):
    # Core faces tangent to spheres (margin 2 r) or through their centres (3 r): the sphere
    # volume in the core over its volume is pi/6 exactly either way.
    centres, radii, box = lattice(10, 2.0, 1.0)
    state = PackingState(radii, centres, box)
    assert st.core_packing_density(state, margin=margin) == pytest.approx(math.pi / 6, rel=1e-12)


def test_core_density_of_a_periodic_packing_is_its_density():
    centres, radii, box = lattice(4, 2.0, 0.9)
    state = PackingState(radii, centres, box, "periodic")
    assert st.core_packing_density(state) == state.packing_density


def test_core_density_with_no_core_left_is_refused():
    centres, radii, box = lattice(3, 2.0, 1.0)
    with pytest.raises(ParameterError, match="margin"):
        st.core_packing_density(PackingState(radii, centres, box), margin=4.0)


def test_wall_profile_layers_add_up_to_the_particle_volume():
    rng = np.random.default_rng(0)
    centres, radii, box = lattice(8, 2.5, 1.0)
    centres = centres + rng.uniform(-0.2, 0.2, centres.shape)  # inside: 1.25 - 0.2 > r
    state = PackingState(radii, centres, box)
    distance, density = st.wall_density_profile(state, layer=0.5, depth=10.0)
    edges = np.append(distance - 0.25, distance[-1] + 0.25)
    shell = np.prod(box - 2 * edges[:-1, None], axis=1) - np.prod(box - 2 * edges[1:, None], axis=1)
    assert np.sum(density * shell) == pytest.approx(state.solid_volume, rel=1e-10)
    assert density[0] < density[2]  # the first layer is mostly gaps between spheres and wall


def test_wall_profile_of_a_periodic_packing_is_refused():
    centres, radii, box = lattice(4, 2.0, 0.9)
    with pytest.raises(ParameterError, match="periodic"):
        st.wall_density_profile(PackingState(radii, centres, box, "periodic"))


def test_wall_deficit_of_a_lattice_box():
    centres, radii, box = lattice(10, 2.0, 1.0)
    assert st.wall_density_deficit(PackingState(radii, centres, box)) == pytest.approx(0.0,
                                                                                      abs=1e-12)


# -- contacts---------------------------------------------------------------------------------------
@pytest.mark.parametrize("fcc, expected", [(False, 6), (True, 12)])
def test_touching_lattices_have_6_and_12_contacts(fcc, expected):
    # Simple cubic: 6 neighbours at 2r; face-centred cubic (spacing a, r = a / 2^1.5): 12.
    spacing = 2.0 if not fcc else 2.0 * math.sqrt(2.0)
    centres, radii, box = lattice(6, spacing, 1.0, fcc=fcc)
    state = PackingState(radii, centres, box, "periodic")
    contacts, counted = st.contact_numbers(state)
    assert counted.all() and np.all(contacts == expected)


def test_the_gap_tolerance_is_a_hundredth_of_the_radius():
    # 5.4.1 B: a gap below 1e-2 r is a contact; 0.5e-2 r is, 2e-2 r is not.
    centres = np.array([[5, 5, 5], [7.005, 5, 5], [5, 7.02, 5.0]])
    state = PackingState(np.ones(3), centres, [12.0, 12.0, 12.0])
    contacts, _ = st.contact_numbers(state)
    assert contacts.tolist() == [1, 1, 0]
    assert st.contact_numbers(state, gap_tolerance=0.03)[0].tolist() == [2, 1, 1]


def test_particles_near_the_walls_are_not_counted():
    # Appendix 1 result: centres within 1.75 r of a wall are left out.
    centres = np.array([[1.7, 5, 5], [1.8, 5, 5], [5, 5, 8.3], [5, 5, 8.2]])
    state = PackingState(np.ones(4), centres, [10.0, 10.0, 10.0])
    _, counted = st.contact_numbers(state)
    assert counted.tolist() == [False, True, False, True]


def test_contact_histogram_and_mean_radius_per_contact_number():
    contacts = np.array([3, 4, 4, 6, 6, 6, 9])
    counted = np.array([True, True, True, True, True, False, True])
    radii = np.array([0.8, 0.9, 1.1, 1.2, 1.0, 5.0, 1.5])
    assert st.contact_histogram(contacts, counted).tolist() == [0, 0, 0, 1, 2, 0, 2, 0, 0, 1]
    means = st.mean_radius_by_contacts(radii, contacts, counted)
    assert means[3] == 0.8 and means[4] == pytest.approx(1.0) and means[6] == pytest.approx(1.1)
    assert np.isnan(means[5]) and means[9] == 1.5


def test_size_classes_are_appendix_1s_eleven_equal_widths():
    # Table 5.1's classes run from 0.51556 to 1.51673 in widths of 0.091015.
    radii = np.linspace(0.51556, 1.51673, 3000)
    edges, counts = st.size_histogram(radii)
    assert edges.size == 12 and counts.sum() == 3000
    assert np.diff(edges[1:]) == pytest.approx(np.full(10, (1.51673 - 0.51556) / 11))
    assert edges[1] == pytest.approx(0.51556 + 1.0001 * (1.51673 - 0.51556) / 11)


# -- isotropy (5.3.4)-------------------------------------------------------------------------------
def test_chi2_of_the_thesis_octant_counts():
    # 5.3.4: (246, 241, 259, 243, 247, 253, 243, 252), 1984 particles, expected 248 each:
    # chi2 = 266/248; the uniformity hypothesis is accepted at 95 %.
    chi2, dof, p = st.chi2_uniformity([246, 241, 259, 243, 247, 253, 243, 252])
    assert chi2 == pytest.approx(266.0 / 248.0, rel=1e-15) and dof == 7
    # p = Q(7/2, chi2/2), the regularised upper incomplete gamma function (mpmath).
    import mpmath

    assert p == pytest.approx(float(mpmath.gammainc(3.5, 133.0 / 248.0, mpmath.inf,
                                                    regularized=True)), rel=1e-12)
    assert p > 0.05


def test_isotropy_test_accepts_uniform_and_rejects_clustered_centres():
    rng = np.random.default_rng(3)
    box = np.array([30.0, 30.0, 30.0])
    uniform = PackingState(np.ones(3000), rng.random((3000, 3)) * box, box)
    result = st.isotropy_test(uniform)
    assert result["counts"].size == 8 and result["p_value"] > 0.001
    clustered = rng.random((3000, 3)) * box
    clustered[:600] *= 0.5  # a fifth of them crowd into one octant
    assert st.isotropy_test(PackingState(np.ones(3000), clustered, box))["p_value"] < 1e-9


def test_isotropy_margin_is_in_mean_radii():
    box = np.array([20.0, 20.0, 20.0])
    centres = np.array([[1.0, 10, 10], [2.0, 10, 10], [10, 10, 10], [15, 15, 15]])
    result = st.isotropy_test(PackingState(np.ones(4), centres, box), margin=1.75)
    assert result["counts"].sum() == 3  # the centre at x = 1.0 < 1.75 r is outside
