"""Streaming a sweep into an archive: same result as in memory, bounded, and crash-safe."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from solderpaste import io
from solderpaste.cli import main
from solderpaste.core.dataset import strip_timings
from solderpaste.core.errors import ArchiveError, ParameterError
from solderpaste.io import stream
from solderpaste.io.archive import _slabs, add_group_from
from solderpaste.studies.runner import run_scene
from solderpaste.studies.sweep import PointFailure, SerialExecutor, iter_points, map_points

CURVES = {
    "study": "viscosity-curves", "seed": 11,
    "models": {"viscosity": [{"name": "modified-n", "n": [1.1, 1.3, 1.5, 1.7, 1.9]},
                             {"name": "sudduth", "n": [1.1, 1.3, 1.5, 1.7, 1.9]},
                             {"name": "sengun", "label": "own"}]},
    "parameters": {"phi": {"start": 0.0, "stop": 0.55, "num": 23},
                   "packing_density": [0.6, 0.63]},
    "outputs": {"variables": ["relative_viscosity", "log_relative_viscosity",
                              "max_solid_fraction", "wall_time"]},
}
# 400 points, some failing: 1 + 2.5 phi + a phi^2 <= 0 for a < -(1 + 2.5*0.9)/0.81
# (tests/test_studies_viscosity.py).
FAILING = {
    "study": "viscosity-curves", "seed": 3,
    "models": {"viscosity": [{"name": "power-series",
                              "coefficients": [[2.5, float(a)]
                                               for a in np.linspace(-30.0, 10.0, 400)]},
                             "mooney"]},
    "parameters": {"phi": [0.1, 0.5, 0.9], "phi_m": 0.95, "outside_domain": "raise"},
}
WORK_PRECISION = {"study": "viscosity-work-precision", "seed": 1,
                  "parameters": {"n": [0.0, 1.5], "rtol": [1e-4, 1e-6, 1e-8], "num_phi": 20,
                                 "repeats": 1}}


def _stored(path, group=None):
    return strip_timings(io.open_study(path, group))


def _draw(i, *, seed):
    return i, int(np.random.default_rng(seed).integers(1 << 30))


# -- the sweep delivers in order ----------------------------------------------------------

def test_a_consumer_gets_every_result_once_in_order_as_the_list_would():
    points = [(i,) for i in range(1000)]
    listed = map_points(_draw, points, executor=SerialExecutor(), seed=4)
    got: list = []
    firsts = []

    def consume(first, chunk):
        firsts.append(first)
        assert first == len(got)  # consecutive runs, in point order
        got.extend(chunk)

    assert map_points(_draw, points, executor=SerialExecutor(), seed=4, consumer=consume) is None
    assert got == listed
    # in-process one-point chunks come in runs of ceil(1000 / 256) = 4 points
    assert len(firsts) == 250


def test_a_stream_on_a_process_pool_gives_the_same_results():
    points = [(i,) for i in range(700)]
    listed = map_points(_draw, points, executor=SerialExecutor(), seed=9)
    with ProcessPoolExecutor(2) as pool:
        streamed = [r for _, chunk in iter_points(_draw, points, executor=pool, seed=9,
                                                   window=3) for r in chunk]
    assert streamed == listed


class _CountingExecutor(SerialExecutor):
    """Runs each task at once; counts the chunks submitted, for the window's bound."""

    def __init__(self):
        self.submitted = 0

    def submit(self, fn, /, *args, **kwargs):
        self.submitted += 1
        return super().submit(fn, *args, **kwargs)


def test_a_stream_submits_at_most_its_window_ahead_of_what_it_delivered():
    executor = _CountingExecutor()
    gen = iter_points(_draw, [(i,) for i in range(100)], executor=executor, seed=0, window=5)
    next(gen)  # one point delivered (chunks of one point in-process)
    assert executor.submitted <= 5
    gen.close()


