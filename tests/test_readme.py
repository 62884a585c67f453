"""The README's map of the library is current: every module, name and test file it cites exists.

The chapter <-> module <-> test table and the layout block are what a newcomer reads first
(issue 18); a renamed module must not leave them pointing at nothing.
"""
import importlib
import pkgutil
import re
from pathlib import Path

import pytest

import course_lib

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _expand(ref: str) -> list[str]:
    """``course_lib.hybrid.{pegasus,table}`` -> the two dotted names."""
    m = re.fullmatch(r"(.*)\{([^}]*)\}(.*)", ref)
    if not m:
        return [ref]
    return [f"{m[1]}{part.strip()}{m[3]}" for part in m[2].split(",")]


def _cited_names() -> list[str]:
    return sorted({n for ref in re.findall(r"`(course_lib(?:\.[\w{},]+)+)`", README) for n in _expand(ref)})


def _resolve(dotted: str):
    """Import the longest module prefix of ``dotted`` and fetch the remaining attributes."""
    parts = dotted.split(".")
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ModuleNotFoundError:
            continue
        for attr in parts[k:]:
            obj = getattr(obj, attr)
        return obj
    raise ModuleNotFoundError(dotted)


@pytest.mark.parametrize("dotted", _cited_names())
def test_cited_library_names_exist(dotted):
    _resolve(dotted)


def test_cited_test_files_exist():
    globs = set(re.findall(r"`(tests/[\w*]+\.py)`", README))
    assert globs, "the README table cites no test files"
    missing = [g for g in globs if not list(ROOT.glob(g))]
    assert not missing, f"README cites test files that do not exist: {missing}"


def test_layout_lists_every_top_level_module():
    """Every public module and package directly under course_lib/ is named in the layout block."""
    layout = README[README.index("## Layout"):README.index("| chapter |")]
    names = [m.name for m in pkgutil.iter_modules(course_lib.__path__) if not m.name.startswith("_")]
    missing = [n for n in names if not re.search(rf"\b{n}(\.py|/)", layout)]
    assert not missing, f"the README layout does not list: {missing}"
    listed = set(re.findall(r"\b(\w+)\.py\b", layout.split("course_lib/", 1)[1].split("tests/", 1)[0]))
    every = {m.name.rsplit(".", 1)[-1] for m in pkgutil.walk_packages(course_lib.__path__, "course_lib.")}
    stale = [n for n in listed if n not in every]
    assert not stale, f"the README layout lists modules that do not exist: {stale}"
