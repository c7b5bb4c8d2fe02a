"""Compiled closed forms of the line light (the optional ``fast`` extra: numba).

One receiver at a time, the formulas of :meth:`radiometry.lights.line.LineLight._unit_irradiance`
in the same order: the nearer end, the cross product e × v (formed exactly, as
:func:`radiometry.exact.cross_difference` does, for receivers next to the segment away from its
ends), the receiver cosine α + β s, the clip at the receiver's horizon, ℓ from the cosine ratio,
P with its form for δ > π/2, the k = 4 weights (``_k4``), the strip's side factor and the
receivers on the segment itself. The error-free products split their factors (Dekker) instead of
relying on a fused multiply-add, so both paths round the same operations the same way; a
receiver that sees nothing above its horizon gets the +0 those formulas give without evaluating
them. Each receiver is one independent iteration, so the results do not depend on the number of
threads. Without numba installed, ``AVAILABLE`` is False and nothing here is used.
"""

from __future__ import annotations

import math

import numpy as np

from radiometry.lights import _compiled
from radiometry.lights._compiled import AVAILABLE, SIDES, enabled

# Bound by _load(), on the first call of the compiled path: numba, and the compiled error-free
# transformations of _compiled.
numba = None
_two_sum = _two_product = None

__all__ = ["AVAILABLE", "enabled", "line_irradiance"]

#: profile → code for the kernel.
PROFILES = {"isotropic": 0, "lambertian": 1, "cylinder": 2}
_ISOTROPIC = PROFILES["isotropic"]
_LAMBERTIAN = PROFILES["lambertian"]





def _cross_component(aj, ak, sj, sk, ej, ek):  # pragma: no cover - compiled
    """One component A_j d_k − A_k d_j of axis × (end − p), d = s + e exactly; as the loop body
    of exact.cross_difference."""
    h1, l1 = _two_product(aj, sk)
    h2, l2 = _two_product(ak, sj)
    hi, lo = _two_sum(h1, -h2)
    return hi + (lo + (l1 - l2) + (aj * ek - ak * ej))


def _horner(coefficients, x):  # pragma: no cover - compiled
    """The polynomial with ``coefficients`` (highest power first) at x; as line._horner."""
    out = coefficients[0]
    for i in range(1, coefficients.size):
        out = out * x
        out = out + coefficients[i]
    return out


def _fmax0(x):  # pragma: no cover - compiled
    """np.fmax(x, 0.0) as numpy's vector loops give it: x for x > 0, else +0 (for ±0 and NaN
    too; numpy's scalar loop would keep −0, its vector loops do not)."""
    return x if x > 0.0 else 0.0


def _k4(s1, s2, ell, dist, r1, r2, r12, v12, big_p, c1, c2, series_delta, g_coefficients
        ):  # pragma: no cover - compiled
    """∫ c(s) / r⁴ ds over [s1, s2] for one receiver; as line._k4 (same operations, same order)."""
    # Mirror s -> -s when the interval lies at s < 0 (every term below is then >= 0).
    pos = s2 >= 0.0
    sig2 = s2 if pos else -s1
    r_near = r1 if pos else r2
    rho1_sq = r_near * r_near  # the near end's r² (numpy's ** 2 is this product)
    delta = math.atan2(dist * ell, v12)
    # q = δ/D; on the line's extension (D = 0, where v1·v2 > 0) its limit ℓ / (v1·v2).
    if dist > 0.0:
        q = delta / dist
    else:
        q = ell / v12
    q3 = q * q * q
    lam = ell / r12               # sin δ / D
    h = r12 / big_p               # 1 / (1 + cos δ)
    # G from its Taylor series below δ = 1/2, where the direct form would lose up to 5 bits;
    # the direct form's δ is np.fmax(δ, 1/2), NaN included.
    if delta < series_delta:
        g = _horner(g_coefficients, delta * delta)
    else:
        wide = delta if delta >= series_delta else series_delta
        g = (wide - dist * lam) / (wide * wide * wide)
    gq3 = g * q3
    lam2h = lam * lam * h
    # q³F1 = G q³ + λ³ h and q³F2 = q λ² h − G q³ (F2 cancels by at most a factor 1.5).
    u_near = 0.5 * (sig2 * (gq3 + lam * lam2h) + lam * lam)
    u_far = 0.5 * rho1_sq * (sig2 * (q * lam2h - gq3) + q * lam) / r12
    c_near = c1 if pos else c2
    c_far = c2 if pos else c1
    return (c_near * u_near + c_far * u_far) / ell


