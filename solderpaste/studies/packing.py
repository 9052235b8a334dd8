"""Packing studies: one packing, sweeps over powders and seeds, and convergence.

- ``packing`` — one random packing of a powder: positions, radii, box, packing density (5.22)
  of the box and of its core, contacts and their histogram, mean radius per contact number,
  the isotropy test, the density near the walls and the relaxation's history per sweep
  (Figure 5.17, Table 5.1, Figures 5.20, 5.21; the aperture packing of 5.5);
- ``packing-sweep`` — packing density and contact number over size distributions, their
  parameters, particle numbers and seeds (Figures 5.16, 5.18, 5.19);
- ``packing-convergence`` — density and contact number against the overlap tolerance and
  against the particle number, each with its wall time: error against run time, the error
  from the tolerance measured against an estimated limit of zero tolerance with its
  uncertainty (:func:`tolerance_reference`).

The powder is ``[models] distribution`` (any registered size distribution) and the algorithm
``[models] relaxation`` (``relocation`` by default). Only what ``outputs.variables`` asks for is
computed: a scene that wants the density alone counts no contacts.
"""

from __future__ import annotations

import json
import math
import threading
import time
import warnings
from collections.abc import Iterable
from typing import Any

from solderpaste.core.errors import ParameterError, SceneError
from solderpaste.core.parameters import Parameter
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import map_points

__all__ = ["PackingConvergence", "PackingStudy", "PackingSweep", "convergence_verdict",
           "joined_advice", "pack_point", "tolerance_reference", "warn_starts",
           "warn_undefined", "warn_unconverged"]

AXES = ("x", "y", "z")

# -- parameters shared by the studies -------------------------------------------------------------
_N = Parameter("n_particles", 3000, "1", "number of particles (3000 in the thesis, 5.3.4)",
               kind="int", low=2, high=10 ** 8)
_BOUNDARY = Parameter("boundary", "walls", "", "'walls': the thesis' container; 'periodic': "
                      "bulk, without walls", kind="str", choices=("walls", "periodic"))
_RHO0 = Parameter("initial_density", 0.8, "1", "initial packing density of the collective "
                  "generation (5.18; 0.8 in the thesis, which asks for more than the "
                  "powder's maximum packing density: the relocation only moves particles "
                  "apart)", low=0.0, high=1.0, low_inclusive=False)
_TOL = Parameter("tolerance", 1e-4, "1", "threshold d-epsilon on the mean relative overlap "
                 "(1e-4 in the thesis, 5.3.2 B)", low=0.0, high=1.0, low_inclusive=False)
_SHAPE = Parameter("box_shape", (1.0, 1.0, 1.0), "1", "proportions L:W:H of the box (a cube in "
                   "the thesis; an aperture 0.25 x 1.5 x 0.15 mm is [0.25, 1.5, 0.15])",
                   kind="floats", low=0.0, low_inclusive=False)
_MAX_SWEEPS = Parameter("max_sweeps", None, "1", "stop the relaxation after this many sweeps "
                        "(unset: when it converges)", kind="int", low=0, optional=True)
_GAP = Parameter("contact_gap", 1e-2, "1", "two particles touch when their gap is below this "
                 "many radii (1e-2 in the thesis, 5.4.1 B)", low=0.0, high=1.0,
                 high_inclusive=False)
_WALL = Parameter("contact_wall_margin", 1.75, "1", "particles within this many own radii "
                  "of a wall are not counted for contacts (Appendix 1: 1.75)", low=0.0)
_CORE = Parameter("core_margin", 5.0, "1", "the core region lies this many mean radii inside "
                  "the walls", low=0.0)
_ISO = Parameter("isotropy_margin", 1.75, "1", "the isotropy test's central region lies this "
                 "many mean radii inside the walls (5.3.4)", low=0.0)
_LAYER = Parameter("profile_layer", 0.25, "1", "thickness of the layers of the wall density "
                   "profile, in mean radii", low=0.0, low_inclusive=False)
_DEPTH = Parameter("profile_depth", 6.0, "1", "how far from the walls the density profile "
                   "reaches, in mean radii", low=0.0, low_inclusive=False)
_CLASSES = Parameter("size_classes", 11, "1", "classes of the particle size histogram "
                     "(Appendix 1: 11)", kind="int", low=1, high=10 ** 4)
_SEEDS = Parameter("seeds", 3, "1", "independent packings per grid point (a seed dimension)",
                   kind="int", low=1, high=10 ** 4)

#: One powder and one relaxation, unswept (packing-sweep sweeps distribution parameters).
_SLOTS = (
    ModelSlot("distribution", many=False, required=True,
              description="the powder's size distribution", swept_dimensions=False),
    ModelSlot("relaxation", many=False, required=False, default=("relocation",),
              description="the relaxation algorithm", swept_dimensions=False),
)
_LABEL = Parameter("label", None, "", "the powder's label in the distribution coordinate",
                   kind="str", optional=True)


def _o(name: str, units: str, long_name: str, description: str = "") -> Output:
    return Output(name, units, long_name, description)


def density_tolerance_error_output(same: str) -> Output:
    """``density_tolerance_error`` of packing-convergence and relaxation-comparison, whose
    packings of the same ``same`` (e.g. "N and seed") are compared across tolerances."""
    return _o("density_tolerance_error", "1", "packing density error from the tolerance",
              f"|rho - density_reference|, same {same}: against the extrapolated limit of "
              "zero tolerance where density_reference_exponent is finite, else against rho at "
              "the tightest tolerance (then 0 there by construction); uncertain by "
              "density_reference_uncertainty")


def density_reference_outputs(per: str) -> tuple[Output, ...]:
    """The limit of zero tolerance (:func:`tolerance_reference`) as both studies store it, per
    ``per`` (e.g. "N and seed")."""
    return (
        _o("density_reference", "1", "packing density limit of zero tolerance",
           f"per {per}: rho at the tightest converged tolerance minus the tail c tol^p of "
           "the fit rho(tol) = rho_inf + c tol^p to the seed mean, where three or more "
           "converged tolerances give a sound fit; else rho at the tightest tolerance"),
        _o("density_reference_uncertainty", "1", "standard uncertainty of density_reference",
           "root sum of squares of one packing's scatter between tolerances (the floor of "
           "what can be resolved) and of the fitted tail's standard error, or, where nothing "
           "was extrapolated, of the seed mean's last step between the two tightest "
           "tolerances"),
        _o("density_reference_exponent", "1", "exponent p of the density's limit fit",
           "NaN where nothing was extrapolated (fewer than three converged tolerances, or a "
           "fit refused: p at its bounds, or residuals beyond one packing's scatter)"),
    )


_O_RHO = _o("packing_density", "1", "packing density", "particle volume over box volume "
            "(5.22), with the radii of the final packing")
_O_POWDER = _o("powder_packing_density", "1", "packing density of the sampled powder",
               "the sampled radii's volume over the final box (Appendix 1's 'grow' step "
               "enlarges a few loose particles; this counts the powder as drawn)")
_O_CORE = _o("core_packing_density", "1", "packing density of the core",
             "(5.22) inside a box core_margin mean radii within the walls, exact volumes")
_O_DEFICIT = _o("wall_density_deficit", "1", "density deficit from the walls",
                "1 - packing_density / core_packing_density")
