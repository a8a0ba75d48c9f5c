"""Tables of the manual made from the files that hold their numbers, at build time.

The golden values' table (verification.md) comes from tests/golden/values.json through
tests/golden.py's own formatter, the one the tests compare runs against: the manual
shows what is checked, never a copy that could drift.
"""

import importlib.util
import json
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"


def _golden_module():
    spec = importlib.util.spec_from_file_location("golden", ROOT / "tests" / "golden.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def golden_values_table() -> str:
    golden = _golden_module()
    return golden.markdown(json.loads(golden.VALUES.read_text())) + "\n"


def write_tables(app=None) -> None:
    GENERATED.mkdir(exist_ok=True)
    target = GENERATED / "golden_values.md"
    text = golden_values_table()
    # Written only when it changed, so that Sphinx does not rebuild every page each time.
    if not target.exists() or target.read_text() != text:
        target.write_text(text)


def setup(app):
    app.connect("builder-inited", write_tables)
    return {"parallel_read_safe": True}
