"""The compiled fitness kernel equals the numpy reference r2opt.evaluate_strings to round-off."""

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import r2opt
from r2opt import kernel as K
from r2opt._kernel_source import GENERATED, kernel_source, module_path
from r2opt.kernel_ops import sincos

ARM = r2opt.Arm()
QS = r2opt.inverse(ARM, np.array([-1.0, -0.2]))
QG = r2opt.inverse(ARM, np.array([1.4, 1.4]))
PARTS = ("f", "f_mc", "qd", "qdd", "pd", "pdd", "f_ot", "T", "E_a")


def _strings(n_strings, m=7, seed=0, spread=np.pi):
    rng = np.random.default_rng(seed)
    x = np.empty((n_strings, 1 + 2 * m))
    x[:, 0] = rng.uniform(0.05, 1.6, n_strings)
    x[:, 1:] = rng.uniform(-spread, spread, (n_strings, 2 * m))
    return x


@numba.njit
def _sincos_many(x):
    s, c = np.empty_like(x), np.empty_like(x)
    for i in range(x.size):
        s[i], c[i] = sincos(x[i])
    return s, c


def test_sincos_matches_libm_to_round_off():
    x = np.concatenate([np.linspace(-30.0, 30.0, 200_001), [0.0, np.pi, -np.pi, np.pi / 2, 1e-300]])
    s, c = _sincos_many(x)
    assert np.max(np.abs(s - np.sin(x))) <= 2.3e-16
    assert np.max(np.abs(c - np.cos(x))) <= 2.3e-16


def _close(a, b, name):
    scale = np.maximum(np.abs(a), 1.0)
    err = np.max(np.abs(a - b) / scale)
    assert err < 1e-12, f"{name}: max scaled error {err:.2e}"


@pytest.mark.parametrize("term", ["paper", "dense"])
@pytest.mark.parametrize("criterion", ["time", "energy"])
def test_all_parts_equal_reference(term, criterion):
    x = _strings(300, seed=1)
    x[:5, 1:] *= 3.0  # angles beyond ]−π, π] exercise the range reduction
    spec = r2opt.FitnessSpec(criterion, torque_term=term)
    ref = r2opt.evaluate_strings(x, QS, QG, ARM, spec)
    fast = K.evaluate_strings_fast(x, QS, QG, ARM, spec)
    for name in PARTS:
        _close(getattr(ref, name), getattr(fast, name), name)
    _close(ref.f, K.fitness_fast(x, QS, QG, ARM, spec), "f (hot path)")
    assert (ref.f_ot > 0).mean() > 0.5  # the torque term is actually exercised


@pytest.mark.parametrize("m, S", [(1, 0), (3, 2), (7, 5)])
def test_other_string_lengths_and_samplings(m, S):
    x = _strings(50, m=m, seed=m)
    w = r2opt.Weights(1.0, 0.3, 0.01, 0.2, 0.5, 2.0)
    for term in ("paper", "dense"):
        spec = r2opt.FitnessSpec("energy", w, term, points_per_interval=S, m=m)
        ref = r2opt.evaluate_strings(x, QS, QG, ARM, spec)
        _close(ref.f, K.fitness_fast(x, QS, QG, ARM, spec), f"f m={m} S={S} {term}")
        fast = K.evaluate_strings_fast(x, QS, QG, ARM, spec)
        for name in PARTS:
            _close(getattr(ref, name), getattr(fast, name), name)


def test_batched_problems_and_other_arm():
    arm = r2opt.Arm(l1=0.8, l2=1.3, m1=1.1, m2=0.3, tau1_max=9.0, tau2_max=2.0)
    x = _strings(40, seed=5).reshape(4, 10, 15)
    rng = np.random.default_rng(2)
    qs, qg = rng.uniform(-3, 3, (4, 2)), rng.uniform(-3, 3, (4, 2))
    spec = r2opt.FitnessSpec("time", torque_term="dense")
    ref = r2opt.evaluate_strings(x, qs[:, None, :], qg[:, None, :], arm, spec)
    fast = K.fitness_fast(x, qs, qg, arm, spec)
    assert fast.shape == (4, 10)
    _close(ref.f, fast, "f")


def test_hot_path_leaves_other_columns_alone():
    spec = r2opt.FitnessSpec("time", torque_term="dense")
    kd = K.kernel_data(ARM, spec)
    Z = K.columns_from_strings(_strings(20), QS, QG)
    sc = K.Scratch(8, 20)
    out = np.full(20, -7.0)
    K.fitness_f(Z, 3, 11, kd.prm, kd.amom, kd.coef, out, sc.M, sc.E, sc.parts, sc.work)
    assert np.all(out[:3] == -7.0) and np.all(out[11:] == -7.0) and np.all(out[3:11] > 0)


@pytest.mark.parametrize("n", GENERATED)
def test_generated_kernel_is_up_to_date(n):
    assert module_path(n).read_text() == kernel_source(n), "run python -m r2opt._kernel_source"


def test_bad_string_length_raises():
    with pytest.raises(ValueError, match="length"):
        K.evaluate_strings_fast(np.zeros((3, 14)), QS, QG, ARM)


@settings(max_examples=60, deadline=None)
@given(
    dt=st.floats(0.05, 1.6),
    q=st.lists(st.floats(-np.pi, np.pi), min_size=18, max_size=18),
    term=st.sampled_from(["paper", "dense"]),
    criterion=st.sampled_from(["time", "energy"]),
)
def test_property_hot_path_equals_reference(dt, q, term, criterion):
    x = np.array([dt, *q[:14]])
    qs, qg = np.array(q[14:16]), np.array(q[16:18])
    spec = r2opt.FitnessSpec(criterion, torque_term=term)
    ref = r2opt.evaluate_strings(x[None], qs, qg, ARM, spec).f
    _close(ref, K.fitness_fast(x[None], qs, qg, ARM, spec), "f")
