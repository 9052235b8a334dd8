"""The gallery: one page per thesis figure and table the issue names, each of which runs
under quick settings, draws its figure and prints the thesis beside ours."""

from __future__ import annotations

import ast
import re
import runpy
from pathlib import Path

import pytest

from solderpaste.gallery import Comparison, compare, pick, quick

GALLERY = Path(__file__).parents[1] / "examples" / "gallery"
PAGES = sorted(p for p in GALLERY.rglob("*.py") if re.match(r"(fig|table|study)_", p.name))

#: The figures and tables of the thesis that the software computes (issue 7).
REQUIRED = (
    [f"fig_3_{i:02d}" for i in (2, 3, 4, 12, 13, 14, 15, 16)]
    + ["fig_4_20"]
    + [f"fig_5_{i:02d}" for i in (10, 11, 16, 17, 18, 19, 20, 21, 22, 23, 24)]
    + [f"fig_6_{i:02d}" for i in (2, 3, 7, 8, 9, 10, 12, 13, 14)]
    + ["table_5_1", "table_6_1"]
)


def _figures_of(page: Path) -> set[str]:
    """The figure ids a page covers: ``fig_6_08_and_6_09_...`` covers fig_6_08 and fig_6_09."""
    name = page.stem
    if name.startswith("table"):  # table_5_1_...: tables are numbered with one digit or more
        return {f"table_{a}_{int(b)}" for a, b in re.findall(r"(\d)_(\d+)", name)}
    return {f"fig_{a}_{int(b):02d}" for a, b in re.findall(r"(\d)_(\d\d)", name)}


def test_page_names_give_the_figures_they_cover():
    assert _figures_of(Path("fig_6_12_and_6_13_forces.py")) == {"fig_6_12", "fig_6_13"}
    assert _figures_of(Path("table_5_1_statistics.py")) == {"table_5_1"}


def test_every_named_figure_and_table_has_a_page():
    covered = set().union(*(_figures_of(p) for p in PAGES)) if PAGES else set()
    assert sorted(set(REQUIRED) - covered) == []


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_page_has_a_gallery_title(page):
    doc = ast.get_docstring(ast.parse(page.read_text()), clean=False)
    assert doc, "a sphinx-gallery page starts with its docstring"
    lines = [ln for ln in doc.strip().splitlines()]
    assert len(lines) >= 3 and set(lines[1]) == {"="} and len(lines[1]) >= len(lines[0])


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_page_runs_quick_draws_and_compares(page, tmp_path, monkeypatch, capsys):
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    monkeypatch.setenv("SOLDERPASTE_QUICK", "1")
    monkeypatch.chdir(tmp_path)
    plt.close("all")
    runpy.run_path(str(page), run_name="__main__")
    figures = plt.get_fignums()
    plt.close("all")
    out = capsys.readouterr().out
    assert figures, "every page draws its figure"
    if not page.name.startswith("study_"):
        assert "verdict" in out and ("agrees" in out or "differs" in out), \
            "every thesis page prints the thesis' value beside ours"


def test_quick_follows_the_environment(monkeypatch):
    monkeypatch.delenv("SOLDERPASTE_QUICK", raising=False)
    assert not quick() and pick(3000, quick=500) == 3000
    for value in ("1", "true", "YES", "on"):
        monkeypatch.setenv("SOLDERPASTE_QUICK", value)
        assert quick() and pick(3000, quick=500) == 500
    monkeypatch.setenv("SOLDERPASTE_QUICK", "0")
    assert not quick()


def test_comparison_verdicts():
    close = Comparison("rho", thesis=0.602, ours=0.6066, rtol=0.01)
    far = Comparison("rho", thesis=0.602, ours=0.62, rtol=0.01, why="walls")
    assert close.agrees and not far.agrees
    assert far.relative_difference == pytest.approx(0.018 / 0.602)
    assert not Comparison("x", thesis=1.0, ours=float("nan")).agrees
    assert Comparison("gap", thesis=0.0, ours=1e-9, rtol=0.0, atol=1e-8).agrees
    text = compare([close, far], title="T", echo=False)
    assert text.splitlines()[0] == "T"
    assert "agrees (within 1 %)" in text and "differs (beyond 1 %)" in text
    assert "* rho: walls" in text
    assert "+3.0 %" in text  # (0.62 - 0.602) / 0.602


def test_comparison_prints_spread(capsys):
    compare([Comparison("rho", thesis=0.602, ours=0.6066, spread=0.0009)])
    assert "0.6066 ± 0.0009" in capsys.readouterr().out
