"""Model files from Python: tip and lock, MJCF, pathlib paths, and Model as a
plain Python value (read-only properties, with_gravity, ==, hash, pickling and
multiprocessing), checked against the C++ loaders' documented behaviour."""
import multiprocessing
import os
import pathlib
import pickle
import warnings

import numpy as np
import pytest

import soadyn
from support import MODELS, DATA

FINGERS = os.path.join(DATA, "panda_fingers.urdf")


def states(model, batch=16, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1, 1, (batch, model.nq))
    return q, rng.uniform(-1, 1, (batch, model.nv)), rng.uniform(-5, 5, (batch, model.nv))


def test_tip_welds_the_fingers_of_the_standard_franka_urdf(panda):
    arm = soadyn.Model.from_urdf(FINGERS, tip="panda_hand")
    assert (arm.nq, arm.nv) == (7, 7)
    assert arm.joint_names == panda.joint_names
    q, v, u = states(arm)
    np.testing.assert_allclose(arm.fd(q, v, u), panda.fd(q, v, u), rtol=1e-12, atol=1e-12)
    welded = arm.welded_joints
    assert [w["name"] for w in welded] == ["panda_finger_joint1", "panda_finger_joint2"]
    assert welded[0]["reason"] == "off the chain" and welded[0]["value"] == [0.0]
    assert welded[0]["link"] == "panda_link7" and welded[0]["carried_mass"] == pytest.approx(0.015)
    assert welded[1]["reason"] == "mimic" and welded[1]["leader"] == "panda_finger_joint1"
    assert panda.welded_joints == []


def test_lock_removes_chain_joints(panda):
    reduced = soadyn.Model.from_file(os.path.join(MODELS, "panda.urdf"), lock={"panda_joint4": -1.5})
    assert reduced.nv == 6 and "panda_joint4" not in reduced.joint_names
    # The full model with joint 4 held at -1.5 (zero velocity and acceleration).
    q, v, a = states(reduced, seed=1)
    insert = lambda x, value: np.insert(x, 3, value, axis=1)
    tau = panda.id(insert(q, -1.5), insert(v, 0), insert(a, 0))
    np.testing.assert_allclose(reduced.id(q, v, a), np.delete(tau, 3, axis=1), rtol=1e-12, atol=1e-12)
    # Finger 1 opened by lock; its mimic follows.
    opened = soadyn.Model.from_urdf(FINGERS, tip="panda_hand", lock={"panda_finger_joint1": 0.02})
    assert opened.welded_joints[1]["value"] == [0.02]
    # Multi-coordinate locks take a sequence: the humanoid's spherical shoulder.
    arm = soadyn.Model.from_file(os.path.join(MODELS, "humanoid_arm.json"), lock={"shoulder": (1, 0, 0, 0)})
    assert arm.nv == 12 - 3


def test_paths_may_be_pathlib(panda):
    path = pathlib.Path(MODELS) / "panda.urdf"
    assert soadyn.Model.from_urdf(path) == panda
    assert soadyn.Model.from_file(path) == panda


