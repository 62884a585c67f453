"""book/references.bib holds every entry of the thesis's bibliography (and the talk's papers)."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIB = (ROOT / "book" / "references.bib").read_text()
SEED = ROOT.parent / "shared" / "seeds" / "001_825688f26131f8b3.txt"


def bib_entries():
    """(key, author field, year) for each entry."""
    out = []
    for m in re.finditer(r"@\w+\{(\w+),(.*?)\}\s*(?=@|%|\Z)", BIB, flags=re.S):
        key, body = m.group(1), m.group(2)
        author = re.search(r"author\s*=\s*\{(.*?)\},", body, flags=re.S)
        year = re.search(r"year\s*=\s*\{(\d{4})\}", body)
        out.append((key, author.group(1) if author else "", year.group(1) if year else ""))
    return out


def test_keys_unique():
    keys = [k for k, _, _ in bib_entries()]
    assert len(keys) == len(set(keys)) and len(keys) >= 61


@pytest.mark.skipif(not SEED.exists(), reason="seed text not beside the repository")
def test_every_thesis_reference_is_in_the_bib():
    text = SEED.read_text()
    bibliography = text[text.index("\nBibliography\n"):]
    cited = re.findall(r"^- \[([^\]]+?),? (\d{4})\]", bibliography, flags=re.M)
    assert len(cited) == 54
    entries = bib_entries()
    missing = []
    for who, year in cited:
        surname = who.split()[0].replace("Tadrake", "Tedrake")  # the thesis misspells Tedrake
        if not any(surname.lower() in a.lower() and y == year for _, a, y in entries):
            missing.append(f"{who}, {year}")
    assert not missing, f"missing from references.bib: {missing}"


def test_talk_papers_present():
    for key in ("sun2019pchid", "sun2019pehid", "sun2019social", "andrychowicz2017"):
        assert f"{{{key}," in BIB
