"""House rules for the chapter notebooks: stored stripped, in the table of contents, asserting mathematics."""
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "book").glob("*.ipynb"))
TOC = (ROOT / "_toc.yml").read_text()


def test_there_are_chapters():
    assert len(NOTEBOOKS) >= 2


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_outputs_are_stripped(path):
    nb = json.loads(path.read_text())
    dirty = [i for i, c in enumerate(nb["cells"]) if c["cell_type"] == "code" and (c.get("outputs") or c.get("execution_count"))]
    assert not dirty, f"{path.name}: cells {dirty} have outputs or execution counts; run `make strip`"
    assert "widgets" not in nb.get("metadata", {}), f"{path.name}: stored widget state; run `make strip`"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_in_toc_and_follows_the_chapter_pattern(path):
    assert f"book/{path.stem}" in TOC, f"{path.name} is not in _toc.yml"
    nb = json.loads(path.read_text())
    code = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
    text = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    assert len(re.findall(r"^\s*assert ", code, flags=re.M)) >= 5, f"{path.name}: too few assert cells"
    assert "{exercise}" in text and "{solution-start}" in text, f"{path.name}: needs exercises with solutions"
    assert re.search(r"^\(ch\d\d\)=", text, flags=re.M), f"{path.name}: needs a (chNN)= label"
    labels = re.findall(r":label: (\S+)|\$\$ \((\S+)\)", text)
    for label in (a or b for a, b in labels):
        assert label.startswith(path.stem[:2].join(["ch", "-"])), f"{path.name}: label {label} lacks its chapter prefix"
