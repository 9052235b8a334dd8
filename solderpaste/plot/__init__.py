"""Figures drawn from Datasets alone, so every figure can be redrawn from an archive.

matplotlib is imported only here and only when a figure is asked for.

A figure reads some of its study's output variables. :data:`PLOT_VARIABLES` says which, for
every built-in figure, so a request for a figure whose variables a scene does not compute is
refused, naming the figure and the variables to add to ``[outputs] variables``, instead of
failing in matplotlib or writing an empty picture: :func:`check_plot_requests` does it for a
scene before any work, :func:`draw` for a Dataset. A figure that comes out empty all the same
(a plugin's, or one whose values are all NaN) is drawn with an :class:`EmptyFigureWarning`.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = ["EmptyFigureWarning", "PLOT_DIMENSIONS", "PLOT_VARIABLES", "check_plot_requests",
           "draw",
           "missing_plot_variables", "plot_variables", "save_figures"]


class EmptyFigureWarning(UserWarning):
    """A figure has nothing to show: drawn with no line, marker, bar or image on it, or left
    out by :func:`save_figures` because the Dataset lacks the variables it draws."""


def _one_of(*names: str, also: tuple[str, ...] = ()) -> tuple[tuple[str, ...], ...]:
    """Alternatives "``also`` and at least one of ``names``"."""
    return tuple((*also, name) for name in names)


def _all_of(*names: str) -> tuple[tuple[str, ...], ...]:
    return (tuple(names),)


_FORCE_RATIOS = ("force_ratio_along", "force_ratio_across")
_PAIR_FORCES = ("force_along_equal", "force_along_unequal", "force_across_equal",
                "force_across_unequal")

#: The Dataset variables each built-in figure draws, by its target ``"module:function"``:
#: alternatives, each a tuple of variables that together let the figure draw something; the
#: figure can be drawn when every variable of at least one alternative is in the Dataset.
#: Coordinates are not listed (a study always writes them), nor the variables a study writes
#: whatever the scene asks for (``measured_shear_stress`` of ``flow-curve-fit``).
PLOT_VARIABLES: dict[str, tuple[tuple[str, ...], ...]] = {
    # distributions
    "solderpaste.plot.distributions:plot_size_density": _one_of(
        "probability_density", "expected_bin_density", "sample_density", "component_density"),
    "solderpaste.plot.distributions:plot_size_cumulative": _one_of(
        "cumulative_probability", "quantile_radius"),
    "solderpaste.plot.distributions_quality:plot_distribution_work_precision": (
        ("moment_relative_error", "moment_wall_time"),
        ("quantile_relative_error", "quantile_wall_time"),
        ("ks_distance", "sampling_wall_time")),
    # hydrodynamics
    "solderpaste.plot.hydrodynamics:plot_lubrication_accuracy": _one_of(
        "squeeze_relative_error", "shear_relative_error"),
    "solderpaste.plot.hydrodynamics:plot_resistance_work_precision": _all_of(
        "max_relative_error", "wall_time"),
    "solderpaste.plot.hydrodynamics:plot_force_ratio": (_FORCE_RATIOS, _PAIR_FORCES),
    "solderpaste.plot.hydrodynamics:plot_pair_forces": (_PAIR_FORCES, _FORCE_RATIOS),
    "solderpaste.plot.hydrodynamics:plot_wall_resistance": _one_of(
        "parallel_resistance", "normal_resistance"),
    "solderpaste.plot.hydrodynamics:plot_force_balance": _one_of(
        "lubrication_force_along", "lubrication_force_across", "electrostatic_force",
        "stokes_drag"),
    "solderpaste.plot.hydrodynamics:plot_three_particle": _one_of("force_over_even", "force"),
    # microstructure
    "solderpaste.plot.microstructure:plot_paste_cross_section": _all_of(
        "radius", "centre", "box"),
    "solderpaste.plot.microstructure:plot_neighbours": _all_of(
        "mean_neighbour_number", "mean_gap", "radius_relative_std"),
    "solderpaste.plot.microstructure:plot_gap_distribution": _all_of("gap_density"),
    "solderpaste.plot.microstructure:plot_rdf": _all_of("rdf"),
    "solderpaste.plot.microstructure:plot_powder_viscosity": _all_of("relative_viscosity"),
    "solderpaste.plot.microstructure:plot_powder_ratios": _all_of("viscosity_ratio"),
    "solderpaste.plot.microstructure:plot_design_sizes": _all_of("size_density"),
    "solderpaste.plot.microstructure:plot_design_map": _all_of("design_viscosity"),
    # packing
    "solderpaste.plot.packing:plot_cross_section": _all_of("radius", "centre", "box"),
    "solderpaste.plot.packing:plot_contact_histogram": _all_of("contact_frequency"),
    "solderpaste.plot.packing:plot_radius_by_contacts": _all_of("mean_radius_by_contacts"),
    "solderpaste.plot.packing:plot_history": _all_of("mean_relative_overlap"),
    "solderpaste.plot.packing:plot_wall_density": _all_of("wall_density"),
    "solderpaste.plot.packing:plot_sweep_density": _all_of("packing_density"),
    "solderpaste.plot.packing:plot_sweep_contact_number": _all_of("contact_number"),
    "solderpaste.plot.packing:plot_density_vs_number": _all_of("packing_density"),
    "solderpaste.plot.packing:plot_sweep_contact_histogram": _all_of("contact_frequency"),
    "solderpaste.plot.packing:plot_convergence": _all_of(
        "density_tolerance_error", "density_reference_uncertainty", "wall_time"),
    "solderpaste.plot.packing:plot_convergence_vs_number": _all_of("packing_density"),
    "solderpaste.plot.gamba:plot_work_precision": (
        ("gauss_legendre_error", "gauss_legendre_wall_time"),
        ("quadpack_error", "quadpack_wall_time"), ("genz_malik_error", "genz_malik_wall_time")),
    # pair forces
    "solderpaste.plot.pair_forces:plot_forces_by_class": _all_of(
        "class_mean_force_along", "class_mean_force_across"),
    "solderpaste.plot.pair_forces:plot_gap_distribution": _all_of("scaled_gap"),
    # relaxation comparison
    "solderpaste.plot.relaxation_comparison:plot_comparison": _all_of(
        "packing_density", "wall_time"),
    "solderpaste.plot.relaxation_comparison:plot_error_vs_time": _all_of(
        "density_tolerance_error", "density_reference_uncertainty", "wall_time"),
    # rheology
    "solderpaste.plot.rheology:plot_oscillatory_moduli": _one_of(
        "storage_modulus", "loss_modulus", "complex_viscosity_modulus", "dynamic_viscosity",
        "out_of_phase_viscosity", "quoted_complex_viscosity_modulus"),
    "solderpaste.plot.rheology:plot_phase_shift": _all_of("phase_shift"),
    "solderpaste.plot.rheology:plot_superposed_mean_stress": _one_of(
        "steady_stress", "mean_stress"),
    "solderpaste.plot.rheology:plot_superposed_stress_ratio": _all_of("stress_ratio"),
    "solderpaste.plot.rheology:plot_superposed_work_precision": (
        ("gauss_legendre_error", "gauss_legendre_wall_time"), ("quad_error", "quad_wall_time")),
    "solderpaste.plot.rheology:plot_flow_curve_fit": _all_of("fitted_shear_stress"),
    # squeegee
    "solderpaste.plot.squeegee:plot_stroke_displacement": _one_of(
        "displacement", "paste_displacement"),
    "solderpaste.plot.squeegee:plot_stroke_velocity": _one_of("velocity", "paste_velocity"),
    "solderpaste.plot.squeegee:plot_levelling_counts": _one_of(
        "forward_count", "backward_count", "levelling_count"),
    "solderpaste.plot.squeegee:plot_levelling_condition": _one_of(
        "strokes_per_position_exact", "strokes_per_position_thesis", "fewest_backward_count",
        "most_backward_count", "mean_backward_count"),
    "solderpaste.plot.squeegee:plot_process_window": _all_of("window_class"),
    "solderpaste.plot.squeegee:plot_event_accuracy": _one_of(
        "count_error", "separation_count_error", "separation_time_error", "contact_time_error",
        also=("wall_time",)),
    "solderpaste.plot.squeegee:plot_paste_roll_forces": _one_of(
        "squeegee_pressure_factor", "screen_pressure_factor", "resistance_ratio"),
    # viscosity
    "solderpaste.plot.viscosity:plot_viscosity_curves": _one_of(
        "relative_viscosity", "log_relative_viscosity"),
    "solderpaste.plot.viscosity:plot_viscosity_ratio": _all_of("viscosity_ratio"),
    "solderpaste.plot.viscosity:plot_work_precision": _all_of("max_relative_error",
                                                              "wall_time"),
}


#: The dimensions a built-in figure draws along, by its target ``"module:function"``, where
#: a Dataset lacking one (a selection such as ``ds.isel(seed=0)`` drops it) cannot be drawn:
#: :func:`draw` refuses it, naming the dimension. Figures not listed are not checked.
PLOT_DIMENSIONS: dict[str, tuple[str, ...]] = {
    "solderpaste.plot.microstructure:plot_neighbours": (
        "distribution", "seed", "neighbour_threshold"),
    "solderpaste.plot.microstructure:plot_powder_viscosity": ("model", "distribution", "phi"),
    "solderpaste.plot.microstructure:plot_powder_ratios": (
        "model", "compare_phi", "numerator", "denominator"),
    "solderpaste.plot.microstructure:plot_design_map": ("size_ratio", "large_fraction"),
    "solderpaste.plot.viscosity:plot_viscosity_curves": ("model", "phi"),
    "solderpaste.plot.viscosity:plot_viscosity_ratio": (
        "model", "phi", "powder", "numerator", "denominator"),
    "solderpaste.plot.viscosity:plot_work_precision": ("n",),
}


def _study(ds_or_name: Any) -> type:
    from solderpaste.core.errors import ParameterError
    from solderpaste.core.registry import get_registry

    if isinstance(ds_or_name, str):
        name = ds_or_name
    else:
        name = getattr(ds_or_name, "attrs", {}).get("solderpaste_study")
        if name is None:
            raise ParameterError(
                "the Dataset has no 'solderpaste_study' attribute: it is not a Dataset a "
                "solderpaste study wrote (or the attribute was lost); draw the Dataset "
                "solderpaste.run returned or one read with solderpaste.io.open_study.")
    return get_registry().load_class("study", str(name))


def _figure_name(study: type, name: str | None) -> str:
    from solderpaste.core.errors import ParameterError, one_of

    if not study.plots:
        raise ParameterError(f"study {study.name!r} draws no figures.")
    name = name or next(iter(study.plots))
    if name not in study.plots:
        raise ParameterError(f"study {study.name!r} draws no figure {name!r}; "
                             f"{one_of(name, study.plots)}")
    return name


def plot_variables(study: type | str, name: str) -> tuple[tuple[str, ...], ...] | None:
    """The variables figure ``name`` of ``study`` draws, as :data:`PLOT_VARIABLES` gives them
    (alternatives of variables needed together); ``None`` for a figure it does not know (a
    plugin's)."""
    study = _study(study) if isinstance(study, str) else study
    return PLOT_VARIABLES.get(study.plots[_figure_name(study, name)])


def _quoted(names: Iterable[str], last: str = "and") -> str:
    names = [repr(n) for n in names]
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} {last} {names[-1]}"