_O_Z = _o("contact_number", "1", "mean contact number",
          "mean number of neighbours within a gap of contact_gap radii, particles away from "
          "the walls (5.4.1 B)")
_O_FREQ = _o("contact_frequency", "1", "number of particles with each contact number",
             "histogram of the contact number, counted particles only (Figure 5.20, Table 5.1)")
_O_RBYZ = _o("mean_radius_by_contacts", "m", "mean radius of the particles with each contact "
             "number", "Figure 5.21")
_O_WALL = _o("wall_time", "s", "wall-clock time of the packing",
             "generation, relaxation and the statistics asked for")
_O_ERR = _o("final_mean_overlap", "1", "final mean relative overlap",
            "the mean relative overlap of the final packing: its error against the tolerance")
_O_SWEEPS = _o("sweeps", "1", "relaxation sweeps", "sweeps the relaxation took")
_O_CONV = _o("converged", "1", "whether the relaxation converged",
             "1 if the relaxation met its stopping rule (the relocation: a check of the mean "
             "relative overlap passed; the settling rounds after it may leave "
             "final_mean_overlap a little above the tolerance), 0 if max_sweeps or the "
             "algorithm's own limit (the relocation's max_rounds) stopped it first")
_O_SPREAD = _o("radius_relative_std", "1", "relative standard deviation of the radii",
               "standard deviation over mean of the sampled radii (the x axis of Figures "
               "5.18, 5.19 for a mean radius of 1)")


def _powder_label(choice) -> str:
    return choice.label()


#: Peak memory of one packing per particle [byte] and of the process around it: the packing
#: benchmark measures 664 MiB peak for 10^6 equal spheres (benchmarks/bench_packing.py).
BYTES_PER_PARTICLE = 600
BASELINE_BYTES = 200 * 2**20


def check_packing_size(n_particles) -> None:
    """Refuse, before any work, a packing that cannot fit in this machine's memory."""
    from solderpaste.core.budget import check_memory

    n = max(int(v) for v in n_particles)
    check_memory(f"a packing of {n:.3g} particles", BASELINE_BYTES + BYTES_PER_PARTICLE * n,
                 parameter="n_particles", value=n,
                 advice="ask for fewer particles (10^6 need about 0.8 GiB), or tile a smaller "
                        "periodic packing as the microstructure benchmark does")


# -- one packing------------------------------------------------------------------------------------
#: (algorithm, boundary) whose kernels this process has loaded (see :func:`warm_up`).
_WARM: set[tuple[str, str]] = set()
_WARM_LOCK = threading.Lock()
#: The warm-up packing: particles, and the most sweeps it may take.
WARM_UP_PARTICLES = 64
WARM_UP_MAX_SWEEPS = 5000


def warm_up(relax: tuple[str, dict[str, Any]], boundary: str) -> None:
    """Load the compiled kernels of ``relax`` for ``boundary`` in this process, once.

    The first packing in a process waits for numba to load its cached kernels (about 1 s on
    a 2-core machine: 1.1-1.4 s for the first of three 200-particle packings whose others took
    0.13-0.22 s), which ``wall_time`` would charge to it and which would bend the error
    against run time of ``packing-convergence`` and ``relaxation-comparison``. So every
    packing first relaxes, untimed, a packing of :data:`WARM_UP_PARTICLES` equal spheres with
    the same algorithm and boundary to 1e-2, once per process (worker).
    """
    key = (relax[0], boundary)
    if key in _WARM:
        return
    with _WARM_LOCK:
        if key in _WARM:
            return
        import numpy as np

        from solderpaste.core.registry import get_registry
        from solderpaste.core.relaxation import generate_collective

        rng = np.random.default_rng(0)
        algorithm = get_registry().load("relaxation", relax[0], **relax[1])
        state = generate_collective(np.full(WARM_UP_PARTICLES, 1e-5), rng, boundary=boundary)
        algorithm.relax(state, rng, tolerance=1e-2, max_sweeps=WARM_UP_MAX_SWEEPS)
        _WARM.add(key)


def pack_point(dist: tuple[str, dict[str, Any]], relax: tuple[str, dict[str, Any]],
               n_particles: int, settings: dict[str, Any], wanted: tuple[str, ...],
               progress: bool = False, *, seed=None) -> dict[str, Any]:
    """One packing: sample the powder, generate, relax and compute the statistics wanted.

    A module-level function (picklable) that loads its models by name, so that it runs in any
    executor's worker. ``seed`` is the point's :class:`numpy.random.SeedSequence`.
    """
    import numpy as np

    from solderpaste.core.random import generator
    from solderpaste.core.registry import get_registry
    from solderpaste.core.relaxation import generate_collective
    from solderpaste.packing import statistics as st

    reg = get_registry()
    warm_up(relax, settings["boundary"])
    start = time.perf_counter()
    distribution = reg.load("distribution", dist[0], **dist[1])
    algorithm = reg.load("relaxation", relax[0], **relax[1])
    rng = generator(seed if seed is not None else np.random.SeedSequence(0))
    sampled = distribution.sample(int(n_particles), rng)
    state = generate_collective(sampled, rng, initial_density=settings["initial_density"],
                                box_shape=settings["box_shape"], boundary=settings["boundary"])
    final, history = algorithm.relax(state, rng, tolerance=settings["tolerance"],
                                     max_sweeps=settings["max_sweeps"], progress=progress)
    out: dict[str, Any] = {
        "state": final, "history": history, "sampled": sampled,
        # what to change, where it ended above its tolerance (said by the parent: see
        # warn_unconverged)
        "advice": "" if history.converged else algorithm.unconverged_advice(history),
        # where the start set the density (said by the parent: see warn_starts)
        "start": algorithm.start_advice(history),
        "packing_density": final.packing_density,
        "powder_packing_density": st.powder_packing_density(sampled, final),
        "radius_relative_std": float(np.std(sampled) / np.mean(sampled)),
    }
    want = set(wanted)
    # (statistics, why): those NaN in the Dataset, said by the parent (see warn_undefined)
    undefined: list[tuple[str, str]] = []
    out["undefined"] = undefined
    if want & {"core_packing_density", "wall_density_deficit"}:
        if st.core_region(final, settings["core_margin"]) is not None:
            core = st.core_packing_density(final, margin=settings["core_margin"])
        else:
            core = math.nan
            margin = settings["core_margin"]
            undefined.append((
                "core_packing_density, wall_density_deficit",
                f"a box whose smallest side ({min(final.box):.3g} m) is less than twice "
                f"core_margin ({margin:g} mean radii, {margin * final.mean_radius:.3g} m) plus "
                f"{st.CORE_MIN_WIDTH:g} mean radii has no core region wide enough to measure; "
                "use more particles, a smaller core_margin or a periodic boundary"))
        out["core_packing_density"] = core
        out["wall_density_deficit"] = 0.0 if final.periodic else \
            1.0 - final.packing_density / core
    if "wall_density" in want and not final.periodic:
        out["wall_density"] = st.wall_density_profile(final, layer=settings["profile_layer"],
                                                      depth=settings["profile_depth"])
    if want & {"contact_number", "contact_frequency", "mean_radius_by_contacts",
               "particle_contacts", "contact_counted"}:
        contacts, counted = st.contact_numbers(final, gap_tolerance=settings["contact_gap"],
                                               wall_margin=settings["contact_wall_margin"])
        out["contacts"], out["counted"] = contacts, counted
        out["contact_number"] = float(contacts[counted].mean()) if counted.any() else math.nan
        if not counted.any():
            undefined.append((
                "contact_number",
                f"no particle lies contact_wall_margin = {settings['contact_wall_margin']:g} "
                "own radii or more from every wall, and only those are counted (Appendix 1); "
                "use more particles, a smaller contact_wall_margin or a periodic boundary"))
    if want & {"isotropy_chi2", "isotropy_p_value", "octant_count"}:
        try:
            out["isotropy"] = st.isotropy_test(final, margin=settings["isotropy_margin"])
        except ParameterError:  # a box too thin for a central region, or none in it: NaN
            out["isotropy"] = None
            undefined.append((
                "isotropy_chi2, isotropy_p_value",
                f"the central region, isotropy_margin = {settings['isotropy_margin']:g} mean "
                "radii inside the walls, is empty or holds no centre; use more particles, a "
                "smaller isotropy_margin or a periodic boundary"))
    out["wall_time"] = time.perf_counter() - start
    return out


