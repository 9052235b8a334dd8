"""The numba kernels of the packing: the cell lists find what a brute-force scan finds, and each
kernel does what the plain reading (solderpaste.packing.reference) does, to the bit."""

from __future__ import annotations

import platform
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from solderpaste.packing import reference
from solderpaste.packing import _kernels
from solderpaste.packing._kernels import CellGrid, _move_to_cell, _sort_by_id


def brute_pairs(centres, radii, box, periodic, gap):
    """Every pair i < j with l_ij - r_i - r_j < gap, by the O(N^2) scan."""
    d = centres[:, None, :] - centres[None, :, :]
    if periodic:
        d -= box * np.floor(d / box + 0.5)
    dist = np.sqrt((d ** 2).sum(axis=2))
    gaps = dist - radii[:, None] - radii[None, :]
    i, j = np.nonzero(np.triu(gaps < gap, k=1))
    return set(zip(i.tolist(), j.tolist()))


def random_state(rng, n, *, spread, periodic, density=0.5):
    radii = np.exp(rng.normal(0.0, spread, n))
    volume = 4.0 / 3.0 * np.pi * np.sum(radii ** 3) / density
    box = np.array([1.0, 0.8, 1.3]) * (volume / 1.04) ** (1 / 3)
    if periodic:
        box = np.maximum(box, 6.5 * radii.max())
    return rng.random((n, 3)) * box, radii, box


@settings(max_examples=25, deadline=None)
@given(seed=hs.integers(0, 2 ** 31), n=hs.integers(2, 70), spread=hs.sampled_from([0.0, 0.3, 1.2]),
       periodic=hs.booleans(), gap=hs.sampled_from([0.0, 0.05, 0.5]))
def test_cell_grid_finds_exactly_the_pairs_a_brute_force_scan_finds(seed, n, spread, periodic,
                                                                    gap):
    rng = np.random.default_rng(seed)
    centres, radii, box = random_state(rng, n, spread=spread, periodic=periodic)
    grid = CellGrid(centres, radii, box, periodic=periodic)
    i, j, _ = grid.pairs(gap)
    assert set(zip(i.tolist(), j.tolist())) == brute_pairs(centres, radii, box, periodic, gap)


@pytest.mark.parametrize("periodic", [False, True])
def test_a_large_particle_sees_every_small_one_it_overlaps(periodic):
    # One sphere 200 times larger than 400 small ones scattered in and around it: the small
    # ones sit on fine cells of their own level, the large one must still find them all.
    rng = np.random.default_rng(4)
    box = np.array([50.0, 50.0, 50.0])
    small = rng.uniform(5.0, 45.0, (400, 3))
    centres = np.vstack([[25.0, 25.0, 25.0], small])
    radii = np.concatenate([[10.0], np.full(400, 0.05)])
    grid = CellGrid(centres, radii, box, periodic=periodic)
    assert grid.n_levels >= 8
    inside = np.linalg.norm(small - 25.0, axis=1) < 10.05
    assert grid.contacts(0.0)[0] == inside.sum() > 20
    i, j, _ = grid.pairs(0.0)
    assert set(zip(i.tolist(), j.tolist())) == brute_pairs(centres, radii, box, periodic, 0.0)


def test_measure_sums_the_overlaps_like_the_plain_reading():
    rng = np.random.default_rng(2)
    for periodic in (False, True):
        centres, radii, box = random_state(rng, 150, spread=0.4, periodic=periodic, density=0.7)
        grid = CellGrid(centres, radii, box, periodic=periodic)
        assert grid.measure() == reference.overlap_measure(centres, radii, box, periodic)


def test_two_spheres_half_a_radius_into_each_other():
    # l = 1.5 for r = 1, 1: each has relative overlap (2 - 1.5)/1 = 0.5; summed over the two
    # ordered pairs, 1.0.
    grid = CellGrid(np.array([[1.0, 1, 1], [2.5, 1, 1]]), np.ones(2), np.array([4.0, 2, 2]),
                    periodic=False)
    assert grid.measure() == (1.0, 0.5, 1)


