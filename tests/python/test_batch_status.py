"""Failed states in the Python batch calls (the error model, docs/robustness.md):
by default soadyn.NumericalError (an ArithmeticError) naming the failed states,
with .states (int64) and .kinds (uint8 Failure codes); with return_status=True
the result and a uint8 status per state instead, the failed rows NaN. Refused
input (non-unit quaternions, non-finite values) is an InputError either way."""
import os

import numpy as np
import pytest

import soadyn
from support import MODELS, BAD


NON_FINITE, TINY_JOINT_INERTIA = 1, 3  # core/status.hpp Failure codes


def panda_batch(panda, batch, seed=0):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-1.5, 1.5, (batch, 7)), rng.uniform(-1, 1, (batch, 7)),
            rng.uniform(-5, 5, (batch, 7)))


def test_every_failed_state_is_named_with_its_kind():
    m = soadyn.Model.from_file(os.path.join(BAD, "massless_tip.urdf"))
    zeros = np.zeros((9, 2))
    with pytest.raises(soadyn.NumericalError) as info:
        m.fd(zeros, zeros, zeros)
    error = info.value
    assert isinstance(error, ArithmeticError)
    assert error.states.dtype == np.int64 and error.kinds.dtype == np.uint8
    np.testing.assert_array_equal(error.states, np.arange(9))
    np.testing.assert_array_equal(error.kinds, np.full(9, TINY_JOINT_INERTIA))
    # the message is the bounded summary: the count and the first five states
    assert str(error).startswith("9 of 9 states failed: state 0: tiny_joint_inertia: joint 'wrist'")
    assert "(and 4 more)" in str(error)


def test_return_status_marks_the_failed_rows_and_keeps_the_others(panda):
    method = "aba"
    q, v, tau = panda_batch(panda, 40, seed=1)
    good = panda.fd(q, v, tau, method=method)
    # β̇ ≥ 1e308 / D(k) of the hand's joint (D < 1) overflows: computed, but not a number
    tau[[3, 17, 39]] = 1e308
    qdd, status = panda.fd(q, v, tau, method=method, return_status=True)
    assert status.dtype == np.uint8 and status.shape == (40,)
    expected = np.zeros(40, dtype=np.uint8)
    expected[[3, 17, 39]] = NON_FINITE
    np.testing.assert_array_equal(status, expected)
    assert np.isnan(qdd[[3, 17, 39]]).all()
    ok = status == 0
    np.testing.assert_array_equal(qdd[ok], good[ok])
    with pytest.raises(soadyn.NumericalError) as info:
        panda.fd(q, v, tau, method=method)
    np.testing.assert_array_equal(info.value.states, [3, 17, 39])


@pytest.mark.parametrize("method", ["cholesky", "innovations", "minv"])
def test_return_status_of_a_healthy_batch_is_all_ok(panda, method):
    q, v, tau = panda_batch(panda, 20, seed=3)
    qdd, status = panda.fd(q, v, tau, method=method, return_status=True)
    np.testing.assert_array_equal(status, np.zeros(20, dtype=np.uint8))
    np.testing.assert_allclose(qdd, panda.fd(q, v, tau), rtol=1e-9, atol=1e-9)


def test_return_status_of_one_state_and_of_id_and_mass(panda):
    q, v, tau = panda_batch(panda, 5, seed=2)
    qdd, status = panda.fd(q[0], v[0], tau[0], return_status=True)
    assert qdd.shape == (7,) and status.shape == () and status == 0
    tau_out, status = panda.id(q, v, qdd[None, :].repeat(5, 0), return_status=True)
    np.testing.assert_array_equal(status, np.zeros(5, dtype=np.uint8))
    mass, status = panda.mass(q, return_status=True)
    assert mass.shape == (5, 7, 7)
    np.testing.assert_array_equal(status, np.zeros(5, dtype=np.uint8))
    np.testing.assert_allclose(panda.fd(q, v, tau_out), qdd[None, :].repeat(5, 0), rtol=1e-9, atol=1e-9)


def test_non_unit_quaternions_are_refused_like_the_cli():
    m = soadyn.Model.from_file(os.path.join(MODELS, "spherical_chain.json"))
    q = np.tile(m.neutral_configuration, (3, 1))
    zeros = np.zeros((3, m.nv))
    for norm in (0.5, 0.0, 1 + 2e-6):
        bad = q.copy()
        bad[1, :4] *= norm
        for call in (lambda: m.fd(bad, zeros, zeros), lambda: m.id(bad, zeros, zeros),
                     lambda: m.mass(bad), lambda: m.fd(bad, zeros, zeros, return_status=True)):
            with pytest.raises(soadyn.InputError, match=r"state 1: the quaternion \(w, x, y, z\) of joint"):
                call()
    ok = q.copy()
    ok[1, :4] *= 1 + 5e-7  # within the 1e-6 rule
    assert np.isfinite(m.fd(ok, zeros, zeros)).all()


CG_NOT_CONVERGED = 5  # core/status.hpp


def test_every_cli_method_works_in_python_auto_included(panda):
    q, v, tau = panda_batch(panda, 8)
    reference = panda.fd(q, v, tau, method="aba")
    for method in ("aba", "cholesky", "cholesky-direct", "cholesky-symmetric", "cg", "pcg",
                   "innovations", "minv", "auto"):
        qdd = panda.fd(q, v, tau, method=method)
        # every method agrees with the AB algorithm to cond(M)·eps; CG and PCG
        # to their default relative residual of 1e4·eps times cond(M)
        np.testing.assert_allclose(qdd, reference, rtol=1e-6, atol=1e-8, err_msg=method)


def test_cg_short_of_its_tolerance_is_cg_not_converged(panda):
    q, v, tau = panda_batch(panda, 4)
    with pytest.raises(soadyn.NumericalError) as e:
        panda.fd(q, v, tau, method="cg", tol=1e-14, max_iter=1)
    assert list(e.value.kinds) == [CG_NOT_CONVERGED] * 4
    qdd, status = panda.fd(q, v, tau, method="cg", tol=1e-14, max_iter=1, return_status=True)
    assert list(status) == [CG_NOT_CONVERGED] * 4 and np.isnan(qdd).all()
    # the defaults converge on the Panda
    panda.fd(q, v, tau, method="cg")


@pytest.mark.parametrize("kwargs, message", [
    (dict(tol=-1.0), "tol must be finite and non-negative"),
    (dict(tol=float("nan")), "tol must be finite and non-negative"),
    (dict(max_iter=-3), "max_iter must be non-negative"),
])
def test_bad_cg_options_are_input_errors(panda, kwargs, message):
    q, v, tau = panda_batch(panda, 2)
    with pytest.raises(soadyn.InputError, match=message):
        panda.fd(q, v, tau, method="cg", **kwargs)