def warn_unconverged(study: str, packings: Iterable[tuple], *,
                     consequence: str = "'converged' is 0 for them in the Dataset") -> None:
    """One :class:`~solderpaste.core.relaxation.RelaxationConvergenceWarning` for the packings
    of a study that ended above their tolerance, if any: how many, the worst, what it means
    for the study (``consequence``) and what to change. ``packings``: the
    :func:`convergence_verdict` of each. Given by the parent process, where the results come
    together: a warning in a process or dask worker would not reach the user."""
    from solderpaste.core.relaxation import RelaxationConvergenceWarning

    rows = list(packings)
    bad = [r for r in rows if not r[0]]
    if not bad:
        return
    known = [r for r in bad if math.isfinite(r[1] / r[2])]  # a stored packing may not say
    worst = max(known, key=lambda r: r[1] / r[2]) if known else None
    how = (f"the worst with a mean relative overlap of {worst[1]:.3g} at its last check, "
           f"tolerance {worst[2]:g}; " if worst else "")
    advice = joined_advice(rows)
    warnings.warn(f"{study}: {len(bad)} of {len(rows)} packings ended above their tolerance "
                  f"({how}{consequence})" + (f": {advice}." if advice else "."),
                  RelaxationConvergenceWarning, stacklevel=3)


def warn_undefined(study: str, packings: Iterable[Iterable[tuple[str, str]]]) -> None:
    """One :class:`~solderpaste.core.errors.UndefinedStatisticWarning` for the statistics that
    are NaN in some of a study's packings, if any: which, in how many, why (the first
    packing's reason) and what to change. ``packings``: the ``undefined`` list of each
    :func:`pack_point` result. Given by the parent process, as :func:`warn_unconverged` is."""
    from solderpaste.core.errors import UndefinedStatisticWarning

    rows = [list(row) for row in packings]
    seen: dict[str, list] = {}
    for row in rows:
        for names, why in row:
            seen.setdefault(names, [0, why])[0] += 1
    if not seen:
        return
    said = "; ".join(f"{names} NaN in {count} of {len(rows)} packings: {why}"
                     for names, (count, why) in seen.items())
    warnings.warn(f"{study}: {said}.", UndefinedStatisticWarning, stacklevel=3)


def warn_starts(study: str, packings: Iterable[tuple]) -> None:
    """One :class:`~solderpaste.core.relaxation.RelaxationStartWarning` for the packings of a
    study whose start set their density, if any: how many, and each distinct
    :meth:`~solderpaste.core.relaxation.RelaxationAlgorithm.start_advice` once. ``packings``:
    the :func:`convergence_verdict` of each. Given by the parent process, as
    :func:`warn_unconverged` is."""
    from solderpaste.core.relaxation import RelaxationStartWarning

    rows = [r[4] for r in packings]
    said = [a for a in rows if a]
    if said:
        warnings.warn(f"{study}: {len(said)} of {len(rows)} packings "
                      + "; ".join(dict.fromkeys(said)) + ".", RelaxationStartWarning,
                      stacklevel=3)


def joined_advice(packings: Iterable[tuple]) -> str:
    """What the relaxations of the unconverged ``packings`` (:func:`convergence_verdict`) say
    to change, each distinct advice once ('' if none)."""
    return "; ".join(dict.fromkeys(r[3] for r in packings if not r[0] and r[3]))


def convergence_verdict(res: dict[str, Any]) -> tuple[bool, float, float, str, str]:
    """A :func:`pack_point` result as :func:`warn_unconverged` takes it: ``(converged, mean
    relative overlap at the last check, tolerance, what to change, what the start set)`` (the
    last for :func:`warn_starts`).

    The overlap is that of the algorithm's last check where it records one (the relocation's
    ``last_check_overlap``): a relocation whose last check fails still expands the box, which
    lowers the final mean overlap unchecked, so ``final_mean_overlap`` may read below the
    tolerance of a packing that did not converge. Elsewhere it is the final one."""
    hist = res["history"]
    checked = hist.counters.get("last_check_overlap", hist.final_mean_overlap)
    return (bool(hist.converged), float(checked), hist.tolerance, res["advice"], res["start"])


def _settings(scene: Scene) -> dict[str, Any]:
    p = scene.parameters
    keys = ("boundary", "initial_density", "tolerance", "box_shape", "max_sweeps",
            "contact_gap", "contact_wall_margin", "core_margin", "isotropy_margin",
            "profile_layer", "profile_depth")
    out = {k: p[k] for k in keys if k in p}
    out["box_shape"] = tuple(out.get("box_shape", (1.0, 1.0, 1.0)))
    if len(out["box_shape"]) != 3:
        raise SceneError(f"box_shape = {list(out['box_shape'])} must be three proportions "
                         "L, W, H.")
    for key, default in (("max_sweeps", None), ("contact_gap", 1e-2),
                         ("contact_wall_margin", 1.75), ("core_margin", 5.0),
                         ("isotropy_margin", 1.75), ("profile_layer", 0.25),
                         ("profile_depth", 6.0)):
        out.setdefault(key, default)
    return out


def _model(scene: Scene, kind: str, study: Study) -> tuple[str, dict[str, Any]]:
    """The scene's one ``kind`` model of ``study`` as (name, parameters); a swept parameter
    is refused, saying what ``study`` sweeps and where the sweep can be run instead."""
    choice = scene.models[kind][0]
    if not choice.sweeps:
        return choice.name, dict(choice.params)
    swept = ", ".join(choice.sweeps)
    each = "one value" if len(choice.sweeps) == 1 else "one value each"
    can = sorted(study.sweepable)
    if any(slot.kind == "distribution" and slot.swept_dimensions for slot in study.model_slots):
        can.append("the powders' numeric parameters")
    sweeps = f"{study.name} sweeps {' and '.join(can)}" if can else \
        f"{study.name} sweeps nothing"
    if kind == "relaxation":
        raise SceneError(
            f"{study.name}: relaxation {choice.label()!r} sweeps {swept}, but relaxation "
            f"parameters cannot be swept in {study.name} ({sweeps}). Give {swept} {each}; to "
            "compare relaxation settings, run relaxation-comparison with one [models] "
            "relaxation table per setting.")
    raise SceneError(
        f"{study.name}: {kind} {choice.label()!r} sweeps {swept}, but {study.name} packs one "
        f"powder ({sweeps}). Give {swept} {each}, or sweep the powder's parameters in "
        "packing-sweep.")


