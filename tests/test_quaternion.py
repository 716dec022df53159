"""Quaternion algebra, direction-cosine matrices, Krylov angles and uniform sampling on SO(3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from sc_attitude_env.core import quaternion as Q

SQ2, SQ6 = math.sqrt(2.0), math.sqrt(6.0)

finite = st.floats(-1.0, 1.0, allow_nan=False)
quats = (
    st.tuples(finite, finite, finite, finite)
    .filter(lambda q: np.linalg.norm(q) > 1e-3)
    .map(lambda q: np.array(q) / np.linalg.norm(q))
)
vectors = st.tuples(finite, finite, finite).map(np.array)


def rot(axis: int, angle: float) -> np.ndarray:
    """Active rotation matrix about coordinate axis ``axis`` (0=x, 1=y, 2=z) by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


# --- validation -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "bad, match",
    [
        ([0.0, 0.0, 0.0, 0.0], "non-zero"),
        ([1e-12, 0.0, 0.0, 0.0], "non-zero"),
        ([np.nan, 0.0, 0.0, 1.0], "finite"),
        ([np.inf, 0.0, 0.0, 1.0], "finite"),
        ([1.0, 0.0, 0.0], r"\(\.\.\., 4\)"),
        (["a", 0.0, 0.0, 1.0], "numbers"),
    ],
)
def test_as_quaternion_rejects_bad_input_naming_it(bad, match):
    with pytest.raises(ValueError, match=f"my_q.*{match}|{match}.*my_q|my_q must"):
        Q.as_quaternion(bad, "my_q")
    with pytest.raises(ValueError, match=match):
        Q.as_quaternion(bad, "my_q")


def test_as_quaternion_normalises():
    q = Q.as_quaternion([2.0, 0.0, 0.0, -2.0])
    np.testing.assert_allclose(q, [SQ2 / 2, 0.0, 0.0, -SQ2 / 2], rtol=0, atol=1e-15)
    batch = Q.as_quaternion(np.arange(1.0, 9.0).reshape(2, 4))
    np.testing.assert_allclose(np.linalg.norm(batch, axis=-1), 1.0, rtol=0, atol=1e-15)


@pytest.mark.parametrize("bad", [[np.nan, 0.0, 0.0], [0.0, np.inf, 0.0], [0.0, 0.0], ["v", "g", "p"]])
def test_krylov_to_quat_rejects_bad_angles(bad):
    with pytest.raises(ValueError, match="Krylov angles"):
        Q.krylov_to_quat(bad)


# --- algebra ----------------------------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(quats, quats, quats)
def test_hamilton_product_group_laws(p, q, r):
    np.testing.assert_allclose(Q.quat_mul(Q.quat_mul(p, q), r), Q.quat_mul(p, Q.quat_mul(q, r)), atol=1e-14)
    np.testing.assert_allclose(Q.quat_mul(p, Q.IDENTITY), p, atol=1e-15)
    np.testing.assert_allclose(Q.quat_mul(Q.quat_conj(p), p), Q.IDENTITY, atol=1e-14)
    assert abs(np.linalg.norm(Q.quat_mul(p, q)) - 1.0) < 1e-14


def test_hamilton_product_units():
    # Hamilton: i j = k, j k = i, k i = j, i^2 = -1 (not the JPL convention i j = -k).
    i, j, k = np.eye(4)[1], np.eye(4)[2], np.eye(4)[3]
    np.testing.assert_array_equal(Q.quat_mul(i, j), k)
    np.testing.assert_array_equal(Q.quat_mul(j, k), i)
    np.testing.assert_array_equal(Q.quat_mul(k, i), j)
    np.testing.assert_array_equal(Q.quat_mul(i, i), -Q.IDENTITY)


