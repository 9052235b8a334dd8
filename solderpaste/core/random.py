"""The random-number policy: one scene seed, one independent stream per sweep point.

Every stochastic result derives from the scene's seed through :class:`numpy.random.SeedSequence`,
in one of two ways, the scene's ``seeding``:

- ``"keyed"`` (the default): a point's stream is made from its *key*, its coordinates on the
  study's swept dimensions (:func:`key_seed`): ``SeedSequence(entropy=seed,
  spawn_key=key_words(key))``. A point keeps its stream when the grid grows or is reordered,
  and equal coordinates with the same scene seed give the same stream in any run;
- ``"positional"``: point ``i`` of a sweep gets ``SeedSequence(seed).spawn(n)[i]``
  (:func:`point_seeds`), as every archive written before ``seeding`` was recorded did.

Either way a result does not depend on which executor ran the point, nor in what order.
"""

from __future__ import annotations

import hashlib
import json
import math
import numbers
from collections.abc import Sequence
from typing import Any

__all__ = ["DEFAULT_SEEDING", "KEY_VERSION", "SEEDINGS", "canonical_key", "generator",
           "key_seed", "key_words", "point_seeds", "words_of_text"]

#: The ways a scene's seed becomes per-point streams (the scene's ``seeding``).
SEEDINGS = ("keyed", "positional")
#: The seeding of a scene that names none.
DEFAULT_SEEDING = "keyed"
#: Written at the start of every canonical key: another canonical form would change it, and
#: so could never give a version-1 key's stream by accident.
KEY_VERSION = "solderpaste-key-v1"
#: The uint32 words of a key's stream (its SHA-256 digest, 256 bits, in full).
KEY_WORDS = 8


def point_seeds(seed: int, n: int):
    """The ``n`` positional child seed sequences of ``seed``, one per sweep point.

    Parameters
    ----------
    seed : int
        The scene's seed, in ``[0, 2**64)``.
    n : int
        The number of points (in grid order).

    Returns
    -------
    list of numpy.random.SeedSequence
        ``SeedSequence(seed).spawn(n)``: point ``i`` gets the spawn key ``(i,)``. This is the
        ``"positional"`` seeding; see :func:`key_seed` for the default.
    """
    import numpy as np

    return np.random.SeedSequence(seed).spawn(n)


def _canonical_value(value: Any) -> Any:
    """A coordinate value as plain JSON data that says exactly what it is."""
    if hasattr(value, "item") and not isinstance(value, (str, bytes)) \
            and getattr(value, "ndim", 0) == 0:
        value = value.item()  # a numpy scalar
    if value is None or isinstance(value, bool):
        return value
    if isinstance(value, str):
        return f"s:{value}"  # tagged as numbers are: the string "i:1" is not the number 1
    if isinstance(value, numbers.Integral):
        return f"i:{int(value)}"
    if isinstance(value, numbers.Real):
        x = float(value)
        # a value, not a type: 50 and 50.0 are one coordinate (and 0.0 and -0.0, as for a
        # sweep's repeats); any other float exactly, by its hexadecimal form
        if math.isfinite(x) and x.is_integer() and abs(x) < 2.0**63:
            return f"i:{int(x)}"
        return f"f:{x.hex()}"
    if isinstance(value, (list, tuple)):
        return [_canonical_value(v) for v in value]
    from solderpaste.core.errors import ParameterError

    raise ParameterError(f"a sweep point's key holds {value!r} ({type(value).__name__}); a key "
                         "value must be a number, a string, a bool, None or a list of them.")


