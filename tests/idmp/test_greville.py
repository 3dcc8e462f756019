"""Tests for idmp.greville (Lemma 1, eq. (9): block Greville / Cline update)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from idmp import greville
from idmp.greville import LstsqAppend, lstsq_append, pinv_append

EPS = np.finfo(float).eps
RTOL = 1e-8


# --------------------------------------------------------------------------- #
# helpers
# --------------------------------------------------------------------------- #
def assert_rel(actual, desired, rtol=RTOL):
    """Elementwise check, with an absolute floor relative to the size of ``desired``."""
    desired = np.asarray(desired)
    scale = np.abs(desired).max() if desired.size else 0.0
    assert_allclose(actual, desired, rtol=rtol, atol=rtol * max(scale, 1e-300))


def low_rank(rng, N, n, rank):
    """N x n matrix of exactly the given rank (up to round-off)."""
    if rank == 0:
        return np.zeros((N, n))
    return rng.standard_normal((N, rank)) @ rng.standard_normal((rank, n))


def new_block(rng, A, k_span, k_ind, mix=True):
    """k_span columns in span(A) (A @ R), k_ind independent ones, optionally mixed."""
    N, n = A.shape
    a = np.hstack([A @ rng.standard_normal((n, k_span)), rng.standard_normal((N, k_ind))])
    if mix and a.shape[1] > 1:
        a = a @ rng.standard_normal((a.shape[1], a.shape[1]))
    return a


def naive_update(A, A_pinv, a):
    """The literal eq. (9) as found in public code: exact ``c != 0`` test, c^+ = pinv(c)."""
    d = A_pinv @ a
    c = a - A @ d
    bT = np.linalg.pinv(c) if np.any(c != 0) else np.linalg.solve(np.eye(a.shape[1]) + d.T @ d, d.T @ A_pinv)
    return np.vstack([A_pinv - d @ bT, bT]), c


@st.composite
def problems(draw):
    """(A, A_pinv, a) with A of any shape/rank and a mix of span/independent columns."""
    N = draw(st.integers(1, 25))
    n = draw(st.integers(0, 12))
    rank = draw(st.integers(0, min(N, n)))
    k = draw(st.integers(1, 6))
    k_ind = draw(st.integers(0, min(k, N - rank)))
    mix = draw(st.booleans())
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    A = low_rank(rng, N, n, rank)
    a = new_block(rng, A, k - k_ind, k_ind, mix=mix)
    return A, np.linalg.pinv(A), a, rank + k_ind


SETTINGS = settings(derandomize=True, deadline=None, max_examples=60)


# --------------------------------------------------------------------------- #
# property tests against numpy
# --------------------------------------------------------------------------- #
@SETTINGS
@given(problems())
def test_pinv_append_matches_numpy_pinv(prob):
    A, A_pinv, a, expected_rank = prob
    P, d, bT = pinv_append(A, A_pinv, a)
    M = np.hstack([A, a])
    ref = np.linalg.pinv(M)
    assert np.linalg.matrix_rank(M) == expected_rank  # rank decision is unambiguous
    assert P.shape == (A.shape[1] + a.shape[1], A.shape[0])
    assert_rel(P, ref)
    assert_rel(d, A_pinv @ a)
    assert_allclose(bT, P[A.shape[1] :], rtol=0, atol=0)


@SETTINGS
@given(problems(), st.integers(1, 4), st.booleans())
def test_lstsq_append_matches_numpy_lstsq(prob, r, vector):
    A, A_pinv, a, _ = prob
    N = A.shape[0]
    rng = np.random.default_rng(r + 7 * N)
    Y = rng.standard_normal(N) if vector else rng.standard_normal((N, r))
    W = A_pinv @ Y
    W_new = lstsq_append(A, A_pinv, W, Y, a)
    M = np.hstack([A, a])
    ref = np.linalg.lstsq(M, Y, rcond=None)[0]  # minimum-norm solution
    assert W_new.shape == ref.shape
    assert_rel(W_new, ref)
    assert_rel(W_new, np.linalg.pinv(M) @ Y)


# --------------------------------------------------------------------------- #
# explicit shapes and cases
# --------------------------------------------------------------------------- #
SHAPES = {
    "tall": (40, 6, 6),
    "wide": (6, 10, 6),  # wide A: rank 6 = N, no room for new directions
    "square": (8, 8, 8),
    "tall_rank_deficient": (30, 8, 4),
    "wide_rank_deficient": (10, 15, 5),
    "empty_A": (12, 0, 0),
}
CASES = {  # name -> (k_span, k_ind)
    "independent_k1": (0, 1),
    "independent_k3": (0, 3),
    "span_k1": (1, 0),
    "span_k3": (3, 0),
    "mixed": (2, 2),
}


@pytest.mark.parametrize("shape", SHAPES.values(), ids=SHAPES.keys())
@pytest.mark.parametrize("case", CASES.values(), ids=CASES.keys())
def test_explicit_shapes_and_cases(shape, case):
    N, n, rank = shape
    k_span, k_ind = case
    k_ind = min(k_ind, N - rank)
    rng = np.random.default_rng(1234 + N + n + rank)
    A = low_rank(rng, N, n, rank)
    A_pinv = np.linalg.pinv(A)
    a = new_block(rng, A, k_span, k_ind)
    M = np.hstack([A, a])
    P, d, bT = pinv_append(A, A_pinv, a)
    assert_rel(P, np.linalg.pinv(M))
    Y = rng.standard_normal((N, 3))
    assert_rel(lstsq_append(A, A_pinv, A_pinv @ Y, Y, a), np.linalg.lstsq(M, Y, rcond=None)[0])


@pytest.mark.parametrize("delta", [1e-4, 1e-6])
@pytest.mark.parametrize("k", [1, 3])
def test_nearly_dependent_columns(delta, k):
    """a = A R + delta * E is a real (if badly conditioned) new direction: keep it."""
    rng = np.random.default_rng(5)
    A = rng.standard_normal((50, 7))
    A_pinv = np.linalg.pinv(A)
    a = A @ rng.standard_normal((7, k)) + delta * rng.standard_normal((50, k))
    M = np.hstack([A, a])
    P, _, _ = pinv_append(A, A_pinv, a)
    ref = np.linalg.pinv(M)
    assert np.linalg.norm(ref, 2) > 0.1 / delta  # the new direction is kept (large pinv)
    # pinv itself is only accurate to ~eps * cond^2 here; compare in norm
    assert np.linalg.norm(P - ref) / np.linalg.norm(ref) < RTOL
    Y = rng.standard_normal((50, 2))
    W = lstsq_append(A, A_pinv, A_pinv @ Y, Y, a)
    assert np.linalg.norm(W - ref @ Y) / np.linalg.norm(ref @ Y) < RTOL


def test_wide_new_block_more_columns_than_rows():
    """k > N: c cannot have full column rank; needs the full null space of c."""
    rng = np.random.default_rng(2)
    A = rng.standard_normal((4, 2))
    a = rng.standard_normal((4, 7))
    P, _, _ = pinv_append(A, np.linalg.pinv(A), a)
    assert_rel(P, np.linalg.pinv(np.hstack([A, a])))


def test_incremental_chain_from_empty_basis():
    """IDMP use case: grow the basis block by block, starting with no columns."""
    rng = np.random.default_rng(3)
    N = 60
    Y = rng.standard_normal((N, 2))
    A = np.zeros((N, 0))
    P = np.zeros((0, N))
    W = np.zeros((0, 2))
    for k_span, k_ind in [(0, 3), (1, 0), (0, 1), (2, 2), (3, 0), (0, 5), (1, 1)]:
        a = new_block(rng, A, k_span if A.shape[1] else 0, k_ind)
        W = lstsq_append(A, P, W, Y, a)
        P, _, _ = pinv_append(A, P, a)
        A = np.hstack([A, a])
    assert A.shape == (N, 19)
    assert_rel(P, np.linalg.pinv(A))
    assert_rel(W, np.linalg.lstsq(A, Y, rcond=None)[0])


# --------------------------------------------------------------------------- #
# the three public-implementation bugs, plus the ill-conditioning trap
# --------------------------------------------------------------------------- #
def _span_with_noise(seed=0, N=200, n=20, k=3, noise=1e-14):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((N, n))
    A_pinv = np.linalg.pinv(A)
    a = A @ rng.standard_normal((n, k)) + noise * rng.standard_normal((N, k))
    return A, A_pinv, a


def test_span_with_noise_no_blowup():
    """a in span(A) up to ~1e-14 noise: c ~ 1e-13, not 0; the result stays bounded."""
    A, A_pinv, a = _span_with_noise()
    c = a - A @ (A_pinv @ a)
    s_c = np.linalg.svd(c, compute_uv=False)
    assert 1e-15 < s_c.max() < 1e-12  # the trap: c is tiny but clearly not zero
    M = np.hstack([A, a])
    assert np.linalg.matrix_rank(M) == A.shape[1]  # numpy also calls it dependent
    P, _, _ = pinv_append(A, A_pinv, a)
    # [A|a] has the same range as A and larger singular values on it
    assert np.linalg.norm(P, 2) <= np.linalg.norm(A_pinv, 2) * (1 + 1e-8)
    assert_rel(P, np.linalg.pinv(M))
    Y = np.random.default_rng(1).standard_normal((A.shape[0], 4))
    assert_rel(lstsq_append(A, A_pinv, A_pinv @ Y, Y, a), np.linalg.lstsq(M, Y, rcond=None)[0])


@pytest.mark.parametrize("noise", [0.0, 1e-14])
def test_regression_naive_exact_zero_test_blows_up(noise):
    """Bug 2: ``if c != 0: b^T = c^+``. In floating point c != 0 always, so pinv(c) of noise."""
    A, A_pinv, a = _span_with_noise(seed=4, noise=noise)
    ref = np.linalg.pinv(np.hstack([A, a]))
    naive, c = naive_update(A, A_pinv, a)
    assert np.any(c != 0)  # the exact test takes the c^+ branch...
    assert np.linalg.norm(naive - ref) > 1e10  # ...and is ~1e12 off
    P, _, _ = pinv_append(A, A_pinv, a)
    assert np.linalg.norm(P - ref) < 1e-10 * np.linalg.norm(ref)
    # rcond=0 reproduces the exact test (documented as unstable)
    P0, _, _ = pinv_append(A, A_pinv, a, rcond=0.0)
    assert np.linalg.norm(P0 - ref) > 1e10


def test_regression_sign_of_span_branch():
    """Bug 1: the span branch is (I + d^T d)^-1 d^T A^+, not (I - d^T d)^-1."""
    rng = np.random.default_rng(6)
    A = rng.standard_normal((30, 5))
    A_pinv = np.linalg.pinv(A)
    a = A @ rng.standard_normal((5, 2))
    _, d, bT = pinv_append(A, A_pinv, a)
    I = np.eye(2)
    assert_rel(bT, np.linalg.solve(I + d.T @ d, d.T @ A_pinv))
    wrong = np.linalg.solve(I - d.T @ d, d.T @ A_pinv)
    wrong_P = np.vstack([A_pinv - d @ wrong, wrong])
    ref = np.linalg.pinv(np.hstack([A, a]))
    assert np.linalg.norm(wrong_P - ref) > 1e-2 * np.linalg.norm(ref)
    assert_rel(np.vstack([A_pinv - d @ bT, bT]), ref)


def test_regression_all_equals_zero_test():
    """Bug 3: ``c.all() == 0`` is True as soon as *one* entry of c is zero."""
    N = 5
    A = np.eye(N)[:, :1]  # e_1
    A_pinv = A.T.copy()
    a = np.array([[1.0], [0.0], [1.0], [1.0], [1.0]])
    c = a - A @ (A_pinv @ a)  # = [0, 0, 1, 1, 1]: clearly independent
    assert c.all() == 0  # the buggy test says "c is zero"
    d = A_pinv @ a
    wrong = np.linalg.solve(np.eye(1) + d.T @ d, d.T @ A_pinv)
    wrong_P = np.vstack([A_pinv - d @ wrong, wrong])
    ref = np.linalg.pinv(np.hstack([A, a]))
    assert not np.allclose(wrong_P, ref)
    P, _, bT = pinv_append(A, A_pinv, a)
    assert_rel(P, ref)
    assert_rel(bT, np.linalg.pinv(c))


def test_ill_conditioned_A_needs_refinement():
    """With cond(A) = 1e6, one pass c = a - A A^+ a has error ~1e-11 inside range(A).

    No rank tolerance can tell that apart from a new direction. The implementation
    refines d once, so it still matches pinv.
    """
    rng = np.random.default_rng(7)
    N, n, k = 40, 8, 2
    U, _ = np.linalg.qr(rng.standard_normal((N, n)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    A = U @ np.diag(np.logspace(0, -6, n)) @ V.T
    A_pinv = np.linalg.pinv(A)
    a = A @ rng.standard_normal((n, k))
    M = np.hstack([A, a])
    assert np.linalg.matrix_rank(M) == n
    one_pass_c = a - A @ (A_pinv @ a)
    default_tol = max(N, n + k) * EPS * np.linalg.norm(M)
    assert np.linalg.svd(one_pass_c, compute_uv=False).max() > 10 * default_tol
    P, _, _ = pinv_append(A, A_pinv, a)
    ref = np.linalg.pinv(M)
    assert np.linalg.norm(P - ref) / np.linalg.norm(ref) < 1e-8


def test_full_rank_c_reduces_to_c_pinv():
    rng = np.random.default_rng(8)
    A = rng.standard_normal((20, 4))
    A_pinv = np.linalg.pinv(A)
    a = rng.standard_normal((20, 3))
    _, d, bT = pinv_append(A, A_pinv, a)
    assert_rel(bT, np.linalg.pinv(a - A @ d))


def test_rcond_controls_rank_decision():
    """A 1e-9 perturbation is kept by default and dropped with rcond=1e-6."""
    rng = np.random.default_rng(9)
    A = rng.standard_normal((30, 5))
    A_pinv = np.linalg.pinv(A)
    base = A @ rng.standard_normal((5, 1))
    a = base + 1e-9 * rng.standard_normal((30, 1))
    M = np.hstack([A, a])
    P_keep, _, _ = pinv_append(A, A_pinv, a)
    assert np.linalg.norm(P_keep - np.linalg.pinv(M)) < 1e-5 * np.linalg.norm(np.linalg.pinv(M))
    assert np.linalg.norm(P_keep, 2) > 1e7
    P_drop, d, bT = pinv_append(A, A_pinv, a, rcond=1e-6)
    assert np.linalg.norm(P_drop, 2) < 10 * np.linalg.norm(A_pinv, 2)
    assert_rel(bT, np.linalg.solve(1 + d.T @ d, d.T @ A_pinv))


# --------------------------------------------------------------------------- #
# input conventions
# --------------------------------------------------------------------------- #
def test_1d_a_is_one_column():
    rng = np.random.default_rng(10)
    A = rng.standard_normal((15, 4))
    A_pinv = np.linalg.pinv(A)
    a = rng.standard_normal(15)
    P1, d1, b1 = pinv_append(A, A_pinv, a)
    P2, d2, b2 = pinv_append(A, A_pinv, a[:, None])
    assert d1.shape == (4, 1) and b1.shape == (1, 15) and P1.shape == (5, 15)
    assert_allclose(P1, P2, rtol=0, atol=0)
    Y = rng.standard_normal(15)
    W = lstsq_append(A, A_pinv, A_pinv @ Y, Y, a)
    assert W.shape == (5,)
    assert_rel(W, np.linalg.lstsq(np.column_stack([A, a]), Y, rcond=None)[0])


def test_empty_block_is_noop():
    rng = np.random.default_rng(11)
    A = rng.standard_normal((10, 3))
    A_pinv = np.linalg.pinv(A)
    P, d, bT = pinv_append(A, A_pinv, np.zeros((10, 0)))
    assert d.shape == (3, 0) and bT.shape == (0, 10)
    assert_allclose(P, A_pinv, rtol=0, atol=0)


def test_complex_and_low_precision_inputs():
    rng = np.random.default_rng(12)
    A = rng.standard_normal((12, 4)) + 1j * rng.standard_normal((12, 4))
    a = np.hstack([A @ (rng.standard_normal((4, 1)) + 1j), rng.standard_normal((12, 1)) + 0j])
    P, _, _ = pinv_append(A, np.linalg.pinv(A), a)
    assert_rel(P, np.linalg.pinv(np.hstack([A, a])))

    Ai = rng.integers(-3, 4, size=(10, 3))
    ai = Ai @ np.array([[1], [2], [0]])  # integer column exactly in span
    P, _, _ = pinv_append(Ai, np.linalg.pinv(Ai).astype(np.float32), ai)
    assert P.dtype == np.float64
    # float32 A_pinv has 1e-7 error; it must not be mistaken for a new direction
    assert_allclose(P, np.linalg.pinv(np.hstack([Ai, ai])), atol=1e-5)


# --------------------------------------------------------------------------- #
# bad arguments
# --------------------------------------------------------------------------- #
_A = np.ones((6, 3))
_Ap = np.ones((3, 6))
_a = np.ones((6, 2))


@pytest.mark.parametrize(
    "A, A_pinv, a, match",
    [
        (np.ones(6), _Ap, _a, r"A must be a 2-D array of shape \(N, n\); got shape \(6,\)"),
        (np.ones((6, 3, 1)), _Ap, _a, r"A must be a 2-D.*\(6, 3, 1\)"),
        (_A, np.ones((6, 3)), _a, r"A_pinv has shape \(6, 3\); expected \(n, N\) = \(3, 6\)"),
        (_A, np.ones(3), _a, r"A_pinv has shape \(3,\)"),
        (_A, _Ap, np.ones((5, 2)), r"a has shape \(5, 2\); expected \(N,\) or \(N, k\) with N = 6"),
        (_A, _Ap, np.ones(4), r"a has shape \(4,\)"),
        (_A, _Ap, np.ones((6, 2, 1)), r"a has shape \(6, 2, 1\)"),
        (np.full((6, 3), np.nan), _Ap, _a, r"A contains non-finite"),
        (_A, np.full((3, 6), np.inf), _a, r"A_pinv contains non-finite"),
        (_A, _Ap, np.array([[1.0, np.nan]] * 6), r"a contains non-finite"),
        (_A, _Ap, np.array([["x", "y"]] * 6), r"a must be a real or complex numeric array"),
    ],
)
def test_pinv_append_bad_arguments(A, A_pinv, a, match):
    with pytest.raises(ValueError, match=match):
        pinv_append(A, A_pinv, a)


@pytest.mark.parametrize("rcond", [-1.0, np.nan, np.inf, "1e-8", True])
def test_bad_rcond(rcond):
    with pytest.raises(ValueError, match="rcond must be None or a finite non-negative"):
        pinv_append(_A, _Ap, _a, rcond=rcond)
    with pytest.raises(ValueError, match="rcond must be None or a finite non-negative"):
        lstsq_append(_A, _Ap, np.ones((3, 1)), np.ones((6, 1)), _a, rcond=rcond)


@pytest.mark.parametrize(
    "W, Y, match",
    [
        (np.ones((3, 2)), np.ones((5, 2)), r"Y has shape \(5, 2\); expected \(N,\) or \(N, r\) with N = 6"),
        (np.ones((3, 2)), np.ones((6, 2, 1)), r"Y has shape \(6, 2, 1\)"),
        (np.ones((4, 2)), np.ones((6, 2)), r"W has shape \(4, 2\); expected \(3, 2\)"),
        (np.ones((3, 1)), np.ones((6, 2)), r"W has shape \(3, 1\); expected \(3, 2\)"),
        (np.ones((3, 1)), np.ones(6), r"W has shape \(3, 1\); expected \(3,\)"),
        (np.ones(3), np.ones((6, 1)), r"W has shape \(3,\); expected \(3, 1\)"),
        (np.ones((3, 2)), np.full((6, 2), np.inf), r"Y contains non-finite"),
        (np.full((3, 2), np.nan), np.ones((6, 2)), r"W contains non-finite"),
    ],
)
def test_lstsq_append_bad_arguments(W, Y, match):
    with pytest.raises(ValueError, match=match):
        lstsq_append(_A, _Ap, W, Y, _a)


@pytest.mark.parametrize("dtype", [float, complex])
@pytest.mark.parametrize("k_span, k_ind", [(0, 3), (1, 3), (3, 0), (2, 0)])
def test_lstsq_append_takes_c_plus_by_qr_as_the_svd_of_c_gives_it(dtype, k_span, k_ind):
    # lstsq_append applies c^+ through a QR of [c | Y] and the SVD of its small factor R; the rank
    # decision and the weights must be those of the pseudo-inverse from the SVD of c (pinv_append,
    # and the SVD route's c^+ applied to Y).
    rng = np.random.default_rng(21 + k_span + 5 * k_ind)
    A = rng.standard_normal((60, 5)).astype(dtype)
    if dtype is complex:
        A = A + 1j * rng.standard_normal((60, 5))
    A_pinv = np.linalg.pinv(A)
    a = new_block(rng, A, k_span, k_ind).astype(dtype)
    Y = rng.standard_normal((60, 2)).astype(dtype)
    W = lstsq_append(A, A_pinv, A_pinv @ Y, Y, a)
    M = np.hstack([A, a])
    assert_rel(W, pinv_append(A, A_pinv, a)[0] @ Y, rtol=1e-10)
    assert_rel(W, np.linalg.lstsq(M, Y, rcond=None)[0], rtol=1e-10)
    d, c, tol = greville._projection(A, A_pinv, a, None)
    cY, _, r = greville._pinv_times(c, Y, tol)
    c_pinv = greville._svd_terms(d, c, tol)[0]
    assert r == k_ind == np.linalg.matrix_rank(c, tol=tol)  # the spanned columns leave c no rank
    assert_rel(cY, c_pinv @ Y, rtol=1e-10)


def test_a_prepared_solver_is_lstsq_append_bit_for_bit_for_every_block():
    # IDMP growth makes one solver for Psi and solves with a new block at every increment.
    rng = np.random.default_rng(3)
    A = rng.standard_normal((50, 5))
    A_pinv = np.linalg.pinv(A)
    solver = LstsqAppend(A, A_pinv)
    for k in (1, 4, 9):
        a = np.hstack([rng.standard_normal((50, k - 1)), A @ rng.standard_normal((5, 1))])
        Y = rng.standard_normal((50, 2))
        np.testing.assert_array_equal(
            solver.solve(A_pinv @ Y, Y, a), lstsq_append(A, A_pinv, A_pinv @ Y, Y, a)
        )
    with pytest.raises(ValueError, match=r"a has shape \(5, 2\)"):
        LstsqAppend(_A, _Ap).solve(np.ones((3, 2)), np.ones((6, 2)), np.ones((5, 2)))
    with pytest.raises(ValueError, match="A_pinv contains non-finite"):
        LstsqAppend(_A, np.full((3, 6), np.inf))
