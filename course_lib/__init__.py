"""course_lib: the small, hand-written library behind the book.

One implementation per concept, in the module its name says.  Floors, from the ground up:

==================  ==========================================================================  ========
module              contents                                                                    chapters
==================  ==========================================================================  ========
``rng``             ``as_generator``, ``spawn``: the rng rule (None | int | Generator)          all
``_checks``         the one validator set (reals, counts, arrays, indices, distributions,       all
                    divergence), one message style
``sampling``        the one soft-max, log-soft-max and inverse-CDF categorical draw             3-12
``stats``           mean and standard error over runs, 95 % intervals, ``within_se``            all
``envs``            every environment (physics as pure step functions) and ``BatchEnv``,        1-12
                    the one batch interface (Gymnasium's vector conventions)
``mdp``             finite MDPs: Bellman operators, solvers, ``FiniteMDP.simulator``            2-5
``returns``         discounted returns and returns-to-go                                        1
``policies``        ``SoftmaxPolicy`` (eq. 3.9) on observation features                         3-5
``testbeds``        the exact-gradient laboratory's MDPs (chain, corridor)                      3-5, 12
``pg``              exact gradients and the policy-gradient learners of thesis chapter 3        3-4
``hybrid``          policy-value methods: Jaakkola, VAPS, compatible, actor-critics, PEGASUS    5-6
``robotics``        the case studies of thesis chapter 4                                        7
``nn``, ``npga``    the MLP and Adam; the Neural Policy Gradient Algorithm (thesis ch. 5)       8-9, 12
``experiments``     paper-scale runners and records (mountain car, URIS, social)                8-9, 12
``hindsight``       PCHID, HER, PEHID (the talk)                                                10-11
``ou``              Ornstein-Uhlenbeck policy evolution and first hitting times                 11
``ppo``             PPO: config, policy, rollout, update, training loop                         12
``diversity``,      policy metric spaces and uniqueness; the social-influence constraints      12
``social``
``gradcheck``       complex-step and finite-difference derivative checks                        3-6
``listings``        ``lines_citing``: show the code line that implements an equation            3-12
``plotting``        shared figures and ``band`` (mean and 95 % band over runs)                  all
==================  ==========================================================================  ========
"""
__version__ = "0.1.0"

__all__ = ["diversity", "envs", "experiments", "gradcheck", "hindsight", "hybrid", "listings", "mdp", "nn",
           "npga", "ou", "pg", "plotting", "policies", "ppo", "returns", "rng", "robotics", "sampling",
           "social", "stats", "testbeds"]
