r"""Parameterised stochastic policies for policy-gradient methods.

The softmax (Gibbs) policy over linear features of the *observation*,

.. math::

    \mu_u(\theta, y) = \frac{\exp(\phi(y)^T \theta_{:,u})}{\sum_{u'} \exp(\phi(y)^T \theta_{:,u'})},

works on POMDPs: states that produce the same observation :math:`y` get the same action
distribution.  Its likelihood ratio, the term of eq. (3.10), is

.. math::

    \frac{\nabla_\theta \mu_u(\theta, y)}{\mu_u(\theta, y)} = \nabla_\theta \ln \mu_u(\theta, y)
    = \phi(y) \otimes (e_u - \mu(\theta, y)),

the multi-action form of Williams' eligibility :math:`(y_i - p_i)x_j` of eq. (3.2).

========================  ===================  ==========================================
array                     shape                meaning
========================  ===================  ==========================================
``features``              (n_obs, K)           :math:`\phi(y)`; identity = tabular policy
``obs_of``                (S,)                 observation emitted in each hidden state
``theta``                 (K, A) or (R, K, A)  parameters (optionally one set per run)
``probs(theta, obs)``     (A,) or (R, A)       :math:`\mu(\theta, y)`
``grad_log_prob``         (K, A) or (R, K, A)  :math:`\nabla_\theta \ln \mu_u(\theta, y)`
``state_matrix(theta)``   (S, A)               :math:`\pi(s, a) = \mu_a(\theta, y(s))`
``state_grad(theta)``     (S, A, K, A)         :math:`\nabla_\theta \pi(s, a)`
========================  ===================  ==========================================

Every method but :meth:`SoftmaxPolicy.sample` also accepts a *complex* ``theta`` and then
returns complex arrays, so exact derivatives of anything built from :math:`\pi` can be taken
by the complex step (:func:`course_lib.gradcheck.complex_step_gradient`).
"""
from __future__ import annotations

import numpy as np

from ._checks import ArgumentTypeError, check_array, check_index, check_int
from .rng import as_generator
from .sampling import categorical_from_uniforms, log_softmax, softmax

__all__ = ["SoftmaxPolicy"]