def _model_attrs(scene: Scene) -> dict[str, Any]:
    out = {}
    for kind in ("distribution", "relaxation"):
        choices = scene.models.get(kind, [])
        if choices:
            out[f"{kind}_models"] = json.dumps(
                [{"name": c.name, "label": c.label(),
                  "parameters": {k: v for k, v in c.params.items() if not hasattr(v, "values")}}
                 for c in choices], sort_keys=True)
    return out


# -- the packing study ----------------------------------------------------------------------------
class PackingStudy(Study):
    """One random packing of a powder (Figure 5.17, Table 5.1, Figures 5.20, 5.21).

    Variables (each only if asked for): ``radius(particle)`` [m] and ``powder_radius``
    (as sampled, before 'grow'), ``centre(particle, axis)`` [m], ``box(axis)`` [m],
    ``packing_density``, ``powder_packing_density``, ``core_packing_density``,
    ``wall_density_deficit``, ``wall_density(wall_distance)``, ``contact_number`` (the mean),
    ``particle_contacts(particle)``, ``contact_frequency(contacts)``,
    ``mean_radius_by_contacts(contacts)``, ``size_frequency(size_class)``, the isotropy test
    (``isotropy_chi2``, ``isotropy_p_value``, ``octant_count(octant)``), and the history
    over ``sweep``: ``mean_relative_overlap``, ``max_relative_overlap``, ``overlap_count``,
    ``box_size(sweep, axis)``, ``sweep_packing_density``, ``elapsed_time``; with
    ``wall_time``, ``final_mean_overlap`` (the error estimate), ``sweeps`` and ``converged``.
    """

    name = "packing"
    summary = "One random packing: positions, density, contacts, histograms and history"
    title = "Random packing of a solder powder (thesis 5.3, 5.4.1)"
    model_slots = _SLOTS
    model_options = (_LABEL,)
    parameters = (_N, _BOUNDARY, _RHO0, _TOL, _SHAPE, _MAX_SWEEPS, _GAP, _WALL, _CORE, _ISO,
                  _LAYER, _DEPTH, _CLASSES)
    sweepable = frozenset()
    outputs = (
        _o("radius", "m", "particle radius", "radius in the final packing"),
        _o("powder_radius", "m", "sampled particle radius",
           "the radius as drawn from the distribution, before Appendix 1's 'grow'"),
        _o("centre", "m", "particle centre", "centre coordinates in the box"),
        _o("box", "m", "box size", "final box lengths L, W, H"),
        _O_RHO, _O_POWDER, _O_CORE, _O_DEFICIT,
        _o("wall_density", "1", "packing density against the distance from the nearest wall",
           "exact particle volume in shells between boxes profile_layer apart"),
        _O_Z,
        _o("particle_contacts", "1", "contact number of each particle",
           "neighbours of the particle within a gap of contact_gap radii (5.4.1 B)"),
        _o("contact_counted", "1", "whether the particle counts in the contact statistics",
           "1 away from the walls (contact_wall_margin radii), 0 near them"),
        _O_FREQ, _O_RBYZ,
        _o("size_frequency", "1", "number of particles in each size class",
           "Appendix 1's classes of equal width from the smallest to the largest radius "
           "(Table 5.1), of the sampled radii"),
        _o("isotropy_chi2", "1", "chi-squared statistic of the octant counts", "5.3.4"),
        _o("isotropy_p_value", "1", "p-value of the isotropy test",
           "probability of a chi-squared at least as large for uniform centres (5.3.4)"),
        _o("octant_count", "1", "particles in each octant of the central region", "5.3.4"),
        _o("mean_relative_overlap", "1", "mean relative overlap met by the sweep",
           "summed relative overlap over 6N (Appendix 1 check)"),
        _o("max_relative_overlap", "1", "largest relative overlap met by the sweep",
           "the largest (r_i + r_j - l_ij)/r_i of the overlapping neighbours the sweep met "
           "(5.3.2 A)"),
        _o("overlap_count", "1", "overlaps met by the sweep",
           "overlapping neighbours met, each pair from both sides"),
        _o("box_size", "m", "box size after the sweep",
           "the box lengths L, W, H at the end of each sweep: how the box shrinks as the "
           "packing densifies"),
        _o("sweep_packing_density", "1", "packing density after the sweep, sampled radii",
           "(5.22) with the radii as sampled: the box's history, so its last value is "
           "powder_packing_density's, not packing_density's (which has the radii 'grow' "
           "enlarged)"),
        _o("elapsed_time", "s", "time since the relaxation started",
           "wall-clock time at the end of each sweep"),
        _O_WALL, _O_ERR, _O_SWEEPS, _O_CONV,
    )
    default_outputs = (
        "radius", "centre", "box", "packing_density", "powder_packing_density",
        "core_packing_density", "wall_density_deficit", "contact_number", "contact_frequency",
        "mean_radius_by_contacts", "size_frequency", "isotropy_chi2", "isotropy_p_value",
        "mean_relative_overlap", "sweep_packing_density", "wall_time", "final_mean_overlap",
        "sweeps", "converged",
    )
    plots = {
        "cross-section": "solderpaste.plot.packing:plot_cross_section",
        "contacts": "solderpaste.plot.packing:plot_contact_histogram",
        "radius-by-contacts": "solderpaste.plot.packing:plot_radius_by_contacts",
        "history": "solderpaste.plot.packing:plot_history",
        "wall-density": "solderpaste.plot.packing:plot_wall_density",
    }

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.packing.statistics import size_histogram

        settings = _settings(scene)
        dist, relax = _model(scene, "distribution", self), _model(scene, "relaxation", self)
        n = scene.parameters["n_particles"]
        check_packing_size([n])
        wanted = scene.outputs
        # One point: its own relaxation shows the progress bar (map_points' bar needs two).
        # (its one point's key is empty: the packing's stream depends on the seed alone)
        (res,) = map_points(pack_point, [(dist, relax, n, settings, wanted, progress)],
                            executor=executor, seed=scene.seed, progress=False, keys=[()],
                            seeding=scene.seeding, description="packing")
        verdicts = [convergence_verdict(res)]
        warn_unconverged(self.name, verdicts)
        warn_undefined(self.name, [res["undefined"]])
        warn_starts(self.name, verdicts)
        state, hist = res["state"], res["history"]
        o = self.output
        data: dict[str, Any] = {}
        coords: dict[str, Any] = {}

        def put(name, dims, value, **extra):
            if scene.wants(name):
                data[name] = (dims, value, o(name).attrs(**extra))

        put("radius", ("particle",), state.radii)
        put("powder_radius", ("particle",), res["sampled"])
        put("centre", ("particle", "axis"), state.centres)
        put("box", ("axis",), state.box)
        for key in ("packing_density", "powder_packing_density", "core_packing_density",
                    "wall_density_deficit", "contact_number"):
            if key in res:
                put(key, (), float(res[key]))
        if scene.wants("wall_density") and "wall_density" in res:
            dist_, rho = res["wall_density"]
            put("wall_density", ("wall_distance",), rho)
            coords["wall_distance"] = ("wall_distance", dist_, {
                "units": "m", "long_name": "distance from the nearest wall (layer middle)"})
        if "contacts" in res:
            contacts, counted = res["contacts"], res["counted"]
            put("particle_contacts", ("particle",), contacts.astype(np.int64))
            put("contact_counted", ("particle",), counted.astype(np.int8))
            from solderpaste.packing.statistics import contact_histogram, mean_radius_by_contacts
            freq = contact_histogram(contacts, counted)
            k = freq.size
            if scene.wants("contact_frequency") or scene.wants("mean_radius_by_contacts"):
                coords["contacts"] = ("contacts", np.arange(k), {
                    "units": "1", "long_name": "contact number"})
            put("contact_frequency", ("contacts",), freq.astype(np.int64))
            put("mean_radius_by_contacts", ("contacts",),
                mean_radius_by_contacts(state.radii, contacts, counted, size=k))
        if scene.wants("size_frequency"):
            edges, counts = size_histogram(res["sampled"],
                                           classes=scene.parameters["size_classes"])
            put("size_frequency", ("size_class",), counts.astype(np.int64))
            coords["size_class_lower"] = ("size_class", edges[:-1], {
                "units": "m", "long_name": "lower radius of the size class",
                "description": "Appendix 1's classes of equal width from the smallest to the "
                "largest sampled radius (Table 5.1)"})
            coords["size_class_upper"] = ("size_class", edges[1:], {
                "units": "m", "long_name": "upper radius of the size class",
                "description": "Appendix 1's classes of equal width from the smallest to the "
                "largest sampled radius (Table 5.1)"})
        iso = res.get("isotropy")
        if any(scene.wants(v) for v in ("isotropy_chi2", "isotropy_p_value", "octant_count")):
            put("isotropy_chi2", (), math.nan if iso is None else iso["chi2"],
                degrees_of_freedom=7 if iso is None else iso["dof"])
            put("isotropy_p_value", (), math.nan if iso is None else iso["p_value"])
            put("octant_count", ("octant",), np.full(8, -1, np.int64) if iso is None
                else iso["counts"].astype(np.int64))
        history_vars = {
            "mean_relative_overlap": (("sweep",), hist.mean_overlap),
            "max_relative_overlap": (("sweep",), hist.max_overlap),
            "overlap_count": (("sweep",), hist.overlap_count),
            "box_size": (("sweep", "axis"), hist.box),
            "sweep_packing_density": (("sweep",), hist.packing_density),
            "elapsed_time": (("sweep",), hist.elapsed_time),
        }
        for key, (dims, value) in history_vars.items():
            put(key, dims, value)
        if any(scene.wants(k) for k in history_vars):
            coords["sweep"] = ("sweep", np.arange(hist.sweeps), {
                "units": "1", "long_name": "relaxation sweep"})
            coords["sweep_round"] = ("sweep", hist.round, {
                "units": "1", "long_name": "round (outer iteration) of the sweep",
                "description": "the relaxation algorithm's outer iteration the sweep belongs "
                "to"})
        put("wall_time", (), res["wall_time"])
        put("final_mean_overlap", (), hist.final_mean_overlap, tolerance=hist.tolerance)
        put("sweeps", (), int(hist.sweeps))
        put("converged", (), int(hist.converged))
        if any(d == "particle" for v in data.values() for d in v[0]):
            coords["particle"] = ("particle", np.arange(state.n_particles), {
                "units": "1", "long_name": "particle index"})
        if any("axis" in v[0] for v in data.values()):
            coords["axis"] = ("axis", list(AXES), {"long_name": "axis"})
        if any(d == "octant" for v in data.values() for d in v[0]):
            coords["octant"] = ("octant", np.arange(8), {
                "units": "1", "long_name": "octant of the central region (x fastest)"})
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({
            "n_particles": int(n), "boundary": state.boundary, "tolerance": hist.tolerance,
            "initial_density": float(settings["initial_density"]),
            "box_shape": [float(v) for v in settings["box_shape"]],
            "final_box": [float(v) for v in state.box],
            "mean_radius": float(np.mean(res["sampled"])),
            "distribution": scene.models["distribution"][0].label(),
            "relaxation": scene.models["relaxation"][0].label(),
            "relaxation_counters": json.dumps(hist.counters, sort_keys=True),
            **_model_attrs(scene),
        })
        return ds


