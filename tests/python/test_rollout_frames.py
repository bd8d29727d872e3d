"""soadyn.rollout(..., frames=[...]): poses and spatial velocities of named frames on every record.

The poses are checked against model.fk on the recorded q (the quaternion up to sign, since the
rollout's has w >= 0 and fk's is Eigen's), the velocities against a central finite difference
of model.fk along the recorded v (h = 1e-6 on the Panda's revolute joints: truncation h^2 |v|^3
and rounding eps / h, both below 1e-8; tolerance 1e-7 relative to 1 + |V|).
"""

import numpy as np
import pytest

import soadyn

FRAMES = ["panda_hand", "panda_hand_tcp", "panda_link0"]


def rotation(quat):
    w, x, y, z = quat
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_frames_and_their_velocities_on_every_record(panda, precision):
    B, T = 5, 6
    rng = np.random.default_rng(3)
    q0 = rng.uniform(-1, 1, (B, 7))
    v0 = rng.uniform(-1, 1, (B, 7))
    res = soadyn.rollout(panda, q0, v0, steps=T, record_every=2, frames=FRAMES, precision=precision)
    R = 3
    assert res["frames"].shape == (B, R, len(FRAMES), 7) and res["frames"].dtype == np.float64
    assert res["frame_velocities"].shape == (B, R, len(FRAMES), 6)
    assert res["frame_velocities"].dtype == np.float64
    tol = 1e-7 if precision == "f64" else 1e-4
    q = res["q"].reshape(-1, 7)
    v = res["v"].reshape(-1, 7)
    h = 1e-6
    for f, name in enumerate(FRAMES):
        pose = res["frames"][:, :, f].reshape(-1, 7)
        vel = res["frame_velocities"][:, :, f].reshape(-1, 6)
        assert np.all(pose[:, 3] >= 0)
        np.testing.assert_allclose(np.linalg.norm(pose[:, 3:], axis=1), 1, atol=1e-6)
        fk = panda.fk(q, name)
        np.testing.assert_allclose(pose[:, :3], fk["position"], atol=tol)
        sign = np.sign(np.sum(pose[:, 3:] * fk["quaternion"], axis=1))[:, None]
        np.testing.assert_allclose(pose[:, 3:], sign * fk["quaternion"], atol=tol)
        plus, minus = panda.fk(q + h * v, name), panda.fk(q - h * v, name)
        p_dot = (plus["position"] - minus["position"]) / (2 * h)
        for b in range(q.shape[0]):
            Rb = rotation(pose[b, 3:])
            W = rotation(plus["quaternion"][b]) @ rotation(minus["quaternion"][b]).T
            w_world = np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / (4 * h)
            scale = 1 + np.linalg.norm(vel[b])
            np.testing.assert_allclose(Rb @ vel[b, 3:], p_dot[b], atol=(tol + 1e-7) * scale)
            np.testing.assert_allclose(Rb @ vel[b, :3], w_world, atol=(tol + 1e-7) * scale)
    # the base frame neither moves nor turns
    np.testing.assert_array_equal(res["frame_velocities"][:, :, 2], 0)


def test_frame_velocities_are_written_in_place(panda):
    B = 4
    q0, v0 = np.zeros((B, 7)), np.full((B, 7), 0.1)
    res = soadyn.rollout(panda, q0, v0, steps=3, frames=["panda_hand"])
    before = res["frame_velocities"]
    address = before.__array_interface__["data"][0]
    before[:] = np.nan
    got = soadyn.rollout(panda, q0, v0, steps=3, frames=["panda_hand"], out=res)
    assert got["frame_velocities"] is before and before.__array_interface__["data"][0] == address
    assert np.all(np.isfinite(before))


def test_a_wrong_frame_velocities_buffer_is_refused(panda):
    B = 2
    q0, v0 = np.zeros((B, 7)), np.zeros((B, 7))
    res = soadyn.rollout(panda, q0, v0, steps=2, frames=["panda_hand"])
    res["frame_velocities"] = np.empty((B, 2, 1, 7))
    with pytest.raises(soadyn.InputError, match="frame_velocities"):
        soadyn.rollout(panda, q0, v0, steps=2, frames=["panda_hand"], out=res)


def test_an_unknown_frame_is_named(panda):
    with pytest.raises(soadyn.InputError, match="has no link or frame 'nowhere'"):
        soadyn.rollout(panda, np.zeros((1, 7)), np.zeros((1, 7)), steps=2, frames=["nowhere"])
