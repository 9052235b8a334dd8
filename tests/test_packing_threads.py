"""The choice of one or two threads for the planned sweeps, by measurement (ThreadChoice)."""

from __future__ import annotations

import os

import numpy as np
import pytest

import solderpaste.packing._kernels as kernels
from solderpaste.core.relaxation import generate_collective
from solderpaste.packing._kernels import CellGrid
from solderpaste.packing._threads import ThreadChoice
from solderpaste.packing.relocation import RelocationAlgorithm


def drive(choice, cost, blocks, sweeps=10, start=0):
    """Run ``blocks`` blocks on ``choice`` with ``cost(block, threads)`` seconds per sweep;
    returns the thread count of each block."""
    used = []
    for b in range(start, start + blocks):
        threads = choice.threads
        used.append(threads)
        for _ in range(sweeps):
            choice.record(cost(b, threads))
        choice.next_block()
    return np.array(used)


@pytest.mark.parametrize("faster", [1, 2])
def test_it_settles_on_the_faster_count_and_tries_the_other_now_and_then(faster):
    choice = ThreadChoice()
    used = drive(choice, lambda b, t: 1.0 if t == faster else 1.6, 240)
    settled = used[ThreadChoice.TRIAL_BLOCKS:]
    share = np.mean(settled == faster)
    # every EXPLORE_EVERY-th block tries the other count; all the others take the faster one
    assert share == pytest.approx(1 - 1 / ThreadChoice.EXPLORE_EVERY, abs=0.01)
    assert np.any(settled != faster)
    assert choice.summary() == {faster: pytest.approx(1.0), 3 - faster: pytest.approx(1.6)}


def test_it_follows_the_machine_when_the_second_thread_stops_paying():
    # two threads pay for 100 blocks, then cost twice one thread's time (the host takes the
    # second processor away): within a few blocks of the change it runs in one thread
    choice = ThreadChoice()
    before = drive(choice, lambda b, t: 1.0 / t, 100)
    assert np.mean(before[ThreadChoice.TRIAL_BLOCKS:] == 2) > 0.9
    after = drive(choice, lambda b, t: 1.0 if t == 1 else 2.0, 100, start=100)
    # the median of the last WINDOW blocks of two threads turns after WINDOW // 2 + 1 of them
    turned = ThreadChoice.WINDOW // 2 + 1
    assert np.all(after[:turned] == 2)
    assert np.mean(after[turned:] == 1) >= 1 - 1 / ThreadChoice.EXPLORE_EVERY - 0.02
    # and back, once its tries of two threads show them faster again
    again = drive(choice, lambda b, t: 1.0 / t, 120, start=200)
    assert np.mean(again[-40:] == 2) > 0.9


def test_a_block_without_timed_sweeps_measures_nothing():
    choice = ThreadChoice()
    for _ in range(10):  # the dense start: no sweep with lists, nothing recorded
        choice.next_block()
    assert all(np.isnan(v) for v in choice.summary().values())
    used = drive(choice, lambda b, t: 1.0 if t == 1 else 3.0, 8)
    assert set(used[:2]) == {1, 2}  # it still tries both before it chooses


def test_the_chosen_counts_give_the_packing_of_one_thread_to_the_bit(monkeypatch):
    # SOLDERPASTE_THREADS unset: the grid chooses block by block, and the packing is the one
    # of one thread, bit for bit, with both counts used.
    monkeypatch.setattr(CellGrid, "THREAD_MIN_N", 0)
    monkeypatch.setattr(CellGrid, "SCHEDULE_MIN_N", 0)
    # two processors, whatever this machine has; SOLDERPASTE_THREADS still fixes the count
    monkeypatch.setattr(kernels, "sweep_threads",
                        lambda: int(os.environ.get("SOLDERPASTE_THREADS") or 2))
    rng = np.random.default_rng(12)
    state = generate_collective(np.abs(rng.normal(1.0, 0.1, 1500)), rng, boundary="periodic")
    algorithm = RelocationAlgorithm(first_pass_blocks=4, blocks_per_round=4, max_rounds=3,
                                    settle_rounds=1, settle_blocks=4)
    grids = []
    init = CellGrid.__init__

    def keeping(self, *args, **kw):
        init(self, *args, **kw)
        grids.append(self)

    monkeypatch.setenv("SOLDERPASTE_THREADS", "1")
    start, _ = RelocationAlgorithm(first_pass_blocks=3, blocks_per_round=3,
                                   settle_rounds=0).relax(state, rng, tolerance=1e-3)
    monkeypatch.setattr(CellGrid, "__init__", keeping)
    one = algorithm.relax(start, np.random.default_rng(4), tolerance=1e-4)
    assert grids[-1]._choice is None and grids[-1].threads == 1
    monkeypatch.delenv("SOLDERPASTE_THREADS")
    chosen = algorithm.relax(start, np.random.default_rng(4), tolerance=1e-4)
    grid = grids[-1]
    summary = grid._choice.summary()
    assert all(np.isfinite(v) and v > 0 for v in summary.values()), summary
    assert grid.scheduled > 20
    assert np.array_equal(one[0].centres, chosen[0].centres)
    assert np.array_equal(one[0].radii, chosen[0].radii)
    assert np.array_equal(one[1].mean_overlap, chosen[1].mean_overlap)


@pytest.mark.parametrize("value, fixed", [("", None), ("  ", None), ("1", 1), ("3", 3),
                                          ("0", 1), ("many", 1)])
def test_solderpaste_threads_fixes_the_count_or_leaves_the_choice(value, fixed, monkeypatch):
    monkeypatch.setenv("SOLDERPASTE_THREADS", value)
    assert kernels.threads_setting() == fixed
    # two processors, whatever this machine has
    monkeypatch.setattr(kernels, "sweep_threads", lambda: kernels.threads_setting() or 2)
    grid = CellGrid(np.random.default_rng(0).random((3000, 3)) * 30.0, np.ones(3000),
                    np.full(3, 30.0), periodic=True)
    # fixed: the set count (at most 2); unset: the choice, which starts with a trial block
    assert grid.threads == (min(2, fixed) if fixed is not None else 1)
    assert (grid._choice is None) == (fixed is not None)
