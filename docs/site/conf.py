"""Sphinx configuration of the kinstack documentation site (scripts/docs.sh builds it, warnings as
errors). The pages include the README's sections, the generated scenario reference, the
docstrings of the Python package and the doc comments of the C++ headers (cpp_api.py)."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))

project = "kinstack"
author = "the kinstack developers"
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon"]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build"]
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
html_theme = "alabaster"
html_static_path: list[str] = []
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
# The README's links point at files of the repository (benchmarks/RESULTS.md, scenarios/*.toml),
# not at pages of this site: the included sections keep them as they are.
# The README's sections nest their subsections one level deeper (###) than a page of its own
# would (##); the headings are kept as the README has them.
suppress_warnings = ["myst.xref_missing", "myst.header"]
# `x` in a docstring is code (a symbol, a shape), as in the README, not a cross-reference.
default_role = "code"


def _generate(app):
    import cpp_api

    out = HERE / "_generated"
    out.mkdir(exist_ok=True)
    (out / "cpp_api.md").write_text(cpp_api.render(ROOT / "cpp" / "include" / "kinstack"))


def setup(app):
    app.connect("builder-inited", _generate)
