"""Work that cannot fit in memory is refused before it starts, with an estimate."""

from __future__ import annotations

import pytest

import solderpaste
from solderpaste.core import budget
from solderpaste.core.budget import check_memory, format_bytes
from solderpaste.core.errors import SceneError


def test_format_bytes_uses_binary_units():
    assert format_bytes(512) == "512 B"
    assert format_bytes(1.5 * 2**30) == "1.5 GiB"
    assert format_bytes(600 * 1e12) == "546 TiB"  # 6e14 / 2**40


def test_check_memory_passes_what_fits_and_names_what_does_not():
    check_memory("x", 2**20, parameter="n", value=1, advice="a", available=2**30)
    with pytest.raises(SceneError) as err:
        check_memory("a packing of 1e+12 particles", 6e14, parameter="n_particles",
                     value=10**12, advice="ask for fewer particles", available=24 * 2**30)
    text = str(err.value)
    assert "'n_particles' = 1000000000000" in text and "546 TiB" in text  # 6e14 B
    assert "24 GiB" in text and "ask for fewer particles" in text


def test_available_memory_is_positive_here():
    assert budget.available_memory() is None or budget.available_memory() > 2**20


@pytest.mark.parametrize("study", ["packing", "packing-sweep", "packing-convergence",
                                   "relaxation-comparison", "microstructure",
                                   "powder-viscosity"])
def test_an_oversized_packing_is_refused_before_any_work(study, monkeypatch):
    # The study's module is imported first: one imported under the patch below would keep
    # the patched map_points for the rest of the session (relaxation-comparison's did).
    solderpaste.core.registry.get_registry().load_class("study", study)
    monkeypatch.setattr(budget, "available_memory", lambda: 2**30)  # a 1 GiB machine

    def no_work(*args, **kwargs):
        raise AssertionError("work started")

    monkeypatch.setattr("solderpaste.studies.packing.pack_point", no_work)
    monkeypatch.setattr("solderpaste.studies.sweep.map_points", no_work)
    with pytest.raises(SceneError, match=r"'n_particles' = 5000000: a packing of 5e\+06 "
                                         r"particles needs about 2\.99 GiB"):
        solderpaste.run({"study": study, "models": {"distribution": "equal"},
                         "parameters": {"n_particles": 5_000_000}})
