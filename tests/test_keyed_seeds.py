"""Keyed seeding: a sweep point's random stream comes from its coordinates (its key), so it
stays when the grid grows; ``seeding = "positional"`` and archives that record no seeding keep
the streams of earlier versions (point i, child i of the seed), bit for bit."""

from __future__ import annotations

import hashlib
import json
import struct
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.cli import main
from solderpaste.core.dataset import strip_timings
from solderpaste.core.errors import ParameterError, SceneError
from solderpaste.core.random import (canonical_key, generator, key_seed, key_words,
                                     point_seeds)
from solderpaste.studies.scene import load_scene
from solderpaste.studies.sweep import SerialExecutor, map_points

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")

VARIABLES = ["packing_density", "contact_number", "sweeps", "converged"]


def sweep_scene(n_particles=(50, 100), seeds=2, **top):
    return {"study": "packing-sweep", "seed": 11, **top,
            "models": {"distribution": [{"name": "normal", "mean": "15 um", "std": "2 um"}]},
            "parameters": {"n_particles": list(n_particles), "seeds": seeds,
                           "tolerance": 1e-3},
            "outputs": {"variables": VARIABLES}}


def values(ds):
    return {v: ds[v].values for v in VARIABLES}


def _draw(i, *, seed):
    return generator(seed).random(3).tolist()


# -- the key and its stream -------------------------------------------------------------------
def test_a_keys_words_are_pinned_so_a_keyed_stream_never_changes_between_versions():
    key = (("distribution", "normal(mean=1.5e-05, std=2e-06)"), ("n_particles", 100),
           ("seed", 0))
    assert canonical_key(key) == ('solderpaste-key-v1|[["distribution","s:normal(mean=1.5e-05,'
                                  ' std=2e-06)"],["n_particles","i:100"],["seed","i:0"]]')
    # regression values: the SHA-256 of that text as 8 little-endian uint32 words
    assert key_words(key) == (175070002, 1532597887, 751514964, 2908067004, 2343842268,
                              169872019, 4029304591, 1054259226)
    digest = hashlib.sha256(canonical_key(key).encode()).digest()
    assert key_words(key) == struct.unpack("<8I", digest)
    assert key_seed(11, key).spawn_key == key_words(key)
    assert key_seed(11, key).entropy == 11


def test_keys_are_values_not_types_nor_orders_and_floats_are_exact():
    same = [(("n_particles", 50), ("seed", 1)), (("seed", 1), ("n_particles", 50.0)),
            (("seed", np.int64(1)), ("n_particles", np.float64(50.0)))]
    assert len({key_words(k) for k in same}) == 1
    assert canonical_key((("std", 0.1),)).endswith('["std","f:0x1.999999999999ap-4"]]')
    assert key_words((("phi", -0.0),)) == key_words((("phi", 0),))


def test_distinct_coordinates_give_distinct_streams():
    keys = [(("distribution", d), ("n_particles", n), ("seed", k))
            for d in ("a", "b", "1") for n in (50, 100, 1) for k in range(3)]
    keys += [(("std", 0.1),), (("std", np.nextafter(0.1, 1.0)),), (("phi", "i:1"),),
             (("phi", 1),), ()]
    draws = {tuple(generator(key_seed(5, k)).integers(0, 2**63, 2)) for k in keys}
    assert len(draws) == len(keys)
    # nor is any keyed stream a positional child of the same seed
    children = {tuple(generator(s).integers(0, 2**63, 2)) for s in point_seeds(5, 30)}
    assert not draws & children


def test_a_key_naming_a_dimension_twice_or_holding_an_object_is_refused():
    with pytest.raises(ParameterError, match="'seed' twice"):
        canonical_key((("seed", 0), ("seed", 1)))
    with pytest.raises(ParameterError, match="a key value must be a number"):
        canonical_key((("x", object()),))


# -- map_points -------------------------------------------------------------------------------
def test_with_keys_a_point_draws_from_its_keys_stream_wherever_it_stands():
    keys = [(("i", i),) for i in range(5)]
    got = map_points(_draw, [(i,) for i in range(5)], executor=None, seed=3, keys=keys)
    assert got == [generator(key_seed(3, k)).random(3).tolist() for k in keys]
    grown = map_points(_draw, [(i,) for i in (9, 0, 1, 2, 3, 4)], executor=None, seed=3,
                       keys=[(("i", 9),), *keys])
    assert grown[1:] == got


