"""The thesis' relaxation algorithm (5.19)-(5.21, Appendix 1): the numba reading equals the plain
one, it relaxes, it refuses what it cannot do, and its 'grow' step is guarded."""

from __future__ import annotations

import math

import numpy as np
import pytest

import solderpaste
from solderpaste.core.errors import ParameterError, SolderpasteError
from solderpaste.core.relaxation import PackingState, generate_collective
from solderpaste.packing._kernels import LISTED, CellGrid
from solderpaste.packing.reference import _grow, relax_reference
from solderpaste.packing.relocation import RelocationAlgorithm, expansion_shrink

#: A short schedule that still passes through every step: first pass, rounds with checks,
#: expansions, two disturbances, 'grow' from the first round, the settling rounds.
SHORT = dict(first_pass_blocks=2, sweeps_per_block=4, blocks_per_round=3, settle_rounds=2,
             settle_blocks=2, grow_first_round=1, grow_sweep=2, grow_skip_blocks=0,
             long_round=3, long_round_blocks=4)


def same_stream(seed):
    """Two generators that give the same numbers."""
    return np.random.default_rng(seed), np.random.default_rng(seed)


def both_readings(algorithm, state, seed, **kw):
    a, b = same_stream(seed)
    return algorithm.relax(state, a, **kw), relax_reference(algorithm, state, b, **kw)


@pytest.mark.parametrize("boundary", ["walls", "periodic"])
@pytest.mark.parametrize("powder", ["equal", "normal", "two-sizes"])
def test_numba_and_plain_readings_give_the_same_packing(boundary, powder):
    rng = np.random.default_rng({"equal": 1, "normal": 2, "two-sizes": 3}[powder])
    n = 150
    radii = {"equal": np.ones(n), "normal": np.abs(rng.normal(1.0, 0.2, n)) + 0.05,
             "two-sizes": np.where(rng.random(n) < 0.7, 0.3, 1.0)}[powder]
    state = generate_collective(radii, rng, boundary=boundary, initial_density=0.7)
    (fast, h_fast), (plain, h_plain) = both_readings(RelocationAlgorithm(**SHORT), state, 9,
                                                     tolerance=1e-3)
    assert h_fast.sweeps == h_plain.sweeps > 50
    assert h_fast.counters == h_plain.counters
    assert h_fast.counters["expansions"] > 0 and h_fast.counters["grown"] > 0
    # The same operations in the same order: equal to the last bit ("to rounding" at worst).
    np.testing.assert_allclose(fast.centres, plain.centres, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.radii, plain.radii, rtol=1e-14)
    np.testing.assert_allclose(fast.box, plain.box, rtol=1e-14)
    np.testing.assert_allclose(h_fast.mean_overlap, h_plain.mean_overlap, rtol=1e-12)
    np.testing.assert_array_equal(h_fast.overlap_count, h_plain.overlap_count)
    assert h_fast.final_mean_overlap == pytest.approx(h_plain.final_mean_overlap, rel=1e-12)


@pytest.mark.parametrize("threads, plan", [(1, "walk"), (2, "walk"), (2, "sweep order"),
                                           (2, "sweep order, asking ahead")])
