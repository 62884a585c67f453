"""The case registry of tests/test_api.py: valid arguments for every public callable of course_lib.

One small block per callable: ``c(key, args, ...)`` where ``key`` is the callable's name,
matched as a dotted suffix of ``module.qualname`` (``"mdp.FiniteMDP.greedy_policy"``,
``"pchid.k_step_test"``), and ``args()`` builds VALID keyword arguments (tiny problems,
2-3 runs, a few steps).  Methods also give ``obj()``, a fresh instance (an environment already
reset, if the method needs it).  The kind of bad value each argument gets is inferred from its
name and valid value (see ``test_api.kind_of``); the options override it:

``kinds``   {name: kind}  one of count, index, real, array, dist, rng, bool, choice, object, skip
``dist``    names that are probability vectors / stochastic matrices (rows sum to 1)
``index``   {name: n}     integer index (or index array) in ``[0, n)``
``free``    names of arrays whose shape is free (no wrong-shape values tried)
``low``     {name: low}   lowest valid count (default 1)
``ranges``  {name: (low, high, low_open, high_open)} for reals (defaults by name in test_api.RANGES)
``nonneg``  arrays whose entries must be >= 0
``skip``    arguments not corrupted (say why in a comment)
``runtime_ok``  RuntimeError naming the argument is accepted too (environment state)

``ALLOW`` lists the callables deliberately without a case, each with its reason.
``ENVS`` lists the environments whose episode rules test_api checks (step before reset, after end).
"""
from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass
class Case:
    args: object
    obj: object = None
    kinds: dict = dataclasses.field(default_factory=dict)
    dist: tuple = ()
    index: dict = dataclasses.field(default_factory=dict)
    free: tuple = ()
    low: dict = dataclasses.field(default_factory=dict)
    high: dict = dataclasses.field(default_factory=dict)
    ranges: dict = dataclasses.field(default_factory=dict)
    nonneg: tuple = ()
    skip: tuple = ()
    runtime_ok: bool = False


CASES: dict[str, Case] = {}


def c(key, args, **kw):
    assert key not in CASES, key
    CASES[key] = Case(args, **kw)


# --- small building blocks -------------------------------------------------------------------

def get(name, *modules):
    """``name`` from the first of ``modules`` that has it (modules move while issue 18 lands)."""
    import importlib
    for m in modules:
        try:
            return getattr(importlib.import_module(m), name)
        except (ImportError, AttributeError):
            continue
    raise ImportError(f"{name} not found in {modules}")


def mdp():
    return get("chain_mdp", "course_lib.testbeds", "course_lib.pg.lab")(3)


def corridor():
    return get("corridor_mdp", "course_lib.testbeds", "course_lib.pg.lab")(4)


def pol():
    from course_lib.policies import SoftmaxPolicy
    return SoftmaxPolicy(np.eye(3), 2)


def theta():
    return np.array([[0.1, -0.2], [0.3, 0.0], [-0.1, 0.2]])


def pi():
    return np.array([[0.5, 0.5], [0.7, 0.3], [0.2, 0.8]])


def mu0():
    return np.array([0.5, 0.25, 0.25])


SMALL_MAP = "\n#####\n#S..#\n#..G#\n#####\n"


def grid(**kw):
    from course_lib.envs.gridworld import GridWorld
    return GridWorld(SMALL_MAP, **kw)


def reset(env, **kw):
    env.reset(seed=0, **kw)
    return env


def reach():
    from course_lib.envs.point_reach import PointReach
    return PointReach(max_steps=10)


def rng():
    return np.random.default_rng(0)


N_CELLS = 6   # SMALL_MAP has 6 free cells

# --- course_lib.diversity ----------------------------------------------------------------------

# leading axes broadcast by design (shapes (..., A) -> (...), documented): shapes free, the last axis checked
c("diversity.tv_distance", lambda: dict(p=pi(), q=pi()[::-1].copy()), dist=("p", "q"), free=("p", "q"))
c("diversity.gaussian_tv", lambda: dict(mu_p=np.zeros(2), mu_q=np.ones(2), std=0.5), ranges={"std": (0, None, True, False)},
  free=("mu_p", "mu_q"))
c("diversity.gaussian_tv_mc", lambda: dict(mu_p=np.zeros(2), std_p=np.ones(2), mu_q=np.ones(2), std_q=np.ones(2),
                                           n_samples=50, rng=0), nonneg=("std_p", "std_q"),
  free=("mu_p", "std_p", "mu_q", "std_q"))   # leading axes broadcast, a std may be a scalar (documented)
c("diversity.policy_distance", lambda: dict(pi_i=pi(), pi_j=pi()[::-1].copy(), rho=mu0()), dist=("pi_i", "pi_j", "rho"))
c("diversity.uniqueness", lambda: dict(pi=pi(), references=[pi()[::-1].copy()], rho=mu0()), dist=("pi", "rho"),
  kinds={"references": "object"})
c("diversity.visitation_distribution", lambda: dict(mdp=mdp(), pi=pi(), mu0=mu0(), horizon=4), dist=("pi", "mu0"))
c("diversity.trajectory_distance", lambda: dict(states=np.array([[0, 1, 2], [2, 1, 0]]), pi=pi(),
                                                pi_ref=pi()[::-1].copy()),
  dist=("pi", "pi_ref"), index={"states": 3}, free=("states",))

# --- course_lib.envs ---------------------------------------------------------------------------


def tab_batch():
    from course_lib.envs.batched import TabularBatchEnv
    m = mdp()
    return TabularBatchEnv(m.P, np.ones((3, 2, 3)), mu0(), 2, rng=0)


c("batched.TabularBatchEnv", lambda: dict(P=mdp().P, reward=np.ones((3, 2, 3)), mu0=mu0(), n_envs=2,
                                          terminal=np.array([False, False, True]), max_steps=5, rng=0),
  dist=("P", "mu0"))
c("batched.TabularBatchEnv.reset", lambda: dict(seed=0), obj=tab_batch, kinds={"seed": "seed"})
c("batched.TabularBatchEnv.step", lambda: dict(actions=np.array([0, 1])), obj=lambda: reset(tab_batch()),
  index={"actions": 2})
c("batched.check_batch_actions", lambda: dict(actions=np.array([0, 1]), n_envs=2, n_actions=2), index={"actions": 2})
c("episode.check_step", lambda: dict(started=True, ended=False))
c("episode.check_continuous_action", lambda: dict(action=np.array([0.1, -0.2]), dim=2))

c("GridWorld", lambda: dict(grid=SMALL_MAP, slip=0.1, step_reward=0.0, goal_reward=1.0, max_steps=10,
                            goal_conditioned=False, goal_anywhere=False, render_mode=None),
  kinds={"grid": "choice"})
c("GridWorld.move_probabilities", lambda: dict(), obj=grid)
c("GridWorld.to_mdp", lambda: dict(gamma=0.9, goal=None), obj=grid)
c("GridWorld.start_distribution", lambda: dict(), obj=grid)
c("GridWorld.reset", lambda: dict(seed=0, options=None), obj=grid, kinds={"seed": "seed"})
c("GridWorld.step", lambda: dict(action=1), obj=lambda: reset(grid()), index={"action": 4})
c("GridWorld.compute_reward", lambda: dict(achieved_goal=np.array([1, 1]), desired_goal=np.array([2, 3]), info=None),
  obj=lambda: grid(goal_conditioned=True))
c("GridWorld.render", lambda: dict(), obj=lambda: reset(grid(render_mode="ansi")))
c("GridWorld.batch", lambda: dict(n_envs=2, goal=None), obj=grid)


def car():
    from course_lib.envs.mountain_car import MountainCar
    return MountainCar(max_steps=20)


def car_batch():
    from course_lib.envs.mountain_car import MountainCarBatch
    return MountainCarBatch(2, max_steps=20, rng=0)


c("MountainCar", lambda: dict(actions=3, max_steps=20, render_mode=None), low={"actions": 2}, high={"actions": 3})
c("MountainCar.reset", lambda: dict(seed=0, options=None), obj=car, kinds={"seed": "seed"})
c("MountainCar.step", lambda: dict(action=1), obj=lambda: reset(car()), index={"action": 2})
c("MountainCar.render", lambda: dict(), obj=lambda: reset(car()))
c("MountainCarBatch", lambda: dict(n_envs=2, actions=3, max_steps=20, rng=0, kernel=None, autoreset=True), low={"actions": 2},
  high={"actions": 3})
c("MountainCarBatch.reset", lambda: dict(seed=0, options=None), obj=car_batch, kinds={"seed": "seed"})
c("MountainCarBatch.step", lambda: dict(actions=np.array([0, 1])), obj=lambda: reset(car_batch()),
  index={"actions": 2})
c("mountain_car.mountain_car_step", lambda: dict(p=np.array([-0.5, 0.1]), v=np.array([0.0, 0.01]),
                                                 thrust=np.array([1.0, -1.0])),
  free=("p", "v", "thrust"))      # documented: broadcastable against each other (the single car passes scalars)