@settings(max_examples=50, deadline=None)
@given(quats, quats)
def test_dcm_is_rotation_and_composes(p, q):
    S = Q.dcm(q)
    np.testing.assert_allclose(S @ S.T, np.eye(3), atol=1e-14)
    assert abs(np.linalg.det(S) - 1.0) < 1e-14
    # Row 1 written out in Volosov & Shevchenko 2017, eq. 4
    l0, l1, l2, l3 = q
    np.testing.assert_allclose(
        S[0], [l0**2 + l1**2 - l2**2 - l3**2, 2 * (l1 * l2 + l0 * l3), 2 * (l1 * l3 - l0 * l2)], atol=1e-14
    )
    # L and -L: same attitude
    np.testing.assert_allclose(Q.dcm(-q), S, atol=1e-15)
    # reference -> body of a composite rotation: L = p (x) q  =>  S(L) = S(q) S(p)
    np.testing.assert_allclose(Q.dcm(Q.quat_mul(p, q)), S @ Q.dcm(p), atol=1e-14)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_dcm_maps_reference_to_body(axis):
    # Body turned by +a about a reference axis: reference components -> body components is R^T.
    a = 0.7
    q = Q.axis_angle_to_quat(np.eye(3)[axis], a)
    np.testing.assert_allclose(Q.dcm(q), rot(axis, a).T, atol=1e-15)


@settings(max_examples=50, deadline=None)
@given(quats, vectors)
def test_bmat_is_quaternion_kinematics(q, w):
    B = Q.bmat(q)
    assert B.shape == (4, 3)
    # 1/2 B(L) w = 1/2 L (x) (0, w), and B(L)^T L = 0 (the norm of L is a first integral)
    np.testing.assert_allclose(B @ w, Q.quat_mul(q, np.r_[0.0, w]), atol=1e-14)
    np.testing.assert_allclose(B.T @ q, 0.0, atol=1e-15)
    np.testing.assert_allclose(B.T @ B, np.eye(3), atol=1e-14)  # rank 3 for a unit L


def test_skew_is_cross_product():
    rng = np.random.default_rng(0)
    v, u = rng.standard_normal((2, 5, 3))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", Q.skew(v), u), np.cross(v, u), atol=1e-15)


def test_canonical_picks_nonnegative_scalar():
    q = np.array([[-0.5, 0.5, 0.5, 0.5], [0.5, -0.5, 0.5, 0.5], [0.0, -1.0, 0.0, 0.0]])
    np.testing.assert_array_equal(Q.quat_canonical(q), [[0.5, -0.5, -0.5, -0.5], q[1], q[2]])


# --- angles -----------------------------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(vectors.filter(lambda v: np.linalg.norm(v) > 1e-3), st.floats(0.0, math.pi))
def test_axis_angle_round_trip(axis, angle):
    q = Q.axis_angle_to_quat(axis, angle)
    ax, an = Q.quat_to_axis_angle(q)
    assert abs(an - angle) < 1e-12
    if angle > 1e-6:
        np.testing.assert_allclose(ax, axis / np.linalg.norm(axis), atol=1e-8)
    # the error angle between the identity and q is the rotation angle, for q and -q alike
    assert abs(Q.error_angle(q, Q.IDENTITY) - angle) < 1e-12
    assert abs(Q.error_angle(-q, Q.IDENTITY) - angle) < 1e-12


@settings(max_examples=50, deadline=None)
@given(quats, quats)
def test_error_quaternion_and_angle(q, target):
    d = Q.error_quaternion(q, target)
    # L = L_S (x) d
    np.testing.assert_allclose(Q.quat_mul(target, d), q, atol=1e-14)
    # d0 = L_S . L and vec(d) = -B(L)^T L_S (SPEC section 4)
    assert abs(d[0] - q @ target) < 1e-14
    np.testing.assert_allclose(d[1:], -Q.bmat(q).T @ target, atol=1e-14)
    # angle of the relative rotation matrix S(L) S(L_S)^T
    R = Q.dcm(q) @ Q.dcm(target).T
    cos = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    assert abs(Q.error_angle(q, target) - math.acos(cos)) < 1e-6
    assert Q.error_angle(q, -target) == pytest.approx(Q.error_angle(q, target), abs=1e-14)


