"""The Python bindings against the C++ reference and physics."""
import os

import numpy as np
import pytest

import soadyn
from support import MODELS, random_states


def test_model_sizes_and_joint_order(panda):
    assert (panda.nq, panda.nv) == (7, 7)
    assert panda.joint_names == [f"panda_joint{i}" for i in range(1, 8)]
    assert soadyn.Model.from_file(os.path.join(MODELS, "ur5.urdf")).nv == 6


def test_fd_inverts_id_on_a_batch(panda):
    q, v, qdd = random_states(panda, 100)
    tau = panda.id(q, v, qdd)
    assert tau.shape == (100, 7)
    np.testing.assert_allclose(panda.fd(q, v, tau), qdd, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(panda.fd(q, v, tau, method="cholesky"), qdd, rtol=1e-9, atol=1e-9)


def test_single_state_and_threads_give_the_same_answer(panda):
    q, v, u = random_states(panda, 37, seed=3)
    batch = panda.fd(q, v, u)
    np.testing.assert_array_equal(panda.fd(q, v, u, threads=2), batch)
    # One state runs the one-lane kernel, a batch the W-lane one: the same
    # recursions, rounded apart only by fused multiply-adds and sin/cos.
    single = panda.fd(q[5], v[5], u[5])
    assert single.shape == (7,)
    np.testing.assert_allclose(single, batch[5], rtol=0, atol=1e-12 * np.abs(batch[5]).max())


def test_mass_matrix_is_symmetric_positive_definite_and_consistent_with_id(panda):
    q, _, qdd = random_states(panda, 10, seed=4)
    M = panda.mass(q)
    assert M.shape == (10, 7, 7)
    np.testing.assert_allclose(M, np.transpose(M, (0, 2, 1)), rtol=0, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    # M qdd = id(q, 0, qdd) − id(q, 0, 0): the gravity part cancels.
    zero = np.zeros_like(qdd)
    np.testing.assert_allclose(np.einsum("bij,bj->bi", M, qdd),
                               panda.id(q, zero, qdd) - panda.id(q, zero, zero), rtol=1e-10, atol=1e-10)


def test_non_contiguous_and_integer_inputs_are_accepted(panda):
    q, v, u = random_states(panda, 8, seed=5)
    np.testing.assert_array_equal(panda.fd(np.asfortranarray(q), v[:, :], u), panda.fd(q, v, u))
    np.testing.assert_array_equal(panda.fd(np.zeros((2, 7), dtype=np.int64), np.zeros((2, 7)), np.zeros((2, 7))),
                                  panda.fd(np.zeros((2, 7)), np.zeros((2, 7)), np.zeros((2, 7))))


def test_bad_shapes_and_values_give_clear_errors(panda):
    q, v, u = random_states(panda, 4)
    with pytest.raises(ValueError, match=r"q has shape \(4, 6\), expected \(B, 7\)"):
        panda.fd(q[:, :6], v, u)
    with pytest.raises(ValueError, match="different batch sizes"):
        panda.fd(q, v[:3], u)
    q[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"state 2: q\[1\] is not a finite number"):
        panda.fd(q, v, u)
    with pytest.raises(ValueError, match="unknown forward dynamics method"):
        panda.fd(q, v, u, method="magic")
    with pytest.raises(ValueError, match="cannot open"):
        soadyn.Model.from_urdf("/nonexistent.urdf")


def test_fk_gives_the_hand_pose(panda):
    pose = panda.fk(np.zeros((3, 7)), link="panda_hand")
    assert pose["position"].shape == (3, 3) and pose["quaternion"].shape == (3, 4)
    # At q = 0 the Panda's flange is 0.088 m forward and 0.333+0.316+0.384-0.107 m up.
    np.testing.assert_allclose(pose["position"][0], [0.088, 0.0, 0.926], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(pose["quaternion"], axis=1), 1.0, atol=1e-12)
    with pytest.raises(ValueError, match="no link or frame 'nope'"):
        panda.fk(np.zeros(7), link="nope")


def test_rollout_shapes_failures_and_agreement_with_fd(panda):
    B, T = 16, 30
    q0, v0, _ = random_states(panda, B, seed=6)
    controls = np.zeros((B, T, 7))
    out = soadyn.rollout(panda, q0, v0, controls, dt=1e-3, record_every=10, frames=["panda_hand"])
    assert out["q"].shape == (B, 3, 7) and out["v"].shape == (B, 3, 7)
    assert out["frames"].shape == (B, 3, 1, 7)
    assert list(out["steps"]) == [10, 20, 30]
    assert np.all(out["failed_step"] == -1)
    one = soadyn.rollout(panda, q0, v0, controls[:, :1], dt=1e-3)
    # One semi-implicit Euler step by hand (the Panda's URDF damping is 0.003).
    qdd = panda.fd(q0, v0, -0.003 * v0)
    np.testing.assert_allclose(one["v"][:, 0], v0 + 1e-3 * qdd, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(one["q"][:, 0], q0 + 1e-3 * (v0 + 1e-3 * qdd), rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match=r"controls must have shape \(B, T, nv\)"):
        soadyn.rollout(panda, q0, v0, np.zeros((B, T, 6)))


def test_rollout_callback_sees_the_batch_and_sets_torques(panda):
    B = 4
    q0 = np.tile([0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0], (B, 1))
    v0 = np.zeros((B, 7))
    seen = []

    def hold(step, t, q, v, tau):
        seen.append(step)
        assert q.shape == (B, 7)
        # gravity compensation plus light damping (kd·dt / wrist inertia ≪ 2)
        tau[:] = panda.id(q, np.zeros_like(v), np.zeros_like(v)) - 0.5 * v

    out = soadyn.rollout(panda, q0, v0, dt=1e-3, steps=200, record_every=0, callback=hold)
    assert seen == list(range(200))
    np.testing.assert_allclose(out["q"][:, 0], q0, atol=1e-3)
