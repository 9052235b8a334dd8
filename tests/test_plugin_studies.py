"""Plugin models in the studies: swept names the Dataset uses already, messages about sweeps a
study does not take, and re-running an archive a plugin computed (audit report, plugin
author's view: defects 7, 9, 10, 12b)."""

from __future__ import annotations

import types

import pytest

from solderpaste.cli import main
from solderpaste.core.errors import SceneError
from solderpaste.core.hookspecs import Provides, hookimpl
from solderpaste.core.parameters import Parameter
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.distributions.parametric import EqualDistribution
from solderpaste.squeegee.motion import SinusoidalVibration
from solderpaste.studies.runner import run_scene
from solderpaste.studies.scene import load_scene
from solderpaste.testing import registered
from solderpaste.viscosity.closed_form import ArrheniusModel

DIST, OLD, NEW = "solderpaste-testplug", "0.3.1", "0.3.2"


class ClashLaw(SinusoidalVibration):
    """The sinusoidal law with two extra (unused) parameters named like what the squeegee
    studies' Datasets hold: an output variable and a dimension."""

    name = "clash-law"
    parameters = SinusoidalVibration.parameters + (
        Parameter("contact_fraction", 0.5, "1", "named like an output", low=0.0, high=1.0),
        Parameter("event", 0.0, "1", "named like a dimension"),
    )


class PluginArrhenius(ArrheniusModel):
    """Arrhenius' model with an extra (unused) parameter named like an output."""

    name = "plugin-arrhenius"
    parameters = ArrheniusModel.parameters + (
        Parameter("wall_time", 0.0, "s", "named like the viscosity studies' output", low=0.0),
    )


class SeededEqual(EqualDistribution):
    """Equal spheres with an extra (unused) parameter named like packing-sweep's dimension."""

    name = "seeded-equal"
    parameters = EqualDistribution.parameters + (
        Parameter("seed", 0.0, "1", "named like a dimension", low=0.0),
    )


class WallTimeStudy(Study):
    """A plugin study whose one output is ``wall_time``; it must never run here."""

    name = "wall-time-study"
    summary = "a study of a plugin"
    model_slots = (ModelSlot("viscosity", many=True),)
    outputs = (Output("wall_time", "s", "wall-clock time"),)
    default_outputs = ("wall_time",)

    def run(self, scene, *, executor, progress=False):  # pragma: no cover - refused before
        raise AssertionError("the scene should have been refused before any work")


def _plugin():
    module = types.ModuleType("solderpaste_testplug")

    @hookimpl
    def solderpaste_register():
        return [Provides("motion", "clash-law", f"{__name__}:ClashLaw", "test law"),
                Provides("viscosity", "plugin-arrhenius", f"{__name__}:PluginArrhenius",
                         "test model"),
                Provides("distribution", "seeded-equal", f"{__name__}:SeededEqual", "test"),
                Provides("study", "wall-time-study", f"{__name__}:WallTimeStudy", "test")]

    module.solderpaste_register = solderpaste_register
    return module


def _stroke(**law):
    return {"study": "squeegee-stroke",
            "models": {"motion": {"name": "clash-law", **law}},
            "parameters": {"time": {"start": 0.0, "stop": 0.01, "num": 11}},
            "outputs": {"variables": ["displacement", "contact_fraction"]}}


# -- 7: a swept parameter named like something of the Dataset, refused before any work ---------
def test_a_swept_motion_parameter_named_like_an_output_is_refused_with_the_scene(
        clean_registry):
    with registered(_plugin(), distribution=DIST, version=OLD):
        with pytest.raises(SceneError) as err:
            load_scene(_stroke(contact_fraction=[0.1, 0.2]))
    msg = str(err.value)
    assert ("motion model 'clash-law' sweeps its parameter 'contact_fraction', but study "
            "'squeegee-stroke' has an output variable named 'contact_fraction'") in msg
    assert "Give contact_fraction one value" in msg
    assert "rename the parameter in the plugin" in msg


