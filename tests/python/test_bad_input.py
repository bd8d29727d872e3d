"""Bad input to the Python bindings: every error is a ValueError (InputError,
ModelError) or TypeError naming the argument and, for arrays, the shape that
was given and the one expected; nothing returns garbage (docs/robustness.md)."""
import os

import numpy as np
import pytest

import soadyn
from support import MODELS, BAD


@pytest.fixture(scope="module")
def floating():
    return soadyn.Model.from_file(os.path.join(BAD, "floating.urdf"))  # nq = 7, nv = 6


def zeros(*shape):
    return np.zeros(shape)


@pytest.mark.parametrize("call, message", [
    (lambda m: m.fd(zeros(6), zeros(7), zeros(7)), r"q has shape \(6,\), expected \(B, 7\) or \(7,\)"),
    (lambda m: m.fd(zeros(2, 7), zeros(2, 6), zeros(2, 7)), r"v has shape \(2, 6\), expected \(B, 7\) or \(7,\)"),
    (lambda m: m.fd(zeros(7), zeros(7), zeros(1, 1, 7)), r"tau has shape \(1, 1, 7\), expected \(B, 7\) or \(7,\)"),
    (lambda m: m.fd(zeros(2, 7), zeros(3, 7), zeros(2, 7)), r"q, v and tau have different batch sizes"),
    (lambda m: m.id(zeros(7), zeros(7), zeros(8)), r"qdd has shape \(8,\), expected \(B, 7\) or \(7,\)"),
    (lambda m: m.mass(zeros(0)), r"q has shape \(0,\), expected \(B, 7\) or \(7,\)"),
    (lambda m: m.fk(zeros(7), "no_such_link"), r"model 'panda' has no link or frame 'no_such_link'"),
    (lambda m: m.fd(zeros(7), zeros(7), zeros(7), method="magic"), r"magic"),
    (lambda m: m.fd(zeros(7), zeros(7), zeros(7), threads=0), r"threads must be at least 1, got 0"),
])
def test_shape_and_argument_errors(panda, call, message):
    with pytest.raises(ValueError, match=message):
        call(panda)


@pytest.mark.parametrize("name, bad", [("q", np.nan), ("v", np.inf), ("tau", -np.inf)])
def test_non_finite_inputs_name_the_argument_and_state(panda, name, bad):
    args = {"q": zeros(3, 7), "v": zeros(3, 7), "tau": zeros(3, 7)}
    args[name][2, 4] = bad
    with pytest.raises(ValueError, match=rf"state 2: {name}\[4\] is not a finite number"):
        panda.fd(**args)


def test_dtypes_are_converted_or_refused(panda):
    # Integers and float32 convert exactly to float64 and give the float64 result.
    q = np.arange(7) % 2
    np.testing.assert_array_equal(panda.mass(q), panda.mass(q.astype(np.float64)))
    np.testing.assert_array_equal(panda.mass(q.astype(np.float32)), panda.mass(q.astype(np.float64)))
    # Strings and objects are not numbers.
    with pytest.raises((TypeError, ValueError)):
        panda.mass(np.array(["a"] * 7))
    with pytest.raises((TypeError, ValueError)):
        panda.mass([None] * 7)


def test_massless_tip_names_the_joint():
    m = soadyn.Model.from_file(os.path.join(BAD, "massless_tip.urdf"))
    with pytest.raises(ArithmeticError,
                       match=r"state 0: tiny_joint_inertia: joint 'wrist' \(link 'tip'\): joint inertia D\(k\)"):
        m.fd(zeros(2), zeros(2), zeros(2))


@pytest.mark.parametrize("file, message", [
    ("negative_mass.urdf", r"negative_mass.urdf:5: link 'a': negative mass -1"),
    ("malformed.json", r"malformed.json:8: malformed JSON"),
    ("no_such_file.urdf", r"no_such_file.urdf: cannot open the file"),
])
def test_model_errors(file, message):
    with pytest.raises(ValueError, match=message):
        soadyn.Model.from_file(os.path.join(BAD, file))