def canonical_key(key: Sequence[tuple[str, Any]]) -> str:
    """The canonical text of a point's key, which :func:`key_words` hashes.

    Parameters
    ----------
    key : sequence of (str, value)
        The point's coordinates: ``(dimension name, value)`` pairs, in any order, each name
        once. A value is a number (an integral value, int or float, as its decimal integer,
        so ``50`` and ``50.0`` are one key; any other float exactly, by :meth:`float.hex`),
        a string (a model or powder by the label its Dataset coordinate shows), a bool,
        None, or a list of those.

    Returns
    -------
    str
        ``"solderpaste-key-v1|"`` followed by the JSON list of ``[name, value]`` pairs
        sorted by name (ASCII, no spaces), each value tagged with its kind (``"i:50"``,
        ``"f:0x1.999999999999ap-4"``, ``"s:normal"``; JSON's own ``true``, ``false``,
        ``null``).
    """
    from solderpaste.core.errors import ParameterError

    pairs = []
    for item in key:
        if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str)):
            raise ParameterError(f"a sweep point's key holds {item!r}; a key is a sequence of "
                                 "(dimension name, value) pairs.")
        pairs.append([item[0], _canonical_value(item[1])])
    pairs.sort(key=lambda pair: pair[0])
    names = [name for name, _ in pairs]
    for a, b in zip(names, names[1:]):
        if a == b:
            raise ParameterError(f"a sweep point's key names the dimension {a!r} twice "
                                 f"({_key_text(pairs)}); name each dimension once.")
    return _key_text(pairs)


def _key_text(pairs: list[list[Any]]) -> str:
    """The version tag and the JSON of already canonical, sorted ``[name, value]`` pairs."""
    return KEY_VERSION + "|" + json.dumps(pairs, ensure_ascii=True, separators=(",", ":"),
                                          allow_nan=False)


def key_words(key: Sequence[tuple[str, Any]]) -> tuple[int, ...]:
    """The spawn key of a point's keyed stream: its key's SHA-256 as 8 uint32 words.

    Parameters
    ----------
    key : sequence of (str, value)
        The point's coordinates (see :func:`canonical_key`).

    Returns
    -------
    tuple of int
        The digest of the UTF-8 :func:`canonical_key`, read as 8 little-endian unsigned 32-bit
        words, each in ``[0, 2**32)``. The same on every platform and Python version (no
        :func:`hash`, whose strings are salted per process).
    """
    return words_of_text(canonical_key(key))


def words_of_text(text: str) -> tuple[int, ...]:
    """:func:`key_words` of a key already made canonical (:func:`canonical_key`'s ``text``)."""
    digest = hashlib.sha256(text.encode("utf-8")).digest()
    return tuple(int.from_bytes(digest[4 * i:4 * i + 4], "little") for i in range(KEY_WORDS))


def key_seed(seed: int, key: Sequence[tuple[str, Any]]):
    """The ``"keyed"`` seed sequence of the sweep point with coordinates ``key``.

    Parameters
    ----------
    seed : int
        The scene's seed, in ``[0, 2**64)``.
    key : sequence of (str, value)
        The point's coordinates on the study's swept dimensions (see :func:`canonical_key`);
        ``()`` for a study of one point.

    Returns
    -------
    numpy.random.SeedSequence
        ``SeedSequence(entropy=seed, spawn_key=key_words(key))``. It depends on the scene's
        seed and the point's coordinates only: a point keeps its stream when other points are
        added to the grid before or after it, two points of one grid have distinct streams
        (their keys differ), and equal coordinates with the same seed give the same stream in
        any two runs (by design; give another seed for an independent run). A positional
        child has a spawn key of one word, so it never equals a keyed stream.

    Examples
    --------
    >>> from solderpaste.core.random import generator, key_seed
    >>> s = key_seed(7, (("n_particles", 100), ("seed", 0)))
    >>> len(s.spawn_key)
    8
    >>> float(generator(s).random()) == float(generator(
    ...     key_seed(7, (("seed", 0), ("n_particles", 100.0)))).random())
    True
    """
    import numpy as np

    return np.random.SeedSequence(entropy=seed, spawn_key=key_words(key))


def generator(seed_sequence):
    """A :class:`numpy.random.Generator` (PCG64) for one sweep point."""
    import numpy as np

    return np.random.Generator(np.random.PCG64(seed_sequence))
