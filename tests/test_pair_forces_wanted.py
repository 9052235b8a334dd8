"""The pair-forces and microstructure-family studies compute only what a scene asks for.

For every output (and a few sets of them) a run that asks for it alone gives the variables of
a run of every output, bit for bit, with the warnings of the stages it does; spies on the
stages show the ones it skips (the dispersal, the neighbour pairs, the pair forces, the
statistics and packings of the microstructure family)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste.core.dataset import strip_timings
from solderpaste.core.errors import ParameterError, UndefinedStatisticWarning
from solderpaste.core.registry import get_registry
from solderpaste.core.relaxation import PackingState
from solderpaste.core.resistance import LubricationRangeWarning
from solderpaste.hydrodynamics import pair_forces as pf
from solderpaste.packing import microstructure as pm
from solderpaste.packing import paste_statistics as ps
from solderpaste.studies import microstructure as sm
from solderpaste.studies import pair_forces as spf

A = 15e-6  # a solder particle radius [m]
QUICK = {"name": "relocation", "first_pass_blocks": 3, "blocks_per_round": 3,
         "settle_rounds": 2, "settle_blocks": 3}
NORMAL = {"name": "normal", "mean": "15 um", "std": "3 um"}
#: The warnings of the force evaluation (said by the study for the forces it evaluated).
FORCE_WARNINGS = (LubricationRangeWarning, pf.UndefinedForceWarning)


def outputs(study: str) -> list[str]:
    return [o.name for o in get_registry().load_class("study", study).outputs]


def run(scene: dict, variables=None):
    """The Dataset and the (category, message) of every warning of a run."""
    if variables is not None:
        scene = {**scene, "outputs": {"variables": list(variables)}}
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        ds = solderpaste.run(scene)
    return ds, [(w.category, str(w.message)) for w in record]


def assert_same_variables(sub, full, variables, *, attrs_left_out=()):
    """``sub`` holds the asked ``variables`` of ``full`` (but the timings), bit for bit, with
    their coordinates and attributes, and the Dataset's attributes."""
    sub, full = strip_timings(sub), strip_timings(full)
    assert set(sub.data_vars) == set(variables) - {"wall_time"}
    for v in sub.data_vars:
        xr.testing.assert_identical(sub[v], full[v])
        if sub[v].dtype.kind in "fciub":  # the bits, -0.0 and NaN payloads too
            assert sub[v].values.tobytes() == full[v].values.tobytes(), v
    left_out = {"solderpaste_scene", *attrs_left_out}
    assert {k: v for k, v in sub.attrs.items() if k not in left_out} == \
        {k: v for k, v in full.attrs.items() if k not in left_out}


class Spy:
    """Counts the calls of a function of a module (monkeypatched) and calls it."""

    def __init__(self, monkeypatch, module, name):
        self.calls = 0
        original = getattr(module, name)

        def spy(*args, **kwargs):
            self.calls += 1
            return original(*args, **kwargs)

        monkeypatch.setattr(module, name, spy)


# -- pair-forces ----------------------------------------------------------------------------------
#: A walled paste with its sphere-wall pairs (the wall pairs beyond 'sphere-wall''s declared
#: range: a LubricationRangeWarning of the forces).
PAIR_SCENE = {"study": "pair-forces", "seed": 5,
              "models": {"distribution": [NORMAL], "relaxation": QUICK,
                         "resistance": "thesis-asymptote"},
              "parameters": {"n_particles": 80, "seeds": 1, "tolerance": 1e-4,
                             "solid_fraction": 0.4, "boundary": "walls", "walls": "include"}}
PAIR_SUBSETS = [[v] for v in outputs("pair-forces")] + [
    ["packing_density", "solid_fraction_achieved"], ["gap", "below_floor"],
    ["within_declared_range_fraction", "wall_within_declared_range_fraction"],
    ["force_along", "gap", "class_pair_ends"], ["class_mean_force_across", "class_mean_gap"]]


@pytest.fixture(scope="module")
def pair_full():
    return run(PAIR_SCENE, outputs("pair-forces"))


def test_the_full_pair_scene_evaluates_forces_beyond_a_declared_range(pair_full):
    ds, said = pair_full
    assert ds["wall_pair_count"].item() > 0 and ds["wall_within_declared_range_fraction"] < 1
    assert any(c is LubricationRangeWarning for c, _ in said)


@pytest.mark.parametrize("variables", PAIR_SUBSETS, ids=",".join)
def test_pair_forces_gives_the_full_runs_variables_with_its_stages_warnings(pair_full,
                                                                            variables):
    full, full_said = pair_full
    ds, said = run(PAIR_SCENE, variables)
    assert_same_variables(ds, full, variables)
    forces = bool(set(variables) & spf._FORCE_OUTPUTS)
    expected = [w for w in full_said if forces or not issubclass(w[0], FORCE_WARNINGS)]
    assert said == expected


