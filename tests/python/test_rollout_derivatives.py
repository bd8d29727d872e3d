"""soadyn.rollout(..., derivatives=True): A (B, T, 2nv, 2nv) and B (B, T, 2nv, nv),
each step's linearisation, against central differences of one rollout step from the
recorded state; the steps of a failed trajectory NaN; what it refuses."""

import numpy as np
import pytest

import soadyn


def trajectories(model, batch, steps, seed=0):
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(-1.0, 1.0, (batch, model.nq))
    v0 = rng.uniform(-0.5, 0.5, (batch, model.nv))
    u = rng.uniform(-3, 3, (batch, steps, model.nv))
    return q0, v0, u


def one_step(model, q, v, tau, dt, integrator):
    """(q', v') of one rollout step for each row of q, v, tau: (K, nq + nv)."""
    out = soadyn.rollout(model, q, v, controls=tau[:, None, :], dt=dt, integrator=integrator)
    return np.concatenate([out["q"][:, 0], out["v"][:, 0]], axis=1)


@pytest.mark.parametrize("integrator", ["semi-implicit", "euler", "rk4"])
def test_matches_central_differences_of_the_rollout_step(panda, integrator):
    dt, T = 5e-3, 6
    q0, v0, u = trajectories(panda, 3, T)
    out = soadyn.rollout(panda, q0, v0, controls=u, dt=dt, integrator=integrator, derivatives=True)
    nv = panda.nv
    assert out["A"].shape == (3, T, 2 * nv, 2 * nv) and out["A"].dtype == np.float64
    assert out["B"].shape == (3, T, 2 * nv, nv) and out["B"].dtype == np.float64
    assert out["A"].flags.c_contiguous and out["B"].flags.c_contiguous
    assert out["derivatives_failure"].shape == (3, T) and out["derivatives_failure"].dtype == np.uint8
    assert not out["derivatives_failure"].any()
    # x(t): the state step t starts from (x(0) = q0, v0; then the records).
    qs = np.concatenate([q0[:, None], out["q"][:, :-1]], axis=1)
    vs = np.concatenate([v0[:, None], out["v"][:, :-1]], axis=1)
    h = 1e-6  # revolute joints: the tangent space is the coordinates
    for b, t in [(0, 0), (1, 3), (2, T - 1)]:
        x = np.concatenate([qs[b, t], vs[b, t], u[b, t]])
        rows = []
        for c in range(3 * nv):
            for sign in (1, -1):
                y = x.copy()
                y[c] += sign * h
                rows.append(y)
        y = np.array(rows)
        f = one_step(panda, y[:, :nv], y[:, nv:2 * nv], y[:, 2 * nv:], dt, integrator)
        # Error: h² |f'''| + ε |f| / h ≈ 1e-10 on entries of order 1 (dt-scaled B ≈ dt 𝔐⁻¹).
        J = ((f[0::2] - f[1::2]) / (2 * h)).T  # (2nv, 3nv)
        np.testing.assert_allclose(out["A"][b, t], J[:, :2 * nv], atol=1e-7, rtol=0)
        np.testing.assert_allclose(out["B"][b, t], J[:, 2 * nv:], atol=1e-7, rtol=0)


def test_without_controls_the_torque_is_zero(panda):
    q0, v0, _ = trajectories(panda, 2, 1)
    free = soadyn.rollout(panda, q0, v0, steps=3, derivatives=True)
    zero = soadyn.rollout(panda, q0, v0, controls=np.zeros((2, 3, panda.nv)), derivatives=True)
    np.testing.assert_array_equal(free["A"], zero["A"])
    np.testing.assert_array_equal(free["B"], zero["B"])


def test_steps_of_a_failed_trajectory_are_nan(panda):
    q0, v0, u = trajectories(panda, 2, 5)
    u[1, 2:] = 1e30  # trajectory 1 diverges at its third step (the effort limits would clip it)
    out = soadyn.rollout(panda, q0, v0, controls=u, derivatives=True, effort_limit=False)
    assert out["failed_step"][0] == -1 and out["failed_step"][1] >= 1
    k = out["failed_step"][1]
    assert np.isfinite(out["A"][0]).all()
    assert np.isfinite(out["A"][1, : k - 1]).all()
    assert np.isnan(out["A"][1, k - 1:]).all() and np.isnan(out["B"][1, k - 1:]).all()
    assert not out["derivatives_failure"].any()


def test_refuses_what_it_cannot_linearise(panda):
    q0, v0, u = trajectories(panda, 1, 4)
    with pytest.raises(soadyn.InputError, match="record_every=1"):
        soadyn.rollout(panda, q0, v0, controls=u, record_every=2, derivatives=True)
    with pytest.raises(soadyn.InputError, match="open-loop"):
        soadyn.rollout(panda, q0, v0, steps=4, derivatives=True,
                       pd=dict(q_ref=np.zeros(7), kp=np.ones(7), kd=np.ones(7)))
    with pytest.raises(soadyn.InputError, match="open-loop"):
        soadyn.rollout(panda, q0, v0, steps=4, derivatives=True, callback=lambda *a: None)
    out = soadyn.rollout(panda, q0, v0, controls=u)
    assert "A" not in out and "B" not in out
