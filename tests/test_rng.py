import numpy as np
import pytest

from course_lib.rng import as_generator, spawn, spawn_seeds


def test_int_seed_is_reproducible():
    assert as_generator(7).random() == as_generator(7).random()


def test_generator_is_passed_through():
    g = np.random.default_rng(0)
    assert as_generator(g) is g


def test_none_gives_fresh_entropy():
    assert as_generator(None).random() != as_generator(None).random()


def test_spawn_streams_are_independent_and_reproducible():
    a = [g.random(3) for g in spawn(42, 4)]
    b = [g.random(3) for g in spawn(42, 4)]
    np.testing.assert_array_equal(a, b)
    assert len({tuple(x) for x in a}) == 4


def test_spawn_from_generator_and_seedsequence():
    assert len(spawn(np.random.default_rng(1), 3)) == 3
    assert len(spawn_seeds(np.random.SeedSequence(1), 2)) == 2


@pytest.mark.parametrize("bad, exc, msg", [
    (1.5, TypeError, "rng must be None, a non-negative int"),
    ("seed", TypeError, "got str"),
    (np.random.RandomState(0), TypeError, "got RandomState"),
    (True, TypeError, "got bool"),
    (-3, ValueError, "non-negative integer, got -3"),
])
def test_bad_rng(bad, exc, msg):
    with pytest.raises(exc, match=msg):
        as_generator(bad)


@pytest.mark.parametrize("n", [0, -1, 2.0, True])
def test_bad_spawn_count(n):
    with pytest.raises(ValueError, match="n must be an integer >= 1"):
        spawn(0, n)


def test_as_generator_names_the_argument():
    with pytest.raises(TypeError, match="seed must be None"):
        as_generator(1.5, name="seed")
    with pytest.raises(ValueError, match="seed must be a non-negative"):
        as_generator(-1, name="seed")
