"""Sizes and counts in the Python bindings (docs/python.md, "Limits"): batch
sizes are never truncated to int (a (2^32 + 2, 7) array is 2^32 + 2 states,
never 2), arrays that cannot fit in memory are refused before they are
allocated or copied, and threads=, steps= and the batch of the calls whose
core counts in int are range-checked with an InputError naming the limit.

No test allocates the huge arrays: a zero-stride view or a memory map of a
sparse file stands for them, and every call below must be refused before it
reads or writes a single row."""
import os

import numpy as np
import pytest
from numpy.lib.stride_tricks import as_strided

import soadyn

HUGE = 2**32 + 2  # rows: int(HUGE) wraps to 2
HUGE_BYTES = HUGE * 7 * 8  # 240 GB as float64

needs_less_memory = pytest.mark.skipif(
    os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") >= HUGE_BYTES,
    reason="the machine could hold the 240 GB array")


@pytest.fixture
def huge_contiguous(tmp_path):
    """A C-contiguous (2^32 + 2, 7) float64 array that the bindings read in place: a memory map
    of a sparse file (no disk or memory is used unless it is read)."""
    path = tmp_path / "huge.f64"
    try:
        with open(path, "wb") as f:
            f.truncate(HUGE_BYTES)
        a = np.memmap(path, dtype=np.float64, mode="r", shape=(HUGE, 7))
    except (OSError, ValueError) as e:  # no sparse files of 240 GB here, or a small ulimit -v
        pytest.skip(f"cannot map a sparse 240 GB file: {e}")
    assert a.flags.c_contiguous and a.shape == (HUGE, 7)
    yield a
    del a


@needs_less_memory
@pytest.mark.parametrize("call", [
    lambda m, x: m.fd(x, x, x),
    lambda m, x: m.id(x, x, x),
    lambda m, x: m.mass(x),
    lambda m, x: m.fk(x, "panda_hand"),
    lambda m, x: m.step(x, x, x, 1e-3),
    lambda m, x: m.fd_derivatives(x, x, x),
    lambda m, x: soadyn.rollout(m, x, x, steps=1),
])
def test_a_copy_that_cannot_fit_is_refused_before_it_is_made(panda, call):
    # Not C-contiguous, so it must be copied to C-ordered float64: 240 GB. pybind11 alone
    # turned numpy's MemoryError into "incompatible function arguments".
    x = as_strided(np.zeros(7), shape=(HUGE, 7), strides=(0, 8))
    with pytest.raises(soadyn.InputError,
                       match=r"converting an array to C-ordered float64: the copy of shape "
                             r"\(4294967298, 7\) needs 241 GB, more than the .* GB of physical memory"):
        call(panda, x)


@needs_less_memory
@pytest.mark.parametrize("call, message", [
    (lambda m, x: m.fd(x, x, x), r"the result of shape \(4294967298, 7\) needs 241 GB"),
    # auto reads every state's configuration to choose: the result is refused before that
    (lambda m, x: m.fd(x, x, x, method="auto"), r"the result of shape \(4294967298, 7\) needs 241 GB"),
    (lambda m, x: m.id(x, x, x), r"the result of shape \(4294967298, 7\) needs 241 GB"),
    (lambda m, x: m.mass(x), r"the result of shape \(4294967298, 7, 7\) needs 1.68 TB"),
    (lambda m, x: m.fk(x, "panda_hand"), r"the result of shape \(4294967298, 3\) needs 103 GB"),
])
def test_huge_batches_are_counted_in_full(panda, huge_contiguous, call, message):
    # Read in place (no copy): the batch is 2^32 + 2 states, and the result that cannot fit is
    # refused before it is allocated — never a result of 2 rows.
    with pytest.raises(soadyn.InputError, match=message + r", more than the .* GB of physical memory"):
        call(panda, huge_contiguous)


@pytest.mark.parametrize("call, names", [
    (lambda m, x: soadyn.rollout(m, x, x, steps=1), "q0 and v0"),
    (lambda m, x: m.step(x, x, x, 1e-3), "q, v and tau"),
    (lambda m, x: m.fd_derivatives(x, x, x), "q, v and tau"),
    (lambda m, x: m.id_derivatives(x, x, x), "q, v and qdd"),
])
def test_int_counted_calls_refuse_more_than_2_31_states(panda, huge_contiguous, call, names):
    with pytest.raises(soadyn.InputError,
                       match=names + r" hold 4294967298 states, more than the limit of 2147483647 "
                                     r"\(2\^31 - 1\) of this call"):
        call(panda, huge_contiguous)


