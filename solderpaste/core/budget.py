"""Refuse work that cannot fit, before it starts, with an estimate of what was asked.

A scene that asks for a packing of 10¹² particles must fail at once with the memory it would
need, not after an hour of swapping. Studies call :func:`check_memory` with their own
estimate (bytes per item, measured by the benchmarks) before any work.
"""

from __future__ import annotations

import os
from pathlib import Path

from solderpaste.core.errors import SceneError

__all__ = ["available_memory", "check_memory", "format_bytes"]


def available_memory() -> int | None:
    """The memory this process may use [byte]: the smaller of the machine's physical memory
    and a cgroup (container) limit; None where neither can be read."""
    limits = []
    try:
        limits.append(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        pass
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 2**60:  # "max" or a huge number: no limit
            limits.append(int(text))
    return min(limits) if limits else None


def format_bytes(n: float) -> str:
    """``n`` bytes in binary units: ``'1.5 GiB'``, ``'640 MiB'``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    raise AssertionError("unreachable")


def check_memory(what: str, needed: float, *, parameter: str, value: object,
                 advice: str, available: int | None = None) -> None:
    """Raise :class:`SceneError` when ``needed`` bytes exceed the memory available.

    Parameters
    ----------
    what : str
        What would be computed ("a packing of 1e+12 particles").
    needed : float [byte]
        The estimate of the peak memory it needs.
    parameter : str
        The scene parameter that sets the size, named in the message.
    value : object
        Its value, named in the message.
    advice : str
        What to do instead.
    available : int, optional [byte]
        The memory available; :func:`available_memory` when omitted.

    Examples
    --------
    >>> check_memory("a packing of 3000 particles", 2e6, parameter="n_particles",
    ...              value=3000, advice="ask for fewer particles", available=2**34)
    """
    available = available_memory() if available is None else available
    if available is None or needed <= available:
        return
    raise SceneError(
        f"parameter {parameter!r} = {value!r}: {what} needs about {format_bytes(needed)} of "
        f"memory, more than the {format_bytes(available)} this machine has; {advice}.")