def _needs_text(alternatives: tuple[tuple[str, ...], ...]) -> str:
    """``'a' and one of 'b' or 'c'``: the alternatives in words, their common part first."""
    common = [n for n in alternatives[0] if all(n in alt for alt in alternatives)]
    rest = [tuple(n for n in alt if n not in common) for alt in alternatives]
    rest = [alt for alt in rest if alt]
    parts = [_quoted(common)] if common else []
    if len(rest) == 1:
        parts.append(_quoted(rest[0]))
    elif rest and all(len(alt) == 1 for alt in rest):
        parts.append("one of " + _quoted([alt[0] for alt in rest], "or"))
    elif rest:
        parts.append(", or ".join(_quoted(alt) for alt in rest))
    return " and ".join(parts)


def missing_plot_variables(study: type | str, name: str,
                           present: Iterable[str]) -> tuple[str, ...] | None:
    """The variables figure ``name`` of ``study`` needs and ``present`` lacks, or ``None``
    where the figure can be drawn (or is not known to :data:`PLOT_VARIABLES`).

    Where no alternative is complete, the variables of every alternative that are not present
    are returned, in the order :data:`PLOT_VARIABLES` gives them.
    """
    alternatives = plot_variables(study, name)
    present = set(present)
    if alternatives is None or any(set(alt) <= present for alt in alternatives):
        return None
    return tuple(dict.fromkeys(n for alt in alternatives for n in alt if n not in present))