def point_reach():
    return reach()


c("PointReach", lambda: dict(max_speed=0.1, radius=0.05, max_steps=10))
c("PointReach.reset", lambda: dict(seed=0, options=None), obj=reach, kinds={"seed": "seed"})
c("PointReach.step", lambda: dict(action=np.array([0.05, 0.0])), obj=lambda: reset(reach()))
c("PointReach.compute_reward", lambda: dict(achieved_goal=np.array([0.1, 0.1]), desired_goal=np.array([0.2, 0.1]),
                                            info=None), obj=reach,
  free=("achieved_goal", "desired_goal"))   # documented: shapes (..., 2), broadcast (HER relabels batches)
c("point_reach.point_reach_step", lambda: dict(x=np.array([[0.1, 0.2]]), u=np.array([[0.05, 0.0]]),
                                               max_speed=0.1),
  free=("x", "u"))                          # documented: shapes (..., 2), broadcast against each other


def routes():
    from course_lib.envs.point_routes import PointRoutes
    return PointRoutes(max_steps=10)


c("PointRoutes", lambda: dict(max_speed=0.15, obstacle_radius=0.5, goal_radius=0.2, max_steps=10))
c("PointRoutes.reset", lambda: dict(seed=0, options=None), obj=routes, kinds={"seed": "seed"})
c("PointRoutes.step", lambda: dict(action=np.array([0.1, 0.0])), obj=lambda: reset(routes()))
c("point_routes.point_routes_step", lambda: dict(x=np.array([[-1.0, 0.0]]), u=np.array([[0.1, 0.0]]),
                                                 max_speed=0.15, obstacle_radius=0.5, goal_radius=0.2))
c("point_routes.geodesic_distance", lambda: dict(x=np.array([[-1.0, 0.0], [0.0, 1.0]]), radius=0.5),
  free=("x",))


def uris_env():
    from course_lib.envs.uris import URISTargetFollowing
    return URISTargetFollowing()


def uris_batch():
    from course_lib.envs.uris import URISBatch
    return URISBatch(2, rng=0)


def uris_batch_reset():
    b = uris_batch()
    b.reset(seed=0)
    return b


c("URISTargetFollowing", lambda: dict(variant="random", params="corrected", surge_force=60.0, yaw_torque=2.0))
c("URISTargetFollowing.reset", lambda: dict(seed=0, options=None), obj=uris_env, kinds={"seed": "seed"})
c("URISTargetFollowing.step", lambda: dict(action=1), obj=lambda: reset(uris_env()), index={"action": 4})
c("URISBatch", lambda: dict(n_envs=2, variant="fixed", params="corrected", surge_force=60.0, yaw_torque=2.0,
                            substeps=2, half=20.0, max_steps=500, rng=0))
c("URISBatch.observation", lambda: dict(), obj=uris_batch_reset)
c("URISBatch.reset", lambda: dict(seed=0, options=None), obj=uris_batch, kinds={"seed": "seed"})
c("URISBatch.set_target", lambda: dict(target=np.array([[1.0, 2.0], [0.0, -1.0]])), obj=uris_batch_reset)
c("URISBatch.accelerations", lambda: dict(vel=np.zeros((2, 2)), tau=np.zeros((2, 2))), obj=uris_batch_reset)
c("URISBatch.step", lambda: dict(actions=np.array([0, 3])), obj=uris_batch_reset, index={"actions": 4})
c("uris.uris_parameters", lambda: dict(params="corrected"))

# --- course_lib.experiments --------------------------------------------------------------------

c("experiments.mountain_car.discretise", lambda: dict(p=np.array([-0.5, 0.3]), v=np.array([0.0, 0.05])))
c("experiments.mountain_car.greedy_lengths", lambda: dict(Q=np.zeros((2, 27000, 3)), n_episodes=2, rng=0))
c("experiments.mountain_car.held_random_lengths", lambda: dict(holds=(1, 5), n_actions=(3, 2), n_episodes=2, rng=0),
  kinds={"holds": "array", "n_actions": "skip"}, free=("holds",))     # any number of holds
c("experiments.mountain_car.policy_lengths", lambda: dict(choose=lambda p, v, alive: np.full(p.shape, 2),
                                                          n_episodes=2, rng=0, thrusts=(-1.0, 0.0, 1.0)))
c("experiments.mountain_car.q_learning", lambda: dict(n_runs=2, checkpoints=[0, 20], epsilon=0.3, gamma=0.95,
                                                      alpha=0.5, n_eval=2, rng=0, progress=None),
  kinds={"checkpoints": "array"}, free=("checkpoints",))
c("experiments.mountain_car.npga", lambda: dict(n_runs=2, n_phases=1, alpha=3e-4, beta=0.998, phase_steps=20,
                                                n_eval=2, n_hidden=3, rng=0, progress=None),
  low={"n_phases": 0})            # documented: 0 phases is the initial evaluation alone
c("experiments.mountain_car.reference_lengths", lambda: dict(n_episodes=2, n_repeats=2, rng=0))
c("experiments.mountain_car.scaled_inputs", lambda: dict(p=np.array([-0.5, 0.3]), v=np.array([0.0, 0.05])))
c("records.load_record", lambda: dict(name=_a_record(), folder=None), kinds={"name": "object"})
c("records.has_record", lambda: dict(name="no-such-record-xyz", folder=None), kinds={"name": "object"})


def uris_net():
    from course_lib.npga import SoftmaxNetwork
    return SoftmaxNetwork(4, 3, 4, n_runs=2, rng=0)


def uris_episode_args():
    net = uris_net()
    return dict(net=net, z=net.zeros_like(), batch=uris_batch_reset(), uniforms=rng().random((500, 2)),
                alpha=1e-5, beta=0.99, offset=0.0)


def _a_record():
    from course_lib.experiments.records import RESULTS
    names = sorted(p.stem for p in RESULTS.glob("*.json"))
    return names[0] if names else "no-record"


c("experiments.uris.npga_uris", lambda: dict(n_runs=2, n_episodes=1, alpha=1e-5, beta=0.99, variant="fixed",
                                             half=20.0, offset=0.0, init_scale=0.1, kernel="numba", rng=0,
                                             progress=None),
  ranges={"alpha": (0, None, False, False)})      # documented alpha >= 0 (0: the untrained policy, ch08)
c("experiments.uris.episode_numpy", uris_episode_args, kinds={"z": "object"},
  ranges={"alpha": (0, None, False, False)})      # documented alpha >= 0 (0: the trace alone, ch08)
c("experiments.uris.episode_function", lambda: dict(kernel="numpy"), kinds={"kernel": "choice"})
c("experiments.uris.grid", lambda: dict(n_runs=2, n_episodes=50, alphas=(1e-5,), betas=(0.99,), rng=0, kernel="numba",
                                        n_jobs=1, progress=None),
  kinds={"alphas": "array", "betas": "array", "n_jobs": "skip"}, free=("alphas", "betas"))
# n_jobs: -1 (every core) is valid and 0 is not -- not a count range; tests/test_experiments_uris.py checks it
c("experiments.uris.run_controller", lambda: dict(policy=lambda obs, batch: np.zeros(len(obs), dtype=int),
                                                  batch=uris_batch_reset(), n_steps=3, rng=0, retarget_every=None))
c("experiments.uris.bin_returns", lambda: dict(returns=-np.arange(12).reshape(2, 6), size=3), free=("returns",))

# --- course_lib.gradcheck ----------------------------------------------------------------------

c("gradcheck.numerical_gradient", lambda: dict(f=lambda x: float(np.sum(x ** 2)), x=np.array([1.0, 2.0]), h=1e-6),
  free=("x",))
c("gradcheck.complex_step_gradient", lambda: dict(f=lambda x: np.sum(x ** 2), x=np.array([1.0, 2.0]), h=1e-20),
  free=("x",))

# --- course_lib.hindsight ----------------------------------------------------------------------


def reach_data():
    random_episodes = get("random_episodes", "course_lib.hindsight.pchid_reach")
    return random_episodes(reach(), 4, 3, rng=0)


def xg():
    return np.array([[0.1, 0.1], [0.5, 0.5]]), np.array([[0.2, 0.1], [0.4, 0.6]])


def lin_hid():
    LinearHID = get("LinearHID", "course_lib.hindsight.pchid_reach")
    m = LinearHID()
    x, g = xg()
    m.fit(x, g, np.array([[0.1, 0.0], [-0.1, 0.1]]))
    return m


c("pchid_reach.random_episodes", lambda: dict(env=reach(), n_episodes=2, length=3, rng=0))
c("pchid_reach.min_steps", lambda: dict(env=reach(), x=xg()[0], g=xg()[1]))
c("pchid_reach.LinearHID", lambda: dict())
c("pchid_reach.LinearHID.features", lambda: dict(x=xg()[0], g=xg()[1]), obj=lin_hid)
c("pchid_reach.LinearHID.fit", lambda: dict(x=xg()[0], g=xg()[1], u=np.array([[0.1, 0.0], [-0.1, 0.1]])),
  obj=lin_hid)
