"""Statistics a packing study cannot take in its box (a walled box with no core region, no
particle far enough from the walls to count its contacts, an empty central region for the
isotropy test) are NaN in its Dataset, and the study says so once: which, in how many of its
packings, why, and what to change."""

from __future__ import annotations

import math
import warnings

import pytest

import solderpaste
from solderpaste.cli import main
from solderpaste.core.errors import UndefinedStatisticWarning
from solderpaste.studies.packing import warn_undefined

#: Two spheres in a walled box: every particle touches a wall, the box is 3 radii across.
TINY = {"study": "packing", "seed": 3,
        "models": {"distribution": {"name": "equal", "radius": "10 um"}},
        "parameters": {"n_particles": 2, "tolerance": 1e-2}}


def undefined(record):
    return [str(w.message) for w in record if issubclass(w.category, UndefinedStatisticWarning)]


def test_a_box_too_small_for_the_statistics_says_which_are_nan_and_what_to_change():
    with pytest.warns(UndefinedStatisticWarning) as record:
        ds = solderpaste.run(TINY)
    (message,) = undefined(record)
    for name in ("core_packing_density", "wall_density_deficit", "contact_number",
                 "isotropy_chi2", "isotropy_p_value"):
        assert math.isnan(float(ds[name])), name
    assert message.startswith("packing: core_packing_density, wall_density_deficit NaN in 1 of "
                              "1 packings: a box whose smallest side (")
    assert "contact_number NaN in 1 of 1 packings: no particle lies contact_wall_margin = 1.75" \
        in message
    assert "isotropy_chi2, isotropy_p_value NaN in 1 of 1 packings" in message
    for advice in ("a smaller core_margin", "a smaller contact_wall_margin",
                   "a smaller isotropy_margin", "a periodic boundary"):
        assert advice in message
    # the statistics that do not need a core are there
    assert 0.0 < float(ds["packing_density"]) < 1.0


def test_only_the_statistics_asked_for_are_named():
    scene = {**TINY, "outputs": {"variables": ["packing_density", "contact_number"]}}
    with pytest.warns(UndefinedStatisticWarning) as record:
        solderpaste.run(scene)
    (message,) = undefined(record)
    assert message.startswith("packing: contact_number NaN in 1 of 1 packings")
    assert "core_packing_density" not in message and "isotropy" not in message


def test_a_packing_with_room_for_every_statistic_gives_no_warning():
    scene = {**TINY, "parameters": {"n_particles": 500, "tolerance": 1e-2}}
    with warnings.catch_warnings():
        warnings.simplefilter("error", UndefinedStatisticWarning)
        ds = solderpaste.run(scene)
    for name in ("core_packing_density", "contact_number", "isotropy_chi2"):
        assert math.isfinite(float(ds[name])), name


@pytest.mark.parametrize("study", ["packing-sweep", "packing-convergence"])
def test_the_studies_of_many_packings_count_those_whose_statistics_are_nan(study):
    scene = {**TINY, "study": study,
             "parameters": {"n_particles": [2, 300], "tolerance": [1e-2] if
                            study == "packing-convergence" else 1e-2, "seeds": 2},
             "outputs": {"variables": ["packing_density", "contact_number"]}}
    with pytest.warns(UndefinedStatisticWarning) as record:
        ds = solderpaste.run(scene)
    (message,) = undefined(record)
    assert message.startswith(f"{study}: contact_number NaN in 2 of 4 packings: no particle")
    z = ds["contact_number"]
    n_axis = z.dims.index("n_particles")
    assert z.isnull().sum() == 2
    assert z.isel({z.dims[n_axis]: 1}).notnull().all()


def test_the_relaxation_comparison_counts_them_too():
    scene = {"study": "relaxation-comparison", "seed": 3,
             "models": {"distribution": {"name": "equal", "radius": "10 um"},
                        "relaxation": [{"name": "relocation"}, {"name": "jodrey-tory"}]},
             "parameters": {"n_particles": 2, "tolerance": [1e-2], "seeds": 1,
                            "boundary": "walls"}}
    with pytest.warns(UndefinedStatisticWarning) as record:
        solderpaste.run(scene)
    (message,) = undefined(record)
    assert message.startswith("relaxation-comparison: contact_number NaN in 2 of 2 packings")


def test_warn_undefined_counts_each_statistic_and_keeps_the_first_reason():
    rows = [[("a", "why 1")], [], [("a", "why 2"), ("b", "why b")]]
    with pytest.warns(UndefinedStatisticWarning) as record:
        warn_undefined("some-study", rows)
    assert undefined(record) == ["some-study: a NaN in 2 of 3 packings: why 1; b NaN in 1 of 3 "
                                 "packings: why b."]
    with warnings.catch_warnings():
        warnings.simplefilter("error", UndefinedStatisticWarning)
        warn_undefined("some-study", [[], []])
        warn_undefined("some-study", [])


def test_the_command_line_prints_it_as_one_line(tmp_path, capsys):
    path = tmp_path / "tiny.toml"
    path.write_text('study = "packing"\nseed = 3\n[models]\n'
                    'distribution = {name = "equal", radius = "10 um"}\n'
                    '[parameters]\nn_particles = 2\ntolerance = 1e-2\n'
                    '[outputs]\nvariables = ["packing_density", "contact_number"]\n')
    assert main(["run", str(path), "-o", str(tmp_path / "tiny.nc")]) == 0
    err = capsys.readouterr().err
    (line,) = [ln for ln in err.splitlines() if "NaN" in ln]
    assert line.startswith("solderpaste: warning: packing: contact_number NaN in 1 of 1")


def test_a_core_thinner_than_two_mean_diameters_is_undefined_not_noise():
    # 200 equal spheres in walls: the box is 11.4 radii wide, so the default core_margin of 5
    # radii leaves a core 1.4 radii wide, which measured 0.18 (deficit -2.1) beside 0.56.
    scene = {"study": "packing", "seed": 1,
             "models": {"distribution": {"name": "equal", "radius": "15 um"},
                        "relaxation": {"name": "relocation", "first_pass_blocks": 3,
                                       "blocks_per_round": 3, "settle_rounds": 2,
                                       "settle_blocks": 3}},
             "parameters": {"n_particles": 200, "tolerance": 1e-2},
             "outputs": {"variables": ["packing_density", "core_packing_density",
                                       "wall_density_deficit"]}}
    with pytest.warns(UndefinedStatisticWarning, match="two|wide enough"):
        ds = solderpaste.run(scene)
    assert math.isnan(float(ds["core_packing_density"]))
    assert math.isnan(float(ds["wall_density_deficit"]))
    # a smaller margin leaves a core 5.4 radii wide, and its density is a packing's
    narrow = solderpaste.run({**scene, "parameters": {**scene["parameters"],
                                                       "core_margin": 3.0}})
    assert 0.5 < float(narrow["core_packing_density"]) < 0.75
