import numpy as np
import pytest

from course_lib.gradcheck import numerical_gradient
from course_lib.robotics.balance import Pendulum, balance_actor_critic, rbf_features
from course_lib.robotics.helicopter import HoverModel
from course_lib.robotics.quadruped import GaitSpeed, finite_difference_pg
from course_lib.robotics.weightlifter import Weightlifter, simple_random_search


def test_hover_model_hovers_still_without_gusts_and_responds_to_pitch():
    heli = HoverModel()
    x = np.zeros((1, 8))
    assert np.allclose(heli.step(x, (np.zeros(1), np.zeros(1), np.zeros(1)), np.zeros((1, 3))), 0)
    x2 = heli.step(x, (np.array([0.3]), np.zeros(1), np.zeros(1)), np.zeros((1, 3)))
    assert x2[0, 6] > 0 and x2[0, 3] == 0                                   # pitch first, velocity next step
    with pytest.raises(ValueError, match="shape"):
        heli.controls(np.zeros(3), x)


def test_weightlifter_gravity_matches_the_potential_energy():
    lift = Weightlifter()
    rng = np.random.default_rng(0)

    def potential(q):                                                        # sum of m_j g (height of mass j)
        heights = np.cumsum(np.sin(np.cumsum(q)))
        return lift.g * (lift.m * heights).sum()

    for q in rng.uniform(-np.pi, np.pi, (5, 3)):
        np.testing.assert_allclose(lift.gravity(q[None])[0], numerical_gradient(potential, q), atol=1e-6)


def test_srs_never_worsens_its_record_and_respects_torque_limits():
    lift = Weightlifter(T=1.0)
    best, hist = simple_random_search(lift.cost, np.full(12, 10.0), n_iters=20, sigma=3.0, sigma_min=0.5,
                                      decay=0.9, beta=0.5, n_runs=3, rng=0)
    assert np.all(np.diff(hist, axis=1) <= 0)
    np.testing.assert_allclose(lift.cost(best), hist[:, -1])               # the record is the returned point's cost
    taus = lift.simulate(best)[1]
    assert np.all(np.abs(taus) <= lift.tau_max + 1e-12)
    with pytest.raises(ValueError, match="sigma_min"):
        simple_random_search(lift.cost, np.ones(12), n_iters=1, sigma=1.0, sigma_min=2.0, decay=0.9, beta=0.5)


def test_finite_difference_steps_follow_the_gradient_on_average():
    gait = GaitSpeed(noise=0.0)
    theta0 = np.zeros(12)
    path = finite_difference_pg(gait, theta0, n_iters=1, epsilon=0.01, n_policies=200, eta=1.0, n_runs=20, rng=1)
    step = (path[1] - path[0]).mean(axis=0)
    grad = numerical_gradient(gait.speed, theta0)
    cos = step @ grad / np.linalg.norm(step) / np.linalg.norm(grad)
    assert cos > 0.9


def test_balance_features_and_learning():
    f = rbf_features(np.random.default_rng(0).uniform(-1, 1, (50, 2)))
    assert f.shape == (50, 49) and np.allclose(f.sum(1), 1)
    lengths, theta, v = balance_actor_critic(80, n_runs=4, rng=2)
    assert lengths[:, -10:].mean() > 2 * lengths[:, :10].mean()
    body = Pendulum()
    s, r, fell = body.step(np.array([[0.79, 5.0]]), np.array([0.0]))
    assert fell[0] and r[0] == -5.0


def test_srs_finds_the_minimum_of_a_quadratic():
    best, hist = simple_random_search(lambda th: ((th - 1.0) ** 2).sum(1), np.zeros(3), n_iters=300, sigma=0.5,
                                      sigma_min=0.01, decay=0.98, beta=0.0, n_runs=5, rng=3)
    np.testing.assert_allclose(best, 1.0, atol=0.05)                      # the known optimum
    assert hist[:, 0] == pytest.approx(3.0) and np.all(hist[:, -1] < 0.01)


def test_pendulum_torque_limit_holds_only_within_the_closed_form_angle():
    body = Pendulum()
    hold = np.arcsin(body.u_max / (body.m * body.l * body.g))              # full torque = gravity's pull at rest
    s = np.array([[hold - 0.01, 0.0], [hold + 0.01, 0.0]])
    for _ in range(60):
        s, _, _ = body.step(s, -body.u_max * np.ones(2))
    assert s[0, 0] < hold - 0.01 and s[1, 0] > body.fail


def test_bodies_share_one_interface_and_step_purely():
    body, heli = Pendulum(), HoverModel()
    s = body.sample_starts(5, rng=0)
    assert s.shape == (5, 2) and (np.abs(s[:, 0]) <= 0.3).all() and (s[:, 1] == 0).all()
    np.testing.assert_array_equal(body.sample_starts(5, rng=0), s)
    s_copy = s.copy()
    a, b = body.step(s, np.ones(5)), body.step(s, np.ones(5))
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(s, s_copy)                                    # no hidden state, input untouched
    assert heli.sample_starts(3, rng=1).shape == (3, 8)
    lift = Weightlifter(T=0.1)
    q, dq, tau = lift.step(np.zeros((2, 3)), np.zeros((2, 3)), np.full((2, 3), 1e3))
    np.testing.assert_array_equal(tau, np.broadcast_to(lift.tau_max, (2, 3)))  # clipped to the limits
    qs, taus, dq_end = lift.simulate(np.ones(12))
    assert qs.shape == (6, 1, 3) and taus.shape == (5, 1, 3)


