"""Model.fd_derivatives and Model.id_derivatives: shapes and dtypes like fd / id,
agreement with fd, id and mass, with the identities of docs/derivatives.md and
with finite differences; bad input and failed states as for fd."""
import os

import numpy as np
import pytest

import soadyn
from support import MODELS, BAD, random_states


def central_difference(f, x, h=1e-6):
    """d f / d x for f: (B, n) -> (B, m), as (B, m, n); error ~ h² |f'''| + ε |f| / h ≈ 1e-10 here."""
    columns = []
    for c in range(x.shape[1]):
        xp, xm = x.copy(), x.copy()
        xp[:, c] += h
        xm[:, c] -= h
        columns.append((f(xp) - f(xm)) / (2 * h))
    return np.stack(columns, axis=-1)


def test_fd_derivatives_shapes_dtypes_and_values(panda):
    q, v, tau = random_states(panda, 12)
    d = panda.fd_derivatives(q, v, tau)
    assert set(d) == {"dqdd_dq", "dqdd_dv", "dqdd_dtau", "qdd"}
    for key in ("dqdd_dq", "dqdd_dv", "dqdd_dtau"):
        assert d[key].shape == (12, 7, 7) and d[key].dtype == np.float64 and d[key].flags.c_contiguous
    assert d["qdd"].shape == (12, 7)
    np.testing.assert_allclose(d["qdd"], panda.fd(q, v, tau), rtol=1e-12, atol=1e-12)
    # ∂qdd/∂tau = M⁻¹
    np.testing.assert_allclose(d["dqdd_dtau"] @ panda.mass(q), np.broadcast_to(np.eye(7), (12, 7, 7)),
                               rtol=0, atol=1e-10)
    # Central differences of the batched fd (the Panda's joints are revolute: the tangent space is q).
    np.testing.assert_allclose(d["dqdd_dq"], central_difference(lambda x: panda.fd(x, v, tau), q),
                               rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(d["dqdd_dv"], central_difference(lambda x: panda.fd(q, x, tau), v),
                               rtol=1e-6, atol=1e-6)


def test_id_derivatives_agree_with_id_mass_and_fd_derivatives(panda):
    q, v, qdd = random_states(panda, 9, seed=1)
    d = panda.id_derivatives(q, v, qdd)
    assert set(d) == {"dtau_dq", "dtau_dv", "dtau_dqdd", "tau"}
    np.testing.assert_allclose(d["tau"], panda.id(q, v, qdd), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(d["dtau_dqdd"], panda.mass(q), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(d["dtau_dq"], central_difference(lambda x: panda.id(x, v, qdd), q),
                               rtol=1e-6, atol=1e-6)
    # ∂qdd/∂x = −M⁻¹ ∂tau/∂x at tau = id(q, v, qdd)
    f = panda.fd_derivatives(q, v, d["tau"])
    np.testing.assert_allclose(f["dqdd_dq"], -np.linalg.solve(d["dtau_dqdd"], d["dtau_dq"]), rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(f["dqdd_dv"], -np.linalg.solve(d["dtau_dqdd"], d["dtau_dv"]), rtol=1e-8, atol=1e-8)


def test_one_state_and_thread_counts(panda):
    q, v, tau = random_states(panda, 37, seed=2)
    batch = panda.fd_derivatives(q, v, tau)
    two = panda.fd_derivatives(q, v, tau, threads=2)
    single = panda.fd_derivatives(q[5], v[5], tau[5])
    for key in batch:
        np.testing.assert_array_equal(two[key], batch[key])
        np.testing.assert_array_equal(single[key], batch[key][5])
    assert single["dqdd_dq"].shape == (7, 7) and single["qdd"].shape == (7,)
    ids = panda.id_derivatives(q[5], v[5], tau[5])
    assert ids["dtau_dv"].shape == (7, 7) and ids["tau"].shape == (7,)


def test_repeated_and_concurrent_calls_on_one_model_give_the_same_bits(panda):
    """The model keeps the calls' scratch between calls and shares it between
    threads (the GIL is released): a later call, other batch sizes and thread
    counts in between, and calls from several Python threads at once all give
    the bits of the first call."""
    from concurrent.futures import ThreadPoolExecutor
    q, v, tau = random_states(panda, 150)
    first = panda.fd_derivatives(q, v, tau)
    first_id = panda.id_derivatives(q, v, first["qdd"])
    for n, threads in ((7, 2), (150, 2), (1, 1), (64, 1)):
        panda.fd_derivatives(q[:n], v[:n], tau[:n], threads=threads)

    def call(threads):
        return (panda.fd_derivatives(q, v, tau, threads=threads),
                panda.id_derivatives(q, v, first["qdd"], threads=threads))

    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(call, [1, 2, 1, 2, 2, 1, 2, 1]))
    for fd, id_ in results:
        for key in first:
            assert np.array_equal(fd[key], first[key]), key
        for key in first_id:
            assert np.array_equal(id_[key], first_id[key]), key


def test_quaternion_joints_have_nv_tangent_columns():
    # A free base and a ball shoulder: nq = nv + 2, the derivatives still nv × nv.
    model = soadyn.Model.from_file(os.path.join(MODELS, "humanoid_arm.json"))
    assert model.nq == model.nv + 2
    q = np.tile(model.neutral_configuration, (3, 1))
    v = np.random.default_rng(3).uniform(-1, 1, (3, model.nv))
    d = model.fd_derivatives(q, v, np.zeros((3, model.nv)))
    assert d["dqdd_dq"].shape == (3, model.nv, model.nv)
    ids = model.id_derivatives(q, v, d["qdd"])
    np.testing.assert_allclose(d["dqdd_dq"], -np.linalg.solve(ids["dtau_dqdd"], ids["dtau_dq"]), rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("call, message", [
    (lambda m: m.fd_derivatives(np.zeros(6), np.zeros(7), np.zeros(7)), r"q has shape \(6,\), expected \(B, 7\) or \(7,\)"),
    (lambda m: m.fd_derivatives(np.zeros((2, 7)), np.zeros((3, 7)), np.zeros((2, 7))), r"q, v and tau have different batch sizes"),
    (lambda m: m.id_derivatives(np.zeros(7), np.zeros(7), np.zeros((1, 8))), r"qdd has shape \(1, 8\), expected \(B, 7\) or \(7,\)"),
    (lambda m: m.id_derivatives(np.zeros(7), np.zeros(7), np.zeros(7), threads=0), r"threads must be at least 1, got 0"),
])
def test_bad_shapes_name_the_argument(panda, call, message):
    with pytest.raises(soadyn.InputError, match=message):
        call(panda)


@pytest.mark.parametrize("method", ["fd_derivatives", "id_derivatives"])
def test_non_finite_states_are_refused_with_their_index(panda, method):
    q, v, u = random_states(panda, 5)
    v[3, 2] = np.nan
    with pytest.raises(soadyn.InputError, match=r"state 3: v\[2\] is not a finite number"):
        getattr(panda, method)(q, v, u)


def test_non_unit_quaternions_are_refused_with_the_state():
    model = soadyn.Model.from_file(os.path.join(MODELS, "spherical_chain.json"))
    q = np.tile(model.neutral_configuration, (4, 1))
    q[2, 4:8] = [0.9, 0, 0, 0]
    with pytest.raises(soadyn.InputError, match=r"state 2: the quaternion \(w, x, y, z\) of joint 'ball2'"):
        model.fd_derivatives(q, np.zeros((4, model.nv)), np.zeros((4, model.nv)))


def test_a_singular_joint_inertia_raises_numerical_error_naming_the_joint():
    model = soadyn.Model.from_file(os.path.join(BAD, "massless_tip.urdf"))
    with pytest.raises(soadyn.NumericalError, match=r"2 of 2 states failed: state 0: tiny_joint_inertia: joint 'wrist'"):
        model.fd_derivatives(np.zeros((2, 2)), np.zeros((2, 2)), np.zeros((2, 2)))
