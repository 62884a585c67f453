"""Policy-gradient methods of the thesis, chapter 3 (book chapters 3 and 4): exact quantities and learners.

==================  ======================================================================
module              contents
==================  ======================================================================
``exact``           exact average reward, gradients and variances on a finite (PO)MDP
``trajectories``    exact enumeration of finite-horizon trajectories
``reinforce``       Williams' REINFORCE (episodic, recurrent-state episodes)
``kimura``          Kimura's eligibility-trace estimator and learner
``gpomdp``          Baxter and Bartlett's GPOMDP estimator and OLPOMDP learner
``marbach``         Marbach and Tsitsiklis's likelihood-ratio method
``simulation``      ``fixed_policy_simulator``: many paths under one parameter vector
``results``         ``LearningResult`` and the ``Recorder`` of exact eta at checkpoints
==================  ======================================================================

The learners step :meth:`course_lib.mdp.FiniteMDP.simulator` (one generator shared with the policy).
"""

__all__ = ["exact", "gpomdp", "kimura", "marbach", "reinforce", "results", "simulation", "trajectories"]
