"""The examples written in the docs and the package docstring run and print what they say."""

from __future__ import annotations

import doctest
from pathlib import Path

import pytest

import solderpaste

DOCS = Path(__file__).parents[1] / "docs"


#: Every page with examples (only concepts.rst was run: the examples of the other pages could
#: go stale unnoticed).
PAGES = ("concepts.rst", "distributions.rst", "hydrodynamics.rst", "packing.rst",
         "pair_forces.rst", "relaxation.rst", "rheology.rst")


@pytest.mark.parametrize("page", PAGES)
def test_doc_page_examples_run(page):
    result = doctest.testfile(str(DOCS / page), module_relative=False,
                              optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def test_package_docstring_examples_run():
    result = doctest.testmod(solderpaste, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_gallery_docstring_examples_run():
    from solderpaste import gallery

    result = doctest.testmod(gallery, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_every_page_with_examples_is_run():
    with_examples = sorted(p.name for p in DOCS.glob("*.rst") if ">>> " in p.read_text("utf-8"))
    assert with_examples == sorted(PAGES)
