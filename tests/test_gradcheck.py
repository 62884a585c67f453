"""The reference derivatives: finite differences to ~1e-8, the complex step to machine precision."""
import numpy as np
import pytest

from course_lib.gradcheck import complex_step_gradient, numerical_gradient


def f(v):
    return np.exp(v[0]) * np.sin(v[1]) + np.tanh(v[0] * v[1]) ** 2


def grad_f(v):
    t = np.tanh(v[0] * v[1])
    dt = 2 * t * (1 - t ** 2)
    return np.array([np.exp(v[0]) * np.sin(v[1]) + dt * v[1], np.exp(v[0]) * np.cos(v[1]) + dt * v[0]])


def test_complex_step_is_exact_and_finite_differences_are_not():
    x = np.array([0.3, -1.2])
    cs, fd = complex_step_gradient(f, x), numerical_gradient(f, x)
    assert np.max(np.abs(cs - grad_f(x))) < 1e-15
    err_fd = np.max(np.abs(fd - grad_f(x)))
    assert 1e-12 < err_fd < 1e-8           # rounding ~ eps/h and O(h^2): never exact


def test_complex_step_jacobian_has_outputs_first():
    A = np.arange(6.0).reshape(2, 3)
    x = np.array([[0.5, -0.1, 2.0]])
    J = complex_step_gradient(lambda v: A @ v[0] + v[0, 0] ** 2, x)
    expected = A[:, None, :] + np.array([[1.0, 0, 0]])[None] * 2 * x[0, 0]
    assert J.shape == (2, 1, 3) and np.allclose(J, expected, atol=1e-15, rtol=0)


def test_complex_step_through_a_linear_solve():
    # d/dt of 1^T (M + t B)^{-1} b = -1^T M^{-1} B M^{-1} b
    rng = np.random.default_rng(0)
    M, B, b = np.eye(3) * 3 + rng.normal(size=(3, 3)), rng.normal(size=(3, 3)), rng.normal(size=3)
    g = complex_step_gradient(lambda t: np.linalg.solve(M + t[0] * B, b).sum(), np.zeros(1))
    Minv = np.linalg.inv(M)
    assert abs(g[0] + np.ones(3) @ Minv @ B @ Minv @ b) < 1e-14


def test_bad_input():
    with pytest.raises(TypeError, match="x must be real"):
        complex_step_gradient(f, np.array([1j, 0.0]))
    with pytest.raises(ValueError, match=r"h must satisfy 0 < h <= 1; got 0.0"):
        complex_step_gradient(f, np.zeros(2), h=0.0)
    with pytest.raises(ValueError, match="h must be a finite real number"):
        numerical_gradient(f, np.zeros(2), h=np.inf)
    with pytest.raises(ValueError, match="x must be finite"):
        numerical_gradient(f, np.array([np.nan, 0.0]))
    with pytest.raises(TypeError, match="f must be a callable"):
        complex_step_gradient("f", np.zeros(2))
