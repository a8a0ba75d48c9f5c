"""Sphinx configuration of the manual (make docs; CI builds it with warnings as errors).

The pages are Markdown (myst-parser). The reference pages are generated at build time
from the code (docs/_ext/reference.py): the case-file schema, the solver's
--print-parameters, the workflow's targets, the table's columns, the netCDF variables and
the exit codes, so they cannot drift from what the code does.
"""

import sys
import tomllib
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))
sys.path.insert(0, str(ROOT))

project = "aortic-fsci"
author = "The aortic-fsci developers"
release = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
version = release
copyright = "the aortic-fsci developers"

extensions = ["myst_parser", "sphinx.ext.mathjax", "reference", "measured_tables"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
# Headings get anchors, so that pages can link to a section: [text](page.md#anchor).
myst_heading_anchors = 3
source_suffix = {".md": "markdown"}
# _generated/ holds tables that pages include; they are no pages of their own.
exclude_patterns = ["_build", "_generated", "README.md"]
# Every internal reference must resolve: a broken link is a warning, and CI makes it an error.
nitpicky = True
html_theme = "furo"
html_title = f"aortic-fsci {release}"
html_static_path = []
