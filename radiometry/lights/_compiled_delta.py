"""Compiled closed forms of the delta lights (the optional ``fast`` extra: numba).

Point, spot and directional lights, one receiver at a time in compiled code, with the same
formulas, in the same order, as the numpy paths in :mod:`radiometry.lights.point`,
:mod:`radiometry.lights.spot` and :mod:`radiometry.lights.directional`: the offset to the light,
the receiver cosine with its double-double recomputation at grazing incidence (Dekker's
TwoProduct, Knuth's TwoSum, as :func:`radiometry.exact.dot_difference`), the spot's cone (hard
or smooth edge, 1 − cos θ by the cross product in double-double for narrow cones, cos^e θ by
repeated squaring for integer exponents up to 64, a square root for 1/2, the C library's pow
otherwise, as numpy's power where it does not use SVML on AVX-512), and the distance law. The
arithmetic is float64 in the numpy order, without fused multiply-adds or reassociation
(numba's default, no ``fastmath``), so the two paths differ only where a math library's pow
does (numpy's SVML pow on AVX-512 is up to 4 ulps from the C library's); the tests compare them
within each formula's rounding bound in ulps (tests/lights/test_delta_compiled.py). Without
numba installed, ``AVAILABLE`` is False and nothing here is used.
"""

from __future__ import annotations

import math

import numpy as np

from radiometry.lights import _compiled
from radiometry.lights._compiled import AVAILABLE, enabled

# Bound by _load(), on the first call of the compiled path: numba, and the compiled error-free
# transformations of _compiled.
numba = None
_two_sum = _two_product = None

__all__ = ["AVAILABLE", "enabled", "point_irradiance", "spot_irradiance",
           "directional_irradiance"]

#: Largest integer exponent raised by repeated squaring (as ``spot._integer_power``).
MAX_INTEGER_EXPONENT = 64





def _dot_difference(n0, n1, n2, a0, a1, a2, p0, p1, p2):  # pragma: no cover - compiled
    """n · (a − p) in double-double, rounded to float64; as exact.dot_difference."""
    total = 0.0
    tail = 0.0
    for i in range(3):
        ni = n0 if i == 0 else (n1 if i == 1 else n2)
        ai = a0 if i == 0 else (a1 if i == 1 else a2)
        pi = p0 if i == 0 else (p1 if i == 1 else p2)
        s, e = _two_sum(ai, -pi)                 # a_i − p_i = s + e exactly
        h, lo = _two_product(ni, s)              # n_i s = h + lo exactly
        total, err = _two_sum(total, h)
        tail += err + lo + ni * e                # n_i e: second-order term
    return total + tail


def _cross_norm2_difference(x0, x1, x2, a0, a1, a2, p0, p1, p2):  # pragma: no cover - compiled
    """|x × (a − p)|² with each component in double-double; as exact.cross_norm2_difference."""
    s0, e0 = _two_sum(a0, -p0)
    s1, e1 = _two_sum(a1, -p1)
    s2, e2 = _two_sum(a2, -p2)
    out0 = out1 = out2 = 0.0
    for i in range(3):
        # (j, k) = (i + 1, i + 2) mod 3
        if i == 0:
            xj, xk, sj, sk, ej, ek = x1, x2, s1, s2, e1, e2
        elif i == 1:
            xj, xk, sj, sk, ej, ek = x2, x0, s2, s0, e2, e0
        else:
            xj, xk, sj, sk, ej, ek = x0, x1, s0, s1, e0, e1
        h1, l1 = _two_product(xj, sk)            # A_j d_k
        h2, l2 = _two_product(xk, sj)            # A_k d_j
        hi, lo = _two_sum(h1, -h2)
        v = hi + (lo + (l1 - l2) + (xj * ek - xk * ej))
        if i == 0:
            out0 = v
        elif i == 1:
            out1 = v
        else:
            out2 = v
    return out0 * out0 + out1 * out1 + out2 * out2


def _max0(c):  # pragma: no cover - compiled
    """np.maximum(c, 0.0): c if c > 0, NaN kept, else +0."""
    if c > 0.0 or c != c:                        # c != c: NaN propagates as in numpy
        return c
    return 0.0


def _clip01(x):  # pragma: no cover - compiled
    """np.clip(x, 0.0, 1.0): −0 and NaN kept."""
    if x < 0.0:
        x = 0.0
    if x > 1.0:
        x = 1.0
    return x


def _integer_power(x, k):  # pragma: no cover - compiled
    """x**k for an integer 1 <= k <= 64 by repeated squaring; as spot._integer_power."""
    result = 0.0
    started = False
    while True:
        if k & 1:
            result = result * x if started else x
            started = True
        k >>= 1
        if not k:
            return result
        x = x * x


