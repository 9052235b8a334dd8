"""Every example scene runs, its packings relaxed to their tolerance, and its Dataset survives
an archive round trip (the gallery's scripts are run by test_gallery.py)."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.core.dataset import strip_timings
from solderpaste.core.errors import UndefinedStatisticWarning
from solderpaste.core.relaxation import RelaxationConvergenceWarning, RelaxationStartWarning
from solderpaste.plot import EmptyFigureWarning, save_figures

from cf_check import cf_problems, undescribed

EXAMPLES = Path(__file__).parents[1] / "examples"
SCENES = sorted((EXAMPLES / "scenes").glob("*.toml"))


@pytest.mark.parametrize("scene", SCENES, ids=[p.stem for p in SCENES])
def test_example_scene_runs_draws_and_round_trips(scene, tmp_path):
    if "farris" in scene.name:
        pytest.importorskip("solderpaste_farris")
    with warnings.catch_warnings():  # an example shows relaxed packings, not unrelaxed ones,
        warnings.simplefilter("error", RelaxationConvergenceWarning)
        warnings.simplefilter("error", UndefinedStatisticWarning)  # nor NaN statistics,
        warnings.simplefilter("error", RelaxationStartWarning)  # nor packings left as started
        ds = solderpaste.run(scene)
    group = io.save(ds, tmp_path / "a.nc")
    xr.testing.assert_identical(io.open_study(tmp_path / "a.nc", group), ds)
    import json

    # the figures the scene asks for (as `run --plot` draws them), or every one it can draw
    plots = json.loads(ds.attrs["solderpaste_scene"]).get("outputs", {}).get("plots") or None
    with warnings.catch_warnings():
        warnings.simplefilter("error", EmptyFigureWarning)  # none asked for is left out
        (png, *_) = save_figures(ds, tmp_path, plots)
    assert png.stat().st_size > 5_000
    assert cf_problems(ds, tmp_path) == []  # CF-1.11: the IOOS checker finds no errors
    assert undescribed(ds) == []  # every variable says what it is (test_variable_descriptions)
    # Reproducible: the stored provenance alone gives the same result again (as `rerun` does).
    again = solderpaste.run(json.loads(ds.attrs["solderpaste_scene"]))
    xr.testing.assert_identical(strip_timings(again), strip_timings(ds))
