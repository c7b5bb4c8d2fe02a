"""Compiled closed forms (the optional ``fast`` extra: numba).

Lambert's contour sum for polygon lights, and the disk light's vector form and segment contour,
one receiver at a time in compiled code, with the same formulas, in the same order, as the numpy
paths in :mod:`radiometry.lights.polygon` and :mod:`radiometry.lights.disk` (frame change,
corner heights, Sutherland–Hodgman at the receiver's horizon with the chords of the horizon
line, the edge term β n·unit(a × b)). Per receiver they return the closed form's value and how
much it amplifies its terms' rounding (polygon) or whether the quadrature is needed (disk), so
that the numpy path redoes exactly those receivers. Without numba installed, ``AVAILABLE`` is
False and nothing here is used.
"""

from __future__ import annotations

import importlib.util
import math
import os

import numpy as np

__all__ = ["AVAILABLE", "MIN_RECEIVERS", "enabled", "load", "load_into", "compile_functions",
           "polygon_contour", "disk_contour"]

#: Whether numba is installed (an optional extra: the numpy path is the reference and works
#: without it). It is imported by :func:`load`, on the first call of a compiled path: importing
#: it costs ~0.25 s, which a process that never takes that path should not pay.
AVAILABLE = importlib.util.find_spec("numba") is not None
numba = None

#: Receivers from which the compiled kernels are used. The first call in a process loads them
#: (~0.5 s from numba's cache, ~7 s to compile them the first time), which only large inputs
#: repay; 10^6 receivers then take 0.2 s instead of 0.3 s (polygons) or 0.12 s instead of
#: 0.3 s (disk) [1].
MIN_RECEIVERS = 262144

#: sides → code for the kernel.
SIDES = {"front": 0, "back": 1, "both": 2}


#: Environment variable that switches the compiled path off when set to ``0`` (or ``off``,
#: ``false``, ``no``): every light then runs its numpy path, numba installed or not. Read at
#: each call, so that a test or a process can change it.
SWITCH = "RADIOMETRY_COMPILED"


def enabled(count: int) -> bool:
    """Whether ``count`` receivers are evaluated by the compiled kernels."""
    return (AVAILABLE and count >= MIN_RECEIVERS
            and os.environ.get(SWITCH, "1").strip().lower() not in ("0", "off", "false", "no"))


#: Dekker's splitting constant 2^27 + 1 for float64 (as :data:`radiometry.exact.SPLITTER`).
SPLITTER = 134217729.0


