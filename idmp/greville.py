r"""Incremental pseudo-inverse of a column-augmented matrix (Lemma 1, eq. (9)).

When new basis functions are appended to an IDMP, the design matrix grows
from :math:`A \in \mathbb{R}^{N \times n}` to :math:`[A \mid a]` with a block
:math:`a \in \mathbb{R}^{N \times k}` of new columns.  Lemma 1, eq. (9) of the
paper (the Broad Learning System / Greville block update) gives the new
pseudo-inverse from the old one without recomputing it from scratch:

.. math::

    d = A^+ a, \qquad c = a - A d, \qquad
    [A \mid a]^+ = \begin{bmatrix} A^+ - d\, b^T \\ b^T \end{bmatrix},

    b^T = \begin{cases}
        c^+ & c \neq 0, \\
        (I + d^T d)^{-1} d^T A^+ & c = 0 .
    \end{cases}

This module implements that update robustly:

* The rank decision on :math:`c` uses a *relative* tolerance (see
  :func:`pinv_append`): in floating point :math:`c` is never exactly zero when
  :math:`a` lies in :math:`\operatorname{span}(A)`, and taking :math:`c^+`
  of round-off noise makes the result explode.
* :math:`d` gets one step of iterative refinement, so :math:`c` is accurate to
  about machine precision even when :math:`A` is ill-conditioned.  A single
  pass leaves an error of about :math:`\varepsilon\,\kappa(A)\,\|a\|` inside
  :math:`\operatorname{range}(A)`, which no reasonable tolerance can tell
  apart from a genuinely new direction.
* When :math:`c \neq 0` but is rank-deficient (some new columns are new
  directions and some lie in the span), neither branch of eq. (9) is exact.
  We use Cline's general formula (Cline 1964, "Representations for the
  generalized inverse of a partitioned matrix"), which covers every case:

  .. math::

      b^T = c^+ + Q K d^T A^+ (I - a c^+), \qquad
      Q = I - c^+ c, \qquad K = (I + Q d^T d Q)^{-1}.

  It reduces to :math:`c^+` when :math:`c` has full column rank
  (:math:`Q = 0`) and to the second branch of eq. (9) when :math:`c = 0`
  (:math:`Q = I`).
* The least-squares updates (:func:`lstsq_append`, :class:`LstsqAppend`) need
  :math:`c^+` only applied to the targets: they take it from a Householder QR
  of :math:`[c \mid Y]` and the SVD of the small factor :math:`R` (the same
  singular values and rank decision as the SVD of :math:`c`), about a third of
  the cost of the SVD of the tall :math:`c` and the :math:`k \times N`
  pseudo-inverse it would form (see :func:`_pinv_times`).

Complex inputs are supported (replace :math:`{}^T` by the conjugate transpose).
All computations are done in double precision (float32 input is promoted).
"""

from __future__ import annotations

import numbers

import numpy as np
from scipy.linalg import get_lapack_funcs

__all__ = ["pinv_append", "lstsq_append", "LstsqAppend", "solve_appended"]


# --------------------------------------------------------------------------- #
# validation helpers
# --------------------------------------------------------------------------- #
def _as_float_array(x: object, name: str) -> np.ndarray:
    """Convert ``x`` to a floating (or complex) ndarray, rejecting junk."""
    arr = np.asarray(x)
    if arr.dtype.kind not in "biufc":
        raise ValueError(f"{name} must be a real or complex numeric array; got dtype {arr.dtype}")
    # Work in double precision: the default tolerance assumes float64 round-off.
    arr = arr.astype(np.result_type(arr.dtype, np.float64), copy=False)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains non-finite values (NaN or inf)")
    return arr


def _check_rcond(rcond: float | None) -> None:
    if rcond is None:
        return
    if isinstance(rcond, bool) or not isinstance(rcond, numbers.Real) or not np.isfinite(rcond) or rcond < 0:
        raise ValueError(f"rcond must be None or a finite non-negative real number; got {rcond!r}")


