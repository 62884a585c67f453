r"""The Neural Policy Gradient Algorithm (NPGA), thesis chapter 5: OLPOMDP on a softmax network.

The network has one tanh hidden layer and linear outputs :math:`o`; actions are drawn from

.. math:: \Pr_i = \frac{\exp(o_i)}{\sum_a\exp(o_a)}. \qquad (5.3)

The likelihood ratio (5.1) :math:`\nabla\mu_u/\mu_u = \nabla\ln\Pr_u` is computed by
back-propagating the soft-max "error" of the chosen action :math:`u`,

.. math::
    e_j = d_j - \Pr_j \quad (d_j = 1 \text{ if } j = u \text{, else } 0)          \qquad (5.4)

    \delta^o_j = e_j\,\varphi'(o_j) = e_j \quad\text{(linear outputs)}             \qquad (5.5)

    \delta^h_j = \varphi'(\text{net}_j)\sum_k\delta^o_k w_{kj} = (1 - h_j^2)\sum_k\delta^o_k w_{kj}   \qquad (5.6)

each weight's component being its neuron's :math:`\delta` times the input it multiplies
(:math:`h` for output weights, :math:`y` for hidden weights, 1 for biases).  OLPOMDP then keeps
a trace and steps along reward times trace,

.. math:: z_{t+1} = \beta z_t + \delta_t y_t \qquad (5.2),\qquad
          \theta_{t+1} = \theta_t + \alpha\,r(i_{t+1})\,z_{t+1} \qquad (5.7).

Everything carries a leading *run* axis: ``R`` independent networks learn at once, one
array operation per step.  (The thesis writes :math:`\varphi'_j(o_j)` in (5.6) for the
hidden neuron's own activation derivative; with tanh that is :math:`1 - h_j^2`.)

============  ===============  =======================================
name          shape            meaning
============  ===============  =======================================
``W1``        (R, H, I)        input-to-hidden weights
``b1``        (R, H)           hidden biases
``W2``        (R, O, H)        hidden-to-output weights
``b2``        (R, O)           output biases
``y``         (R, I)           one observation per run
``u``         (R,)             one action per run
============  ===============  =======================================
"""
from __future__ import annotations

import numpy as np

from ._checks import check_array, check_bool, check_distribution, check_finite_state, check_index, check_int, check_real
from .rng import as_generator
from .sampling import categorical_from_uniforms, softmax

__all__ = ["SoftmaxNetwork", "NAMES"]

NAMES = ("W1", "b1", "W2", "b2")


def _array(name: str, x, shape: tuple, *, allow_complex: bool = False, finite: bool = True) -> np.ndarray:
    """:func:`~course_lib._checks.check_array` with a fast path for an ndarray already right
    (these methods run once per learning step)."""
    if (isinstance(x, np.ndarray) and x.shape == shape
            and (x.dtype == np.float64 or (allow_complex and x.dtype == np.complex128))):
        if finite and not np.isfinite(x).all():
            raise ValueError(f"{name} must be finite; got {int((~np.isfinite(x)).sum())} NaN/inf entries")
        return x
    return check_array(name, x, shape, allow_complex=allow_complex, finite=finite)


def _probabilities(probs, shape: tuple, *, allow_complex: bool = False) -> np.ndarray:
    """``probs`` (R, O): finite, each row a distribution (non-negative, summing to 1; for a complex
    array -- the complex step -- its real part).  A fast path for a float ndarray already right."""
    probs = _array("probs", probs, shape, allow_complex=allow_complex)
    real = probs.real
    if not ((real >= 0).all() and (np.abs(real.sum(axis=1) - 1.0) <= 1e-8).all()):
        check_distribution("probs", real, shape)                          # raises, naming the bad row
    return probs


def _actions(u, n: int, n_runs: int) -> np.ndarray:
    """One action index in ``[0, n)`` per run (:func:`~course_lib._checks.check_index`, with a fast path)."""
    if isinstance(u, np.ndarray) and u.dtype.kind in "iu" and u.shape == (n_runs,) and n_runs:
        if 0 <= u.min() and u.max() < n:
            return u
    return check_index("u", u, n, shape=(n_runs,))