def _two_sum(a, b):  # pragma: no cover - compiled
    """a + b = s + e exactly (Knuth's TwoSum), s the rounded sum; as exact.two_sum."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _split(a):  # pragma: no cover - compiled
    """a = hi + lo, each with at most 26 significant bits; as exact._split."""
    c = SPLITTER * a
    hi = c - (c - a)
    return hi, a - hi


def _two_product(a, b):  # pragma: no cover - compiled
    """a · b = p + e exactly (Dekker's TwoProduct, no fused multiply-add); as
    exact.two_product."""
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _edge_term(ax, ay, bx, by, ex, ey, pz, nx, ny, nz):  # pragma: no cover - compiled
    """β n·unit(a × b) for the edge a → b of z = 0 seen from (0, 0, pz); as polygon._edge_term."""
    cz = ax * by - ay * bx
    cn = math.sqrt(pz * pz * (ex * ex + ey * ey) + cz * cz)
    if not cn > 0.0:
        return 0.0
    beta = math.atan2(cn, ax * bx + ay * by + pz * pz)
    return beta * ((pz * (nx * ey - ny * ex) + nz * cz) / cn)


def _edge_term_size(ax, ay, bx, by, ex, ey, pz, nx, ny, nz):  # pragma: no cover - compiled
    """(term, rounding magnitude) of the edge a → b; as polygon._edge_term (same order)."""
    cz = ax * by - ay * bx
    cn = math.sqrt(pz * pz * (ex * ex + ey * ey) + cz * cz)
    if not cn > 0.0:
        return 0.0, 0.0
    beta = math.atan2(cn, ax * bx + ay * by + pz * pz)
    scale = beta / cn
    parts = abs(pz) * (abs(nx * ey) + abs(ny * ex)) + abs(nz) * (abs(ax * by) + abs(ay * bx))
    return scale * (pz * (nx * ey - ny * ex) + nz * cz), scale * parts


def _local(p, n, k, origin, frame):  # pragma: no cover - compiled
    """Receiver k's point relative to ``origin`` and its normal in the light's frame, as
    polygon.to_frame (same products, same order)."""
    dx = p[k, 0] - origin[0]
    dy = p[k, 1] - origin[1]
    dz = p[k, 2] - origin[2]
    px = dx * frame[0, 0] + dy * frame[0, 1] + dz * frame[0, 2]
    py = dx * frame[1, 0] + dy * frame[1, 1] + dz * frame[1, 2]
    pz = dx * frame[2, 0] + dy * frame[2, 1] + dz * frame[2, 2]
    nx = n[k, 0] * frame[0, 0] + n[k, 1] * frame[0, 1] + n[k, 2] * frame[0, 2]
    ny = n[k, 0] * frame[1, 0] + n[k, 1] * frame[1, 1] + n[k, 2] * frame[1, 2]
    nz = n[k, 0] * frame[2, 0] + n[k, 1] * frame[2, 1] + n[k, 2] * frame[2, 2]
    return px, py, pz, nx, ny, nz


def _emits(sides, pz):  # pragma: no cover - compiled
    """Whether the light's emitting side (``SIDES`` code) faces a receiver at height pz."""
    if sides == 0:
        return pz > 0.0
    if sides == 1:
        return pz < 0.0
    return pz != 0.0


def _polygon_contour(p, n, vx, vy, frame, centroid, sides, convex, far2, off_plane,
                     plane_ulps, e, amp, far):  # pragma: no cover - compiled
    """For every receiver: e = (−½ or ½)·contour sum (0 where nothing emits towards it, in the
    light's plane included: |pz| <= off_plane + plane_ulps·2^-53·(|px| + |py| + |pz|), as
    polygon._Loop.in_plane_band), the sum's amplification of its terms' rounding (their
    rounding magnitudes, as polygon._edge_term; 0 where nothing emits), and whether it is
    farther than the far-field radius (far2 its square)."""
    m = vx.size
    for k in numba.prange(p.shape[0]):
        px, py, pz, nx, ny, nz = _local(p, n, k, centroid, frame)
        e[k] = 0.0
        amp[k] = 0.0
        far[k] = False
        band = (abs(px) + abs(py) + abs(pz)) * (plane_ulps * 2.0**-53) + off_plane
        if not _emits(sides, pz) or abs(pz) <= band:
            continue
        hmin = math.inf
        hmax = -math.inf
        for i in range(m):
            h = nx * (vx[i] - px) + ny * (vy[i] - py) - nz * pz
            hmin = min(hmin, h)
            hmax = max(hmax, h)
        if not hmax > 0.0:
            continue
        total = 0.0
        mag = 0.0
        if hmin >= 0.0:
            for i in range(m):
                j = (i + 1) % m
                t, size = _edge_term_size(vx[i] - px, vy[i] - py, vx[j] - px, vy[j] - py,
                                          vx[j] - vx[i], vy[j] - vy[i], pz, nx, ny, nz)
                total += t
                mag += size
        else:
            pend_x = pend_y = first_x = first_y = 0.0
            pending = orphan = False
            for i in range(m):
                j = (i + 1) % m
                ax, ay = vx[i] - px, vy[i] - py
                bx, by = vx[j] - px, vy[j] - py
                hi = nx * ax + ny * ay - nz * pz
                hj = nx * bx + ny * by - nz * pz
                ina, inb = hi >= 0.0, hj >= 0.0
                cross = ina != inb
                tt = hi / (hi - hj) if cross else 0.0
                xx = ax + tt * (bx - ax)
                xy = ay + tt * (by - ay)
                sx, sy = (ax, ay) if ina else (xx, xy)
                tx, ty = (bx, by) if inb else (xx, xy)
                term, size = _edge_term_size(sx, sy, tx, ty, tx - sx, ty - sy, pz, nx, ny, nz)
                total += term
                mag += size
                exit_ = cross and ina
                entry = cross and inb
                if convex:
                    if exit_:
                        pend_x, pend_y = xx, xy
                    if entry:
                        first_x, first_y = xx, xy
                    continue
                close = entry and pending
                if close:
                    term, size = _edge_term_size(pend_x, pend_y, xx, xy, xx - pend_x,
                                                 xy - pend_y, pz, nx, ny, nz)
                    total += term
                    mag += size
                if entry and not pending and not orphan:
                    first_x, first_y = xx, xy
                    orphan = True
                pending = (pending and not close) or exit_
                if exit_:
                    pend_x, pend_y = xx, xy
            if convex or (pending and orphan):
                term, size = _edge_term_size(pend_x, pend_y, first_x, first_y,
                                             first_x - pend_x, first_y - pend_y, pz, nx, ny, nz)
                total += term
                mag += size
        e[k] = (-0.5 if pz > 0.0 else 0.5) * total
        amp[k] = mag / abs(total) if total != 0.0 else math.inf
        far[k] = px * px + py * py + pz * pz >= far2


def _disk_vector_form(big_r, px, py, pz, nx, ny, nz, rho2, pz2):  # pragma: no cover - compiled
    """(t1, t2, |t2x| + |t2y|) of E/(π Le) for a disk wholly above the receiver's plane; as
    disk._vector_form."""
    rho = math.sqrt(rho2)
    a = pz2 + rho2 + big_r * big_r
    b = math.sqrt(pz2 + (rho - big_r) ** 2) * math.sqrt(pz2 + (rho + big_r) ** 2)
    c = pz2 + (rho - big_r) * (rho + big_r)       # |C| <= B to rounding (as disk._vector_form)
    if c > 0.0:
        f_par = 2.0 * big_r ** 2 * pz2 / (b * (b + abs(c)))
    else:
        f_par = (b - c) / (2.0 * b)
    t1 = -nz * f_par
    scale = 2.0 * big_r ** 2 * pz / (b * (a + b))
    t2 = -scale * (nx * px + ny * py)
    return t1, t2, scale * (abs(nx * px) + abs(ny * py))


def _disk_half_angle(t, u, cos_m, sin_m, rho, big_r):  # pragma: no cover - compiled
    """(cos θ/2, sin θ/2) of the chord's end at t; as the one in disk._segment_contour."""
    dx = u * cos_m - t * sin_m
    y = u * sin_m + t * cos_m
    if rho + dx >= 0.0:
        cc, ss = (big_r + rho) + dx, y
    else:
        sgn = 1.0 if y >= 0.0 else -1.0
        cc, ss = sgn * y, sgn * ((big_r - rho) - dx)
    norm = math.sqrt(cc * cc + ss * ss)
    return cc / norm, ss / norm


def _disk_segment_contour(big_r, px, py, pz, nx, ny, nz, rho, a, b, alpha, h0, s_r,
                          w):  # pragma: no cover - compiled
    """(E, amplification) of the circular segment by its contour; as disk._segment_contour."""
    k = 2.0 * big_r * rho
    on_axis = rho == 0.0
    cos_psi = 1.0 if on_axis else px / rho
    sin_psi = 0.0 if on_axis else py / rho
    sin_a = w / s_r
    cos_a = -h0 / s_r
    # The chord's ends from the receiver's foot, u ŝ + t t̂ in the frame turned by ψ, the roots
    # t1 < t2 of |(ρ, 0) + u ŝ + t t̂| = R (t1 t2 = C); as disk._segment_contour.
    s = math.sqrt(nx * nx + ny * ny)
    if on_axis:
        cos_m, sin_m = nx / s, ny / s
    else:
        cos_m, sin_m = (px * nx + py * ny) / (rho * s), (px * ny - py * nx) / (rho * s)
    u = nz * pz / s
    half = w / s
    c_t = (rho - big_r) * (rho + big_r) + u * (2.0 * rho * cos_m + u)
    q = rho * sin_m
    big = q + half if q >= 0.0 else q - half
    small = c_t / big if big != 0.0 else 0.0
    t1, t2 = (small, big) if q >= 0.0 else (big, small)
    c1, s1 = _disk_half_angle(t1, u, cos_m, sin_m, rho, big_r)
    c2, s2 = _disk_half_angle(t2, u, cos_m, sin_m, rho, big_r)
    # θ2 kept in (−π, π]; the half angles of θ2 + 2πm by the sign (−1)^m; as disk.
    m = math.floor((2.0 * math.atan2(s1, c1) + 2.0 * alpha - 2.0 * math.atan2(s2, c2))
                   / (2.0 * math.pi) + 0.5)
    flip = 1.0 - 2.0 * (m % 2.0)
    c2, s2 = flip * c2, flip * s2
    amk = pz * pz + (rho - big_r) ** 2
    x_arg = amk * cos_a + 2.0 * k * s2 * s1
    j_arc = 2.0 / b * math.atan2(b * sin_a, x_arg)
    # ∫ sin θ / D = log(D2/D1)/k, D_i sums of non-negative terms; log1p near D2/D1 = 1.
    d1 = amk + 2.0 * k * s1 ** 2
    d2 = amk + 2.0 * k * s2 ** 2
    ratio = 2.0 * sin_m * sin_a / d1
    x = k * ratio
    if abs(x) > 0.5:
        k_sin = math.log(d2 / d1) / k
    elif abs(x) < 1e-300:
        k_sin = ratio
    else:
        k_sin = ratio * (math.log1p(x) / x)
    sv = b / amk
    re = (c1 * c2 + sv * sv * s1 * s2) * cos_a + sv * sin_a * sin_a
    im1 = sin_a * 2.0 * (c1 * c2 - sv * s1 * s2) / (b + amk)
    ang = math.atan2(k * im1, re)
    dev = 2.0 * ang / k if k > 0.0 else 2.0 * im1 / re
    k_cos = k * b * j_arc / (b * (a + b)) + dev
    gx, gy = nx * pz - nz * px, ny * pz - nz * py
    g_r = gx * cos_psi + gy * sin_psi
    g_t = -gx * sin_psi + gy * cos_psi
    n_rho = nx * cos_psi + ny * sin_psi
    c0 = big_r * (nz * (big_r - rho) + n_rho * pz)
    # The rim or the axis form, whichever's terms cancel less; as disk._segment_contour.
    axis_1 = nz * big_r ** 2 * j_arc
    axis_2 = big_r * g_r * k_cos
    size = abs(axis_1) + abs(axis_2)
    arc = axis_1 + axis_2
    if k > 0.0:
        rim_1 = c0 * j_arc
        rim_2 = -big_r * g_r * (2.0 * alpha - amk * j_arc) / k
        if abs(rim_1) + abs(rim_2) < size:
            size = abs(rim_1) + abs(rim_2)
            arc = rim_1 + rim_2
    sin_term = big_r * g_t * k_sin
    arc = arc + sin_term
    size += abs(sin_term)
    # The chord's term is −β|n| (a × b ∥ n), |a × b| = 2R sin α pz|n|/s, (a − p)·(b − p) =
    # u² + C + pz²; as disk._segment_contour.
    norm = math.sqrt(s * s + nz * nz)
    dist = pz * norm / s
    chord = -norm * math.atan2(2.0 * half * dist, dist * dist + c_t)
    total = arc + chord
    size += abs(chord)
    amp = size / abs(total) if total != 0.0 else math.inf
    return -0.5 * total, amp


def _disk_quadrature(big_r, px, py, pz, cp, sp, alpha, h0, s_r, is_cut, t01, wt, xv,
                     wv):  # pragma: no cover - compiled
    """The θ–v product rule of disk._segment_quadrature_block for one receiver."""
    nt = t01.size
    nv = xv.size
    m = nv // 2
    first = m + nv % 2                      # the positive v nodes start here
    sa, ca = math.sin(0.5 * alpha), math.cos(0.5 * alpha)
    q1_factor = 2.0 * (px * sp - py * cp)
    total = 0.0
    for i in range(nt):
        half = 0.5 * alpha * t01[i]
        sh, ch = math.sin(half), math.cos(half)
        ct = 1.0 - 2.0 * sh * sh
        st = 2.0 * sh * ch
        if is_cut:
            shm = math.sin(0.5 * alpha * t01[nt - 1 - i])     # the mirrored node's sin(θ/2)
            hx = 2.0 * s_r * shm * (sa * ch + ca * sh)
        else:
            hx = h0 + s_r * ct
        xc = big_r * ct * cp - px
        yc = big_r * ct * sp - py
        rs = big_r * st
        q0 = xc * xc + yc * yc + pz * pz
        q1 = rs * q1_factor
        q2 = rs * rs
        inner = 0.0
        for j in range(first, nv):
            v = xv[j]
            sq = q2 * (v * v) + q0
            t = q1 * v
            plus = sq + t
            minus = sq - t
            inner += (1.0 / (plus * plus) + 1.0 / (minus * minus)) * wv[j]
        if nv % 2:
            inner += wv[m] / (q0 * q0)
        total += hx * st * st * inner * wt[i]
    return pz * big_r ** 2 * alpha * total


def _disk_contour(p, n, center, frame, big_r, sides, far2, cancellation, contour_limit,
                  far_contour_limit, sliver, tiers, theta_orders, theta_alpha_max, theta_caps,
                  segment_tiers, t01s, wts, xvs, wvs, n_theta, n_v, plane_ulps, e,
                  redo):  # pragma: no cover - compiled
    """Per receiver, disk._unit_irradiance: the vector form, or the segment's contour, or where
    those cancel too much the θ–v quadrature (``tiers`` the lower distance ratios of the far
    rules: far tier t with θ order j is row t·len(theta_orders) + j of t01s, wts, xvs, wvs,
    j at most theta_caps[t]; ``segment_tiers`` those of the near segments' rules, the rows
    after them; each row padded, its first n_theta or n_v entries the rule); e not yet clamped
    at 0. A sliver
    (gap < sliver·s_R) is left to the numpy path, which recomputes its gap in double-double:
    redo is True there. Receivers within plane_ulps units of rounding of |p − c|₁ of the
    disk's plane are in it (0), as disk._unit_irradiance."""
    for k in numba.prange(p.shape[0]):
        px, py, pz, nx, ny, nz = _local(p, n, k, center, frame)
        e[k] = 0.0
        redo[k] = False
        band = (abs(px) + abs(py) + abs(pz)) * (plane_ulps * 2.0**-53)
        if not _emits(sides, pz) or abs(pz) <= band:
            continue
        if pz < 0.0:
            nz = -nz
        pz = abs(pz)
        h0 = -(nx * px + ny * py + nz * pz)
        s_n = math.sqrt(nx * nx + ny * ny)
        s_r = big_r * s_n                             # as disk._unit_irradiance
        # cos φ0, sin φ0 as (nx, ny)/s, not through atan2; as disk._unit_irradiance.
        cphi = nx / s_n if s_n > 0.0 else 1.0
        sphi = ny / s_n if s_n > 0.0 else 0.0
        rho2 = px * px + py * py
        pz2 = pz * pz
        far = rho2 + pz2 >= far2
        quad = False
        cut = False
        alpha = math.pi
        seg = -1
        if h0 >= s_r:
            t1, t2, t2_terms = _disk_vector_form(big_r, px, py, pz, nx, ny, nz, rho2, pz2)
            if far and abs(t1) + t2_terms > cancellation * abs(t1 + t2):
                quad = True
            else:
                e[k] = math.pi * (t1 + t2)
        elif h0 > -s_r:
            if s_r + h0 < sliver * s_r:
                redo[k] = True
                continue
            cut = True
            w = math.sqrt(max((s_r - h0) * (s_r + h0), 0.0))    # s_R sin α
            al = math.atan2(w, -h0)
            rho = math.sqrt(rho2)
            b = math.sqrt(pz2 + (rho - big_r) ** 2) * math.sqrt(pz2 + (rho + big_r) ** 2)
            a = pz2 + rho2 + big_r * big_r
            val, amp = _disk_segment_contour(big_r, px, py, pz, nx, ny, nz, rho, a, b, al, h0,
                                             s_r, w)
            e[k] = val
            half_chord = big_r * math.sin(al)
            mx = big_r * math.cos(al) * cphi - px
            my = big_r * math.cos(al) * sphi - py
            seen2 = mx * mx + my * my + pz2
            if al <= 0.5 * math.pi:
                for t in range(segment_tiers.size):
                    if seen2 >= (segment_tiers[t] * half_chord) ** 2:
                        seg = t
                        break
            if far:
                quad = amp > far_contour_limit
            else:
                quad = seg >= 0 and amp > contour_limit
            alpha = al
        if not quad:
            continue
        if not far:
            r = tiers.size * theta_orders.size + seg    # the near segment's rule of its tier
        else:
            ratio = math.sqrt(rho2 + pz2) / big_r
            t_far = -1
            for t in range(tiers.size):
                if ratio >= tiers[t]:
                    t_far = t
            if t_far < 0:
                continue
            # The θ order the segment needs, as disk._theta_order, capped at its tier's.
            a = 2.0 * math.log(ratio) / max(alpha, 1e-300)
            need = 8.5 / math.log10(a + math.sqrt(1.0 + a * a))
            j = 0
            while j < theta_orders.size and (theta_orders[j] < need
                                             or theta_alpha_max[j] < alpha):
                j += 1
            r = t_far * theta_orders.size + min(j, theta_caps[t_far])
        h0w = (n[k, 0] * (center[0] - p[k, 0]) + n[k, 1] * (center[1] - p[k, 1])
               + n[k, 2] * (center[2] - p[k, 2]))
        e[k] = _disk_quadrature(big_r, px, py, pz, cphi, sphi, alpha, h0w, s_r, cut,
                                t01s[r, :n_theta[r]], wts[r, :n_theta[r]], xvs[r, :n_v[r]],
                                wvs[r, :n_v[r]])



_INLINE = {"inline": "always"}
_PARALLEL = {"parallel": True}
#: This module's functions in the order they are compiled (callees first): the error-free
#: transformations (shared by the kernels of _compiled_line and _compiled_delta), the polygon
#: contour, the disk.
_KERNELS = (
    ("_two_sum", _INLINE),
    ("_split", _INLINE),
    ("_two_product", _INLINE),
    ("_edge_term", _INLINE),
    ("_edge_term_size", _INLINE),
    ("_local", _INLINE),
    ("_emits", _INLINE),
    ("_polygon_contour", _PARALLEL),
    ("_disk_vector_form", _INLINE),
    ("_disk_half_angle", _INLINE),
    ("_disk_segment_contour", _INLINE),
    ("_disk_quadrature", {}),
    ("_disk_contour", _PARALLEL),
)


def compile_functions(namespace: dict, kernels: tuple) -> None:
    """Replace each (name, options) of ``kernels`` in a module's ``namespace`` by its compiled
    form, ``numba.njit(cache=True, **options)``; numba must be loaded."""
    for name, options in kernels:
        namespace[name] = numba.njit(cache=True, **options)(namespace[name])


def load_into(namespace: dict, kernels: tuple) -> None:
    """For another module of kernels: :func:`load`, then bind numba and the compiled error-free
    transformations in its ``namespace`` and compile its ``kernels`` (as
    :func:`compile_functions`)."""
    load()
    namespace["_two_sum"], namespace["_two_product"] = _two_sum, _two_product
    compile_functions(namespace, kernels)
    namespace["numba"] = numba


def load() -> None:
    """Import numba and compile (or load from its cache) this module's kernels, once."""
    global numba
    if numba is None:
        import numba as module

        numba = module
        compile_functions(globals(), _KERNELS)

def polygon_contour(p: np.ndarray, n: np.ndarray, vx: np.ndarray, vy: np.ndarray,
                    frame: np.ndarray, centroid: np.ndarray, sides: str, convex: bool,
                    far2: float, off_plane: float = 0.0, plane_ulps: float = 16.0
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(e, amplification, far) of :func:`_polygon_contour` for receivers p, n (N, 3); receivers
    within off_plane + plane_ulps units of rounding of |p − centroid|₁ of the light's plane
    are in it (see ``polygon.PLANE_ULPS``)."""
    load()
    e = np.empty(p.shape[0])
    amp = np.empty(p.shape[0])
    far = np.empty(p.shape[0], dtype=np.bool_)
    _polygon_contour(np.ascontiguousarray(p), np.ascontiguousarray(n), vx, vy, frame, centroid,
                     SIDES[sides], convex, far2, float(off_plane), float(plane_ulps), e, amp,
                     far)
    return e, amp, far


def disk_contour(p: np.ndarray, n: np.ndarray, center: np.ndarray, frame: np.ndarray,
                 big_r: float, sides: str, far2: float, cancellation: float,
                 contour_limit: float, far_contour_limit: float, sliver: float, rules: list,
                 theta_orders: np.ndarray, theta_alpha_max: np.ndarray, theta_rules: list,
                 theta_caps: np.ndarray, segment_rules: list,
                 plane_ulps: float = 16.0) -> tuple[np.ndarray, np.ndarray]:
    """Unit irradiance of the disk (not yet clamped at 0) for receivers p, n (N, 3), and the
    receivers left to the numpy path (slivers, see ``disk.SLIVER_RATIO``); ``rules`` the
    far-field tiers (lower ratio, θ nodes on [0, 1], θ weights, v nodes, v weights), of which
    the θ rule is replaced by theta_rules[j] (θ order theta_orders[j], for segments of
    half-angle up to theta_alpha_max[j], j <= theta_caps[tier])
    for a segment that needs fewer nodes, and ``segment_rules`` the near segments' tiers (lower
    ratio in the segment's radii, then the same), as in :mod:`radiometry.lights.disk`."""
    load()
    e = np.empty(p.shape[0])
    redo = np.empty(p.shape[0], dtype=np.bool_)
    every = [(t01, wt, r[3], r[4]) for r in rules for t01, wt in theta_rules] \
        + [r[1:] for r in segment_rules]
    tiers = np.array([r[0] for r in rules])
    segment_tiers = np.array([r[0] for r in segment_rules])
    _disk_contour(np.ascontiguousarray(p), np.ascontiguousarray(n), center, frame, big_r,
                  SIDES[sides], far2, cancellation, contour_limit, far_contour_limit, sliver,
                  tiers, theta_orders.astype(np.float64), theta_alpha_max,
                  theta_caps.astype(np.int64),
                  segment_tiers, *_padded(every), float(plane_ulps), e, redo)
    return e, redo


def _padded(rules: list) -> tuple[np.ndarray, ...]:
    """(θ nodes, θ weights, v nodes, v weights) of every rule as rows of four zero-padded 2D
    arrays, and the θ and v orders (a tuple of arrays indexed at run time costs the compiler
    minutes)."""
    n_theta = np.array([r[0].size for r in rules], dtype=np.int64)
    n_v = np.array([r[2].size for r in rules], dtype=np.int64)
    out = []
    for k, size in ((0, n_theta.max()), (1, n_theta.max()), (2, n_v.max()), (3, n_v.max())):
        a = np.zeros((len(rules), size))
        for i, r in enumerate(rules):
            a[i, :r[k].size] = r[k]
        out.append(a)
    return (*out, n_theta, n_v)
