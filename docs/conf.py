"""Sphinx configuration of the solderpaste documentation."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE / "_ext"))

import solderpaste  # noqa: E402

project = "solderpaste"
author = "The solderpaste developers"
release = version = solderpaste.__version__
extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.intersphinx",
    "numpydoc",
    "scene_reference",
    "sphinx_gallery.gen_gallery",
]
autosummary_generate = True
autodoc_default_options = {"members": True, "show-inheritance": True}
numpydoc_show_class_members = False
numpydoc_validation_checks: set[str] = set()
exclude_patterns = ["_build", "_generated/README.md", "auto_gallery/**/*.ipynb"]
html_theme = "alabaster"
html_static_path: list[str] = []
intersphinx_mapping: dict[str, tuple[str, None]] = {}
nitpicky = False
# numpydoc References sections list works that the text need not cite inline.
suppress_warnings = ["autosummary.import_cycle", "ref.citation"]

# The gallery: one page per thesis figure or table (examples/gallery/<chapter>/), each run at
# build time. CI sets SOLDERPASTE_QUICK=1 so the examples use their quick settings (see
# solderpaste.gallery); a failing example fails the build.
sphinx_gallery_conf = {
    "examples_dirs": "../examples/gallery",
    "gallery_dirs": "auto_gallery",
    "filename_pattern": r"/(fig|table|study)_",
    "ignore_pattern": r"/_",
    "subsection_order": [f"../examples/gallery/{d}" for d in (
        "chapter_3", "chapter_4", "chapter_5", "chapter_6", "studies")],
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
    "download_all_examples": False,
    "remove_config_comments": True,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "capture_repr": (),
    "show_memory": False,
    "min_reported_time": 1,
    "write_computation_times": False,
}
