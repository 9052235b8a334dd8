"""Dataset conventions: CF-1.11 attributes, units, provenance.

Every study's Dataset carries ``units`` and ``long_name`` on every variable and coordinate,
and global attributes ``Conventions``, ``title``, ``history``, ``source``, the study's name, its
full parameters (JSON), the plugins used with their versions, the seed and the seeding
(``solderpaste_seeding``: how the seed became each point's stream). Attribute values are
restricted to what netCDF stores (strings, numbers, numeric arrays), so a Dataset round-trips
through an archive unchanged.
"""

from __future__ import annotations

import datetime as _dt
import json
from collections.abc import Iterable, Mapping
from typing import Any

__all__ = [
    "CONVENTIONS", "PROVENANCE_PREFIX", "TIMING_VARIABLES", "finish_dataset",
    "provenance_attrs", "strip_timings",
]

CONVENTIONS = "CF-1.11"
PROVENANCE_PREFIX = "solderpaste_"
#: Data variables that measure cost, not results: excluded when comparing runs (as is any
#: variable named ``*wall_time``).
TIMING_VARIABLES = ("wall_time", "setup_time", "relaxation_time", "elapsed_time")
#: Global attributes that vary from run to run: the history, and any ``*wall_time``.
TIMING_ATTRIBUTES = ("history",)


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat().replace(
        "+00:00", "Z")


def to_json(value: Any) -> str:
    """JSON with stable key order; numpy scalars and tuples become plain numbers and lists."""

    def default(obj: Any) -> Any:
        if hasattr(obj, "tolist"):
            return obj.tolist()
        raise TypeError(f"{type(obj).__name__} is not JSON serialisable")

    return json.dumps(value, sort_keys=True, default=default)


def provenance_attrs(*, study: str, title: str, scene: Mapping[str, Any], seed: int,
                     plugins: Iterable[Any], seeding: str | None = None) -> dict[str, Any]:
    """The global attributes of a study's Dataset.

    ``seeding`` (``"keyed"`` or ``"positional"``, :mod:`solderpaste.core.random`) is recorded
    as ``solderpaste_seeding``; by default the scene's own (its ``seeding`` key, else the
    default for new scenes, ``"keyed"``).
    """
    from solderpaste import __version__
    from solderpaste.core.random import DEFAULT_SEEDING

    if seeding is None:
        seeding = scene.get("seeding", DEFAULT_SEEDING)

    used = {f"{e.kind}/{e.name}": {"distribution": e.distribution, "version": e.version}
            for e in plugins}
    return {
        "Conventions": CONVENTIONS,
        "title": title,
        "history": f"{_now()} solderpaste {__version__}: study {study}",
        "source": f"solderpaste {__version__}",
        "references": "Modelling and computer simulation of the behaviour of solder paste in "
                      "stencil printing (thesis); see the study's documentation",
        PROVENANCE_PREFIX + "study": study,
        PROVENANCE_PREFIX + "scene": to_json(dict(scene)),
        PROVENANCE_PREFIX + "plugins": to_json(used),
        PROVENANCE_PREFIX + "seed": int(seed),
        PROVENANCE_PREFIX + "seeding": str(seeding),
        PROVENANCE_PREFIX + "version": __version__,
    }


def _clean_attrs(attrs: dict[str, Any]) -> dict[str, Any]:
    out = {}
    for key, value in attrs.items():
        if value is None:
            continue
        if isinstance(value, bool):  # netCDF has no boolean attribute type
            value = int(value)
        elif isinstance(value, (dict, list, tuple)) and not _numeric_sequence(value):
            value = to_json(value)
        out[key] = value
    return out


def _numeric_sequence(value: Any) -> bool:
    return isinstance(value, (list, tuple)) and len(value) > 0 and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)


def finish_dataset(ds, attrs: Mapping[str, Any]):
    """Apply the conventions to ``ds``: global attributes, cleaned attribute values, and a
    check that every variable and coordinate has ``units`` (non-string ones) and ``long_name``.
    """
    ds.attrs = _clean_attrs({**ds.attrs, **attrs})
    for name, var in ds.variables.items():
        missing = [a for a in ("long_name",) if a not in var.attrs]
        if var.dtype.kind not in "OSU" and "units" not in var.attrs:
            missing.append("units")
        if missing:
            raise AssertionError(f"variable {name!r} lacks {missing}: every study must label "
                                 "its variables (a bug in the study, please report it)")
        var.attrs = _clean_attrs(dict(var.attrs))
    return ds


def strip_timings(ds):
    """``ds`` without what varies from run to run (timings, history): for comparing runs.

    Only data variables are dropped: a coordinate is never a timing (the squeegee's
    ``elapsed_time`` axis is a result)."""
    ds = ds.drop_vars([v for v in ds.data_vars
                       if v in TIMING_VARIABLES or str(v).endswith("wall_time")])
    ds.attrs = {k: v for k, v in ds.attrs.items()
                if k not in TIMING_ATTRIBUTES and not k.endswith("wall_time")}
    return ds
