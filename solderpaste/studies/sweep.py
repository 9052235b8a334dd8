"""Sweeps on any :class:`concurrent.futures.Executor`.

Each sweep point is one task ``func(*args, seed=SeedSequence)``. With ``keys`` (a key per point:
its coordinates on the study's swept dimensions) and ``seeding="keyed"``, the default, a
point's seed is :func:`~solderpaste.core.random.key_seed` of the scene's seed and its key, so a
point keeps its stream when the grid grows; without keys, or with ``seeding="positional"``,
point ``i`` gets the ``i``-th child of the scene's seed (as archives written before seeding was
recorded). Results are put back in grid order, so a sweep gives the same Dataset in-process,
on a process pool or on a dask.distributed cluster.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from typing import Any

from solderpaste.core.errors import ParameterError, SolderpasteError
from solderpaste.core.random import DEFAULT_SEEDING, SEEDINGS, canonical_key, words_of_text

__all__ = ["PointFailure", "SerialExecutor", "iter_points", "map_points", "open_executor"]


class PointFailure:
    """Stands in a sweep's results for a point whose task raised: which error, and why."""

    __slots__ = ("index", "error", "message", "exception")

    def __init__(self, index: int, exception: BaseException) -> None:
        self.index = index
        self.exception = exception
        self.error = type(exception).__name__
        self.message = str(exception)

    def describe(self) -> str:
        """``"ErrorType: message"`` of the exception the point raised."""
        return f"{self.error}: {self.message}"

    def __repr__(self) -> str:
        return f"PointFailure({self.index}, {self.describe()!r})"