@pytest.mark.parametrize("boundary", ["walls", "periodic"])
def test_the_readings_agree_when_the_sweeps_run_in_the_memory_friendly_order(boundary, threads,
                                                                            plan, monkeypatch):
    # Large packings sweep along a plan, each particle once its earlier neighbours are done
    # (from 50 000 particles a walk through space in one thread, from 150 000 in two sharing
    # the box); from 5000 to 150 000 two threads share the box, each half in the sweep order;
    # 'grow' screens the particles first (8000 and up), and from 50 000 on the sweeps in a
    # random order ask for the data a few places on (from 150 000 those that search the
    # cells). Forced here at 200, the packing is the
    # plain reading's, whichever thread ran which particle when.
    planned = []
    noticed = []
    may = CellGrid._may_schedule
    ranked = plan.startswith("sweep order")
    if plan.endswith("asking ahead"):
        monkeypatch.setattr(CellGrid, "PREFETCH_MIN_N", 0)
        monkeypatch.setattr(CellGrid, "CELL_PREFETCH_MIN_N", 0)

    def counting(self, *args):
        if ranked and self.lists and self._noted >= 0:
            # every particle beyond SCHEDULE_DRIFT of its budget was noted by the last sweep
            noticed.append(self._noted)
            g = self.pos[:, :3] - self._lists[3]
            if self.periodic:
                g -= self.box * np.round(g / self.box)
            beyond = (np.sqrt(np.sum(g * g, axis=1))
                      > self.SCHEDULE_DRIFT * self.half_skin * self.rad) \
                & (self._lists[4] == LISTED)
            noted = self._work[12][:self._noted] if self._noted else []
            assert set(np.flatnonzero(beyond)) <= set(noted)
        ok = may(self, *args)
        planned.append(ok and self._plan_parts == threads and 0 < self._n0 <= 200
                       and (self._ranked is not None) == ranked)
        if ok and ranked:  # every particle listed across the halves waits where it must
            start, length, nbr = self._lists[:3]
            own, cross = self._work[11], self._work[7]
            across = [bool(np.any(own[nbr[start[s]:start[s] + length[s]]] != own[s]))
                      for s in range(self.n_particles)]
            assert np.all(cross[across] == 1)
        return ok

    monkeypatch.setenv("SOLDERPASTE_THREADS", str(threads))
    monkeypatch.setattr(CellGrid, "SCHEDULE_MIN_N", 0)
    monkeypatch.setattr(CellGrid, "SWEEP_ORDER_MAX_N", 10 ** 9 if ranked else 0)
    monkeypatch.setattr(CellGrid, "THREAD_MIN_N", 0)
    monkeypatch.setattr(CellGrid, "MORTON_MIN_N", 0)
    monkeypatch.setattr(CellGrid, "GROW_SCREEN_MIN_N", 0)
    monkeypatch.setattr(CellGrid, "_may_schedule", counting)
    rng = np.random.default_rng(4)
    radii = np.abs(rng.normal(1.0, 0.2, 200)) + 0.05
    state = generate_collective(radii, rng, boundary=boundary, initial_density=0.7)
    (fast, h_fast), (plain, h_plain) = both_readings(RelocationAlgorithm(**SHORT), state, 9,
                                                     tolerance=1e-3)
    assert sum(planned) > 20
    assert not ranked or (len(noticed) > 20 and max(noticed) > 0)
    assert h_fast.counters == h_plain.counters and h_fast.counters["grown"] > 0
    np.testing.assert_allclose(fast.centres, plain.centres, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.radii, plain.radii, rtol=1e-14)
    np.testing.assert_array_equal(h_fast.overlap_count, h_plain.overlap_count)


@pytest.mark.parametrize("plan", ["walk", "sweep order"])
def test_two_threads_give_the_packing_of_one_to_the_bit(plan, monkeypatch):
    # 2000 particles in a periodic box (the halves meet on two seams), relaxed until the
    # sweeps run along plans: the same packing, bit for bit, in one thread and in two (and
    # the two really shared the plans: walks through space, or each half in the sweep order).
    monkeypatch.setattr(CellGrid, "THREAD_MIN_N", 0)
    monkeypatch.setattr(CellGrid, "SCHEDULE_MIN_N", 0)
    monkeypatch.setattr(CellGrid, "SWEEP_ORDER_MAX_N", 0)
    monkeypatch.setenv("SOLDERPASTE_THREADS", "1")
    rng = np.random.default_rng(12)
    state = generate_collective(np.abs(rng.normal(1.0, 0.1, 2000)), rng, boundary="periodic")
    start, _ = RelocationAlgorithm(first_pass_blocks=3, blocks_per_round=3,
                                   settle_rounds=0).relax(state, rng, tolerance=1e-3)
    grids = []
    init = CellGrid.__init__

    def keeping(self, *args, **kw):
        init(self, *args, **kw)
        grids.append(self)

    monkeypatch.setattr(CellGrid, "__init__", keeping)
    algorithm = RelocationAlgorithm(first_pass_blocks=3, blocks_per_round=3, max_rounds=2,
                                    settle_rounds=1, settle_blocks=3)
    results = {}
    for threads in (1, 2):
        monkeypatch.setenv("SOLDERPASTE_THREADS", str(threads))
        if threads == 2 and plan == "sweep order":
            monkeypatch.setattr(CellGrid, "SWEEP_ORDER_MAX_N", 10 ** 9)
        results[threads] = algorithm.relax(start, np.random.default_rng(4), tolerance=1e-4)
        grid = grids[-1]
        assert grid.scheduled > 50 and grid._plan_parts == threads
        assert (grid._ranked is not None) == (threads == 2 and plan == "sweep order")
        assert grid._n0 == (2000 if threads == 1 else 1000)
    assert np.array_equal(results[1][0].centres, results[2][0].centres)
    assert np.array_equal(results[1][1].mean_overlap, results[2][1].mean_overlap)


