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

import numbers

import numpy as np

from .rng import as_generator

__all__ = ["SoftmaxNetwork", "NAMES", "sample_from_uniforms"]

NAMES = ("W1", "b1", "W2", "b2")


def sample_from_uniforms(probs, uniforms) -> np.ndarray:
    """Inverse-CDF draws: action ``a`` of each row of ``probs`` (R, O) for uniforms ``u`` (R,).

    ``a`` is the number of cumulative probabilities ``<= u`` (capped at ``O - 1`` against
    round-off), so ``P(a) = probs[a]``.
    """
    return np.minimum((np.cumsum(probs, axis=1) <= np.asarray(uniforms)[:, None]).sum(axis=1), probs.shape[1] - 1)


class SoftmaxNetwork:
    """``n_runs`` independent ``n_in``-``n_hidden``-``n_out`` soft-max networks (the thesis's 4-3-4 and 2-10-2)."""

    def __init__(self, n_in: int, n_hidden: int, n_out: int, *, n_runs: int = 1, init_scale: float = 0.1, rng=None):
        for name, v in (("n_in", n_in), ("n_hidden", n_hidden), ("n_out", n_out), ("n_runs", n_runs)):
            if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < 1:
                raise ValueError(f"{name} must be a positive integer; got {v!r}")
        if n_out < 2:
            raise ValueError(f"a soft-max policy needs n_out >= 2 actions; got {n_out}")
        g = as_generator(rng)
        R = n_runs
        self.params = {"W1": init_scale * g.standard_normal((R, n_hidden, n_in)), "b1": np.zeros((R, n_hidden)),
                       "W2": init_scale * g.standard_normal((R, n_out, n_hidden)), "b2": np.zeros((R, n_out))}
        self.n_runs, self.n_in, self.n_hidden, self.n_out = R, n_in, n_hidden, n_out

    def zeros_like(self) -> dict:
        return {k: np.zeros_like(v) for k, v in self.params.items()}

    def forward(self, y):
        """Hidden activations (R, H), outputs (R, O) and action probabilities (R, O) of (5.3)."""
        y = np.asarray(y, dtype=float)
        if y.shape != (self.n_runs, self.n_in):
            raise ValueError(f"observations must have shape (n_runs, n_in) = {(self.n_runs, self.n_in)}; got {y.shape}")
        p = self.params
        h = np.tanh(np.einsum("rhi,ri->rh", p["W1"], y) + p["b1"])
        o = np.einsum("roh,rh->ro", p["W2"], h) + p["b2"]
        z = np.exp(o - o.max(axis=1, keepdims=True))
        return h, o, z / z.sum(axis=1, keepdims=True)

    def sample(self, probs, rng):
        """One action per run from (R, O) probabilities."""
        return sample_from_uniforms(probs, rng.random(self.n_runs))

    def grad_log_prob(self, y, h, probs, u) -> dict:
        """:math:`\\nabla\\ln\\Pr_u` by back-propagating the soft-max error, eqs. (5.4)-(5.6)."""
        e = np.eye(self.n_out)[u] - probs                                   # (5.4)
        delta_o = e                                                         # (5.5), linear outputs
        delta_h = (1.0 - h ** 2) * np.einsum("ro,roh->rh", delta_o, self.params["W2"])   # (5.6)
        return {"W1": delta_h[:, :, None] * np.asarray(y, dtype=float)[:, None, :], "b1": delta_h,
                "W2": delta_o[:, :, None] * h[:, None, :], "b2": delta_o}

    def log_prob(self, y, u) -> np.ndarray:
        """:math:`\\ln\\Pr_u` per run, for checking :meth:`grad_log_prob` by finite differences."""
        _, o, _ = self.forward(y)
        m = o.max(axis=1)
        return o[np.arange(self.n_runs), u] - m - np.log(np.exp(o - m[:, None]).sum(axis=1))

    def olpomdp_step(self, z: dict, grad: dict, reward, *, alpha: float, beta: float) -> dict:
        """Trace (5.2) and update (5.7) for every run; returns the new trace (the parameters change in place)."""
        r = np.asarray(reward, dtype=float)
        new_z = {}
        for k in NAMES:
            new_z[k] = beta * z[k] + grad[k]                                 # (5.2)
            scale = r.reshape((-1,) + (1,) * (new_z[k].ndim - 1))
            self.params[k] = self.params[k] + alpha * scale * new_z[k]       # (5.7)
        return new_z

    def check_finite(self, step: int) -> None:
        bad = np.zeros(self.n_runs, dtype=bool)
        for v in self.params.values():
            bad |= ~np.isfinite(v.reshape(self.n_runs, -1)).all(axis=1)
        if bad.any():
            raise FloatingPointError(f"NPGA diverged at step {step}: runs {np.flatnonzero(bad)[:10].tolist()} "
                                     "have NaN/inf weights; reduce alpha")