def _line_irradiance(p, n, a, b, e, e_lo, length, u, inv_length, inv_length2, m, profile,
                     sides,
                     scale, cancel_ratio, series_delta, tiny, g_coefficients,
                     out):  # pragma: no cover - compiled
    """Irradiance for unit strength of the line light (``PROFILES`` and ``SIDES`` codes) for
    every receiver, as line.LineLight._unit_irradiance; the constants of line.py are passed in
    (a cached kernel never keeps stale ones)."""
    ax, ay, az = a[0], a[1], a[2]
    bx, by, bz = b[0], b[1], b[2]
    ex, ey, ez = e[0], e[1], e[2]
    lx, ly, lz = e_lo[0], e_lo[1], e_lo[2]
    ux, uy, uz = u[0], u[1], u[2]
    mx, my, mz = m[0], m[1], m[2]
    for k in numba.prange(p.shape[0]):
        px, py, pz = p[k, 0], p[k, 1], p[k, 2]
        nx, ny, nz = n[k, 0], n[k, 1], n[k, 2]
        vax, vay, vaz = ax - px, ay - py, az - pz  # to the ends of the segment
        vbx, vby, vbz = bx - px, by - py, bz - pz
        # Signed distances along u from the foot of the perpendicular.
        sa = ux * vax + uy * vay + uz * vaz
        sb = ux * vbx + uy * vby + uz * vbz
        # The nearer end: fewer digits lost below.
        near_a = abs(sa) <= abs(sb)
        if near_a:
            vx, vy, vz, s_near = vax, vay, vaz, sa
        else:
            vx, vy, vz, s_near = vbx, vby, vbz, sb
        # e × v, whose length is L D.
        cx = ey * vz - ez * vy
        cy = ez * vx - ex * vz
        cz = ex * vy - ey * vx
        dist = math.sqrt(cx * cx + cy * cy + cz * cz) * inv_length
        # Next to the segment, away from its ends, e × v cancels (D << |v|): recompute it from
        # the exact difference end − p with exact products (exact.cross_difference).
        if abs(s_near) > cancel_ratio * dist:
            if near_a:
                wx, wy, wz = ax, ay, az
            else:
                wx, wy, wz = bx, by, bz
            sx, tx = _two_sum(wx, -px)
            sy, ty = _two_sum(wy, -py)
            sz, tz = _two_sum(wz, -pz)
            # Plus e_lo × v, the rounding of e = b − a (as line.py).
            cx = _cross_component(ey, ez, sy, sz, ty, tz) + (ly * sz - lz * sy)
            cy = _cross_component(ez, ex, sz, sx, tz, tx) + (lz * sx - lx * sz)
            cz = _cross_component(ex, ey, sx, sy, tx, ty) + (lx * sy - ly * sx)
            dist = math.sqrt(cx * cx + cy * cy + cz * cz) * inv_length
        # c(s) = α + β s with α = −(n × e)·(e × v) / L²: no long vector enters.
        beta = nx * ux + ny * uy + nz * uz
        alpha = ((nz * ey - ny * ez) * cx + (nx * ez - nz * ex) * cy
                 + (ny * ex - nx * ey) * cz) * inv_length2
        ca = alpha + beta * sa
        cb = alpha + beta * sb

        factor = 0.0
        if profile == _LAMBERTIAN:
            # n_L·q = (n_L × e)·(e × v) / L², exactly 0 on the line; |cos θe| r on the
            # emitting side(s), 0 elsewhere (then E = 0 below).
            c_side = mx * cx + my * cy + mz * cz
            if sides == 0:
                factor = _fmax0(c_side)
            elif sides == 1:
                factor = _fmax0(-c_side)
            else:
                factor = abs(c_side)
        c1 = _fmax0(ca)  # 0 at a clipped end, and both 0 where nothing is visible
        c2 = _fmax0(cb)
        if not (ca > 0.0 or cb > 0.0):
            # Nothing above the horizon: the numpy path's formulas multiply c1 = c2 = +0 by
            # finite weights >= 0, which gives +0; skip them.
            out[k] = 0.0
            continue

        # Clip at the receiver's horizon s* = −α/β (β ≠ 0 wherever c changes sign).
        s1 = sa
        s2 = sb
        if ca < 0.0 or cb < 0.0:
            # np.clip(−α/β, sa, sb): the cut kept inside the segment against rounding.
            s_cut = -alpha / beta
            if s_cut < sa:
                s_cut = sa
            if s_cut > sb:
                s_cut = sb
            if ca < 0.0:
                s1 = s_cut
            if cb < 0.0:
                s2 = s_cut
        # ℓ from the cosine ratio, L c_b / (c_b − c_a) at a clipped a (likewise at b) and L
        # exactly when nothing is clipped, never as s2 − s1 (which cancels far along the line).
        den = abs(ca) + abs(cb)
        ell = length * (c1 + c2) / (den if den >= tiny else tiny)  # np.fmax(den, tiny): > 0
        # On the segment itself: a stand-in distance (the result is set below), keeping the
        # other formulas away from 0/0.
        on_segment = dist == 0.0 and sa <= 0.0 and sb >= 0.0
        if on_segment:
            dist = 1.0

        d2 = dist * dist
        r1 = math.sqrt(s1 * s1 + d2)
        r2 = math.sqrt(s2 * s2 + d2)
        r12 = r1 * r2
        v12 = s1 * s2 + d2  # v1·v2 = r1 r2 cos δ
        # P = r1 r2 + v1·v2; for δ > π/2 from (r1 r2)² − (v1·v2)² = D² ℓ², free of cancellation.
        if v12 < 0.0:
            big_p = d2 * ell * ell / (r12 - v12)
        else:
            big_p = r12 + v12
        if profile == _ISOTROPIC:
            e_unit = (c1 / r1 + c2 / r2) * (ell / big_p)
        else:
            kk = _k4(s1, s2, ell, dist, r1, r2, r12, v12, big_p, c1, c2, series_delta,
                     g_coefficients)
            e_unit = kk * (factor if profile == _LAMBERTIAN else dist)
        # On the segment: +inf, except for the strip, seen edge on from its own line.
        if profile != _LAMBERTIAN and on_segment:
            e_unit = math.inf
        out[k] = scale * e_unit