def _refusal(study: type, name: str, present: Iterable[str], has: str,
             verb: str = "cannot draw") -> str:
    """Why figure ``name`` cannot be drawn from the variables ``present``, and what to add."""
    alternatives = plot_variables(study, name)
    present = set(present)
    missing = missing_plot_variables(study, name, present)
    to_add = tuple(tuple(n for n in alt if n not in present) for alt in alternatives)
    return (f"study {study.name!r} {verb} figure {name!r}: {has} lacks {_quoted(missing)}; "
            f"add {_needs_text(to_add)} to [outputs] variables of the scene and run it again, "
            f"or do not ask for figure {name!r}.")


def check_plot_requests(study: type | str, variables: Iterable[str], plots: Iterable[str], *,
                        where: str = "scene") -> None:
    """Refuse, before any work, figures ``plots`` the outputs ``variables`` cannot draw.

    Raises :class:`~solderpaste.core.errors.SceneError` naming the figure, the variables it
    draws and those ``variables`` lacks. A variable that many studies write whether asked
    for or not (a timing such as ``wall_time``; one that is not an output the study offers)
    is taken as present, since the study does not declare which it writes unasked:
    :func:`draw` checks the Dataset itself.
    """
    from solderpaste.core.dataset import TIMING_VARIABLES
    from solderpaste.core.errors import SceneError

    study = _study(study) if isinstance(study, str) else study
    offered = {o.name for o in study.outputs}
    for name in plots:
        alternatives = plot_variables(study, name) or ()
        named = {n for alt in alternatives for n in alt}
        given = set(variables) | {n for n in named
                                  if n not in offered or n in TIMING_VARIABLES}
        if missing_plot_variables(study, name, given):
            raise SceneError(f"{where}: " + _refusal(study, name, given, "outputs.variables"))


