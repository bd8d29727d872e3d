"""model.step: one batched time step, the rollout's own, checked by hand against model.fd."""

import numpy as np
import pytest

import soadyn


def states(B, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, (B, 7)), rng.uniform(-0.5, 0.5, (B, 7)), rng.uniform(-20, 20, (B, 7))


def test_one_semi_implicit_step_by_hand_with_damping_and_effort_limits(panda):
    q, v, tau = states(9, 1)
    tau[2, 5] = 50.0  # beyond the wrist's 12 N·m
    dt = 2e-3
    q1, v1 = panda.step(q, v, tau, dt)
    e, d = np.asarray(panda.effort_limits), np.asarray(panda.damping)
    qdd = panda.fd(q, v, np.clip(tau, -e, e) - d * v)
    # batched kernels against the scalar fd: rounding only
    np.testing.assert_allclose(v1, v + dt * qdd, rtol=0, atol=1e-11)
    np.testing.assert_allclose(q1, q + dt * (v + dt * qdd), rtol=0, atol=1e-13)
    free_q1, free_v1 = panda.step(q, v, tau, dt, effort_limit=False)
    np.testing.assert_allclose(free_v1, v + dt * panda.fd(q, v, tau - d * v), rtol=0, atol=1e-11)
    assert not np.allclose(free_v1[2], v1[2])


def test_step_is_the_rollouts_step_bitwise_for_every_integrator_and_thread_count(panda):
    q, v, tau = states(70, 2)
    for integrator in ("semi-implicit", "rk4", "euler"):
        ref = soadyn.rollout(panda, q, v, controls=tau[:, None, :], dt=1e-3, integrator=integrator)
        for threads in (1, 2, 3):
            q1, v1 = panda.step(q, v, tau, 1e-3, integrator=integrator, threads=threads)
            np.testing.assert_array_equal(q1, ref["q"][:, 0])
            np.testing.assert_array_equal(v1, ref["v"][:, 0])


def test_single_states_out_buffers_and_bad_input(panda):
    q, v, tau = states(4, 3)
    q1, v1 = panda.step(q[0], v[0], tau[0], 1e-3)
    assert q1.shape == (7,) and v1.shape == (7,)
    qb, vb = panda.step(q, v, tau, 1e-3)
    np.testing.assert_array_equal(q1, qb[0])
    out = (np.empty((4, 7)), np.empty((4, 7)))
    addresses = [a.__array_interface__["data"][0] for a in out]
    for _ in range(100):
        got = panda.step(q, v, tau, 1e-3, out=out)
    assert got[0] is out[0] and got[1] is out[1]
    assert [a.__array_interface__["data"][0] for a in out] == addresses
    np.testing.assert_array_equal(out[0], qb)
    bad_tau = tau.copy()
    bad_tau[1, 4] = np.inf
    cases = [
        (dict(tau=bad_tau), r"tau\[1, 4\] is not finite"),
        (dict(tau=tau[:3]), r"q, v and tau have different batch sizes"),
        (dict(dt=0.0), r"dt must be a positive finite number"),
        (dict(integrator="verlet"), r"verlet"),
        (dict(out=(np.empty((4, 7)), np.empty((4, 6)))), r"out\[1\] \(v_next\) has shape \(4, 6\), expected \(4, 7\)"),
        (dict(out=(np.empty((4, 7), np.float32), np.empty((4, 7)))), r"out\[0\] \(q_next\) has dtype float32"),
        (dict(joint_limits="bounce"), r"joint_limits must be 'ignore' or 'clamp'"),
    ]
    for kwargs, message in cases:
        args = dict(q=q, v=v, tau=tau, dt=1e-3)
        args.update(kwargs)
        with pytest.raises(soadyn.InputError, match=message):
            panda.step(**args)


def test_a_failed_state_raises_or_is_flagged_with_nan(panda):
    q, v, tau = states(3, 4)
    v[1] = 1e7  # diverged beyond the rollout's divergence limit
    with pytest.raises(soadyn.NumericalError) as info:
        panda.step(q, v, tau, 1e-3)
    assert list(info.value.states) == [1]
    (q1, v1), status = panda.step(q, v, tau, 1e-3, return_status=True)
    assert list(status) == [0, 2, 0]  # Failure.kDiverged
    assert np.all(np.isnan(q1[1])) and np.all(np.isfinite(q1[[0, 2]]))