def test_rollout_errors(panda, floating):
    q, v = zeros(2, 7), zeros(2, 7)
    cases = [
        (dict(q0=zeros(2, 6), v0=v, steps=3), r"q0 has shape \(2, 6\), expected \(B, 7\) or \(7,\)"),
        (dict(q0=q, v0=zeros(3, 7), steps=3), r"q0 and v0 have different batch sizes"),
        (dict(q0=zeros(0, 7), v0=zeros(0, 7), steps=3), r"batch size must be at least 1, got 0"),
        (dict(q0=q, v0=v, steps=0), r"steps = 0 is outside the accepted range 1\.\.1000000000"),
        (dict(q0=q, v0=v, steps=3, dt=0.0), r"dt must be a positive finite number"),
        (dict(q0=q, v0=v, steps=3, dt=-1e-3), r"dt must be a positive finite number"),
        (dict(q0=q, v0=v, steps=3, dt=float("nan")), r"dt must be a positive finite number"),
        (dict(q0=q, v0=v), r"give steps="),
        (dict(q0=q, v0=v, controls=zeros(2, 3, 6)), r"controls must have shape \(B, T, nv\) = \(2, T, 7\)"),
        (dict(q0=q, v0=v, controls=zeros(3, 7)), r"controls must have shape \(B, T, nv\) = \(2, T, 7\)"),
        (dict(q0=q, v0=v, controls=zeros(2, 3, 7), steps=4), r"steps = 4 disagrees with controls' T = 3"),
        (dict(q0=q, v0=v, steps=3, integrator="leapfrog"), r"leapfrog"),
        (dict(q0=q, v0=v, steps=3, precision="f16"), r"precision must be 'f64' or 'f32', got 'f16'"),
        (dict(q0=q, v0=v, steps=3, frames=["nowhere"]), r"has no link or frame 'nowhere'"),
        (dict(q0=q, v0=v, steps=3, pd=dict(kp=zeros(7), kd=zeros(7))), r"pd needs the key 'q_ref' when it has kp"),
        (dict(q0=q, v0=v, steps=3, pd=dict(q_ref=zeros(7), kp=zeros(6), kd=zeros(7))),
         r"pd\['kp'\] has shape \(6,\), expected \(nv,\) = \(7,\), \(B, nv\) = \(2, 7\)"),
    ]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            soadyn.rollout(panda, **kwargs)
    q0 = q.copy()
    q0[1, 3] = np.nan
    with pytest.raises(ValueError, match=r"q0\[1, 3\] is not finite"):
        soadyn.rollout(panda, q0=q0, v0=v, steps=3)
    u = zeros(2, 3, 7)
    u[1, 2, 5] = np.inf
    with pytest.raises(ValueError, match=r"controls\[1, 2, 5\] is not finite"):
        soadyn.rollout(panda, q0=q, v0=v, controls=u)


def test_rollout_rejects_non_unit_quaternions_beyond_1e_6(floating):
    q0 = np.tile([0, 0, 0, 1, 0, 0, 0], (2, 1)).astype(float)
    v0 = zeros(2, 6)
    q0[1, 3] = 1 + 2e-6
    with pytest.raises(ValueError, match=r"q0\[1\]: the quaternion \(w, x, y, z\) of joint 'free' \(q3..q6\) has norm 1.000002"):
        soadyn.rollout(floating, q0=q0, v0=v0, steps=2)
    q0[1, 3] = 1 + 5e-7  # within the tolerance
    r = soadyn.rollout(floating, q0=q0, v0=v0, steps=2)
    assert r["q"].shape == (2, 2, 7)


# Model files: tip and lock (InputError, the CLI's usage errors), hostile numbers and
# MJCF errors (ModelError, naming file and line), paths and gravity.
FINGERS = os.path.join(os.path.dirname(__file__), "..", "data", "panda_fingers.urdf")


@pytest.mark.parametrize("kwargs, message", [
    (dict(), r"panda_fingers.urdf:195: the chain branches at link 'panda_hand'.*--tip LINK.*'panda_leftfinger'"),
    (dict(tip="panda_leftfinger"), r"joint 'panda_finger_joint2' follows 'panda_finger_joint1' \(<mimic>\), which moves on the chain"),
])
def test_branched_and_coupled_models_are_model_errors(kwargs, message):
    with pytest.raises(soadyn.ModelError, match=message):
        soadyn.Model.from_urdf(FINGERS, **kwargs)