def _cone(c, dx, dy, dz, r, q0, q1, q2, position, raw_axis, axis, raw_length, refine_axis,
          narrow, grazing, w_cutoff, w_inner, band, exponent,
          int_exponent):  # pragma: no cover - compiled
    """c times I(θ)/I for a receiver at q with d = position − q, r = |d|; as SpotLight._cone
    (raw_axis the direction as given, axis that direction normalised)."""
    a0, a1, a2 = -raw_axis[0], -raw_axis[1], -raw_axis[2]
    along = dx * a0                              # |a_raw| r cos θ [m]
    along += dy * a1
    along += dz * a2
    scale = r * raw_length
    if refine_axis and abs(along) < grazing * scale:
        # Cut-off near 90°: the sign and size of a small cos θ decide membership and cos^e.
        along = _dot_difference(a0, a1, a2, position[0], position[1], position[2], q0, q1, q2)
    inner = (1.0 - w_inner) * scale
    if band == 0.0:
        c = c * (1.0 if along >= inner else 0.0)     # hard edge: 1 inside, 0 outside
    else:
        full = along >= inner
        if not full and along >= (1.0 - w_cutoff) * scale:
            if narrow:
                # sin²θ/(1 + cos θ) with the cross product in double-double.
                sin2 = _cross_norm2_difference(raw_axis[0], raw_axis[1], raw_axis[2],
                                               position[0], position[1], position[2],
                                               q0, q1, q2)
                rl = r * raw_length
                sin2 = sin2 / (rl * rl)
                omc = sin2 / (1.0 + along / scale)
            else:
                # |u − a|²/2 with u = −d/r.
                u0 = -dx / r - axis[0]
                u1 = -dy / r - axis[1]
                u2 = -dz / r - axis[2]
                omc = 0.5 * (u0 * u0 + u1 * u1 + u2 * u2)
            t = _clip01((w_cutoff - omc) / band)     # rounding may leave [0, 1] at the ends
            c = c * (t * t * (3.0 - 2.0 * t))     # Hermite smoothstep S(t)
        else:
            c = c * (1.0 if full else 0.0)
    if exponent != 0.0:
        # cos θ = along/scale, 0 where scale is 0, clipped to [0, 1] against rounding.
        cos_t = _clip01(along / scale if scale > 0.0 else 0.0)
        if int_exponent > 0:
            c = c * _integer_power(cos_t, int_exponent)
        elif exponent == 0.5:
            c = c * math.sqrt(cos_t)             # as the numpy path: np.sqrt, not pow
        elif c != 0.0:                           # c = ±0: the product keeps c (pow >= +0)
            c = c * math.pow(cos_t, exponent)
    return c


def _delta(p, n, position, grazing, inverse_square, kc, kl, kq, spot, raw_axis, axis,
           raw_length, refine_axis, narrow, w_cutoff, w_inner, band, exponent, int_exponent,
           out):  # pragma: no cover - compiled
    """Irradiance per unit intensity of a point emitter, or with ``spot`` a spot's cone, for
    every receiver; as point._delta_block."""
    for k in numba.prange(p.shape[0]):
        q0, q1, q2 = p[k, 0], p[k, 1], p[k, 2]
        n0, n1, n2 = n[k, 0], n[k, 1], n[k, 2]
        dx = position[0] - q0                    # receiver → light [m]
        dy = position[1] - q1
        dz = position[2] - q2
        r2 = dx * dx + dy * dy + dz * dz         # d² [m²]
        c = dx * n0 + dy * n1 + dz * n2          # d cos θr [m]
        r = math.sqrt(r2)
        if abs(c) < r * grazing:
            # grazing: n·(x_L − p) in double-double
            c = _dot_difference(n0, n1, n2, position[0], position[1], position[2], q0, q1, q2)
        c = _max0(c)                             # light from behind gives 0, not < 0
        if spot:
            c = _cone(c, dx, dy, dz, r, q0, q1, q2, position, raw_axis, axis, raw_length,
                      refine_axis, narrow, grazing, w_cutoff, w_inner, band, exponent,
                      int_exponent)
        if inverse_square:
            # Two divisions, so that d³ never over- or underflows; d = 0 (at the light, no
            # direction towards it) is undefined: NaN.
            if r2 > 0.0:
                c = c / r2
            out[k] = c / r if r > 0.0 else math.nan
        else:
            den = ((r * kq + kl) * r + kc) * r   # (kc + kl d + kq d²) d
            if r > 0.0:
                out[k] = c / den if den > 0.0 else 0.0   # den = 0 only by underflow
            else:
                out[k] = math.nan                # at the light: undefined