c("pchid_reach.LinearHID.policy", lambda: dict(x=xg()[0], g=xg()[1]), obj=lin_hid)
c("pchid_reach.rollout_steps", lambda: dict(env=reach(), policy=lin_hid().policy, x=xg()[0], g=xg()[1], max_steps=3),
  low={"max_steps": 0})                     # documented: 0 steps solves only tasks already within radius
c("pchid_reach.k_step_test", lambda: dict(env=reach(), policy=lin_hid().policy, x=xg()[0], g=xg()[1], k=2))
c("pchid_reach.train_pchid", lambda: dict(env=reach(), positions=reach_data()[0], actions=reach_data()[1], K=2,
                                         callback=None))

c("her.goal_q_learning", lambda: dict(env=grid(goal_conditioned=True), n_episodes=2, her=True, length=5, epsilon=0.2,
                                      alpha=0.5, gamma=0.95, n_relabel=2, rng=0, callback=None, callback_every=50),
  low={"n_relabel": 0})                     # documented: 0 relabelled goals = plain goal-conditioned Q


def tiles():
    from course_lib.hindsight.her_reach import DisplacementTiles
    return DisplacementTiles(n_tilings=2, width=0.5)


c("her_reach.DisplacementTiles", lambda: dict(n_tilings=2, width=0.5))
c("her_reach.reach_q_learning", lambda: dict(env=reach(), n_episodes=2, her=True, batch=2, epsilon=0.3, alpha=1.0,
                                             gamma=0.98, n_relabel=2, sweeps=1, tiles=tiles(), rng=0, callback=None),
  low={"n_relabel": 0})                     # documented: 0 relabelled goals = plain goal-conditioned Q


def reach_w():
    return np.zeros((tiles().n_features, 25))


c("her_reach.greedy_success", lambda: dict(env=reach(), w=reach_w(), tiles=tiles(), x0=xg()[0], goals=xg()[1],
                                           max_steps=3),
  low={"max_steps": 0})                     # documented: 0 steps solves only tasks already within radius


def walks():
    from course_lib.hindsight.pchid import random_walks
    return random_walks(grid(goal_conditioned=True), 3, 4, rng=0)


def tab_hid():
    from course_lib.hindsight.pchid import TabularHID
    m = TabularHID(N_CELLS, 2)
    return m


def gpolicy():
    return lambda s, g: np.zeros(np.shape(s), dtype=int)


c("pchid.shortest_path_lengths", lambda: dict(env=grid(goal_conditioned=True)))
c("pchid.random_walks", lambda: dict(env=grid(goal_conditioned=True), n_episodes=2, length=3, rng=0))
c("pchid.rollout", lambda: dict(env=grid(goal_conditioned=True), policy=gpolicy(), s=np.array([0, 1]),
                                g=np.array([2, 3]), max_steps=3), index={"s": N_CELLS, "g": N_CELLS},
  low={"max_steps": 0})                     # documented: a budget of 0 steps solves only s == g
c("pchid.k_step_test", lambda: dict(env=grid(goal_conditioned=True), policy=gpolicy(), s=np.array([0, 1]),
                                    g=np.array([2, 3]), k=2), index={"s": N_CELLS, "g": N_CELLS})
c("pchid.hindsight_pairs", lambda: dict(states=walks()[0], actions=walks()[1], k=1),
  index={"states": N_CELLS, "actions": 4})
c("pchid.TabularHID", lambda: dict(n_cells=N_CELLS, K=2))
c("pchid.TabularHID.fit", lambda: dict(k=1, s=np.array([0, 1]), g=np.array([1, 2]), a=np.array([1, 1])), obj=tab_hid,
  index={"s": N_CELLS, "g": N_CELLS, "a": 4}, free=("s", "g", "a"))
c("pchid.TabularHID.policy", lambda: dict(s=np.array([0, 1]), g=np.array([1, 2])), obj=tab_hid,
  index={"s": N_CELLS, "g": N_CELLS}, free=("s", "g"))


def disp_hid():
    from course_lib.hindsight.pchid import DisplacementHID
    return DisplacementHID(grid(goal_conditioned=True), n_iter=5)


c("pchid.DisplacementHID", lambda: dict(env=grid(goal_conditioned=True), l2=1e-3, n_iter=5, lr=1.0),
  low={"n_iter": 0})                        # documented: n_iter = 0 makes fit a no-op (the untrained model)
c("pchid.DisplacementHID.logits", lambda: dict(s=np.array([0, 1]), g=np.array([1, 2])), obj=disp_hid,
  index={"s": N_CELLS, "g": N_CELLS}, free=("s", "g"))
c("pchid.DisplacementHID.fit", lambda: dict(s=np.array([0, 1]), g=np.array([1, 2]), a=np.array([1, 1])),
  obj=disp_hid, index={"s": N_CELLS, "g": N_CELLS, "a": 4}, free=("s", "g", "a"))
c("pchid.DisplacementHID.policy", lambda: dict(s=np.array([0, 1]), g=np.array([1, 2])), obj=disp_hid,
  index={"s": N_CELLS, "g": N_CELLS}, free=("s", "g"))
c("pchid.train_pchid", lambda: dict(env=grid(goal_conditioned=True), states=walks()[0], actions=walks()[1], K=2,
                                    model="tabular", callback=None), index={"states": N_CELLS, "actions": 4})
c("pchid.success_rate", lambda: dict(env=grid(goal_conditioned=True), policy=gpolicy(),
                                     pairs=(np.array([0, 1]), np.array([2, 3])), max_steps=3),
  kinds={"pairs": "object"}, low={"max_steps": 0})   # documented: 0 steps solves only s == g

c("pehid.linear_schedule", lambda: dict(start=1.0, end=0.1, n=3))
c("pehid.pehid_grid", lambda: dict(env=grid(goal_conditioned=True), n_rounds=1, episodes_per_round=2, K=2, length=4,
                                   eps_start=1.0, eps_end=0.1, eval_pairs=None, first_round="test", callback=None,
                                   rng=0), ranges={"eps_start": (0, 1, False, False), "eps_end": (0, 1, False, False)})
c("pehid.pehid_reach", lambda: dict(env=reach(), n_rounds=1, episodes_per_round=2, K=2, length=4, sigma_start=1.0,
                                    sigma_end=0.1, eval_tasks=None, rng=0),
  ranges={"sigma_start": (0, None, False, False), "sigma_end": (0, None, False, False)})  # sigma 0: no noise

# --- course_lib.hybrid -------------------------------------------------------------------------

# n_runs = 3: theta0 of shape (2, K, A) (the "extra axis") is then wrong; (R, K, A) with R = n_runs is documented.
# alpha_v = 0 freezes the critic at V0 (documented, chapter 5); V0 is a number, (n_obs,) or (R, n_obs).
c("actor_critic.kimura_actor_critic", lambda: dict(mdp=mdp(), policy=pol(), alpha_p=0.1, alpha_v=0.1, gamma=0.9,
                                                   beta=0.9, n_steps=20, n_runs=3, V0=0.0, theta0=theta(),
                                                   n_evals=2, rng=0, mu0=mu0()), dist=("mu0",), low={"n_evals": 1},
  ranges={"alpha_v": (0, None, False, False)}, kinds={"V0": "array"})
c("actor_critic.kimura_equivalent", lambda: dict(alpha_p=0.1, gamma=0.9, b=0.5))
c("actor_critic.konda_actor_critic", lambda: dict(mdp=mdp(), policy=pol(), critic_rate=0.1, actor_rate=0.01,
                                                  n_steps=20, lam=None, recurrent_state=0, C=10.0, n_runs=3,
                                                  theta0=theta(), n_evals=2, rng=0, mu0=mu0()),
  dist=("mu0",), index={"recurrent_state": 3}, ranges={"C": (0, None, True, False)})
c("actor_critic.kimura_expected_step", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), V=np.zeros(3), gamma=0.9,
                                                    beta=0.9))
c("actor_critic.konda_expected_step", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), lam=None))

c("compatible.compatible_features", lambda: dict(policy=pol(), theta=theta()))
c("compatible.fit_compatible", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), mu0=mu0()), dist=("mu0",))
c("compatible.gradient_from_critic", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), mu0=mu0(),
                                                  f=np.ones((3, 2))), dist=("mu0",))
# M = 1 feature: the number of features M is free (a shorter last axis is another valid critic)
c("compatible.fit_critic", lambda: dict(features=np.arange(6.0).reshape(3, 2, 1), q=np.ones((3, 2)),
                                        weights=np.ones((3, 2))), nonneg=("weights",))
c("compatible.compatible_policy_iteration", lambda: dict(mdp=mdp(), policy=pol(), mu0=mu0(), alpha=0.1, n_iters=2,
                                                         n_episodes=3, horizon=5, theta0=theta(), rng=0),
  dist=("mu0",))