def _planned_grids(monkeypatch, threads, count=2, n=600):
    """``count`` relaxed packings' grids whose sweeps run planned, in ``threads`` threads
    (each half in the sweep order)."""
    monkeypatch.setenv("SOLDERPASTE_THREADS", str(threads))
    for name, value in (("THREAD_MIN_N", 0), ("SCHEDULE_MIN_N", 0),
                        ("SWEEP_ORDER_MAX_N", 10 ** 9)):
        monkeypatch.setattr(CellGrid, name, value)
    grids = []
    for seed in range(count):
        rng = np.random.default_rng(30 + seed)
        state = generate_collective(np.abs(rng.normal(1.0, 0.1, n)), rng, boundary="periodic")
        done, _ = RelocationAlgorithm(first_pass_blocks=3, blocks_per_round=3,
                                      settle_rounds=0).relax(state, rng, tolerance=1e-3)
        grid = CellGrid(done.centres, done.radii, done.box, periodic=True)
        grid.calm = True
        grids.append(grid)
    return grids


def test_grids_taking_turns_with_the_second_thread_each_sweep_as_alone(monkeypatch):
    # The kept second thread serves one grid's arrays at a time: two grids sweeping in turn
    # (and one rebuilding its arrays half-way) make it change arrays every sweep, and each
    # grid's packing is still the one it makes in one thread.
    results = {}
    for threads in (1, 2):
        grids = _planned_grids(monkeypatch, threads)
        rng = np.random.default_rng(8)
        for block in range(6):
            orders = [rng.permutation(g.n_particles) for g in grids]
            for _ in range(5):
                for g, order in zip(grids, orders):
                    g.sweep(order)
            if block == 2:
                grids[0].rebuild()
        assert all(g.scheduled > 20 and g._plan_parts == threads for g in grids)
        results[threads] = [g.centres() for g in grids]
    for one, two in zip(results[1], results[2]):
        assert np.array_equal(one, two)


def test_the_second_thread_lets_a_grids_arrays_go_once_idle(monkeypatch):
    import gc
    import time
    import weakref

    grid, = _planned_grids(monkeypatch, 2, count=1)
    order = np.random.default_rng(3).permutation(grid.n_particles)
    for _ in range(5):
        grid.sweep(order)
    assert grid.scheduled > 0
    held = weakref.ref(grid.pos)
    del grid
    for _ in range(200):  # it idles out within a millisecond or so
        gc.collect()
        if held() is None:
            break
        time.sleep(0.01)
    assert held() is None


def test_a_stopped_second_thread_is_an_error_not_a_hang(monkeypatch):
    from solderpaste.packing import _kernels

    class Stopped(_kernels._SweepServer):
        def _loop(self):  # the thread ends at once, as after a failed compilation
            self.error = RuntimeError("compilation failed")

    grid, = _planned_grids(monkeypatch, 2, count=1)
    server = Stopped()
    server._thread.join()
    monkeypatch.setattr(_kernels, "_sweep_server", lambda: server)
    order = np.random.default_rng(1).permutation(grid.n_particles)
    grid.sweep(order)  # in the sweep order: its moves are not yet known to be short
    before = grid.centres()
    with pytest.raises(RuntimeError, match="SOLDERPASTE_THREADS=1"):
        grid.sweep(order)
    # the part in the main thread gave up and put its centres back
    assert grid.scheduled == 0 and np.array_equal(grid.centres(), before)


def test_a_forked_child_sweeps_with_a_second_thread_of_its_own(monkeypatch):
    # The kept thread is not inherited by a fork: the child starts its own and gets the
    # parent's packing.
    import multiprocessing

    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("no fork on this platform")
    grid, = _planned_grids(monkeypatch, 2, count=1)
    order = np.random.default_rng(2).permutation(grid.n_particles)
    centres, box, radii = grid.centres(), grid.box.copy(), grid.radii()

    def sweeps():
        g = CellGrid(centres, radii, box, periodic=True)
        g.calm = True
        for _ in range(20):
            g.sweep(order)
        assert g._plan_parts == 2
        return g.scheduled, g.centres()

    scheduled, here = sweeps()  # the parent's server is started
    assert scheduled > 10
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=lambda: queue.put(sweeps()))
    child.start()
    try:
        got = queue.get(timeout=60)
        child.join(timeout=60)
    finally:
        if child.is_alive():
            child.kill()
    assert child.exitcode == 0
    assert got[0] == scheduled and np.array_equal(got[1], here)


