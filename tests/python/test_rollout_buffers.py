"""soadyn.rollout(..., out=res): results written in place into the caller's arrays."""

import numpy as np
import pytest

import soadyn


def test_a_thousand_calls_keep_every_array_and_its_address(panda):
    B, T = 8, 5
    rng = np.random.default_rng(0)
    q0 = rng.uniform(-1, 1, (B, 7))
    v0 = np.zeros((B, 7))
    u = np.zeros((B, T, 7))
    res = soadyn.rollout(panda, q0, v0, controls=u, frames=["panda_hand"])
    keys = ["q", "v", "frames", "frame_velocities", "failure", "failed_step", "limit_violations", "saturated_steps"]
    ids = {k: id(res[k]) for k in keys}
    addresses = {k: res[k].__array_interface__["data"][0] for k in keys}
    for i in range(1000):
        u[:] = 0.01 * (i % 7)
        got = soadyn.rollout(panda, q0, v0, controls=u, frames=["panda_hand"], out=res)
        assert got is res
        if i % 100 == 0:
            for k in keys:
                assert id(res[k]) == ids[k] and res[k].__array_interface__["data"][0] == addresses[k], k
    # the last call's values are those of a fresh call with the same inputs
    fresh = soadyn.rollout(panda, q0, v0, controls=u, frames=["panda_hand"])
    for k in keys:
        np.testing.assert_array_equal(res[k], fresh[k])
    for k in keys:
        assert id(res[k]) == ids[k] and res[k].__array_interface__["data"][0] == addresses[k], k


def test_a_dict_built_to_the_documented_shapes_is_accepted(panda):
    B, T, k = 3, 10, 4
    R = -(-T // k)  # ceil(T / k): every k-th step and the final one
    out = dict(q=np.empty((B, R, 7)), v=np.empty((B, R, 7)),
               failure=np.empty(B, np.int32), failed_step=np.empty(B, np.int32),
               limit_violations=np.empty(B, np.int32), saturated_steps=np.empty(B, np.int32))
    q0 = np.zeros((B, 7))
    got = soadyn.rollout(panda, q0, q0, steps=T, record_every=k, out=out)
    fresh = soadyn.rollout(panda, q0, q0, steps=T, record_every=k)
    assert got is out and list(out["steps"]) == [4, 8, 10]
    np.testing.assert_array_equal(out["q"], fresh["q"])


def test_bad_out_buffers_are_refused_untouched(panda):
    B = 2
    q0 = np.zeros((B, 7))
    good = soadyn.rollout(panda, q0, q0, steps=3)
    before = {k: np.copy(good[k]) for k in ("q", "v")}
    cases = [
        (dict(good, q=np.zeros((B, 2, 7))), r"out\['q'\] has shape \(2, 2, 7\), expected \(2, 3, 7\)"),
        (dict(good, failure=np.zeros(B)), r"out\['failure'\] has dtype float64, expected int32"),
        (dict(good, v=np.zeros((B, 7, 3)).transpose(0, 2, 1)), r"out\['v'\] must be C-contiguous"),
        ({k: good[k] for k in good if k != "saturated_steps"}, r"out has no key 'saturated_steps'"),
        (dict(good, q=[1, 2]), r"out\['q'\] must be a numpy array"),
    ]
    for out, message in cases:
        with pytest.raises(soadyn.InputError, match=message):
            soadyn.rollout(panda, q0 + 0.1, q0, steps=3, out=out)
    frozen = dict(good, q=np.zeros((B, 3, 7)))
    frozen["q"].setflags(write=False)
    with pytest.raises(soadyn.InputError, match=r"out\['q'\] is read-only"):
        soadyn.rollout(panda, q0, q0, steps=3, out=frozen)
    for k, a in before.items():
        np.testing.assert_array_equal(good[k], a)
