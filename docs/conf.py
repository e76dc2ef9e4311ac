"""Sphinx configuration of modarm's documentation site (``bash scripts/docs.sh``).

Markdown pages through MyST (the user guide in ``guide/``, the derivations beside it, the
README as the front page), the API reference generated from the docstrings by autosummary
and autodoc (Google-style sections through napoleon), the furo theme: the layout of the
Pinocchio-adjacent projects pink and mink. Built offline (no intersphinx) and, in CI, with
warnings as errors (``-W --keep-going``).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

project = "modarm"
author = "the modarm developers"
copyright = "modarm developers, BSD-2-Clause"  # noqa: A001 (Sphinx's name)
release = "0.1.0"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]
exclude_patterns = ["_build", "api/generated/*.md"]

# MyST: ::: fences for directives (the docs runner reads only ``` and ~~~ fences as code),
# heading anchors for links like development.md#tests
myst_enable_extensions = ["colon_fence"]
myst_heading_anchors = 3

# autodoc / autosummary: one page per module, its members documented where defined
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True
napoleon_attr_annotations = True

html_theme = "furo"
html_title = "modarm"
html_static_path: list[str] = []