def test_a_zero_stride_view_is_converted_exactly(panda):
    # The conversion path of to_array (a copy) gives the rows of the array it copies.
    rng = np.random.default_rng(7)
    q, v, tau = rng.standard_normal((3, 7))
    view = lambda row: as_strided(row, shape=(5, 7), strides=(0, 8))
    tile = lambda row: np.tile(row, (5, 1))
    np.testing.assert_array_equal(panda.fd(view(q), view(v), view(tau)), panda.fd(tile(q), tile(v), tile(tau)))


def test_failed_conversions_say_why(panda):
    with pytest.raises(ValueError, match=r"could not convert string to float"):
        panda.mass(np.array(["a"] * 7))


@pytest.mark.parametrize("threads, message", [
    (0, r"threads must be at least 1, got 0"),
    (-3, r"threads must be at least 1, got -3"),
    (1025, r"threads must be at most 1024, got 1025"),
    (10**7, r"threads must be at most 1024, got 10000000"),
])
def test_threads_outside_1_to_1024_are_input_errors(panda, threads, message):
    z = np.zeros((2, 7))
    for call in (lambda: panda.fd(z, z, z, threads=threads), lambda: panda.id(z, z, z, threads=threads),
                 lambda: panda.mass(z, threads=threads), lambda: panda.step(z, z, z, 1e-3, threads=threads),
                 lambda: panda.fd_derivatives(z, z, z, threads=threads),
                 lambda: soadyn.rollout(panda, z, z, steps=1, threads=threads)):
        with pytest.raises(soadyn.InputError, match=message):
            call()


def test_threads_must_be_integers(panda):
    z = np.zeros((2, 7))
    for bad in (2.0, "2", None):
        with pytest.raises(TypeError):
            panda.fd(z, z, z, threads=bad)
    # A value beyond int is refused by pybind11's int conversion (a TypeError), never wrapped.
    with pytest.raises(TypeError):
        panda.fd(z, z, z, threads=2**32 + 2)
    np.testing.assert_array_equal(panda.fd(z, z, z, threads=np.int64(2)), panda.fd(z, z, z))


def test_the_largest_thread_count_is_accepted(panda):
    rng = np.random.default_rng(3)
    q, v, tau = rng.standard_normal((3, 4, 7))
    np.testing.assert_array_equal(panda.fd(q, v, tau, threads=1024), panda.fd(q, v, tau, threads=1))


@pytest.mark.parametrize("steps", [2**31, 2**32 + 1, 2**64 + 5, 10**9 + 1, -1])
def test_steps_outside_1_to_1e9_are_input_errors(panda, steps):
    z = np.zeros((2, 7))
    with pytest.raises(soadyn.InputError, match=rf"steps = {steps} is outside the accepted range 1\.\.1000000000"):
        soadyn.rollout(panda, z, z, steps=steps)


def test_steps_must_be_integers(panda):
    z = np.zeros((2, 7))
    with pytest.raises(TypeError, match=r"steps must be an integer, got float"):
        soadyn.rollout(panda, z, z, steps=3.0)
    np.testing.assert_array_equal(soadyn.rollout(panda, z, z, steps=np.int32(3))["q"],
                                  soadyn.rollout(panda, z, z, steps=3)["q"])


def test_recorded_results_that_cannot_fit_are_refused_before_stepping(panda):
    # 10^9 steps of 64 states recorded every step: q alone would be 3.6 TB.
    z = np.zeros((64, 7))
    with pytest.raises(soadyn.InputError,
                       match=r"the result 'q' of shape \(64, 1000000000, 7\) needs 3.58 TB, more than"):
        soadyn.rollout(panda, z, z, steps=10**9, record_every=1)


def test_names_echoed_in_errors_are_escaped_and_bounded(panda):
    # A newline, an ANSI escape and 10^5 bytes: the message stays one line, without the escape
    # character, and bounded (core/text.hpp quote: at most 256 bytes of the name).
    hostile = "hand\n\x1b[31msoadyn: error: forged" + "x" * 100_000
    z = np.zeros((2, 7))
    for call in (lambda: panda.fk(z, hostile), lambda: soadyn.rollout(panda, z, z, steps=1, frames=[hostile]),
                 lambda: soadyn.rollout(panda, z, z, steps=1, precision=hostile),
                 lambda: soadyn.rollout(panda, z, z, steps=1, pd={hostile: 0})):
        with pytest.raises(soadyn.InputError) as error:
            call()
        message = str(error.value)
        assert "\n" not in message and "\x1b" not in message and len(message) < 600, message
        assert r"hand\n" in message


def test_rollout_derivatives_that_cannot_fit_are_refused_before_stepping(panda):
    # A of (4096, 10^6, 14, 14) doubles is 6.4 TB; refused before the 10^6 steps run.
    z = np.zeros((4096, 7))
    with pytest.raises(soadyn.InputError, match=r"the result 'A' of shape \(4096, 1000000, 14, 14\) needs 6.42 TB"):
        soadyn.rollout(panda, z, z, steps=10**6, record_every=1, derivatives=True)