def sweep_reference(centres, radii, box, periodic, order):
    """One plain sweep (the reference's moving loop body)."""
    x = centres.copy()
    stats = [0.0, 0.0, 0]
    for i in order:
        r = float(radii[i])
        _, px, py, pz = reference._relocate(x, radii, box, periodic, i, r, x[i], stats)
        place = reference._place
        x[i] = (place(px, r, box[0], periodic), place(py, r, box[1], periodic),
                place(pz, r, box[2], periodic))
    return x, stats


def sweeps_match_the_plain_reading(grid, x, radii, box, periodic, rng, sweeps):
    """Run ``sweeps`` sweeps in fresh random orders on ``grid`` and on the plain reading from
    the centres ``x``, each told that the last sweep was calm (lists from the first sweep on,
    where the grid has a skin): the sums and the centres agree to the bit after every one."""
    for _ in range(sweeps):
        order = np.argsort(rng.random(radii.size))
        grid.calm = True
        total, worst, met = grid.sweep(order)
        x, stats = sweep_reference(x, radii, box, periodic, order)
        assert (total, worst, met) == tuple(stats)
        np.testing.assert_array_equal(grid.centres(), x)


@pytest.mark.parametrize("ahead", [False, True])
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("skin", [0.0, 0.1])
def test_sweeps_equal_the_plain_reading_bit_for_bit(periodic, skin, ahead, monkeypatch):
    # ahead: the random-order sweep asks for the data of the particles a few places on (from
    # 50 000 particles with lists, 150 000 searching the cells; forced here at 120): a hint
    # to the caches that changes nothing. With lists (skin > 0) the sums run without
    # branches, in vector loops (_list_sums).
    if ahead:
        monkeypatch.setattr(CellGrid, "PREFETCH_MIN_N", 0)
        monkeypatch.setattr(CellGrid, "CELL_PREFETCH_MIN_N", 0)
    rng = np.random.default_rng(8)
    centres, radii, box = random_state(rng, 120, spread=0.25, periodic=periodic, density=0.75)
    grid = CellGrid(centres, radii, box, periodic=periodic, skin=skin)
    sweeps_match_the_plain_reading(grid, centres.copy(), radii, box, periodic, rng, 12)
    assert grid.lists == (skin > 0.0)


@pytest.mark.parametrize("periodic", [False, True])
def test_sweep_list_sums_of_lists_longer_than_a_run_equal_the_plain_reading(periodic):
    # The sweeps' list sums take up to LIST_RUN (64) listed neighbours at a time: three
    # spheres of radius 7 among 400 of radius about 1 list some 80 to 100 each, in two runs.
    rng = np.random.default_rng(12)
    radii = np.concatenate([np.full(3, 7.0), np.exp(rng.normal(0.0, 0.1, 400))])
    box = np.full(3, (4.0 / 3.0 * np.pi * np.sum(radii ** 3) / 0.7) ** (1 / 3))
    centres = rng.random((radii.size, 3)) * box
    grid = CellGrid(centres, radii, box, periodic=periodic)
    sweeps_match_the_plain_reading(grid, centres.copy(), radii, box, periodic, rng, 6)
    assert grid.lists
    assert grid._lists[1].max() > _kernels.LIST_RUN  # the largest lists in two runs


def test_lists_and_cells_give_the_same_sweeps_through_a_disturbance_and_growth():
    rng = np.random.default_rng(21)
    centres, radii, box = random_state(rng, 400, spread=0.2, periodic=False, density=0.7)
    with_lists = CellGrid(centres, radii, box, periodic=False, skin=0.1)
    without = CellGrid(centres, radii, box, periodic=False, skin=0.0)
    grow = dict(caps=(0.1, 0.2, 0.3, 0.4), search=1.5, divisor=4.2, max_contacts=1,
                wall_margin=1.5, clip_gaps=True, sorted_insert=True)
    for step in range(60):
        order = np.argsort(rng.random(radii.size))
        with_lists.calm = True
        assert with_lists.sweep(order) == without.sweep(order)
        # The overlaps of the whole state, from the lists where they are in use (the lists
        # hold every particle each one can overlap, in increasing id) and from the cells.
        assert with_lists.measure() == without.measure()
        if step % 10 == 5:
            assert with_lists.grow(order, **grow) == without.grow(order, **grow)
        if step % 20 == 10:
            moved = with_lists.centres() + rng.uniform(-0.03, 0.03, centres.shape)
            with_lists.displace(moved)
            without.displace(moved)
    assert with_lists.list_builds >= 1 and with_lists.lists
    np.testing.assert_array_equal(with_lists.centres(), without.centres())
    np.testing.assert_array_equal(with_lists.radii(), without.radii())