# -- sweeps over powders, particle numbers and seeds------------------------------------------------
def _union_sweeps(choices, reg) -> dict[str, tuple[list[Any], Parameter]]:
    dims: dict[str, tuple[list[Any], Parameter]] = {}
    for choice in choices:
        specs = {p.name: p for p in reg.load_class(choice.kind, choice.name).parameters}
        for key, sweep in choice.sweeps.items():
            values = list(sweep.values)
            if key in dims:  # one dimension, the union of the values; NaN where not run
                values = sorted(set(dims[key][0]) | set(values))
            if specs[key].kind not in ("float", "int"):
                raise SceneError(f"distribution parameter {key!r} cannot be swept here (only "
                                 "numbers can).")
            dims[key] = (values, specs[key])
    return dims


def _fixed_places(choices, dims, reg) -> list[dict[str, Any]]:
    """For each powder, the value it has, unswept, of each swept dimension's parameter (given
    in the scene or its default), added to that dimension's values: a normal powder of
    std 0.1 beside one sweeping std over [0.05, 0.2] sits at std = 0.1 (NaN at the others),
    not copied to 0.05 and 0.2. A powder without the parameter (equal spheres against std)
    has none: it is the same at every value, and its packings fill the whole dimension."""
    places: list[dict[str, Any]] = []
    for choice in choices:
        own = {}
        names = {p.name for p in reg.load_class(choice.kind, choice.name).parameters}
        unswept = [key for key in dims if key in names and key not in choice.sweeps]
        if unswept:
            fixed = {k: v for k, v in choice.params.items() if k not in choice.sweeps}
            sweeps = choice.sweeps
            model = reg.load(choice.kind, choice.name, **fixed, **{
                k: sw.values[0] for k, sw in sweeps.items()})
            for key in unswept:
                own[key] = model.params[key]
                values, spec = dims[key]
                if own[key] not in values:
                    dims[key] = (sorted(set(values) | {own[key]}), spec)
        places.append(own)
    return places


