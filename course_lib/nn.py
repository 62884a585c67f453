r"""The course's small neural network: one tanh hidden layer, linear outputs, gradients by hand.

.. math:: h = \tanh(W_1 x + b_1), \qquad y = W_2 h + b_2 .

Back-propagation is written out (no autograd), as the thesis does for NPGA (eqs. 5.4-5.6):
given :math:`\delta_y = \partial L/\partial y`,

.. math:: \frac{\partial L}{\partial W_2} = \delta_y^T h,\quad
          \frac{\partial L}{\partial b_2} = \textstyle\sum \delta_y,\quad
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

:class:`Adam` is the optimiser PPO uses {cite}`kingma2015`.  Both are used by chapter 12
(:mod:`course_lib.ppo`) and checked against finite differences in ``tests/test_nn_ppo.py``.
"""
from __future__ import annotations

import numpy as np

from ._checks import ArgumentTypeError, check_array, check_int, check_real
from .rng import as_generator

__all__ = ["MLP", "Adam"]


class MLP:
    """One-hidden-layer tanh network; parameters in ``self.params`` (a dict of arrays).

    Weights start Gaussian with standard deviation ``1/sqrt(fan_in)`` (``out_scale > 0`` times
    that for the output layer, small values making the initial outputs nearly 0); biases 0.

    :meth:`forward`, :meth:`backward` (and :meth:`Adam.step`) check their arguments unless
    called with ``check=False``, which the PPO inner loop passes for arrays it validated once
    at its entry (the checks cost more than a small network's arithmetic).
    """

    names = ("W1", "b1", "W2", "b2")

    def __init__(self, n_in: int, n_hidden: int, n_out: int, *, out_scale: float = 1.0, rng=None):
        n_in, n_hidden, n_out = (check_int(k, v) for k, v in (("n_in", n_in), ("n_hidden", n_hidden),
                                                                ("n_out", n_out)))
        out_scale = check_real("out_scale", out_scale, low=0, low_open=True)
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

    @property
    def n_hidden(self) -> int:
        return self.params["W1"].shape[0]

    @property
    def n_out(self) -> int:
        return self.params["W2"].shape[0]

    @property
    def n_params(self) -> int:
        return sum(self.params[k].size for k in self.names)

    def check_inputs(self, x, name: str = "x", width: int | None = None) -> np.ndarray:
        """A finite float batch of shape (N, width) (default: (N, n_in)), or a ValueError naming it."""
        width = self.n_in if width is None else width
        x = check_array(name, x)
        if x.ndim != 2 or x.shape[1] != width:
            raise ValueError(f"{name} must have shape (N, {width}); got shape {x.shape}")
        return x

    def forward(self, x, *, check: bool = True):
        """Outputs ``y`` (N, n_out) and hidden activations ``h`` (N, n_hidden), kept for :meth:`backward`.

        ``check=False`` skips the argument checks (for a caller that validated ``x`` once).
        """
        if check:
            x = self.check_inputs(x)
        h = np.tanh(x @ self.params["W1"].T + self.params["b1"])
        return h @ self.params["W2"].T + self.params["b2"], h

    def __call__(self, x):
        return self.forward(x)[0]

    def backward(self, x, h, dy, *, check: bool = True) -> dict:
        """Gradients of a loss with ``dL/dy = dy`` (N, n_out), summed over the batch.

        ``x`` (N, n_in) and ``h`` (N, n_hidden) are the inputs and hidden activations of the
        :meth:`forward` call whose outputs ``dy`` differentiates.  ``check=False`` skips the
        argument checks.
        """
        if check:
            x = self.check_inputs(x)
            h, dy = self.check_inputs(h, "h", self.n_hidden), self.check_inputs(dy, "dy", self.n_out)
            if not len(x) == len(h) == len(dy):
                raise ValueError(f"x, h and dy must have the same batch size N; got {len(x)}, {len(h)} "
                                 f"and {len(dy)}")
        dh = (dy @ self.params["W2"]) * (1.0 - h ** 2)
        return {"W1": dh.T @ x, "b1": dh.sum(axis=0), "W2": dy.T @ h, "b2": dy.sum(axis=0)}

    def flat(self) -> np.ndarray:
        """All parameters as one vector, shape (n_params,), in the order of :attr:`names`."""
        return np.concatenate([self.params[k].ravel() for k in self.names])

    def set_flat(self, vector) -> None:
        """Set all parameters from a vector of shape (n_params,) (the inverse of :meth:`flat`)."""
        vector, i = check_array("vector", vector, shape=(self.n_params,)), 0
        for k in self.names:
            n = self.params[k].size
            self.params[k] = vector[i:i + n].reshape(self.params[k].shape).copy()
            i += n


class Adam:
    """Adam ascent/descent on a dict of arrays: ``step(params, grads)`` moves *against* ``grads``.

    ``lr > 0``, ``beta1`` and ``beta2`` in [0, 1) (at 1 the bias correction divides by 0),
    ``eps > 0``.
    """

    def __init__(self, lr: float = 3e-4, beta1: float = 0.9, beta2: float = 0.999, eps: float = 1e-8):
        self.lr = check_real("lr", lr, low=0, low_open=True)
        self.beta1 = check_real("beta1", beta1, low=0, high=1, high_open=True)
        self.beta2 = check_real("beta2", beta2, low=0, high=1, high_open=True)
        self.eps = check_real("eps", eps, low=0, low_open=True)
        self.m, self.v, self.t = {}, {}, 0

    def step(self, params: dict, grads: dict, *, check: bool = True) -> None:
        """One Adam step on ``params`` in place: ``params[k] -= lr * m_hat / (sqrt(v_hat) + eps)``.

        ``grads`` maps some of ``params``' keys to finite arrays of the same shapes;
        ``check=False`` skips checking that (for a caller that computed them itself).
        """
        if check:
            if not isinstance(params, dict) or not isinstance(grads, dict):
                raise ArgumentTypeError(f"params and grads must be dicts of arrays; got "
                                        f"{type(params).__name__} and {type(grads).__name__}")
            for k in grads:
                if k not in params:
                    raise ValueError(f"grads must have keys of params {sorted(params)}; got key {k!r}")
            grads = {k: check_array(f"grads[{k!r}]", g, shape=np.shape(params[k])) for k, g in grads.items()}
        self.t += 1
        for k, g in grads.items():
            m = self.m[k] = self.beta1 * self.m.get(k, 0.0) + (1 - self.beta1) * g
            v = self.v[k] = self.beta2 * self.v.get(k, 0.0) + (1 - self.beta2) * g * g
            m_hat, v_hat = m / (1 - self.beta1 ** self.t), v / (1 - self.beta2 ** self.t)
            params[k] = params[k] - self.lr * m_hat / (np.sqrt(v_hat) + self.eps)