def test_a_swept_motion_parameter_named_like_a_dimension_is_refused_with_the_scene(
        clean_registry):
    with registered(_plugin(), distribution=DIST, version=OLD):
        with pytest.raises(SceneError, match="has a dimension or coordinate named 'event'"):
            load_scene(_stroke(event=[0.0, 1.0]))


def test_the_refusal_comes_before_any_point_is_computed(clean_registry, monkeypatch):
    # before the check, the sweep ran to its end and xarray refused to build the Dataset
    import solderpaste.studies.squeegee as squeegee

    def no_work(*args, **kwargs):
        raise AssertionError("a point was computed")

    monkeypatch.setattr(squeegee, "map_points", no_work)
    with registered(_plugin(), distribution=DIST, version=OLD):
        with pytest.raises(SceneError, match="'contact_fraction'"):
            run_scene(_stroke(contact_fraction=[0.1, 0.2]))


def test_the_same_law_sweeping_a_free_name_runs(clean_registry):
    with registered(_plugin(), distribution=DIST, version=OLD):
        ds = run_scene(_stroke(contact_fraction=0.1, amplitude=["0.1 mm", "0.3 mm"]))
    assert ds["contact_fraction"].dims == ("amplitude",)
    assert ds["amplitude"].values.tolist() == [1e-4, 3e-4]


def test_a_swept_viscosity_parameter_named_wall_time_is_refused_in_viscosity_curves(
        clean_registry):
    # wall_time is written whatever the outputs ask for: the clash is with every output
    scene = {"study": "viscosity-curves",
             "models": {"viscosity": [{"name": "plugin-arrhenius", "wall_time": [1.0, 2.0]}]},
             "parameters": {"phi": [0.1, 0.2]},
             "outputs": {"variables": ["relative_viscosity"]}}
    with registered(_plugin(), distribution=DIST, version=OLD):
        with pytest.raises(SceneError) as err:
            load_scene(scene)
    msg = str(err.value)
    assert "has an output variable named 'wall_time'" in msg
    # several models may be listed: each value can be a model of its own
    assert "list one model per value" in msg


def test_a_swept_distribution_parameter_named_seed_is_refused_in_packing_sweep(
        clean_registry):
    scene = {"study": "packing-sweep",
             "models": {"distribution": [{"name": "seeded-equal", "seed": [1.0, 2.0]}]},
             "parameters": {"n_particles": 20, "seeds": 1}}
    with registered(_plugin(), distribution=DIST, version=OLD):
        with pytest.raises(SceneError, match="'packing-sweep' has a dimension or coordinate "
                                             "named 'seed'"):
            load_scene(scene)


def test_a_plugin_study_gets_the_check_from_its_outputs_alone(clean_registry):
    scene = {"study": "wall-time-study",
             "models": {"viscosity": [{"name": "plugin-arrhenius", "wall_time": [1.0, 2.0]}]}}
    with registered(_plugin(), distribution=DIST, version=OLD):
        with pytest.raises(SceneError, match="study 'wall-time-study' has an output variable "
                                             "named 'wall_time'"):
            load_scene(scene)


def test_a_study_that_refuses_sweeps_says_so_rather_than_naming_a_clash(clean_registry):
    # viscosity-ratio takes no swept model parameters at all: its own message is the one
    scene = {"study": "viscosity-ratio",
             "models": {"viscosity": [{"name": "plugin-arrhenius", "wall_time": [1.0, 2.0]}]}}
    with registered(_plugin(), distribution=DIST, version=OLD):
        with pytest.raises(SceneError, match="use viscosity-curves for sweeps"):
            run_scene(scene)


# -- 12b: a swept relaxation parameter: what the study sweeps, and where to compare them ----
def _packing(study: str, relaxation=None, distribution=None, **parameters):
    models = {"distribution": distribution or {"name": "equal", "radius": 1.0}}
    if relaxation is not None:
        models["relaxation"] = relaxation
    if study == "packing-sweep":
        models["distribution"] = [models["distribution"]]
    return {"study": study, "models": models, "parameters": {"n_particles": 20, **parameters}}


