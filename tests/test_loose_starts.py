"""A relocation started at or below the density its powder packs to only moves particles
apart: it needs no expansion and keeps the initial density (thesis 5.3.2: the initial density
should be higher than the maximum packing density). The algorithm says so, and the studies
give one warning with how many of their packings it concerns."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import solderpaste
from solderpaste.cli import main
from solderpaste.core.relaxation import RelaxationStartWarning, generate_collective
from solderpaste.packing.relocation import RelocationAlgorithm
from solderpaste.studies.packing import warn_starts

#: A quick relaxation for tests: the thesis' algorithm with fewer sweeps per round.
QUICK = {"name": "relocation", "first_pass_blocks": 3, "blocks_per_round": 3,
         "settle_rounds": 2, "settle_blocks": 3}


def scene(initial_density, study="packing", **parameters):
    return {"study": study, "seed": 4,
            "models": {"distribution": {"name": "equal", "radius": "10 um"},
                       "relaxation": QUICK},
            "parameters": {"n_particles": 300, "tolerance": 1e-3,
                           "initial_density": initial_density, **parameters},
            "outputs": {"variables": ["packing_density", "powder_packing_density",
                                      "converged"]}}


def start_warnings(record):
    return [str(w.message) for w in record if issubclass(w.category, RelaxationStartWarning)]


@pytest.mark.parametrize("density, loose", [(0.3, True), (0.8, False)])
def test_the_relocation_says_when_its_start_set_the_density(density, loose):
    rng = np.random.default_rng(2)
    state = generate_collective(np.full(300, 1e-5), rng, initial_density=density)
    algorithm = RelocationAlgorithm(**{k: v for k, v in QUICK.items() if k != "name"})
    final, history = algorithm.relax(state, rng, tolerance=1e-3)
    assert history.converged
    assert (history.counters["expansions"] == 0) is loose
    advice = algorithm.start_advice(history)
    if loose:
        # the box is the one it started in, so only 'grow' moved the density off the start's
        np.testing.assert_array_equal(final.box, state.box)
        assert "raise initial_density" in advice and "5.3.2" in advice
    else:
        assert advice == ""


def test_a_tolerance_above_the_start_s_overlaps_is_said_too():
    # from the thesis' 0.8, the first check passes at a tolerance of 0.5: the density is 0.8
    with pytest.warns(RelaxationStartWarning) as record:
        ds = solderpaste.run(scene(0.8, tolerance=0.5))
    (message,) = start_warnings(record)
    assert "tighten the tolerance" in message
    assert float(ds["powder_packing_density"]) == pytest.approx(0.8, rel=1e-9)


def test_the_packing_study_warns_once_and_the_thesis_start_does_not():
    with pytest.warns(RelaxationStartWarning) as record:
        ds = solderpaste.run(scene(0.3))
    (message,) = start_warnings(record)
    assert message.startswith("packing: 1 of 1 packings passed their overlap check without "
                              "expanding the box once")
    assert "raise initial_density (0.8 in the thesis) or tighten the tolerance" in message
    assert float(ds["powder_packing_density"]) == pytest.approx(0.3, rel=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RelaxationStartWarning)
        solderpaste.run(scene(0.8))


def test_the_studies_of_many_packings_count_them():
    sweep = scene(0.3, study="packing-sweep", seeds=2)
    with pytest.warns(RelaxationStartWarning) as record:
        solderpaste.run(sweep)
    (message,) = start_warnings(record)
    assert message.startswith("packing-sweep: 2 of 2 packings passed")
    conv = scene(0.3, study="packing-convergence", seeds=1, n_particles=[300],
                 tolerance=[1e-2, 1e-3])
    conv["outputs"]["variables"] = ["packing_density", "converged"]
    with pytest.warns(RelaxationStartWarning) as record:
        solderpaste.run(conv)
    (message,) = start_warnings(record)
    assert message.startswith("packing-convergence: 2 of 2 packings passed")


def test_an_algorithm_that_compacts_its_packing_has_nothing_to_say():
    comparison = {"study": "relaxation-comparison", "seed": 3,
                  "models": {"distribution": {"name": "equal", "radius": "10 um"},
                             "relaxation": [QUICK, {"name": "jodrey-tory",
                                                    "contraction_rate": 50.0}]},
                  "parameters": {"n_particles": 100, "tolerance": [1e-2], "seeds": 1,
                                 "initial_density": 0.3}}
    with pytest.warns(RelaxationStartWarning) as record:
        solderpaste.run(comparison)
    (message,) = start_warnings(record)
    assert message.startswith("relaxation-comparison: 1 of 2 packings passed")


@pytest.mark.parametrize("study, extra", [
    # (a paste of a packing this loose holds less metal than the default solid fraction)
    ("microstructure", {"solid_fraction": 0.2}),
    ("powder-viscosity", {"phi": [0.3], "seeds": 1}),
    ("pair-forces", {"solid_fraction": 0.2, "seeds": 1}),
])
def test_the_studies_of_the_powder_chain_say_it_too(study, extra):
    chain = {"study": study, "seed": 4,
             "models": {"distribution": [{"name": "equal", "radius": "10 um",
                                          "label": "equal"}],
                        "relaxation": QUICK},
             "parameters": {"n_particles": 300, "tolerance": 1e-3, "initial_density": 0.3,
                            **extra}}
    if study == "powder-viscosity":
        chain["models"]["viscosity"] = "sengun"
    if study == "pair-forces":
        chain["models"]["resistance"] = "thesis-asymptote"
    if study == "microstructure":
        chain["models"]["distribution"] = chain["models"]["distribution"][0]
    with pytest.warns(RelaxationStartWarning) as record:
        solderpaste.run(chain)
    (message,) = start_warnings(record)
    assert message.startswith(f"{study}: 1 of 1 packings passed their overlap check")


def test_warn_starts_says_each_advice_once_from_the_verdicts():
    with pytest.warns(RelaxationStartWarning) as record:
        warn_starts("some-study", [(True, 0.0, 1e-4, "", "said so"), (True, 0.0, 1e-4, "", ""),
                                   (True, 0.0, 1e-4, "", "said so")])
    assert start_warnings(record) == ["some-study: 2 of 3 packings said so."]
    with warnings.catch_warnings():
        warnings.simplefilter("error", RelaxationStartWarning)
        warn_starts("some-study", [(True, 0.0, 1e-4, "", "")] * 2)
        warn_starts("some-study", [])


def test_the_command_line_prints_it_as_one_line(tmp_path, capsys):
    path = tmp_path / "loose.toml"
    path.write_text('study = "packing"\nseed = 4\n[models]\n'
                    'distribution = {name = "equal", radius = "10 um"}\n'
                    '[parameters]\nn_particles = 300\ntolerance = 1e-3\n'
                    'initial_density = 0.3\n'
                    '[outputs]\nvariables = ["packing_density"]\n')
    assert main(["run", str(path), "-o", str(tmp_path / "loose.nc"), "-q"]) == 0
    err = capsys.readouterr().err
    (line,) = [ln for ln in err.splitlines() if "initial_density" in ln]
    assert line.startswith("solderpaste: warning: packing: 1 of 1 packings passed")