def test_lists_and_cells_agree_from_the_thesis_dense_start():
    # 3000 equal spheres at the initial density 0.8: the first sweeps move particles by up to
    # their whole list budget, diagonally too (the budget is Euclidean, not per axis).
    from solderpaste.core.relaxation import generate_collective

    rng = np.random.default_rng(0)
    state = generate_collective(np.ones(3000), rng)
    with_lists = CellGrid(state.centres, state.radii, state.box, periodic=False, skin=0.1)
    without = CellGrid(state.centres, state.radii, state.box, periodic=False, skin=0.0)
    for _ in range(30):
        order = np.argsort(rng.random(3000))
        assert with_lists.sweep(order) == without.sweep(order)
    assert with_lists.list_builds >= 1 and with_lists.lists
    np.testing.assert_array_equal(with_lists.centres(), without.centres())


class _ScheduledGrid(CellGrid):
    # The memory-friendly order and the Z-order layout at any size (by default from 50 000).
    SCHEDULE_MIN_N = 0
    MORTON_MIN_N = 0


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("spread", [0.0, 1.2])
def test_the_z_order_layout_finds_exactly_the_pairs_a_brute_force_scan_finds(periodic, spread):
    rng = np.random.default_rng(13)
    centres, radii, box = random_state(rng, 300, spread=spread, periodic=periodic)
    grid = _ScheduledGrid(centres, radii, box, periodic=periodic)
    for gap in (0.0, 0.3):
        i, j, _ = grid.pairs(gap)
        assert set(zip(i.tolist(), j.tolist())) == brute_pairs(centres, radii, box, periodic,
                                                               gap)
    np.testing.assert_array_equal(grid.centres(), centres)


@pytest.mark.parametrize("periodic", [False, True])
def test_scheduled_sweeps_equal_the_plain_reading_bit_for_bit(periodic):
    # The sweep run in slot order, each particle once its earlier neighbours are done: the
    # same sweep, in the random order of the plain reading, to the last bit.
    rng = np.random.default_rng(8)
    centres, radii, box = random_state(rng, 300, spread=0.25, periodic=periodic, density=0.55)
    grid = _ScheduledGrid(centres, radii, box, periodic=periodic)
    grid.schedule = False
    for _ in range(200):  # until the moves are small: the scheduled order needs that
        grid.sweep(np.argsort(rng.random(radii.size)))
    grid.schedule = True
    sweeps_match_the_plain_reading(grid, grid.centres(), radii, box, periodic, rng, 30)
    assert grid.scheduled > 10


class _RankedGrid(CellGrid):
    # Two threads, each half of the box in the sweep order (by default from 5000 to 150 000).
    THREAD_MIN_N = 0
    SWEEP_ORDER_MAX_N = 10 ** 9