@pytest.mark.parametrize("make, match", [
    (lambda: Pendulum(length=0.0), "length"), (lambda: Pendulum(fail_angle=4.0), "fail_angle"),
    (lambda: Pendulum(dt=float("nan")), "dt"), (lambda: Pendulum().step(np.zeros((2, 3)), np.zeros(2)), "s"),
    (lambda: Pendulum().step(np.zeros((2, 2)), np.zeros(3)), "u"), (lambda: Pendulum().sample_starts(0), "n"),
    (lambda: rbf_features(np.zeros(2)), "s"), (lambda: rbf_features(np.zeros((1, 2)), np.zeros(3)), "centres_phi"),
    (lambda: balance_actor_critic(0), "n_episodes"), (lambda: balance_actor_critic(1, sigma=0.0), "sigma"),
    (lambda: balance_actor_critic(1, gamma=1.5), "gamma"), (lambda: balance_actor_critic(1, beta=1.0), "beta"),
    (lambda: balance_actor_critic(1, n_runs=2.5), "n_runs"), (lambda: balance_actor_critic(1, body="x"), "body"),
    (lambda: HoverModel(attitude_lag=0.0), "attitude_lag"), (lambda: HoverModel(gust=-1.0), "gust"),
    (lambda: HoverModel().step(np.zeros((2, 8)), (np.zeros(2),) * 2, np.zeros((2, 3))), "u"),
    (lambda: HoverModel().step(np.zeros((2, 8)), (np.zeros(2),) * 3, np.zeros((2, 2))), "noise"),
    (lambda: HoverModel().returns(np.zeros(8), np.zeros((2, 8)), np.zeros((2, 5, 3)), gamma=2.0), "gamma"),
    (lambda: HoverModel().returns(np.zeros(8), np.zeros((2, 8)), np.zeros((3, 5, 3))), "noise"),
    (lambda: HoverModel().trajectory(np.zeros(8), np.zeros(7), np.zeros((5, 3))), "start"),
    (lambda: Weightlifter(masses=(1.0, 0.0, 1.0)), "masses"), (lambda: Weightlifter(dt=1.0, T=1.0), "T"),
    (lambda: Weightlifter().gravity(np.zeros(3)), "q"), (lambda: Weightlifter().cost(np.zeros(11)), "params"),
    (lambda: Weightlifter().simulate(np.full(12, np.nan)), "params"),
    (lambda: simple_random_search(None, np.zeros(2), n_iters=1, sigma=1, sigma_min=0.1, decay=0.9, beta=0.5), "f"),
    (lambda: simple_random_search(lambda t: t.sum(1), np.zeros(2), n_iters=1, sigma=1, sigma_min=0.1, decay=0.0,
                                  beta=0.5), "decay"),
    (lambda: simple_random_search(lambda t: t.sum(1), np.zeros(2), n_iters=1, sigma=1, sigma_min=0.1, decay=0.9,
                                  beta=1.5), "beta"),
    (lambda: simple_random_search(lambda t: np.full(len(t), np.nan), np.zeros(2), n_iters=1, sigma=1,
                                  sigma_min=0.1, decay=0.9, beta=0.5), "NaN"),
    (lambda: simple_random_search(lambda t: t.sum(), np.zeros(2), n_iters=1, sigma=1, sigma_min=0.1, decay=0.9,
                                  beta=0.5), "f\\(theta\\)"),
    (lambda: GaitSpeed(noise=-0.1), "noise"), (lambda: GaitSpeed().speed(np.zeros(11)), "theta"),
    (lambda: finite_difference_pg(object(), np.zeros(12), n_iters=1), "objective"),
    (lambda: finite_difference_pg(GaitSpeed(), np.zeros(12), n_iters=1, epsilon=np.zeros(12)), "epsilon"),
    (lambda: finite_difference_pg(GaitSpeed(), np.zeros(12), n_iters=1, epsilon=np.ones(3)), "epsilon"),
    (lambda: finite_difference_pg(GaitSpeed(), np.zeros(12), n_iters=1, eta=0.0), "eta"),
    (lambda: finite_difference_pg(GaitSpeed(), np.zeros(12), n_iters=1, n_policies=0), "n_policies"),
])
def test_bad_arguments_are_named(make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make()


def test_balance_divergence_is_reported_by_magnitude():
    with pytest.raises(FloatingPointError, match="alpha_p"):
        balance_actor_critic(1, n_runs=2, alpha_p=1e6, alpha_v=1e6, rng=0)   # large, not yet inf


def test_public_functions_have_resolvable_type_hints():
    import typing

    for f in (Pendulum.__init__, Pendulum.sample_starts, Pendulum.step, rbf_features, balance_actor_critic,
              HoverModel.__init__, HoverModel.sample_starts, HoverModel.controls, HoverModel.step,
              HoverModel.returns, HoverModel.trajectory, Weightlifter.__init__, Weightlifter.gravity,
              Weightlifter.step, Weightlifter.simulate, Weightlifter.cost, simple_random_search,
              GaitSpeed.__init__, GaitSpeed.speed, GaitSpeed.measure, finite_difference_pg):
        typing.get_type_hints(f)
