"""Scenes: parsing, validation before any work, clear errors."""

from __future__ import annotations

import math

import pytest

from solderpaste.core.errors import SceneError
from solderpaste.studies.scene import Sweep, load_scene


def scene(**changes):
    base = {"study": "viscosity-curves", "models": {"viscosity": "mooney"},
            "parameters": {"phi": [0.1, 0.2]}}
    base.update(changes)
    return base


def test_a_grid_becomes_a_sweep_of_num_values():
    s = load_scene(scene(parameters={"phi": {"start": 0.0, "stop": 0.5, "num": 11}}))
    assert isinstance(s.parameters["phi"], Sweep)
    assert len(s.parameters["phi"]) == 11 and s.values("phi")[-1] == 0.5


def test_a_log_grid_is_geometric():
    s = load_scene({"study": "viscosity-work-precision",
                    "parameters": {"rtol": {"start": 1e-3, "stop": 1e-9, "num": 7,
                                            "spacing": "log"}}})
    assert s.values("rtol") == pytest.approx([10.0 ** -k for k in range(3, 10)], rel=1e-12)


def test_model_table_with_a_list_sweeps_that_parameter():
    s = load_scene(scene(models={"viscosity": {"name": "modified-n", "n": [1.0, 1.5, 2.0]}}))
    choice = s.models["viscosity"][0]
    assert choice.sweeps["n"].values == (1.0, 1.5, 2.0)
    assert [p["n"] for p in choice.points()] == [1.0, 1.5, 2.0]


def test_toml_text_and_file_give_the_same_scene(tmp_path):
    text = 'study = "viscosity-curves"\n[models]\nviscosity = "mooney"\n[parameters]\nphi = [0.1]\n'
    path = tmp_path / "s.toml"
    path.write_text(text)
    assert load_scene(text).source == load_scene(path).source


@pytest.mark.parametrize("changes, match", [
    ({"studdy": "x"}, r"unknown top-level key 'studdy'.*Did you mean 'study'"),
    ({"study": "viscosity-curve"}, r"unknown study 'viscosity-curve'.*Did you mean 'viscosity-curves'"),
    ({"models": {"viscosity": "moony"}}, r"unknown viscosity 'moony'.*Did you mean 'mooney'"),
    ({"models": {"viscosity": {"name": "modified-n", "m": 1.5}}}, r"unknown parameter 'm'"),
    ({"models": {"viscosity": {"name": "modified-n", "n": 3.0}}}, r"'n' = 3\.0 is not allowed"),
    ({"models": {"viscosity": {"name": "modified-n", "n": [1.5, 9.0]}}}, r"'n' = 9\.0"),
    ({"models": {"distribution": "normal"}}, r"uses no 'distribution' models"),
    ({"models": {}}, r"needs \[models\] viscosity"),
    ({"parameters": {"phii": [0.1]}}, r"no parameter 'phii'.*Did you mean 'phi'"),
    ({"parameters": {"phi": [0.1, 1.5]}}, r"'phi' = 1\.5 is not allowed"),
    ({"parameters": {"phi": {"start": 0, "stop": 1, "num": 0}}}, r"num .* must be an integer"),
    ({"parameters": {"phi": {"start": 0, "stop": float("inf"), "num": 3}}}, r"finite"),
    ({"parameters": {"phi": {"start": 0, "num": 3}}}, r"lacks stop"),
    ({"parameters": {"outside_domain": "ignore"}}, r"'outside_domain' = 'ignore'"),
    ({"outputs": {"variables": ["relative_viscosty"]}}, r"Did you mean 'relative_viscosity'"),
    ({"outputs": {"plots": ["curve"]}}, r"no figure 'curve'.*Did you mean 'curves'"),
    ({"seed": -1}, r"seed = -1"),
    ({"models": {"viscosity": ["mooney", "mooney"]}}, r"names 'mooney' twice"),
])
def test_bad_scenes_are_refused_with_a_message_naming_the_problem(changes, match):
    with pytest.raises(SceneError, match=match):
        load_scene(scene(**changes))


def test_malformed_toml_names_the_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('study = "viscosity-curves"\n[models]\nviscosity = [mooney]\n')
    with pytest.raises(SceneError, match=r"bad\.toml.*line 3"):
        load_scene(path)


def test_a_missing_scene_file_says_so(tmp_path):
    with pytest.raises(SceneError, match="does not exist"):
        load_scene(tmp_path / "nowhere.toml")


def test_absurd_sweeps_are_refused_before_any_work_with_an_estimate():
    huge = {"start": 0.0, "stop": 0.5, "num": 10**5}
    with pytest.raises(SceneError, match=r"about 1e\+10 grid points"):
        load_scene(scene(parameters={"phi": huge, "phi_m": {"start": 0.55, "stop": 0.6,
                                                            "num": 10**5}}))


