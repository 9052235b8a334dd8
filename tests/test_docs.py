"""The examples written in the docs and the package docstring run and print what they say."""

from __future__ import annotations

import doctest
from pathlib import Path

import pytest

import solderpaste

DOCS = Path(__file__).parents[1] / "docs"


@pytest.mark.parametrize("page", ["concepts.rst"])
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
