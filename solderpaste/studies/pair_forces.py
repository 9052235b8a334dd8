"""The ``pair-forces`` study: lubrication forces between neighbours over whole simulated pastes.

For each powder (``[models] distribution``, a list: e.g. equal spheres, normal powders of
relative spread 0.1 ... 0.3, a bimodal mix) and each of ``seeds`` independent samples, the
study packs ``n_particles`` particles (the ``relocation`` relaxation, thesis 5.3), disperses the
packing into a paste of the same solid fraction ``solid_fraction`` for every powder (thesis
5.4.2, :func:`solderpaste.packing.microstructure.disperse`), shears it affinely at
``shear_rate`` in a liquid of viscosity ``viscosity`` and evaluates the lubrication force of
every neighbour pair (scaled gap below ``max_gap``) with the chosen ``[models] resistance``
(:mod:`solderpaste.hydrodynamics.pair_forces`).

It tests, on whole pastes, the thesis' claim of 6.2 (Figures 6.12-6.14) that a wider size
distribution gives weaker interactions between the particles at the same solid fraction.

The Dataset holds per powder and seed: the number of particle pairs, the mean of
``|F_par|``, ``|F_perp|``, the gap, and per size class (radius over the powder's mean radius,
classes ``size_class_edges``) the number of pair ends, the mean and the ``quantiles`` of the
force magnitudes and of the gap; for the seed ``pair_seed`` the per-pair variables on a
``pair`` dimension (coordinates ``first``, ``second``: the two particle indices, and
``pair_powder``).

Every force statistic is over the particle pairs whose two forces the model defines
(``nan_force_count`` counts the others, and the study warns of them). With ``boundary =
"walls"`` and ``walls = "include"`` the sphere-wall pairs with the Couette plates y = 0 (at
rest) and y = W (moving at ``shear_rate W``; :mod:`solderpaste.hydrodynamics.pair_forces`
says why the other walls have none) are kept apart: in the per-pair variables (``second`` < 0)
and in the ``wall_*`` variables, never in the particle-pair statistics.

A paste computes only what ``[outputs] variables`` need (:func:`paste_point`): the packing's
own variables (``packing_density``, ``radius_relative_std``, ``mean_radius``) need no
dispersal, ``solid_fraction_achieved`` no neighbour pairs, the gaps, the declared ranges, the
floor and the velocities no force evaluation; the variables asked for are those of a run of
every output, and the warnings are those of the stages done.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from typing import Any

from solderpaste.core.errors import SceneError
from solderpaste.core.parameters import Parameter
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import map_points

__all__ = ["PairForcesStudy", "paste_point"]


def _o(name: str, units: str, long_name: str, description: str = "") -> Output:
    return Output(name, units, long_name, description)


_PER_CLASS = ("class_pair_ends", "class_mean_force_along", "class_mean_force_across",
              "class_mean_gap", "class_force_along_quantile", "class_force_across_quantile",
              "class_gap_quantile")
_SCALARS = ("pair_count", "pairs_per_particle", "mean_force_along", "mean_force_across",
            "mean_gap", "mean_scaled_gap", "relative_force_along", "relative_force_across",
            "below_floor_count", "nan_force_count", "within_declared_range_fraction",
            "packing_density", "solid_fraction_achieved", "radius_relative_std", "mean_radius",
            "wall_time")
#: With the walls included: the sphere-wall pairs, apart from the particle pairs.
_WALL_SCALARS = ("wall_pair_count", "mean_wall_force_across", "wall_nan_force_count",
                 "wall_within_declared_range_fraction")
#: The wall model of the sphere-wall pairs.
_WALL_MODEL = "sphere-wall"
_PER_PAIR = ("gap", "scaled_gap", "normal_velocity", "tangential_speed", "force_along",
             "force_across", "radius_first", "radius_second", "below_floor")


#: What each stage of a paste computes, by the outputs that need it; a stage needs the ones
#: before it (forces -> neighbour pairs -> dispersal -> packing), so a scene that asks for the
#: packing only is spared the rest (the pair forces with the exact series above all).
_FORCE_OUTPUTS = frozenset({
    "mean_force_along", "mean_force_across", "relative_force_along", "relative_force_across",
    "nan_force_count", "mean_wall_force_across", "wall_nan_force_count",
    "class_mean_force_along", "class_mean_force_across", "class_force_along_quantile",
    "class_force_across_quantile", "force_along", "force_across"})
#: Of the pairs and the models, without the forces: the declared ranges, the floor and the
#: affine-shear velocities.
_MODEL_OUTPUTS = frozenset({"within_declared_range_fraction",
                            "wall_within_declared_range_fraction", "below_floor_count",
                            "below_floor"})
_VELOCITY_OUTPUTS = frozenset({"normal_velocity", "tangential_speed"})
_PAIR_OUTPUTS = frozenset({"pair_count", "pairs_per_particle", "mean_gap", "mean_scaled_gap",
                           "wall_pair_count", "class_pair_ends", "class_mean_gap",
                           "class_gap_quantile", "gap", "scaled_gap", "radius_first",
                           "radius_second"}) | _MODEL_OUTPUTS | _VELOCITY_OUTPUTS | _FORCE_OUTPUTS
_PASTE_OUTPUTS = frozenset({"solid_fraction_achieved"}) | _PAIR_OUTPUTS


def _size_ratio(p, particle, model):
    """The size ratio ``lam`` the model is given for each pair (``inf`` for a wall), as
    :func:`~solderpaste.hydrodynamics.pair_forces.pair_forces` turns the pairs round, for the
    declared ranges when the forces are not evaluated."""
    from solderpaste.hydrodynamics.pair_forces import oriented_radii

    lam = p.radius_2 / p.radius_1
    a1, a2 = oriented_radii(p.radius_1[particle], p.radius_2[particle], model)
    lam[particle] = a2 / a1
    return lam


def paste_point(dist: tuple[str, dict[str, Any]], relax: tuple[str, dict[str, Any]],
                resistance: tuple[str, dict[str, Any]], n_particles: int,
                settings: dict[str, Any], keep_pairs: bool,
                wanted: tuple[str, ...] | None = None, *, seed=None) -> dict[str, Any]:
    """One paste: pack, disperse to the solid fraction, find the pairs, their forces and the
    statistics. Module level (picklable); loads its models by name in the worker.

    Only the stages the ``wanted`` outputs need are done (None: every output): no dispersal
    for the packing's outputs alone, no neighbour pairs without a pair output, no force
    evaluation without a force output. The result holds the wanted outputs (and what the
    study's warnings of the stages done need); ``keep_pairs``: the per-pair arrays wanted."""
    import numpy as np

    from solderpaste.core.random import generator
    from solderpaste.core.registry import get_registry
    from solderpaste.core.resistance import LubricationRangeWarning
    from solderpaste.hydrodynamics import pair_forces as pf
    from solderpaste.packing.microstructure import disperse
    from solderpaste.studies.packing import convergence_verdict, pack_point

    start = time.perf_counter()
    want = set(_SCALARS + _WALL_SCALARS + _PER_CLASS + _PER_PAIR) if wanted is None \
        else set(wanted)
    seed = seed if seed is not None else np.random.SeedSequence(0)
    pack_seed, paste_seed = seed.spawn(2)
    packed = pack_point(dist, relax, n_particles, settings, (), seed=pack_seed)
    packing = packed["state"]
    # the dispersal keeps the packing's radii
    r = packing.radii
    mean_r = float(r.mean())
    res: dict[str, Any] = {
        "packing_density": packing.packing_density,
        "radius_relative_std": float(np.std(r) / mean_r),
        "mean_radius": mean_r,
        "verdict": convergence_verdict(packed),
    }
    if not want & _PASTE_OUTPUTS:
        res["wall_time"] = time.perf_counter() - start
        return res
    paste = disperse(packing, settings["solid_fraction"], generator(paste_seed),
                     direction=settings["direction"])
    res["solid_fraction_achieved"] = paste.packing_density
    if not want & _PAIR_OUTPUTS:
        res["wall_time"] = time.perf_counter() - start
        return res
    model = get_registry().load("resistance", resistance[0], **resistance[1])
    wall_model = get_registry().load("resistance", _WALL_MODEL)
    forces = bool(want & _FORCE_OUTPUTS)
    if forces:
        with warnings.catch_warnings():
            # Counted below and said once by the study (run): the pairs beyond the declared
            # ranges, below the floor and without a force; a worker's warning would be lost.
            warnings.simplefilter("ignore", LubricationRangeWarning)
            warnings.simplefilter("ignore", pf.GapBelowFloorWarning)
            warnings.simplefilter("ignore", pf.UndefinedForceWarning)
            out = pf.pair_forces(paste, model, shear_rate=settings["shear_rate"],
                                 viscosity=settings["viscosity"], max_gap=settings["max_gap"],
                                 walls=settings["walls"], wall_model=wall_model)
        p = out.pairs
    else:
        p = pf.neighbour_pairs(paste, max_gap=settings["max_gap"], walls=settings["walls"])
        if np.any(p.gap <= 0):
            # the refusal of pair_forces, said before it evaluates anything: a paste whose
            # particles touch has no lubrication film, whichever of its outputs is asked
            pf.pair_forces(paste, model, shear_rate=settings["shear_rate"],
                           viscosity=settings["viscosity"], pairs=p)
    xi = p.scaled_gap
    particle, wall = ~p.is_wall, p.is_wall
    res.update({
        "pair_count": int(particle.sum()),
        "pairs_per_particle": 2.0 * float(particle.sum()) / paste.n_particles,
        "mean_gap": float(p.gap[particle].mean()) if particle.any() else math.nan,
        "mean_scaled_gap": float(xi[particle].mean()) if particle.any() else math.nan,
        "wall_pair_count": int(wall.sum()),
    })
    if forces or want & _MODEL_OUTPUTS:
        if forces:
            lam, below = out.size_ratio, out.below_floor
        else:
            lam = _size_ratio(p, particle, model)
            below = np.zeros(p.n_pairs, bool)
            for mask, m in ((particle, model), (wall, wall_model)):
                if mask.any():
                    below[mask] = xi[mask] < m.params.get("min_gap", 0.0)
        ok = np.zeros(p.n_pairs, bool)
        for mask, m in ((particle, model), (wall, wall_model)):
            if mask.any():  # in range for both forces, at the size ratio the model was given
                ok[mask] = (m.in_declared_range(xi[mask], lam[mask], which="squeeze")
                            & m.in_declared_range(xi[mask], lam[mask], which="shear"))
        res.update({
            "below_floor_count": int(below.sum()),
            "within_declared_range_fraction": float(ok[particle].mean()) if particle.any()
            else math.nan,
            "wall_within_declared_range_fraction": float(ok[wall].mean()) if wall.any()
            else math.nan,
        })
    edges = np.asarray(settings["size_class_edges"]) * mean_r
    q = settings["quantiles"]
    classes = [("gap", p.gap)] if want & {"class_pair_ends", "class_mean_gap",
                                          "class_gap_quantile"} else []
    if forces:
        # One set of pairs for every force statistic: those whose two forces are defined.
        defined = out.defined
        fa = np.where(defined, np.abs(out.force_along), np.nan)
        fc = np.where(defined, out.force_across, np.nan)
        used = particle & defined
        scale = 6.0 * math.pi * settings["viscosity"] * settings["shear_rate"] * mean_r ** 2
        res.update({
            "mean_force_along": float(fa[used].mean()) if used.any() else math.nan,
            "mean_force_across": float(fc[used].mean()) if used.any() else math.nan,
            "nan_force_count": int((particle & ~defined).sum()),
            "mean_wall_force_across": float(fc[wall & defined].mean())
            if (wall & defined).any() else math.nan,
            "wall_nan_force_count": int((wall & ~defined).sum()),
            # for the study's warnings (not in the Dataset): of the forces evaluated
            "beyond_range": (int((particle & ~ok).sum()), int((wall & ~ok).sum())),
        })
        res["relative_force_along"] = res["mean_force_along"] / scale
        res["relative_force_across"] = res["mean_force_across"] / scale
        classes = [(name, values) for name, values in (("force_along", fa),
                                                       ("force_across", fc))
                   if want & {f"class_mean_{name}", f"class_{name}_quantile"}] + classes
    for name, values in classes:
        count, mean, quant = pf.size_class_statistics(
            values[particle], p.radius_1[particle], p.radius_2[particle], p.second[particle],
            edges, q)
        res[f"class_mean_{name}"] = mean
        res[f"class_{name}_quantile"] = quant
        if name == "gap":  # every pair end has a gap
            res["class_pair_ends"] = count
    if keep_pairs:
        pairs = {"first": p.first, "second": p.second, "gap": p.gap, "scaled_gap": xi,
                 "radius_first": p.radius_1, "radius_second": p.radius_2}
        if "below_floor" in want:
            pairs["below_floor"] = below.astype(np.int8)
        if forces:
            pairs.update({"normal_velocity": out.normal_velocity,
                          "tangential_speed": out.tangential_speed,
                          "force_along": out.force_along, "force_across": out.force_across})
        elif want & _VELOCITY_OUTPUTS:
            normal, tangential = pf.pair_velocities(paste, p, settings["shear_rate"],
                                                    where="pair_forces")
            pairs["normal_velocity"] = normal
            pairs["tangential_speed"] = np.sqrt(np.einsum("ij,ij->i", tangential, tangential))
        res["pairs"] = pairs
    res["wall_time"] = time.perf_counter() - start
    return res


def _warn_pairs(study: str, results: list[dict[str, Any]], settings: dict[str, Any],
                resistance: tuple[str, dict[str, Any]], walls: bool) -> None:
    """The study's warnings of the pairs it counted (given in the parent process, once): the
    pairs without a force, and those beyond their model's declared range."""
    from solderpaste.core.resistance import LubricationRangeWarning
    from solderpaste.hydrodynamics.pair_forces import UndefinedForceWarning

    if "beyond_range" not in results[0]:  # no force was evaluated (none was asked for)
        return
    n = len(results)
    pairs = sum(r["pair_count"] for r in results)
    wall_pairs = sum(r["wall_pair_count"] for r in results) if walls else 0
    lost = sum(r["nan_force_count"] for r in results)
    lost_wall = sum(r["wall_nan_force_count"] for r in results) if walls else 0
    max_gap = settings["max_gap"]
    if lost or lost_wall:
        said = [f"{lost} of {pairs} particle pairs" if lost else "",
                f"{lost_wall} of {wall_pairs} wall pairs" if lost_wall else ""]
        models = repr(resistance[0]) + (f", {_WALL_MODEL!r} for the walls" if walls else "")
        counts = "nan_force_count and wall_nan_force_count count" if walls else \
            "nan_force_count counts"
        warnings.warn(
            f"{study}: {' and '.join(x for x in said if x)} (in {n} pastes) have no force from "
            f"their model ({models}): it is no positive resistance at their gaps (max_gap = "
            f"{max_gap:g}) or outside its size ratios. They are left out of every force mean "
            f"and class statistic; {counts} them. Lower max_gap, or choose a resistance valid "
            "at every gap (e.g. 'jeffrey-onishi').", UndefinedForceWarning, stacklevel=3)
    beyond = sum(r["beyond_range"][0] for r in results)
    beyond_wall = sum(r["beyond_range"][1] for r in results) if walls else 0
    if beyond or beyond_wall:
        from solderpaste.core.registry import get_registry

        limit = get_registry().load("resistance", _WALL_MODEL).lubrication_limit("shear")
        said = [f"{beyond} of {pairs} particle pairs beyond the declared range of "
                f"{resistance[0]!r} (within_declared_range_fraction)" if beyond else "",
                f"{beyond_wall} of {wall_pairs} wall pairs beyond that of {_WALL_MODEL!r} "
                "(wall_within_declared_range_fraction; its force across, Goldman, Cox & "
                f"Brenner's near-contact form, is declared for delta/a < {limit:g})"
                if beyond_wall else ""]
        wall_gap = " (a wall pair's gap is delta/a)" if beyond_wall else ""
        exact = ", or choose an exact resistance (e.g. 'jeffrey-onishi')" if beyond else ""
        warnings.warn(
            f"{study}: {' and '.join(x for x in said if x)}, in {n} pastes: their forces are "
            "the asymptotes' formulas evaluated beyond where they are declared (up to "
            f"max_gap = {max_gap:g}). Lower max_gap{wall_gap} to keep the pairs inside the "
            f"range{exact}.", LubricationRangeWarning, stacklevel=3)


def _model(scene: Scene, kind: str) -> tuple[str, dict[str, Any]]:
    choice = scene.models[kind][0]
    if choice.sweeps:
        raise SceneError(f"pair-forces takes one {kind}; {choice.label()!r} sweeps "
                         f"{', '.join(choice.sweeps)}.")
    return choice.name, dict(choice.params)


class PairForcesStudy(Study):
    """Lubrication forces over simulated pastes of several powders at one solid fraction.

    Parameters (scene): ``n_particles``, ``solid_fraction`` [1], ``shear_rate`` [1/s],
    ``viscosity`` [Pa s] of the liquid, ``max_gap`` (largest scaled gap of a pair),
    ``seeds``, ``pair_seed`` (the seed whose per-pair variables are kept, -1: none),
    ``size_class_edges`` (radius over the mean radius), ``quantiles``, the packing's
    ``boundary``, ``initial_density``, ``tolerance``, ``max_sweeps`` and the dispersal's
    ``direction``; ``walls`` (sphere-wall pairs of a walled box).
    """

    name = "pair-forces"
    summary = "Lubrication forces of every neighbour pair of simulated pastes, by size class"
    title = "Pair forces over simulated pastes against the powder (thesis 6.2, 5.4.2)"
    model_slots = (
        ModelSlot("distribution", swept_dimensions=False, many=True, required=True,
                  description="the powders compared (one paste each, per seed)"),
        ModelSlot("resistance", swept_dimensions=False,
                  many=False, required=False, default=("thesis-asymptote",),
                  description="the pair resistance model"),
        ModelSlot("relaxation", swept_dimensions=False,
                  many=False, required=False, default=("relocation",),
                  description="the relaxation algorithm of the packing"),
    )
    model_options = (Parameter("label", None, "", "the model's label in the Dataset",
                               kind="str", optional=True),)
    parameters = (
        Parameter("n_particles", 500, "1", "particles per paste", kind="int", low=2,
                  high=10 ** 8),
        Parameter("solid_fraction", 0.5, "1", "solid (metal) volume fraction of every paste "
                  "(about 0.5 for a solder paste, thesis 5.4.2)", low=0.0, high=1.0,
                  low_inclusive=False, high_inclusive=False),
        Parameter("shear_rate", 10.0, "1/s", "shear rate of the affine flow u = rate y x",
                  low=0.0, low_inclusive=False),
        Parameter("viscosity", 0.1, "Pa s", "viscosity of the liquid (flux)", low=0.0,
                  low_inclusive=False),
        Parameter("max_gap", 0.5, "1", "largest scaled gap 2 delta/(a1 + a2) of a pair",
                  low=0.0, low_inclusive=False, high=10.0),
        Parameter("seeds", 2, "1", "independent pastes per powder", kind="int", low=1,
                  high=10 ** 4),
        Parameter("pair_seed", 0, "1", "the seed whose per-pair variables are kept (-1: none)",
                  kind="int", low=-1),
        Parameter("size_class_edges", (0.0, 0.75, 0.9, 1.1, 1.25, 100.0), "1",
                  "edges of the size classes, radius over the powder's mean radius",
                  kind="floats", low=0.0),
        Parameter("quantiles", (0.1, 0.5, 0.9), "1", "quantiles of the force and gap per "
                  "size class", kind="floats", low=0.0, high=1.0),
        Parameter("boundary", "periodic", "", "'periodic': bulk paste; 'walls': a container",
                  kind="str", choices=("walls", "periodic")),
        Parameter("walls", "exclude", "", "sphere-wall pairs of a walled box: 'exclude' or "
                  "'include' (the plates y = 0 at rest and y = W moving with the flow, the "
                  "sphere-wall model; the other walls have no pair force in the affine shear)",
                  kind="str", choices=("exclude", "include")),
        Parameter("direction", "thesis", "", "direction law of the dispersal's disturbance "
                  "(5.28): 'thesis' or 'isotropic'", kind="str",
                  choices=("thesis", "isotropic")),
        Parameter("initial_density", 0.8, "1", "initial density of the collective generation "
                  "(5.18)", low=0.0, high=1.0, low_inclusive=False),
        Parameter("tolerance", 1e-4, "1", "tolerance on the packing's mean relative overlap",
                  low=0.0, high=1.0, low_inclusive=False),
        Parameter("max_sweeps", None, "1", "stop the relaxation after this many sweeps",
                  kind="int", low=0, optional=True),
    )
    sweepable = frozenset()
    outputs = (
        _o("pair_count", "1", "number of neighbour particle pairs",
           "particle pairs with xi < max_gap (the wall pairs: wall_pair_count)"),
        _o("pairs_per_particle", "1", "neighbours per particle", "2 x particle pairs / N"),
        _o("mean_force_along", "N", "mean magnitude of the force along the line of centres",
           "mean |6 pi mu a1 U_par X11A| over the particle pairs whose two forces are "
           "defined (nan_force_count: the others)"),
        _o("mean_force_across", "N", "mean magnitude of the force across the line of centres",
           "mean 6 pi mu a1 |U_perp| Y11A over the particle pairs whose two forces are "
           "defined"),
        _o("relative_force_along", "1", "mean |F_par| over 6 pi mu shear_rate a_mean^2",
           "mean_force_along made dimensionless by the Stokes drag scale of a mean particle "
           "(mu the liquid's viscosity, a_mean mean_radius): comparable between pastes"),
        _o("relative_force_across", "1", "mean |F_perp| over 6 pi mu shear_rate a_mean^2",
           "mean_force_across made dimensionless by the Stokes drag scale of a mean particle "
           "(mu the liquid's viscosity, a_mean mean_radius)"),
        _o("mean_gap", "m", "mean surface gap of the particle pairs",
           "mean distance delta between the surfaces of the neighbour particle pairs (wall "
           "pairs left out)"),
        _o("mean_scaled_gap", "1", "mean scaled gap 2 delta/(a1 + a2) of the particle pairs",
           "the surface gap over the mean radius of the two particles, the xi of the "
           "resistance functions, averaged over the neighbour particle pairs"),
        _o("below_floor_count", "1", "pairs closer than the model's min_gap",
           "particle and wall pairs; their forces are NaN unless the model clamps them"),
        _o("nan_force_count", "1", "particle pairs without a force from the model",
           "a force along or across is NaN: below the floor, beyond the gap where an "
           "asymptote is a resistance, or a size ratio outside the model's range; left out "
           "of every force statistic"),
        _o("within_declared_range_fraction", "1", "fraction of the particle pairs inside the "
           "model's declared range", "for both forces; the rest was evaluated beyond an "
           "asymptote's max_gap"),
        _o("wall_pair_count", "1", "number of sphere-wall pairs",
           "with the plates y = 0 and y = W, delta/a < max_gap (walls = 'include')"),
        _o("mean_wall_force_across", "N", "mean force of the sphere-wall pairs, along the "
           "wall", "mean 6 pi mu a |U| F* (the sphere-wall model's shear resistance), U = "
           "shear_rate (y - y_wall): the particle relative to its plate; the force along is "
           "zero, U being parallel to the wall"),
        _o("wall_nan_force_count", "1", "sphere-wall pairs without a force from the model",
           "left out of mean_wall_force_across"),
        _o("wall_within_declared_range_fraction", "1", "fraction of the sphere-wall pairs "
           "inside the wall model's declared range",
           "delta/a < 0.1 for the near-contact parallel form of 'sphere-wall'"),
        _o("packing_density", "1", "packing density of the dry packing", "(5.22)"),
        _o("solid_fraction_achieved", "1", "solid fraction of the paste", "after dispersal"),
        _o("radius_relative_std", "1", "relative standard deviation of the radii",
           "standard deviation over the mean of the packed particles' radii: how wide the "
           "powder sampled is"),
        _o("mean_radius", "m", "mean radius of the sampled particles",
           "a_mean: the scale of size_class_edges and of the relative forces"),
        _o("class_pair_ends", "1", "pair ends in each size class",
           "each particle pair counts for each of its particles (wall pairs do not count)"),
        _o("class_mean_force_along", "N", "mean |F_par| per size class",
           "mean magnitude of the force along the line of centres over the pair ends whose "
           "particle's radius is in the class (pairs with an undefined force left out)"),
        _o("class_mean_force_across", "N", "mean |F_perp| per size class",
           "mean force across the line of centres over the pair ends whose particle's radius "
           "is in the class (pairs with an undefined force left out)"),
        _o("class_mean_gap", "m", "mean surface gap per size class",
           "mean surface gap over the pair ends whose particle's radius is in the class"),
        _o("class_force_along_quantile", "N", "quantiles of |F_par| per size class",
           "the quantile levels of the quantile coordinate of |F_par| over the pair ends in "
           "the class; NaN for an empty class"),
        _o("class_force_across_quantile", "N", "quantiles of |F_perp| per size class",
           "the quantile levels of the quantile coordinate of |F_perp| over the pair ends in "
           "the class; NaN for an empty class"),
        _o("class_gap_quantile", "m", "quantiles of the surface gap per size class",
           "the quantile levels of the quantile coordinate of the surface gap over the pair "
           "ends in the class; NaN for an empty class"),
        _o("gap", "m", "surface gap of the pair",
           "delta: centre distance less the two radii (for a wall pair: distance to the wall "
           "less the radius); pairs of the seed pair_seed"),
        _o("scaled_gap", "1", "scaled gap 2 delta/(a1 + a2) of the pair",
           "the xi the resistance model is evaluated at (delta/a for a wall pair)"),
        _o("normal_velocity", "m/s", "approach velocity of first towards second",
           "affine shear, along the line of centres"),
        _o("tangential_speed", "m/s", "relative speed across the line of centres",
           "|U_perp| of the affine shear: the part of the relative velocity normal to the line "
           "of centres"),
        _o("force_along", "N", "force on first along the line of centres",
           "6 pi mu a1 U_par X11A, positive pushing first away from second"),
        _o("force_across", "N", "magnitude of the force on first across the line of centres",
           "6 pi mu a1 |U_perp| Y11A, against U_perp"),
        _o("radius_first", "m", "radius of the first particle of the pair",
           "a1 of the pair as stored (the model may be given the pair turned round)"),
        _o("radius_second", "m", "radius of the second particle of the pair",
           "inf for a wall"),
        _o("below_floor", "1", "whether the pair is closer than the model's min_gap",
           "1: scaled_gap below the resistance model's min_gap (its forces NaN unless the "
           "model clamps them), 0: not"),
        _o("wall_time", "s", "wall-clock time of the paste", "packing, and the dispersal, "
           "pairs, forces and statistics where the asked outputs need them"),
    )
    default_outputs = tuple(o.name for o in outputs)
    plots = {
        "forces-by-class": "solderpaste.plot.pair_forces:plot_forces_by_class",
        "gap-distribution": "solderpaste.plot.pair_forces:plot_gap_distribution",
    }

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        p = scene.parameters
        edges = np.asarray(p["size_class_edges"], dtype=float)
        if edges.size < 2 or np.any(np.diff(edges) <= 0):
            raise SceneError(f"size_class_edges = {edges.tolist()} must be at least two "
                             "increasing values.")
        settings = {
            "boundary": p["boundary"], "initial_density": p["initial_density"],
            "tolerance": p["tolerance"], "max_sweeps": p["max_sweeps"],
            "box_shape": (1.0, 1.0, 1.0), "solid_fraction": p["solid_fraction"],
            "shear_rate": p["shear_rate"], "viscosity": p["viscosity"],
            "max_gap": p["max_gap"], "walls": p["walls"], "direction": p["direction"],
            "size_class_edges": tuple(edges), "quantiles": tuple(p["quantiles"]),
        }
        relax, resistance = _model(scene, "relaxation"), _model(scene, "resistance")
        choices = scene.models["distribution"]
        for c in choices:
            if c.sweeps:
                raise SceneError(f"pair-forces compares listed powders; {c.label()!r} sweeps "
                                 f"{', '.join(c.sweeps)} (list each powder instead).")
        n_seeds, keep = p["seeds"], p["pair_seed"]
        if keep >= n_seeds:
            raise SceneError(f"pair_seed = {keep} must be below seeds = {n_seeds} (or -1).")
        # each paste computes only what the outputs need (paste_point)
        wanted = tuple(scene.outputs)
        tasks = [((c.name, dict(c.params)), relax, resistance, p["n_particles"], settings,
                  k == keep and any(scene.wants(v) for v in _PER_PAIR), wanted)
                 for c in choices for k in range(n_seeds)]
        keys = [(("distribution", c.label()), ("seed", k)) for c in choices
                for k in range(n_seeds)]
        results = map_points(paste_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="pastes", keys=keys,
                             seeding=scene.seeding)
        from solderpaste.studies.packing import warn_starts, warn_unconverged

        # (its Dataset has no 'converged': the pastes were dispersed from these packings)
        warn_unconverged(self.name, [r["verdict"] for r in results],
                         consequence="the pastes were dispersed from them all the same")
        warn_starts(self.name, [r["verdict"] for r in results])
        with_walls = p["boundary"] == "walls" and p["walls"] == "include"
        _warn_pairs(self.name, results, settings, resistance, with_walls)
        nd, nk, nq = len(choices), edges.size - 1, len(settings["quantiles"])
        data: dict[str, Any] = {}
        dims = ("distribution", "seed")
        for v in _SCALARS + (_WALL_SCALARS if with_walls else ()):
            if scene.wants(v):
                arr = np.array([r[v] for r in results]).reshape(nd, n_seeds)
                data[v] = (dims, arr, self.output(v).attrs())
        for v in _PER_CLASS:
            if scene.wants(v):
                arr = np.array([r[v] for r in results])
                shape = (nd, n_seeds, nk) + ((nq,) if v.endswith("quantile") else ())
                vdims = dims + ("size_class",) + (("quantile",) if v.endswith("quantile")
                                                   else ())
                data[v] = (vdims, arr.reshape(shape), self.output(v).attrs())
        coords: dict[str, Any] = {
            "distribution": ("distribution", [c.label() for c in choices],
                             {"long_name": "powder"}),
            "distribution_name": ("distribution", [c.name for c in choices],
                                  {"long_name": "registry name of the size distribution",
                                   "description": "the plugin name the powder's size "
                                   "distribution was loaded by (distribution_models: its "
                                   "parameters)"}),
            "seed": ("seed", np.arange(n_seeds), {"units": "1", "long_name": "seed index"}),
        }
        if any(v in data for v in _PER_CLASS):
            coords["size_class"] = ("size_class", np.arange(nk), {
                "units": "1", "long_name": "size class"})
            coords["size_class_lower"] = ("size_class", edges[:-1], {
                "units": "1", "long_name": "lower radius of the size class over the mean",
                "description": "size_class_edges: a particle is in the class when lower <= "
                "radius/mean_radius < upper"})
            coords["size_class_upper"] = ("size_class", edges[1:], {
                "units": "1", "long_name": "upper radius of the size class over the mean",
                "description": "size_class_edges: the class excludes its upper edge"})
            coords["quantile"] = ("quantile", np.asarray(settings["quantiles"], dtype=float), {
                "units": "1", "long_name": "quantile"})
        kept = [(ci, r["pairs"]) for ci, r in enumerate(results[i * n_seeds + keep]
                                                        for i in range(nd)) if "pairs" in r] \
            if keep >= 0 else []
        if kept:
            for v in _PER_PAIR:
                if scene.wants(v):
                    extra = {}
                    if v == "below_floor":
                        extra = {"flag_values": np.array([0, 1], dtype=np.int8),
                                 "flag_meanings": "above_floor below_floor"}
                    data[v] = (("pair",), np.concatenate([pr[v] for _, pr in kept]),
                               self.output(v).attrs(**extra))
            first = np.concatenate([pr["first"] for _, pr in kept])
            coords["pair"] = ("pair", np.arange(first.size), {"units": "1",
                                                               "long_name": "pair index"})
            coords["first"] = ("pair", first, {"units": "1", "long_name": "index of the first "
                                               "particle of the pair",
                                               "description": "the particle's index in its "
                                               "paste (of the seed pair_seed)"})
            coords["second"] = ("pair", np.concatenate([pr["second"] for _, pr in kept]), {
                "units": "1", "long_name": "index of the second particle of the pair "
                "(-1 ... -6: the walls x = 0, L, y = 0, W, z = 0, H)",
                "description": "the particle's index in its paste, above first; a negative "
                "code names the wall of a sphere-wall pair"})
            coords["pair_powder"] = ("pair", np.concatenate(
                [np.full(pr["first"].size, choices[ci].label(), dtype=object)
                 for ci, pr in kept]).astype(str), {"long_name": "powder of the pair",
                                                    "description": "the label of the powder "
                                                    "(distribution) whose paste the pair is "
                                                    "of"})
        ds = xr.Dataset(data, coords=coords)
        res_choice = scene.models["resistance"][0]
        ds.attrs.update({
            "n_particles": int(p["n_particles"]), "solid_fraction": float(p["solid_fraction"]),
            "shear_rate": float(p["shear_rate"]), "viscosity": float(p["viscosity"]),
            "max_gap": float(p["max_gap"]), "boundary": p["boundary"], "walls": p["walls"],
            "pair_seed": int(keep), "resistance": res_choice.label(),
            "relaxation": scene.models["relaxation"][0].label(),
            "distribution_models": json.dumps(
                [{"name": c.name, "label": c.label(), "parameters": dict(c.params)}
                 for c in choices], sort_keys=True, default=str),
            "microstructure": "solderpaste.packing.microstructure.disperse (thesis 5.4.2)",
        })
        return ds
