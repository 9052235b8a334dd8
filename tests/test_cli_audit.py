"""The command under signals, broken pipes and unusable paths or addresses (a user audit):
each case ends with one clear line or a conventional exit status, never a traceback, a
leftover process or a leftover temporary file."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from solderpaste import io
from solderpaste.cli import EXIT_BROKEN_PIPE, EXIT_TERMINATED, Terminated, main
from solderpaste.core.errors import ArchiveError, ParameterError

EXAMPLES = Path(__file__).parents[1] / "examples" / "scenes"
needs_sigterm = pytest.mark.skipif(not hasattr(signal, "SIGTERM") or os.name != "posix",
                                   reason="needs POSIX SIGTERM")
needs_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")

#: A packing sweep of some 10 s on one core: long enough to be signalled mid-way.
LONG_SCENE = """\
study = "packing-sweep"
seed = 3
[models]
distribution = {name = "equal", radius = "15 um"}
[parameters]
n_particles = [300]
seeds = 40
tolerance = 1e-3
[outputs]
variables = ["packing_density"]
"""


def _small(n: int = 5) -> xr.Dataset:
    return xr.Dataset({"x": (("i",), np.arange(n, dtype=float), {"units": "1",
                                                                 "long_name": "x"})},
                      coords={"i": ("i", np.arange(n), {"units": "1", "long_name": "index"})},
                      attrs={"solderpaste_study": "small"})


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _kill_all(proc: subprocess.Popen, pids: list[int]) -> None:
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    if proc.poll() is None:
        proc.kill()
    proc.wait(timeout=10)


def _solderpaste() -> list[str]:
    return [sys.executable, "-c", "import sys; from solderpaste.cli import main; "
            "sys.exit(main())"]


# -- 2: SIGTERM with --workers stops the pool ---------------------------------------------------
@needs_sigterm
@needs_proc
def test_sigterm_with_workers_ends_the_pool_workers_and_exits_143(tmp_path):
    scene = tmp_path / "long.toml"
    scene.write_text(LONG_SCENE)
    proc = subprocess.Popen([*_solderpaste(), "run", str(scene), "-q", "--workers", "2", "-o",
                             str(tmp_path / "a.nc")], stdin=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 30
        while len(workers) < 2 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
            workers = _children(proc.pid)
        assert len(workers) == 2, "the pool did not start"
        time.sleep(0.3)  # the workers are in their first tasks
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == EXIT_TERMINATED, err
        assert "terminated; archives were left as they were" in err
        assert "Traceback" not in err
        deadline = time.monotonic() + 5
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not [w for w in workers if _alive(w)], "pool workers outlived the command"
        assert not (tmp_path / "a.nc").exists()
    finally:
        _kill_all(proc, workers)


@needs_proc
def test_an_interrupted_pool_is_stopped_at_once_not_after_its_running_tasks():
    from solderpaste.studies.sweep import open_executor

    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        with open_executor(workers=2) as pool:
            future = pool.submit(time.sleep, 60)
            while not future.running():
                time.sleep(0.01)
            processes = list(pool._processes.values())
            raise KeyboardInterrupt
    assert time.monotonic() - start < 15  # a plain shutdown would wait the task's 60 s
    # Asked of the system, not of Process.is_alive: the pool's own manager thread may reap a
    # killed worker first, and then is_alive (its waitpid failing) says True for good (a CI
    # run, and 3 of 5 runs here, failed so while the process was gone).
    pids = [p.pid for p in processes]
    deadline = time.monotonic() + 5
    while any(_alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [pid for pid in pids if _alive(pid)]


def test_main_puts_the_previous_sigterm_handler_back():
    if not hasattr(signal, "SIGTERM"):
        pytest.skip("no SIGTERM")

    def mine(signum, frame):  # pragma: no cover - never delivered
        pass

    previous = signal.signal(signal.SIGTERM, mine)
    try:
        assert main(["list", "study"]) == 0
        assert signal.getsignal(signal.SIGTERM) is mine
    finally:
        signal.signal(signal.SIGTERM, previous)


# -- 3: SIGTERM during a save, and temporary files of dead writers ----------------------------
SLOW_COPY = textwrap.dedent("""
    import shutil, sys, time
    from solderpaste.cli import main
    from solderpaste.io import archive

    def copy_then_wait(src, dst):
        shutil.copy2(src, dst)
        print("copied", flush=True)
        time.sleep(60)

    archive.shutil = type("shutil", (), {"copy2": staticmethod(copy_then_wait)})
    sys.exit(main(["run", sys.argv[1], "-o", sys.argv[2], "-q"]))
