"""Array helpers for points and directions in 2D and 3D: no physics here.

Every function takes arrays of shape (N, d) (d = 2 or 3) or anything that broadcasts to them and
works row-wise without Python loops.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "receivers",
    "UNIT_ROUNDING",
    "UNIT_TOLERANCE",
    "as_vector",
    "as_position",
    "as_direction",
    "MAX_COORDINATE",
    "MAX_DELTA_COORDINATE",
    "dot",
    "cross2",
    "norm",
    "unit",
    "angle_between",
    "rotate_clockwise",
]

FloatArray = NDArray[np.float64]


def as_vector(value: ArrayLike, dim: int | Sequence[int], owner: str, field: str) -> FloatArray:
    """A finite float64 vector of length ``dim`` (or one of the lengths in ``dim``).

    Raises ``ValueError`` naming ``owner.field`` and the value when it is not.
    """
    dims = (dim,) if isinstance(dim, int) else tuple(dim)
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{field} must be a vector of {_lengths(dims)} numbers, "
                         f"got {value!r}") from None
    if v.ndim != 1 or v.shape[0] not in dims:
        raise ValueError(f"{owner}.{field} must be a vector of {_lengths(dims)} numbers, "
                         f"got {value!r}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{owner}.{field} must be finite, got {value!r}")
    return v


#: Largest |coordinate| [m] of a light's position, end, centre, corner, vertex or edge. The
#: closed forms multiply squared lengths (|a|² |b|² overflows float64 from about 1e77 m): beyond
#: this a light is refused by name instead of answering NaN or a wrong number with overflow
#: warnings. The problem loader's limit (radiometry.problem.MAX_LENGTH) is the same.
MAX_COORDINATE = 1e50
#: The same for a point or spot light's position: their closed forms square one distance only
#: (d² overflows from 1.3e154 m), and they are tested to 1e140 m.
MAX_DELTA_COORDINATE = 1e150


def as_position(value: ArrayLike, dim: int | Sequence[int], owner: str, field: str,
                limit: float = MAX_COORDINATE) -> FloatArray:
    """:func:`as_vector` of a position or an edge [m], within ±``limit``."""
    v = as_vector(value, dim, owner, field)
    if np.any(np.abs(v) > limit):
        raise ValueError(f"{owner}.{field} coordinates must be within ±{limit:g} m "
                         f"(beyond that squared distances overflow float64), got {v.tolist()}")
    return v


#: A direction whose largest component lies outside 2^±DIRECTION_EXPONENT is scaled by a power
#: of two into [0.5, 1) before use: its squares and products then neither overflow nor underflow.
DIRECTION_EXPONENT = 256


def as_direction(value: ArrayLike, dim: int | Sequence[int], owner: str, field: str
                 ) -> FloatArray:
    """:func:`as_vector` of a direction (a light's axis, a face's normal): non-zero, and any
    finite length accepted. A vector with components beyond 2^±256 (1e±77) is scaled by a
    power of two (exact, the direction unchanged); others are returned as given, bit for bit.
    """
    v = as_vector(value, dim, owner, field)
    big = float(np.max(np.abs(v)))
    if big == 0.0:
        raise ValueError(f"{owner}.{field} must be a non-zero vector, got {v.tolist()}")
    exponent = math.frexp(big)[1]
    if abs(exponent) > DIRECTION_EXPONENT:
        v = np.ldexp(v, -exponent)   # by a power of two: no rounding
    return v


def _lengths(dims: tuple[int, ...]) -> str:
    return " or ".join(str(d) for d in dims)


#: Normals must be unit vectors to this relative tolerance: | |n| − 1 | <= UNIT_TOLERANCE. It
#: accepts normals normalised in float32 (|n| − 1 ~ 6e-8) or printed to 7 digits, and rejects a
#: forgotten normalisation, which would scale the answer by |n| without a word.
UNIT_TOLERANCE = 1e-6
#: A normal whose |n|² is within this of 1 is a float64 unit vector to its rounding (the three
#: squares and two additions of |n|² round 5 times, by at most 2^-53 each, and the components
#: of a correctly rounded unit vector carry 2^-53 each, which |n|² doubles) and is used as
#: given, bit for bit; a normal farther from unit length (but within UNIT_TOLERANCE) is divided
#: by its length, so that every light sees a direction and answers as for |n| = 1.
UNIT_ROUNDING = 16 * 2.0**-53


def receivers(points: ArrayLike, normals: ArrayLike, dim: int | None = None,
              owner: str = "irradiance") -> tuple[FloatArray, FloatArray, NDArray[np.bool_] | None]:
    """Coerce receivers to C-contiguous float64 arrays of shape (N, d) that share one N.

    Every input layout (nested lists, float32, Fortran order, strided or broadcast views) gives
    the same arrays, so the same receivers always give the same bits.

    Parameters
    ----------
    points : array_like, shape (N, d) or (d,)
        Receiver positions [m].
    normals : array_like, shape (N, d) or (d,)
        Unit normals of the receiving faces [1]; broadcast against ``points``.
    dim : int, optional
        Required dimension d (2 or 3).
    owner : str
        Named in the error messages (e.g. ``"PointLight.irradiance"``).

    Returns
    -------
    points, normals : ndarray, shape (N, d)
        C-contiguous copies or views; the undefined rows hold a finite placeholder (another
        receiver of the batch, or the origin with normal e_d), so that no evaluation sees a NaN.
    undefined : ndarray of bool, shape (N,), or None
        Rows with a non-finite coordinate in the point or the normal; None when there is none.
        Lights return NaN on these rows ("undefined in, NaN out", as numpy does).

    Raises
    ------
    ValueError
        For mismatched shapes, or a finite normal whose length differs from 1 by more than
        :data:`UNIT_TOLERANCE` (zero normals included): the answer is linear in |n|, and a
        non-unit normal is refused rather than silently scaling it. Normals within the
        tolerance but farther than :data:`UNIT_ROUNDING` from unit length (float32 normals,
        say) are divided by their length; float64 unit vectors are used bit for bit.
    """
    p = np.asarray(points, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    if p.ndim == 1:
        p = p[None, :]
    if n.ndim == 1:
        n = n[None, :]
    if p.ndim != 2 or n.ndim != 2 or p.shape[1] != n.shape[1]:
        raise ValueError(f"{owner}: points and normals must have shape (N, d) with the same d, "
                         f"got {p.shape} and {n.shape}")
    if dim is not None and p.shape[1] != dim:
        raise ValueError(f"{owner}: points must have shape (N, {dim}), got {p.shape}")
    if p.shape[0] != n.shape[0]:
        try:
            p, n = np.broadcast_arrays(p, n)
        except ValueError:
            raise ValueError(f"{owner}: points and normals must have the same number of rows "
                             f"(or one), got {p.shape} and {n.shape}") from None
    p = np.ascontiguousarray(p)
    n = np.ascontiguousarray(n)
    undefined = None
    # Whole-array checks first: a row-wise reduction over (N, d) is ten times slower, and is
    # needed only when some coordinate is not finite.
    if not (np.isfinite(p).all() and np.isfinite(n).all()):
        finite = np.isfinite(p).all(axis=1)
        finite &= np.isfinite(n).all(axis=1)
        undefined = ~finite
        p, n = p.copy(), n.copy()
        good = np.flatnonzero(finite)
        if good.size:
            p[undefined], n[undefined] = p[good[0]], n[good[0]]
        else:
            p[:] = 0.0
            n[:] = 0.0
            n[:, -1] = 1.0
    # |n|² by components: overflows to inf (and is refused) only for lengths above 1e154,
    # which are not unit normals either.
    length2 = np.einsum("ij,ij->i", n, n)
    off = np.abs(length2 - 1.0)
    bad = off > 2.0 * UNIT_TOLERANCE   # | |n|² − 1 | ≈ 2 | |n| − 1 |
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{owner}: normals must be unit vectors (| |n| - 1 | <= "
                         f"{UNIT_TOLERANCE:g}), got |n| = {float(np.sqrt(length2[i])):.17g} "
                         f"at row {i} ({int(bad.sum())} such rows)")
    rows = np.flatnonzero(off > UNIT_ROUNDING)
    if rows.size:
        if undefined is None:
            n = n.copy()  # never write into the caller's array
        n[rows] /= np.sqrt(length2[rows])[:, None]
    return p, n, undefined


def dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise dot product of (..., d) arrays, shape (...)."""
    return np.einsum("...i,...i->...", a, b)