@pytest.mark.parametrize("variables, dispersed, paired, forces", [
    (["packing_density", "radius_relative_std", "mean_radius", "wall_time"], 0, 0, 0),
    (["solid_fraction_achieved"], 1, 0, 0),
    (["mean_gap", "class_gap_quantile", "scaled_gap"], 1, 1, 0),
    (["within_declared_range_fraction", "below_floor_count", "tangential_speed"], 1, 1, 0),
    (["mean_force_along"], 1, 1, 1),
])
def test_pair_forces_skips_the_stages_no_asked_output_needs(monkeypatch, variables, dispersed,
                                                             paired, forces):
    spies = [Spy(monkeypatch, pm, "disperse"), Spy(monkeypatch, pf, "neighbour_pairs"),
             Spy(monkeypatch, pf, "pair_forces")]
    run(PAIR_SCENE, variables)
    assert [s.calls for s in spies] == [dispersed, paired, forces]


def test_pair_forces_without_forces_refuses_touching_pairs_as_with_them():
    scene = {**PAIR_SCENE, "parameters": {"n_particles": 60, "seeds": 1, "tolerance": 1e-3,
                                          "boundary": "walls", "walls": "include"}}
    for variables in (["mean_force_along"], ["mean_gap"], ["tangential_speed"]):
        with pytest.raises(ParameterError, match=r"pairs touch or overlap \(gap <= 0\)"):
            run(scene, variables)
    ds, _ = run(scene, ["packing_density"])  # the packing needs no paste
    assert 0.5 < ds["packing_density"].item() < 0.7


def test_the_size_ratio_without_forces_turns_a_pair_round_as_pair_forces_does():
    # radii A and 25 A: lam = 25 beyond the exact series' 20, 1/25 inside (test_pair_forces_audit)
    r = np.array([0.6, 0.8, 0.0])
    centres = np.array([[50 * A] * 3, [50 * A] * 3]) + np.array([[0, 0, 0], 26.2 * A * r])
    state = PackingState([A, 25 * A, 2 * A], np.vstack([centres, [[50 * A, 46.4 * A, 50 * A]]]),
                         [200 * A] * 3, "periodic")
    model = solderpaste.load("resistance", "jeffrey-onishi", terms=64, rtol=1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LubricationRangeWarning)
        out = pf.pair_forces(state, model, shear_rate=10.0, viscosity=0.1, max_gap=1.0)
    p = pf.neighbour_pairs(state, max_gap=1.0)
    lam = spf._size_ratio(p, ~p.is_wall, model)
    assert np.any(lam < 1.0 / 20.0) and np.any(lam > 1.0)  # one pair turned round, one not
    assert lam.tobytes() == out.size_ratio.tobytes()


# -- microstructure ------------------------------------------------------------------------------
MICRO_SCENE = {"study": "microstructure", "seed": 2,
               "models": {"distribution": [NORMAL], "relaxation": QUICK},
               "parameters": {"n_particles": 120, "seeds": 2, "tolerance": 1e-3,
                              "boundary": "periodic", "rdf_max": 2.0,
                              "neighbour_threshold": [0.2, 0.4]}}
MICRO_SUBSETS = [[v] for v in outputs("microstructure")] + [
    ["radius", "packing_density", "separation_factor"], ["centre", "rdf"],
    ["mean_gap", "gap_density", "pair_gap"]]


@pytest.fixture(scope="module")
def micro_full():
    return run(MICRO_SCENE, outputs("microstructure"))


@pytest.mark.parametrize("variables", MICRO_SUBSETS, ids=",".join)
def test_microstructure_gives_the_full_runs_variables(micro_full, variables):
    ds, said = run(MICRO_SCENE, variables)
    assert_same_variables(ds, micro_full[0], variables)
    assert said == micro_full[1]


@pytest.mark.parametrize("variables, dispersed, statistics", [
    # 2 seeds; the thresholds 0.2 and 0.4, pair_threshold 0.3 apart
    (["packing_density", "separation_factor", "radius", "converged", "wall_time"], 0, 0),
    (["centre", "overlap_pairs", "rdf"], 2, 0),
    (["gap_density"], 2, 2),
    (["neighbour_number", "pair_gap"], 1, 1),  # of the first paste only
    (["mean_neighbour_number"], 2, 4),
    (["mean_gap", "gap_density"], 2, 6),
])
def test_microstructure_skips_what_no_asked_output_needs(monkeypatch, variables, dispersed,
                                                          statistics):
    spies = [Spy(monkeypatch, pm, "disperse"), Spy(monkeypatch, ps, "neighbour_statistics"),
             Spy(monkeypatch, ps, "radial_distribution")]
    run(MICRO_SCENE, variables)
    assert [s.calls for s in spies] == [dispersed, statistics, 2 * ("rdf" in variables)]


#: No particle of this walled box counts (wall_margin = 6): its means are NaN.
EMPTY_SCENE = {"study": "microstructure", "seed": 2,
               "models": {"distribution": {"name": "equal", "radius": "15 um"}},
               "parameters": {"n_particles": 60, "tolerance": 1e-3, "boundary": "walls",
                              "rdf_max": 1.0, "wall_margin": 6.0}}