def obs_of():
    return np.array([0, 1, 1])


def obs_pi():
    return np.array([[0.5, 0.5], [0.3, 0.7]])


c("jaakkola.project_simplex", lambda: dict(v=np.array([0.2, 0.5, 0.9])), free=("v",))
c("jaakkola.observation_q", lambda: dict(mdp=mdp(), obs_of=obs_of(), pi=obs_pi()), index={"obs_of": 2},
  dist=("pi",))
c("jaakkola.truncated_observation_q", lambda: dict(mdp=mdp(), obs_of=obs_of(), pi=obs_pi(), horizon=4),
  index={"obs_of": 2}, dist=("pi",))
c("jaakkola.mc_observation_q", lambda: dict(mdp=mdp(), obs_of=obs_of(), pi=obs_pi(), n_steps=5, horizon=3, n_runs=2,
                                            eta=None, rng=0), index={"obs_of": 2}, dist=("pi",))
# epsilon is the step size of (3.17), any value > 0 (projected); tol >= 0 sets how many policies come back
# (a huge tol stops at pi0), so it is skipped here: its refusals are tested in tests/test_hybrid_jaakkola.py
c("jaakkola.jaakkola", lambda: dict(mdp=mdp(), obs_of=obs_of(), pi0=obs_pi(), epsilon=0.1, n_iters=2, tol=1e-6,
                                    estimate=None), index={"obs_of": 2}, dist=("pi0",),
  ranges={"epsilon": (0, None, True, False)}, skip=("tol",))
c("jaakkola.jaakkola_online", lambda: dict(mdp=mdp(), obs_of=obs_of(), pi0=obs_pi(), epsilon=0.1, horizon=3,
                                           q_rate=0.1, n_steps=10, n_runs=2, n_evals=2, rng=0),
  index={"obs_of": 2}, dist=("pi0",), ranges={"epsilon": (0, None, True, False)})


def cart():
    from course_lib.hybrid.pegasus import NoisyCart
    return NoisyCart()


def scenarios():
    from course_lib.hybrid.pegasus import draw_scenarios
    return draw_scenarios(cart(), 3, 4, rng=0)


def cart_theta():
    return np.array([-1.0, -1.0])


c("pegasus.draw_scenarios", lambda: dict(model=cart(), n=3, horizon=4, rng=0))
c("pegasus.pegasus_value", lambda: dict(model=cart(), theta=cart_theta(), scenarios=scenarios(), gamma=1.0),
  kinds={"scenarios": "object"})
c("pegasus.pegasus_search", lambda: dict(model=cart(), n=3, horizon=4, x0=cart_theta(), bounds=None, gamma=1.0, rng=0))
c("pegasus.fresh_value", lambda: dict(model=cart(), theta=cart_theta(), n=3, horizon=4, gamma=1.0, rng=0))
# sigma = 0 is the deterministic cart; u_max = inf is "no clip" (chapter 6 uses it), so u_max is skipped here:
# its refusals (0, negative, NaN, strings, True) are tested in tests/test_hybrid_pegasus.py
c("pegasus.NoisyCart", lambda: dict(dt=0.1, sigma=2.0, u_max=5.0), ranges={"sigma": (0, None, False, False)},
  skip=("u_max",))
c("pegasus.NoisyCart.sample_starts", lambda: dict(n=3, rng=0), obj=cart)
c("pegasus.NoisyCart.returns", lambda: dict(theta=cart_theta(), starts=scenarios().starts, noise=scenarios().noise,
                                            gamma=1.0), obj=cart)

c("table.table_markdown", lambda: dict(show_thesis=True))
c("table.disagreements", lambda: dict())
c("table.not_demonstrated", lambda: dict())

c("vaps.boltzmann", lambda: dict(Q=np.array([[0.0, 1.0], [0.5, 0.2]]), tau=1.0), free=("Q",))


def vaps_terms():
    R = 2
    return dict(Q=np.zeros((R, 4, 2)), tau=1.0, gamma=0.9, s=np.array([0, 1]), a=np.array([1, 0]),
                r=np.array([0.0, 1.0]), s2=np.array([1, 2]), terminal=np.array([False, True]), beta=0.5,
                b=0.0, discount=np.array([1.0, 0.9]))


# beta = 1 is REINFORCE with a baseline (documented, Figure 5.2); discount is a number or (R,)
VAPS_BETA = {"beta": (0, 1, False, False)}
c("vaps.vaps_grad_terms", vaps_terms, index={"s": 4, "a": 2, "s2": 4},
  ranges={"b": (None, None, False, False)} | VAPS_BETA, kinds={"terminal": "array"}, free=("discount",),
  nonneg=("discount",))
c("vaps.vaps", lambda: dict(mdp=corridor(), mu0=np.array([1.0, 0, 0, 0]), alpha=0.1, beta=0.5, tau=1.0,
                            baseline=0.0, n_steps=10, horizon=5, n_runs=2, Q0=None, rng=0), dist=("mu0",),
  ranges=VAPS_BETA)
c("vaps.vaps_episode_updates", lambda: dict(mdp=corridor(), mu0=np.array([1.0, 0, 0, 0]), Q=np.zeros((4, 2)),
                                            beta=0.5, tau=1.0, baseline=0.0, horizon=5, n_episodes=3, rng=0),
  dist=("mu0",), ranges=VAPS_BETA)
c("vaps.sarsa_bellman_residual", lambda: dict(mdp=corridor(), Q=np.zeros((4, 2)), tau=1.0))
c("vaps.vaps_objective", lambda: dict(mdp=corridor(), mu0=np.array([1.0, 0, 0, 0]), Q=np.zeros((4, 2)), beta=0.5,
                                      tau=1.0, baseline=0.0), dist=("mu0",), ranges=VAPS_BETA)

# --- course_lib.listings -----------------------------------------------------------------------


def _cited():
    from course_lib.npga import SoftmaxNetwork
    return SoftmaxNetwork.forward


c("listings.lines_citing", lambda: dict(func=_cited(), equation="(5.3)"), kinds={"equation": "skip"})

# --- course_lib.mdp ----------------------------------------------------------------------------

c("mdp.FiniteMDP", lambda: dict(P=mdp().P, R=mdp().R, gamma=0.9, state_names=None, action_names=None), dist=("P",))
c("FiniteMDP.check_policy", lambda: dict(pi=pi()), obj=mdp, dist=("pi",))
c("FiniteMDP.transition_matrix", lambda: dict(pi=pi()), obj=mdp, dist=("pi",))
c("FiniteMDP.reward_vector", lambda: dict(pi=pi()), obj=mdp, dist=("pi",))
c("FiniteMDP.policy_evaluation", lambda: dict(pi=pi()), obj=mdp, dist=("pi",))
c("FiniteMDP.bellman_expectation", lambda: dict(v=np.zeros(3), pi=pi()), obj=mdp, dist=("pi",))
c("FiniteMDP.q_from_v", lambda: dict(v=np.zeros(3)), obj=mdp)
c("FiniteMDP.bellman_optimality", lambda: dict(v=np.zeros(3)), obj=mdp)
c("FiniteMDP.bellman_optimality_q", lambda: dict(q=np.zeros((3, 2))), obj=mdp)
c("FiniteMDP.greedy_policy", lambda: dict(q=np.array([[0.0, 1.0], [1.0, 1.0], [2.0, 0.0]]), tol=1e-12), obj=mdp)
# tol=100 stops after one sweep, as an extreme tol (1e300) does: its history has the same length
c("FiniteMDP.value_iteration", lambda: dict(tol=100.0, v0=np.zeros(3), max_iter=1000), obj=mdp)
c("FiniteMDP.policy_iteration", lambda: dict(pi0=pi(), max_iter=100), obj=mdp, dist=("pi0",))
c("FiniteMDP.linear_programming", lambda: dict(), obj=mdp)
c("FiniteMDP.stationary_distribution", lambda: dict(pi=pi()), obj=mdp, dist=("pi",))
c("FiniteMDP.discounted_state_distribution", lambda: dict(pi=pi(), mu0=mu0()), obj=mdp, dist=("pi", "mu0"))
c("FiniteMDP.simulator", lambda: dict(n_envs=2, mu0=mu0(), rng=0, max_steps=None, terminal=None), obj=mdp,
  dist=("mu0",))
c("FiniteMDP.sample_trajectories", lambda: dict(pi=pi(), mu0=mu0(), n_steps=4, n_runs=2, rng=0), obj=mdp,
  dist=("pi", "mu0"))

# --- course_lib.nn, npga -----------------------------------------------------------------------


def mlp():
    from course_lib.nn import MLP
    return MLP(2, 3, 1, rng=0)


def mlp_fwd():
    net = mlp()
    x = np.array([[0.1, 0.2], [0.3, -0.1]])
    y, h = net.forward(x)
    return net, x, h