class SerialExecutor(Executor):
    """Runs each task at once, in the calling process: the default, and the easiest to debug."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        """Call ``fn(*args, **kwargs)`` now; return a finished Future with its result or
        exception."""
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # delivered through the future, as any executor does
            future.set_exception(exc)
        return future


#: Chunks a stream (:func:`iter_points`) keeps submitted ahead of the next one it delivers.
STREAM_WINDOW = 32


def map_points(func: Callable[..., Any], points: Sequence[tuple[Any, ...]], *,
               executor: Executor | None, seed: int, progress: bool = False,
               description: str = "sweep", failures: str = "raise",
               consumer: Callable[[int, list[Any]], None] | None = None,
               keys: Sequence[Sequence[tuple[str, Any]]] | None = None,
               seeding: str = DEFAULT_SEEDING) -> list[Any] | None:
    """Run ``func(*point, seed=point_seed)`` for every point; return results in point order.

    A point's seed: with ``keys`` (one per point, each a sequence of ``(dimension name,
    value)`` pairs, distinct; see :func:`~solderpaste.core.random.canonical_key`) and
    ``seeding="keyed"``, :func:`~solderpaste.core.random.key_seed` of ``seed`` and the point's
    key; without ``keys``, or with ``seeding="positional"``, the point's positional child of
    ``seed`` (:func:`~solderpaste.core.random.point_seeds`). ``description`` names the sweep in
    the errors a wrong ``keys`` gets.

    With ``failures="record"`` a point whose task raises a :class:`SolderpasteError` is
    returned as a :class:`PointFailure` and the others still run (a sweep of 10^4 points is
    not lost to one invalid combination); if every point fails, the first error is raised.
    Other exceptions (bugs, interrupts) always propagate.

    With a ``consumer``, nothing is collected: ``consumer(first, results)`` is called with
    consecutive runs of results in point order as they come (``results[k]`` is point
    ``first + k``), at most a few chunks are in flight at once, and ``None`` is returned —
    so a sweep of 10^5 points written to disk as it goes holds only a few chunks in memory.
    See :func:`iter_points`.
    """
    if consumer is not None:
        for first, chunk in iter_points(func, points, executor=executor, seed=seed,
                                        progress=progress, description=description,
                                        failures=failures, keys=keys, seeding=seeding):
            consumer(first, chunk)
        return None
    results: list[Any] = [None] * len(points)
    for first, chunk in _deliver(func, points, executor=executor, seed=seed, progress=progress,
                                 description=description, failures=failures, window=None,
                                 keys=keys, seeding=seeding):
        results[first:first + len(chunk)] = chunk
    return results


def iter_points(func: Callable[..., Any], points: Sequence[tuple[Any, ...]], *,
                executor: Executor | None, seed: int, progress: bool = False,
                description: str = "sweep", failures: str = "raise",
                window: int | None = STREAM_WINDOW,
                keys: Sequence[Sequence[tuple[str, Any]]] | None = None,
                seeding: str = DEFAULT_SEEDING) -> Iterator[tuple[int, list[Any]]]:
    """Yield ``(first, results)``: consecutive runs of :func:`map_points`' results, in order.

    The same tasks, seeds and chunks as :func:`map_points` (so the same values on any
    executor), but delivered as they complete and never all held: at most ``window`` chunks
    are submitted ahead of the first one not yet delivered (``None``: all at once). On the
    in-process executor the one-point chunks are delivered in runs of up to
    ``ceil(n / MAX_TASKS)`` points, as a pool would.
    """
    if window is not None and window < 1:
        raise ParameterError(f"window = {window!r} must be an integer >= 1.")
    seeds = _point_seeds(func, points, seed, keys, seeding, description)  # checked before any work
    block = max(1, -(-len(points) // MAX_TASKS))
    pending: list[Any] = []
    start = 0
    for first, chunk in _deliver(func, points, executor=executor, seed=seed,
                                 progress=progress, description=description,
                                 failures=failures, window=window, seeds=seeds):
        if not pending:
            start = first
        pending.extend(chunk)
        if len(pending) >= block:
            yield start, pending
            pending = []
    if pending:
        yield start, pending


def _deliver(func, points, *, executor, seed, progress, description, failures, window,
             keys=None, seeding=DEFAULT_SEEDING, seeds=None):
    """Run the chunks; yield ``(first, results)`` per chunk in point order. ``seeds``: what
    :func:`_point_seeds` made of ``keys`` and ``seeding`` already (the caller checked them)."""
    if failures not in ("raise", "record"):
        raise ParameterError(f"failures = {failures!r} must be 'raise' or 'record'.")
    if seeds is None:
        seeds = _point_seeds(func, points, seed, keys, seeding, description)
    executor = executor or SerialExecutor()
    n = len(points)
    # Cheap points are shipped in chunks (at most MAX_TASKS tasks), so a process pool or a
    # cluster does not spend more on messages than on work; each point keeps its own seed.
    # Bounds and seeds are made per chunk, when it is submitted: a stream of 10^5 points does
    # not hold 10^5 of either.
    bounds = _Bounds(n, 1 if isinstance(executor, SerialExecutor) else None)
    if window is None:
        window = len(bounds)
    futures: dict[Future, int] = {}  # future -> its chunk's position in bounds
    by_index: dict[int, Future] = {}
    done: dict[int, list[Any]] = {}  # completed chunks not yet delivered
    submitted = delivered = 0
    failed = 0
    first_failure: PointFailure | None = None
    bar = _progress_bar(n, progress, description)
    try:
        while delivered < len(bounds):
            # Keep at most ``window`` chunks ahead of the next one to deliver: results that
            # arrive early wait in memory, so the window bounds what a stream holds.
            while submitted < len(bounds) and submitted < delivered + window:
                a, b = bounds[submitted]
                future = executor.submit(_run_chunk, func, points[a:b], seeds(a, b), a)
                futures[future] = submitted
                by_index[submitted] = future
                submitted += 1
            while delivered not in done:
                nxt = by_index.get(delivered)
                ready = [nxt] if nxt is not None and nxt.done() else []
                if not ready:  # wait for whichever finishes first (out of order is fine)
                    ready = list(wait(list(futures), return_when=FIRST_COMPLETED).done)
                for finished in ready:
                    k = futures.pop(finished)
                    del by_index[k]
                    a, b = bounds[k]
                    chunk = []
                    for index, (ok, value) in enumerate(finished.result(), start=a):
                        if not ok:
                            if failures == "raise":
                                raise value
                            value = PointFailure(index, value)
                            failed += 1
                            first_failure = first_failure or value
                        chunk.append(value)
                    done[k] = chunk
                    bar.update(b - a)
            chunk = done.pop(delivered)
            delivered += 1
            yield bounds[delivered - 1][0], chunk
    finally:
        bar.close()
        for future in futures:
            future.cancel()
    if n and failed == n:
        raise first_failure.exception


#: At most this many tasks are submitted for one sweep (points are grouped beyond that).
MAX_TASKS = 256


class _Bounds:
    """The ``(first, stop)`` of each chunk of ``size`` points (default: as many as make at
    most :data:`MAX_TASKS` chunks), computed on demand."""

    def __init__(self, n: int, size: int | None) -> None:
        self.n = n
        self.size = size or max(1, -(-n // MAX_TASKS))

    def __len__(self) -> int:
        return -(-self.n // self.size)

    def __getitem__(self, k: int) -> tuple[int, int]:
        if not 0 <= k < len(self):
            raise IndexError(k)
        a = k * self.size
        return a, min(a + self.size, self.n)


def _point_seeds(func, points, seed: int, keys, seeding: str, description: str):
    """``seeds(a, b)``: the seed sequences of points ``a`` to ``b - 1``, made when asked (a
    stream of 10^5 points does not hold 10^5 of them); ``keys`` checked first: one per point,
    each distinct (two points with one key would share their stream)."""
    import numpy as np

    # the errors name the sweep and the study's point function (so its module, the study)
    where = (f"sweep {description!r} of "
             f"{getattr(func, '__module__', '?')}.{getattr(func, '__qualname__', func)!s}")
    if seeding not in SEEDINGS:
        raise ParameterError(f"{where}: seeding = {seeding!r} is not allowed; it must "
                             f"be one of {', '.join(map(repr, SEEDINGS))}.")
    if keys is None or seeding == "positional":
        return lambda a, b: _child_seeds(seed, a, b)
    keys = list(keys)
    if len(keys) != len(points):
        raise ParameterError(f"{where}: {len(keys)} keys for {len(points)} points; a "
                             "sweep gives each point its own key (a bug in the study, please "
                             "report it).")
    # each key's text is made and hashed once: checked for repeats here, its words kept for
    # the seeds (what key_seed makes of it)
    first: dict[str, int] = {}
    words = []
    for i, key in enumerate(keys):
        text = canonical_key(key)
        j = first.setdefault(text, i)
        if j != i:
            raise ParameterError(f"{where}: points {j} and {i} have the same key "
                                 f"{text!r}, so they would share one random "
                                 "stream; each point's key must name its coordinates (a bug "
                                 "in the study, please report it).")
        words.append(words_of_text(text))
    return lambda a, b: [np.random.SeedSequence(entropy=seed, spawn_key=w) for w in words[a:b]]


def _release_half_made_client(exc: BaseException) -> None:
    """Let a Client that failed to connect go now, in this thread.

    The half-made Client lives on in the frames of ``exc``'s traceback (and of the errors it
    chains). Left there, the garbage collector frees it later in whatever thread it happens
    to run, and its ``__del__`` then closes it, which takes the lock distributed's loop
    runners share: where that thread is one a new cluster or client is starting under that
    lock, the process hangs (seen in the tests: a LocalCluster started after a failed
    ``--scheduler`` never returned). The tracebacks are dropped (the message keeps what
    went wrong) and the Client is collected here, where no such lock is held.
    """
    import gc

    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        exc.__traceback__ = None
        exc = exc.__cause__ or exc.__context__
    gc.collect()


def _child_seeds(seed: int, a: int, b: int) -> list[Any]:
    """Children ``a`` to ``b - 1`` of ``SeedSequence(seed)``: the same as
    ``point_seeds(seed, n)[a:b]`` (``SeedSequence.spawn`` gives child ``i`` the spawn key
    ``(i,)``), without making the others."""
    import numpy as np

    root = np.random.SeedSequence(seed)
    return [np.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, i),
                                   pool_size=root.pool_size) for i in range(a, b)]


def _run_chunk(func: Callable[..., Any], points, seeds, first: int) -> list[tuple[bool, Any]]:
    """Run consecutive points; a SolderpasteError is returned in place of that point's
    result (the others in the chunk still run), any other exception propagates."""
    out: list[tuple[bool, Any]] = []
    for point, s in zip(points, seeds):
        try:
            out.append((True, func(*point, seed=s)))
        except SolderpasteError as exc:
            out.append((False, exc))
    return out


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress_bar(total: int, progress: bool, description: str):
    # A bar only where a person watches: a terminal, more than one point, and not --quiet.
    if not progress or total < 2 or not sys.stderr.isatty():
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=description, unit="point", file=sys.stderr)


def _one_thread_each() -> None:
    # The workers of a pool share the processors already: a packing's planned sweeps run in
    # one thread each (solderpaste.packing._kernels.sweep_threads), which gives the same
    # packing to the bit.
    os.environ.setdefault("SOLDERPASTE_THREADS", "1")
    # A forked worker inherits the command's SIGTERM handler (solderpaste.cli), which would
    # turn the pool's own terminate() into an exception inside a task: a worker just ends.
    import signal

    if hasattr(signal, "SIGTERM"):
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


#: How long a stopped pool's workers get to end on SIGTERM before they are killed [s].
POOL_STOP_GRACE = 2.0


def _stop_pool(pool) -> None:
    """Shut ``pool`` down at once after an error or an interrupt: pending tasks cancelled, the
    workers (which may be deep in a task of minutes) terminated, then killed if they linger;
    a plain ``shutdown`` would wait for the running tasks, and a SIGTERM to the command alone
    would leave them running for good."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(POOL_STOP_GRACE)
        if process.is_alive():
            process.kill()
            process.join(POOL_STOP_GRACE)