@pytest.mark.parametrize("kwargs, message", [
    (dict(tip="panda_thumb"), r"tip link 'panda_thumb' is not a link of the model \(its links: 'panda_link0'"),
    (dict(tip=3), r"tip must be a link name \(str\), got int"),
    (dict(tip="panda_hand", lock={"panda_joint9": 0}), r"cannot lock joint 'panda_joint9': the model has no such joint"),
    (dict(tip="panda_hand", lock={"panda_joint4": 0}), r"the lock value of joint 'panda_joint4' \(revolute\), 0, is outside its limits \[-3.0718, -0.0698\]"),
    (dict(tip="panda_hand", lock={"panda_joint4": (-1, 0)}), r"needs 1 number, got 2"),
    (dict(tip="panda_hand", lock={"panda_joint4": "x"}), r"lock\['panda_joint4'\] must be a number or a sequence of numbers"),
    (dict(tip="panda_hand", lock={"panda_joint4": float("nan")}), r"is not finite"),
    (dict(tip="panda_hand", lock={"panda_finger_joint2": 0.01}), r"lock 'panda_finger_joint1' instead"),
    (dict(tip="panda_hand", lock=[("panda_joint1", 0)]), r"lock must be a dict \{joint name: value\}, got list"),
    (dict(tip="panda_hand", lock={f"panda_joint{i}": (-1 if i == 4 else 0) for i in range(1, 8)}),
     r"every joint of the chain is locked or welded: nothing would move"),
])
def test_bad_tips_and_locks_are_input_errors(kwargs, message):
    with pytest.raises(soadyn.InputError, match=message):
        soadyn.Model.from_urdf(FINGERS, **kwargs)


@pytest.mark.parametrize("file, message", [
    ("huge_mass.urdf", r"huge_mass.urdf:6: link 'a': mass 1e\+308 kg is outside the accepted range \(0, or 1e-50 to 1e50 kg"),
    ("subnormal_mass.urdf", r"subnormal_mass.urdf:6: link 'a': mass 1e-310 kg is outside the accepted range"),
    ("negative_effort.urdf", r"negative_effort.urdf:17: joint 'j1': negative effort limit '-10'"),
    ("negative_velocity.urdf", r"negative_velocity.urdf:17: joint 'j1': negative velocity limit '-2'"),
    ("not_positive_definite.xml", r"not_positive_definite.xml:6: <inertial>: fullinertia of body 'a' is not positive definite"),
    ("no_inertial.xml", r"no_inertial.xml:4: <body name=\"a\">: body 'a' has no <inertial>: soadyn does not compute inertia from geoms"),
    ("unknown_joint_type.xml", r"unknown_joint_type.xml:5: <joint name=\"j1\">: unknown joint type 'screw' \(expected hinge, slide, ball or free\)"),
    ("not_a_number.xml", r"not_a_number.xml:6: <inertial>: mass=\"heavy\": not a number"),
])
def test_hostile_numbers_and_bad_mjcf_are_model_errors(file, message):
    with pytest.raises(soadyn.ModelError, match=message):
        soadyn.Model.from_file(os.path.join(BAD, file))


def test_an_overflowing_axis_is_normalised():
    m = soadyn.Model.from_file(os.path.join(os.path.dirname(__file__), "..", "data", "overflow_axis.urdf"))
    # The rod's inertia about (1, 1, 0)/sqrt(2) through the joint: 0.01 + 1 * 0.2^2.
    np.testing.assert_allclose(m.mass(zeros(1)), [[0.05]], rtol=1e-12)


def test_paths_with_nul_bytes_are_refused():
    with pytest.raises(soadyn.InputError, match=r"the path '.*panda.urdf\\x00/../x.urdf' contains a NUL byte"):
        soadyn.Model.from_file(os.path.join(MODELS, "panda.urdf") + "\0/../x.urdf")
    with pytest.raises(TypeError):
        soadyn.Model.from_file(3)


def test_bad_gravity(panda):
    with pytest.raises(ValueError, match=r"gravity: component is not a finite number"):
        panda.with_gravity([0, 0, np.nan])
    with pytest.raises(ValueError, match=r"gravity: component 1e\+300 m/s\^2 is outside the accepted range"):
        panda.with_gravity([0, 0, 1e300])
    with pytest.raises(ValueError, match=r"gravity must have shape \(3,\)"):
        panda.with_gravity([0, 0])
