"""The reference convolution reproduces the frequency-domain radiation force of a harmonic
motion: mu(t) for nu = Re(V exp(-i w t)) is Re([B(w) - i w (A(w) - A_inf)] V exp(-i w t))."""

import numpy as np

from flotilla.radiation.convolution import ConvolutionMemory
from flotilla.radiation.retardation import added_mass_from_kernel, damping_from_kernel, retardation_functions


def test_harmonic_velocity_gives_frequency_domain_force():
    omega_db = np.linspace(0.01, 8.0, 400)
    B_db = (omega_db**2 * np.exp(-omega_db**2))[:, None, None]
    dt = 0.05
    t_k = np.arange(0, 30 + dt / 2, dt)
    K = retardation_functions(omega_db, B_db, t_k)
    memory = ConvolutionMemory(K, dt, max_step=0.2)
    w = 0.9
    memory.start(np.array([1.0]))
    t, h = 0.0, 0.17                     # steps not aligned with the history grid
    while t < 60.0:
        t1 = t + h
        memory.append_step(t, np.array([np.cos(w * t)]), np.array([-w * np.sin(w * t)]),
                           t1, np.array([np.cos(w * t1)]), np.array([-w * np.sin(w * t1)]))
        t = t1
    t_eval = t + 0.11
    mu = memory.integral(t_eval, np.array([np.cos(w * t_eval)]))[0]
    B = damping_from_kernel(t_k, K, np.array([w]))[0, 0, 0]
    A_minus_inf = added_mass_from_kernel(t_k, K, np.array([w]), np.zeros((1, 1)))[0, 0, 0]
    expected = (B * np.cos(w * t_eval)) - w * A_minus_inf * np.sin(w * t_eval)
    # trapezoid + linear interpolation on dt = 0.05 s: errors of (w dt)^2 / 12 ~ 2e-4 relative
    assert abs(mu - expected) < 1e-3 * np.hypot(B, w * A_minus_inf)


def test_constant_velocity_gives_kernel_integral():
    dt = 0.1
    K = np.exp(-np.arange(0, 20, dt))[:, None, None]
    memory = ConvolutionMemory(K, dt)
    memory.start(np.array([2.0]))
    for j in range(300):
        memory.append_step(j * dt, np.array([2.0]), np.zeros(1), (j + 1) * dt, np.array([2.0]), np.zeros(1))
    mu = memory.integral(300 * dt, np.array([2.0]))[0]
    # the kernel drops linearly to zero over one step after its last sample (module docstring)
    expected = 2.0 * np.trapezoid(np.append(K[:, 0, 0], 0.0), dx=dt)
    np.testing.assert_allclose(mu, expected, rtol=1e-12)
