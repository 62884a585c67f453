import pytest

from course_lib.hybrid import table


def test_every_cell_has_a_status_and_evidence_or_says_it_has_none():
    for method, (_, cells) in table.ROWS.items():
        assert set(cells) == set(table.COLUMNS), method
        for column, cell in cells.items():
            assert cell.status in table.STATUSES, (method, column)
            assert (cell.label is None) == (cell.status == "not demonstrated"), (method, column)
            if cell.status == "demonstrated":
                assert cell.book == cell.thesis, (method, column)
            if cell.status == "disputed":
                assert cell.book != cell.thesis, (method, column)


def test_rendering_links_demonstrated_strikes_disputed_and_flags_claims():
    md = table.table_markdown()
    lines = md.splitlines()
    assert len(lines) == 2 + len(table.ROWS)
    assert md.count("not demonstrated here") == len(table.not_demonstrated()) > 0
    assert md.count("~~") == 2 * len(table.disagreements())
    for method, column, thesis, book in table.disagreements():
        assert f"**{book}** (thesis: ~~{thesis}~~)" in md
    n_links = sum(1 for _, (_, cells) in table.ROWS.items() for c in cells.values() if c.label)
    assert md.count("](0") == n_links


def test_bad_status_is_rejected():
    bad = table.Cell("Yes", "Yes", "probably", None)
    with pytest.raises(ValueError, match="status"):
        table._render(bad, True)


def test_every_implementation_exists_and_every_linked_section_is_a_book_label():
    import importlib
    import json
    import pathlib
    import re

    book = pathlib.Path(__file__).resolve().parents[1] / "book"
    labels = set()
    for nb in book.glob("*.ipynb"):
        for cell in json.loads(nb.read_text())["cells"]:
            if cell["cell_type"] == "markdown":
                labels |= set(re.findall(r"^\((ch\d\d-[\w-]+)\)=", "".join(cell["source"]), flags=re.M))
    assert labels
    for method, (impl, cells) in table.ROWS.items():
        module, _, name = impl.rpartition(".") if impl.count(".") > 2 else (impl, "", "")
        obj = importlib.import_module(module)
        assert not name or hasattr(obj, name), impl
        for column, cell in cells.items():
            assert cell.label is None or cell.label in labels, f"{method} / {column}: no section {cell.label}"


def test_show_thesis_must_be_a_bool():
    with pytest.raises(TypeError, match="show_thesis must be True or False"):
        table.table_markdown(show_thesis="no")