@contextlib.contextmanager
def open_executor(*, workers: int | None = None, scheduler: str | None = None,
                  scheduler_timeout: float | None = None) -> Iterator[Executor]:
    """The executor the command line asks for: in-process by default, a process pool with
    ``workers``, or a dask.distributed cluster at ``scheduler`` (an address such as
    ``tcp://10.0.0.5:8786``), waiting at most ``scheduler_timeout`` [s] to reach it (default:
    dask's ``distributed.comm.timeouts.connect``, 30 s unless configured)."""
    if workers is not None and scheduler is not None:
        raise ParameterError("--workers and --scheduler exclude each other; give one.")
    if scheduler_timeout is not None:
        if scheduler is None:
            raise ParameterError("--scheduler-timeout is how long to wait for a scheduler: "
                                 "give one with --scheduler ADDRESS.")
        if isinstance(scheduler_timeout, bool) or not (
                isinstance(scheduler_timeout, (int, float)) and 0 < scheduler_timeout < 1e6):
            raise ParameterError(f"--scheduler-timeout = {scheduler_timeout!r} is not "
                                 "allowed; it must be a number of seconds, > 0 and < 1e6.")
    if scheduler is not None:
        try:
            from distributed import Client
        except ImportError as exc:
            raise ParameterError(
                f"--scheduler {scheduler!r} needs dask.distributed; install it with "
                "pip install 'solderpaste[distributed]'.") from exc
        try:
            # Not the default client: the sweep goes through its executor alone, and a Client
            # that fails to connect would leave dask set to a distributed scheduler it never
            # undoes (every later dask computation of the process would then fail).
            options = {} if scheduler_timeout is None else {"timeout": scheduler_timeout}
            client = Client(scheduler, set_as_default=False, **options)
        except (OSError, ValueError, TimeoutError) as exc:
            _release_half_made_client(exc)
            raise ParameterError(
                f"--scheduler {scheduler!r}: no scheduler could be reached there "
                f"({type(exc).__name__}: {exc}); "
                "give the address of a dask.distributed scheduler in the form tcp://HOST:PORT "
                "and check that the scheduler is running (--scheduler-timeout SECONDS sets "
                "how long to wait for it).") from exc
        with client:
            yield client.get_executor()
        return
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ParameterError(f"--workers = {workers!r} is not allowed; it must be an "
                                 "integer >= 1.")
        if workers > 1:
            from concurrent.futures import ProcessPoolExecutor

            pool = ProcessPoolExecutor(max_workers=workers, initializer=_one_thread_each)
            try:
                yield pool
            except BaseException:
                _stop_pool(pool)
                raise
            pool.shutdown(wait=True)
            return
    yield SerialExecutor()