def test_the_neighbour_lists_stay_symmetric_through_relisting():
    # The plans rest on it: j in the list of i if and only if i in the list of j, after the
    # disturbances and the re-listings of a relaxation's first rounds.
    from solderpaste.packing._kernels import LISTED

    rng = np.random.default_rng(5)
    state = generate_collective(np.abs(rng.normal(1.0, 0.2, 400)) + 0.1, rng)
    final, _ = RelocationAlgorithm(**SHORT).relax(state, rng, tolerance=1e-3)
    grid = CellGrid(final.centres, final.radii, final.box, periodic=False)
    for round_ in range(6):
        grid.sweep(np.argsort(rng.random(grid.n_particles)))
        if round_ % 2:
            grid.displace(grid.centres() + rng.normal(0.0, 0.03, (grid.n_particles, 3)))
    assert grid.lists
    start, length, nbr, _, mode, _ = grid._lists
    listed = {s for s in range(grid.n_particles) if mode[s] == LISTED}
    pairs = {(s, int(c)) for s in listed for c in nbr[start[s]:start[s] + length[s]]}
    assert len(pairs) > 1000
    assert all((c, s) in pairs for s, c in pairs if c in listed)


@pytest.mark.parametrize("value, expected", [("1", 1), ("2", 2), (" 3 ", 3), ("0", 1),
                                             ("many", 1)])
def test_the_sweep_threads_follow_solderpaste_threads(value, expected, monkeypatch):
    from solderpaste.packing._kernels import sweep_threads

    monkeypatch.setenv("SOLDERPASTE_THREADS", value)
    assert sweep_threads() == expected
    monkeypatch.delenv("SOLDERPASTE_THREADS")
    assert 1 <= sweep_threads() <= 2


def test_a_packing_run_in_a_thread_of_its_own_sweeps_in_one(monkeypatch):
    # As a dask worker runs it: the caller is parallel already.
    import threading

    monkeypatch.setenv("SOLDERPASTE_THREADS", "2")
    monkeypatch.setattr(CellGrid, "THREAD_MIN_N", 0)
    grid = CellGrid(np.array([[1.0, 1, 1], [2.5, 1, 1]]), np.ones(2), np.array([4.0, 2, 2]),
                    periodic=False)
    seen = []
    worker = threading.Thread(target=lambda: seen.append(grid.threads))
    worker.start()
    worker.join()
    assert grid.threads == 2 and seen == [1]


def test_pool_workers_sweep_in_one_thread_each(monkeypatch):
    from solderpaste.studies.sweep import _one_thread_each

    monkeypatch.delenv("SOLDERPASTE_THREADS", raising=False)
    _one_thread_each()
    import os

    assert os.environ["SOLDERPASTE_THREADS"] == "1"
    monkeypatch.delenv("SOLDERPASTE_THREADS")


def test_the_readings_agree_when_the_walled_box_scales_its_particles():
    rng = np.random.default_rng(7)
    state = generate_collective(np.abs(rng.normal(1.0, 0.15, 120)), rng)
    algorithm = RelocationAlgorithm(**SHORT, expansion="scale")
    (fast, h_fast), (plain, h_plain) = both_readings(algorithm, state, 2, tolerance=1e-3)
    assert h_fast.counters["expansions"] > 0
    np.testing.assert_allclose(fast.centres, plain.centres, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.box, plain.box, rtol=1e-14)