def cross2(a: FloatArray, b: FloatArray) -> FloatArray:
    """z-component of the cross product of 2D vectors (..., 2), shape (...)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def norm(a: FloatArray) -> FloatArray:
    """Row-wise Euclidean length, shape (...), overflow- and underflow-safe.

    ``np.linalg.norm`` squares the components, so it overflows above ~1.3e154 and loses
    everything below ~1e-162; nested ``hypot`` scales internally and is exact to rounding over
    the whole float64 range.
    """
    a = np.asarray(a, dtype=np.float64)
    if a.shape[-1] == 2:
        return np.hypot(a[..., 0], a[..., 1])
    if a.shape[-1] == 3:
        return np.hypot(np.hypot(a[..., 0], a[..., 1]), a[..., 2])
    scale = np.max(np.abs(a), axis=-1)
    safe = np.where(scale > 0.0, scale, 1.0)   # zero vectors: divide by 1, length 0
    return safe * np.linalg.norm(a / safe[..., None], axis=-1) * (scale > 0.0)


def unit(a: ArrayLike, owner: str = "vector", field: str = "value") -> FloatArray:
    """A vector (or rows of vectors) scaled to unit length.

    Each vector is first scaled by the power of two nearest its largest component (exact), so
    that any finite non-zero vector (components up to 1.8e308 or down to 5e-324) is normalised
    without overflow or underflow, and with the same bits as v / |v| where that does not overflow.
    ``ValueError`` naming ``owner.field`` for a zero or non-finite vector.
    """
    v = np.asarray(a, dtype=np.float64)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{owner}.{field} must be finite, got {a!r}")
    scale = np.max(np.abs(v), axis=-1, keepdims=True) if v.size else np.ones(v.shape[:-1] + (1,))
    if np.any(scale == 0.0):
        raise ValueError(f"{owner}.{field} must be a non-zero vector, got {a!r}")
    w = np.ldexp(v, -np.frexp(scale)[1])   # by a power of two: no rounding
    return w / norm(w)[..., None]


def angle_between(a: FloatArray, b: FloatArray) -> FloatArray:
    """Unsigned angle between rows of a and b [rad], by atan2(|a×b|, a·b).

    arccos(a·b) loses half its digits near 0 and π and returns NaN when rounding pushes
    |a·b| past 1; atan2 keeps full relative precision everywhere.
    """
    if a.shape[-1] == 2:
        return np.abs(np.arctan2(cross2(a, b), dot(a, b)))
    return np.arctan2(norm(np.cross(a, b)), dot(a, b))


def rotate_clockwise(v: FloatArray) -> FloatArray:
    """2D vector(s) rotated by −90°: (x, y) → (y, −x)."""
    v = np.asarray(v, dtype=np.float64)
    return np.stack([v[..., 1], -v[..., 0]], axis=-1)