def test_error_angle_is_accurate_near_zero():
    for angle in (1e-12, 1e-9, 1e-6):
        q = Q.axis_angle_to_quat([1.0, 2.0, 3.0], angle)
        assert Q.error_angle(q, Q.IDENTITY) == pytest.approx(angle, rel=1e-9)


# --- Krylov angles (Volosov & Shevchenko 2017, eq. 27) ----------------------------------------------------------


def test_krylov_paper_check_value():
    q = Q.krylov_to_quat(np.radians([90.0, 60.0, 120.0]))
    np.testing.assert_allclose(q, 0.25 * np.array([0.0, -SQ2, 2 * SQ2, SQ6]), rtol=0, atol=1e-15)
    np.testing.assert_allclose(Q.quat_to_krylov(q), np.radians([90.0, 60.0, 120.0]), rtol=0, atol=1e-14)


@settings(max_examples=50, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-math.pi / 2, math.pi / 2), st.floats(-math.pi, math.pi))
def test_krylov_is_the_3_1_2_sequence(v, g, p):
    # L = q_z(v) (x) q_x(g) (x) q_y(p); S(L) = R_y(p)^T R_x(g)^T R_z(v)^T
    e = np.eye(3)
    composed = Q.quat_mul(
        Q.quat_mul(Q.axis_angle_to_quat(e[2], v), Q.axis_angle_to_quat(e[0], g)), Q.axis_angle_to_quat(e[1], p)
    )
    q = Q.krylov_to_quat([v, g, p])
    np.testing.assert_allclose(q, composed, atol=1e-15)
    np.testing.assert_allclose(Q.dcm(q), rot(1, p).T @ rot(0, g).T @ rot(2, v).T, atol=1e-14)


def test_krylov_round_trip_from_angles():
    rng = np.random.default_rng(27)
    n = 2000
    angles = np.stack(
        [
            rng.uniform(-math.pi, math.pi, n),
            rng.uniform(-0.499 * math.pi, 0.499 * math.pi, n),
            rng.uniform(-math.pi, math.pi, n),
        ],
        axis=-1,
    )
    back = Q.quat_to_krylov(Q.krylov_to_quat(angles))
    assert back.shape == (n, 3)
    # v and p up to the 2 pi wrap at +-pi
    err = np.abs(np.angle(np.exp(1j * (back - angles))))
    assert err.max() < 1e-9, err.max()
    # and quat -> angles -> quat for arbitrary attitudes (up to the sign of L)
    q = Q.random_quaternion(rng, 2000)
    k = Q.quat_to_krylov(q)
    assert np.all(np.abs(k[:, 1]) <= math.pi / 2) and np.all(np.abs(k[:, [0, 2]]) <= math.pi)
    q2 = Q.krylov_to_quat(k)
    dist = np.minimum(np.linalg.norm(q2 - q, axis=-1), np.linalg.norm(q2 + q, axis=-1))
    assert dist.max() < 1e-7, dist.max()  # loses digits only near gimbal lock (cos g -> 0)


# --- uniform sampling on SO(3) ----------------------------------------------------------------


def test_random_quaternion_is_uniform_on_SO3():
    rng = np.random.default_rng(12345)
    q = Q.random_quaternion(rng, 4000)
    assert q.shape == (4000, 4)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-15)
    assert np.all(q[:, 0] >= 0.0)
    # Haar measure: rotation angle x in [0, pi] has density (1 - cos x)/pi, CDF (x - sin x)/pi
    _, angle = Q.quat_to_axis_angle(q)
    assert stats.kstest(angle, lambda x: (x - np.sin(x)) / np.pi).pvalue > 0.01
    # ... and the rotated image of a fixed vector is uniform on the sphere: z-component uniform
    z = Q.dcm(q)[:, :, 0] @ np.array([0.0, 0.0, 1.0])
    assert stats.kstest(z, stats.uniform(-1.0, 2.0).cdf).pvalue > 0.01
    # a non-uniform sampler (uniform angle) must fail the same test
    bad_angle = rng.uniform(0.0, np.pi, 4000)
    assert stats.kstest(bad_angle, lambda x: (x - np.sin(x)) / np.pi).pvalue < 1e-6