c("nn.MLP", lambda: dict(n_in=2, n_hidden=3, n_out=1, out_scale=1.0, rng=0), ranges={"out_scale": (0, None, True, False)})
c("nn.MLP.forward", lambda: dict(x=np.array([[0.1, 0.2], [0.3, -0.1]])), obj=mlp)
c("nn.MLP.backward", lambda: dict(x=mlp_fwd()[1], h=mlp_fwd()[2], dy=np.ones((2, 1))), obj=mlp)
c("nn.MLP.flat", lambda: dict(), obj=mlp)
c("nn.MLP.set_flat", lambda: dict(vector=mlp().flat()), obj=mlp)


def adam():
    from course_lib.nn import Adam
    return Adam(lr=1e-3)


c("nn.Adam", lambda: dict(lr=3e-4, beta1=0.9, beta2=0.999, eps=1e-8))
c("nn.Adam.step", lambda: dict(params={"w": np.ones(2)}, grads={"w": np.ones(2)}), obj=adam,
  kinds={"params": "object", "grads": "object"})


def snet():
    from course_lib.npga import SoftmaxNetwork
    return SoftmaxNetwork(2, 3, 3, n_runs=2, rng=0)


def snet_fwd():
    net = snet()
    y = np.array([[0.1, 0.2], [0.3, -0.1]])
    h, _, probs = net.forward(y)
    return net, y, h, probs


c("npga.SoftmaxNetwork", lambda: dict(n_in=2, n_hidden=3, n_out=3, n_runs=2, init_scale=0.1, rng=0),
  ranges={"init_scale": (0, None, False, False)})
c("npga.SoftmaxNetwork.zeros_like", lambda: dict(), obj=snet)
c("npga.SoftmaxNetwork.forward", lambda: dict(y=np.array([[0.1, 0.2], [0.3, -0.1]])), obj=snet)
c("npga.SoftmaxNetwork.sample", lambda: dict(probs=snet_fwd()[3], rng=0), obj=snet, dist=("probs",))
c("npga.SoftmaxNetwork.grad_log_prob", lambda: dict(y=snet_fwd()[1], h=snet_fwd()[2], probs=snet_fwd()[3],
                                                    u=np.array([0, 2])), obj=snet, index={"u": 3}, dist=("probs",))
c("npga.SoftmaxNetwork.log_prob", lambda: dict(y=snet_fwd()[1], u=np.array([0, 2])), obj=snet, index={"u": 3})
c("npga.SoftmaxNetwork.olpomdp_step", lambda: dict(z=snet().zeros_like(), grad=snet().zeros_like(),
                                                   reward=np.array([1.0, 0.0]), alpha=0.1, beta=0.9), obj=snet,
  kinds={"z": "object", "grad": "object"}, free=("reward",),
  ranges={"alpha": (0, None, False, False)})      # documented: reward (R,) or a scalar; alpha >= 0
c("npga.SoftmaxNetwork.act", lambda: dict(y=snet_fwd()[1], rng=0, uniforms=None, score=True), obj=snet)
c("npga.SoftmaxNetwork.check_finite", lambda: dict(step=3), obj=snet, low={"step": 0})
# --- course_lib.ou -----------------------------------------------------------------------------

OU = dict(s0=1.0, g=0.0, eps=1.0, sigma=0.5)
OU_R = {"s0": (None, None, False, False), "g": (None, None, False, False), "eps": (0, None, True, False)}
# a simulation allows eps = 0 (Brownian motion, documented in ou's module docstring); the normalisation divides by it
OU_SIM_R = dict(OU_R, eps=(0, None, False, False))
c("ou.simulate_ou", lambda: dict(OU, dt=0.01, n_steps=5, n_paths=2, rng=0), ranges=OU_SIM_R)
# hitting times are inf where a path never hits (documented): g = -1e300 and dt = 1e300 legitimately give inf
# (the valid call's second path already returns inf), so g and dt are not corrupted; check_real guards both
c("ou.first_hitting_times", lambda: dict(paths=np.array([[1.0, 0.5, -0.1], [1.0, 1.1, 1.2]]), g=0.0, dt=0.01),
  free=("paths",), skip=("g", "dt"))
# s0 = 1e300, g = -1e300, sigma = 1e300 legitimately give "never hit" (inf, documented); validated by check_real
c("ou.hitting_times_monitored", lambda: dict(OU, dt=0.01, n_steps=5, n_paths=2, strides=(1, 2), rng=0),
  ranges=OU_SIM_R, kinds={"strides": "array"}, free=("strides",), skip=("s0", "g", "sigma"))
c("ou.normalise", lambda: dict(OU), ranges=OU_R)
# t is any time, +-inf and t <= 0 included (density 0, cdf 0 or 1 there: documented); NaN is refused (test_ou.py)
c("ou.fht_density", lambda: dict(t=np.array([0.5, 1.0]), s0=1.0), skip=("t",),
  ranges={"s0": (0, None, True, False)})
c("ou.fht_cdf", lambda: dict(t=np.array([0.5, 1.0]), s0=1.0), skip=("t",),
  ranges={"s0": (0, None, True, False)})
c("ou.fht_quantile", lambda: dict(q=np.array([0.2, 0.5]), s0=1.0), free=("q",), ranges={"s0": (0, None, True, False)},
  nonneg=("q",))
c("ou.mean_fht", lambda: dict(s0=1.0), ranges={"s0": (0, None, True, False)})
c("ou.mean_fht_original", lambda: dict(OU), ranges=OU_R)
c("ou.fht_density_original", lambda: dict(OU, t=np.array([0.5, 1.0])), ranges=OU_R, skip=("t",))

# --- course_lib.pg -----------------------------------------------------------------------------

EX = lambda **kw: (lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), **kw))  # noqa: E731
c("exact.average_reward", EX())
c("exact.average_reward_gradient", EX())
c("exact.differential_q", EX())
c("exact.beta_gradient", EX(beta=0.9))
c("exact.gpomdp_expectation", EX(beta=0.9, T=5))
c("exact.discounted_objective", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), mu0=mu0()), dist=("mu0",))
c("exact.discounted_objective_gradient", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), mu0=mu0()),
  dist=("mu0",))
c("exact.optimal_average_reward", lambda: dict(mdp=mdp(), policy=pol(), n_starts=2, rng=0))
c("exact.stationary_gradient", EX())
c("exact.cycle_estimator_mean", EX(reset_state=0, baseline=None), index={"reset_state": 3})
c("exact.gpomdp_variance", EX(beta=0.9, T=5, baseline=0.0), ranges={"baseline": (None, None, False, False)})

c("gpomdp.gpomdp_estimate", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), beta=0.9, T=5, n_runs=2, rng=0,
                                         mu0=mu0()), dist=("mu0",))
# n_runs=3 in the learners: theta0 of shape (n_runs, K, A) is valid, so the "extra axis" value (2, K, A) must not be
c("gpomdp.olpomdp", lambda: dict(mdp=mdp(), policy=pol(), alpha=0.1, beta=0.9, n_steps=20, n_runs=3, theta0=theta(),
                                 n_evals=2, rng=0, mu0=mu0()), dist=("mu0",))
c("kimura.kimura", lambda: dict(mdp=mdp(), policy=pol(), alpha=0.1, gamma=0.9, n_steps=20, n_runs=3,
                                baseline=0.0, baseline_rate=0.01, theta0=theta(), n_evals=2, rng=0, mu0=mu0()),
  dist=("mu0",), ranges={"baseline": (None, None, False, False)})   # a number (or "adaptive"): not a choice
c("kimura.kimura_estimate", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), gamma=0.9, T=5, baseline=0.0,
                                         n_runs=2, rng=0, mu0=mu0()), dist=("mu0",),
  ranges={"baseline": (None, None, False, False)})
c("marbach.marbach", lambda: dict(mdp=mdp(), policy=pol(), alpha=0.1, reset_state=0, n_steps=20, n_runs=3,
                                  lambda_rate=1.0, theta0=theta(), n_evals=2, rng=0), index={"reset_state": 3})
c("marbach.marbach_estimate", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), reset_state=0, n_steps=20,
                                           lam=None, n_runs=2, rng=0), index={"reset_state": 3})
c("marbach.reward_gradient", lambda: dict(mdp=mdp(), policy=pol(), theta=np.stack([theta(), theta()]),
                                         s=np.array([0, 1])), index={"s": 3})
c("marbach.transition_likelihood_ratio", lambda: dict(mdp=mdp(), policy=pol(), theta=np.stack([theta(), theta()]),
                                                   s=np.array([0, 1]), s_next=np.array([1, 0])),
  index={"s": 3, "s_next": 3})
c("reinforce.reinforce", lambda: dict(mdp=mdp(), policy=pol(), alpha=0.1, reset_state=0, n_steps=20, n_runs=3,
                                      baseline_rate=0.01, fixed_baseline=None, baseline0=0.0, theta0=theta(),
                                      n_evals=2, rng=0), index={"reset_state": 3},
  ranges={"baseline0": (None, None, False, False)})
