"""solderpaste — modelling solder paste for stencil printing.

Powders and their size distributions, random packing and paste microstructure, the viscosity
of dense suspensions, forces between neighbouring particles, and the vibrating-squeegee
printing stroke, after the thesis "Modelling and computer simulation of the behaviour of
solder paste in stencil printing".

The top level is deliberately light: ``import solderpaste`` imports neither numpy-heavy
libraries nor any model; :func:`registry` lists what is installed without importing
implementations, and :func:`load` imports one model on demand.
"""

from __future__ import annotations

from typing import Any

from solderpaste.core.errors import (
    ArchiveError,
    ParameterError,
    PluginError,
    PluginWarning,
    SceneError,
    SolderpasteError,
)

__version__ = "0.1.0"

__all__ = [
    "ArchiveError", "ParameterError", "PluginError", "PluginWarning", "SceneError",
    "SolderpasteError", "__version__", "fit", "load", "registry", "run",
]


def registry(kind: str | None = None):
    """What is installed: a list of entries with ``kind``, ``name``, ``summary``,
    ``distribution`` and ``version``. Imports no implementation module.

    Parameters
    ----------
    kind : str, optional
        One of ``"distribution"``, ``"relaxation"``, ``"viscosity"``, ``"motion"``,
        ``"flow-curve"``, ``"resistance"``, ``"study"``; all kinds when omitted.
    """
    from solderpaste.core.registry import get_registry

    return get_registry().entries(kind)


def load(kind: str, name: str, /, **params: Any):
    """An instance of the model ``name`` of family ``kind``, its parameters validated.

    Parameters
    ----------
    kind : str
        The family: one of the kinds :func:`registry` lists (``"viscosity"``,
        ``"distribution"``, ``"relaxation"``, ``"resistance"``, ``"motion"``, ...).
    name : str
        The model's registry name (kebab-case, e.g. ``"modified-n"``).
    **params
        The model's parameters, each in its declared SI unit or as a string with a unit
        (``speed="20 mm/s"``); ``solderpaste list`` shows them with their units.

    Examples
    --------
    >>> import solderpaste
    >>> model = solderpaste.load("viscosity", "modified-n", n=1.5)
    >>> round(model.relative_viscosity(0.5, 0.6), 2)
    77.36
    """
    from solderpaste.core.registry import get_registry

    return get_registry().load(kind, name, **params)


def run(scene, *, executor=None, progress: bool = False, archive=None, group=None,
        stream=None):
    """Run a scene (a TOML path, TOML text or dict) and return its ``xarray.Dataset``.

    Parameters
    ----------
    scene : str, os.PathLike, dict or Scene
        The scene: which study, which models, which parameters and outputs.
    executor : concurrent.futures.Executor, optional
        Where sweep points run; in-process when omitted.
    progress : bool
        Show a progress bar on sweeps (only when writing to a terminal).
    archive : str or os.PathLike, optional
        Also add the study to this netCDF archive; the Dataset's ``encoding["group"]`` names
        the group it went into.
    group : str, optional
        The group's name in ``archive`` (default: the study's name, numbered if taken).
    stream : bool, optional
        With ``archive``: write a long sweep's results into the archive as they come, so its
        memory stays bounded (default: for sweeps of 2000 points or more); the Dataset
        returned is then read lazily from the archive. See ``docs/archives.rst``.
    """
    from solderpaste.studies.runner import run_scene

    return run_scene(scene, executor=executor, progress=progress, archive=archive,
                     group=group, stream=stream)


def fit(model, phi, eta_r, *, free, phi_m=None):
    """Least-squares fit of a viscosity model to measured data; see
    :func:`solderpaste.viscosity.fit.fit`, which takes more options.

    Parameters
    ----------
    model : ViscosityModel or str
        The model, or its registry name (then with its default parameters).
    phi : array_like [1]
        Measured solid volume fractions.
    eta_r : array_like [1]
        Measured relative viscosities at ``phi``, all > 0.
    free : sequence of str
        Names of the parameters to fit (float parameters of ``model`` and/or ``"phi_m"``).
    phi_m : float [1], optional
        The maximum solid fraction: fixed when ``"phi_m"`` is not free, else the start.
    """
    from solderpaste.viscosity.fit import fit as _fit

    return _fit(model, phi, eta_r, free=free, phi_m=phi_m)
