import pytest

from course_lib.pg.marbach import marbach
from course_lib.listings import lines_citing


def test_finds_the_tagged_line_only():
    out = lines_citing(marbach, "(3.13)")
    assert out.startswith("lam = lam + rate * alpha") and out.endswith("# (3.13)") and "\n" not in out


def test_missing_equation_is_an_error():
    with pytest.raises(LookupError, match=r"no code line of marbach cites \(9.99\)"):
        lines_citing(marbach, "(9.99)")
