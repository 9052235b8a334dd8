"""The packing studies: Datasets that round-trip through archives, only what is asked for is
computed, sweeps seeded per point and independent of the executor, and clear refusals."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.core.dataset import strip_timings
from solderpaste.core.errors import (ParameterError, SceneError, SolderpasteError,
                                     UndefinedStatisticWarning)
from solderpaste.packing import statistics
from solderpaste.studies.packing import PackingStudy

#: A quick relaxation for tests: the thesis' algorithm with fewer sweeps per round.
QUICK = {"name": "relocation", "first_pass_blocks": 3, "blocks_per_round": 3,
         "settle_rounds": 2, "settle_blocks": 3}


def packing_scene(**parameters):
    return {"study": "packing", "seed": 5,
            "models": {"distribution": {"name": "normal", "mean": "15 um", "std": "2.25 um"},
                       "relaxation": QUICK},
            # 150 particles fill a box 11 mean radii wide: a core 2 radii inside the walls is
            # wide enough to measure (the default 5 leaves none)
            "parameters": {"n_particles": 150, "tolerance": 1e-3, "core_margin": 2.0,
                           **parameters}}


def round_trip(ds, tmp_path):
    group = io.save(ds, tmp_path / "archive.nc")
    xr.testing.assert_identical(io.open_study(tmp_path / "archive.nc", group), ds)


def test_packing_dataset_of_every_output_round_trips(tmp_path):
    scene = packing_scene()
    scene["outputs"] = {"variables": [o.name for o in PackingStudy.outputs]}
    ds = solderpaste.run(scene)
    assert ds.sizes["particle"] == 150 and ds.sizes["axis"] == 3
    assert ds["centre"].dims == ("particle", "axis") and ds["box"].attrs["units"] == "m"
    assert ds["contact_frequency"].sum() == ds["contact_counted"].sum()
    assert int(ds["sweeps"]) == ds.sizes["sweep"]
    assert 0.4 < float(ds["packing_density"]) < 0.65
    # The final box holds the powder at the final density (5.22).
    volume = 4 / 3 * np.pi * np.sum(ds["radius"].values ** 3)
    assert float(ds["packing_density"]) == pytest.approx(volume / np.prod(ds["box"].values))
    round_trip(ds, tmp_path)


def test_packing_default_outputs_round_trip(tmp_path):
    ds = solderpaste.run(packing_scene(boundary="periodic"))
    assert {"packing_density", "contact_number", "mean_relative_overlap"} <= set(ds)
    assert float(ds["wall_density_deficit"]) == 0.0  # no walls
    round_trip(ds, tmp_path)


def test_a_scene_asking_for_the_density_only_counts_no_contacts(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("contacts were counted though only the density was asked for")

    monkeypatch.setattr(statistics, "contact_numbers", refuse)
    monkeypatch.setattr(statistics, "isotropy_test", refuse)
    monkeypatch.setattr(statistics, "core_packing_density", refuse)
    scene = packing_scene()
    scene["outputs"] = {"variables": ["packing_density"]}
    ds = solderpaste.run(scene)
    assert list(ds.data_vars) == ["packing_density"]


def test_the_same_scene_gives_the_same_packing():
    a = solderpaste.run(packing_scene())
    b = solderpaste.run(packing_scene())
    xr.testing.assert_identical(strip_timings(a).drop_vars("elapsed_time", errors="ignore"),
                                strip_timings(b).drop_vars("elapsed_time", errors="ignore"))


def test_the_aperture_box_has_the_aperture_proportions():
    ds = solderpaste.run(packing_scene(box_shape=[0.25, 1.5, 0.15], n_particles=600,
                                       core_margin=1.25))  # the core: 4.4 radii wide
    box = ds["box"].values
    np.testing.assert_allclose(box / box[0], [1.0, 6.0, 0.6], rtol=1e-12)
    assert float(ds["wall_density_deficit"]) > 0.02  # narrow walls: well below the core


def test_a_box_too_thin_for_a_core_gives_nan_core_density():
    with pytest.warns(UndefinedStatisticWarning, match="core_packing_density, "
                      "wall_density_deficit NaN in 1 of 1 packings"):
        ds = solderpaste.run(packing_scene(box_shape=[1.0, 1.0, 0.3], n_particles=300))
    assert np.isnan(float(ds["core_packing_density"]))
    assert np.isfinite(float(ds["packing_density"]))


# -- the sweep--------------------------------------------------------------------------------------
def sweep_scene(**parameters):
    return {"study": "packing-sweep", "seed": 11,
            "models": {"distribution": [{"name": "normal", "mean": 1.0, "std": [0.0, 0.1]},
                                        {"name": "lognormal", "mean": 1.0, "std": [0.1, 0.2]}],
                       "relaxation": QUICK},
            "parameters": {"n_particles": 80, "seeds": 2, "tolerance": 1e-2, **parameters},
            "outputs": {"variables": ["packing_density", "contact_number", "contact_frequency",
                                      "radius_relative_std", "wall_time"]}}


def test_sweep_dimensions_union_of_values_and_seeds(tmp_path):
    ds = solderpaste.run(sweep_scene())
    assert ds["packing_density"].dims == ("distribution", "std", "n_particles", "seed")
    assert ds["std"].values.tolist() == [0.0, 0.1, 0.2]
    rho = ds["packing_density"]
    # Each powder only at its own values: NaN elsewhere.
    assert np.isnan(rho.sel(distribution="lognormal(mean=1)", std=0.0)).all()
    assert np.isnan(rho.sel(distribution="normal(mean=1)", std=0.2)).all()
    assert np.isfinite(rho.sel(distribution="normal(mean=1)", std=0.1)).all()
    # Every grid point has its own seed: the two seeds differ.
    run = rho.sel(distribution="normal(mean=1)", std=0.1).squeeze().values
    assert run[0] != run[1]
    assert float(ds["radius_relative_std"].sel(distribution="normal(mean=1)", std=0.0)
                 .max()) == 0.0
    round_trip(ds, tmp_path)


def test_sweep_results_do_not_depend_on_the_executor():
    scene = sweep_scene()
    serial = solderpaste.run(scene)
    with ThreadPoolExecutor(max_workers=2) as pool:
        threaded = solderpaste.run(scene, executor=pool)
    xr.testing.assert_identical(strip_timings(serial), strip_timings(threaded))


def test_sweep_over_particle_numbers(tmp_path):
    scene = {"study": "packing-sweep", "seed": 2, "models": {"distribution": "equal",
                                                             "relaxation": QUICK},
             "parameters": {"n_particles": [40, 80], "seeds": 2, "tolerance": 1e-2}}
    ds = solderpaste.run(scene)
    assert ds["n_particles"].values.tolist() == [40, 80]
    assert ds["packing_density"].dims == ("distribution", "n_particles", "seed")
    round_trip(ds, tmp_path)


# -- convergence------------------------------------------------------------------------------------
def test_convergence_errors_are_against_the_tightest_tolerance(tmp_path):
    scene = {"study": "packing-convergence", "seed": 4,
             "models": {"distribution": "equal", "relaxation": QUICK},
             "parameters": {"n_particles": [60, 120], "tolerance": [1e-3, 1e-2], "seeds": 2}}
    ds = solderpaste.run(scene)
    assert ds["tolerance"].values.tolist() == [1e-2, 1e-3]  # loosest first
    assert np.all(ds["density_tolerance_error"].isel(tolerance=-1) == 0.0)
    err = ds["density_tolerance_error"].isel(tolerance=0).values
    rho = ds["packing_density"].values
    np.testing.assert_allclose(err, np.abs(rho[:, 0] - rho[:, 1]))
    assert np.all(ds["density_number_error"].isel(n_particles=-1) == 0.0)
    assert np.all(ds["wall_time"] > 0) and np.all(ds["final_mean_overlap"] >= 0)
    round_trip(ds, tmp_path)


def test_the_number_error_is_against_the_largest_n_in_any_order():
    scene = {"study": "packing-convergence", "seed": 4,
             "models": {"distribution": "equal", "relaxation": QUICK},
             "parameters": {"n_particles": [120, 60], "tolerance": 1e-2, "seeds": 2}}
    ds = solderpaste.run(scene)
    assert ds["n_particles"].values.tolist() == [120, 60]  # the scene's order is kept
    err = ds["density_number_error"].isel(tolerance=0)
    mean = ds["packing_density"].isel(tolerance=0).mean("seed")
    assert float(err.sel(n_particles=120)) == 0.0
    assert float(err.sel(n_particles=60)) == pytest.approx(
        abs(float(mean.sel(n_particles=60) - mean.sel(n_particles=120))), rel=1e-12)
    assert float(err.sel(n_particles=60)) > 0


# -- refusals---------------------------------------------------------------------------------------
@pytest.mark.parametrize("parameters, match", [
    ({"n_particles": 1}, "n_particles"),
    ({"initial_density": 0.0}, "initial_density"),
    ({"initial_density": 1.5}, "initial_density"),
    ({"tolerance": 0.0}, "tolerance"),
    ({"boundary": "open"}, "boundary"),
    ({"box_shape": [1.0, 2.0]}, "box_shape"),
])
def test_bad_scene_parameters_are_refused_by_name(parameters, match):
    with pytest.raises(SceneError, match=match):
        solderpaste.run(packing_scene(**parameters))


def test_a_box_too_small_for_the_largest_particle_is_refused():
    with pytest.raises(ParameterError, match="too small for the largest particle"):
        solderpaste.run(packing_scene(box_shape=[1.0, 1.0, 0.01]))


def test_a_distribution_parameter_that_names_a_dimension_cannot_be_swept():
    scene = sweep_scene()
    scene["models"]["distribution"] = [{"name": "normal", "mean": [1.0, 2.0], "std": 0.1}]
    ds = solderpaste.run(scene)  # sweeping 'mean' is fine
    assert ds["mean"].values.tolist() == [1.0, 2.0]
    with pytest.raises(SolderpasteError):
        solderpaste.run({**scene, "study": "packing"})  # one packing takes one powder


# -- the thesis' values (slow: 20 packings of 3000 particles)---------------------------------------
@pytest.mark.slow
def test_the_thesis_values_in_its_own_setting():
    """Equal spheres: rho = 0.602, contact number 6.04 (5.4.1 A, B); normal sigma = 0.15:
    rho = 0.6093 (Table 5.1) -- 3000 particles in a walled cube, ten seeds.

    The 'grow' step enlarges a few loose particles, so the packing's density (final radii)
    is a little above that of the powder as sampled; each thesis value lies between the two
    (within three standard deviations over seeds), and the contact number within 0.05.
    """
    scene = {"study": "packing-sweep", "seed": 2024,
             "models": {"distribution": [{"name": "equal", "radius": 1.0, "label": "equal"},
                                         {"name": "normal", "mean": 1.0, "std": 0.15,
                                          "label": "normal"}]},
             "parameters": {"n_particles": 3000, "seeds": 10, "tolerance": 1e-4},
             "outputs": {"variables": ["packing_density", "powder_packing_density",
                                       "contact_number"]}}
    ds = solderpaste.run(scene).squeeze("n_particles")
    for label, rho in (("equal", 0.602), ("normal", 0.6093)):
        final = ds["packing_density"].sel(distribution=label)
        sampled = ds["powder_packing_density"].sel(distribution=label)
        low = float(sampled.mean() - 3 * sampled.std(ddof=1))
        high = float(final.mean() + 3 * final.std(ddof=1))
        assert low <= rho <= high, (label, low, high)
    z = ds["contact_number"].sel(distribution="equal")
    assert abs(float(z.mean()) - 6.04) < 0.05


# -- the timings: kernels loaded before the clock starts ------------------------------------------
def test_each_process_loads_an_algorithms_kernels_before_it_times_a_packing(monkeypatch):
    # The first packing in a process waited about 1 s for numba to load the cached kernels,
    # which wall_time charged to it (1.1-1.4 s against 0.13-0.22 s for the next ones).
    from solderpaste.packing.relocation import RelocationAlgorithm
    from solderpaste.studies import packing as study

    sizes = []
    real = RelocationAlgorithm.relax

    def spy(self, state, rng, **kw):
        sizes.append((state.n_particles, state.boundary))
        return real(self, state, rng, **kw)

    monkeypatch.setattr(RelocationAlgorithm, "relax", spy)
    monkeypatch.setattr(study, "_WARM", set())
    scene = {"study": "packing-convergence", "seed": 4,
             "models": {"distribution": "equal", "relaxation": QUICK},
             "parameters": {"n_particles": [30], "tolerance": [1e-2], "seeds": 2}}
    solderpaste.run(scene)
    warm = study.WARM_UP_PARTICLES
    assert sizes == [(warm, "walls"), (30, "walls"), (30, "walls")]
    sizes.clear()
    solderpaste.run({**scene, "parameters": {**scene["parameters"], "boundary": "periodic"}})
    assert sizes == [(warm, "periodic"), (30, "periodic"), (30, "periodic")]
    sizes.clear()
    solderpaste.run(scene)  # this process has them now
    assert sizes == [(30, "walls"), (30, "walls")]


def std_sweep_figure(variable, plot):
    """``plot`` (a name in solderpaste.plot.packing) of a normal powder's packing-sweep over
    std = [0.05, 0.1] that gives ``variable`` only."""
    import matplotlib

    matplotlib.use("Agg")
    from solderpaste.plot import packing as plots

    scene = sweep_scene()
    scene["models"]["distribution"] = [{"name": "normal", "mean": 1.0, "std": [0.05, 0.1]}]
    scene["outputs"] = {"variables": [variable]}
    return getattr(plots, plot)(solderpaste.run(scene))


def test_the_sweep_figure_is_drawn_against_the_swept_parameter_without_the_spread():
    # Without radius_relative_std among the outputs the density figure put "grid point"
    # 0, 1, ... on its x axis under a title about the size dispersion.
    ax = std_sweep_figure("packing_density", "plot_sweep_density").axes[0]
    assert "grid point" not in ax.get_xlabel() and "[m]" in ax.get_xlabel()
    np.testing.assert_allclose(ax.lines[0].get_xdata(), [0.05, 0.1])


def test_the_contact_histogram_keeps_each_swept_powder_apart():
    # It pooled every std and particle number of a powder into one bar series.
    fig = std_sweep_figure("contact_frequency", "plot_sweep_contact_histogram")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert len(labels) == 2 and labels[0].endswith("std=0.05") and labels[1].endswith("std=0.1")


def test_a_powder_that_fixes_a_swept_parameter_sits_at_its_own_value():
    # A normal powder of std 0.1 beside one sweeping std over [0.05, 0.2] was copied to 0.05
    # and 0.2, values it does not have; equal spheres, which have no std, fill the dimension.
    scene = sweep_scene()
    scene["models"]["distribution"] = [
        {"name": "normal", "mean": 1.0, "std": 0.1, "label": "fixed"},
        {"name": "normal", "mean": 1.0, "std": [0.05, 0.2], "label": "swept"},
        {"name": "equal", "radius": 1.0, "label": "equal"}]
    scene["parameters"]["seeds"] = 1
    scene["outputs"] = {"variables": ["packing_density"]}
    ds = solderpaste.run(scene)
    rho = ds["packing_density"].isel(n_particles=0, seed=0)
    assert ds["std"].values.tolist() == [0.05, 0.1, 0.2]
    finite = {d: np.isfinite(rho.sel(distribution=d).values).tolist()
              for d in ("fixed", "swept", "equal")}
    assert finite == {"fixed": [False, True, False], "swept": [True, False, True],
                      "equal": [True, True, True]}
