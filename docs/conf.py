"""Sphinx configuration of modarm's documentation site (``bash scripts/docs.sh``).

Markdown pages through MyST (the user guide in ``guide/``, the derivations beside it, the
README as the front page), the API reference generated from the docstrings by autosummary
and autodoc (Google-style sections through napoleon), the furo theme: the layout of the
Pinocchio-adjacent projects pink and mink. Built offline (no intersphinx) and, in CI, with
warnings as errors (``-W --keep-going``).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from sphinx.ext.napoleon.docstring import GoogleDocstring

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
autodoc_default_options = {
    "members": True,
    "show-inheritance": True,
    "ignore-module-all": True,  # a package's __all__ re-exports: documented in their module
}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True
napoleon_attr_annotations = True
napoleon_custom_sections = [("Class attributes", "params_style")]

# An unqualified name in a type hint that several modules define (``Trajectory`` of the
# control and of the viewer, a table field ``kp``) links to the first: not an error.
suppress_warnings = ["ref.python"]


_LITERAL = re.compile(r"(``.+?``|`[^`]+`)")


def _literal_bars(app, what, name, obj, options, lines: list[str]) -> None:
    """The docstrings write ``|x|`` for an absolute value or a norm (``|e|``, ``|w|_2``): in
    reStructuredText a bar starts a substitution, so outside inline literals and literal
    blocks (after ``::``, or doctest ``>>>``) each bar is escaped to stand for itself."""
    block_indent = None
    for i, line in enumerate(lines):
        indent = len(line) - len(line.lstrip())
        if block_indent is not None:
            if not line.strip() or indent > block_indent:
                continue
            block_indent = None
        if line.rstrip().endswith("::"):
            block_indent = indent
        if "|" not in line or line.lstrip().startswith(">>>"):
            continue
        parts = _LITERAL.split(line)
        lines[i] = "".join(p if k % 2 else p.replace("|", "\\|") for k, p in enumerate(parts))


def _prose_attribute(self) -> list[str]:
    """An attribute's or a constant's docstring is prose (its type is its annotation):
    napoleon would read a first line ``Control periods [s]: 10 kHz ...`` as
    ``type: description``."""
    return self._consume_to_end()


GoogleDocstring._parse_attribute_docstring = _prose_attribute


def setup(app):
    app.connect("autodoc-process-docstring", _literal_bars)


highlight_language = "none"  # a literal block of a docstring is text (formulas), not Python
html_theme = "furo"
html_title = "modarm"
html_static_path: list[str] = []
