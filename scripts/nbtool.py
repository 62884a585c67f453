"""Tiny helper for authoring chapter notebooks from plain-text sources and for stripping outputs.

    python scripts/nbtool.py strip book/*.ipynb     # remove outputs / execution counts in place
"""
import sys

import nbformat


def strip(path: str) -> bool:
    nb = nbformat.read(path, as_version=4)
    changed = False
    for cell in nb.cells:
        if cell.cell_type == "code":
            if cell.outputs or cell.execution_count is not None:
                changed = True
            cell.outputs, cell.execution_count = [], None
    for key in ("widgets",):
        if key in nb.metadata:
            del nb.metadata[key]
            changed = True
    if changed:
        nbformat.write(nb, path)
    return changed


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] != "strip":
        sys.exit(__doc__)
    for p in sys.argv[2:]:
        if strip(p):
            print(f"stripped {p}")
