"""What a Dataset records reproduces it, and ``rerun`` says so honestly: array attributes
(``box_shape``), descriptions an older version stored empty, a Scene changed in code, the
Python API's route for archives that record no seeding, and exact swept values in the
size-distribution streams (the reproducibility audit after keyed seeding, R1-R5)."""

from __future__ import annotations

import dataclasses
import json

import netCDF4
import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.cli import EXIT_RERUN_DIFFERS, main
from solderpaste.core.dataset import strip_timings
from solderpaste.studies.scene import load_scene

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


def sweep_scene(**top):
    return {"study": "packing-sweep", "seed": 11, **top,
            "models": {"distribution": [{"name": "normal", "mean": "15 um", "std": "3 um"}]},
            "parameters": {"n_particles": [40, 60], "seeds": 2, "tolerance": 1e-3},
            "outputs": {"variables": ["packing_density", "converged"]}}


def test_a_changed_result_with_array_attributes_is_reported_not_a_crash(tmp_path, capsys):
    out = tmp_path / "k.nc"
    ds = solderpaste.run(sweep_scene())
    group = io.save(ds, out)
    # read back, box_shape is an array: the attribute that made == raise
    assert isinstance(io.open_study(out, group).attrs["box_shape"], np.ndarray)
    with netCDF4.Dataset(out, "a") as nc:
        v = nc.groups[group]["packing_density"]
        v[0, 0, 0] = v[0, 0, 0] + 1e-3
    capsys.readouterr()
    assert main(["rerun", str(out), group, "-q"]) == EXIT_RERUN_DIFFERS
    err = capsys.readouterr().err
    assert "DIFFERS" in err and "packing_density: values differ by up to" in err
    # and an attribute that differs is named, arrays compared element by element
    with netCDF4.Dataset(out, "a") as nc:
        nc.groups[group]["packing_density"][0, 0, 0] = float(ds["packing_density"][0, 0, 0])
        nc.groups[group].setncattr("box_shape", np.array([1.0, 1.0, 2.0]))
    assert main(["rerun", str(out), group, "-q"]) == EXIT_RERUN_DIFFERS
    assert "attribute box_shape: array([1., 1., 2.])" in capsys.readouterr().err


def test_a_description_an_older_version_stored_empty_is_not_a_difference(tmp_path, capsys):
    ds = solderpaste.run(sweep_scene())
    assert ds["packing_density"].attrs["description"]
    ds["packing_density"].attrs["description"] = ""  # as some studies wrote it before
    out = tmp_path / "old.nc"
    group = io.save(ds, out)
    capsys.readouterr()
    assert main(["rerun", str(out), group, "-q"]) == 0
    said = capsys.readouterr().out
    assert "identical to the stored result" in said
    assert "descriptions new in this version: packing_density" in said


@pytest.mark.parametrize("change", [{"seeding": "positional"}, {"seed": 9}])
def test_a_scene_changed_in_code_records_what_it_ran_with(tmp_path, capsys, change):
    scene = dataclasses.replace(load_scene(sweep_scene()), **change)
    ds = solderpaste.run(scene)
    recorded = json.loads(ds.attrs["solderpaste_scene"])
    for key, value in change.items():
        assert recorded[key] == value
    assert ds.attrs["solderpaste_seeding"] == scene.seeding
    assert ds.attrs["solderpaste_seed"] == scene.seed
    # the record alone gives the same values; the unchanged scene gives others
    again = solderpaste.run(recorded)
    xr.testing.assert_identical(strip_timings(again), strip_timings(ds))
    plain = solderpaste.run(sweep_scene())
    assert not np.array_equal(plain["packing_density"].values, ds["packing_density"].values)
    out = tmp_path / "changed.nc"
    group = io.save(ds, out)
    capsys.readouterr()
    assert main(["rerun", str(out), group, "-q"]) == 0
    # a scene read from a mapping records its source as it was given
    assert json.loads(plain.attrs["solderpaste_scene"]) == sweep_scene()


def test_stored_scene_reruns_an_archive_without_seeding_positionally(tmp_path):
    ds = solderpaste.run(sweep_scene(seeding="positional"))
    del ds.attrs["solderpaste_seeding"]  # as every archive written before seeding was recorded
    scene = json.loads(ds.attrs["solderpaste_scene"])
    del scene["seeding"]
    ds.attrs["solderpaste_scene"] = json.dumps(scene, sort_keys=True)
    out = tmp_path / "old.nc"
    group = io.save(ds, out)
    stored = io.stored_scene(out, group)
    assert stored["seeding"] == "positional"
    again = solderpaste.run(stored)
    np.testing.assert_array_equal(again["packing_density"].values, ds["packing_density"].values)
    # the bare record would have run keyed, with other values
    bare = solderpaste.run(json.loads(ds.attrs["solderpaste_scene"]))
    assert not np.array_equal(bare["packing_density"].values, ds["packing_density"].values)
    # a keyed archive's scene is returned as recorded
    keyed_out = tmp_path / "new.nc"
    keyed_group = io.save(solderpaste.run(sweep_scene()), keyed_out)
    assert "seeding" not in io.stored_scene(keyed_out, keyed_group)
    with pytest.raises(solderpaste.core.errors.ArchiveError, match="no group 'nope'.*groups"):
        io.stored_scene(out, "nope")


def _size_scene(stds):
    return {"study": "size-distribution", "seed": 3,
            "models": {"distribution": [{"name": "normal", "mean": 1.0, "std": stds}]},
            "parameters": {"n_samples": 200, "num_radii": 16},
            "outputs": {"variables": ["sample_mean"]}}


def test_size_distribution_streams_take_the_swept_values_exactly():
    # 0.1 and 0.1000001 agree to the 6 digits of the label: both in one sweep are told apart
    # (not refused), and each keeps its own stream across runs
    both = solderpaste.run(_size_scene([0.1, 0.1000001]))
    labels = list(both["distribution"].values)
    assert len(set(labels)) == 2 and "std=0.1000001" in labels[1]
    one = solderpaste.run(_size_scene([0.1000001]))
    other = solderpaste.run(_size_scene([0.1]))
    assert float(one["sample_mean"][0]) == float(both["sample_mean"][1])
    assert float(other["sample_mean"][0]) == float(both["sample_mean"][0])
    assert float(one["sample_mean"][0]) != float(other["sample_mean"][0])


def test_rerun_output_keeps_the_group_name_where_it_is_free(tmp_path, capsys):
    out = tmp_path / "a.nc"
    io.save(solderpaste.run(sweep_scene()), out, group="mine")
    again = tmp_path / "again.nc"
    assert main(["rerun", str(out), "mine", "-q", "-o", str(again)]) == 0
    assert [s.group for s in io.list_studies(again)] == ["mine"]
    # into the archive it came from, the name is taken: the new group is numbered
    assert main(["rerun", str(out), "mine", "-q", "-o", str(out)]) == 0
    groups = [s.group for s in io.list_studies(out)]
    assert groups[0] == "mine" and len(groups) == 2 and groups[1] != "mine"
