"""The studies ``microstructure``, ``powder-viscosity`` and ``powder-design``: Datasets, errors,
re-use of packings, starting from an archive, and the thesis' values (5.4.2, 6.1.3)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.core.errors import SceneError
from solderpaste.core.relaxation import RelaxationConvergenceWarning
from solderpaste.studies import microstructure as sm

RADIUS = 15e-6


def micro_scene(**parameters):
    return {"study": "microstructure", "seed": 5,
            "models": {"distribution": {"name": "normal", "mean": RADIUS, "std": 0.1 * RADIUS}},
            "parameters": {"n_particles": 300, "tolerance": 1e-3, **parameters}}


def viscosity_scene(powders=None, **parameters):
    powders = powders or [{"name": "equal", "radius": RADIUS, "label": "equal"},
                          {"name": "normal", "mean": RADIUS, "std": 0.3 * RADIUS,
                           "label": "sigma=0.30"}]
    return {"study": "powder-viscosity", "seed": 7,
            "models": {"distribution": powders,
                       "viscosity": [{"name": "sengun", "label": "sengun"},
                                     {"name": "modified-n", "n": 1.5, "label": "modified-n"}]},
            "parameters": {"n_particles": 300, "seeds": 2, "tolerance": 1e-3,
                           "phi": [0.3, 0.5], **parameters}}


def round_trip(ds, tmp_path):
    group = io.save(ds, tmp_path / "a.nc")
    xr.testing.assert_identical(io.open_study(tmp_path / "a.nc", group), ds)


# -- microstructure -------------------------------------------------------------------------------
def test_microstructure_has_per_particle_and_per_pair_variables(tmp_path):
    ds = solderpaste.run(micro_scene())
    for name in ("radius", "neighbour_number"):
        assert ds[name].dims == ("particle",)
    assert ds["centre"].dims == ("particle", "axis")
    assert ds["pair_gap"].dims == ("pair",)
    first, second = ds["pair_first"].values, ds["pair_second"].values
    assert np.all(first < second) and second.max() < ds.sizes["particle"]
    # every pair counts once for each end: the neighbour numbers add up
    assert ds["neighbour_number"].sum() == 2 * ds.sizes["pair"]
    assert ds["pair_gap"].min() > 0.0 and ds["pair_gap"].max() < 0.3
    assert float(ds["box"].prod()) == pytest.approx(
        4 / 3 * np.pi * float((ds["radius"] ** 3).sum()) / 0.5, rel=1e-12)  # phi = 0.5
    round_trip(ds, tmp_path)


def test_microstructure_solid_fraction_above_the_packing_density_is_refused():
    with pytest.raises(Exception, match="solid_fraction"):
        solderpaste.run(micro_scene(solid_fraction=0.7))


def test_unknown_relaxation_algorithm_is_refused():
    scene = micro_scene()
    scene["models"]["relaxation"] = "relocaton"
    with pytest.raises(SceneError, match="relocation"):
        solderpaste.run(scene)


def test_microstructure_thresholds_are_a_dimension():
    ds = solderpaste.run(micro_scene(neighbour_threshold=[0.5, 0.1, 0.3]))
    assert ds["neighbour_threshold"].values.tolist() == [0.1, 0.3, 0.5]
    z = ds["mean_neighbour_number"].isel(distribution=0, seed=0).values
    assert z[0] < z[1] < z[2]


def test_microstructure_from_an_archived_packing(tmp_path):
    packing = solderpaste.run({
        "study": "packing", "seed": 3,
        "models": {"distribution": {"name": "equal", "radius": RADIUS}},
        "parameters": {"n_particles": 300, "tolerance": 1e-3, "boundary": "periodic"},
        "outputs": {"variables": ["radius", "centre", "box", "packing_density",
                                  "converged"]}})
    group = io.save(packing, tmp_path / "p.nc")
    scene = micro_scene(packing_archive=str(tmp_path / "p.nc"), packing_group=group)
    del scene["models"]["distribution"]
    ds = solderpaste.run(scene)
    assert float(ds["packing_density"][0, 0]) == pytest.approx(float(packing["packing_density"]))
    np.testing.assert_array_equal(ds["radius"].values, packing["radius"].values)
    assert ds.attrs["boundary"] == "periodic"


def test_unconverged_packing_is_flagged_or_refused():
    with pytest.raises(SceneError, match="converge"):
        solderpaste.run(micro_scene(max_sweeps=1))
    from solderpaste.packing.microstructure import PasteOverlapWarning

    with pytest.warns(RelaxationConvergenceWarning, match="used in the statistics"), \
            pytest.warns(PasteOverlapWarning, match="overlapping pairs"):
        # (a packing stopped after one sweep still overlaps deeply: the paste says so too)
        ds = solderpaste.run(micro_scene(max_sweeps=1, unconverged="include"))
    assert int(ds["converged"].sum()) == 0  # used, but flagged


# -- re-use of packings ---------------------------------------------------------------------------
def test_a_repeated_powder_is_packed_once(monkeypatch):
    calls = []
    real = sm.pack_point

    def counting(*args, **kwargs):
        calls.append(args[0])
        return real(*args, **kwargs)

    monkeypatch.setattr(sm, "pack_point", counting)
    sm._MEMO.clear()
    powder = {"name": "equal", "radius": RADIUS}
    ds = solderpaste.run(viscosity_scene([{**powder, "label": "a"}, {**powder, "label": "b"}]))
    assert len(calls) == 2  # two seeds, one powder
    np.testing.assert_array_equal(ds["packing_density"][0], ds["packing_density"][1])


def test_the_memo_returns_the_same_packing_for_the_same_seed():
    sm._MEMO.clear()
    seed = np.random.SeedSequence(11)
    dist, relax = ("equal", {"radius": RADIUS}), ("relocation", {})
    settings = {"boundary": "walls", "initial_density": 0.8, "tolerance": 1e-3,
                "box_shape": (1.0, 1.0, 1.0), "max_sweeps": None}
    a = sm.packing_point(dist, relax, 200, settings, seed=seed)
    b = sm.packing_point(dist, relax, 200, settings, seed=np.random.SeedSequence(11))
    assert a is b
    c = sm.packing_point(dist, relax, 200, settings, seed=np.random.SeedSequence(12))
    assert c is not a


# -- powder-viscosity -----------------------------------------------------------------------------
def test_powder_viscosity_takes_each_models_phi_m_from_the_packing(tmp_path):
    ds = solderpaste.run(viscosity_scene())
    rho = ds["mean_packing_density"]
    np.testing.assert_allclose(ds["mean_packing_density"], ds["packing_density"].mean("seed"))
    pm = ds["max_solid_fraction"]
    np.testing.assert_allclose(pm.sel(model="modified-n"), rho, rtol=1e-12)      # (6.17)
    np.testing.assert_allclose(pm.sel(model="sengun"), rho / 1.145, rtol=1e-12)  # 6.1.3
    assert ds["relative_viscosity_error"].sel(phi=0.5).min() > 0.0
    round_trip(ds, tmp_path)


def test_viscosity_error_follows_the_derivative_of_eta_in_rho():
    # sigma_eta ~ |d eta / d rho| sigma_rho, for (6.17) with phi_m = rho
    ds = solderpaste.run(viscosity_scene())
    model = solderpaste.load("viscosity", "modified-n", n=1.5)
    rho = float(ds["mean_packing_density"][0])
    se = float(ds["packing_density_standard_error"][0])
    h = 1e-6
    deriv = (model.relative_viscosity(0.5, rho + h) - model.relative_viscosity(0.5, rho - h)) \
        / (2 * h)
    err = float(ds["relative_viscosity_error"].sel(model="modified-n", phi=0.5)[0])
    assert err == pytest.approx(abs(float(deriv)) * se, rel=0.05)


def test_viscosity_ratio_is_the_quotient_of_the_powders():
    ds = solderpaste.run(viscosity_scene(compare_phi=[0.5]))
    eta = ds["relative_viscosity"].sel(phi=0.5)
    ratio = ds["viscosity_ratio"].sel(compare_phi=0.5, numerator="equal",
                                      denominator="sigma=0.30")
    np.testing.assert_allclose(ratio, eta.sel(distribution="equal")
                               / eta.sel(distribution="sigma=0.30"), rtol=1e-12)


def test_powder_viscosity_refuses_a_powder_that_never_converged():
    with pytest.raises(SceneError, match="converged"):
        solderpaste.run(viscosity_scene(max_sweeps=1))
    with pytest.raises(SceneError, match="converge"):
        solderpaste.run(viscosity_scene(max_sweeps=1, unconverged="raise"))


def test_powder_viscosity_is_independent_of_the_executor():
    from concurrent.futures import ThreadPoolExecutor

    from solderpaste.studies.runner import run_scene
    from solderpaste.studies.scene import load_scene

    sm._MEMO.clear()
    a = solderpaste.run(viscosity_scene())
    sm._MEMO.clear()
    with ThreadPoolExecutor(2) as pool:
        b = run_scene(load_scene(viscosity_scene()), executor=pool)
    np.testing.assert_array_equal(a["packing_density"], b["packing_density"])


@pytest.mark.slow
def test_table_6_1_from_simulated_packings():
    # Thesis 6.1.3 / Table 6.1 quote rho = 0.60, 0.62, 0.63 for sigma = 0.00, 0.22, 0.30 (to
    # two digits) and, at phi = 0.50, eta_0.00/eta_0.22 = 1.78, eta_0.00/eta_0.30 = 2.28
    # (Sengun) and 1.49, 1.76 ((6.17)). Our log-normal packings (3000 particles, walls,
    # 3 seeds) reach rho within 0.01 of the thesis' (0.606, 0.616, 0.624), but their spread
    # in rho is smaller than the thesis' rounded 0.60 -> 0.63, and the ratios, steep in
    # phi_m, come out smaller: 1.33, 1.62 (Sengun) and 1.21, 1.40 ((6.17)), each +- 0.01-0.03
    # (the study's viscosity_ratio_error, from the spread over the seeds), in the same order.
    # Those are the values docs/microstructure.rst quotes; they are checked here to three
    # times their error, and the thesis' are checked to lie beyond them (the documented
    # disagreement), rather than a band wide enough to hold both.
    # Most log-normal packings stop at the relocation's max_rounds unconverged (flagged in
    # converged): they are included here.
    scene = viscosity_scene([
        {"name": "equal", "radius": RADIUS, "label": "0.00"},
        {"name": "lognormal", "mean": RADIUS, "std": 0.22 * RADIUS, "label": "0.22"},
        {"name": "lognormal", "mean": RADIUS, "std": 0.30 * RADIUS, "label": "0.30"}],
        n_particles=3000, seeds=3, tolerance=1e-4, compare_phi=[0.5], unconverged="include")
    with pytest.warns(RelaxationConvergenceWarning, match="max_rounds"):
        ds = solderpaste.run(scene)
    rho = ds["mean_packing_density"].values
    np.testing.assert_allclose(rho, [0.60, 0.62, 0.63], atol=0.012)
    assert rho[0] < rho[1] < rho[2]
    r = ds["viscosity_ratio"].sel(compare_phi=0.5, numerator="0.00")
    err = ds["viscosity_ratio_error"].sel(compare_phi=0.5, numerator="0.00")
    for m, thesis, quoted in (("sengun", {"0.22": 1.78, "0.30": 2.28},
                               {"0.22": 1.33, "0.30": 1.62}),
                              ("modified-n", {"0.22": 1.49, "0.30": 1.76},
                               {"0.22": 1.21, "0.30": 1.40})):
        for d, value in thesis.items():
            ours = float(r.sel(model=m, denominator=d))
            e = float(err.sel(model=m, denominator=d))
            assert 0.0 < e < 0.05
            assert abs(ours - quoted[d]) < 3.0 * e + 0.005  # + the docs' rounding
            assert ours + 3.0 * e < value
    for m in ("sengun", "modified-n"):
        assert 1.0 < float(r.sel(model=m, denominator="0.22")) \
            < float(r.sel(model=m, denominator="0.30"))


# -- powder-design ---------------------------------------------------------------------------------
def design_scene(**parameters):
    return {"study": "powder-design", "seed": 610,
            "models": {"distribution": [
                {"name": "mixture", "label": "two normals", "components": [
                    {"name": "normal", "count": 2400, "mean": 11.5e-6, "std": 1e-6},
                    {"name": "normal", "count": 600, "mean": 21e-6, "std": 1e-6}]},
                {"name": "lognormal", "mean": 15.5e-6, "std": 4.5e-6, "label": "log-normal"}]},
            "parameters": {"n_particles": 300, "seeds": 2, "tolerance": 1e-3,
                           "size_ratios": [1.0, 1.6, 2.5], "large_fractions": [0.2, 0.4],
                           **parameters}}


def test_powder_design_fraction_outside_the_window(tmp_path):
    ds = solderpaste.run(design_scene())
    out = ds["fraction_outside"]
    # thesis 6.1.3: "less than 6 %" outside 20-45 um for the mixture (6.7 % by its cdf),
    # much more for the log-normal powder
    assert float(out.sel(distribution="two normals")) == pytest.approx(0.067, abs=0.005)
    assert float(out.sel(distribution="log-normal")) > 0.12
    round_trip(ds, tmp_path)


def test_powder_design_leaves_out_ratios_beyond_the_window_and_marks_the_best():
    ds = solderpaste.run(design_scene())
    eta = ds["design_viscosity"]
    assert np.all(np.isnan(eta.sel(size_ratio=2.5)))  # the large powder leaves the window
    best = float(eta.min())
    assert ds.attrs["best_viscosity"] == pytest.approx(best)
    ind = ds["indistinguishable"]
    assert int(ind.sel(size_ratio=ds.attrs["best_size_ratio"],
                       large_fraction=ds.attrs["best_large_fraction"])) == 1
    assert ds.attrs["design_noise"] > 0.0


@pytest.mark.slow
def test_figure_6_10_mixture_packs_to_about_0_63():
    # thesis 6.1.3: the mixture's random loose packing density is about 0.63
    # (its packings mostly stop at the relocation's max_rounds unconverged: included)
    with pytest.warns(RelaxationConvergenceWarning, match="max_rounds"):
        ds = solderpaste.run(design_scene(n_particles=3000, seeds=2, tolerance=1e-4,
                                          size_ratios=[1.0], large_fractions=[0.2],
                                          unconverged="include"))
    rho = float(ds["mean_packing_density"].sel(distribution="two normals"))
    assert rho == pytest.approx(0.63, abs=0.015)


def test_powder_design_refuses_a_bad_window():
    with pytest.raises(SceneError, match="window"):
        solderpaste.run(design_scene(window=[45e-6, 20e-6]))
