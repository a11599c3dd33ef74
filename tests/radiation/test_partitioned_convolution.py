"""The compiled convolution (near part direct, far part by partitioned FFT convolution, see
``radiation.convolution``) is the reference's direct sum rearranged: it must agree with
:class:`ConvolutionMemory` to rounding. Tolerance 1e-12 of the largest memory force: the FFTs
add rounding of ~1e-16 x the sum of |terms| (tens of partitions of hundreds of terms)."""

import numpy as np
import pytest

from flotilla.radiation.convolution import (ConvolutionMemory, append_history_kernel, choose_partition,
                                            convolution_arrays, convolution_state, history_rows,
                                            memory_integral_kernel,
                                            restart_far_field)


def _kernel(n_lag, n, rng, dt):
    """Decaying oscillating kernels with full coupling, (n_lag, n, n)."""
    t = np.arange(n_lag) * dt
    K = np.zeros((n_lag, n, n))
    for k in range(n):
        for j in range(n):
            K[:, k, j] = (rng.uniform(0.2, 1.0) * np.exp(-t / rng.uniform(5, 30))
                          * np.cos(rng.uniform(0.3, 2.0) * t + rng.uniform(0, 6)))
    return K


@pytest.mark.parametrize("block, ratio", [(8, 1), (8, 2), (16, 4), (None, None)])
def test_far_part_matches_direct_sum_along_a_run(block, ratio):
    """Irregular steps (0.3 to 4 kernel steps, not aligned with the grid), 150 s of history
    on a 30 s kernel (the ring buffers wrap): the memory force at random stage times within
    each step, compiled against the reference."""
    rng = np.random.default_rng(4)
    dt, n = 0.05, 4
    K = _kernel(601, n, rng, dt)
    K[:, 1, 2] = 0.0                               # an empty entry, and a column used by one row only
    reference = ConvolutionMemory(K, dt, max_step=0.2)
    conv = convolution_arrays(K, dt, threshold=0.0, first_block=block, ratio=ratio)
    if ratio == 1:
        assert list(conv.level_block) == [8] and conv.level_parts[0] > 50     # one uniform level
    elif ratio is not None:
        assert len(conv.level_block) >= 3 and conv.level_block[1] == ratio * block
    history = np.zeros((history_rows(conv, K.shape[0], 0.2), n))
    count = np.zeros(1, dtype=np.int64)
    memory = convolution_state(conv, history, count)
    velocity = lambda t: np.sin(np.outer(t, [0.5, 0.9, 1.3, 0.7]) + [0, 1, 2, 3]).ravel()  # noqa: E731
    accel = lambda t: (np.array([0.5, 0.9, 1.3, 0.7]) * np.cos(np.outer(t, [0.5, 0.9, 1.3, 0.7])  # noqa: E731
                                                              + [0, 1, 2, 3])).ravel()
    v0 = velocity(0.0) + 0.3                       # a start that is not from rest (the half weight on x_0)
    reference.start(v0)
    history[0] = v0
    count[0] = 1
    restart_far_field(conv, memory)
    t, worst, scale = 0.0, 0.0, 0.0
    out = np.zeros(n)
    while t < 150.0:
        h = rng.uniform(0.3, 4.0) * dt
        for s in rng.uniform(0.0, 1.0, size=3):
            nu = rng.normal(size=n)
            expected = reference.integral(t + s * h, nu)
            memory_integral_kernel(conv, memory, t + s * h, nu, out)
            worst = max(worst, np.abs(out - expected).max())
            scale = max(scale, np.abs(expected).max())
        a, b = (v0, np.zeros(n)) if t == 0.0 else (velocity(t), accel(t))
        reference.append_step(t, a, b, t + h, velocity(t + h), accel(t + h))
        append_history_kernel(conv, memory, t, a, b, t + h, velocity(t + h), accel(t + h))
        t += h
    assert scale > 1.0
    assert worst < 1e-12 * scale


def test_restart_matches_the_running_far_part():
    """Restarting from a full ring buffer gives the same memory force as having run."""
    rng = np.random.default_rng(5)
    dt, n = 0.1, 2
    K = _kernel(300, n, rng, dt)
    conv = convolution_arrays(K, dt, threshold=0.0, first_block=16, ratio=2)
    history = np.zeros((history_rows(conv, K.shape[0], 0.4), n))
    count = np.zeros(1, dtype=np.int64)
    memory = convolution_state(conv, history, count)
    history[0] = 0.0
    count[0] = 1
    restart_far_field(conv, memory)
    for j in range(1000):                           # steps of one sample, linear velocity in between
        v0, v1 = np.sin([0.3 * j * dt, 0.7 * j * dt]), np.sin([0.3 * (j + 1) * dt, 0.7 * (j + 1) * dt])
        append_history_kernel(conv, memory, j * dt, v0, (v1 - v0) / dt, (j + 1) * dt, v1, (v1 - v0) / dt)
    t = 1000 * dt + 0.037
    running, restarted = np.zeros(n), np.zeros(n)
    memory_integral_kernel(conv, memory, t, np.ones(n), running)
    restart_far_field(conv, memory)
    memory_integral_kernel(conv, memory, t, np.ones(n), restarted)
    np.testing.assert_allclose(restarted, running, rtol=0, atol=1e-13 * np.abs(running).max())


def test_partition_choice():
    """No far part for short kernels; for long ones (300 s at 0.05 s, the triple cuboid) several
    levels, which cost far less per sample than one uniform level or the direct sum."""
    from flotilla.radiation.convolution import _cost, far_levels
    assert choose_partition(20, 10, 6) == (0, 1)
    block, ratio = choose_partition(6001, 154, 18)
    assert block >= 8 and ratio > 1 and len(far_levels(6001, block, ratio)) >= 2
    best = _cost(6001, 154, 18, block, ratio)
    assert best < 0.5 * min(_cost(6001, 154, 18, b, 1) for b in (32, 64, 128, 256))
    assert best < 0.02 * _cost(6001, 154, 18, 0, 1)