def test_failures_are_recorded_in_a_stream_and_all_failing_still_raises():
    def flaky(i, *, seed):
        if i % 3 == 0:
            raise ParameterError(f"point {i} is not allowed")
        return i

    got = [r for _, c in iter_points(flaky, [(i,) for i in range(9)], executor=None, seed=0,
                                     failures="record") for r in c]
    assert [isinstance(r, PointFailure) for r in got] == [i % 3 == 0 for i in range(9)]
    assert got[3].index == 3 and "point 3 is not allowed" in got[3].describe()
    with pytest.raises(ParameterError, match="point 0"):
        list(iter_points(flaky, [(0,), (3,)], executor=None, seed=0, failures="record"))


# -- the streamed archive is the in-memory result -----------------------------------------

def test_a_streamed_study_is_identical_to_the_in_memory_one_in_process(tmp_path):
    memory = run_scene(CURVES)
    ds = run_scene(CURVES, archive=tmp_path / "s.nc", stream=True)
    assert not ds["relative_viscosity"].variable._in_memory  # opened lazily from the archive
    assert ds.encoding["group"] == "viscosity-curves"
    ds.close()
    xr.testing.assert_identical(_stored(tmp_path / "s.nc"), strip_timings(memory))
    assert sorted(p.name for p in tmp_path.iterdir()) == [".s.nc.lock", "s.nc"]  # no spool left


def test_a_streamed_study_on_a_process_pool_is_identical_to_the_in_memory_one(tmp_path):
    run_scene(CURVES, archive=tmp_path / "m.nc", stream=False)
    with ProcessPoolExecutor(2) as pool:
        run_scene(CURVES, archive=tmp_path / "s.nc", stream=True, executor=pool)
    xr.testing.assert_identical(_stored(tmp_path / "s.nc"), _stored(tmp_path / "m.nc"))


def test_failing_points_are_recorded_when_streamed(tmp_path):
    memory = run_scene(FAILING)
    assert memory.attrs["failed_points"] > 0
    with ProcessPoolExecutor(2) as pool:
        run_scene(FAILING, archive=tmp_path / "s.nc", stream=True, executor=pool)
    stored = _stored(tmp_path / "s.nc")
    xr.testing.assert_identical(stored, strip_timings(memory))
    assert stored.attrs["failed_points"] == memory.attrs["failed_points"]
    assert "ParameterError" in str(stored["point_error"].values[0][0])


def test_the_work_precision_study_streams_identically(tmp_path):
    memory = run_scene(WORK_PRECISION)
    run_scene(WORK_PRECISION, archive=tmp_path / "s.nc", stream=True)
    stored = io.open_study(tmp_path / "s.nc")
    xr.testing.assert_identical(strip_timings(stored), strip_timings(memory))
    assert (stored["wall_time"] > 0).all()  # the timings were streamed too


def test_streamed_variables_are_compressed_like_saved_ones(tmp_path):
    import netCDF4

    run_scene(CURVES, archive=tmp_path / "s.nc", stream=True)
    with netCDF4.Dataset(tmp_path / "s.nc") as nc:
        grp = nc.groups["viscosity-curves"]
        assert grp["relative_viscosity"].filters()["zlib"]
        assert np.isnan(grp["relative_viscosity"].getncattr("_FillValue"))
        assert "_FillValue" not in grp["phi"].ncattrs()
        assert "model_name" in grp["relative_viscosity"].getncattr("coordinates")


def test_a_study_that_cannot_stream_is_saved_whole(tmp_path):
    ds = run_scene({"study": "viscosity-ratio", "models": {"viscosity": ["sengun", "mooney"]}},
                   archive=tmp_path / "a.nc", stream=True)
    assert ds["relative_viscosity"].variable._in_memory
    xr.testing.assert_identical(io.open_study(tmp_path / "a.nc"), ds)


