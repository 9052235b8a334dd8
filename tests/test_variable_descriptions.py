"""Every Dataset variable a study writes describes itself: a non-empty ``long_name``,
``units`` (string variables: none, as CF allows) and ``description`` (a dimension coordinate,
a plain index, needs none), and every Output every registered study declares has a
description. Every example scene's Dataset is held to :func:`cf_check.undescribed` in
test_examples.py, which runs them all."""

from __future__ import annotations

import pytest

from solderpaste.core.registry import get_registry

from cf_check import undescribed


@pytest.mark.parametrize("study", get_registry().names("study"))
def test_every_output_of_every_study_has_a_description(study):
    cls = get_registry().load_class("study", study)
    assert cls.outputs
    for out in cls.outputs:
        assert out.long_name.strip(), f"{study}: {out.name} has no long_name"
        assert out.description.strip(), f"{study}: {out.name} has no description"
        assert out.attrs()["description"] == out.description


def test_the_check_finds_a_variable_that_does_not_describe_itself():
    import numpy as np
    import xarray as xr

    ds = xr.Dataset(
        {"good": ("i", np.zeros(2), {"units": "m", "long_name": "a", "description": "b"}),
         "bare": ("i", np.zeros(2), {"units": "m", "long_name": "a"}),
         "text": ("i", np.array(["x", "y"]), {"long_name": "a", "description": "b"})},
        coords={"i": ("i", [0, 1], {"units": "1", "long_name": "index"}),
                "label": ("i", ["p", "q"], {"long_name": "label"})})
    assert undescribed(ds) == ["data variable 'bare' lacks description",
                                "coordinate 'label' lacks description"]