@pytest.mark.parametrize("variables, named", [
    (["mean_neighbour_number", "mean_gap", "gap_density"],
     "mean_neighbour_number, mean_gap, gap_density NaN"),
    (["gap_density"], ": gap_density NaN"),
    (["mean_gap"], ": mean_gap NaN"),
])
def test_microstructure_says_the_nan_statistics_it_computed(variables, named):
    ds, said = run(EMPTY_SCENE, variables)
    assert all(np.isnan(ds[v].values).all() for v in variables)
    undefined = [m for c, m in said if c is UndefinedStatisticWarning]
    assert len(undefined) == 1 and named in undefined[0]


@pytest.mark.parametrize("variables", [["packing_density"], ["neighbour_number"], ["rdf"]])
def test_microstructure_says_nothing_of_statistics_it_did_not_compute(variables):
    _, said = run(EMPTY_SCENE, variables)
    assert not [m for c, m in said if c is UndefinedStatisticWarning]


# -- powder-viscosity and powder-design -----------------------------------------------------------
VISCOSITY_SCENE = {"study": "powder-viscosity", "seed": 2,
                   "models": {"distribution": [NORMAL, {"name": "equal", "radius": "15 um"}],
                              "relaxation": QUICK},
                   "parameters": {"n_particles": 80, "seeds": 2, "tolerance": 1e-3,
                                  "boundary": "periodic", "phi": [0.3, 0.5],
                                  "unconverged": "include"}}


@pytest.fixture(scope="module")
def viscosity_full():
    return run(VISCOSITY_SCENE, outputs("powder-viscosity"))


@pytest.mark.parametrize("variables", [[v] for v in outputs("powder-viscosity")],
                         ids=",".join)
def test_powder_viscosity_gives_the_full_runs_variables(viscosity_full, variables):
    ds, said = run(VISCOSITY_SCENE, variables)
    assert_same_variables(ds, viscosity_full[0], variables)
    assert said == viscosity_full[1]


@pytest.mark.parametrize("variables, calls", [
    (["packing_density", "mean_packing_density", "converged"], 0),
    (["relative_viscosity"], 2), (["max_solid_fraction"], 2),   # per model: the curves
    (["viscosity_ratio_error"], 2),                             # the ratio table
    (["relative_viscosity", "viscosity_ratio"], 4),
])
def test_powder_viscosity_evaluates_only_the_asked_viscosities(monkeypatch, variables, calls):
    spy = Spy(monkeypatch, sm, "_viscosity_of")
    run(VISCOSITY_SCENE, variables)
    assert spy.calls == calls


DESIGN_SCENE = {"study": "powder-design", "seed": 2,
                "models": {"distribution": [NORMAL], "relaxation": QUICK},
                "parameters": {"n_particles": 150, "seeds": 2, "tolerance": 1e-3,
                               "boundary": "walls", "size_ratios": [1.0, 1.5],
                               "large_fractions": [0.3], "unconverged": "include",
                               "size_points": 20}}
#: The optimiser's attributes, which only its outputs make.
BEST = ("best_size_ratio", "best_large_fraction", "best_viscosity", "design_noise")


@pytest.fixture(scope="module")
def design_full():
    return run(DESIGN_SCENE, outputs("powder-design"))


@pytest.mark.parametrize("variables", [[v] for v in outputs("powder-design")] + [
    ["design_viscosity", "relative_viscosity"], ["fraction_outside", "size_density"]],
    ids=",".join)
def test_powder_design_gives_the_full_runs_variables(design_full, variables):
    ds, said = run(DESIGN_SCENE, variables)
    assert_same_variables(ds, design_full[0], variables, attrs_left_out=BEST)
    optimised = bool(set(variables) & {"design_packing_density", "design_viscosity",
                                       "design_viscosity_error", "design_converged",
                                       "indistinguishable"})
    assert {k: ds.attrs.get(k) for k in BEST} == \
        {k: design_full[0].attrs[k] if optimised else None for k in BEST}
    assert said == design_full[1]


@pytest.mark.parametrize("variables, powders, mixtures", [
    (["fraction_outside", "size_density", "design_fraction_outside"], 0, 0),
    (["relative_viscosity"], 1, 0),
    (["indistinguishable"], 0, 1),
    (["design_viscosity", "mean_packing_density"], 1, 1),
])
def test_powder_design_packs_only_the_powders_the_outputs_need(monkeypatch, design_full,
                                                               variables, powders, mixtures):
    # the scene's one powder and its design mixtures inside the window, two seeds each
    n_mixtures = int(np.isfinite(design_full[0]["design_fraction_outside"]).sum())
    assert n_mixtures == 2
    spy = Spy(monkeypatch, sm, "_density_point")
    run(DESIGN_SCENE, variables)
    assert spy.calls == 2 * (powders + mixtures * n_mixtures)
