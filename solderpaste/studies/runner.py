"""Running a scene: parse it, run its study, attach provenance."""

from __future__ import annotations

import os
from typing import Any

from solderpaste.core.dataset import finish_dataset, provenance_attrs
from solderpaste.core.errors import ParameterError
from solderpaste.core.registry import get_registry
from solderpaste.studies.scene import Scene, load_scene

__all__ = ["can_stream", "run_scene", "used_plugins"]


def used_plugins(scene: Scene) -> list[Any]:
    """Registry entries of the study and of every model the scene names."""
    reg = get_registry()
    entries = [reg.get("study", scene.study)]
    for kind, choices in scene.models.items():
        for choice in choices:
            entry = reg.get(kind, choice.name)
            if entry not in entries:
                entries.append(entry)
    return entries


def run_scene(source: Any, *, executor=None, progress: bool = False,
              archive: str | os.PathLike | None = None, group: str | None = None,
              stream: bool | None = None, lock_timeout: float = 600.0):
    """Run ``source`` (a path, TOML text, dict or :class:`Scene`); return its Dataset.

    Parameters
    ----------
    source : str, os.PathLike, dict or Scene
        The scene.
    executor : concurrent.futures.Executor, optional
        Where sweep points run; in-process when omitted.
    progress : bool
        Show a progress bar on sweeps.
    archive : str or os.PathLike, optional
        Also add the study to this archive (see :func:`solderpaste.io.save`). The Dataset's
        ``encoding["group"]`` names the group used.
    group : str, optional
        The group's name in ``archive`` (default: the study's name, numbered if taken).
    stream : bool, optional
        With ``archive``: ``True`` writes a streaming study's results into the archive as they
        come (:mod:`solderpaste.io.stream`), so a long sweep's memory stays bounded;
        ``False`` holds the Dataset in memory and saves it at the end; ``None`` (default)
        streams sweeps of at least
        :data:`~solderpaste.io.stream.STREAM_AUTO_POINTS` points. A study that cannot stream
        is always held in memory.
    lock_timeout : float [s]
        With ``archive``: how long to wait for another process writing the same archive
        (default 600 s; see :func:`solderpaste.io.save`).

    Returns
    -------
    xarray.Dataset
        In memory; or, when streamed, opened lazily from the archive (values are read when
        used).
    """
    from solderpaste.studies.sweep import SerialExecutor

    scene = load_scene(source)
    study_cls = get_registry().load_class("study", scene.study)
    executor = executor or SerialExecutor()
    if archive is None:
        if stream:
            raise ParameterError("stream = True needs an archive to stream into; give one.")
        ds = study_cls().run(scene, executor=executor, progress=progress)
        return finish_dataset(ds, _attrs(scene, study_cls))
    from solderpaste.io import save
    from solderpaste.io.stream import Spooled, StreamTarget

    target = StreamTarget(archive, group=group, stream=stream)
    target.prepare()  # a taken group or a foreign file is refused before any work
    try:
        if can_stream(study_cls):
            result = study_cls().run(scene, executor=executor, progress=progress, sink=target)
        else:
            result = study_cls().run(scene, executor=executor, progress=progress)
        if isinstance(result, Spooled):
            result.finish_dataset(_attrs(scene, study_cls))
            used = result.commit(archive, group=group, lock_timeout=lock_timeout)
            import xarray as xr

            ds = xr.open_dataset(archive, group=used, engine="netcdf4")
        else:
            ds = finish_dataset(result, _attrs(scene, study_cls))
            used = save(ds, archive, group=group, lock_timeout=lock_timeout)
    finally:
        target.discard()
    ds.encoding["group"] = used
    return ds


def can_stream(study_cls) -> bool:
    """Whether a study writes its results as they come when given a sink (``streams = True``
    and a ``sink`` keyword on its ``run``; see :mod:`solderpaste.io.stream`)."""
    return bool(getattr(study_cls, "streams", False))


def _attrs(scene: Scene, study_cls) -> dict[str, Any]:
    return provenance_attrs(study=scene.study, title=scene.title or study_cls.title or
                            study_cls.summary, scene=recorded_scene(scene), seed=scene.seed,
                            seeding=scene.seeding, plugins=used_plugins(scene))


def recorded_scene(scene: Scene) -> dict[str, Any]:
    """The scene a Dataset records (``solderpaste_scene``): its source, with the ``seed`` and
    ``seeding`` it ran with written in where the source would imply others (a Scene changed in
    code, ``dataclasses.replace(scene, seed=9)``), so that the record alone reproduces the run.
    A scene read from a file or a mapping records its source unchanged."""
    from solderpaste.core.random import DEFAULT_SEEDING

    source = dict(scene.source)
    if source.get("seed", 0) != scene.seed:
        source["seed"] = scene.seed
    if source.get("seeding", DEFAULT_SEEDING) != scene.seeding:
        source["seeding"] = scene.seeding
    return source