class SoftmaxNetwork:
    """``n_runs`` independent ``n_in``-``n_hidden``-``n_out`` soft-max networks (thesis: 4-3-4, 2-10-2).

    Parameters
    ----------
    n_in, n_hidden, n_out : int
        Layer widths (``n_out >= 2`` actions).
    n_runs : int
        Independent networks, the leading axis of every parameter.
    init_scale : float
        Standard deviation of the initial weights (biases start at 0); ``>= 0``.
    rng : None, int or numpy.random.Generator
    """

    def __init__(self, n_in: int, n_hidden: int, n_out: int, *, n_runs: int = 1, init_scale: float = 0.1,
                 rng=None):
        n_in, n_hidden = check_int("n_in", n_in), check_int("n_hidden", n_hidden)
        n_out, R = check_int("n_out", n_out), check_int("n_runs", n_runs)
        if n_out < 2:
            raise ValueError(f"a soft-max policy needs n_out >= 2 actions; got {n_out}")
        init_scale = check_real("init_scale", init_scale, low=0)
        g = as_generator(rng)
        self.params = {"W1": init_scale * g.standard_normal((R, n_hidden, n_in)),
                       "b1": np.zeros((R, n_hidden)),
                       "W2": init_scale * g.standard_normal((R, n_out, n_hidden)), "b2": np.zeros((R, n_out))}
        self.n_runs, self.n_in, self.n_hidden, self.n_out = R, n_in, n_hidden, n_out

    def zeros_like(self) -> dict:
        """A trace of zeros: one array per parameter, of the parameter's shape."""
        return {k: np.zeros_like(v) for k, v in self.params.items()}

    def _observations(self, y) -> np.ndarray:
        """``y`` as a finite float array of shape (n_runs, n_in) -- the observations."""
        return _array("y", y, (self.n_runs, self.n_in))

    def forward(self, y):
        """Hidden activations (R, H), outputs (R, O) and action probabilities (R, O) of (5.3).

        ``y`` (R, I) is a finite real array; the parameters may be complex (complex-step checks).
        """
        return self._forward(self._observations(y))                         # (5.3), see _forward

    def _forward(self, y):
        """:meth:`forward` without the argument check (:meth:`act`'s inner step)."""
        p = self.params
        h = np.tanh(np.einsum("rhi,ri->rh", p["W1"], y) + p["b1"])
        o = np.einsum("roh,rh->ro", p["W2"], h) + p["b2"]
        return h, o, softmax(o, check=False)                                # (5.3)

    def sample(self, probs, rng):
        """One action per run from (R, O) probabilities (each row a distribution): an integer array (R,).

        Draws ``rng.random(R)`` and inverts each row's CDF
        (:func:`course_lib.sampling.categorical_from_uniforms`; the CDF is normalised by its
        last entry, which moves a draw only when ``u`` lies within ~1 ulp of a CDF value).
        """
        probs = _probabilities(probs, (self.n_runs, self.n_out))
        return categorical_from_uniforms(probs, as_generator(rng).random(self.n_runs))

    def grad_log_prob(self, y, h, probs, u) -> dict:
        """:math:`\\nabla\\ln\\Pr_u` by back-propagating the soft-max error, eqs. (5.4)-(5.6).

        ``y`` (R, I), ``h`` (R, H) and ``probs`` (R, O) from :meth:`forward` (finite; ``h`` and
        ``probs`` may be complex, ``probs``' real part a distribution per row); ``u`` (R,) actions.
        """
        y = self._observations(y)
        h = _array("h", h, (self.n_runs, self.n_hidden), allow_complex=True)
        probs = _probabilities(probs, (self.n_runs, self.n_out), allow_complex=True)
        return self._grad_log_prob(y, h, probs, _actions(u, self.n_out, self.n_runs))

    def _grad_log_prob(self, y, h, probs, u) -> dict:
        """:meth:`grad_log_prob` without the argument checks (:meth:`act`'s inner step)."""
        e = np.eye(self.n_out)[u] - probs                                   # (5.4)
        delta_o = e                                                         # (5.5), linear outputs
        delta_h = (1.0 - h ** 2) * np.einsum("ro,roh->rh", delta_o, self.params["W2"])   # (5.6)
        return {"W1": delta_h[:, :, None] * y[:, None, :], "b1": delta_h,
                "W2": delta_o[:, :, None] * h[:, None, :], "b2": delta_o}

    def act(self, y, rng=None, *, uniforms=None, score: bool = True):
        """One step of a learner: :meth:`forward`, one action per run, and its score.

        The same arithmetic and draws as ``h, _, p = forward(y)``; ``u = sample(p, rng)`` (or
        ``categorical_from_uniforms(p, uniforms)``); ``grad_log_prob(y, h, p, u)``, with ``y``
        checked once (the learners call this on every step).

        Parameters
        ----------
        y : ndarray, shape (R, I)
            Finite observations.
        rng : None, int or Generator
            Draws ``rng.random(R)`` for the actions, unless ``uniforms`` is given.
        uniforms : ndarray, shape (R,), optional
            The uniforms in [0, 1) of the draw (then ``rng`` is not used).
        score : bool
            Also return the score (``False``: ``grad`` is None).

        Returns
        -------
        u : ndarray of int, shape (R,)
        grad : dict of ndarray or None
            :math:`\\nabla\\ln\\Pr_u`, one array per parameter (its shape).
        """
        y, score = self._observations(y), check_bool("score", score)
        if uniforms is None:
            uniforms = as_generator(rng).random(self.n_runs)
        else:
            uniforms = _array("uniforms", uniforms, (self.n_runs,))
            if not ((0 <= uniforms).all() and (uniforms < 1).all()):
                raise ValueError(f"uniforms must lie in [0, 1); got values in [{uniforms.min()}, "
                                 f"{uniforms.max()}]")
        h, _, probs = self._forward(y)
        u = categorical_from_uniforms(probs, uniforms, check=False)      # rows of a soft-max: valid
        return u, (self._grad_log_prob(y, h, probs, u) if score else None)

    def log_prob(self, y, u) -> np.ndarray:
        """:math:`\\ln\\Pr_u` per run (R,), for checking :meth:`grad_log_prob` by finite differences.

        The one deliberate second log-soft-max of the library: it rounds
        :math:`(o_u - m) - \\ln\\sum_a e^{o_a - m}` where :func:`course_lib.sampling.log_softmax`
        rounds :math:`o_u - (m + \\ln\\sum_a e^{o_a - m})` (:math:`m` the largest real part).  The last
        bit differs, and chapter 8 prints a finite-difference check of this function: with
        ``sampling.log_softmax`` its printed 5.6e-10 would become 1.1e-09.
        """
        u = _actions(u, self.n_out, self.n_runs)
        _, o, _ = self.forward(y)
        m = o.real.max(axis=1, keepdims=True)
        return (o - m)[np.arange(self.n_runs), u] - np.log(np.exp(o - m).sum(axis=1))

    def olpomdp_step(self, z: dict, grad: dict, reward, *, alpha: float, beta: float) -> dict:
        """Trace (5.2) and update (5.7) for every run; returns the new trace (the parameters change in place).

        ``z`` and ``grad`` hold one array per parameter (its shape); ``reward`` is (R,) or a scalar;
        ``alpha >= 0`` (0: the trace only), ``0 <= beta < 1``.
        """
        alpha = check_real("alpha", alpha, low=0)
        beta = check_real("beta", beta, low=0, high=1, high_open=True)
        for name, d in (("z", z), ("grad", grad)):
            if not isinstance(d, dict) or set(d) != set(NAMES):
                raise ValueError(f"{name} must be a dict with keys {NAMES}; got {type(d).__name__}")
            for k in NAMES:
                if getattr(d[k], "shape", None) != self.params[k].shape:
                    raise ValueError(f"{name}[{k!r}] must be an array of shape {self.params[k].shape}; "
                                     f"got {d[k]!r:.60}")
        r = (_array("reward", reward, (self.n_runs,)) if np.ndim(reward)
             else np.full(self.n_runs, check_real("reward", reward)))
        new_z = {}
        for k in NAMES:
            new_z[k] = beta * z[k] + grad[k]                                 # (5.2)
            scale = r.reshape((-1,) + (1,) * (new_z[k].ndim - 1))
            self.params[k] = self.params[k] + alpha * scale * new_z[k]       # (5.7)
        return new_z

    def check_finite(self, step: int) -> None:
        """Stop with ``FloatingPointError`` if any run's weights are NaN/inf or beyond
        :data:`course_lib._checks.DIVERGENCE_LIMIT` in magnitude
        (:func:`~course_lib._checks.check_finite_state`); ``step`` names the learning step."""
        step = check_int("step", step, low=0)
        flat = np.concatenate([v.reshape(self.n_runs, -1) for v in self.params.values()], axis=1)
        check_finite_state(flat, step=step, learner="NPGA")