@pytest.mark.filterwarnings("error::RuntimeWarning")
@pytest.mark.parametrize("start, stop, num", [
    (0.0, 1.7976931348623157e308, 13),  # k times the step overflows (found by the scene fuzzer)
    (-1.7976931348623157e308, 1.7976931348623157e308, 5),  # the span itself does
    (-1.7976931348623157e308, 1.7976931348623157e308, 1)])
def test_a_linear_grid_across_the_floats_is_finite_ordered_and_keeps_its_ends(start, stop, num):
    from solderpaste.core.parameters import Parameter
    from solderpaste.studies.scene import _grid

    values = _grid({"start": start, "stop": stop, "num": num}, Parameter("x", 0.0, "1", "x"),
                   "test")
    assert len(values) == num and all(map(math.isfinite, values))
    assert values[0] == start and (num == 1 or values[-1] == stop)
    assert values == sorted(values)
    if num == 5:
        assert values[2] == 0.0 and values[1] == -values[3]


@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_a_log_grid_across_the_floats_is_finite_and_keeps_its_ends():
    from solderpaste.core.parameters import Parameter
    from solderpaste.studies.scene import _grid

    table = {"start": 5e-324, "stop": 1.7976931348623157e308, "num": 4, "spacing": "log"}
    values = _grid(table, Parameter("x", 1.0, "1", "x"), "test")
    assert values[0] == 5e-324 and values[-1] == table["stop"]
    assert all(map(math.isfinite, values)) and values == sorted(values)


def test_a_grid_beyond_the_domain_is_refused_by_a_value_it_holds():
    with pytest.raises(SceneError, match=r"'phi' = -1.79769\d*e\+308 is not allowed"):
        load_scene(scene(parameters={"phi": {"start": -1.7976931348623157e308,
                                             "stop": 1.7976931348623157e308, "num": 5}}))


def packing_sweep(**distribution):
    return {"study": "packing-sweep",
            "models": {"distribution": {"name": "normal", "mean": "15 um", **distribution}},
            "parameters": {"n_particles": [200], "seeds": 1, "tolerance": 1e-2,
                           "boundary": "periodic"}}


@pytest.mark.parametrize("raw, match", [
    # found by the audit: both packings ran, the second landed in the first one's slot
    (packing_sweep(std=["1 um", "1 um"]),
     r"distribution model 'normal': parameter 'std' lists the value 1e-06 m more than once: "
     r"items 1 \('1 um'\) and 2 \('1 um'\); a sweep lists each value once"),
    (packing_sweep(std=["1 um", 1e-6]), r"'std' lists the value 1e-06 m .* 2 \(1e-06\)"),
    ({"study": "packing-convergence", "models": {"distribution": "equal"},
      "parameters": {"tolerance": [1e-2, 1e-3, 0.01]}},
     r"study 'packing-convergence': parameter 'tolerance' lists the value 0.01 more than once: "
     r"items 1 \(0.01\) and 3 \(0.01\)"),
    ({"study": "packing-convergence", "models": {"distribution": "equal"},
      "parameters": {"n_particles": [200, 300, 200.0]}},
     r"parameter 'n_particles' lists the value 200 more than once"),
    ({"study": "relaxation-comparison", "models": {"distribution": "equal"},
      "parameters": {"tolerance": [1e-2, 1e-2]}},
     r"study 'relaxation-comparison': parameter 'tolerance' lists the value 0.01"),
    (scene(parameters={"phi": [0.0, 0.3, -0.0]}), r"'phi' lists the value 0 more than once"),
    (scene(models={"viscosity": {"name": "modified-n", "n": [1.5, 2.0, 1.5]}}),
     r"viscosity model 'modified-n': parameter 'n' lists the value 1.5 more than once"),
    (scene(parameters={"phi": {"start": 0.3, "stop": 0.3, "num": 3}}),
     r"the grid \{start = 0.3, stop = 0.3, num = 3\} for parameter 'phi' gives the value 0.3 "
     r"more than once .* distinct start and stop, or a smaller num"),
])
def test_a_sweep_that_repeats_a_value_is_refused_naming_it(raw, match):
    with pytest.raises(SceneError, match=match):
        load_scene(raw)


def test_a_sweep_of_distinct_values_in_units_is_kept_in_si_and_in_order():
    s = load_scene(packing_sweep(std=["2 um", 1e-6, "1.5 um"]))
    assert s.models["distribution"][0].sweeps["std"].values == (2e-6, 1e-6, 1.5e-6)
    one = load_scene(scene(parameters={"phi": {"start": 0.3, "stop": 0.3, "num": 1}}))
    assert one.values("phi") == (0.3,)
