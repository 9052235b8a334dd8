"""netCDF-4 archives holding many studies as groups.

Writes are atomic: the archive is copied to a temporary file beside it, the new group is
written there and flushed to disk, and only then is the temporary file renamed over the
archive (``os.replace``). An interrupted or failed write leaves the old archive exactly as it
was. Files are CF-1.11: coordinates carry no ``_FillValue``, strings are stored as character
arrays (which every netCDF tool reads), every variable has ``units`` and ``long_name``.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from solderpaste.core.errors import ArchiveError

__all__ = ["ARCHIVE_VERSION", "StudyInfo", "add_group_from", "list_studies", "open_study", "save",
           "stored_scene"]

#: Schema version of the archive layout, stored in the root group.
ARCHIVE_VERSION = 1
_VERSION_ATTR = "solderpaste_archive_version"
_GROUP = re.compile(r"^[A-Za-z][A-Za-z0-9_.\-]{0,99}$")


@dataclass(frozen=True)
class StudyInfo:
    """What :func:`list_studies` reports of one group."""

    group: str
    study: str
    title: str
    history: str
    seed: int | None
    dims: dict[str, int]
    variables: tuple[str, ...]
    attrs: dict[str, Any]
    #: How the seed became each point's stream (``solderpaste_seeding``): ``"keyed"`` or
    #: ``"positional"``, which is what a study recorded before seeding was (its attribute
    #: absent); None for a group that records no seed.
    seeding: str | None = None


def _netcdf4():
    import netCDF4

    return netCDF4


def _check_archive(path: Path):
    """Open ``path`` read-only as a solderpaste archive, or raise :class:`ArchiveError`."""
    netCDF4 = _netcdf4()
    if path.is_dir():
        raise ArchiveError(f"{str(path)!r} is a folder, not an archive; name the archive file "
                           f"in it, such as {str(path / 'results.nc')!r}.")
    if not path.is_file():
        raise ArchiveError(f"archive {str(path)!r} does not exist.")
    try:
        nc = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise ArchiveError(f"{str(path)!r} is not a readable netCDF-4 file ({exc}); it may be "
                           "truncated or corrupted, or not netCDF at all.") from exc
    if _VERSION_ATTR not in nc.ncattrs():
        nc.close()
        raise ArchiveError(f"{str(path)!r} is a netCDF file but not a solderpaste archive (no "
                           f"{_VERSION_ATTR!r} attribute); open it with xarray or ncdump.")
    version = int(nc.getncattr(_VERSION_ATTR))
    if version > ARCHIVE_VERSION:
        nc.close()
        raise ArchiveError(f"{str(path)!r} is a solderpaste archive of schema version {version}, "
                           f"newer than this solderpaste reads ({ARCHIVE_VERSION}); upgrade "
                           "solderpaste.")
    return nc


def list_studies(path: str | os.PathLike) -> list[StudyInfo]:
    """The studies held in the archive at ``path``, in the order they were added."""
    path = Path(path)
    nc = _check_archive(path)
    try:
        out = []
        for name, grp in nc.groups.items():
            attrs = {k: grp.getncattr(k) for k in grp.ncattrs()}
            seed = attrs.get("solderpaste_seed")
            seeding = attrs.get("solderpaste_seeding", None if seed is None else "positional")
            out.append(StudyInfo(
                group=name, study=str(attrs.get("solderpaste_study", "?")),
                title=str(attrs.get("title", "")), history=str(attrs.get("history", "")),
                seed=None if seed is None else int(seed),
                dims={d: len(v) for d, v in grp.dimensions.items() if not d.startswith("string")},
                variables=tuple(grp.variables), attrs=attrs,
                seeding=None if seeding is None else str(seeding)))
        return out
    except (OSError, RuntimeError) as exc:
        raise ArchiveError(f"{str(path)!r} could not be read: {exc}") from exc
    finally:
        nc.close()


def stored_scene(path: str | os.PathLike, group: str) -> dict[str, Any]:
    """The scene that made study ``group`` of the archive at ``path``, ready to run again.

    It is the group's ``solderpaste_scene`` record, with ``seeding = "positional"`` filled in
    where the group records no ``solderpaste_seeding`` (an archive written before seeding was
    recorded: its points had positional streams), so that ``solderpaste.run(stored_scene(path,
    group))`` repeats the stored result, as ``solderpaste rerun`` does. Running the bare record
    of such an archive would give its points keyed streams, and other values.

    Parameters
    ----------
    path : str or os.PathLike
        The archive.
    group : str
        The study's group (:func:`list_studies` names them).

    Returns
    -------
    dict
        The scene, as :func:`solderpaste.run` takes it.

    Raises
    ------
    ArchiveError
        Where there is no such group, or it records no scene.
    """
    import json

    groups = {s.group: s for s in list_studies(path)}
    if group not in groups:
        raise ArchiveError(f"archive {str(path)!r} has no group {group!r}; its groups: "
                           f"{', '.join(groups) or 'none'}.")
    info = groups[group]
    text = info.attrs.get("solderpaste_scene")
    if text is None:
        raise ArchiveError(f"group {group!r} of {str(path)!r} records no scene "
                           "(solderpaste_scene attribute); it cannot be re-run.")
    scene = json.loads(text)
    if "solderpaste_seeding" not in info.attrs and "seeding" not in scene:
        scene["seeding"] = "positional"
    return scene


def open_study(path: str | os.PathLike, group: str | None = None):
    """Read one study back as an ``xarray.Dataset`` (loaded into memory, file closed).

    ``group`` may be omitted when the archive holds exactly one study.
    """
    import xarray as xr

    path = Path(path)
    groups = [s.group for s in list_studies(path)]
    if group is None:
        if len(groups) != 1:
            raise ArchiveError(f"{str(path)!r} holds {len(groups)} studies "
                               f"({', '.join(groups) or 'none'}); name one with group=...")
        group = groups[0]
    if group not in groups:
        from solderpaste.core.errors import one_of

        raise ArchiveError(f"{str(path)!r} has no group {group!r}; {one_of(group, groups)}")
    try:
        with xr.open_dataset(path, group=group, engine="netcdf4") as ds:
            return ds.load()
    except (OSError, ValueError, RuntimeError) as exc:
        raise ArchiveError(f"group {group!r} of {str(path)!r} could not be read: {exc}") from exc


def _encoding(ds) -> dict[str, dict[str, Any]]:
    enc: dict[str, dict[str, Any]] = {}
    for name, var in ds.variables.items():
        e: dict[str, Any] = {}
        if var.dtype.kind in "OUS":
            e["dtype"] = "S1"  # fixed-width characters: CF-checkable, readable everywhere
        elif name in ds.coords:
            e["_FillValue"] = None  # CF: coordinate variables carry no _FillValue
        else:
            e.update(zlib=True, complevel=4)
            if var.dtype.kind in "iub":
                e["_FillValue"] = None
        enc[name] = e
    return enc


def _new_group_name(existing: list[str], study: str) -> str:
    base = re.sub(r"[^A-Za-z0-9_.\-]", "-", study) or "study"
    if not base[0].isalpha():
        base = "study-" + base
    name, i = base, 2
    while name in existing:
        name, i = f"{base}-{i}", i + 1
    return name


@contextlib.contextmanager
def _writer_lock(path: Path, timeout: float):
    """An exclusive lock on the sidecar file ``.NAME.lock``: one writer at a time.

    The archive itself cannot carry the lock, since each write replaces it by a rename; the
    sidecar is never removed (removing a lock file races with the next writer taking it).
    """
    import fcntl
    import time

    lock_path = path.with_name(f".{path.name}.lock")
    try:
        fh = open(lock_path, "a+")
    except OSError as exc:
        raise _unwritable(path, exc) from exc
    with fh:
        deadline = time.monotonic() + timeout
        while True:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    raise ArchiveError(
                        f"{str(path)!r} is being written by another process (lock "
                        f"{str(lock_path)!r} held for over {timeout:g} s); try again when it "
                        "has finished.") from None
                time.sleep(0.02)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def _unwritable(path: Path, exc: OSError) -> ArchiveError:
    return ArchiveError(f"cannot write {str(path)!r}: the folder {str(path.parent)!r} cannot be "
                        f"written into ({exc.strerror or exc}); choose a writable folder for "
                        "the archive.")


def check_writable(path: str | os.PathLike) -> None:
    """Refuse, before any work, an archive path that cannot be written: a folder itself, a
    folder that does not exist, or one this process cannot create files in.

    Creates the writer lock's sidecar ``.NAME.lock`` (which every write creates anyway and
    never removes): whether a file can be made there is only known by making one (a root
    process passes every ``os.access`` test, even on ``/proc``).

    Raises
    ------
    ArchiveError
        Naming the path, what is wrong and what to do.
    """
    path = Path(path)
    if path.is_dir():
        raise ArchiveError(f"cannot write {str(path)!r}: it is a folder, not an archive file; "
                           f"name a file in it, such as -o {str(path / 'results.nc')!r}.")
    if not path.parent.is_dir():
        raise ArchiveError(f"cannot write {str(path)!r}: folder {str(path.parent)!r} does not "
                           "exist.")
    try:
        with open(path.with_name(f".{path.name}.lock"), "a+"):
            pass
    except OSError as exc:
        raise _unwritable(path, exc) from exc


def _tmp_path(path: Path, pid: int) -> Path:
    # Named for host and process, as the spools are (solderpaste.io.stream), so a writer on
    # one node of a cluster sharing the folder never takes another node's file for stale.
    from solderpaste.io.stream import _host

    return path.with_name(f".{path.name}.{_host()}.{pid}.tmp")


def _remove_stale_tmps(path: Path) -> None:
    """Remove temporary files left beside ``path`` by writers on this host that are gone (one
    killed by SIGKILL mid-write cannot remove its own); call with the writer lock held."""
    from solderpaste.io.stream import _alive, _host

    prefix = f".{path.name}.{_host()}."
    for other in path.parent.iterdir():
        name = other.name
        if not (name.startswith(prefix) and name.endswith(".tmp")):
            continue
        pid = name[len(prefix):-len(".tmp")]
        if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)):
            other.unlink(missing_ok=True)


def save(ds, path: str | os.PathLike, *, group: str | None = None,
         lock_timeout: float = 600.0) -> str:
    """Add ``ds`` to the archive at ``path`` as a new group (creating the archive if needed).

    Parameters
    ----------
    ds : xarray.Dataset
        A study's Dataset (attributes as produced by :func:`solderpaste.run`).
    path : str or os.PathLike
        The archive file (``.nc``).
    group : str, optional
        The group's name; by default the study's name, numbered if already taken.

    lock_timeout : float [s]
        How long to wait for another process writing the same archive.

    Returns
    -------
    str
        The group name used.

    Notes
    -----
    Writers take an exclusive lock (a ``.NAME.lock`` file beside the archive), so processes
    adding studies to one archive at once each get their study in, one after the other;
    readers need no lock, since the archive is only ever replaced whole.
    """
    path = Path(path)
    check_writable(path)
    with _writer_lock(path, lock_timeout):
        return _save_locked(ds, path, group)


def _save_locked(ds, path: Path, group: str | None) -> str:
    def write(tmp: Path, name: str, new_file: bool) -> None:
        if new_file:
            _new_archive(tmp).close()
        ds.to_netcdf(tmp, mode="a", group=name, engine="netcdf4", encoding=_encoding(ds))

    return _add_group_locked(path, group, str(ds.attrs.get("solderpaste_study", "study")), write)


def _new_archive(tmp: Path):
    """A new, empty archive at ``tmp`` (open netCDF4 Dataset) with the global attributes."""
    nc = _netcdf4().Dataset(tmp, "w", format="NETCDF4")
    nc.setncatts({
        "Conventions": "CF-1.11",
        "title": "solderpaste archive",
        "source": _source(),
        "history": f"{_now()} created by {_source()}",
        _VERSION_ATTR: ARCHIVE_VERSION,
    })
    return nc


def _add_group_locked(path: Path, group: str | None, study: str, write) -> str:
    """Add a group to the archive, the writer lock held: check the name, copy the archive to a
    temporary file (or start a new one), ``write(tmp, group, new_file)`` the group there, flush
    it to disk and rename it over the archive. On any failure the archive is unchanged."""
    exists = path.exists()
    existing = [s.group for s in list_studies(path)] if exists else []
    if group is None:
        group = _new_group_name(existing, study)
    elif not _GROUP.match(group):
        raise ArchiveError(f"group name {group!r} is not allowed; use letters, digits, '_', '-' "
                           "or '.', starting with a letter (at most 100 characters).")
    if group in existing:
        raise ArchiveError(f"{str(path)!r} already holds a group {group!r}; choose another "
                           "name with --group, or leave it out to number it.")
    _remove_stale_tmps(path)
    tmp = _tmp_path(path, os.getpid())
    try:
        if exists:
            shutil.copy2(path, tmp)
        write(tmp, group, not exists)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, (OSError, ValueError, TypeError, RuntimeError)) and \
                not isinstance(exc, ArchiveError):
            raise ArchiveError(f"could not add group {group!r} to {str(path)!r}: {exc}; the "
                               "archive is unchanged.") from exc
        raise
    return group


def add_group_from(source: str | os.PathLike, path: str | os.PathLike, *,
                   group: str | None = None, study: str = "study",
                   lock_timeout: float = 600.0) -> str:
    """Add the root group of the netCDF-4 file ``source`` to the archive at ``path``.

    What a streamed study (:mod:`solderpaste.io.stream`) uses at its end: the same guarantees
    as :func:`save` — under the writer lock, the archive is copied to a temporary file, the
    group is added there and flushed to disk, and only then renamed over the archive — but the
    group is copied from ``source`` variable by variable in slabs (each variable keeps its
    compression, chunking and fill value), so no more than a slab is ever in memory.

    Parameters
    ----------
    source : str or os.PathLike
        A netCDF-4 file whose root group (dimensions, variables, attributes) is the study.
    path : str or os.PathLike
        The archive file (created if missing).
    group : str, optional
        The group's name; by default ``study``, numbered if already taken.
    study : str
        The study's name, for the default group name.
    lock_timeout : float [s]
        How long to wait for another process writing the same archive.

    Returns
    -------
    str
        The group name used.
    """
    path = Path(path)
    check_writable(path)
    with _writer_lock(path, lock_timeout):
        return _add_group_from_locked(Path(source), path, group, study)


def _add_group_from_locked(source: Path, path: Path, group: str | None, study: str) -> str:
    netCDF4 = _netcdf4()

    def write(tmp: Path, name: str, new_file: bool) -> None:
        dst = _new_archive(tmp) if new_file else netCDF4.Dataset(tmp, "a")
        try:
            with netCDF4.Dataset(source, "r") as src:
                _copy_group(src, dst.createGroup(name))
        finally:
            dst.close()

    return _add_group_locked(path, group, study, write)


def _slabs(shape: tuple[int, ...], itemsize: int, chunking) -> list[tuple[Any, ...]]:
    """Keys of slabs of at most about :data:`COPY_SLAB_BYTES` covering ``shape``: whole trailing
    axes, one axis cut (on chunk boundaries where chunked), single indices before it."""
    import itertools

    if not shape:
        return [()]
    if not all(shape):
        return []
    budget = max(1, COPY_SLAB_BYTES // max(1, itemsize))
    k = len(shape) - 1
    inner = 1
    while k > 0 and inner * shape[k] <= budget:
        inner *= shape[k]
        k -= 1
    step = max(1, budget // inner)
    if isinstance(chunking, (list, tuple)) and step >= chunking[k]:
        step -= step % chunking[k]
    if step >= shape[k]:
        step = shape[k]
    keys = []
    for outer in itertools.product(*(range(n) for n in shape[:k])):
        for a in range(0, shape[k], step):
            keys.append((*outer, slice(a, min(a + step, shape[k]))))
    return keys


#: Largest slab copied at once by :func:`add_group_from` [bytes].
COPY_SLAB_BYTES = 4 << 20
#: Chunk cache of each variable while it is copied [bytes].
COPY_CACHE_BYTES = 4 << 20


def _copy_group(src, dst) -> None:
    """Copy dimensions, variables (raw values, same storage settings) and attributes."""
    for ds in (src, dst):
        ds.set_auto_maskandscale(False)
        ds.set_auto_chartostring(False)
    for name, dim in src.dimensions.items():
        dst.createDimension(name, None if dim.isunlimited() else len(dim))
    for name, var in src.variables.items():
        attrs = {k: var.getncattr(k) for k in var.ncattrs()}
        fill = attrs.pop("_FillValue", None)
        filters = var.filters() or {}
        chunking = var.chunking()
        kwargs: dict[str, Any] = {}
        if chunking == "contiguous":
            kwargs["contiguous"] = True
        elif chunking:
            kwargs["chunksizes"] = list(chunking)
        out = dst.createVariable(name, var.datatype, var.dimensions,
                                 zlib=bool(filters.get("zlib")),
                                 complevel=int(filters.get("complevel") or 4),
                                 shuffle=bool(filters.get("shuffle")),
                                 fletcher32=bool(filters.get("fletcher32")),
                                 fill_value=fill, **kwargs)
        out.setncatts(attrs)
        out.set_auto_maskandscale(False)
        out.set_auto_chartostring(False)
        if chunking not in (None, "contiguous"):
            # netCDF's default cache (64 MiB a variable) would hold most of a long sweep's
            # variable; a slab needs a few chunks at a time.
            for v in (var, out):
                v.set_var_chunk_cache(size=COPY_CACHE_BYTES, nelems=61, preemption=1.0)
        shape = var.shape
        if not shape:
            out[...] = var[...]
            continue
        if not all(shape):
            continue
        for key in _slabs(shape, getattr(var.dtype, "itemsize", 8), chunking):
            out[key] = var[key]
    dst.setncatts({k: src.getncattr(k) for k in src.ncattrs()})


def _source() -> str:
    from solderpaste import __version__

    return f"solderpaste {__version__}"


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat().replace(
        "+00:00", "Z")
