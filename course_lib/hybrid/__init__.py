"""Hybrid policy-value methods of thesis section 3.2 (chapters 5 and 6).

:mod:`~course_lib.hybrid.jaakkola` (Jaakkola, Singh and Jordan), :mod:`~course_lib.hybrid.vaps`
(Baird and Moore), :mod:`~course_lib.hybrid.compatible` (Sutton et al.'s compatible approximation),
:mod:`~course_lib.hybrid.actor_critic` (Kimura's and Konda's actor-critics) -- chapter 5;
:mod:`~course_lib.hybrid.pegasus` (Ng and Jordan) and :mod:`~course_lib.hybrid.table` (Table 3.1
regenerated) -- chapter 6.  The learners on finite MDPs step
:meth:`course_lib.mdp.FiniteMDP.simulator`, except where a docstring says why not.
"""

__all__ = ["actor_critic", "compatible", "jaakkola", "pegasus", "table", "vaps"]