c("reinforce.reinforce_estimate", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), reset_state=0, baseline=0.0,
                                               n_steps=20, n_runs=2, form="renewal", rng=0),
  index={"reset_state": 3}, ranges={"baseline": (None, None, False, False)})


def trajs():
    from course_lib.pg.trajectories import enumerate_trajectories
    return enumerate_trajectories(mdp(), pol(), theta(), mu0(), 2)


c("trajectories.Trajectories.expect", lambda: dict(f=np.ones(trajs().prob.shape)), obj=trajs)
c("trajectories.enumerate_trajectories", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), mu0=mu0(), horizon=2,
                                                      max_trajectories=1000), dist=("mu0",))

# --- course_lib.policies -----------------------------------------------------------------------

c("policies.SoftmaxPolicy", lambda: dict(features=np.eye(3), n_actions=2, obs_of=np.array([0, 1, 2])),
  index={"obs_of": 3}, low={"n_actions": 1}, free=("features",))   # (n_obs, K): any K is valid
c("SoftmaxPolicy.zeros", lambda: dict(n_runs=2), obj=pol)
c("SoftmaxPolicy.logits", lambda: dict(theta=theta(), obs=1), obj=pol, index={"obs": 3})
c("SoftmaxPolicy.probs", lambda: dict(theta=theta(), obs=1), obj=pol, index={"obs": 3})
c("SoftmaxPolicy.log_prob", lambda: dict(theta=theta(), obs=1, a=1), obj=pol, index={"obs": 3, "a": 2})
c("SoftmaxPolicy.sample", lambda: dict(theta=theta(), obs=1, rng=0), obj=pol, index={"obs": 3})
c("SoftmaxPolicy.act", lambda: dict(theta=theta(), obs=1, rng=0), obj=pol, index={"obs": 3})
c("SoftmaxPolicy.grad_log_prob", lambda: dict(theta=theta(), obs=1, a=1), obj=pol, index={"obs": 3, "a": 2})
c("SoftmaxPolicy.state_matrix", lambda: dict(theta=theta()), obj=pol)
c("SoftmaxPolicy.state_grad", lambda: dict(theta=theta()), obj=pol)

# --- course_lib.ppo ----------------------------------------------------------------------------


def gpolicy_c():
    from course_lib.ppo import GaussianPolicy
    return GaussianPolicy(2, 2, 4, rng=0)


def prb():
    PointRoutesBatch = get("PointRoutesBatch", "course_lib.envs.point_routes", "course_lib.ppo")
    return PointRoutesBatch(2, max_steps=5)


def prb_reset():
    b = prb()
    b.reset(seed=0)
    return b


def rollout():
    from course_lib.ppo import collect
    return collect(gpolicy_c(), prb(), 4, rng())


OBS = lambda: np.array([[0.1, 0.2], [-0.3, 0.4]])  # noqa: E731
c("ppo.GaussianPolicy", lambda: dict(n_obs=2, n_act=2, n_hidden=4, log_std=0.0, rng=0),
  ranges={"log_std": (-20, 20, False, False)})
c("ppo.GaussianPolicy.mean", lambda: dict(obs=OBS()), obj=gpolicy_c)
c("ppo.GaussianPolicy.log_prob", lambda: dict(obs=OBS(), act=np.array([[0.0, 0.1], [0.2, -0.1]])), obj=gpolicy_c)
c("ppo.GaussianPolicy.sample", lambda: dict(obs=OBS(), rng=0), obj=gpolicy_c)
c("ppo.Rollout.episode_returns", lambda: dict(), obj=rollout)
c("PointRoutesBatch", lambda: dict(n_envs=2, max_speed=0.15, obstacle_radius=0.5, goal_radius=0.2, max_steps=5,
                                   rng=0))
c("PointRoutesBatch.reset", lambda: dict(seed=0, options=None), obj=prb, kinds={"seed": "seed"})
c("PointRoutesBatch.step", lambda: dict(actions=np.array([[0.1, 0.0], [0.0, 0.1]])), obj=prb_reset)


def gym_batch():
    GymVectorBatch = get("GymVectorBatch", "course_lib.envs.gym_vector", "course_lib.envs.batched", "course_lib.ppo")
    return GymVectorBatch("Pendulum-v1", 2)


def gym_batch_reset():
    b = gym_batch()
    b.reset(seed=0)
    return b


c("GymVectorBatch", lambda: dict(env_id="Pendulum-v1", n_envs=2), kinds={"env_id": "choice"})
c("GymVectorBatch.reset", lambda: dict(seed=0, options=None), obj=gym_batch, kinds={"seed": "seed"})
c("GymVectorBatch.step", lambda: dict(actions=np.array([[0.1], [0.0]])), obj=gym_batch_reset)
c("GymVectorBatch.close_extras", lambda: dict(), obj=gym_batch)
c("ppo.collect", lambda: dict(policy=gpolicy_c(), batch_env=prb(), max_steps=4, rng=0, references=(), r0=None,
                              metric_std=0.3, deterministic=False), kinds={"references": "skip"},
  ranges={"r0": (0, 1, False, False)})


def gae_args():
    T, N = 3, 2
    return dict(reward=np.ones((T, N)), values=np.zeros((T, N)), last_values=np.zeros(N),
                alive=np.ones((T, N), dtype=bool), ended=np.zeros((T, N), dtype=bool), gamma=0.99, lam=0.95)


c("ppo.gae", gae_args, kinds={"alive": "array", "ended": "array"})
c("ppo.surrogate_grads", lambda: dict(policy=gpolicy_c(), obs=OBS(), act=np.zeros((2, 2)), logp_old=np.zeros(2),
                                      adv=np.array([1.0, -1.0]), clip=0.2))


def vnet():
    from course_lib.nn import MLP
    return MLP(2, 4, 1, rng=0)


c("ppo.value_grads", lambda: dict(vnet=vnet(), obs=OBS(), returns=np.array([1.0, 0.0])))
c("ppo.train_ppo", lambda: dict(n_iters=1, method="ppo", references=(), alpha=0.5, r0=0.3, n_envs=2, max_steps=4,
                                n_hidden=4, lr=3e-3, epochs=1, minibatch=4, gamma=0.99, lam=0.95, clip=0.2,
                                metric_std=0.3, batch_env=None, log_std=0.0, min_log_std=-1.0, rng=0, progress=None),
  kinds={"references": "skip"}, ranges={"alpha": (0, 1, False, False), "log_std": (-20, 20, False, False),
                                       "min_log_std": (-20, 20, False, False), "r0": (0, 1, False, False)})
c("ppo.intrinsic_reward", lambda: dict(policy=gpolicy_c(), references=[gpolicy_c()], obs=OBS(), metric_std=0.3),
  kinds={"references": "object"})

# --- course_lib.returns, rng, sampling, stats --------------------------------------------------

c("returns.discounted_return", lambda: dict(rewards=np.array([1.0, 0.0, 2.0]), gamma=0.9), free=("rewards",))
c("returns.returns_to_go", lambda: dict(rewards=np.array([1.0, 0.0, 2.0]), gamma=0.9), free=("rewards",))
c("rng.as_generator", lambda: dict(rng=0))
c("rng.spawn", lambda: dict(rng=0, n=2))
c("rng.spawn_seeds", lambda: dict(rng=0, n=2))
c("sampling.softmax", lambda: dict(z=np.array([[0.0, 1.0], [2.0, -1.0]])), free=("z",))
c("sampling.log_softmax", lambda: dict(z=np.array([[0.0, 1.0], [2.0, -1.0]])), free=("z",))
# a one-column cdf is a valid (one-category) cdf: cdf's shape is free, u's must match its rows
c("sampling.inverse_cdf", lambda: dict(cdf=np.array([[0.2, 1.0], [0.5, 1.0]]), u=np.array([0.1, 0.9])),
  nonneg=("cdf",), free=("cdf",), ranges={"u": (0, 1, False, True)})
c("sampling.categorical_from_uniforms", lambda: dict(probs=np.array([[0.2, 0.8], [0.5, 0.5]]),
                                                     u=np.array([0.1, 0.9])), dist=("probs",))
# axis follows NumPy: -x.ndim .. x.ndim - 1 (x is 2-D here)
def _axes():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.close("all")
    return plt.subplots()[1]


c("plotting.band", lambda: dict(ax=_axes(), x=np.arange(3.0), runs=np.array([[1.0, 2.0, 3.0], [2.0, 2.5, 3.5]]),
                                alpha=0.25, axis=0),
  kinds={"ax": "object", "axis": "skip"}, ranges={"alpha": (0, 1, False, False)})
c("stats.mean_se", lambda: dict(x=np.array([[1.0, 2.0], [2.0, 4.0], [3.0, 3.0]]), axis=0), free=("x",),
  low={"axis": -2}, high={"axis": 1})
c("stats.ci95", lambda: dict(x=np.array([[1.0, 2.0], [2.0, 4.0], [3.0, 3.0]]), axis=0), free=("x",),
  low={"axis": -2}, high={"axis": 1})
