r"""The course's small neural network: one tanh hidden layer, linear outputs, gradients by hand.

.. math:: h = \tanh(W_1 x + b_1), \qquad y = W_2 h + b_2 .

Back-propagation is written out (no autograd), as the thesis does for NPGA (eqs. 5.4-5.6):
given :math:`\delta_y = \partial L/\partial y`,

.. math:: \frac{\partial L}{\partial W_2} = \delta_y^T h,\quad \frac{\partial L}{\partial b_2} = \textstyle\sum \delta_y,\quad
          \delta_h = (\delta_y W_2)\odot(1 - h^2),\quad \frac{\partial L}{\partial W_1} = \delta_h^T x,\quad
          \frac{\partial L}{\partial b_1} = \textstyle\sum \delta_h .

==========  =================  =====================================
name        shape              meaning
==========  =================  =====================================
``x``       (N, n_in)          a batch of inputs
``h``       (N, n_hidden)      hidden activations
``y``       (N, n_out)         outputs
``W1``      (n_hidden, n_in)   input weights (``b1``: (n_hidden,))
``W2``      (n_out, n_hidden)  output weights (``b2``: (n_out,))
==========  =================  =====================================

:class:`Adam` is the optimiser PPO uses {cite}`kingma2015`.
"""
from __future__ import annotations

import numbers

import numpy as np

from .rng import as_generator

__all__ = ["MLP", "Adam"]


class MLP:
    """One-hidden-layer tanh network; parameters in ``self.params`` (a dict of arrays).

    Weights start Gaussian with standard deviation ``1/sqrt(fan_in)`` (``out_scale`` times
    that for the output layer, small values making the initial outputs nearly 0); biases 0.
    """

    names = ("W1", "b1", "W2", "b2")

    def __init__(self, n_in: int, n_hidden: int, n_out: int, *, out_scale: float = 1.0, rng=None):
        for name, v in (("n_in", n_in), ("n_hidden", n_hidden), ("n_out", n_out)):
            if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < 1:
                raise ValueError(f"{name} must be a positive integer; got {v!r}")
        g = as_generator(rng)
        self.params = {
            "W1": g.standard_normal((n_hidden, n_in)) / np.sqrt(n_in),
            "b1": np.zeros(n_hidden),
            "W2": out_scale * g.standard_normal((n_out, n_hidden)) / np.sqrt(n_hidden),
            "b2": np.zeros(n_out),
        }

    @property
    def n_in(self) -> int:
        return self.params["W1"].shape[1]

    def _check(self, x):
        x = np.asarray(x, dtype=float)
        if x.ndim != 2 or x.shape[1] != self.n_in:
            raise ValueError(f"inputs must have shape (N, {self.n_in}); got {x.shape}")
        return x

    def forward(self, x):
        """Outputs ``y`` (N, n_out) and hidden activations ``h`` (N, n_hidden), kept for :meth:`backward`."""
        x = self._check(x)
        h = np.tanh(x @ self.params["W1"].T + self.params["b1"])
        return h @ self.params["W2"].T + self.params["b2"], h

    def __call__(self, x):
        return self.forward(x)[0]

    def backward(self, x, h, dy) -> dict:
        """Gradients of a loss with ``dL/dy = dy`` (N, n_out), summed over the batch."""
        x = self._check(x)
        dh = (dy @ self.params["W2"]) * (1.0 - h ** 2)
        return {"W1": dh.T @ x, "b1": dh.sum(axis=0), "W2": dy.T @ h, "b2": dy.sum(axis=0)}

    def flat(self) -> np.ndarray:
        return np.concatenate([self.params[k].ravel() for k in self.names])

    def set_flat(self, vector) -> None:
        vector, i = np.asarray(vector, dtype=float), 0
        for k in self.names:
            n = self.params[k].size
            self.params[k] = vector[i:i + n].reshape(self.params[k].shape).copy()
            i += n
        if i != len(vector):
            raise ValueError(f"expected {i} parameters; got {len(vector)}")


class Adam:
    """Adam ascent/descent on a dict of arrays: ``step(params, grads)`` moves *against* ``grads``."""

    def __init__(self, lr: float = 3e-4, beta1: float = 0.9, beta2: float = 0.999, eps: float = 1e-8):
        if not lr > 0:
            raise ValueError(f"lr must be positive; got {lr}")
        self.lr, self.beta1, self.beta2, self.eps = lr, beta1, beta2, eps
        self.m, self.v, self.t = {}, {}, 0

    def step(self, params: dict, grads: dict) -> None:
        self.t += 1
        for k, g in grads.items():
            m = self.m[k] = self.beta1 * self.m.get(k, 0.0) + (1 - self.beta1) * g
            v = self.v[k] = self.beta2 * self.v.get(k, 0.0) + (1 - self.beta2) * g * g
            m_hat, v_hat = m / (1 - self.beta1 ** self.t), v / (1 - self.beta2 ** self.t)
            params[k] = params[k] - self.lr * m_hat / (np.sqrt(v_hat) + self.eps)
