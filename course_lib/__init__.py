"""course_lib: the small, hand-written library behind the book.

Modules mirror the chapters: :mod:`course_lib.mdp` (finite MDPs, chapter 2),
:mod:`course_lib.envs` (environments), :mod:`course_lib.rng` (seeding),
:mod:`course_lib.plotting` (figures).
"""
__version__ = "0.1.0"