@pytest.mark.parametrize("above, same_as", [(1000, "recentre"), (100, "scale")])
def test_auto_expansion_recentres_small_walled_packings_and_scales_large_ones(above, same_as):
    # 120 particles: at or below expansion_scale_above the thesis' re-centring, above it the
    # scaling, to the bit; and the plain reading makes the same choice.
    rng = np.random.default_rng(7)
    state = generate_collective(np.abs(rng.normal(1.0, 0.15, 120)), rng)
    auto = RelocationAlgorithm(**SHORT, expansion_scale_above=above)
    assert auto.params["expansion"] == "auto"
    a, b = same_stream(2)
    fixed, _ = RelocationAlgorithm(**SHORT, expansion=same_as).relax(state, a, tolerance=1e-3)
    chosen, history = auto.relax(state, b, tolerance=1e-3)
    assert history.counters["expansions"] > 0
    np.testing.assert_array_equal(chosen.centres, fixed.centres)
    np.testing.assert_array_equal(chosen.box, fixed.box)
    plain, _ = relax_reference(auto, state, np.random.default_rng(2), tolerance=1e-3)
    np.testing.assert_allclose(plain.centres, chosen.centres, rtol=0, atol=1e-12)


def test_the_readings_agree_with_the_printed_grow_rules():
    rng = np.random.default_rng(6)
    state = generate_collective(np.abs(rng.normal(1.0, 0.3, 100)) + 0.05, rng,
                                initial_density=0.6)
    algorithm = RelocationAlgorithm(**SHORT, grow_insertion="as-printed")
    (fast, h_fast), (plain, h_plain) = both_readings(algorithm, state, 4, tolerance=1e-3)
    np.testing.assert_allclose(fast.centres, plain.centres, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.radii, plain.radii, rtol=1e-14)


def test_the_thesis_default_schedule_relaxes_equal_spheres_below_the_tolerance():
    rng = np.random.default_rng(0)
    state = generate_collective(np.full(400, 12e-6), rng)
    final, history = RelocationAlgorithm().relax(state, rng, tolerance=1e-3)
    assert history.converged and history.counters["completed"] == 1
    assert history.final_mean_overlap <= 1e-3 * 1.5  # the settling rounds' last check may expand
    # Expansions only: the box never shrinks, the density (sampled radii) never rises.
    assert np.all(np.diff(history.box, axis=0) >= 0)
    assert np.all(np.diff(history.packing_density) <= 0)
    assert history.packing_density[0] == pytest.approx(0.8)
    # A loose random packing in a small walled box (Figure 5.16: below 0.6 at a few hundred).
    assert 0.50 < final.packing_density < 0.62
    # The history has one entry per sweep, in time order.
    assert history.mean_overlap.size == history.sweeps == history.elapsed_time.size
    assert np.all(np.diff(history.elapsed_time) >= 0)


@pytest.mark.slow
@pytest.mark.parametrize("tolerance, low, high", [(1e-4, 24, 38), (5e-4, 13, 21)])
def test_the_thesis_schedule_expands_more_often_than_the_thesis_says(tolerance, low, high):
    """5.3.2 C: from 0.8, "after ten to twelve expansions the overlap free random packing can
    be achieved". Appendix 1's schedule and factor, read here, expand 3000 equal spheres 29-32
    times to the text's 1e-4 and 16-17 times to the program's 5e-4 (seeds 1-3; 17 from the
    program's 0.85): no reading of the thesis gives its twelve (docs/packing.rst). The late
    rounds near 1e-4 each grow the box by about 4e-5 and lower the overlap by a few percent."""
    rng = np.random.default_rng(1)
    state = generate_collective(np.full(3000, 1e-5), rng)
    final, history = RelocationAlgorithm().relax(state, rng, tolerance=tolerance)
    assert history.converged
    assert history.counters["expansions"] > 12  # more than the thesis' "ten to twelve"
    assert low <= history.counters["expansions"] <= high
    # Every round but the passing one expands, and so may each of the six settling rounds.
    assert history.counters["rounds"] - 1 <= history.counters["expansions"] \
        <= history.counters["rounds"] - 1 + 6


def test_max_sweeps_stops_the_relaxation():
    rng = np.random.default_rng(1)
    state = generate_collective(np.ones(100), rng)
    final, history = RelocationAlgorithm().relax(state, rng, max_sweeps=37)
    assert history.sweeps == 37 and not history.converged
    assert history.counters["completed"] == 0
    assert final.packing_density == pytest.approx(0.8)  # stopped before the first check


def test_the_input_state_is_not_changed():
    rng = np.random.default_rng(1)
    state = generate_collective(np.ones(60), rng)
    before = state.copy()
    RelocationAlgorithm(**SHORT).relax(state, rng, tolerance=1e-2)
    np.testing.assert_array_equal(state.centres, before.centres)
    np.testing.assert_array_equal(state.radii, before.radii)


