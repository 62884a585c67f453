"""course_lib: the small, hand-written library behind the book.

Modules mirror the chapters: :mod:`course_lib.mdp` (finite MDPs, chapter 2),
:mod:`course_lib.envs` (environments), :mod:`course_lib.rng` (seeding),
:mod:`course_lib.plotting` (figures), :mod:`course_lib.policies` and
:mod:`course_lib.pg` (policy-gradient methods, chapters 3-4).
"""
__version__ = "0.1.0"