def test_without_keys_or_positional_a_sweep_has_the_old_positional_children_bit_for_bit():
    old = [generator(s).random(3).tolist() for s in point_seeds(3, 5)]
    points = [(i,) for i in range(5)]
    assert map_points(_draw, points, executor=None, seed=3) == old
    assert map_points(_draw, points, executor=None, seed=3, seeding="positional",
                      keys=[(("i", i),) for i in range(5)]) == old


def test_keys_that_do_not_fit_the_points_are_refused_naming_the_sweep_and_study():
    points = [(0,), (1,)]
    with pytest.raises(ParameterError, match=r"sweep 'packings' of .*_draw: 1 keys for 2 "
                                             "points"):
        map_points(_draw, points, executor=None, seed=0, keys=[()], description="packings")
    with pytest.raises(ParameterError, match=r"points 0 and 1 have the same key .*share one "
                                             "random stream"):
        map_points(_draw, points, executor=None, seed=0, keys=[(("n", 1),), (("n", 1.0),)])
    with pytest.raises(ParameterError, match="seeding = 'shuffled' is not allowed"):
        map_points(_draw, points, executor=None, seed=0, seeding="shuffled")


# -- the scene setting ------------------------------------------------------------------------
def test_a_scene_is_keyed_unless_it_says_positional_and_records_which():
    assert load_scene(sweep_scene()).seeding == "keyed"
    assert load_scene(sweep_scene(seeding="positional")).seeding == "positional"


@pytest.mark.parametrize("bad", ["random", "Keyed", 1, True])
def test_a_bad_seeding_is_refused_naming_it_and_what_is_allowed(bad):
    with pytest.raises(SceneError) as err:
        load_scene(sweep_scene(seeding=bad))
    message = str(err.value)
    assert f"seeding = {bad!r} is not allowed" in message
    assert "'keyed'" in message and "'positional'" in message


# -- a packing sweep --------------------------------------------------------------------------
def test_more_replicates_and_another_n_in_front_leave_the_computed_packings_unchanged():
    two = solderpaste.run(sweep_scene(seeds=2))
    assert two.attrs["solderpaste_seeding"] == "keyed"
    three = solderpaste.run(sweep_scene(seeds=3))
    for v in VARIABLES:
        np.testing.assert_array_equal(three[v].isel(seed=[0, 1]).values, two[v].values)
    front = solderpaste.run(sweep_scene(n_particles=(80, 50, 100), seeds=2))
    for v in VARIABLES:
        np.testing.assert_array_equal(front[v].sel(n_particles=[50, 100]).values,
                                      two[v].values)
    # and the new points are new packings, not copies of the old ones
    assert three["packing_density"].isel(seed=2).values.tolist() != \
        two["packing_density"].isel(seed=1).values.tolist()


def test_positional_seeding_changes_the_packings_of_a_grown_grid_as_before():
    two = solderpaste.run(sweep_scene(seeds=2, seeding="positional"))
    three = solderpaste.run(sweep_scene(seeds=3, seeding="positional"))
    # point (n=100, seed 0) is point 2 of the first grid and 3 of the second: another stream
    assert two["packing_density"].sel(n_particles=100, seed=0).item() != \
        three["packing_density"].sel(n_particles=100, seed=0).item()


def test_positional_seeding_gives_each_point_its_positional_child_exactly():
    from solderpaste.studies.packing import PackingSweep, _model, _settings, pack_point

    scene = load_scene(sweep_scene(seeding="positional"))
    ds = solderpaste.run(scene)
    assert ds.attrs["solderpaste_seeding"] == "positional"
    choice = scene.models["distribution"][0]
    relax = _model(scene, "relaxation", PackingSweep)
    children = point_seeds(scene.seed, 4)  # grid order: n_particles, then seed
    for i, (n, k) in enumerate((n, k) for n in (50, 100) for k in range(2)):
        res = pack_point((choice.name, choice.points()[0]), relax, n, _settings(scene),
                         scene.outputs, seed=children[i])
        assert ds["packing_density"].sel(n_particles=n, seed=k).item() == \
            res["packing_density"]


def test_a_keyed_sweep_on_a_two_process_pool_is_identical_to_in_process():
    serial = strip_timings(solderpaste.run(sweep_scene(seeds=3)))
    with ProcessPoolExecutor(max_workers=2) as pool:
        pooled = strip_timings(solderpaste.run(sweep_scene(seeds=3), executor=pool))
    xr.testing.assert_identical(serial, pooled)