def test_automatic_streaming_starts_at_the_threshold(tmp_path, monkeypatch):
    monkeypatch.setattr(stream, "STREAM_AUTO_POINTS", 11)  # CURVES has 11 points
    ds = run_scene(CURVES, archive=tmp_path / "a.nc")
    assert not ds["relative_viscosity"].variable._in_memory
    ds.close()
    monkeypatch.setattr(stream, "STREAM_AUTO_POINTS", 12)
    assert run_scene(CURVES, archive=tmp_path / "a.nc")["relative_viscosity"].variable._in_memory
    assert [s.group for s in io.list_studies(tmp_path / "a.nc")] == ["viscosity-curves",
                                                                      "viscosity-curves-2"]


def test_stream_without_an_archive_is_refused():
    with pytest.raises(ParameterError, match="needs an archive"):
        run_scene(CURVES, stream=True)


def test_a_taken_group_is_refused_before_the_sweep_runs(tmp_path, monkeypatch):
    run_scene(CURVES, archive=tmp_path / "a.nc", group="g")
    import solderpaste.studies.viscosity as viscosity

    def never(*args, **kwargs):
        raise AssertionError("the sweep ran")

    monkeypatch.setattr(viscosity, "_evaluate_model", never)
    with pytest.raises(ArchiveError, match="already holds a group 'g'"):
        run_scene(CURVES, archive=tmp_path / "a.nc", group="g", stream=True)


def test_a_streamed_run_that_fails_midway_leaves_the_archive_and_no_spool(tmp_path,
                                                                           monkeypatch):
    path = tmp_path / "a.nc"
    run_scene(CURVES, archive=path, stream=False)
    before = path.read_bytes()
    import solderpaste.studies.viscosity as viscosity

    real, calls = viscosity._evaluate_model, []

    def breaks(*args, **kwargs):
        calls.append(1)
        if len(calls) == 6:
            raise RuntimeError("a bug at point 6")
        return real(*args, **kwargs)

    monkeypatch.setattr(viscosity, "_evaluate_model", breaks)
    with pytest.raises(RuntimeError, match="point 6"):
        run_scene(CURVES, archive=path, stream=True)
    assert path.read_bytes() == before
    assert not list(tmp_path.glob("*.spool")) and not list(tmp_path.glob("*.tmp"))


# -- the grid writers ---------------------------------------------------------------------

_KEY = st.tuples(st.one_of(st.integers(0, 2), st.just(slice(None))),
                 st.one_of(st.integers(0, 6), st.just(slice(None)), st.just(slice(2, 5))))


@settings(max_examples=30, deadline=None)
@given(st.lists(_KEY, min_size=1, max_size=25), st.randoms(use_true_random=False))
def test_the_spool_grid_stores_what_the_memory_grid_stores(keys, rnd):
    """Any writes (slices, broadcasting, any order, runs along an axis) end up the same."""
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        mem = stream.MemoryGrid()
        spool = stream.SpoolGrid(folder / ".a.nc.spool")
        attrs = {"units": "1", "long_name": "v"}
        for grid in (mem, spool):
            grid.add("v", ("a", "b", "c"), (3, 7, 4), attrs)
        keys = keys + [(1, j) for j in range(7)]  # a run along b
        rnd.shuffle(keys)
        for k, key in enumerate(keys):
            value = np.arange(4.0) + 10 * k
            mem.write("v", key, value)
            spool.write("v", key, value)
        coords = {"c": ("c", np.arange(4.0), {"units": "1", "long_name": "c"})}
        expected = mem.finish(coords=coords, attrs={"solderpaste_study": "x"})
        spool.finish(coords=coords, attrs={"solderpaste_study": "x"}).commit(folder / "a.nc")
        xr.testing.assert_identical(io.open_study(folder / "a.nc"), expected)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(1, 40), min_size=0, max_size=4), st.integers(1, 64))