_NO_VARIABLE = re.compile(r"No variable named '([^']+)'")


def _drew_nothing(fig) -> bool:
    """Whether no axes of ``fig`` holds a line, marker, bar, image or mesh with a finite
    value (text alone, such as a 'not computed' note, is nothing)."""
    import numpy as np

    for ax in fig.axes:
        for line in ax.lines:
            xy = np.asarray(line.get_xydata(), dtype=float)
            if xy.size and np.isfinite(xy).all(axis=-1).any():
                return False
        for patch in ax.patches:
            if np.isfinite(patch.get_extents().bounds).all() and patch.get_visible():
                return False
        if ax.images or ax.collections:
            for artist in [*ax.images, *ax.collections]:
                data = artist.get_array()
                if data is None or np.isfinite(np.ma.filled(np.asarray(data, dtype=float),
                                                            np.nan)).any():
                    return False
    return True


def _dimension_refusal(study: type, name: str, ds) -> str | None:
    """Why figure ``name`` cannot be drawn from ``ds`` for its dimensions: one it draws along
    (:data:`PLOT_DIMENSIONS`) is missing, or one of the variables it draws is empty; ``None``
    where the dimensions are fine."""
    target = study.plots[name]
    needed = PLOT_DIMENSIONS.get(target, ())
    lacking = [d for d in needed if d not in ds.dims]
    if lacking:
        return (f"study {study.name!r} cannot draw figure {name!r}: the Dataset lacks the "
                f"dimension{'s' if len(lacking) > 1 else ''} {_quoted(lacking)} (the figure "
                f"draws along {_quoted(needed)}); draw the Dataset the study wrote, not a "
                f"selection of one value (ds.isel({lacking[0]}=0) drops the dimension, "
                f"ds.isel({lacking[0]}=[0]) keeps it).")
    drawn = {n for alt in (PLOT_VARIABLES.get(target) or ()) for n in alt if n in ds}
    empty = sorted({d for n in drawn for d in ds[n].dims if ds.sizes[d] == 0})
    if empty:
        return (f"study {study.name!r} cannot draw figure {name!r}: the Dataset's "
                f"dimension{'s' if len(empty) > 1 else ''} {_quoted(empty)} "
                f"{'are' if len(empty) > 1 else 'is'} empty (no values); run the scene with "
                f"at least one value of {_quoted(empty, 'and')}, or do not select them all "
                "away.")
    return None


