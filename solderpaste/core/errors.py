"""The exception hierarchy of solderpaste.

Every error a user can cause is a :class:`SolderpasteError`; its message names the parameter,
the value given and what is allowed, and where it helps, what to do next.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "SolderpasteError",
    "ParameterError",
    "SceneError",
    "PluginError",
    "ArchiveError",
    "PluginWarning",
    "UndefinedStatisticWarning",
    "did_you_mean",
]


class SolderpasteError(Exception):
    """Base class of every error solderpaste raises on purpose."""


class ParameterError(SolderpasteError, ValueError):
    """A parameter value is outside what a model or study allows."""


class SceneError(ParameterError):
    """A scene (TOML file or dict) is malformed or names something that does not exist."""


class PluginError(SolderpasteError, LookupError):
    """A model, study or plugin cannot be found or loaded."""


class ArchiveError(SolderpasteError, OSError):
    """A file is not a readable solderpaste archive, or an archive operation failed."""


class PluginWarning(UserWarning):
    """A plugin failed to load or clashed with another; the others still work."""


class UndefinedStatisticWarning(UserWarning):
    """A statistic a study was asked for has no value for its inputs (say, a walled box too
    small for the core region the statistic is taken over) and is NaN in the Dataset. The
    studies give it once, from the process the results come together in, saying which
    statistics, in how many of their results, why, and what to change."""


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """Return ``" Did you mean 'x'?"`` for the closest of ``choices``, or ``""``."""
    close = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f" Did you mean {close[0]!r}?" if close else ""


def one_of(word: str, choices: Iterable[str]) -> str:
    """Describe the valid ``choices`` and suggest the closest one to ``word``."""
    choices = sorted(choices)
    listed = ", ".join(repr(c) for c in choices) if choices else "(none)"
    return f"valid ones are {listed}.{did_you_mean(word, choices)}"