@pytest.mark.parametrize("kind", [_ScheduledGrid, _RankedGrid])
def test_a_scheduled_sweep_whose_particle_leaves_its_budget_gives_up_and_sweeps_in_order(
        kind, monkeypatch):
    # From the thesis' dense start the first moves exceed the list budgets: told that the last
    # sweep was calm, the grid tries the scheduled order, finds a particle leaving its budget,
    # puts the centres back and sweeps sequentially: the result is still the plain one.
    from solderpaste.core.relaxation import generate_collective

    monkeypatch.setenv("SOLDERPASTE_THREADS", "2")
    rng = np.random.default_rng(0)
    state = generate_collective(np.ones(400), rng)
    grid = kind(state.centres, state.radii, state.box, periodic=False)
    x = state.centres.copy()
    for _ in range(6):
        order = np.argsort(rng.random(400))
        grid.calm, grid.long_moves = True, 0
        total, worst, met = grid.sweep(order)
        x, stats = sweep_reference(x, state.radii, state.box, False, order)
        assert (total, worst, met) == tuple(stats)
        np.testing.assert_array_equal(grid.centres(), x)
    assert grid.aborted > 0
    assert (grid._ranked is not None) == (kind is _RankedGrid)


@pytest.mark.parametrize("insertion", ["sorted", "as-printed"])
def test_grow_equals_the_plain_reading(insertion):
    rng = np.random.default_rng(5)
    centres, radii, box = random_state(rng, 150, spread=0.3, periodic=False, density=0.45)
    order = np.argsort(rng.random(radii.size))
    params = dict(grow_gap_caps=(0.1, 0.2, 0.3, 0.4), grow_search=1.5, grow_divisor=4.2,
                  grow_max_contacts=1, grow_wall_margin=1.5, grow_gaps="clip",
                  grow_insertion=insertion)
    grid = CellGrid(centres, radii, box, periodic=False)
    grown, bad = grid.grow(order, caps=params["grow_gap_caps"], search=1.5, divisor=4.2,
                           max_contacts=1, wall_margin=1.5, clip_gaps=True,
                           sorted_insert=insertion == "sorted")
    x, r = centres.copy(), radii.copy()
    grown_ref, bad_ref = reference._grow(x, r, box, False, order, params)
    assert (grown, bad) == (grown_ref, bad_ref)
    assert grown > 10
    np.testing.assert_array_equal(grid.radii(), r)
    np.testing.assert_array_equal(grid.centres(), x)


def test_a_full_cell_refuses_a_newcomer():
    members = np.array([[0, 1], [2, -1]], dtype=np.int32)
    counts = np.array([2, 1])
    cell_of = np.array([0, 0, 1])
    assert not _move_to_cell(2, 0, cell_of, members, counts)
    assert _move_to_cell(0, 1, cell_of, members, counts)
    assert counts.tolist() == [1, 2] and cell_of.tolist() == [1, 0, 1]


class _CrowdedGrid(CellGrid):
    CELL_ROOM = 0  # no spare places: the first particle to move into a full cell overflows it
    CELL_ROOM_FRACTION = 0.0


def test_cell_overflow_rebuilds_and_goes_on():
    rng = np.random.default_rng(3)
    centres, radii, box = random_state(rng, 200, spread=0.2, periodic=False, density=0.8)
    grid = _CrowdedGrid(centres, radii, box, periodic=False, skin=0.0)
    order = np.argsort(rng.random(radii.size))
    total, worst, met = grid.sweep(order)
    assert grid.rebuilds > 0
    x, stats = sweep_reference(centres, radii, box, False, order)
    assert (total, worst, met) == tuple(stats)
    np.testing.assert_array_equal(grid.centres(), x)


@settings(max_examples=60, deadline=None)
@given(ids=hs.lists(hs.integers(0, 10 ** 6), unique=True, max_size=300))
def test_the_id_sort_orders_like_argsort(ids):
    # By counting ranks up to SORT_RANK_MAX neighbours, insertion up to 32, a heap sort in
    # place beyond (a large particle among many small ones); none allocates.
    m = len(ids)
    ov_id = np.array(ids + [-1, -1], dtype=np.int64)
    order = np.full(m + 2, -7, dtype=np.int64)
    _sort_by_id(ov_id, m, order)
    np.testing.assert_array_equal(order[:m], np.argsort(np.array(ids, dtype=np.int64)))
    assert list(order[m:]) == [-7, -7]


