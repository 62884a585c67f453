"""The thesis's experiments at paper scale: batched learners, their runner and its records.

==========================  ==========================================================  =======
module                      what is inside                                              chapter
==========================  ==========================================================  =======
:mod:`.mountain_car`        Q-learning on the 180 x 150 grid and NPGA with a 2-10-2      9
                            network on the mountain car (Figures 6.8, 6.9), and the
                            reference policies' episode lengths
:mod:`.uris`                NPGA with the 4-3-4 controller on URIS target following,     8
                            the alpha x beta grid (Figures 6.3-6.6)
:mod:`.social`              the social-learning experiment (``social_experiment``)        --
:mod:`.records`             :func:`~.records.load_record`: read a record of              8, 9
                            ``results/`` (``Record.meta``, ``Record.arrays``)
:mod:`.__main__`            the runner: ``python -m course_lib.experiments <figure>      --
                            --scale paper`` writes ``results/<figure>.npz`` and ``.json``
==========================  ==========================================================  =======

Wired figures: ``fig6_3``, ``fig6_4``, ``fig6_5`` (URIS, one row of the grid each) and
``fig6_8``, ``fig6_9`` (mountain car); see :mod:`course_lib.experiments.__main__`.
"""
from .records import Record, has_record, load_record

__all__ = ["Record", "has_record", "load_record"]