@pytest.mark.parametrize("study, sweeps", [
    ("packing-sweep", "packing-sweep sweeps n_particles and the powders' numeric parameters"),
    ("packing", "packing sweeps nothing"),
    ("packing-convergence", "packing-convergence sweeps n_particles and tolerance"),
])
def test_a_swept_relaxation_parameter_is_refused_saying_what_the_study_sweeps(study, sweeps):
    relocation = {"name": "relocation", "grow_divisor": [4.2, 5.0]}
    with pytest.raises(SceneError) as err:
        run_scene(_packing(study, relocation))
    msg = str(err.value)
    assert f"relaxation parameters cannot be swept in {study} ({sweeps})" in msg
    assert "Give grow_divisor one value" in msg
    assert "relaxation-comparison" in msg
    assert "use packing-sweep" not in msg  # the old advice, wrong in packing-sweep itself


def test_a_swept_powder_in_packing_convergence_points_to_packing_sweep():
    scene = _packing("packing-convergence", distribution={"name": "equal", "radius": [1.0, 2.0]})
    with pytest.raises(SceneError, match=r"packing-convergence packs one powder \(packing-"
                                         r"convergence sweeps n_particles and tolerance\)\. "
                                         "Give radius one value, or sweep the powder's "
                                         "parameters in packing-sweep"):
        run_scene(scene)


# -- 9, 10: rerun and the plugins an archive records --------------------------------------------
_CURVES = {"study": "viscosity-curves", "seed": 0,
           "models": {"viscosity": ["mooney", "plugin-arrhenius"]},
           "parameters": {"phi": {"start": 0.0, "stop": 0.5, "num": 6}},
           "outputs": {"variables": ["relative_viscosity"]}}


@pytest.fixture
def archive(tmp_path, clean_registry):
    """An archive of a viscosity-curves study that used plugin-arrhenius from DIST OLD."""
    path = tmp_path / "plugin.nc"
    with registered(_plugin(), distribution=DIST, version=OLD):
        run_scene(_CURVES, archive=path, group="curves")
    return path


def test_rerun_with_only_a_new_plugin_version_is_identical_and_says_so(archive, capsys):
    with registered(_plugin(), distribution=DIST, version=NEW):
        assert main(["rerun", str(archive), "curves", "-q"]) == 0
    out = capsys.readouterr()
    assert "identical to the stored result" in out.out
    assert f"{DIST} {OLD} -> {NEW} (viscosity 'plugin-arrhenius')" in out.out
    assert "DIFFERS" not in out.err


def test_rerun_with_the_same_plugin_version_adds_no_note(archive, capsys):
    with registered(_plugin(), distribution=DIST, version=OLD):
        assert main(["rerun", str(archive), "curves", "-q"]) == 0
    assert "versions changed" not in capsys.readouterr().out


def test_rerun_with_the_model_from_another_distribution_differs(archive, capsys):
    with registered(_plugin(), distribution="another-plugin", version=OLD):
        assert main(["rerun", str(archive), "curves", "-q"]) == 4
    err = capsys.readouterr().err
    assert (f"viscosity 'plugin-arrhenius': from {DIST} in the stored result, from "
            "another-plugin now") in err


def test_rerun_without_the_plugin_names_the_distribution_and_version_before_running(
        archive, capsys, monkeypatch):
    import solderpaste.studies.runner as runner

    def no_run(*args, **kwargs):
        raise AssertionError("the study was run")

    monkeypatch.setattr(runner, "run_scene", no_run)
    assert main(["rerun", str(archive), "curves", "-q"]) == 2
    err = capsys.readouterr().err
    assert ("was computed with viscosity 'plugin-arrhenius', which is not installed here; "
            f"install {DIST} ({OLD} was used: pip install '{DIST}=={OLD}')") in err
