"""CF-1.11 compliance through the IOOS compliance checker (an independent implementation)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from solderpaste import io


def cf_problems(ds, folder: Path) -> list:
    """The checker's failed high- and medium-priority checks for ``ds`` written as an archive
    group would be (the checker reads a file's root group, so the study is written there)."""
    pytest.importorskip("compliance_checker")
    from compliance_checker.runner import CheckSuite, ComplianceChecker

    path = folder / "cf-check.nc"
    ds.to_netcdf(path, engine="netcdf4", encoding=io.archive._encoding(ds))
    CheckSuite.load_all_available_checkers()
    report = folder / "cf-report.json"
    _, errors = ComplianceChecker.run_checker(str(path), ["cf:1.11"], verbose=0,
                                              criteria="normal",
                                              output_filename=str(report), output_format="json")
    assert not errors
    result = json.loads(report.read_text())["cf:1.11"]
    return [(m["name"], m["msgs"]) for key in ("high_priorities", "medium_priorities")
            for m in result[key] if m["value"][0] != m["value"][1]]


def undescribed(ds) -> list[str]:
    """The variables of ``ds`` that do not describe themselves, each with what it lacks."""
    problems = []
    for kind, names in (("data variable", ds.data_vars), ("coordinate", ds.coords)):
        for name in names:
            var = ds[name]
            lacks = [key for key in ("long_name", "units", "description")
                     if not str(var.attrs.get(key, "")).strip()]
            if var.dtype.kind in "USO":  # a string variable has no units (CF)
                lacks = [key for key in lacks if key != "units"]
            if kind == "coordinate" and var.dims == (name,):  # an index: its long_name says it
                lacks = [key for key in lacks if key != "description"]
            if lacks:
                problems.append(f"{kind} {name!r} lacks {', '.join(lacks)}")
    return problems
