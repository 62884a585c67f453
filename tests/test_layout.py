"""The library's layout rules of issue 18, checked mechanically.

* no private name (``_x``) is imported from another module -- neither inside ``course_lib`` nor
  by a chapter notebook (a shared helper is public, with a docstring, or lives where it is used);
* ``typing.get_type_hints`` works on every public function and method (annotations name things
  the module can resolve);
* every module says in a docstring what it holds.
"""
import ast
import importlib
import inspect
import json
import pkgutil
import re
import typing
from pathlib import Path

import pytest

import course_lib

ROOT = Path(__file__).resolve().parents[1]
MODULES = sorted(m.name for m in pkgutil.walk_packages(course_lib.__path__, "course_lib.")
                 if not m.name.endswith("__main__"))


def _module_file(name: str) -> Path:
    return Path(importlib.import_module(name).__file__)


def _private_imports(tree: ast.AST, package: str):
    """``(line, text)`` of every ``from <course_lib module> import _x`` and ``<module>._x`` attribute use."""
    imported_modules = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            is_ours = node.level > 0 or mod.startswith("course_lib")
            # _checks is the package's ground-floor validator set, private to the package but shared by
            # every module by design (STYLE.md); any other private module is private to its one user
            private_module = any(p.startswith("_") and not p.startswith("__") and p != "_checks"
                                 for p in mod.split("."))
            for alias in node.names:
                if is_ours and (private_module or (alias.name.startswith("_") and not alias.name.startswith("__"))):
                    yield node.lineno, f"from {'.' * node.level}{mod} import {alias.name}"
                elif is_ours:
                    imported_modules.add(alias.asname or alias.name)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("course_lib"):
                    if any(p.startswith("_") and not p.startswith("__") for p in alias.name.split(".")):
                        yield node.lineno, f"import {alias.name}"
                    imported_modules.add((alias.asname or alias.name).split(".")[0])
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
                and isinstance(node.value, ast.Name) and node.value.id in imported_modules):
            yield node.lineno, f"{node.value.id}.{node.attr}"


# the compiled kernels are private modules imported by the one public module they serve
KERNEL_IMPORTS = {("course_lib.envs.mountain_car", "_mountain_car_kernel"),
                  ("course_lib.experiments.uris", "_uris_kernel"),
                  ("course_lib.experiments.__main__", "_uris_kernel")}


@pytest.mark.parametrize("name", MODULES)
def test_no_private_name_imported_across_modules(name):
    tree = ast.parse(_module_file(name).read_text())
    bad = [f"line {ln}: {text}" for ln, text in _private_imports(tree, name)
           if not any(name == owner and kernel in text for owner, kernel in KERNEL_IMPORTS)]
    assert not bad, f"{name} uses private names of other modules: {bad}"


@pytest.mark.parametrize("path", sorted((ROOT / "book").glob("*.ipynb")), ids=lambda p: p.name[:2])
def test_chapters_import_no_private_name(path):
    cells = json.loads(path.read_text())["cells"]
    bad = []
    for k, cell in enumerate(cells):
        if cell["cell_type"] != "code":
            continue
        src = "".join(cell["source"])
        src = "\n".join(line for line in src.splitlines() if not line.lstrip().startswith(("%", "!")))
        try:
            tree = ast.parse(src)
        except SyntaxError:
            continue
        bad += [f"cell {k}: {text}" for _, text in _private_imports(tree, "")]
    assert not bad, f"{path.name} uses private names of course_lib: {bad}"


def _public_callables():
    seen = set()
    for name in MODULES:
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", []):
            obj = getattr(mod, attr, None)
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and getattr(obj, "__module__", "") == name:
                if id(obj) in seen:
                    continue
                seen.add(id(obj))
                if inspect.isfunction(obj):
                    yield f"{name}.{attr}", obj
                else:
                    for meth, fn in vars(obj).items():
                        if inspect.isfunction(fn) and (not meth.startswith("_") or meth == "__init__"):
                            yield f"{name}.{attr}.{meth}", fn


@pytest.mark.parametrize("qualname,fn", list(_public_callables()), ids=lambda x: x if isinstance(x, str) else "")
def test_type_hints_resolve(qualname, fn):
    typing.get_type_hints(fn)


@pytest.mark.parametrize("name", MODULES)
def test_every_module_has_a_docstring(name):
    doc = importlib.import_module(name).__doc__
    assert doc and len(doc.strip()) > 20, f"{name} has no module docstring saying what it holds"


def test_the_private_import_detector_finds_each_form():
    src = ("from ..mdp import _inverse_cdf\nfrom course_lib.pg import _common\nimport course_lib.pg._common\n"
           "from course_lib.pg import exact\nexact._check(1, 2)\nfrom .rng import as_generator\n"
           "from course_lib.experiments._uris_kernel import episode_numba\n")
    found = [text for _, text in _private_imports(ast.parse(src), "")]
    assert found == ["from ..mdp import _inverse_cdf", "from course_lib.pg import _common",
                     "import course_lib.pg._common",
                     "from course_lib.experiments._uris_kernel import episode_numba", "exact._check"], found