def test_the_id_sort_orders_like_argsort_on_either_side_of_each_method_s_limit():
    rng = np.random.default_rng(5)
    limit = _kernels.SORT_RANK_MAX
    for m in sorted({0, 1, 2, limit - 1, limit, limit + 1, 31, 32, 33, 120}):
        ids = rng.choice(10 ** 6, size=m, replace=False)
        order = np.full(m, -7, dtype=np.int64)
        _sort_by_id(ids.astype(np.int64), m, order)
        np.testing.assert_array_equal(order, np.argsort(ids), err_msg=f"m = {m}")


def test_the_kernels_run_without_reference_counts():
    # Compiled with numba's reference counts, every call of a kernel that takes arrays paid
    # atomic increments and decrements (a quarter of a cell-search sweep); every kernel that
    # allocates nothing is compiled without them, where this numba has the option.
    from numba.core.cpu import CPUTargetOptions

    if not hasattr(CPUTargetOptions, "_nrt"):
        pytest.skip("this numba has no _nrt option")
    for name in ("_sweep", "_sweep_part", "_plan_parts", "_measure", "_collect", "_cell_sums",
                 "_relist", "_build_lists", "_grow", "_grow_screen", "_move_to_cell",
                 "_sort_by_id", "_finish_parts", "_displace"):
        assert getattr(_kernels, name).targetoptions.get("_nrt") is False, name
    assert _kernels._build.targetoptions.get("_nrt", True) is not False  # it allocates


def test_the_sweeps_divide_without_a_zero_check():
    # numba's default (Python) error model tests every float division for a zero divisor and
    # so keeps the branch-free list sums from becoming a vector loop: the two sweeps take
    # numpy's (their divisions are all guarded; the sweeps equal the plain reading above).
    for name in ("_sweep", "_sweep_part"):
        assert getattr(_kernels, name).targetoptions.get("error_model") == "numpy", name
    assert _kernels._relist.targetoptions.get("error_model", "python") == "python"


@pytest.mark.skipif(platform.machine().lower() not in ("x86_64", "amd64"),
                    reason="looks for an x86 instruction")
def test_the_list_sums_compile_to_a_vector_loop():
    # The branch-free loop of _list_sums pays only as a vector loop. Reading the neighbours'
    # centres through the list, the compiler could not rule out that the loop's stores into
    # the scratch change them, and left it scalar: no packed square root in the compiled
    # sweep. Inlined here as the sweeps inline it, with their error model.
    from numba import njit

    @njit(error_model="numpy", **_kernels._borrowing_options())
    def sums(pos, rad, nbr_start, nbr_len, nbr, box, scratch):
        worst = 0.0
        total = 0.0
        for s in range(rad.shape[0]):
            sx, sy, sz, srel, worst, m, moved = _kernels._list_sums(
                s, pos[s, 0], pos[s, 1], pos[s, 2], rad[s], worst, pos, rad, nbr_start,
                nbr_len, nbr, box[0], box[1], box[2], False, scratch)
            total += sx + sy + sz + srel + m + moved
        return total

    rng = np.random.default_rng(0)
    n = 50
    pos = np.zeros((n, 4))
    pos[:, :3] = rng.random((n, 3)) * 4.0
    pos[:, 3] = 0.5
    nbr = rng.integers(0, n, 10 * n).astype(np.int32)
    start = np.arange(0, 10 * n + 1, 10, dtype=np.int64)
    length = np.full(n, 10, np.int64)
    sums(pos, pos[:, 3], start, length, nbr, np.full(3, 4.0),
         np.zeros((8, _kernels.LIST_RUN)))
    asm = sums.inspect_asm(sums.signatures[0])
    assert re.search(r"\bv?sqrtpd\b", asm), "the list sums' loop compiled without a packed sqrt"


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_a_grid_refuses_radii_it_cannot_sort_into_levels(bad):
    # a radius <= 0 once made no radius level at all, and the build wrote out of bounds
    radii = np.array([1.0, bad, 1.0])
    with pytest.raises(ValueError, match="finite and > 0"):
        CellGrid(np.full((3, 3), 2.0), radii, np.full(3, 4.0), periodic=False)