class PackingSweep(Study):
    """Packing density and contact number over powders, particle numbers and seeds.

    Figures 5.16 (density against the particle number: sweep ``n_particles``), 5.18 and 5.19
    (density and contact number against the spread of the radii: sweep a distribution
    parameter such as ``std``, with normal and log-normal powders), each with the spread
    over ``seeds`` independent packings (a ``seed`` dimension; each grid point draws its own
    seed from the scene's). Powders that sweep the same parameter share its dimension, over
    the union of their values; a value a powder does not take is NaN for it.
    """

    name = "packing-sweep"
    summary = "Packing density and contact number over powders, particle numbers and seeds"
    title = "Random packing against the powder (thesis Figures 5.16, 5.18, 5.19)"
    model_slots = (
        ModelSlot("distribution", many=True, required=True,
                  description="the powders (their numeric parameters may be swept)"),
        ModelSlot("relaxation", many=False, required=False, default=("relocation",),
                  description="the relaxation algorithm", swept_dimensions=False),
    )
    model_options = (_LABEL,)
    parameters = (_N, _BOUNDARY, _RHO0, _TOL, _SHAPE, _MAX_SWEEPS, _SEEDS, _GAP, _WALL, _CORE)
    sweepable = frozenset({"n_particles"})
    dataset_names = ("distribution", "distribution_name", "seed", "contacts")
    outputs = (_O_RHO, _O_POWDER, _O_CORE, _O_DEFICIT, _O_Z, _O_FREQ, _O_SPREAD, _O_WALL,
               _O_ERR, _O_SWEEPS, _O_CONV)
    default_outputs = ("packing_density", "powder_packing_density", "contact_number",
                       "radius_relative_std", "wall_time", "final_mean_overlap", "sweeps",
                       "converged")
    plots = {
        "density": "solderpaste.plot.packing:plot_sweep_density",
        "contact-number": "solderpaste.plot.packing:plot_sweep_contact_number",
        "density-vs-number": "solderpaste.plot.packing:plot_density_vs_number",
        "contact-histogram": "solderpaste.plot.packing:plot_sweep_contact_histogram",
    }

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.core.registry import get_registry

        reg = get_registry()
        settings = _settings(scene)
        relax = _model(scene, "relaxation", self)
        choices = scene.models["distribution"]
        sweep_dims = _union_sweeps(choices, reg)
        places = _fixed_places(choices, sweep_dims, reg)
        n_values = list(scene.values("n_particles"))
        check_packing_size(n_values)
        n_seeds = scene.parameters["seeds"]
        wanted = scene.outputs
        tasks, where, keys = [], [], []
        for ci, choice in enumerate(choices):
            for point in choice.points():
                index = tuple(sweep_dims[d][0].index(point[d]) if d in choice.sweeps
                              else sweep_dims[d][0].index(places[ci][d]) if d in places[ci]
                              else slice(None) for d in sweep_dims)
                # a packing's stream: its powder (label), the values it sweeps, N and seed
                # index; the same when other powders, values or seeds join the grid
                own = (("distribution", choice.label()),
                       *((d, point[d]) for d in choice.sweeps))
                for ni, n in enumerate(n_values):
                    for k in range(n_seeds):
                        tasks.append(((choice.name, point), relax, n, settings, wanted))
                        where.append((ci, *index, ni, k))
                        keys.append((*own, ("n_particles", n), ("seed", k)))
        results = map_points(pack_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="packings", keys=keys,
                             seeding=scene.seeding)
        verdicts = [convergence_verdict(res) for res in results]
        warn_unconverged(self.name, verdicts)
        warn_undefined(self.name, [res["undefined"] for res in results])
        warn_starts(self.name, verdicts)
        shape = (len(choices), *[len(v) for v, _ in sweep_dims.values()], len(n_values),
                 n_seeds)
        scalars = [v for v in ("packing_density", "powder_packing_density",
                               "core_packing_density", "wall_density_deficit", "contact_number",
                               "radius_relative_std", "wall_time", "final_mean_overlap",
                               "sweeps", "converged") if scene.wants(v)]
        arrays = {v: np.full(shape, np.nan) for v in scalars}
        freq_rows = []
        for res, idx in zip(results, where):
            hist = res["history"]
            values = {**res, "final_mean_overlap": hist.final_mean_overlap,
                      "sweeps": hist.sweeps, "converged": int(hist.converged)}
            for v in scalars:
                arrays[v][idx] = values.get(v, np.nan)
            if scene.wants("contact_frequency"):
                from solderpaste.packing.statistics import contact_histogram
                freq_rows.append((idx, contact_histogram(res["contacts"], res["counted"])))
        dims = ("distribution", *sweep_dims, "n_particles", "seed")
        data = {v: (dims, arrays[v], self.output(v).attrs()) for v in scalars}
        coords: dict[str, Any] = {
            "distribution": ("distribution", [c.label() for c in choices],
                             {"long_name": "powder"}),
            "distribution_name": ("distribution", [c.name for c in choices],
                                  {"long_name": "registry name of the size distribution",
                                   "description": "the plugin name the powder's size "
                                   "distribution was loaded by"}),
            "n_particles": ("n_particles", np.asarray(n_values, dtype=np.int64),
                            {"units": "1", "long_name": "number of particles"}),
            "seed": ("seed", np.arange(n_seeds), {"units": "1", "long_name": "seed index"}),
        }
        for d, (values, spec) in sweep_dims.items():
            coords[d] = (d, np.asarray(values, dtype=float), {
                "units": spec.units or "1", "long_name": spec.description or d})
        if freq_rows:
            k = max(row.size for _, row in freq_rows)
            # float: a grid point a powder does not sweep holds NaN
            freq = np.full((*shape, k), np.nan)
            for idx, row in freq_rows:
                freq[idx] = 0.0
                freq[idx][..., :row.size] = row
            data["contact_frequency"] = ((*dims, "contacts"), freq,
                                         self.output("contact_frequency").attrs())
            coords["contacts"] = ("contacts", np.arange(k), {"units": "1",
                                                             "long_name": "contact number"})
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({
            "boundary": settings["boundary"], "tolerance": float(settings["tolerance"]),
            "initial_density": float(settings["initial_density"]),
            "box_shape": [float(v) for v in settings["box_shape"]],
            "relaxation": scene.models["relaxation"][0].label(), **_model_attrs(scene),
        })
        return ds


# -- convergence: error against run time------------------------------------------------------------
#: Exponents p the limit fit rho(tol) = rho_inf + c tol^p may take (see tolerance_reference).
LIMIT_EXPONENTS = (0.1, 4.0)
#: The fit is refused where its residuals exceed the scatter of one packing (chi-square per
#: degree of freedom beyond this quantile).
LIMIT_FIT_QUANTILE = 0.99


def _power_fit(t, y):
    """Least squares ``y = a + b (t / t.max())^p`` with ``p`` in :data:`LIMIT_EXPONENTS`
    (``a``, ``b`` linear for each ``p``; ``p`` on a grid, then refined): ``(a, b, p, ssr)``."""
    import numpy as np
    from scipy.optimize import minimize_scalar

    s = t / t.max()

    def fit(p):
        design = np.column_stack([np.ones_like(s), s ** p])
        coef = np.linalg.lstsq(design, y, rcond=None)[0]
        r = y - design @ coef
        return float(r @ r), coef

    grid = np.geomspace(*LIMIT_EXPONENTS, 200)
    ssr = np.array([fit(p)[0] for p in grid])
    k = int(np.argmin(ssr))
    p = float(grid[k])
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    found = minimize_scalar(lambda q: fit(q)[0], bounds=(lo, hi), method="bounded",
                            options={"xatol": 1e-8 * hi})
    if found.fun < ssr[k]:
        p = float(found.x)
    q, (a, b) = fit(p)
    return float(a), float(b), p, q