#: numpy's warnings about reductions over NaN or empty data, which a figure of all-NaN values
#: would otherwise leak: such a figure is reported once by :class:`EmptyFigureWarning`.
_REDUCTION_WARNINGS = (r"All-NaN (slice|axis) encountered", r"Mean of empty slice",
                       r"Degrees of freedom <= 0", r"invalid value encountered in")


def draw(ds, name: str | None = None):
    """Draw the study figure ``name`` (default: the study's first) from ``ds``; a Figure.

    Raises :class:`~solderpaste.core.errors.ParameterError` naming the figure, the study and
    the variables to add to ``[outputs] variables`` where ``ds`` lacks what the figure draws,
    where ``ds`` has no ``solderpaste_study`` attribute (not a study's Dataset), where it
    lacks a dimension the figure draws along (:data:`PLOT_DIMENSIONS`) or where one of the
    variables the figure draws is empty; numpy's warnings about all-NaN or empty reductions
    are silenced; warns with :class:`EmptyFigureWarning` where the figure comes out empty all
    the same.
    """
    import warnings

    from solderpaste.core.errors import ParameterError
    from solderpaste.core.registry import _import_object

    study = _study(ds)
    name = _figure_name(study, name)
    if missing_plot_variables(study, name, ds.variables):
        raise ParameterError(_refusal(study, name, ds.variables, "the Dataset"))
    refusal = _dimension_refusal(study, name, ds)
    if refusal:
        raise ParameterError(refusal)
    import matplotlib.pyplot as plt

    before = set(plt.get_fignums())
    try:
        with warnings.catch_warnings():
            for message in _REDUCTION_WARNINGS:
                warnings.filterwarnings("ignore", message=message, category=RuntimeWarning)
            fig = _import_object(study.plots[name])(ds)
    except KeyError as exc:  # a figure PLOT_VARIABLES does not know reads what is not there
        for number in set(plt.get_fignums()) - before:
            plt.close(number)
        found = _NO_VARIABLE.search(str(exc.args[0])) if exc.args else None
        variable = found.group(1) if found else exc.args[0] if exc.args else None
        if not isinstance(variable, str) or variable in ds.variables:
            raise
        raise ParameterError(
            f"study {study.name!r} cannot draw figure {name!r}: it reads the variable "
            f"{variable!r}, which the Dataset lacks; add {variable!r} to [outputs] variables "
            f"of the scene and run it again, or do not ask for figure {name!r}.") from exc
    if _drew_nothing(fig):
        lacking = [o.name for o in study.outputs if o.name not in ds.variables]
        warnings.warn(
            f"figure {name!r} of study {study.name!r} has nothing drawn on it: the values it "
            "draws are NaN (or not positive, on a log axis), or the Dataset lacks them"
            + (f" (it lacks {_quoted(lacking)}: add those the figure draws to [outputs] "
               "variables)" if lacking else "") + ".",
            EmptyFigureWarning, stacklevel=2)
    return fig


def save_figures(ds, folder: str | Path, names: Any = None, *, stem: str | None = None) -> list[Path]:
    """Draw figures of ``ds`` and write them as PNG files into ``folder``; return the paths.

    ``names`` (default: every figure of the study) are checked before any is drawn: a figure
    named in ``names`` that ``ds`` cannot draw is refused (:func:`draw`), and nothing is
    written; without ``names``, such a figure is left out with an :class:`EmptyFigureWarning`
    naming the variables it needs, and the others are written.
    """
    import warnings

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from solderpaste.core.errors import ParameterError

    study = _study(ds)
    folder = Path(folder)
    stem = stem or study.name
    wanted = [_figure_name(study, n) for n in names] if names else list(study.plots)
    drawable = []
    for name in wanted:
        missing = missing_plot_variables(study, name, ds.variables)
        if missing and names:
            raise ParameterError(_refusal(study, name, ds.variables, "the Dataset"))
        if missing:
            warnings.warn(_refusal(study, name, ds.variables, "the Dataset", "leaves out"),
                          EmptyFigureWarning, stacklevel=2)
        else:
            drawable.append(name)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name in drawable:
        fig = draw(ds, name)
        path = folder / f"{stem}-{name}.png"
        fig.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    return written
