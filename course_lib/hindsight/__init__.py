"""Hindsight methods from the talk (chapters 10 and 11), one module per method and task.

==================  =======================================================================
module              contents
==================  =======================================================================
``pchid``           PCHID on deterministic grid worlds: BFS ground truth, TEST, TabularHID, DisplacementHID
``pchid_reach``     PCHID on PointReach: geometric ground truth, TEST, LinearHID
``her``             goal-conditioned tabular Q-learning +- HER on grid worlds
``her_reach``       tile-coded Q-learning +- HER on PointReach
``pehid``           PEHID on both (``pehid_grid``, ``pehid_reach``)
==================  =======================================================================

PointReach's physics is :func:`course_lib.envs.point_reach.point_reach_step`; no module here re-writes it.
"""

__all__ = ["pchid", "pchid_reach", "her", "her_reach", "pehid"]