def test_progress_bar_is_silent_when_not_a_terminal(capsys):
    rng = np.random.default_rng(1)
    state = generate_collective(np.ones(60), rng)
    RelocationAlgorithm(**SHORT).relax(state, rng, tolerance=1e-2, progress=True)
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


@pytest.mark.parametrize("overlap, expected", [
    (0.2, 1.0 - 0.2 ** 1.2 / 7.0),    # above 0.10 (Appendix 1 check)
    (0.05, 1.0 - 0.05 / 5.0),        # between 0.025 and 0.10
    (0.001, 1.0 - 0.001 ** 0.93 / 5.0),  # below 0.025
])
def test_expansion_factor_follows_appendix_1(overlap, expected):
    assert expansion_shrink(overlap, RelocationAlgorithm().params) == pytest.approx(expected,
                                                                                  rel=1e-15)


def test_expansion_is_bounded_where_the_printed_formula_would_fail():
    # 1 - e^1.2/7 <= 0 beyond e = 5.06: the guard keeps the box growing by max_expansion.
    params = RelocationAlgorithm(max_expansion=1.5).params
    assert expansion_shrink(10.0, params) == pytest.approx(1.0 / 1.5)


# -- the 'grow' hazard------------------------------------------------------------------------------
def small_inside_large():
    """A small sphere deep inside a large one, away from the walls: it has one overlapping
    neighbour, so 'grow' acts on it, with a gap of about -(r_large)."""
    centres = np.array([[5.0, 5.0, 5.0], [5.05, 5.0, 5.0], [1.2, 1.2, 1.2]])
    radii = np.array([1.0, 0.05, 1.0])
    return centres, radii, np.array([10.0, 10.0, 10.0])


def test_printed_grow_drives_a_small_sphere_inside_a_large_one_to_a_negative_radius():
    centres, radii, box = small_inside_large()
    params = RelocationAlgorithm(grow_gaps="appendix").params
    r = radii.copy()
    grown, bad = _grow(centres.copy(), r, box, False, np.array([1, 0, 2]), params)
    # gap = l - r_0 - r_1 = 0.05 - 1.05 = -1.0 enters the four smallest before the caps
    # 0.1, 0.2, 0.3 of r_1 = 0.05: r_1 + (-1.0 + 0.005 + 0.010 + 0.015)/4.2 < 0.
    assert bad == 1
    assert r[1] == pytest.approx(0.05 + (-1.0 + 0.005 + 0.010 + 0.015) / 4.2, rel=1e-12)
    grid = CellGrid(centres, radii, box, periodic=False)
    assert grid.grow(np.array([1, 0, 2]), caps=(0.1, 0.2, 0.3, 0.4), search=1.5, divisor=4.2,
                     max_contacts=1, wall_margin=1.5, clip_gaps=False,
                     sorted_insert=True) == (0, 1)
    assert grid.radii()[1] == r[1]


def wide_two_size_powder(seed):
    """Two sizes 40 apart at the thesis' initial density: small spheres start deep inside
    large ones."""
    rng = np.random.default_rng(seed)
    radii = np.where(rng.random(300) < 0.9, 0.025, 1.0)
    return radii, generate_collective(radii, rng, initial_density=0.8)


EARLY_GROW = dict(grow_first_round=1, grow_skip_blocks=0)


def test_printed_grow_in_a_relaxation_stops_with_an_error_naming_the_particle():
    _, state = wide_two_size_powder(0)
    algorithm = RelocationAlgorithm(grow_gaps="appendix", **EARLY_GROW)
    with pytest.raises(ParameterError, match=r"radius of particle \d+ to -.*grow_gaps = 'clip'"):
        algorithm.relax(state, np.random.default_rng(0), tolerance=1e-3)


def test_guarded_grow_never_shrinks_a_particle():
    centres, radii, box = small_inside_large()
    params = RelocationAlgorithm().params  # grow_gaps = "clip"
    x, r = centres.copy(), radii.copy()
    grown, bad = _grow(x, r, box, False, np.array([1, 0, 2]), params)
    assert bad == -1 and np.all(r >= radii)
    grid = CellGrid(centres, radii, box, periodic=False)
    grid.grow(np.array([1, 0, 2]), caps=(0.1, 0.2, 0.3, 0.4), search=1.5, divisor=4.2,
              max_contacts=1, wall_margin=1.5, clip_gaps=True, sorted_insert=True)
    np.testing.assert_array_equal(grid.radii(), r)