def test_random_quaternion_uses_only_the_generator():
    a = Q.random_quaternion(np.random.default_rng(7), (2, 3))
    b = Q.random_quaternion(np.random.default_rng(7), (2, 3))
    assert a.shape == (2, 3, 4)
    np.testing.assert_array_equal(a, b)
    assert Q.random_quaternion(np.random.default_rng(7)).shape == (4,)


ZERO, NANQ = np.zeros(4), np.array([1.0, np.nan, 0.0, 0.0])


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: Q.dcm(ZERO), "q"),
        (lambda: Q.dcm(NANQ), "q"),
        (lambda: Q.dcm(np.ones(3)), "q"),  # not an IndexError
        (lambda: Q.quat_normalize(ZERO), "q"),
        (lambda: Q.quat_normalize([1.0, 0.0, np.inf, 0.0]), "q"),
        (lambda: Q.quat_normalize(np.ones(3)), "q"),  # not divided as a 3-vector
        (lambda: Q.error_angle(ZERO, Q.IDENTITY), "q"),
        (lambda: Q.error_angle(Q.IDENTITY, NANQ), "target"),
        (lambda: Q.quat_to_axis_angle(ZERO), "q"),
        (lambda: Q.quat_to_axis_angle(NANQ), "q"),  # not axis (1, 0, 0) with angle NaN
        (lambda: Q.quat_to_krylov(ZERO), "q"),
        (lambda: Q.quat_to_krylov(np.stack([Q.IDENTITY, NANQ])), "q"),
        (lambda: Q.axis_angle_to_quat(np.zeros(3), 1.0), "axis"),
        (lambda: Q.axis_angle_to_quat([np.nan, 0.0, 1.0], 1.0), "axis"),
        (lambda: Q.axis_angle_to_quat(np.ones(2), 1.0), "axis"),  # not a quaternion of 3 entries
        (lambda: Q.axis_angle_to_quat(np.ones(3), np.inf), "angle"),
        (lambda: Q.axis_angle_to_quat(np.ones(3), "1"), "angle"),
        (lambda: Q.krylov_to_quat(["0.1", "0.2", "0.3"]), "Krylov angles"),  # strings are not numbers
        (lambda: Q.krylov_to_quat([True, False, False]), "Krylov angles"),
        # the algebra checks shapes only (a ValueError, not an IndexError or a broadcast error)
        (lambda: Q.bmat(np.ones(3)), "q"),
        (lambda: Q.quat_mul(np.ones(3), Q.IDENTITY), "p must have shape"),
        (lambda: Q.quat_conj(np.ones(5)), "q"),
        (lambda: Q.quat_canonical(np.ones((2, 3))), "q"),
        (lambda: Q.random_quaternion(None), "rng"),  # not an AttributeError
        (lambda: Q.random_quaternion(np.random.default_rng(0), -1), "size"),
        (lambda: Q.random_quaternion(np.random.default_rng(0), 2.5), "size"),
    ],
)
def test_attitude_conversions_reject_zero_and_non_finite_quaternions(call, name):
    """Functions that read a quaternion as an attitude raise a ValueError naming the argument
    instead of returning NaN (or a RuntimeWarning and NaN for a zero quaternion)."""
    with np.errstate(all="raise"):  # no NaN produced on the way to the error
        with pytest.raises(ValueError, match=name):
            call()


def test_attitude_conversions_keep_their_numbers():
    """Validation does not change a result: the same float64 operations as the bare formulas."""
    rng = np.random.default_rng(3)
    q = rng.normal(size=(50, 4))
    n = q / np.linalg.norm(q, axis=-1, keepdims=True)
    assert Q.quat_normalize(q).tobytes() == n.tobytes()
    axis = rng.normal(size=(50, 3))
    angle = rng.uniform(0, 3, 50)
    half = 0.5 * angle[:, None]
    ref = np.concatenate([np.cos(half), np.sin(half) * (axis / np.linalg.norm(axis, axis=-1, keepdims=True))], -1)
    assert Q.axis_angle_to_quat(axis, angle).tobytes() == ref.tobytes()