def _directional(n, raw, raw_length, threshold, out):  # pragma: no cover - compiled
    """max(−d·n, 0)/|d| for every normal; as DirectionalLight._block."""
    m0, m1, m2 = -raw[0], -raw[1], -raw[2]
    for k in numba.prange(n.shape[0]):
        n0, n1, n2 = n[k, 0], n[k, 1], n[k, 2]
        c = n0 * m0 + n1 * m1 + n2 * m2          # |d| cos θ
        if abs(c) < threshold:
            # grazing: n·(0 − d) in double-double
            c = _dot_difference(n0, n1, n2, 0.0, 0.0, 0.0, raw[0], raw[1], raw[2])
        out[k] = _max0(c) / raw_length


_INLINE = {"inline": "always"}
# error_model="numpy": x/0 gives inf or NaN as in the numpy path instead of raising.
_KERNEL = {"parallel": True, "error_model": "numpy"}
#: This module's functions in the order they are compiled (callees first).
_KERNELS = (("_dot_difference", _INLINE), ("_cross_norm2_difference", _INLINE),
            ("_max0", _INLINE), ("_clip01", _INLINE), ("_integer_power", _INLINE),
            ("_cone", _INLINE), ("_delta", _KERNEL), ("_directional", _KERNEL))


def _load() -> None:
    """Load numba and _compiled's kernels, then compile this module's, once."""
    if numba is None:
        _compiled.load_into(globals(), _KERNELS)


def _vector(v: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(v, dtype=np.float64)


def _attenuation(attenuation: str | tuple[float, float, float]
                 ) -> tuple[bool, float, float, float]:
    """(inverse square?, kc, kl, kq) for the kernel."""
    if isinstance(attenuation, str):
        return True, 0.0, 0.0, 0.0
    kc, kl, kq = attenuation
    return False, float(kc), float(kl), float(kq)


def point_irradiance(p: np.ndarray, n: np.ndarray, position: np.ndarray, grazing: float,
                     attenuation: str | tuple[float, float, float]) -> np.ndarray:
    """Irradiance per unit intensity of a point emitter at ``position`` for receivers p, n
    (N, 3), shape (N,); as :func:`radiometry.lights.point.delta_irradiance` without a cone
    (``grazing`` the fraction of d below which n·d is recomputed in double-double)."""
    return spot_irradiance(p, n, position, grazing, attenuation, None, None, 1.0, False,
                           False, 0.0, 0.0, 0.0, 0.0)


def spot_irradiance(p: np.ndarray, n: np.ndarray, position: np.ndarray, grazing: float,
                    attenuation: str | tuple[float, float, float],
                    raw_axis: np.ndarray | None, axis: np.ndarray | None, raw_length: float,
                    refine_axis: bool, narrow: bool, w_cutoff: float, w_inner: float,
                    band: float, exponent: float) -> np.ndarray:
    """Irradiance per unit intensity of a spot light for receivers p, n (N, 3), shape (N,); as
    ``delta_irradiance(..., cone=SpotLight._cone)``. ``raw_axis`` is the direction as given
    (None: no cone), ``axis`` it normalised, ``raw_length`` its length; ``refine_axis``
    whether a small cos θ is recomputed in double-double (cut-off near 90°), ``narrow``
    whether 1 − cos θ comes from the double-double cross product; w_cutoff, w_inner the
    1 − cos of the cut-off and inner angles, ``band`` cos θi − cos θc (0: hard edge)."""
    spot = raw_axis is not None
    if raw_axis is None or axis is None:
        raw_axis = axis = np.zeros(3)
    inverse_square, kc, kl, kq = _attenuation(attenuation)
    e = float(exponent)
    # Integer exponents up to 64 by repeated squaring, as the numpy path; others by pow.
    int_exponent = int(e) if e == int(e) and 0.0 < e <= MAX_INTEGER_EXPONENT else 0
    out = np.empty(p.shape[0])
    _load()
    _delta(np.ascontiguousarray(p), np.ascontiguousarray(n), _vector(position), float(grazing),
           inverse_square, kc, kl, kq, spot, _vector(raw_axis), _vector(axis),
           float(raw_length), bool(refine_axis), bool(narrow), float(w_cutoff),
           float(w_inner), float(band), e, int_exponent, out)
    return out


def directional_irradiance(n: np.ndarray, raw_direction: np.ndarray, raw_length: float,
                           grazing: float) -> np.ndarray:
    """max(−d·n, 0)/|d| for normals n (N, 3), shape (N,); as
    ``DirectionalLight._unit_irradiance`` (``raw_direction`` d as given, |d| ``raw_length``)."""
    out = np.empty(n.shape[0])
    _load()
    _directional(np.ascontiguousarray(n), _vector(raw_direction), float(raw_length),
                 float(grazing * raw_length), out)
    return out
