"""Sphinx configuration of the deltagas manual: ``python -m sphinx -W -b html docs build/manual``."""

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the package of this tree, installed or not
sys.path.insert(0, str(HERE / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

import deltagas  # noqa: E402

project = "deltagas"
author = "deltagas developers"
copyright = "deltagas developers"  # noqa: A001
release = version = deltagas.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "deltagas_manual",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
templates_path = []

# every cross-reference must resolve: a broken reference is a warning, and the build runs with -W
nitpicky = True

# autodoc / numpydoc
autodoc_typehints = "none"  # types are stated in the numpydoc "Parameters" sections
autodoc_member_order = "bysource"
autodoc_default_options = {"exclude-members": "__init__, __new__"}
autodoc_mock_imports = []
numpydoc_show_class_members = False  # autodoc lists the members
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# MyST: docs/*.md are the chapters
myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 3

html_theme = "alabaster"
html_title = f"deltagas {release}"
html_static_path = []
html_theme_options = {"description": "Kinetic theory and simulation of the Delta-model", "page_width": "1180px",
                      "sidebar_width": "260px"}