def test_copy_slabs_cover_every_element_once_and_stay_small(shape, budget_items):
    import solderpaste.io.archive as archive

    shape = tuple(shape)
    old = archive.COPY_SLAB_BYTES
    archive.COPY_SLAB_BYTES = budget_items * 8
    try:
        keys = _slabs(shape, 8, None)
    finally:
        archive.COPY_SLAB_BYTES = old
    count = np.zeros(shape, dtype=int)
    for key in keys:
        count[key] += 1
        row = int(np.prod(shape[len(key):], dtype=int))
        assert count[key].size <= max(budget_items, row)
    assert (count == 1).all()


def test_add_group_from_keeps_a_saved_dataset_identical(tmp_path):
    from solderpaste.io.archive import _encoding

    ds = run_scene(FAILING)
    ds.to_netcdf(tmp_path / "one.nc", engine="netcdf4", encoding=_encoding(ds))
    assert add_group_from(tmp_path / "one.nc", tmp_path / "a.nc", study="viscosity-curves") == \
        "viscosity-curves"
    xr.testing.assert_identical(io.open_study(tmp_path / "a.nc"), ds)


# -- killed mid-sweep ---------------------------------------------------------------------

STREAMER = textwrap.dedent("""
    import sys
    import solderpaste.io.stream as stream
    from solderpaste.studies.runner import run_scene
    scene = {"study": "viscosity-curves", "seed": 5,
             "models": {"viscosity": {"name": "modified-n",
                                      "n": {"start": 1.0, "stop": 2.0, "num": 40000}}},
             "parameters": {"phi": {"start": 0.0, "stop": 0.59, "num": 20}, "phi_m": 0.6}}
    print("ready", flush=True)
    run_scene(scene, archive=sys.argv[1], stream=True)
""")