def tolerance_reference(values, converged, tolerances):
    """The tolerance-0 limit of a statistic, per seed, with its uncertainty.

    The limit is what the error from the tolerance is measured against. The same initial
    packing relaxed to several tolerances gives the statistic ``y(tol, seed)``. Where at
    least three tolerances have every seed converged, the seed mean over those tolerances is
    fitted by ``y(tol) = y_inf + c tol^p`` (least squares, p in :data:`LIMIT_EXPONENTS`). The
    fit is sound when p lies inside its bounds and, with residual degrees of freedom and two
    or more seeds, the residuals are no larger than the scatter of one packing allows (their
    chi-square below its :data:`LIMIT_FIT_QUANTILE` quantile). Then each seed's reference is its
    value at the tightest such tolerance minus the fitted tail ``c tol^p`` there. Otherwise
    nothing is extrapolated and the reference is each seed's value at the tightest tolerance
    given, so that the error there is 0 by construction.

    The relaxation is chaotic: the same packing relaxed to a slightly different tolerance
    ends a little denser or looser. That scatter of one packing's statistic between
    tolerances (the seed x tolerance interaction of a two-way layout; with one seed the fit's
    residuals) is the floor below which no tolerance error can be resolved, and it is part
    of the reference's uncertainty. The uncertainty is the square root of the sum of the
    squares of that floor and of the extrapolated tail's own standard error (the fit's
    covariance, scaled by the larger of the floor over sqrt(seeds) and the residual scatter).
    Where nothing is extrapolated, the last seed-mean step between the two tightest
    tolerances replaces the tail's standard error: the statistic may still move by as much
    below the tightest tolerance (an estimate, not a bound); with one seed and no fit the
    floor is unknown and the step alone is given, and with one tolerance nothing (NaN).

    Parameters
    ----------
    values, converged : array_like, shape (..., K, S)
        The statistic and whether each relaxation converged (1/0), for ``K`` tolerances
        (loosest first) and ``S`` seeds; NaN values count as not converged.
    tolerances : array_like, shape (K,)
        The tolerances, falling.

    Returns
    -------
    reference : ndarray, shape (..., S)
        Each seed's estimated limit (units of ``values``).
    uncertainty : ndarray, shape (...)
        Standard uncertainty of one seed's reference (NaN where it cannot be estimated).
    exponent : ndarray, shape (...)
        The fitted ``p``, NaN where nothing was extrapolated.
    """
    import numpy as np
    from scipy.stats import chi2

    y = np.asarray(values, dtype=float)
    done = np.asarray(converged, dtype=float) == 1
    t = np.asarray(tolerances, dtype=float)
    *lead, n_tol, n_seeds = y.shape
    reference = np.empty((*lead, n_seeds))
    uncertainty = np.full(tuple(lead), np.nan)
    exponent = np.full(tuple(lead), np.nan)
    for idx in np.ndindex(*lead):
        yi = y[idx]
        reference[idx] = yi[-1]
        ok = np.all(done[idx] & np.isfinite(yi), axis=1)
        yk, tk = yi[ok], t[ok]
        k = yk.shape[0]
        floor = math.nan
        if k >= 2 and n_seeds >= 2:
            inter = yk - yk.mean(axis=1, keepdims=True) - yk.mean(axis=0) + yk.mean()
            floor = math.sqrt(float(np.sum(inter ** 2)) / ((k - 1) * (n_seeds - 1)))
        if k >= 3:
            a, b, p, ssr = _power_fit(tk, yk.mean(axis=1))
            dof = k - 3
            residual = math.sqrt(ssr / dof) if dof else math.nan
            if n_seeds == 1:
                floor = residual
            noise = max((v for v in (floor / math.sqrt(n_seeds), residual)
                         if math.isfinite(v)), default=math.nan)
            inside = LIMIT_EXPONENTS[0] * 1.01 < p < LIMIT_EXPONENTS[1] / 1.01
            # residuals against the scatter of a seed mean (testable with seeds and dof); the
            # fit itself resolves p to about 1e-8, so no scatter reads as less than 1e-9
            scatter = max(floor / math.sqrt(n_seeds), 1e-9 * float(np.max(np.abs(yk))))
            fits = not (dof and n_seeds > 1 and math.isfinite(floor)) or \
                ssr <= scatter ** 2 * chi2.ppf(LIMIT_FIT_QUANTILE, dof)
            if inside and fits:
                s = tk / tk.max()
                jac = np.column_stack([np.ones_like(s), s ** p, b * s ** p * np.log(s)])
                anchor = s[-1]
                tail = b * anchor ** p
                grad = np.array([0.0, anchor ** p, b * anchor ** p * math.log(anchor)])
                try:
                    cov = np.linalg.inv(jac.T @ jac) * noise ** 2
                    tail_var = float(grad @ cov @ grad)
                except np.linalg.LinAlgError:
                    tail_var = math.nan
                reference[idx] = yk[-1] - tail
                uncertainty[idx] = math.sqrt(floor ** 2 + tail_var)
                exponent[idx] = p
                continue
        finite = np.all(np.isfinite(yi), axis=1)
        if not math.isfinite(floor) and n_seeds >= 2 and finite.sum() >= 2:
            yf = yi[finite]  # converged or not: the scatter between the tolerances given
            inter = yf - yf.mean(axis=1, keepdims=True) - yf.mean(axis=0) + yf.mean()
            floor = math.sqrt(float(np.sum(inter ** 2)) / ((yf.shape[0] - 1) * (n_seeds - 1)))
        if n_tol >= 2:
            step = float(abs(np.mean(yi[-1]) - np.mean(yi[-2])))  # NaN if either is
            # one seed and no fit: the floor is unknown, the step alone is said
            uncertainty[idx] = math.hypot(floor if math.isfinite(floor) else 0.0, step)
    return reference, uncertainty, exponent


def convergence_point(dist, relax, n_particles: int, tolerances, settings, wanted, *,
                      seed=None) -> list[dict[str, Any]]:
    """One (N, seed) point of ``packing-convergence``: the same initial packing relaxed to each
    tolerance (the stream restarts from ``seed`` for each, so only the stopping rule differs)."""
    out = []
    for tol in tolerances:
        res = pack_point(dist, relax, n_particles, {**settings, "tolerance": tol}, wanted,
                         seed=seed)
        hist = res["history"]
        out.append({"packing_density": res["packing_density"],
                    "contact_number": res.get("contact_number", math.nan),
                    "wall_time": res["wall_time"],
                    "relaxation_time": hist.wall_time,
                    "sweeps": hist.sweeps, "final_mean_overlap": hist.final_mean_overlap,
                    "converged": int(hist.converged), "verdict": convergence_verdict(res),
                    "undefined": res["undefined"]})
    return out