# estimate, target and se broadcast together (documented): arrays of any shape are valid
c("stats.within_se", lambda: dict(estimate=np.array([1.0, 1.2]), target=np.array([1.1, 1.1]),
                                  se=np.array([0.1, 0.1]), z=4.0),
  free=("estimate", "target", "se"), nonneg=("se",))
c("stats.z_score", lambda: dict(estimate=np.array([1.0, 1.2]), target=np.array([1.1, 1.1]),
                                se=np.array([0.1, 0.1])),
  free=("estimate", "target", "se"), nonneg=("se",))

# --- course_lib.robotics -----------------------------------------------------------------------


def pend():
    from course_lib.robotics.balance import Pendulum
    return Pendulum()


c("balance.Pendulum", lambda: dict(g=9.81, length=1.0, mass=1.0, damping=0.1, u_max=4.0, dt=0.05, fail_angle=0.8),
  ranges={k: (0, None, True, False) for k in ("g", "length", "mass", "u_max", "fail_angle")} |
  {"damping": (0, None, False, False)})
c("balance.Pendulum.step", lambda: dict(s=np.array([[0.1, 0.0], [-0.1, 0.2]]), u=np.array([0.5, -0.5])), obj=pend)
c("balance.rbf_features", lambda: dict(s=np.array([[0.1, 0.0], [-0.1, 0.2]])))
c("balance.balance_actor_critic", lambda: dict(n_episodes=2, n_runs=2, max_steps=5, sigma=1.0, alpha_p=2.0,
                                               alpha_v=0.5, gamma=0.95, beta=0.7, lam=0.7, rng=0, body=None),
  ranges={"alpha_p": (0, None, False, False), "alpha_v": (0, None, False, False)})   # documented >= 0


def hover():
    from course_lib.robotics.helicopter import HoverModel
    return HoverModel()


def hover_args():
    m = hover()
    starts = m.sample_starts(2, rng())
    return m, starts


HOVER_THETA = lambda: np.zeros(hover().n_weights)  # noqa: E731
c("helicopter.HoverModel", lambda: dict(dt=0.1, g=9.81, drag=0.3, attitude_lag=0.3, gust=1.0, start_spread=1.0),
  ranges={k: (0, None, True, False) for k in ("dt", "g", "attitude_lag")} |
  {k: (0, None, False, False) for k in ("drag", "gust", "start_spread")})
c("helicopter.HoverModel.sample_starts", lambda: dict(n=2, rng=0), obj=hover)
c("helicopter.HoverModel.controls", lambda: dict(theta=HOVER_THETA(), x=hover_args()[1]), obj=hover)
c("helicopter.HoverModel.step", lambda: dict(x=hover_args()[1], u=(np.zeros(2), np.zeros(2), np.zeros(2)),
                                            noise=np.zeros((2, 3))), obj=hover, kinds={"u": "object"})
c("helicopter.HoverModel.returns", lambda: dict(theta=HOVER_THETA(), starts=hover_args()[1],
                                                noise=np.zeros((2, 5, 3)), gamma=1.0), obj=hover)
c("helicopter.HoverModel.trajectory", lambda: dict(theta=HOVER_THETA(), start=hover_args()[1][0],
                                                   noise=np.zeros((5, 3))), obj=hover)


def gait():
    from course_lib.robotics.quadruped import GaitSpeed
    return GaitSpeed()


c("quadruped.GaitSpeed", lambda: dict(v_max=0.45, noise=0.01, seed=2004), ranges={"v_max": (0, None, True, False),
                                                                                 "noise": (0, None, False, False)},
  low={"seed": 0})
c("quadruped.GaitSpeed.speed", lambda: dict(theta=np.full((2, 12), 0.5)), obj=gait, free=("theta",))
c("quadruped.GaitSpeed.measure", lambda: dict(theta=np.full((2, 12), 0.5), rng=0), obj=gait, free=("theta",))
# theta (..., 12): documented leading batch axes (any number)
c("quadruped.finite_difference_pg", lambda: dict(objective=gait(), theta0=np.full(12, 0.5),
                                                 n_iters=2, epsilon=0.1, n_policies=4, eta=2.0, n_runs=2, rng=0),
  ranges={"epsilon": (0, None, True, False), "eta": (0, None, True, False)},
  low={"n_iters": 0})             # documented n_iters >= 0: the path is theta0 alone


def lifter():
    from course_lib.robotics.weightlifter import Weightlifter
    return Weightlifter(T=0.2)


c("weightlifter.Weightlifter", lambda: dict(masses=(1.0, 1.0, 2.0), inertia=(6.0, 3.0, 2.0),
                                            torque_limits=(100.0, 55.0, 25.0), damping=1.0, g=9.81, T=0.2, dt=0.02,
                                            via=(0.3, 1.0, -1.0)),
  nonneg=("masses", "inertia", "torque_limits"), ranges={"T": (0, None, True, False)})
c("weightlifter.Weightlifter.gravity", lambda: dict(q=np.zeros((2, 3))), obj=lifter)
c("weightlifter.Weightlifter.simulate", lambda: dict(params=np.zeros(12)), obj=lifter, free=("params",))
c("weightlifter.Weightlifter.cost", lambda: dict(params=np.zeros((2, 12))), obj=lifter, free=("params",))
# params: documented (B, 12) or (12,) -- one axis more or less is valid; 11 entries are refused
c("weightlifter.simple_random_search", lambda: dict(f=lambda th: np.sum(th ** 2, -1), theta0=np.ones(3), n_iters=2,
                                                    sigma=0.5, sigma_min=0.01, decay=0.9, beta=0.5, n_runs=2, rng=0),
  ranges={"sigma_min": (0, None, True, False), "decay": (0, 1, True, False), "beta": (0, 1, False, False)},
  low={"n_iters": 0}, free=("theta0",))   # documented n_iters >= 0; f is generic: any P

# --- course_lib.social, social_experiment ------------------------------------------------------

GF = lambda: np.array([1.0, 0.5, -0.2])  # noqa: E731
GG = lambda: np.array([-0.3, 0.8, 0.1])  # noqa: E731


def toy():
    from course_lib.social import BanditToy
    return BanditToy()


c("social.wsr_direction", lambda: dict(grad_f=GF(), grad_g=GG(), alpha=0.5), ranges={"alpha": (0, 1, False, False)})
c("social.penalty_direction", lambda: dict(grad_f=GF(), grad_g=GG(), g_value=0.1, alpha=0.5),
  ranges={"g_value": (None, None, False, False)})
c("social.tnb_direction", lambda: dict(grad_f=GF(), grad_g=GG(), as_printed=False))
c("social.feasible_direction_lp", lambda: dict(grad_f=GF(), grad_g=GG(), active=True))
c("social.barrier_direction", lambda: dict(grad_f=GF(), grad_g=GG(), g_value=0.1, alpha=0.5),
  ranges={"g_value": (0, None, True, False)})
c("social.interior_step", lambda: dict(problem=toy(), theta=np.zeros(2), lr=0.5, alpha=0.5, max_halvings=5))
c("social.BanditToy", lambda: dict(rewards=(1.0, 0.8, 0.0), reference_logits=(4.0, 0.0, 0.0), r0=0.5,
                                   weight_decay=0.01), ranges={"r0": (0, 1, False, False),
                                                               "weight_decay": (0, None, False, False)})
for _m in ("policy", "f", "g", "grad_f", "grad_g"):      # policy, f, g are vectorised over theta (..., 2): free
    c(f"social.BanditToy.{_m}", lambda: dict(theta=np.array([0.1, -0.1])), obj=toy,
      free=("theta",) if _m in ("policy", "f", "g") else ())
c("social.ascend", lambda: dict(problem=toy(), method="wsr", theta0=np.zeros(2), n_steps=3, lr=2.0, alpha=0.5,
                                decay=0.98, active_tol=0.02), ranges={"alpha": (0, 1, False, False)},
  low={"n_steps": 0},          # n_steps = 0: the path [theta0] (documented)
  skip=("active_tol",))        # any real or +-inf is valid (+inf: always active, -inf: never; test_social.py)

c("trajectory_uniqueness", lambda: dict(r_int=np.full((3, 2), 0.5), alive=np.ones((3, 2), dtype=bool)),
  kinds={"alive": "array"}, nonneg=("r_int",))
c("experiments.social.evaluate", lambda: dict(policy=gpolicy_c(), references=[gpolicy_c()], batch_env=prb(), max_steps=4,
                                             rng=0, metric_std=0.3, estimator="trajectory"),
  kinds={"references": "object"})
c("uniqueness_experiment", lambda: dict(n_refs=1, n_seeds=1, n_iters=1, methods=(("PPO", "ppo", {}),), max_steps=3,
                                        n_eval=2, make_env=None, rng=0, progress=False, n_envs=2,
                                        ppo_kw={"epochs": 1, "minibatch": 4, "n_hidden": 4}),
  kinds={"methods": "skip", "ppo_kw": "skip"})