# -- archives ---------------------------------------------------------------------------------
def test_an_archive_recording_no_seeding_reruns_positionally_bit_for_bit(tmp_path, capsys):
    # what every archive written before this version holds: positional values, and neither
    # the scene's seeding nor the solderpaste_seeding attribute
    ds = solderpaste.run(sweep_scene(seeding="positional"))
    del ds.attrs["solderpaste_seeding"]
    scene = json.loads(ds.attrs["solderpaste_scene"])
    del scene["seeding"]
    ds.attrs["solderpaste_scene"] = json.dumps(scene, sort_keys=True)
    old = tmp_path / "old.nc"
    group = io.save(ds, old)
    (info,) = io.list_studies(old)
    assert "solderpaste_seeding" not in info.attrs and info.seeding == "positional"
    capsys.readouterr()
    assert main(["rerun", str(old), group, "-q", "-o", str(tmp_path / "again.nc")]) == 0
    assert "identical to the stored result" in capsys.readouterr().out
    # the new run says how it was made, so that it reruns so too
    again = io.open_study(tmp_path / "again.nc")
    assert again.attrs["solderpaste_seeding"] == "positional"
    assert json.loads(again.attrs["solderpaste_scene"])["seeding"] == "positional"
    # (keyed, the same scene gives other packings: the rerun had to be positional)
    keyed = solderpaste.run(scene)
    assert not np.array_equal(keyed["packing_density"].values, ds["packing_density"].values)


def test_a_keyed_archive_reruns_keyed_and_records_its_seeding(tmp_path, capsys):
    out = tmp_path / "new.nc"
    group = io.save(solderpaste.run(sweep_scene(n_particles=(50,), seeds=1)), out)
    (info,) = io.list_studies(out)
    assert info.attrs["solderpaste_seeding"] == "keyed" and info.seeding == "keyed"
    capsys.readouterr()
    assert main(["rerun", str(out), group, "-q"]) == 0
    assert "identical to the stored result" in capsys.readouterr().out


def test_a_sweep_without_randomness_records_the_seeding_and_is_unchanged_by_it():
    scene = {"study": "viscosity-curves", "models": {"viscosity": ["mooney"]},
             "parameters": {"phi": [0.1, 0.3]}}
    keyed = solderpaste.run(scene)
    positional = solderpaste.run({**scene, "seeding": "positional"})
    assert keyed.attrs["solderpaste_seeding"] == "keyed"
    assert positional.attrs["solderpaste_seeding"] == "positional"
    np.testing.assert_array_equal(keyed["relative_viscosity"], positional["relative_viscosity"])


def test_equal_powders_share_their_packings_and_more_seeds_keep_the_first_ones():
    # the microstructure studies de-duplicate equal (powder, seed) packings: keyed by what
    # the powder is, a relabelled copy is the same packing, and a third seed changes none
    def scene(seeds):
        powder = {"name": "normal", "mean": "15 um", "std": "2 um"}
        return {"study": "powder-viscosity", "seed": 5,
                "models": {"distribution": [{**powder, "label": "a"}, {**powder, "label": "b"}],
                           "viscosity": [{"name": "sengun"}]},
                "parameters": {"n_particles": 60, "seeds": seeds, "tolerance": 1e-3,
                               "phi": [0.3]}}

    two = solderpaste.run(scene(2))["packing_density"]
    np.testing.assert_array_equal(two.sel(distribution="a"), two.sel(distribution="b"))
    assert two.sel(distribution="a", seed=0).item() != two.sel(distribution="a", seed=1).item()
    three = solderpaste.run(scene(3))["packing_density"]
    np.testing.assert_array_equal(three.isel(seed=[0, 1]), two)


def test_another_sample_size_leaves_the_samples_of_the_others_as_they_were():
    def scene(sizes):
        return {"study": "distribution-work-precision", "seed": 3,
                "models": {"distribution": [{"name": "normal", "mean": 1.0, "std": 0.2}]},
                "parameters": {"orders": [1.0], "probabilities": [0.5], "n_samples": sizes,
                               "replicates": 2, "repeats": 1},
                "outputs": {"variables": ["ks_distance", "sample_mean_deviation"]}}

    one = solderpaste.run(scene([200]))
    two = solderpaste.run(scene([50, 200]))
    for v in ("ks_distance", "sample_mean_deviation"):
        assert two[v].sel(sample_size=200).item() == one[v].sel(sample_size=200).item()
    positional = solderpaste.run({**scene([50, 200]), "seeding": "positional"})
    assert positional["ks_distance"].sel(sample_size=200).item() != \
        two["ks_distance"].sel(sample_size=200).item()