class PackingConvergence(Study):
    """Density and contact number against the overlap tolerance and the particle number, with
    the wall time of each: error against run time.

    For each particle number and seed the same initial packing is relaxed to every
    tolerance. The tolerance error of a result is its distance from the estimated limit of
    zero tolerance, same N and seed (``density_reference``, ``contact_number_reference``:
    see :func:`tolerance_reference`): extrapolated by ``rho(tol) = rho_inf + c tol^p`` where
    three or more converged tolerances allow a sound fit (``*_reference_exponent`` is then
    p), else the result at the tightest tolerance (the exponent is NaN, and the error there
    is 0 by construction). Each reference has its uncertainty (``*_reference_uncertainty``),
    which includes the chaotic scatter of one packing between tolerances: the floor below
    which no tolerance error is resolved. The statistical error is the standard error over
    the seeds; the particle-number error is the difference of the seed-mean from that of the
    largest N (the finite-size effect of Figure 5.16), 0 there by construction.
    """

    name = "packing-convergence"
    summary = "Density and contact number against the overlap tolerance and N, with wall time"
    title = "Convergence of the random packing: error against run time"
    model_slots = _SLOTS
    model_options = (_LABEL,)
    parameters = (
        Parameter("n_particles", [1000, 3000], "1", "particle numbers (1000 ... 10^6)",
                  kind="int", low=2, high=10 ** 8),
        Parameter("tolerance", [1e-2, 1e-3, 1e-4], "1", "overlap tolerances d-epsilon",
                  low=0.0, high=1.0, low_inclusive=False),
        _BOUNDARY, _RHO0, _SHAPE, _MAX_SWEEPS, _SEEDS, _GAP, _WALL,
    )
    sweepable = frozenset({"n_particles", "tolerance"})
    outputs = (
        _O_RHO, _O_Z, _O_WALL,
        _o("relaxation_time", "s", "wall-clock time of the relaxation alone",
           "the time the relaxation algorithm itself ran, as its history records it "
           "(wall_time adds the rest of the packing)"),
        _O_SWEEPS, _O_ERR, _O_CONV,
        density_tolerance_error_output("N and seed"),
        _o("contact_number_tolerance_error", "1", "contact number error from the tolerance",
           "|z - contact_number_reference|, same N and seed (as density_tolerance_error)"),
        *density_reference_outputs("N and seed"),
        _o("contact_number_reference", "1", "contact number limit of zero tolerance",
           "as density_reference, for the mean contact number"),
        _o("contact_number_reference_uncertainty", "1",
           "standard uncertainty of contact_number_reference",
           "as density_reference_uncertainty"),
        _o("contact_number_reference_exponent", "1",
           "exponent p of the contact number's limit fit", "as density_reference_exponent"),
        _o("density_standard_error", "1", "standard error of the packing density over seeds",
           "sample standard deviation of rho over the seeds over sqrt(seeds), at each N and "
           "tolerance (NaN with one seed)"),
        _o("density_number_error", "1", "packing density difference from the largest N",
           "|mean over seeds of rho - that at the largest n_particles| (finite-size effect); "
           "0 at the largest N by construction, uncertain by the density_standard_error of "
           "both"),
    )
    default_outputs = ("packing_density", "contact_number", "wall_time", "sweeps",
                       "final_mean_overlap", "density_tolerance_error",
                       "contact_number_tolerance_error", "density_reference",
                       "density_reference_uncertainty", "density_reference_exponent",
                       "contact_number_reference", "contact_number_reference_uncertainty",
                       "contact_number_reference_exponent", "density_standard_error",
                       "density_number_error")
    plots = {
        "convergence": "solderpaste.plot.packing:plot_convergence",
        "density-vs-number": "solderpaste.plot.packing:plot_convergence_vs_number",
    }

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        settings = _settings(scene)
        dist, relax = _model(scene, "distribution", self), _model(scene, "relaxation", self)
        n_values = list(scene.values("n_particles"))
        check_packing_size(n_values)
        tolerances = sorted(scene.values("tolerance"), reverse=True)
        n_seeds = scene.parameters["seeds"]
        need_contacts = any(scene.wants(v) for v in (
            "contact_number", "contact_number_tolerance_error", "contact_number_reference",
            "contact_number_reference_uncertainty", "contact_number_reference_exponent"))
        wanted = ("contact_number",) if need_contacts else ()
        tasks = [(dist, relax, n, tolerances, settings, wanted)
                 for n in n_values for _ in range(n_seeds)]
        # (the tolerances share their point's stream: the same packing, stopped differently)
        keys = [(("n_particles", n), ("seed", k)) for n in n_values for k in range(n_seeds)]
        results = map_points(convergence_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="convergence", keys=keys,
                             seeding=scene.seeding)
        packings = [row for rows in results for row in rows]
        warn_unconverged(self.name, [row["verdict"] for row in packings])
        warn_undefined(self.name, [row["undefined"] for row in packings])
        warn_starts(self.name, [row["verdict"] for row in packings])
        shape = (len(n_values), len(tolerances), n_seeds)
        keys = ("packing_density", "contact_number", "wall_time", "relaxation_time", "sweeps",
                "final_mean_overlap", "converged")
        arr = {k: np.full(shape, np.nan) for k in keys}
        for t, rows in enumerate(results):
            ni, k = divmod(t, n_seeds)
            for ti, row in enumerate(rows):
                for key in keys:
                    arr[key][ni, ti, k] = row[key]
        rho, z = arr["packing_density"], arr["contact_number"]
        dims = ("n_particles", "tolerance", "seed")
        data: dict[str, Any] = {}
        for key in keys:
            if scene.wants(key):
                data[key] = (dims, arr[key], self.output(key).attrs())
        for values, stem in ((rho, "density"), (z, "contact_number")):
            names = [f"{stem}_tolerance_error", f"{stem}_reference",
                     f"{stem}_reference_uncertainty", f"{stem}_reference_exponent"]
            if not any(scene.wants(v) for v in names):
                continue
            ref, unc, power = tolerance_reference(values, arr["converged"], tolerances)
            for name, dim, value in zip(names, (dims, ("n_particles", "seed"),
                                                ("n_particles",), ("n_particles",)),
                                        (np.abs(values - ref[:, None, :]), ref, unc, power)):
                if scene.wants(name):
                    data[name] = (dim, value, self.output(name).attrs())
        if scene.wants("density_standard_error"):
            se = (np.std(rho, axis=2, ddof=1) / math.sqrt(n_seeds) if n_seeds > 1
                  else np.full(shape[:2], np.nan))
            data["density_standard_error"] = (("n_particles", "tolerance"), se,
                                              self.output("density_standard_error").attrs())
        if scene.wants("density_number_error"):
            mean = rho.mean(axis=2)
            largest = int(np.argmax(n_values))  # the scene's order, not necessarily rising
            data["density_number_error"] = (("n_particles", "tolerance"),
                                            np.abs(mean - mean[largest:largest + 1, :]),
                                            self.output("density_number_error").attrs())
        coords = {
            "n_particles": ("n_particles", np.asarray(n_values, dtype=np.int64),
                            {"units": "1", "long_name": "number of particles"}),
            "tolerance": ("tolerance", np.asarray(tolerances, dtype=float),
                          {"units": "1", "long_name": "overlap tolerance d-epsilon"}),
            "seed": ("seed", np.arange(n_seeds), {"units": "1", "long_name": "seed index"}),
        }
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({
            "boundary": settings["boundary"],
            "initial_density": float(settings["initial_density"]),
            "box_shape": [float(v) for v in settings["box_shape"]],
            "distribution": scene.models["distribution"][0].label(),
            "relaxation": scene.models["relaxation"][0].label(), **_model_attrs(scene),
        })
        return ds