def _validate_matrix(A: object, A_pinv: object) -> tuple[np.ndarray, np.ndarray]:
    """Validate ``A`` and ``A_pinv``; return them as arrays."""
    A = _as_float_array(A, "A")
    if A.ndim != 2:
        raise ValueError(f"A must be a 2-D array of shape (N, n); got shape {A.shape}")
    N, n = A.shape
    A_pinv = _as_float_array(A_pinv, "A_pinv")
    if A_pinv.shape != (n, N):
        raise ValueError(
            f"A_pinv has shape {A_pinv.shape}; expected (n, N) = {(n, N)} "
            f"(the transpose of A's shape {A.shape})"
        )
    return A, A_pinv


def _validate_block(a: object, N: int) -> np.ndarray:
    """Validate the block ``a`` of new columns for a matrix of ``N`` rows; return it as (N, k)."""
    a = _as_float_array(a, "a")
    if a.ndim not in (1, 2) or a.shape[0] != N:
        raise ValueError(
            f"a has shape {a.shape}; expected (N,) or (N, k) with N = {N} (the number of rows of A)"
        )
    if a.ndim == 1:
        a = a[:, None]
    return a


def _validate_base(A: object, A_pinv: object, a: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate ``A``, ``A_pinv`` and ``a``; return them as arrays, ``a`` as (N, k)."""
    A, A_pinv = _validate_matrix(A, A_pinv)
    return A, A_pinv, _validate_block(a, A.shape[0])


def _ct(x: np.ndarray) -> np.ndarray:
    """Conjugate transpose (plain transpose for real arrays)."""
    return x.conj().T


# --------------------------------------------------------------------------- #
# core
# --------------------------------------------------------------------------- #
def _projection(
    A: np.ndarray, A_pinv: np.ndarray, a: np.ndarray, rcond: float | None, A_norm: float | None = None
) -> tuple[np.ndarray, np.ndarray, float]:
    r""":math:`d = A^+ a`, :math:`c = (I - A A^+) a` (one refinement step each) and the rank tolerance.

    The tolerance is ``rcond * ||[A | a]||_F`` (see :func:`pinv_append`); ``A_norm`` is
    :math:`\|A\|_F` if the caller has it (:class:`LstsqAppend` computes it once for all its
    blocks).
    """
    N, n = A.shape
    k = a.shape[1]

    # d = A^+ a and c = (I - A A^+) a, with one step of iterative refinement
    # so that c has no spurious component in range(A). The subtractions are in place: the same
    # values as c = a - A @ d and c = c - A @ delta.
    d = A_pinv @ a
    c = A @ d
    np.subtract(a, c, out=c)
    delta = A_pinv @ c
    d = d + delta
    np.subtract(c, A @ delta, out=c)

    # Relative rank tolerance for c.  ||[A | a]||_F is a cheap upper bound on
    # sigma_max([A | a]) (within a factor sqrt(rank)).
    if rcond is None:
        rcond = max(N, n + k) * np.finfo(c.dtype).eps
    if A_norm is None:
        A_norm = np.linalg.norm(A)
    scale = np.sqrt(A_norm**2 + np.linalg.norm(a) ** 2)
    return d, c, rcond * scale


def _block_terms(
    A: np.ndarray, A_pinv: np.ndarray, a: np.ndarray, rcond: float | None, A_norm: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    r"""Shared intermediate terms of eq. (9) / Cline's formula.

    Returns ``(d, c_pinv, Vn, dVn, G)``, where ``c_pinv`` is the truncated
    pseudo-inverse of :math:`c`, the columns of ``Vn`` (k x (k - r)) span the
    null space of :math:`c`, ``dVn = d @ Vn`` and ``G = I + dVn^H dVn``.  With
    :math:`Q = V_n V_n^H`, the matrix :math:`QK` equals :math:`V_n G^{-1} V_n^H`,
    because :math:`Q` commutes with :math:`I + Q d^T d Q`.  ``A_norm`` is as for
    :func:`_projection`.  If :math:`c` has full column rank (``r = k``, so
    :math:`Q = 0`), ``Vn, dVn, G`` are ``None``.
    """
    d, c, tol = _projection(A, A_pinv, a, rcond, A_norm)
    return (d, *_svd_terms(d, c, tol))


def _svd_terms(
    d: np.ndarray, c: np.ndarray, tol: float
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    """``(c_pinv, Vn, dVn, G)`` of :func:`_block_terms` from the SVD of ``c``."""
    k = c.shape[1]
    U, s, Vh = np.linalg.svd(c, full_matrices=False)
    r = int(np.count_nonzero(s > tol))
    c_pinv = (_ct(Vh[:r]) / s[:r]) @ _ct(U[:, :r])  # (k, N)
    if r < k and Vh.shape[0] < k:  # N < k: the reduced SVD has only N right vectors
        Vh = np.linalg.svd(c, full_matrices=True)[2]
    return (c_pinv, *_cline_terms(d, Vh, r))


def _cline_terms(
    d: np.ndarray, Vh: np.ndarray, r: int
) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    """``(Vn, dVn, G)`` of :func:`_block_terms` from all ``k`` right singular vectors of :math:`c`.

    ``r`` of them belong to singular values above the tolerance; ``None`` each if ``r = k``.
    """
    k = Vh.shape[1]
    if r == k:  # full column rank: Q = 0
        return None, None, None
    # Null space of c inside C^k: the right singular vectors of the
    # discarded and the missing singular values (rows r..k-1 of the full Vh).
    Vn = _ct(Vh[r:])  # (k, k - r)
    dVn = d @ Vn  # (n, k - r)
    G = np.eye(k - r, dtype=dVn.dtype) + _ct(dVn) @ dVn
    return Vn, dVn, G


def _pinv_times(c: np.ndarray, Y: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, int]:
    r"""``(c^+ Y, Vh, r)``: the truncated pseudo-inverse of ``c`` (N x k, ``k <= N``) applied to ``Y``.

    By a QR of :math:`c` and the SVD of its :math:`k \times k` factor.

    With :math:`c = Q R` and :math:`R = U_R \Sigma V^H`, :math:`c = (Q U_R) \Sigma V^H` is the SVD
    of :math:`c`, so

    .. math:: c^+ Y = V_r \Sigma_r^{-1} U_{R,r}^H (Q^H Y),

    over the ``r`` singular values above ``tol``. One Householder QR of :math:`[c \mid Y]` gives
    both :math:`R` and :math:`Q^H Y` (its top-right block); neither the :math:`N \times k` factor
    :math:`Q U_R` nor the :math:`k \times N` pseudo-inverse is formed, which is what the SVD of
    :math:`c` itself would cost. ``Vh`` is :math:`V^H` (k x k), for :func:`_cline_terms`.
    """
    N, k = c.shape
    # [c | Y] in Fortran order, so that LAPACK factorises it in place.
    cY = np.empty((N, k + Y.shape[1]), dtype=np.result_type(c, Y), order="F")
    cY[:, :k], cY[:, k:] = c, Y
    geqrf, gesdd = get_lapack_funcs(("geqrf", "gesdd"), (cY,))
    QR, _, _, info = geqrf(cY, overwrite_a=True)
    if info != 0:  # pragma: no cover - only for an invalid argument
        raise np.linalg.LinAlgError(f"LAPACK geqrf failed (info = {info})")
    R = np.triu(QR[:k, :k])
    # gesdd, the driver of np.linalg.svd, without its per-call overhead (which raises if it fails).
    U_R, s, Vh, info = gesdd(R)
    if info != 0:  # pragma: no cover - no convergence
        U_R, s, Vh = np.linalg.svd(R)
    r = int(np.count_nonzero(s > tol))
    return _ct(Vh[:r]) @ ((_ct(U_R[:, :r]) @ QR[:k, k:]) / s[:r, None]), Vh, r


def pinv_append(
    A: np.ndarray,
    A_pinv: np.ndarray,
    a: np.ndarray,
    *,
    rcond: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Pseudo-inverse of :math:`[A \mid a]` from :math:`A^+` (Lemma 1, eq. (9)).

    Computes

    .. math::

        [A \mid a]^+ = \begin{bmatrix} A^+ - d\, b^T \\ b^T \end{bmatrix},
        \qquad d = A^+ a, \qquad c = a - A d,

    with Cline's general form of :math:`b^T`, which is valid whether the new
    columns are linearly independent of :math:`A`, lie in its span, or a mix
    of both:

    .. math::

        b^T = c^+ + Q K d^T A^+ (I - a c^+), \qquad
        Q = I - c^+ c, \qquad K = (I + Q d^T d Q)^{-1}.

    When :math:`c` has full column rank this is :math:`b^T = c^+`, and when
    :math:`c = 0` it is :math:`b^T = (I + d^T d)^{-1} d^T A^+`, the two
    branches of eq. (9).

    Parameters
    ----------
    A : ndarray, shape (N, n)
        Current design matrix.  ``n = 0`` (no columns yet) is allowed.
    A_pinv : ndarray, shape (n, N)
        Moore-Penrose pseudo-inverse of `A` (e.g. from ``np.linalg.pinv`` or
        from a previous call).  It is used as given, not checked.
    a : ndarray, shape (N, k) or (N,)
        Block of new columns.  A 1-D array is one column (``k = 1``).
    rcond : float or None, optional
        Relative tolerance for the rank of :math:`c`: singular values of
        :math:`c` that are at most ``rcond * ||[A | a]||_F`` count as zero, so
        the matching new directions are treated as lying in
        :math:`\operatorname{span}(A)`.  ``None`` (default) uses
        ``max(N, n + k) * eps``, the default relative tolerance of
        ``numpy.linalg.pinv`` for an ``N x (n + k)`` matrix.  The Frobenius
        norm is a cheap upper bound on :math:`\sigma_{\max}([A \mid a])`.
        ``rcond=0`` keeps every non-zero singular value (the exact
        ``c != 0`` test, which is unstable; do not use it in practice).

    Returns
    -------
    pinv_new : ndarray, shape (n + k, N)
        Pseudo-inverse of ``np.hstack([A, a])``.
    d : ndarray, shape (n, k)
        :math:`d = A^+ a` (after one step of iterative refinement).
    bT : ndarray, shape (k, N)
        :math:`b^T`, the last `k` rows of `pinv_new`.

    Raises
    ------
    ValueError
        If an argument has the wrong number of dimensions or an inconsistent
        shape, contains NaN or inf, or if `rcond` is negative or not finite.

    See Also
    --------
    lstsq_append : Update least-squares weights without forming `pinv_new`.

    Notes
    -----
    The cost is :math:`O(N n k + N k^2)`, instead of
    :math:`O(N (n + k)^2)` for a fresh pseudo-inverse.

    Two details differ from a literal reading of eq. (9):

    * :math:`d` is refined once, :math:`d \leftarrow d + A^+ (a - A d)`.  In
      exact arithmetic this changes nothing, but in floating point it
      removes an error in :math:`c` of about
      :math:`\varepsilon\,\kappa(A)\,\|a\|` inside
      :math:`\operatorname{range}(A)`.  That error would otherwise be taken
      for a new direction.
    * The exact test ``c == 0`` is replaced by the relative rank decision
      described for `rcond`.  If :math:`a` lies in the span of :math:`A`,
      round-off makes :math:`c \approx 10^{-13}` instead of 0, and the
      :math:`c^+` branch would return entries of about :math:`10^{13}`.

    The result agrees with ``np.linalg.pinv(np.hstack([A, a]))`` whenever no
    singular value of :math:`c` is close to the tolerance.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> A = rng.standard_normal((20, 4))
    >>> a = np.hstack([rng.standard_normal((20, 1)), A @ rng.standard_normal((4, 1))])
    >>> P, d, bT = pinv_append(A, np.linalg.pinv(A), a)
    >>> np.allclose(P, np.linalg.pinv(np.hstack([A, a])))
    True
    """
    _check_rcond(rcond)
    A, A_pinv, a = _validate_base(A, A_pinv, a)
    d, c_pinv, Vn, dVn, G = _block_terms(A, A_pinv, a, rcond)

    # Q K d^T A^+ (I - a c^+) = Vn G^{-1} (dVn^H A^+ - dVn^H d c^+),
    # using A^+ a = d.
    if Vn is None:  # c has full column rank: b^T = c^+ (+ 0.0, as adding the empty term's zeros)
        bT = c_pinv + 0.0
    else:
        rhs = _ct(dVn) @ A_pinv - (_ct(dVn) @ d) @ c_pinv
        bT = c_pinv + Vn @ np.linalg.solve(G, rhs)
    pinv_new = np.vstack([A_pinv - d @ bT, bT])
    return pinv_new, d, bT


def lstsq_append(
    A: np.ndarray,
    A_pinv: np.ndarray,
    W: np.ndarray,
    Y: np.ndarray,
    a: np.ndarray,
    *,
    rcond: float | None = None,
) -> np.ndarray:
    r"""Minimum-norm least-squares weights of :math:`[A \mid a]` (Lemma 1, eq. (9)).

    Given the current weights :math:`W = A^+ Y`, returns
    :math:`[A \mid a]^+ Y` without forming the new pseudo-inverse:

    .. math::

        W_{\text{new}} = \begin{bmatrix} W - d\, b^T Y \\ b^T Y \end{bmatrix},
        \qquad
        b^T Y = c^+ Y + Q K d^T (W - d\, c^+ Y),

    where :math:`d`, :math:`c`, :math:`Q` and :math:`K` are as in
    :func:`pinv_append` (Cline's general form of eq. (9); this uses
    :math:`d^T A^+ Y = d^T W`).

    Parameters
    ----------
    A : ndarray, shape (N, n)
        Current design matrix.
    A_pinv : ndarray, shape (n, N)
        Pseudo-inverse of `A`.  It is only used to compute :math:`d = A^+ a`.
    W : ndarray, shape (n, r) or (n,)
        Current minimum-norm weights :math:`A^+ Y`.  It must have the same
        number of dimensions as `Y`.
    Y : ndarray, shape (N, r) or (N,)
        Right-hand side(s), i.e. the targets.
    a : ndarray, shape (N, k) or (N,)
        Block of new columns.  A 1-D array is one column.
    rcond : float or None, optional
        Relative rank tolerance for :math:`c`.  See :func:`pinv_append`.
        ``None`` means ``max(N, n + k) * eps``.

    Returns
    -------
    W_new : ndarray, shape (n + k, r), or (n + k,) for 1-D `Y`
        Minimum-norm least-squares solution of
        :math:`\min_X \|[A \mid a] X - Y\|`, i.e.
        ``np.linalg.pinv(np.hstack([A, a])) @ Y``.

    Raises
    ------
    ValueError
        If an argument has the wrong number of dimensions or an inconsistent
        shape, contains NaN or inf, or if `rcond` is invalid.

    See Also
    --------
    pinv_append : Also returns the updated pseudo-inverse.

    Notes
    -----
    The cost is :math:`O(N n k + N (k + r)^2 + k^3)`, and memory beyond
    the inputs is :math:`O(N (k + r))`.  Neither the :math:`N \times (n + k)`
    pseudo-inverse nor :math:`c^+` is formed: for ``k <= N``, :math:`c^+ Y`
    comes from a QR of :math:`[c \mid Y]` and the SVD of its
    :math:`k \times k` factor :math:`R` (see :func:`_pinv_times`).
    """
    return LstsqAppend(A, A_pinv, rcond=rcond).solve(W, Y, a)


class LstsqAppend:
    r"""Lemma 1 least-squares updates of one design matrix :math:`A` by many blocks :math:`a`.

    ``LstsqAppend(A, A_pinv).solve(W, Y, a)`` is :func:`lstsq_append` ``(A, A_pinv, W, Y, a)``, the
    same operations and the same result bit for bit; what depends on :math:`A` alone (its
    validation and :math:`\|A\|_F`) is done once, when the solver is made. IDMP growth solves
    against the same :math:`\Psi` with a new block :math:`-\Upsilon` at every increment.

    Parameters
    ----------
    A : ndarray, shape (N, n)
        Design matrix.
    A_pinv : ndarray, shape (n, N)
        Its pseudo-inverse (used as given, not checked).
    rcond : float or None, optional
        Relative rank tolerance for :math:`c`, as for :func:`pinv_append`.

    Raises
    ------
    ValueError
        As :func:`lstsq_append`, for ``A``, ``A_pinv`` and ``rcond`` here, for the rest in
        :meth:`solve`.
    """

    def __init__(self, A: np.ndarray, A_pinv: np.ndarray, *, rcond: float | None = None) -> None:
        _check_rcond(rcond)
        self.A, self.A_pinv = _validate_matrix(A, A_pinv)
        self.rcond = rcond
        self._A_norm = np.linalg.norm(self.A)

    def solve(self, W: np.ndarray, Y: np.ndarray, a: np.ndarray) -> np.ndarray:
        r""":math:`[A \mid a]^+ Y` from :math:`W = A^+ Y`; see :func:`lstsq_append`."""
        A = self.A
        N, n = A.shape
        a = _validate_block(a, N)
        Y = _as_float_array(Y, "Y")
        if Y.ndim not in (1, 2) or Y.shape[0] != N:
            raise ValueError(
                f"Y has shape {Y.shape}; expected (N,) or (N, r) with N = {N} (the number of rows of A)"
            )
        W = _as_float_array(W, "W")
        expected_W = (n,) + Y.shape[1:]
        if W.shape != expected_W:
            raise ValueError(
                f"W has shape {W.shape}; expected {expected_W} "
                f"(n = {n} columns of A, matching Y of shape {Y.shape})"
            )
        vector = Y.ndim == 1
        W_new = self._solve(W[:, None] if vector else W, Y[:, None] if vector else Y, a)
        return W_new[:, 0] if vector else W_new

    def _solve(self, W: np.ndarray, Y: np.ndarray, a: np.ndarray) -> np.ndarray:
        r""":meth:`solve` of 2-D, finite, double-precision arrays used as given (IDMP growth builds them).

        :math:`c^+ Y` by a QR of :math:`c` (:func:`_pinv_times`) if ``k <= N``, else by its SVD.
        """
        d, c, tol = _projection(self.A, self.A_pinv, a, self.rcond, self._A_norm)
        if a.shape[1] <= a.shape[0]:
            cY, Vh, r = _pinv_times(c, Y, tol)
            Vn, dVn, G = _cline_terms(d, Vh, r)
        else:
            c_pinv, Vn, dVn, G = _svd_terms(d, c, tol)
            cY = c_pinv @ Y  # (k, r)
            if Vn is None:  # + 0.0 as when the empty Cline term's zeros were added (-0.0 -> 0.0)
                cY += 0.0
        if Vn is not None:  # Cline's term Q K d^H (W - d c^+ Y), Q K = Vn G^-1 Vn^H
            cY = cY + Vn @ np.linalg.solve(G, _ct(dVn) @ (W - d @ cY))
        return np.vstack([W - d @ cY, cY])


def solve_appended(
    lemma1: LstsqAppend, gamma: np.ndarray, upsilon: np.ndarray, delta_f: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The modification weights :math:`\\theta_C, \\theta_U` of eq. (24), by a Lemma 1 solver.

    The solver, for :math:`\\Psi`, is made once per growth; eq. (29): several right-hand sides.

    Solves :math:`[\\Psi \\,|\\, -\\Upsilon] [\\theta_C; \\theta_U] = \\Delta f\\, \\Gamma / (1 - \\Gamma)`
    in the minimum-norm least-squares sense from :math:`\\Psi^+` and the current block :math:`\\Upsilon`
    (``upsilon``; ``delta_f`` holds one column per right-hand side). The arrays, made by the growth,
    are used as given (2-D, finite, double precision: not checked).
    """
    Y = delta_f * (gamma / (1.0 - gamma))[:, None]
    W = lemma1._solve(lemma1.A_pinv @ Y, Y, -upsilon)
    n = lemma1.A.shape[1]
    return W[:n], W[n:]