@pytest.mark.parametrize("seed", [0, 2])
def test_guarded_grow_keeps_a_wide_powder_finite(seed):
    # The same powders as above, where the printed rule fails: with the guard the packing
    # relaxes and no radius ever falls below its sampled value.
    radii, state = wide_two_size_powder(seed)
    final, history = RelocationAlgorithm(**EARLY_GROW).relax(state, np.random.default_rng(seed),
                                                             tolerance=1e-3)
    assert np.all(np.isfinite(final.centres)) and np.all(final.radii >= radii)
    assert history.counters["grown"] > 0
    assert 0.55 < final.packing_density < 0.75


# -- refusals---------------------------------------------------------------------------------------
@pytest.mark.parametrize("radii, match", [
    ([1.0], "n_particles = 1"),
    ([1.0, 0.0, 1.0], "radius of particle 1 = 0.0"),
    ([1.0, -2.0], "radius of particle 1 = -2.0"),
    ([1.0, float("nan")], "radius of particle 1"),
])
def test_bad_radii_are_refused(radii, match):
    with pytest.raises(ParameterError, match=match):
        generate_collective(radii, np.random.default_rng(0))


@pytest.mark.parametrize("density", [0.0, -0.5, 1.2, float("inf")])
def test_an_initial_density_the_algorithm_cannot_start_from_is_refused(density):
    with pytest.raises(ParameterError, match="initial_density"):
        generate_collective(np.ones(10), np.random.default_rng(0), initial_density=density)


def test_a_box_too_small_for_the_largest_particle_is_refused():
    # Two particles, one 100 times the other: the box of density 0.8 is narrower than the
    # large one's diameter.
    with pytest.raises(ParameterError, match="box .* too small for the largest particle"):
        generate_collective([1.0, 0.01], np.random.default_rng(0))
    with pytest.raises(ParameterError, match="'periodic'"):
        generate_collective(np.ones(20), np.random.default_rng(0), boundary="periodic")
    with pytest.raises(ParameterError, match="box_shape"):
        generate_collective(np.ones(500), np.random.default_rng(0), box_shape=(1, 1, 0.01))


@pytest.mark.parametrize("box", [[1.0, 0.5, 5e-324], [1.0, 1.0, 5e-324], [1e-110] * 3])
def test_a_box_whose_packing_density_would_be_infinite_is_refused(box):
    # Found by the method fuzzing: a subnormal side made the volume 0 (a division by zero)
    # or so small that the density overflowed.
    with pytest.raises(ParameterError, match=r"box = .* packing density would be infinite"):
        PackingState([1.0, 1.0, 1.0], np.zeros((3, 3)), box)


def test_a_state_whose_box_cannot_hold_a_particle_is_refused_by_relax():
    state = PackingState([1.0, 1.0], [[1, 1, 1], [2, 1, 1]], [3.0, 3.0, 1.5])
    with pytest.raises(ParameterError, match="too small"):
        RelocationAlgorithm().relax(state, np.random.default_rng(0))


@pytest.mark.parametrize("kw, match", [
    ({"tolerance": 0.0}, "tolerance"), ({"tolerance": -1e-4}, "tolerance"),
    ({"max_sweeps": -1}, "max_sweeps"), ({"max_sweeps": 2.5}, "max_sweeps"),
])
def test_bad_relax_options_are_refused(kw, match):
    state = generate_collective(np.ones(10), np.random.default_rng(0))
    with pytest.raises(ParameterError, match=match):
        RelocationAlgorithm().relax(state, np.random.default_rng(0), **kw)


def test_the_printed_grow_caps_must_be_four():
    with pytest.raises(ParameterError, match="grow_gap_caps"):
        RelocationAlgorithm(grow_gap_caps=(0.1, 0.2))


@pytest.mark.parametrize("params", [{"grow_divisor": 0.01}, {"grow_divisor": 0.99},
                                    {"grow_gap_caps": (1.0, 2.0, 3.0, 4.0)}])