# --- course_lib.testbeds -----------------------------------------------------------------------

c("testbeds.chain_mdp", lambda: dict(n=3, p=0.9, big=2.0, small=0.1, gamma=0.9, rest_reward=np.array([0.1, 0.2, 0.1])),
  low={"n": 2}, ranges={"p": (0, 1, True, False)})
c("testbeds.corridor_mdp", lambda: dict(n=3, step_cost=0.0, goal_reward=1.0, gamma=0.9), low={"n": 2})
c("testbeds.lab_problems", lambda: dict())

# --- allow-list: callables deliberately without a case -------------------------------------------

ALLOW = {
    # deliberately unchecked (documented): the learners' own actions come from policy.sample, valid by
    # construction; TabularBatchEnv.step is the checked door for everyone else
    "batched.TabularBatchEnv.step_unchecked": "unchecked by design",
    # drawing functions: they take a Matplotlib Axes and return artists, no numbers to judge
    "plotting.plot_grid_values": "draws on an Axes",
    "plotting.draw_loop_diagram": "draws a diagram",
    "plotting.draw_method_diagram": "draws a diagram",
    # plain records (dataclasses) built by library code from checked values, not by readers
    "records.Record": "plain record",
    "mdp.MDPSolution": "plain record",
    "results.LearningResult": "plain record built by Recorder.result from checked values",
    "pegasus.Scenarios": "plain record",
    "pegasus.SearchResult": "plain record",
    "table.Cell": "plain record",
    "trajectories.Trajectories": "plain record built by enumerate_trajectories",
    "ppo.Rollout": "plain record built by collect",
    "ppo.PPOResult": "plain record",
    # the abstract batch interface: no behaviour of its own (its subclasses have cases)
    "batched.BatchEnv": "abstract interface",
    # command-line entry point: argv parsing is argparse's (it exits with a usage message)
    "experiments.social.main": "command-line entry point",
}

# --- environments whose episode rules are checked: (make, valid action, is a batch) ---------------

ENVS = {
    "GridWorld": (lambda: grid(max_steps=5), lambda: 1, False),
    "MountainCar": (lambda: car(), lambda: 1, False),
    "PointReach": (lambda: reach(), lambda: np.array([0.05, 0.0]), False),
    "PointRoutes": (lambda: routes(), lambda: np.array([0.1, 0.0]), False),
    "URISTargetFollowing": (lambda: uris_env(), lambda: 1, False),
    "TabularBatchEnv": (lambda: tab_batch(), lambda: np.array([0, 1]), True),
    "MountainCarBatch": (lambda: car_batch(), lambda: np.array([0, 1]), True),
    "URISBatch": (lambda: uris_batch(), lambda: np.array([0, 1]), True),
    "PointRoutesBatch": (lambda: prb(), lambda: np.zeros((2, 2)), True),
}

# --- added while issue 18/19 landed (helpers made public by the validation work) ------------------

c("mountain_car.mountain_car_starts", lambda: dict(n=2, rng=0), low={"n": 0})   # documented n >= 0 (empty)
c("experiments.uris.check_episode_args", uris_episode_args, kinds={"z": "object"},
  ranges={"alpha": (0, None, False, False)})      # documented alpha >= 0
c("experiments.uris.check_weights", lambda: dict(net=uris_net(), step=3, cause="reduce alpha"),
  low={"step": 0}, kinds={"cause": "skip"})
c("experiments.uris.setting_seed", lambda: dict(seed=0, alpha=1e-5, beta=0.99, alphas=(1e-6, 1e-5), betas=(0.99,)),
  low={"seed": 0}, kinds={"alphas": "skip", "betas": "skip"})
c("experiments.uris.initial_network", lambda: dict(n_runs=2, rng=0, init_scale=0.1),
  ranges={"init_scale": (0, None, False, False)})
c("experiments.uris.turn_drive_brake", lambda: dict(obs=uris_batch_reset().observation(), vel=np.zeros((2, 2)),
                                                    k=1.5), ranges={"k": (0, None, False, False)})   # documented k >= 0
c("experiments.uris.policy_statistics", lambda: dict(params=uris_net().params, batch=uris_batch_reset(), rng=0,
                                                     n_steps=3), kinds={"params": "object"})
c("experiments.uris.near_target_setup", lambda: dict(seed=0, n_runs=2, variant="random", init_scale=1.0),
  low={"seed": 0}, ranges={"init_scale": (0, None, False, False)})
c("her.check_rates", lambda: dict(epsilon=0.2, alpha=0.5, gamma=0.95))
c("her_reach.q_values", lambda: dict(w=reach_w(), tiles=tiles(), x=xg()[0], g=xg()[1]))
c("pchid.check_grid_env", lambda: dict(env=grid(goal_conditioned=True), deterministic=True))
c("pchid.check_cell_pairs", lambda: dict(env=grid(goal_conditioned=True), pairs=(np.array([0, 1]), np.array([2, 3])),
                                         name="pairs"), kinds={"pairs": "object", "name": "skip"})
c("pchid_reach.check_reach_env", lambda: dict(env=reach()))
c("pchid_reach.check_pairs", lambda: dict(x=xg()[0], g=xg()[1], names=("x", "g"), arena=(True, False), min_pairs=0),
  kinds={"names": "skip", "arena": "skip"}, low={"min_pairs": 0})
c("pehid.standing_policy", lambda: dict(x=xg()[0], g=xg()[1]))
c("FiniteMDP.check_distribution", lambda: dict(mu=mu0(), name="mu"), obj=mdp, dist=("mu",), kinds={"name": "skip"})
c("nn.MLP.check_inputs", lambda: dict(x=np.array([[0.1, 0.2]]), name="x", width=None), obj=mlp,
  kinds={"name": "skip"})
c("exact.check_model", lambda: dict(mdp=mdp(), policy=pol()))


def recorder():
    Recorder = get("Recorder", "course_lib.pg.results")
    return Recorder(mdp(), pol(), 10, 2, "test")


THETAS = lambda: np.stack([theta(), theta()])  # noqa: E731
c("results.Recorder", lambda: dict(mdp=mdp(), policy=pol(), n_steps=10, n_evals=2, learner="test",
                                   cause="reduce the step size alpha"), kinds={"learner": "skip", "cause": "skip"})
c("results.Recorder.check", lambda: dict(t=0, theta=THETAS()), obj=recorder, low={"t": 0})
c("results.Recorder.record", lambda: dict(t=0, theta=THETAS()), obj=recorder, low={"t": 0})
c("results.Recorder.result", lambda: dict(theta=THETAS()), obj=recorder)
c("results.eval_eta", lambda: dict(mdp=mdp(), policy=pol(), theta=THETAS()))
c("simulation.fixed_policy_simulator", lambda: dict(mdp=mdp(), policy=pol(), theta=theta(), n_runs=2, rng=0,
                                                    mu0=mu0()), dist=("mu0",))
# batch_theta: n_runs=3, so that the "extra axis" value (2, K, A) is invalid
c("SoftmaxPolicy.check_theta", lambda: dict(theta=THETAS(), name="theta"), obj=pol, kinds={"name": "skip"},
  free=("theta",))   # (K, A) and (R, K, A) are both valid, so "missing axis" is too
c("SoftmaxPolicy.batch_theta", lambda: dict(theta0=theta(), n_runs=3), obj=pol)
c("ppo.PPOConfig", lambda: dict(n_iters=1, method="ppo", alpha=0.5, r0=0.3, n_envs=2, max_steps=4, n_hidden=4, lr=3e-3,
                                epochs=1, minibatch=4, gamma=0.99, lam=0.95, clip=0.2, metric_std=0.3, log_std=0.0,
                                min_log_std=-1.0),
  ranges={"alpha": (0, 1, False, False), "log_std": (-20, 20, False, False),
          "min_log_std": (-20, 20, False, False), "r0": (0, 1, False, False)})
c("ppo.GaussianPolicy.log_prob_given_mean", lambda: dict(mu=np.zeros((2, 2)), act=np.zeros((2, 2))), obj=gpolicy_c)
c("ppo.intrinsic_reward_of_means", lambda: dict(mu=np.zeros((2, 2)), references=[gpolicy_c()], obs=OBS(),
                                                metric_std=0.3), kinds={"references": "object"})
c("ppo.check_references", lambda: dict(references=[gpolicy_c()], n_obs=2, n_act=2), kinds={"references": "object"})
c("balance.Pendulum.sample_starts", lambda: dict(n=2, rng=0), obj=pend)

ALLOW.update({
    # one inner step of train_ppo on its own optimiser/critic state; exercised (with bad settings) via train_ppo
    "ppo.advantages": "inner step of train_ppo",
    "ppo.ppo_update": "inner step of train_ppo",
})
c("weightlifter.Weightlifter.step", lambda: dict(q=np.zeros((2, 3)), dq=np.zeros((2, 3)), tau=np.ones((2, 3))),
  obj=lifter)