_INLINE = {"inline": "always"}
#: This module's functions in the order they are compiled (callees first).
_KERNELS = (("_cross_component", _INLINE), ("_horner", _INLINE), ("_fmax0", _INLINE),
            ("_k4", _INLINE), ("_line_irradiance", {"parallel": True}))


def _load() -> None:
    """Load numba and _compiled's kernels, then compile this module's, once."""
    if numba is None:
        _compiled.load_into(globals(), _KERNELS)


def line_irradiance(p: np.ndarray, n: np.ndarray, start: np.ndarray, end: np.ndarray,
                    frame: tuple[np.ndarray, float, np.ndarray, float, float, np.ndarray],
                    profile: str, sides: str, scale: float, cancel_ratio: float,
                    series_delta: float, tiny: float, g_coefficients: np.ndarray) -> np.ndarray:
    """Irradiance for unit strength, shape (N,), of a line light at receivers p, n (N, 3).

    ``frame`` is the light's (e, L, u, 1/L, 1/L², (n_L × e)/L², (b − a) − e), ``scale`` its
    w, 2R or 1, and the last four are line.py's ``_CANCEL_RATIO``, ``_SERIES_DELTA``, ``_TINY``
    and ``_G`` (as an array), as in :meth:`radiometry.lights.line.LineLight._unit_irradiance`.
    """
    _load()
    e, length, u, inv_length, inv_length2, m, e_lo = frame
    out = np.empty(p.shape[0])
    vec = np.ascontiguousarray
    _line_irradiance(vec(p), vec(n), vec(start, dtype=np.float64), vec(end, dtype=np.float64),
                     vec(e, dtype=np.float64), vec(e_lo, dtype=np.float64), float(length),
                     vec(u, dtype=np.float64),
                     float(inv_length), float(inv_length2), vec(m, dtype=np.float64),
                     PROFILES[profile], SIDES[sides], float(scale), float(cancel_ratio),
                     float(series_delta), float(tiny), vec(g_coefficients, dtype=np.float64),
                     out)
    return out