def test_a_grow_that_could_more_than_double_a_particle_is_refused(params):
    # At grow_divisor = 0.01, 200 equal spheres ended at a "density" of 1.38, deep in each
    # other, and only a convergence warning said anything.
    with pytest.raises(ParameterError, match=r"grow_divisor.*at most 1 is allowed"):
        RelocationAlgorithm(**params)
    RelocationAlgorithm(grow_divisor=1.0)  # doubling at most: allowed
    scene = {"study": "packing", "models": {"distribution": "equal", "relaxation": {
        "name": "relocation", **params}}, "parameters": {"n_particles": 50}}
    with pytest.raises(SolderpasteError, match="grow_divisor"):
        solderpaste.run(scene)


def test_two_particles_give_finite_values_and_say_whether_they_converged():
    # Two spheres in a cube of density 0.8 (side 2.19 r) need the box to grow by 44 %; the
    # Appendix 1 expansion grows it by about 1 % a round at these overlaps, so 30 rounds are
    # not enough and the history says so; 40 are.
    rng = np.random.default_rng(0)
    state = generate_collective([1.0, 1.0], rng)
    final, history = RelocationAlgorithm().relax(state, np.random.default_rng(0))
    assert np.all(np.isfinite(final.centres)) and not history.converged
    assert 0.0 < history.final_mean_overlap < 1e-2
    final, history = RelocationAlgorithm(max_rounds=60).relax(state, np.random.default_rng(0))
    assert history.converged and history.final_mean_overlap <= 1e-4
    # The one pair's overlap is the mean relative overlap: 2 (2r - l)/r over 6N = 12.
    gap = 2.0 - np.linalg.norm(final.centres[0] - final.centres[1])
    assert 2.0 * gap / 12.0 == pytest.approx(history.final_mean_overlap, rel=1e-9)
    assert np.all((final.centres >= 1.0) & (final.centres <= final.box - 1.0))


# -- extremes---------------------------------------------------------------------------------------
def test_a_vanishing_spread_meets_equal_spheres():
    # The same positions, radii 1 + 1e-13 z against 1. Relocation is discontinuous (a pair at
    # touching distance enters or leaves the overlaps), so the two part after a few sweeps;
    # the density is within the spread that independent seeds of equal spheres give.
    alg = RelocationAlgorithm(**SHORT)
    densities = []
    for seed in range(4):
        rng = np.random.default_rng(seed)
        densities.append(alg.relax(generate_collective(np.ones(200), rng), rng,
                                   tolerance=1e-3)[0].packing_density)
    rng = np.random.default_rng(12)
    equal = generate_collective(np.ones(200), rng)
    spread = PackingState(1.0 + 1e-13 * rng.standard_normal(200), equal.centres, equal.box)
    a, b = same_stream(3)
    fe, _ = alg.relax(equal, a, tolerance=1e-3)
    fs, _ = alg.relax(spread, b, tolerance=1e-3)
    assert abs(fe.packing_density - fs.packing_density) < 4.0 * np.std(densities, ddof=1)


def test_a_normal_powder_of_zero_spread_packs_like_equal_spheres():
    dist = solderpaste.load("distribution", "normal", mean=1.0, std=0.0)
    rng = np.random.default_rng(5)
    assert np.all(dist.sample(50, rng) == 1.0)


def test_a_lognormal_powder_with_unit_log_spread_packs():
    dist = solderpaste.load("distribution", "lognormal", log_mean=math.log(15e-6), log_std=1.0)
    rng = np.random.default_rng(11)
    radii = dist.sample(400, rng)
    assert radii.max() / radii.min() > 100
    state = generate_collective(radii, rng)
    final, history = RelocationAlgorithm().relax(state, rng, tolerance=1e-3)
    assert np.all(np.isfinite(final.centres)) and 0.5 < final.packing_density < 0.9
    assert history.final_mean_overlap < 1e-2


@pytest.mark.slow
def test_a_lognormal_powder_with_unit_log_spread_packs_at_the_thesis_size():
    dist = solderpaste.load("distribution", "lognormal", log_mean=math.log(15e-6), log_std=1.0)
    rng = np.random.default_rng(11)
    state = generate_collective(dist.sample(3000, rng), rng)
    final, history = RelocationAlgorithm().relax(state, rng, tolerance=1e-4)
    # About 4 s on two cores (benchmarks/bench_packing.py times it); its small particles fill
    # the holes of the large, so 'grow' acts tens of thousands of times and the 30 rounds end
    # near 3e-3, not at the tolerance.
    assert np.all(np.isfinite(final.centres))
    assert 0.6 < final.packing_density < 0.9
    assert history.final_mean_overlap < 1e-2
