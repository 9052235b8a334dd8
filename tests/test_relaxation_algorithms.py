"""The other relaxation algorithms: Jodrey–Tory, Clarke–Wiley, force-biased (thesis 5.2.2 B)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import solderpaste
from solderpaste.core.errors import ParameterError
from solderpaste.core.relaxation import generate_collective
from solderpaste.packing.jodrey_tory import relax_reading
from solderpaste.packing.statistics import contact_numbers

ALGORITHMS = ("jodrey-tory", "clarke-wiley", "force-biased")
# Faster contraction than the defaults: the tests check the behaviour, not the last 0.01 of
# density (the default settings are in the comparison study and its benchmark).
FAST = {"jodrey-tory": {"contraction_rate": 200.0}, "clarke-wiley": {},
        "force-biased": {"contraction_rate": 500.0}}
R = 1e-5


def _relax(name, n=150, *, boundary="periodic", seed=1, tolerance=1e-3, radii=None,
           **params):
    rng = np.random.default_rng(seed)
    r = np.full(n, R) if radii is None else radii(rng)
    state = generate_collective(r, rng, boundary=boundary)
    algorithm = solderpaste.load("relaxation", name, **{**FAST[name], **params})
    return state, *algorithm.relax(state, rng, tolerance=tolerance)


@pytest.mark.parametrize("name", ALGORITHMS)
@pytest.mark.parametrize("boundary", ["periodic", "walls"])
def test_final_max_overlap_is_within_the_tolerance(name, boundary):
    _, final, history = _relax(name, boundary=boundary)
    assert history.converged
    assert history.final_max_overlap <= 1e-3
    # measured independently on the final state by the shared cell lists
    from solderpaste.packing._kernels import CellGrid
    _, worst, _ = CellGrid(final.centres, final.radii, final.box,
                           periodic=final.periodic).measure()
    assert worst <= 1e-3 * (1 + 1e-9)


@pytest.mark.parametrize("name", ALGORITHMS)
def test_walled_centres_stay_one_radius_inside_the_walls(name):
    _, final, _ = _relax(name, boundary="walls")
    r = final.radii[:, None]
    assert np.all(final.centres >= r * (1 - 1e-9))
    assert np.all(final.centres <= final.box - r * (1 - 1e-9))


@pytest.mark.parametrize("name", ALGORITHMS)
def test_equal_spheres_pack_in_the_random_packing_band(name):
    # Thesis 5.2.2 B: 0.642 (Jodrey-Tory), 0.64 (Clarke-Wiley), 0.509-0.638 (Nolan-Kavanagh)
    # for equal spheres; random close packing is about 0.64 (Scott and Kilgour 1969). Our
    # fast settings and N = 300 in a periodic box land below it: the band is [0.55, 0.66].
    _, final, history = _relax(name, n=300)
    assert 0.55 <= final.packing_density <= 0.66


@pytest.mark.parametrize("name", ALGORITHMS)
def test_a_wide_lognormal_powder_packs_in_walls(name):
    # sigma(ln r) = 0.5: radii spread over a factor of about 7 (2 sigma each side)
    dist = solderpaste.load("distribution", "lognormal", log_mean=math.log(R), log_std=0.5)
    _, final, history = _relax(name, n=200, boundary="walls",
                               radii=lambda rng: dist.sample(200, rng))
    assert history.converged and history.final_max_overlap <= 1e-3
    # Wider powders pack denser in bulk (thesis Figure 5.19), but a walled box of 200 particles
    # (about 7 mean diameters across) loses much to its walls, and Clarke-Wiley and the
    # force-biased algorithm pile their particles against the walls (docs/relaxation.rst):
    # with the fast settings here they reach 0.50 and 0.44. (A periodic box would need
    # thousands of particles: it must be 5 largest radii wide.)
    assert 0.40 <= final.packing_density <= 0.75


@pytest.mark.parametrize("name", ALGORITHMS)
@pytest.mark.parametrize("boundary", ["periodic", "walls"])
def test_numba_kernels_agree_with_the_plain_reading(name, boundary):
    rng = np.random.default_rng(5)
    # a narrow spread, so that 64 particles fill a periodic box 5 largest radii wide
    dist = solderpaste.load("distribution", "lognormal", log_mean=math.log(R), log_std=0.1)
    state = generate_collective(dist.sample(64, rng), rng, boundary=boundary)
    algorithm = solderpaste.load("relaxation", name, **FAST[name])
    results = []
    for plain in (False, True):
        results.append(relax_reading(algorithm, state, np.random.default_rng(9),
                                     tolerance=1e-3, max_sweeps=12, plain=plain))
    (fa, ha), (fb, hb) = results
    np.testing.assert_allclose(fa.centres, fb.centres, rtol=1e-9, atol=1e-9 * R)
    np.testing.assert_allclose(fa.box, fb.box, rtol=1e-12)
    np.testing.assert_allclose(ha.mean_overlap, hb.mean_overlap, rtol=1e-9, atol=1e-15)
    assert ha.sweeps == hb.sweeps and ha.sweeps > 0


@pytest.mark.parametrize("name", ALGORITHMS)
def test_the_packing_is_reproducible_from_the_seed(name):
    _, a, ha = _relax(name, n=100, seed=3)
    _, b, hb = _relax(name, n=100, seed=3)
    np.testing.assert_array_equal(a.centres, b.centres)
    assert ha.sweeps == hb.sweeps
    _, c, _ = _relax(name, n=100, seed=4)
    assert not np.array_equal(a.centres, c.centres)


@pytest.mark.parametrize("name", ALGORITHMS)
def test_the_input_state_is_not_changed(name):
    state, _, _ = _relax(name, n=60)
    again = generate_collective(np.full(60, R), np.random.default_rng(1), boundary="periodic")
    np.testing.assert_array_equal(state.centres, again.centres)


@pytest.mark.parametrize("name", ALGORITHMS)
def test_max_sweeps_stops_an_unconverged_relaxation(name):
    rng = np.random.default_rng(1)
    state = generate_collective(np.full(100, R), rng, boundary="periodic")
    final, history = solderpaste.load("relaxation", name).relax(state, rng, tolerance=1e-6,
                                                                max_sweeps=3)
    assert history.sweeps <= 3 and not history.converged


@pytest.mark.parametrize("name, bad", [
    ("jodrey-tory", {"contraction_rate": 0.0}), ("jodrey-tory", {"skin": -0.1}),
    ("jodrey-tory", {"initial_nominal_density": 0.0}),
    ("force-biased", {"force_scale": 0.0}), ("force-biased", {"contraction_rate": -1.0}),
    # tau <= 1 closes the outer-inner gap within the first sweep (see the next tests)
    ("jodrey-tory", {"contraction_rate": 1.0}), ("force-biased", {"contraction_rate": 1.0}),
    ("force-biased", {"contraction_rate": 1e-9}),
    ("clarke-wiley", {"step": 0.0}), ("clarke-wiley", {"acceptance": "sometimes"}),
    ("clarke-wiley", {"shrink_gain": 1.5}), ("clarke-wiley", {"max_halvings": -1}),
    ("clarke-wiley", {"stall_fraction": 1.0}),
])
def test_bad_parameters_raise_parameter_error(name, bad):
    key = next(iter(bad))
    with pytest.raises(ParameterError, match=key):
        solderpaste.load("relaxation", name, **bad)


def test_an_unknown_algorithm_name_is_a_clear_error():
    with pytest.raises(Exception, match="jodrey-tory"):
        solderpaste.load("relaxation", "jodrey-torry")


@pytest.mark.parametrize("name", ALGORITHMS)
def test_statistics_are_shared(name):
    _, final, history = _relax(name, n=150)
    contacts, counted = contact_numbers(final)
    assert counted.all()  # periodic: every particle counts
    assert 0.0 <= contacts.mean() <= 12.0
    assert history.packing_density.size == history.sweeps
    assert np.all(np.diff(history.elapsed_time) >= 0)


@pytest.mark.parametrize("name", ["force-biased", "jodrey-tory"])
def test_regression_a_fast_contraction_stops_at_the_inner_scale(name):
    # A contraction_rate far below 1 took the outer scale below zero in one step, and the
    # next pair list was built with negative radii (a segmentation fault, found by the fuzz
    # tests): the outer scale now never contracts past the inner one. Just above the bound
    # of 1 the first sweep still takes it there.
    rng = np.random.default_rng(16)
    state = generate_collective(1.0 + 0.2 * rng.random(5), rng, initial_density=0.3)
    algorithm = solderpaste.load("relaxation", name, contraction_rate=1.0 + 1e-9)
    final, history = algorithm.relax(state, rng, tolerance=1e-4, max_sweeps=50)
    assert np.all(np.isfinite(final.centres)) and np.all(final.radii > 0)
    assert math.isfinite(history.final_mean_overlap)


@pytest.mark.parametrize("name, moves", [("force-biased", "iterations"),
                                         ("jodrey-tory", "moves")])
def test_a_contraction_rate_near_one_closes_the_gap_within_the_first_sweep(name, moves):
    # Why tau must exceed 1: the outer scale loses (f_out^0 - f_in^0) / tau per sweep, so at
    # tau <= 1 it meets the inner one within the first sweep (force-biased: in the first
    # iteration, density 0.005 for 200 equal spheres at every tau from 1e-9 to 1). The bound
    # is open; just above it the packing is still the random start, barely moved.
    _, final, history = _relax(name, n=200, tolerance=1e-2, contraction_rate=1.0 + 1e-9)
    assert history.converged and history.sweeps == 1
    assert history.counters[moves] <= 200
    assert final.packing_density < 0.12
    assert history.counters["looser_than_random_addition"] == 1


@pytest.mark.parametrize("name, tau", [("jodrey-tory", 3.0), ("force-biased", 10.0)])
@pytest.mark.parametrize("boundary", ["periodic", "walls"])
def test_a_packing_looser_than_random_addition_is_said(name, tau, boundary):
    # A fast contraction (but above the bound) packs 200 equal spheres to 0.15-0.25: looser
    # than random sequential addition (0.383, Torquato et al. 2006), converged and free of
    # overlap. The algorithm says so, naming contraction_rate; the test's fast settings
    # (0.59-0.60 periodic, 0.48-0.52 walls) have nothing to say.
    _, final, history = _relax(name, n=200, boundary=boundary, tolerance=1e-2,
                               contraction_rate=tau)
    algorithm = solderpaste.load("relaxation", name, contraction_rate=tau)
    assert history.converged and final.packing_density < 0.3
    assert history.counters["looser_than_random_addition"] == 1
    advice = algorithm.start_advice(history)
    assert f"raise contraction_rate ({tau:g} here; it must exceed 1" in advice
    assert "initial_nominal_density" not in advice
    _, final, history = _relax(name, n=200, boundary=boundary, tolerance=1e-2)
    assert final.packing_density > 0.45
    assert history.counters["looser_than_random_addition"] == 0
    assert solderpaste.load("relaxation", name, **FAST[name]).start_advice(history) == ""


@pytest.mark.parametrize("name", ["jodrey-tory", "force-biased"])
def test_a_loose_nominal_start_is_said_too(name):
    # The packing is never denser than the initial outer spheres' nominal density.
    _, final, history = _relax(name, n=200, tolerance=1e-2, initial_nominal_density=0.3)
    assert final.packing_density <= 0.3 * (1 + 1e-9)
    advice = solderpaste.load("relaxation", name, initial_nominal_density=0.3,
                              **FAST[name]).start_advice(history)
    assert "initial_nominal_density (0.3 here, 1 by default" in advice


def test_the_packing_study_warns_of_a_too_fast_contraction():
    from solderpaste.core.relaxation import RelaxationStartWarning

    scene = {"study": "packing", "seed": 1,
             "models": {"distribution": {"name": "equal", "radius": "15 um"},
                        "relaxation": {"name": "force-biased", "contraction_rate": 10.0}},
             "parameters": {"n_particles": 200, "tolerance": 1e-2, "boundary": "periodic"},
             "outputs": {"variables": ["packing_density", "converged"]}}
    with pytest.warns(RelaxationStartWarning, match=r"packing: 1 of 1 packings of relaxation "
                      r"'force-biased' ended looser than spheres placed at random.*raise "
                      r"contraction_rate \(10 here"):
        ds = solderpaste.run(scene)
    assert float(ds["packing_density"]) < 0.383


@pytest.mark.parametrize("name", ["jodrey-tory", "force-biased"])
def test_a_small_periodic_box_starts_at_the_nominal_density_whatever_the_skin(name):
    # The initial outer scale was capped with the pair list's skin, side / (4.5 r_max
    # (1 + skin)): 30 equal spheres started Jodrey-Tory at a nominal density of 0.17 and
    # packed to 0.17 (converged), and the skin, which only sets when the list is rebuilt,
    # changed the packing. The cell lists find every pair by its nearest image at any reach,
    # so only the outer spheres are capped now.
    finals = [_relax(name, n=30, tolerance=1e-3, skin=skin)[1:] for skin in (0.3, 1.0)]
    (a, ha), (b, hb) = finals
    np.testing.assert_array_equal(a.centres, b.centres)
    assert ha.packing_density[0] > 0.9  # the nominal density after the first sweep
    assert a.packing_density > 0.55 and ha.counters["looser_than_random_addition"] == 0


@pytest.mark.parametrize("boundary", ["periodic", "walls"])
def test_a_clarke_wiley_step_too_small_to_separate_is_said(boundary):
    # step = 1e-3: the moves no longer help, every sweep stalls and shrinks (enlarges the
    # box), and 200 equal spheres end converged at a density of 0.001 or less: the random
    # start, spread out. The default step (1) packs them to 0.52-0.62.
    _, final, history = _relax("clarke-wiley", n=200, boundary=boundary, tolerance=1e-2,
                               step=1e-3)
    assert history.converged and final.packing_density < 0.01
    advice = solderpaste.load("relaxation", "clarke-wiley", step=1e-3).start_advice(history)
    assert "bring step (0.001 here) nearer 1" in advice
    _, final, history = _relax("clarke-wiley", n=200, boundary=boundary, tolerance=1e-2)
    assert final.packing_density > 0.5
    assert solderpaste.load("relaxation", "clarke-wiley").start_advice(history) == ""