def _kill_streamed_runs(tmp_path, delays) -> int:
    """Start streamed runs into an archive and SIGKILL each ``delay`` seconds after its spool
    appears; check the archive each time; return how many were killed mid-run."""
    path = tmp_path / "a.nc"
    run_scene(CURVES, archive=path, stream=False)
    before = path.read_bytes()
    kills = 0
    for delay in delays:
        proc = subprocess.Popen([sys.executable, "-c", STREAMER, str(path)],
                                stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "ready"
        deadline = time.monotonic() + 30
        while not list(tmp_path.glob(".a.nc.*.spool")) and time.monotonic() < deadline:
            time.sleep(0.01)  # the sweep has started writing its spool
        time.sleep(delay)
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            kills += 1
        proc.wait()
        assert path.read_bytes() == before  # not a byte changed, no half group
        assert [s.group for s in io.list_studies(path)] == ["viscosity-curves"]
        # what a killed run leaves is its own, clearly named spool (and at most a .tmp)
        for left in tmp_path.glob(".a.nc.*"):
            assert left.name.endswith((".spool", ".tmp", ".lock")), left.name
        for left in tmp_path.glob(".a.nc.*.tmp"):
            left.unlink()
        # this run's spool, and none of the earlier killed runs': each run removes those
        assert [p.name for p in stream.stale_spools(path)] == \
            [p.name for p in tmp_path.glob(".a.nc.*.spool")]
        assert len(list(tmp_path.glob(".a.nc.*.spool"))) == 1
    # the next streamed run to the archive removes the dead runs' spools
    run_scene(CURVES, archive=path, stream=True)
    assert not list(tmp_path.glob("*.spool"))
    assert [s.group for s in io.list_studies(path)] == ["viscosity-curves",
                                                         "viscosity-curves-2"]
    return kills


def test_a_streamed_run_killed_midway_leaves_the_archive_exactly_as_before(tmp_path):
    assert _kill_streamed_runs(tmp_path, [0.4]) == 1


@pytest.mark.slow
def test_streamed_runs_killed_at_many_points_never_change_the_archive(tmp_path):
    delays = [0.0, 0.05, 0.2, 0.5, 1.0, 1.6, 2.4]
    assert _kill_streamed_runs(tmp_path, delays) == len(delays)


def test_a_live_runs_spool_is_not_taken_for_a_stale_one(tmp_path):
    live = tmp_path / f".a.nc.{stream._host()}.{os.getpid()}.0.spool"
    dead = tmp_path / f".a.nc.{stream._host()}.999999999.0.spool"
    other_host = tmp_path / ".a.nc.some-other-host.999999999.0.spool"
    for p in (live, dead, other_host):
        p.write_bytes(b"")
    assert stream.stale_spools(tmp_path / "a.nc") == [dead]


# -- the command line ---------------------------------------------------------------------

def test_the_cli_streams_with_stream_and_refuses_it_without_an_archive(tmp_path, capsys):
    import json

    scene = tmp_path / "s.json.toml"
    scene.write_text('study = "viscosity-curves"\nseed = 2\n[models]\nviscosity = '
                     '{name = "modified-n", n = {start = 1.0, stop = 2.0, num = 30}}\n'
                     '[parameters]\nphi = [0.1, 0.3, 0.5]\n')
    assert main(["run", str(scene), "-o", str(tmp_path / "a.nc"), "--stream"]) == 0
    assert "as group 'viscosity-curves'" in capsys.readouterr().out
    assert main(["run", str(scene), "-o", str(tmp_path / "a.nc"), "--no-stream", "-q"]) == 0
    a, b = (_stored(tmp_path / "a.nc", g) for g in ("viscosity-curves", "viscosity-curves-2"))
    xr.testing.assert_identical(a, b)
    assert json.loads(a.attrs["solderpaste_scene"])["seed"] == 2
    assert main(["run", str(scene), "--stream", "-q"]) == 2
    assert "--stream writes into an archive" in capsys.readouterr().err


def test_the_cli_exits_3_when_streamed_points_failed(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text('study = "viscosity-curves"\n[models]\nviscosity = ["mooney", '
                     '{name = "sengun", phi_m = 0.5}]\n[parameters]\nphi = [0.1, 0.52]\n'
                     'outside_domain = "raise"\n')
    assert main(["run", str(scene), "-o", str(tmp_path / "r.nc"), "-q", "--stream"]) == 3
    assert "1 sweep point(s) failed" in capsys.readouterr().err


def test_seeds_made_per_chunk_are_the_scene_seeds_children():
    from solderpaste.core.random import point_seeds
    from solderpaste.studies.sweep import _child_seeds

    every = point_seeds(2026, 50)
    for a, b in ((0, 7), (7, 8), (40, 50)):
        assert [s.generate_state(4).tolist() for s in _child_seeds(2026, a, b)] == \
            [s.generate_state(4).tolist() for s in every[a:b]]


def test_the_tasks_of_a_curves_sweep_are_made_in_grid_order_on_demand():
    from solderpaste.studies.scene import load_scene
    from solderpaste.studies.viscosity import _CurveTasks

    scene = load_scene({**CURVES, "models": {"viscosity": [
        {"name": "modified-n", "n": [1.1, 1.5], "intrinsic_viscosity": [2.5, 3.0, 4.0]},
        "mooney"]}})
    choices = scene.models["viscosity"]
    tasks = _CurveTasks(choices, ("n", "intrinsic_viscosity"), None, (0.6,), False, (), "nan")
    expected = [p for c in choices for p in c.points()]  # what the study used to build
    assert len(tasks) == len(expected) == 7
    assert [t[2] for t in tasks[0:7]] == expected
    assert tasks.keys(0, 7) == [(0, i, j) for i in range(2) for j in range(3)] + \
        [(1, slice(None), slice(None))]


def test_the_public_run_streams_into_an_archive(tmp_path):
    import solderpaste
    from solderpaste import io

    ds = solderpaste.run(CURVES, archive=tmp_path / "p.nc", stream=True)
    group = ds.encoding["group"]
    stored = io.open_study(tmp_path / "p.nc", group)
    xr.testing.assert_identical(strip_timings(stored), strip_timings(solderpaste.run(CURVES)))
