"""Reading the paper-scale records that ``python -m course_lib.experiments`` writes under ``results/``.

A record is two files: ``results/<figure>.npz`` (the arrays) and ``results/<figure>.json``
(command, seed, commit, date, wall time, scale, parameters).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["RESULTS", "Record", "load_record", "has_record"]

#: The repository's ``results/`` folder.
RESULTS = Path(__file__).resolve().parents[2] / "results"


@dataclass(frozen=True)
class Record:
    """One recorded run: ``meta`` is the JSON provenance, ``arrays`` the ``.npz`` contents (loaded)."""

    name: str
    meta: dict
    arrays: dict

    def __getitem__(self, key: str) -> np.ndarray:
        return self.arrays[key]


def has_record(name: str, folder=None) -> bool:
    """Whether ``results/<name>.json`` and ``.npz`` both exist."""
    if not isinstance(name, str) or not name:
        raise TypeError(f"name must be a figure name such as 'fig6_8'; got {name!r}")
    folder = RESULTS if folder is None else Path(folder)
    return (folder / f"{name}.json").is_file() and (folder / f"{name}.npz").is_file()


def load_record(name: str, folder=None) -> Record:
    """Load ``results/<name>.{json,npz}``; a FileNotFoundError says the command that makes it.

    >>> load_record("fig6_8").meta["figure"]
    'fig6_8'
    """
    if not isinstance(name, str) or not name:
        raise TypeError(f"name must be a figure name such as 'fig6_8'; got {name!r}")
    folder = RESULTS if folder is None else Path(folder)
    if not has_record(name, folder):
        raise FileNotFoundError(f"no record {name!r} in {folder}; make it with: "
                                f"python -m course_lib.experiments {name} --scale paper")
    meta = json.loads((folder / f"{name}.json").read_text())
    with np.load(folder / f"{name}.npz") as data:
        arrays = {k: data[k] for k in data.files}
    return Record(name, meta, arrays)