def test_mjcf_files_load_by_extension_and_match_their_urdf(panda):
    xml = soadyn.Model.from_file(os.path.join(MODELS, "panda.xml"))
    q, v, u = states(xml, seed=2)
    np.testing.assert_allclose(xml.fd(q, v, u), panda.fd(q, v, u), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(xml.mass(q), panda.mass(q), rtol=1e-12, atol=1e-12)
    # Menagerie's file: one warning that lists what soadyn ignores.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        menagerie = soadyn.Model.from_file(pathlib.Path(MODELS) / "menagerie" / "panda_nohand.xml")
    assert menagerie.nv == 7
    assert len(caught) == 1 and issubclass(caught[0].category, UserWarning)
    assert "ignored (no effect on the rigid-body dynamics): 5 material, 59 mesh, 1 light, 59 geom" in str(
        caught[0].message)


def test_read_only_properties(panda):
    np.testing.assert_array_equal(panda.gravity, [0, 0, -9.81])
    with pytest.raises(ValueError):
        panda.gravity[2] = 0  # read-only
    with pytest.raises(AttributeError):
        panda.gravity = np.zeros(3)
    limits = panda.position_limits
    assert limits.shape == (7, 2)
    np.testing.assert_array_equal(limits[3], [-3.0718, -0.0698])
    np.testing.assert_array_equal(panda.effort_limits, [87, 87, 87, 87, 12, 12, 12])
    np.testing.assert_array_equal(panda.velocity_limits[4:], [2.61, 2.61, 2.61])
    np.testing.assert_array_equal(panda.damping, np.full(7, 0.003))
    np.testing.assert_array_equal(panda.armature, np.zeros(7))
    assert panda.link_names == [f"panda_link{i}" for i in range(1, 8)]
    assert panda.joint_types == ["revolute"] * 7
    assert {"panda_link0", "panda_hand", "panda_hand_tcp", "panda_leftfinger"} <= set(panda.frames)
    # fk accepts every frame.
    zero = np.zeros(7)
    for name in panda.frames:
        assert panda.fk(zero, name)["position"].shape == (3,)
    humanoid = soadyn.Model.from_file(os.path.join(MODELS, "humanoid_arm.xml"))
    assert humanoid.joint_types == ["free", "spherical", "revolute", "universal"]
    assert np.isinf(humanoid.position_limits[:7]).all()  # free joint: unbounded
    np.testing.assert_array_equal(humanoid.armature[9], 0.01)


def test_with_gravity_returns_a_new_model(panda):
    moon = panda.with_gravity([0, 0, -1.62])
    np.testing.assert_array_equal(moon.gravity, [0, 0, -1.62])
    np.testing.assert_array_equal(panda.gravity, [0, 0, -9.81])
    q = states(panda, seed=3)[0]
    zero = np.zeros_like(q)
    # Gravity torques scale with g.
    np.testing.assert_allclose(moon.id(q, zero, zero), panda.id(q, zero, zero) * 1.62 / 9.81, rtol=1e-12,
                               atol=1e-12)
    assert moon != panda
    assert panda.with_gravity(panda.gravity) == panda


def test_models_compare_by_value(panda):
    again = soadyn.Model.from_urdf(os.path.join(MODELS, "panda.urdf"))
    assert again == panda and not (again != panda)
    assert hash(again) == hash(panda)
    assert panda != soadyn.Model.from_file(os.path.join(MODELS, "ur5.urdf"))
    assert panda != soadyn.Model.from_file(os.path.join(MODELS, "panda.urdf"), lock={"panda_joint7": 0})
    assert panda != "panda" and panda is not None


@pytest.mark.parametrize("file", ["panda.urdf", "ur5.xml", "humanoid_arm.json", "humanoid_arm.xml",
                                  "spherical_chain.json", "menagerie/panda_nohand.xml"])
def test_pickle_round_trips_exactly(file):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = soadyn.Model.from_file(os.path.join(MODELS, file))
    copy = pickle.loads(pickle.dumps(model))
    assert copy == model
    assert copy.frames == model.frames and copy.welded_joints == model.welded_joints
    q = np.array([model.neutral_configuration] * 4)
    v = np.full((4, model.nv), 0.3)
    np.testing.assert_array_equal(copy.fd(q, v, v), model.fd(q, v, v))


def test_pickled_reduced_models_keep_their_welds():
    arm = soadyn.Model.from_urdf(FINGERS, tip="panda_hand")
    copy = pickle.loads(pickle.dumps(arm))
    assert copy == arm and copy.welded_joints == arm.welded_joints


def _gravity_torque(model):
    return model.id(np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv))


def test_models_cross_process_boundaries(panda):
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        results = pool.map(_gravity_torque, [panda, panda.with_gravity([0, 0, 0])])
    np.testing.assert_array_equal(results[0], _gravity_torque(panda))
    np.testing.assert_array_equal(results[1], np.zeros(7))


def test_unpickling_checks_the_state():
    with pytest.raises(ValueError, match="not a pickled soadyn.Model of this version"):
        soadyn.Model.__new__(soadyn.Model).__setstate__((99,))
