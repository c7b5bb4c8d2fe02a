"""Error-free transformations of float64 arithmetic, and the differences built on them.

A sum or product of two doubles is a double plus an exactly representable error (Knuth's
TwoSum; Dekker's TwoProduct by splitting into 26-bit halves, no fused multiply-add needed).
With them a dot or cross product of a vector with a difference a − p of nearly equal points
keeps about one rounding of its result even when its terms cancel — the receivers next to a
light's axis, line or horizon, where the plain forms lose log10(|a − p| / result) digits. All
functions are vectorised over rows; they assume neither overflow (|x| < 1e300 for the split)
nor underflow (products and their errors above the subnormal range, ~1e-290).

References
----------
Dekker, T. J. "A floating-point technique for extending the available precision", Numer. Math.
18 (1971) 224–242. doi:10.1007/BF01397083

Knuth, D. E. *The Art of Computer Programming*, vol. 2, 3rd ed., Addison-Wesley, 1997, §4.2.2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["two_sum", "two_product", "dot_difference", "dot_difference_pair", "cross_difference",
           "cross_norm2_difference"]

FloatArray = NDArray[np.float64]

#: Dekker's splitting constant 2^27 + 1 for float64.
SPLITTER = 134217729.0


def two_sum(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """a + b = s + e exactly (Knuth's TwoSum), s the rounded sum."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _split(a: FloatArray) -> tuple[FloatArray, FloatArray]:
    """a = hi + lo, each with at most 26 significant bits."""
    c = SPLITTER * a
    hi = c - (c - a)
    return hi, a - hi


def two_product(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """a · b = p + e exactly (Dekker's TwoProduct), p the rounded product."""
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def dot_difference(n: FloatArray, a: FloatArray, p: FloatArray) -> FloatArray:
    """n · (a − p) per row, as accurate as double-double arithmetic, rounded to float64.

    Parameters
    ----------
    n : ndarray, shape (M, 3)
        Vectors [1] (receiver normals or a light's axis).
    a : ndarray, shape (3,)
        One point [m] (the light's position).
    p : ndarray, shape (M, 3)
        Points [m] (receivers).

    Returns
    -------
    ndarray, shape (M,)
        n·(a − p) [m] with a relative error of about 1e-16 plus cond·1e-32, cond the ratio of
        |n||a − p| to the result, so grazing cosines keep their digits.
    """
    total, tail = dot_difference_pair(n, a, p)
    return total + tail


def dot_difference_pair(n: FloatArray, a: FloatArray, p: FloatArray
                        ) -> tuple[FloatArray, FloatArray]:
    """:func:`dot_difference` as the unevaluated sum total + tail (for sums that go on in
    double-double); shapes as there."""
    total = np.zeros(n.shape[0])
    tail = np.zeros(n.shape[0])
    for i in range(3):
        s, e = two_sum(np.full(p.shape[0], a[i]), -p[:, i])    # a_i − p_i = s + e exactly
        h, lo = two_product(n[:, i], s)                          # n_i s = h + lo exactly
        total, err = two_sum(total, h)
        tail += err + lo + n[:, i] * e                           # n_i e: second-order term
    return total, tail


def cross_difference(axis: FloatArray, a: FloatArray, p: FloatArray
                     ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The components of axis × (a − p) per row, each to about one rounding.

    Parameters
    ----------
    axis : ndarray, shape (3,)
        A direction (a light's axis or a segment's edge vector).
    a : ndarray, shape (3,) or (M, 3)
        Point(s) [m] (the light's position, or each row's end of a segment).
    p : ndarray, shape (M, 3)
        Points [m] (receivers).

    Returns
    -------
    (cx, cy, cz) : ndarrays, shape (M,)
        Exact to rounding even when a − p is nearly parallel to the axis, where each component
        is a small difference of products: a − p is formed as hi + lo exactly, the products of
        hi exactly, and their difference is exact where it cancels (Sterbenz).
    """
    m = p.shape[0]
    a = np.broadcast_to(a, (m, 3))
    s, e = zip(*(two_sum(np.ascontiguousarray(a[:, i]), -p[:, i]) for i in range(3)),
               strict=True)
    out = []
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        h1, l1 = two_product(np.full(m, axis[j]), s[k])    # A_j d_k
        h2, l2 = two_product(np.full(m, axis[k]), s[j])    # A_k d_j
        hi, lo = two_sum(h1, -h2)
        out.append(hi + (lo + (l1 - l2) + (axis[j] * e[k] - axis[k] * e[j])))
    return out[0], out[1], out[2]


def cross_norm2_difference(axis: FloatArray, a: FloatArray, p: FloatArray) -> FloatArray:
    """|axis × (a − p)|² per row [m²], with a relative error of about 1e-16 even when a − p is
    nearly parallel to the axis (see :func:`cross_difference`); shapes as there."""
    cx, cy, cz = cross_difference(axis, a, p)
    return cx * cx + cy * cy + cz * cz