""")


@needs_sigterm
def test_sigterm_during_a_save_removes_its_temporary_file_and_keeps_the_archive(tmp_path):
    path = tmp_path / "a.nc"
    io.save(_small(), path)
    before = hashlib.md5(path.read_bytes()).hexdigest()
    proc = subprocess.Popen([sys.executable, "-c", SLOW_COPY, str(EXAMPLES / "table_6_1.toml"),
                             str(path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout.readline().strip() == "copied"
        assert list(tmp_path.glob(".a.nc.*.tmp"))  # the save is under way
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == EXIT_TERMINATED, err
    finally:
        _kill_all(proc, [])
    assert not list(tmp_path.glob(".a.nc.*.tmp"))
    assert hashlib.md5(path.read_bytes()).hexdigest() == before


def test_a_save_removes_the_temporary_files_of_dead_writers_of_this_host_only(tmp_path):
    from solderpaste.io.stream import _host

    done = subprocess.Popen([sys.executable, "-c", "pass"])
    done.wait()  # a process that is gone: its pid is dead
    path = tmp_path / "a.nc"
    dead = tmp_path / f".a.nc.{_host()}.{done.pid}.tmp"
    live = tmp_path / f".a.nc.{_host()}.{os.getppid()}.tmp"
    elsewhere = tmp_path / f".a.nc.some-other-node.{done.pid}.tmp"
    for f in (dead, live, elsewhere):
        f.write_bytes(b"a killed writer's copy")
    io.save(_small(), path)
    assert not dead.exists()
    assert live.exists() and elsewhere.exists()
    assert [s.group for s in io.list_studies(path)] == ["small"]


# -- 4: an output folder that cannot be written ----------------------------------------------
@needs_proc
def test_an_unwritable_folder_is_refused_in_one_line_before_any_work(tmp_path, capsys,
                                                                      monkeypatch):
    import solderpaste.studies.packing as packing

    def no_work(*args, **kwargs):
        raise AssertionError("the sweep ran before the archive's folder was checked")

    monkeypatch.setattr(packing, "map_points", no_work)
    scene = tmp_path / "long.toml"
    scene.write_text(LONG_SCENE)
    assert main(["run", str(scene), "-q", "-o", "/proc/results.nc"]) == 2
    err = capsys.readouterr().err
    assert "'/proc'" in err and "choose a writable folder" in err


@needs_proc
def test_save_into_an_unwritable_folder_is_an_archive_error():
    with pytest.raises(ArchiveError, match=r"folder '/proc' cannot be written into.*writable"):
        io.save(_small(), "/proc/x.nc")


# -- 5: a scheduler that cannot be used --------------------------------------------------------
def test_a_malformed_scheduler_address_is_a_parameter_error():
    pytest.importorskip("distributed")
    from solderpaste.studies.sweep import open_executor

    with pytest.raises(ParameterError, match=r"--scheduler 'notanaddress'.*tcp://HOST:PORT.*"
                                             r"check that the scheduler is running"):
        with open_executor(scheduler="notanaddress"):
            pass


def test_an_unreachable_scheduler_is_a_parameter_error():
    pytest.importorskip("distributed")
    import dask

    from solderpaste.studies.sweep import open_executor

    with dask.config.set({"distributed.comm.timeouts.connect": "0.5s"}):
        with pytest.raises(ParameterError, match=r"--scheduler 'tcp://127.0.0.1:1'.*"
                                                 r"check that the scheduler is running"):
            with open_executor(scheduler="tcp://127.0.0.1:1"):
                pass


def test_the_scheduler_timeout_bounds_the_wait_for_an_unreachable_scheduler():
    # Without --scheduler-timeout a mistyped address waited dask's 30 s before its error.
    pytest.importorskip("distributed")
    import time

    from solderpaste.studies.sweep import open_executor

    start = time.perf_counter()
    with pytest.raises(ParameterError, match=r"--scheduler 'tcp://127.0.0.1:1'.*"
                                             r"--scheduler-timeout SECONDS"):
        with open_executor(scheduler="tcp://127.0.0.1:1", scheduler_timeout=0.5):
            pass
    assert time.perf_counter() - start < 15.0


def test_a_client_that_failed_to_connect_is_not_left_for_the_garbage_collector():
    # Left in the error's traceback, the half-made Client was freed later by the garbage
    # collector in whatever thread it ran: once in the thread a LocalCluster was starting,
    # whose lock the Client's close then waited on, and the test run hung (CI).
    distributed = pytest.importorskip("distributed")
    import gc

    from solderpaste.studies.sweep import open_executor

    gc.collect()
    gc.disable()  # only the fix may collect it: nothing in between
    try:
        with pytest.raises(ParameterError, match="no scheduler could be reached") as caught:
            with open_executor(scheduler="tcp://127.0.0.1:1", scheduler_timeout=0.5):
                pass
        left = [o for o in gc.get_objects() if isinstance(o, distributed.Client)]
    finally:
        gc.enable()
    assert left == []
    assert "OSError" in str(caught.value) or "TimeoutError" in str(caught.value)


@pytest.mark.parametrize("timeout", [0, -1.0, float("nan"), float("inf"), True, "5"])
def test_a_scheduler_timeout_that_is_not_a_positive_number_is_refused(timeout):
    from solderpaste.studies.sweep import open_executor

    with pytest.raises(ParameterError, match=r"--scheduler-timeout = .* must be a number of "
                                             r"seconds"):
        with open_executor(scheduler="tcp://127.0.0.1:1", scheduler_timeout=timeout):
            pass


def test_a_scheduler_timeout_without_a_scheduler_is_refused(capsys):
    assert main(["run", str(EXAMPLES / "table_6_1.toml"), "-q",
                 "--scheduler-timeout", "5"]) == 2
    assert "--scheduler-timeout is how long to wait for a scheduler" in capsys.readouterr().err


def test_a_scheduler_runs_the_work_and_leaves_dasks_configuration_as_it_was():
    distributed = pytest.importorskip("distributed")
    import gc

    import dask

    from solderpaste.studies.sweep import open_executor

    before = dask.config.get("scheduler", None)
    # Any Client another test left behind is freed now, not in a thread the cluster starts
    # (where its close waits on the loop runners' lock: distributed hangs so).
    gc.collect()
    with distributed.LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cl:
        with open_executor(scheduler=cl.scheduler_address) as executor:
            assert executor.submit(sum, [1, 2]).result() == 3
    assert dask.config.get("scheduler", None) == before


# -- 8: a folder given as the archive ----------------------------------------------------------
def test_a_folder_given_as_the_archive_is_named_a_folder(tmp_path, capsys):
    assert main(["run", str(EXAMPLES / "table_6_1.toml"), "-q", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "is a folder" in err and "does not exist" not in err
    assert f"-o {str(tmp_path / 'results.nc')!r}" in err


def test_show_of_a_folder_names_it_a_folder(tmp_path):
    with pytest.raises(ArchiveError, match="is a folder, not an archive"):
        io.list_studies(tmp_path)


# -- 9: rerun --rtol checked first -------------------------------------------------------------
@pytest.mark.parametrize("rtol", ["-1", "nan"])
def test_rerun_refuses_a_bad_rtol_before_running_the_study(tmp_path, capsys, monkeypatch, rtol):
    import solderpaste.studies.runner as runner

    path = tmp_path / "a.nc"
    io.save(_small(), path)

    def no_run(*args, **kwargs):
        raise AssertionError("the study ran before --rtol was checked")

    monkeypatch.setattr(runner, "run_scene", no_run)
    assert main(["rerun", str(path), "small", "--rtol", rtol, "-q"]) == 2
    assert f"--rtol {float(rtol)!r} is not allowed" in capsys.readouterr().err


# -- 11: an interrupt that comes back wrapped ----------------------------------------------------
def _raise_wrapped(interrupt):
    def run(args):
        try:
            raise interrupt
        except KeyboardInterrupt as exc:  # what numba does to an interrupt inside compiled code
            raise SystemError("CPUDispatcher(<function f>) returned a result with an exception "
                              "set") from exc
    return run


def test_an_interrupt_wrapped_in_a_system_error_exits_130(monkeypatch, capsys):
    import solderpaste.cli as cli

    monkeypatch.setattr(cli, "_list", _raise_wrapped(KeyboardInterrupt()))
    assert main(["list"]) == 130
    assert "interrupted; archives were left as they were" in capsys.readouterr().err


def test_a_termination_wrapped_in_a_system_error_exits_143(monkeypatch, capsys):
    import solderpaste.cli as cli

    monkeypatch.setattr(cli, "_list", _raise_wrapped(Terminated()))
    assert main(["list"]) == EXIT_TERMINATED
    assert "terminated" in capsys.readouterr().err


def test_other_errors_are_not_taken_for_interrupts(monkeypatch):
    import solderpaste.cli as cli

    def fail(args):
        raise SystemError("a bug")

    monkeypatch.setattr(cli, "_list", fail)
    with pytest.raises(SystemError, match="a bug"):
        main(["list"])


# -- 12: the reader of the output gone --------------------------------------------------------
@pytest.mark.skipif(os.name != "posix", reason="needs POSIX pipes")
def test_show_into_a_closed_pipe_exits_141_without_a_traceback(tmp_path, monkeypatch, capsys):
    path = tmp_path / "a.nc"
    io.save(_small(), path)
    read, write = os.pipe()
    os.close(read)  # the reader (| head) has gone
    out = open(write, "w")
    monkeypatch.setattr(sys, "stdout", out)
    try:
        assert main(["show", str(path), "small"]) == EXIT_BROKEN_PIPE
    finally:
        monkeypatch.undo()
        try:
            out.close()  # its descriptor now points at devnull: nothing fails
        except BrokenPipeError:  # pragma: no cover - only without the fix
            pass
    assert capsys.readouterr().err == ""


# -- reproducibility audit: rerun from another folder, on a cluster; inproc schedulers ----------
def test_rerun_of_a_microstructure_from_a_packing_archive_works_from_another_folder(
        tmp_path, monkeypatch, capsys):
    # The stored scene names packing_archive = "packs.nc" relative to where it ran; rerun from
    # another folder failed with "archive 'packs.nc' does not exist".
    work, elsewhere = tmp_path / "work", tmp_path / "elsewhere"
    work.mkdir()
    elsewhere.mkdir()
    (work / "packing.toml").write_text(textwrap.dedent("""\
        study = "packing"
        seed = 5
        [models]
        distribution = {name = "normal", mean = "15 um", std = "3 um"}
        [parameters]
        n_particles = 120
        tolerance = 1e-3
        boundary = "periodic"
        [outputs]
        variables = ["radius", "centre", "box", "packing_density", "converged"]
        """))
    (work / "ms.toml").write_text(textwrap.dedent("""\
        study = "microstructure"
        seed = 1
        [parameters]
        packing_archive = "packs.nc"
        packing_group = "packing"
        rdf_max = 2.0
        """))
    monkeypatch.chdir(work)
    assert main(["run", "packing.toml", "-q", "-o", "packs.nc", "--group", "packing"]) == 0
    assert main(["run", "ms.toml", "-q", "-o", "packs.nc", "--group", "ms"]) == 0
    monkeypatch.chdir(elsewhere)
    capsys.readouterr()
    assert main(["rerun", str(work / "packs.nc"), "ms", "-q"]) == 0, capsys.readouterr().err
    assert "identical" in capsys.readouterr().out


def test_an_inproc_scheduler_is_refused_at_once_by_the_command_line(capsys):
    # It cannot be reached from another process: the error came after dask's 60 s hang.
    start = time.perf_counter()
    assert main(["run", str(EXAMPLES / "table_6_1.toml"), "-q",
                 "--scheduler", "inproc://10.0.0.1/123/1"]) == 2
    err = capsys.readouterr().err
    assert "in-process (inproc://) scheduler cannot be reached" in err
    assert "protocol='tcp'" in err
    assert time.perf_counter() - start < 10.0


def test_rerun_takes_a_scheduler(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    archive = tmp_path / "r.nc"
    assert main(["run", str(EXAMPLES / "table_6_1.toml"), "-q", "-o", str(archive)]) == 0
    group = io.list_studies(archive)[0].group
    with distributed.LocalCluster(n_workers=1, processes=False, protocol="tcp",
                                  dashboard_address=None) as cluster:
        capsys.readouterr()
        assert main(["rerun", str(archive), group, "-q", "--scheduler",
                     cluster.scheduler_address, "--scheduler-timeout", "10"]) == 0
    assert "identical" in capsys.readouterr().out