class SoftmaxPolicy:
    """Softmax policy over linear features of (possibly aliased) observations.

    Parameters
    ----------
    features : array_like, shape (n_obs, K)
        Row ``y`` is :math:`\\phi(y)`.  ``np.eye(n_obs)`` gives the tabular policy.
    n_actions : int, >= 2
    obs_of : array_like of int, shape (S,), optional
        Observation of each hidden state (POMDP); identity (fully observable) by default.

    Observations ``obs`` and actions ``a`` passed to the methods are integer indices in
    ``[0, n_obs)`` and ``[0, n_actions)`` (``-1`` is refused, never "the last"); with a run
    axis in ``theta`` (R, K, A), ``obs`` has shape (R,).

    Examples
    --------
    >>> pol = SoftmaxPolicy(np.eye(2), n_actions=3)
    >>> pol.probs(np.zeros((2, 3)), 0).round(3)
    array([0.333, 0.333, 0.333])
    """

    def __init__(self, features, n_actions: int, obs_of=None):
        features = check_array("features", features)
        if features.ndim != 2 or 0 in features.shape:
            raise ValueError(f"features must have shape (n_obs, K) with n_obs, K >= 1; got shape {features.shape}")
        self.features = features
        self.n_obs, self.n_features = features.shape
        self.n_actions = check_int("n_actions", n_actions, low=2)
        obs_of = np.arange(self.n_obs) if obs_of is None else check_index("obs_of", obs_of, self.n_obs)
        if np.ndim(obs_of) != 1 or np.size(obs_of) == 0:
            raise ValueError(f"obs_of must be a 1-D integer array (one observation per state); "
                             f"got shape {np.shape(obs_of)}")
        self.obs_of = obs_of
        self.shape = (self.n_features, self.n_actions)

    def __repr__(self):
        return f"SoftmaxPolicy(n_obs={self.n_obs}, K={self.n_features}, A={self.n_actions}, S={self.obs_of.size})"

    def zeros(self, n_runs=None) -> np.ndarray:
        """Parameters of the uniform policy, shape (K, A) or (n_runs, K, A)."""
        return np.zeros(self.shape if n_runs is None else (check_int("n_runs", n_runs), *self.shape))

    def check_theta(self, theta, name: str = "theta") -> np.ndarray:
        """``theta`` as a finite float (or complex, for the complex step) array of shape (K, A) or (R, K, A)."""
        theta = check_array(name, theta, allow_complex=True)
        if theta.ndim not in (2, 3) or theta.shape[-2:] != self.shape:
            raise ValueError(f"{name} must have shape (K, A) = {self.shape} or (R, K, A); got shape {theta.shape}")
        return theta

    def batch_theta(self, theta0, n_runs: int) -> np.ndarray:
        """Initial parameters of ``n_runs`` runs, shape (n_runs, K, A), validated as ``theta0``.

        ``None``: zeros (the uniform policy); shape (K, A): repeated for every run; shape
        (n_runs, K, A): copied.  NaN, inf and values beyond the divergence limit raise
        ``ValueError`` naming ``theta0`` (so a learner's "reduce the step size" is never
        caused by its start point).
        """
        from ._checks import DIVERGENCE_LIMIT

        n_runs = check_int("n_runs", n_runs)
        if theta0 is None:
            return self.zeros(n_runs)
        theta0 = check_array("theta0", theta0)
        if np.abs(theta0).max(initial=0.0) > DIVERGENCE_LIMIT:
            raise ValueError(f"theta0 must have entries of magnitude <= {DIVERGENCE_LIMIT:g}; "
                             f"got {np.abs(theta0).max():g}")
        if theta0.shape == self.shape:
            return np.repeat(theta0[None], n_runs, axis=0)
        if theta0.shape == (n_runs, *self.shape):
            return theta0.copy()
        raise ValueError(f"theta0 must have shape {self.shape} or {(n_runs, *self.shape)}; got shape {theta0.shape}")

    def _obs_action(self, theta, obs, a=None):
        """Validated ``theta``, ``obs`` (and ``a``, of the shape of ``obs``)."""
        theta = self.check_theta(theta)
        obs = check_index("obs", obs, self.n_obs)
        if theta.ndim == 3 and np.shape(obs) != theta.shape[:1]:
            raise ValueError(f"obs must have shape (R,) = ({theta.shape[0]},) for theta of shape "
                             f"{theta.shape}; got shape {np.shape(obs)}")
        if a is not None:
            a = check_index("a", a, self.n_actions)
            if np.shape(a) != np.shape(obs):
                raise ValueError(f"a must have the shape of obs {np.shape(obs)}; got shape {np.shape(a)}")
        return theta, obs, a

    def _logits(self, theta, obs) -> np.ndarray:
        phi = self.features[obs]
        if theta.ndim == 2:
            return phi @ theta
        return np.einsum("rk,rka->ra", phi, theta)

    def logits(self, theta, obs) -> np.ndarray:
        """:math:`\\phi(y)^T\\theta`, shape ``obs.shape + (A,)`` (or (R, A) with a run axis)."""
        theta, obs, _ = self._obs_action(theta, obs)
        return self._logits(theta, obs)

    def probs(self, theta, obs) -> np.ndarray:
        """:math:`\\mu(\\theta, y)` by :func:`course_lib.sampling.softmax` (max-subtracted exponentials)."""
        theta, obs, _ = self._obs_action(theta, obs)
        return softmax(self._logits(theta, obs), check=False)

    def log_prob(self, theta, obs, a) -> np.ndarray:
        """:math:`\\ln \\mu_a(\\theta, y)` by :func:`course_lib.sampling.log_softmax` (log-sum-exp)."""
        theta, obs, a = self._obs_action(theta, obs, a)
        logp = log_softmax(self._logits(theta, obs), check=False)
        return np.take_along_axis(logp, np.asarray(a)[..., None], axis=-1)[..., 0]

    def sample(self, theta, obs, rng=None) -> np.ndarray:
        """Draw :math:`u \\sim \\mu(\\theta, y)`; one action per run when ``theta`` has a run axis.

        One uniform per draw, inverted by :func:`course_lib.sampling.categorical_from_uniforms`.
        That normalises the cumulative sum by its last entry, which moves a draw only when the
        uniform falls within about one ulp (~1e-16) of a cumulative probability.
        """
        if np.iscomplexobj(theta):
            raise ArgumentTypeError("theta must be real to sample actions (complex theta is for derivatives only)")
        theta, obs, _ = self._obs_action(theta, obs)
        p = softmax(self._logits(theta, obs), check=False)
        g = as_generator(rng)
        return categorical_from_uniforms(p, g.random(p.shape[:-1]), check=False)

    def act(self, theta, obs, rng=None, *, check: bool = True):
        r""":meth:`sample` and :meth:`grad_log_prob` of the drawn actions in one call: ``(a, score)``.

        What every learner of :mod:`course_lib.pg` does at each step.  ``theta`` and ``obs``
        are checked once and the soft-max is computed once (the two separate calls check and
        compute everything twice); the numbers and the random draws are those of
        ``a = sample(theta, obs, rng)`` followed by ``grad_log_prob(theta, obs, a)``.
        ``check=False`` skips the argument checks (nothing else) for a learner whose ``theta``
        is its own checked array and whose ``obs`` are ``obs_of[s]`` of simulator states.

        Returns
        -------
        a : ndarray of int, shape of ``obs`` (or (R,))
        score : ndarray, shape (K, A) or (R, K, A)
            :math:`\nabla_\theta \ln \mu_a(\theta, y)`.
        """
        if check:
            if np.iscomplexobj(theta):
                raise ArgumentTypeError("theta must be real to sample actions (complex theta is for derivatives only)")
            theta, obs, _ = self._obs_action(theta, obs)
        p = softmax(self._logits(theta, obs), check=False)
        g = as_generator(rng)
        a = categorical_from_uniforms(p, g.random(p.shape[:-1]), check=False)
        e = np.eye(self.n_actions)[a]
        return a, self.features[obs][..., :, None] * (e - p)[..., None, :]

    def grad_log_prob(self, theta, obs, a, *, check: bool = True) -> np.ndarray:
        """Likelihood ratio :math:`\\nabla_\\theta\\mu_a/\\mu_a = \\phi(y) \\otimes (e_a - \\mu)` of eq. (3.10).

        ``check=False`` skips the argument checks, as in :meth:`act`.
        """
        if check:
            theta, obs, a = self._obs_action(theta, obs, a)
        p = softmax(self._logits(theta, obs), check=False)
        phi = self.features[obs]
        e = np.eye(self.n_actions)[a]
        return phi[..., :, None] * (e - p)[..., None, :]

    # ---------------------------------------------------- exact, per hidden state
    def state_matrix(self, theta) -> np.ndarray:
        """:math:`\\pi(s,a) = \\mu_a(\\theta, y(s))`, shape (S, A): feed it to :class:`~course_lib.mdp.FiniteMDP`."""
        return softmax(self._logits(self._state_theta(theta), self.obs_of), check=False)

    def _state_theta(self, theta) -> np.ndarray:
        theta = self.check_theta(theta)
        if theta.ndim != 2:
            raise ValueError(f"theta must have shape (K, A) = {self.shape}; got shape {theta.shape}")
        return theta

    def state_grad(self, theta) -> np.ndarray:
        """:math:`\\nabla_\\theta \\pi(s,a)`, shape (S, A, K, A)."""
        pi = self.state_matrix(theta)
        phi = self.features[self.obs_of]                      # (S, K)
        eye = np.eye(self.n_actions)
        # d pi(s,a) / d theta[k, b] = pi(s,a) phi(s,k) (1[a=b] - pi(s,b))
        return pi[:, :, None, None] * phi[:, None, :, None] * (eye[None, :, None, :] - pi[:, None, None, :])
