"""Compiled closed forms (the optional ``fast`` extra: numba).

Lambert's contour sum for polygon lights, one receiver at a time in compiled code, with the
same formulas, in the same order, as the numpy path in :mod:`radiometry.lights.polygon`
(frame change, corner heights, Sutherland–Hodgman at the receiver's horizon with the chords of
the horizon line, the edge term β n·unit(a × b)); it returns, per receiver, the contour's value
and how much it amplifies its terms' rounding, so that the numpy path can redo exactly the
receivers beyond its limits (quadrature or the near-plane rearrangement). Without numba
installed, ``AVAILABLE`` is False and nothing here is used.
"""

from __future__ import annotations

import math

import numpy as np

try:  # an optional extra: the numpy path is the reference and works without it
    import numba
except ImportError:  # pragma: no cover - depends on the environment
    numba = None

__all__ = ["AVAILABLE", "polygon_contour"]

AVAILABLE = numba is not None

#: sides → code for the kernel.
SIDES = {"front": 0, "back": 1, "both": 2}


def _edge_term(ax, ay, bx, by, ex, ey, pz, nx, ny, nz):  # pragma: no cover - compiled
    """β n·unit(a × b) for the edge a → b of z = 0 seen from (0, 0, pz); as polygon._edge_term."""
    cz = ax * by - ay * bx
    cn = math.sqrt(pz * pz * (ex * ex + ey * ey) + cz * cz)
    if not cn > 0.0:
        return 0.0
    beta = math.atan2(cn, ax * bx + ay * by + pz * pz)
    return beta * ((pz * (nx * ey - ny * ex) + nz * cz) / cn)


def _polygon_contour(p, n, vx, vy, frame, centroid, sides, convex, far2, e, amp,
                     far):  # pragma: no cover - compiled
    """For every receiver: e = (−½ or ½)·contour sum (0 where nothing emits towards it), the
    sum's amplification of its terms' rounding (0 where nothing emits), and whether it is
    farther than the far-field radius (far2 its square)."""
    m = vx.size
    for k in numba.prange(p.shape[0]):
        dx = p[k, 0] - centroid[0]
        dy = p[k, 1] - centroid[1]
        dz = p[k, 2] - centroid[2]
        px = dx * frame[0, 0] + dy * frame[0, 1] + dz * frame[0, 2]
        py = dx * frame[1, 0] + dy * frame[1, 1] + dz * frame[1, 2]
        pz = dx * frame[2, 0] + dy * frame[2, 1] + dz * frame[2, 2]
        nx = n[k, 0] * frame[0, 0] + n[k, 1] * frame[0, 1] + n[k, 2] * frame[0, 2]
        ny = n[k, 0] * frame[1, 0] + n[k, 1] * frame[1, 1] + n[k, 2] * frame[1, 2]
        nz = n[k, 0] * frame[2, 0] + n[k, 1] * frame[2, 1] + n[k, 2] * frame[2, 2]
        e[k] = 0.0
        amp[k] = 0.0
        far[k] = False
        if sides == 0:
            emits = pz > 0.0
        elif sides == 1:
            emits = pz < 0.0
        else:
            emits = pz != 0.0
        if not emits:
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
                t = _edge_term(vx[i] - px, vy[i] - py, vx[j] - px, vy[j] - py,
                               vx[j] - vx[i], vy[j] - vy[i], pz, nx, ny, nz)
                total += t
                mag += abs(t)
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
                term = _edge_term(sx, sy, tx, ty, tx - sx, ty - sy, pz, nx, ny, nz)
                total += term
                mag += abs(term)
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
                    term = _edge_term(pend_x, pend_y, xx, xy, xx - pend_x, xy - pend_y,
                                      pz, nx, ny, nz)
                    total += term
                    mag += abs(term)
                if entry and not pending and not orphan:
                    first_x, first_y = xx, xy
                    orphan = True
                pending = (pending and not close) or exit_
                if exit_:
                    pend_x, pend_y = xx, xy
            if convex or (pending and orphan):
                term = _edge_term(pend_x, pend_y, first_x, first_y, first_x - pend_x,
                                  first_y - pend_y, pz, nx, ny, nz)
                total += term
                mag += abs(term)
        e[k] = (-0.5 if pz > 0.0 else 0.5) * total
        amp[k] = mag / abs(total) if total != 0.0 else math.inf
        far[k] = px * px + py * py + pz * pz >= far2


if AVAILABLE:
    _edge_term = numba.njit(cache=True, inline="always")(_edge_term)
    _polygon_contour = numba.njit(cache=True, parallel=True)(_polygon_contour)


def polygon_contour(p: np.ndarray, n: np.ndarray, vx: np.ndarray, vy: np.ndarray,
                    frame: np.ndarray, centroid: np.ndarray, sides: str, convex: bool,
                    far2: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(e, amplification, far) of :func:`_polygon_contour` for receivers p, n (N, 3)."""
    e = np.empty(p.shape[0])
    amp = np.empty(p.shape[0])
    far = np.empty(p.shape[0], dtype=np.bool_)
    _polygon_contour(np.ascontiguousarray(p), np.ascontiguousarray(n), vx, vy, frame, centroid,
                     SIDES[sides], convex, far2, e, amp, far)
    return e, amp, far
