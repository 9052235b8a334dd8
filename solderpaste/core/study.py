"""The ``Study`` interface: a scene's recipe that composes models and returns a Dataset.

A study declares what a scene may say to it — which model kinds it uses (``model_slots``),
which extra keys a model table may carry (``model_options``), its own parameters (with units
and ranges; those in ``sweepable`` may be lists or ``{start, stop, num}`` grids and become
dimensions), the variables it can output, the other names its Dataset uses
(``dataset_names``) and the figures it can draw — and implements :meth:`Study.run`. Scene
parsing, validation, seeding, executors and provenance are done once, outside the study.

A model parameter given as a list or grid becomes a dimension named after it, so before any
work the scene refuses a swept model parameter whose name the study's Dataset already uses
(an output, a swept parameter of the study, a name in ``dataset_names``), unless its slot says
``swept_dimensions=False``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from solderpaste.core.parameters import Parameter

if TYPE_CHECKING:  # pragma: no cover
    from concurrent.futures import Executor

    from solderpaste.studies.scene import Scene

__all__ = ["ModelSlot", "Output", "Study"]


@dataclass(frozen=True)
class ModelSlot:
    """A model kind a study uses: ``many`` models (a ``model`` dimension) or one.

    ``swept_dimensions``: whether a parameter of these models given as a list or grid becomes
    a Dataset dimension named after it (the scene's rule, and the default), so that its name
    may not be one the study's Dataset uses already. False for a slot whose study refuses
    sweeps, or spells each swept point out in a label instead.
    """

    kind: str
    many: bool = True
    required: bool = True
    default: tuple[Any, ...] = ()
    description: str = ""
    swept_dimensions: bool = True


@dataclass(frozen=True)
class Output:
    """A Dataset variable a study can produce."""

    name: str
    units: str
    long_name: str
    description: str = ""

    def attrs(self, **extra: Any) -> dict[str, Any]:
        """The variable's netCDF attributes: ``units``, ``long_name``, ``description`` (where
        there is one) and ``extra``."""
        attrs: dict[str, Any] = {"units": self.units, "long_name": self.long_name}
        if self.description:
            attrs["description"] = self.description
        attrs.update(extra)
        return attrs


class Study(ABC):
    """Base class of studies (registry kind ``study``)."""

    kind: ClassVar[str] = "study"
    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    title: ClassVar[str] = ""
    model_slots: ClassVar[tuple[ModelSlot, ...]] = ()
    model_options: ClassVar[tuple[Parameter, ...]] = ()
    parameters: ClassVar[tuple[Parameter, ...]] = ()
    sweepable: ClassVar[frozenset[str]] = frozenset()
    outputs: ClassVar[tuple[Output, ...]] = ()
    default_outputs: ClassVar[tuple[str, ...]] = ()
    #: The names the study's Dataset uses besides its outputs and its swept parameters: its
    #: own dimensions and coordinates (``model``, ``elapsed_time``, ...) and any other
    #: variable (``point_error``). A swept model parameter may take none of them.
    dataset_names: ClassVar[tuple[str, ...]] = ()
    #: Figures the study can draw from its Dataset: name -> "module:function(ds) -> Figure".
    plots: ClassVar[dict[str, str]] = {}

    @classmethod
    def output(cls, name: str) -> Output:
        """The declared :class:`Output` called ``name`` (a ``KeyError`` if none is)."""
        return {o.name: o for o in cls.outputs}[name]

    @classmethod
    def taken_names(cls) -> dict[str, str]:
        """Every name the study's Dataset may use, each with what it is there: a swept model
        parameter (a dimension named after it) may take none of them."""
        taken = {name: "a dimension or coordinate" for name in cls.dataset_names}
        taken.update({name: "a swept study parameter (a dimension)"
                      for name in cls.sweepable})
        taken.update({o.name: "an output variable" for o in cls.outputs})
        return taken

    @abstractmethod
    def run(self, scene: Scene, *, executor: Executor, progress: bool = False):
        """Compute the scene's outputs and return an ``xarray.Dataset`` (provenance is added
        by the runner)."""
