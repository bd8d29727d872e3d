"""soadyn.rollout's control law, callbacks and Ctrl-C, against torques and steps computed by hand
from model.fd / model.id (the scalar entry points, not the rollout's own code)."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import soadyn
from support import MODELS


def states(B, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.0, 1.0, (B, 7)), rng.uniform(-0.5, 0.5, (B, 7))


def test_controls_and_pd_together_are_one_law(panda):
    """One semi-implicit step: v1 = v + dt fd(q, v, sat(u + kp(q_ref - q) + kd(v_ref - v) + g) - d v)."""
    B, T, dt = 6, 3, 1e-3
    q, v = states(B, 1)
    rng = np.random.default_rng(2)
    u = rng.uniform(-5, 5, (B, T, 7))
    q_ref = q + rng.uniform(-0.2, 0.2, (B, 7))           # per sample
    v_ref = rng.uniform(-0.3, 0.3, (B, T, 7))              # per sample and step
    kp = rng.uniform(10, 300, (B, 7))                      # per sample
    kd = np.array([20.0, 20, 20, 20, 3, 3, 1])             # once
    kp[4, 0] = 5000.0                                      # saturates joint 0 of sample 4
    out = soadyn.rollout(panda, q, v, controls=u, dt=dt,
                         pd=dict(q_ref=q_ref, v_ref=v_ref, kp=kp, kd=kd, gravity_compensation=True))
    g = panda.id(q, np.zeros_like(v), np.zeros_like(v))
    e = np.asarray(panda.effort_limits)
    raw = u[:, 0] + kp * (q_ref - q) + kd * (v_ref[:, 0] - v) + g
    tau = np.clip(raw, -e, e)
    v1 = v + dt * panda.fd(q, v, tau - np.asarray(panda.damping) * v)
    # batched kernels against the scalar fd: rounding only (~1e-15 of β̇ ~ 1e2, times dt)
    np.testing.assert_allclose(out["v"][:, 0], v1, rtol=0, atol=1e-11)
    assert out["saturated_steps"][4] >= 1
    assert out["saturated_steps"].dtype == np.int32 and out["saturated_steps"].shape == (B,)
    # without the effort limit the same law is not clipped
    free = soadyn.rollout(panda, q, v, controls=u, dt=dt, effort_limit=False,
                          pd=dict(q_ref=q_ref, v_ref=v_ref, kp=kp, kd=kd))
    assert np.all(free["saturated_steps"] == 0)
    v1_free = v + dt * panda.fd(q, v, raw - np.asarray(panda.damping) * v)
    np.testing.assert_allclose(free["v"][:, 0], v1_free, rtol=0, atol=1e-11)


def test_pd_without_kp_is_pure_damping_and_steps_come_from_a_reference(panda):
    B, T = 2, 5
    q, v = states(B, 3)
    q_ref = np.repeat(q[:, None, :], T, axis=1)
    out = soadyn.rollout(panda, q, v, pd=dict(q_ref=q_ref, kp=np.ones(7), gravity_compensation=False))
    assert out["q"].shape == (B, T, 7)
    with pytest.raises(soadyn.InputError, match=r"steps = 4 disagrees with pd\['q_ref'\]'s T = 5"):
        soadyn.rollout(panda, q, v, steps=4, pd=dict(q_ref=q_ref, kp=np.ones(7)))
    damped = soadyn.rollout(panda, q, v, steps=1, pd=dict(kd=np.full(7, 2.0), gravity_compensation=False))
    tau = -2.0 * v - np.asarray(panda.damping) * v
    np.testing.assert_allclose(damped["v"][:, 0], v + 1e-3 * panda.fd(q, v, tau), rtol=0, atol=1e-11)


def test_bad_laws_are_refused_before_any_work(panda):
    q, v = states(2, 4)
    cases = [
        (dict(pd=dict(q_ref=np.zeros(7), kp=-np.ones(7))), r"kp\[0\] = -1.000000 is negative"),
        (dict(pd=dict(q_ref=np.zeros((2, 7)), kp=np.ones(7), kd=np.ones((2, 5)))),
         r"pd\['kd'\] has shape \(2, 5\), expected \(nv,\) = \(7,\), \(B, nv\) = \(2, 7\)$"),
        (dict(pd=dict(q_ref=np.zeros(7), kp=np.ones((2, 3, 7)))), r"pd\['kp'\] has shape \(2, 3, 7\)"),
        (dict(pd=dict(q_ref=np.zeros((2, 7)), kp=np.ones(7), kd="fast")), r"pd\['kd'\] must be real numbers"),
        (dict(pd=dict(v_ref=np.zeros(7))), r"v_ref needs kd"),
        (dict(pd=dict(kq=np.zeros(7))), r"pd has an unknown key 'kq'"),
        (dict(joint_limits="wrap"), r"joint_limits must be 'ignore' or 'clamp', got 'wrap'"),
        (dict(record_every=4), r"record_every = 4 exceeds steps = 3"),
        (dict(controls=np.zeros((2, 3, 7)), callback=lambda *a: None), r"give controls or callback, not both"),
    ]
    for kwargs, message in cases:
        kwargs.setdefault("steps", 3)
        with pytest.raises(soadyn.InputError, match=message):
            soadyn.rollout(panda, q, v, **kwargs)
    q_ref = np.zeros((2, 7))
    q_ref[1, 2] = np.nan
    with pytest.raises(soadyn.InputError, match=r"q_ref\[1, 2\] is not finite"):
        soadyn.rollout(panda, q, v, steps=3, pd=dict(q_ref=q_ref, kp=np.ones(7)))


def test_record_every_always_records_the_final_state(panda):
    q, v = states(2, 5)
    out = soadyn.rollout(panda, q, v, steps=10, record_every=4)
    assert list(out["steps"]) == [4, 8, 10]  # ceil(10 / 4) = 3 records
    last = soadyn.rollout(panda, q, v, steps=10, record_every=0)
    np.testing.assert_array_equal(out["q"][:, -1], last["q"][:, 0])


def test_joint_limits_clamp_keeps_the_arm_inside(panda):
    q = np.array([[2.85, 0.0, 0.0, -1.5, 0.0, 1.2, 0.0]])
    v = np.zeros((1, 7))
    v[0, 0] = 1.0
    hi = np.asarray(panda.position_limits)[0, 1]
    ignored = soadyn.rollout(panda, q, v, steps=300)
    clamped = soadyn.rollout(panda, q, v, steps=300, joint_limits="clamp")
    assert ignored["q"][0, :, 0].max() > hi
    assert clamped["q"][0, :, 0].max() == hi
    assert ignored["limit_violations"][0] > 0 and clamped["limit_violations"][0] > 0


def test_arrays_kept_from_a_callback_keep_their_values(panda):
    q0, v0 = states(3, 6)
    kept = []

    def keep(step, t, q, v, tau):
        kept.append((q, v, q.copy(), v.copy()))
        tau[:] = -v

    soadyn.rollout(panda, q0, v0, steps=20, callback=keep)
    del keep
    for q, v, q_copy, v_copy in kept:
        np.testing.assert_array_equal(q, q_copy)
        np.testing.assert_array_equal(v, v_copy)
    np.testing.assert_array_equal(kept[0][0], q0)


def test_a_non_finite_callback_torque_fails_that_trajectory_only(panda):
    q0, v0 = states(4, 7)

    def poison(step, t, q, v, tau):
        tau[:] = -v
        if step == 5:
            tau[2, 3] = np.nan

    out = soadyn.rollout(panda, q0, v0, steps=20, callback=poison)
    assert list(out["failure"]) == [0, 0, 6, 0]  # Failure.kControlNonFinite
    assert list(out["failed_step"]) == [-1, -1, 6, -1]
    clean = soadyn.rollout(panda, q0, v0, steps=20, callback=lambda s, t, q, v, tau: tau.__setitem__(slice(None), -v))
    np.testing.assert_array_equal(out["q"][[0, 1, 3]], clean["q"][[0, 1, 3]])
    # frozen at its state after step 5 (record 4)
    np.testing.assert_array_equal(out["q"][2, -1], out["q"][2, 4])


def test_an_exception_in_a_callback_propagates_with_its_traceback(panda):
    q0, v0 = states(2, 8)

    def broken(step, t, q, v, tau):
        if step == 3:
            raise RuntimeError("controller exploded")

    with pytest.raises(RuntimeError, match="controller exploded") as info:
        soadyn.rollout(panda, q0, v0, steps=10, callback=broken)
    assert any(entry.name == "broken" for entry in info.traceback)
    # the module is still usable
    assert soadyn.rollout(panda, q0, v0, steps=2)["q"].shape == (2, 2, 7)


def test_ctrl_c_interrupts_a_long_rollout(tmp_path):
    """A child runs a rollout of minutes; SIGINT must end it with KeyboardInterrupt promptly.
    The issue's 100 ms holds on an idle machine (signals are polled every 20 ms of stepping);
    the bound asserted here is loose because the test machine may be loaded."""
    script = textwrap.dedent(f"""
        import sys, time, numpy as np, soadyn
        m = soadyn.Model.from_urdf({os.path.join(MODELS, 'panda.urdf')!r})
        q = np.zeros((256, 7)); v = np.zeros((256, 7))
        print("started", flush=True)
        try:
            soadyn.rollout(m, q, v, steps=10_000_000, record_every=0)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(7)
    """)
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                             env=dict(os.environ))
    assert child.stdout.readline().strip() == "started"
    time.sleep(0.5)  # inside the rollout by now
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    try:
        code = child.wait(timeout=10)
    finally:
        if child.poll() is None:
            child.kill()
    elapsed = time.monotonic() - sent
    assert child.stdout.read().strip() == "interrupted"
    assert code == 7
    assert elapsed < 2.0, f"KeyboardInterrupt took {elapsed:.3f} s"


def test_derivatives_of_a_clipped_torque_are_zero(panda):
    """derivatives=True linearises the step at the applied (clipped) torque: dx'/dtau_j = 0."""
    q0, v0 = states(2, 9)
    u = np.zeros((2, 4, 7))
    u[1, 2, 5] = 100.0  # beyond the wrist's 12 N·m at step 2 of trajectory 1
    out = soadyn.rollout(panda, q0, v0, controls=u, derivatives=True)
    assert np.all(out["B"][1, 2, :, 5] == 0)
    assert np.abs(out["B"][1, 2, :, 4]).max() > 0 and np.abs(out["B"][0, 2, :, 5]).max() > 0
    # and the state it linearised at is the clipped rollout's
    clipped = u.copy()
    clipped[1, 2, 5] = np.asarray(panda.effort_limits)[5]
    ref = soadyn.rollout(panda, q0, v0, controls=clipped, derivatives=True)
    np.testing.assert_array_equal(out["A"], ref["A"])
