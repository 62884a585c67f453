"""Small, honest simulations of the thesis's chapter-4 case studies (helicopter, weightlifter, quadruped, balancing).

One interface for every body: a parameter object with no state whose methods are pure functions
of a whole batch -- ``sample_starts(n, rng)`` draws start states and ``step`` maps states and
actions (and, for the helicopter, noise) to next states; the learners beside each body
(PEGASUS via :mod:`course_lib.hybrid.pegasus`, simple random search, Kohl and Stone's finite
differences, Kimura's actor-critic) call these.  They are not Gymnasium environments because
each study's learner rolls out whole batches of fixed scenarios.  Used by chapter 7.

* :mod:`.helicopter` -- :class:`~.helicopter.HoverModel` (PEGASUS is :mod:`course_lib.hybrid.pegasus`), thesis 4.1;
* :mod:`.weightlifter` -- :class:`~.weightlifter.Weightlifter` and simple random search, 4.2;
* :mod:`.quadruped` -- :class:`~.quadruped.GaitSpeed` and Kohl and Stone's finite differences, 4.3;
* :mod:`.balance` -- :class:`~.balance.Pendulum` and Kimura's traced actor-critic, 4.4-4.5.
"""

__all__ = ["balance", "helicopter", "quadruped", "weightlifter"]
