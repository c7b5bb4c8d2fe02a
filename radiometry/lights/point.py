"""Isotropic point light, with inverse-square or OpenGL fixed-function distance attenuation.

Notes
-----
A point light of intensity I [W sr^-1] at position x_L gives a Lambertian receiver at p with unit
normal n the irradiance

.. math:: E = I\\,\\frac{\\max(\\mathbf n\\cdot\\mathbf d, 0)}{d^3}, \\qquad
          \\mathbf d = \\mathbf x_L - \\mathbf p,\\ d = \\lVert\\mathbf d\\rVert ,

the inverse-square law times Lambert's cosine. With the OpenGL fixed-function attenuation the
1/d² factor is replaced by 1/(k_c + k_l d + k_q d²) (OpenGL 2.1 specification, §2.14.1,
"Lighting"); (k_c, k_l, k_q) = (0, 0, 1) is the physical law.

Numerical form. The receiver cosine is the only ill-conditioned factor: at grazing incidence
n·d is a small difference of products of O(d) terms, and plain float64 arithmetic leaves an
absolute error of about 1e-16·d, i.e. a relative error of 1e-16/cos θ. Wherever
|n·d| < d/64 the dot product is recomputed in double-double arithmetic from the raw inputs
(error-free subtraction and products, Ogita, Rump and Oishi's Dot2), which keeps the full float64
relative precision down to cos θ ≈ 1e-16 and decides the sign (front or back) correctly. The
other points need no correction: their relative error is below 64 × 3.3e-16 ≈ 2e-14.

Compiled path. With the optional ``fast`` extra (numba) and at least
``_compiled.MIN_RECEIVERS`` receivers, the same formulas in the same order (the double-double
cosine included) run in compiled code (:mod:`radiometry.lights._compiled_delta`), one receiver
at a time; both are tested against the same 30-digit references, and against each other within
the rounding bound of the formulas in ulps (numpy's vector loops and LLVM may round a
transcendental function differently on CPUs with and without AVX-512 or FMA).

References
----------
Segal, M. and Akeley, K. *The OpenGL Graphics System: A Specification*, version 2.1, 2006,
§2.14.1 (lighting equation, attenuation factor).
Ogita, T., Rump, S. M. and Oishi, S. "Accurate sum and dot product." *SIAM J. Sci. Comput.*
26(6), 1955–1988, 2005. doi:10.1137/030601818
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from radiometry.exact import dot_difference
from radiometry.lights import _compiled, _compiled_delta
from radiometry.lights.base import apply_spectrum, receiver_rule, spectrum
from radiometry.vectors import MAX_DELTA_COORDINATE, as_position

__all__ = ["PointLight"]

FloatArray = NDArray[np.float64]

# Points whose |cos| is below this fraction get the double-double dot product.
GRAZING = 1.0 / 64.0


def refine_grazing(c: FloatArray, scale: FloatArray, n: FloatArray, a: FloatArray,
                   p: FloatArray, work: FloatArray, mask: NDArray[np.bool_]) -> None:
    """Recompute c = n·(a − p) in double-double where |c| < scale/64, in place.

    ``work`` (two rows of the chunk length) and ``mask`` are scratch buffers.
    """
    np.abs(c, out=work[0])
    np.multiply(scale, GRAZING, out=work[1])
    np.less(work[0], work[1], out=mask)
    if mask.any():
        idx = np.flatnonzero(mask)
        c[idx] = dot_difference(n[idx], a, p[idx])


def row_sum(a: FloatArray, out: FloatArray) -> FloatArray:
    """Sum of the three columns of a (k, 3) array into ``out`` (k,)."""
    np.add(a[:, 0], a[:, 1], out=out)
    out += a[:, 2]
    return out


# Receivers are processed in chunks of this many rows: the temporaries are reused, which is
# faster than whole-array temporaries of 10^6 rows, and each chunk is long enough that the
# per-call overhead (paid with the interpreter lock held) stays small beside the work when two
# threads share the chunks (point and spot lights: 131072 measured best, against 16384–131072).
CHUNK = 131072

# Large inputs are split into one block per core, evaluated in threads (numpy releases the GIL
# inside its loops). Each block writes its own slice of the output: the result does not depend
# on the split.
WORKERS = max(1, min(os.cpu_count() or 1, 8))
_pool: tuple[int, ThreadPoolExecutor] | None = None   # (pid that made it, pool)


def run_in_blocks(count: int, block: Callable[[int, int], None],
                  granularity: int = CHUNK) -> None:
    """Call ``block(start, stop)`` over [0, count) in up to WORKERS threads (the bounds are
    multiples of ``granularity``)."""
    global _pool
    chunks = -(-count // granularity)
    workers = min(WORKERS, chunks // 2)
    if workers < 2:
        block(0, count)
        return
    if _pool is None or _pool[0] != os.getpid():   # a forked child needs threads of its own
        _pool = (os.getpid(), ThreadPoolExecutor(max_workers=WORKERS,
                                                 thread_name_prefix="radiometry"))
    per = -(-chunks // workers) * granularity
    bounds = [(s, min(s + per, count)) for s in range(0, count, per)]
    for f in [_pool[1].submit(block, s, e) for s, e in bounds]:
        f.result()

def map_blocks(fn: Callable[[FloatArray, FloatArray], FloatArray], p: FloatArray,
               n: FloatArray, size: int) -> FloatArray:
    """``fn(p[i:j], n[i:j])`` for blocks of ``size`` rows, spread over threads by
    :func:`run_in_blocks`; the results gathered into one (N,) array."""
    out = np.empty(p.shape[0])

    def block(start: int, stop: int) -> None:
        for i in range(start, stop, size):
            j = min(i + size, stop)
            out[i:j] = fn(p[i:j], n[i:j])

    run_in_blocks(p.shape[0], block)
    return out


Cone = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], None]


def delta_irradiance(position: FloatArray, p: FloatArray, n: FloatArray,
                     attenuation: str | tuple[float, float, float],
                     cone: Cone | None = None) -> FloatArray:
    """Irradiance [W m^-2] per unit intensity from a point emitter at ``position``, shape (N,).

    Parameters
    ----------
    position : ndarray, shape (3,)
        The emitter [m].
    p, n : ndarray, shape (N, 3)
        Receivers [m] and their unit normals [1].
    attenuation : "inverse_square" or (kc, kl, kq)
        Distance law (see :class:`PointLight`).
    cone : callable, optional
        ``cone(d, r, p, c)`` multiplies ``c`` (k,) in place by the relative intensity towards
        each receiver, given d = position − p (k, 3) [m], r = |d| (k,) [m] and the receivers p
        (a spot light's cone).

    Notes
    -----
    Receivers at the emitter's position get NaN (see :class:`PointLight`).
    """
    count = p.shape[0]
    out = np.zeros(count)
    run_in_blocks(count, lambda s, e: _delta_block(position, p[s:e], n[s:e], attenuation, cone,
                                                   out[s:e]))
    return out


def _delta_block(position: FloatArray, p: FloatArray, n: FloatArray,
                 attenuation: str | tuple[float, float, float], cone: Cone | None,
                 out: FloatArray) -> None:
    """:func:`delta_irradiance` for one block of receivers, written into ``out``."""
    count = p.shape[0]
    size = max(min(CHUNK, count), 1)
    d = np.empty((size, 3))
    t3 = np.empty((size, 3))
    r2 = np.empty(size)
    c = np.empty(size)
    r = np.empty(size)
    work = np.empty((2, size))
    mask = np.empty(size, dtype=bool)
    # position repeated along a flat row: subtracting it from contiguous rows of p runs as one
    # long vector operation instead of N broadcasts of length 3.
    tiled = np.tile(position, size) if p.flags.c_contiguous else None
    for s in range(0, count, size):
        e = min(s + size, count)
        k = e - s
        ps, ns = p[s:e], n[s:e]
        dk, tk, r2k, ck, rk = d[:k], t3[:k], r2[:k], c[:k], r[:k]
        if tiled is not None:                          # receiver → light [m]
            np.subtract(tiled[: 3 * k], ps.reshape(-1), out=dk.reshape(-1))
        else:
            np.subtract(position, ps, out=dk)
        row_sum(np.multiply(dk, dk, out=tk), r2k)      # d² [m²]
        row_sum(np.multiply(dk, ns, out=tk), ck)       # d cos θr [m]
        np.sqrt(r2k, out=rk)
        refine_grazing(ck, rk, ns, position, ps, work[:, :k], mask[:k])
        np.maximum(ck, 0.0, out=ck)                    # light from behind gives 0, not < 0
        if cone is not None:
            cone(dk, rk, ps, ck)
        # d = 0 (receiver at the light, or within 1e-162 m where d² underflows): there is no
        # direction towards the light, so E is undefined; the divisions are skipped there and
        # the row is set to NaN below.
        if attenuation == "inverse_square":
            # E = I cos/d² = I ((d cos)/d²)/d: two divisions, so that d³ never over- or
            # underflows (|d| from 1e-150 to 1e150 m).
            np.divide(ck, r2k, out=ck, where=r2k > 0.0)
            np.divide(ck, rk, out=out[s:e], where=rk > 0.0)
        else:
            kc, kl, kq = attenuation                   # E = I cos/(kc + kl d + kq d²)
            den = np.multiply(rk, kq, out=r2k)
            den += kl
            den *= rk
            den += kc
            den *= rk                                  # × d: turns (d cos) into cos
            np.divide(ck, den, out=out[s:e], where=den > 0.0)
        if not rk.all():
            out[s:e][rk == 0.0] = np.nan


def parse_attenuation(value: str | Sequence[float] | Mapping[str, float], owner: str
                      ) -> str | tuple[float, float, float]:
    """``"inverse_square"`` or a validated (k_c, k_l, k_q) triple of finite numbers >= 0."""
    if isinstance(value, str):
        if value != "inverse_square":
            raise ValueError(f"{owner}.attenuation must be 'inverse_square' or (kc, kl, kq), "
                             f"got {value!r}")
        return value
    if isinstance(value, Mapping):
        unknown = set(value) - {"constant", "linear", "quadratic"}
        if unknown:
            raise ValueError(f"{owner}.attenuation has unknown keys {sorted(unknown)}; "
                             f"allowed: constant, linear, quadratic")
        value = (value.get("constant", 0.0), value.get("linear", 0.0),
                 value.get("quadratic", 0.0))
    try:
        k = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.attenuation must be 'inverse_square' or (kc, kl, kq), "
                         f"got {value!r}") from None
    if k.shape != (3,):
        raise ValueError(f"{owner}.attenuation must be 'inverse_square' or (kc, kl, kq), "
                         f"got {value!r}")
    if not np.all(np.isfinite(k)) or np.any(k < 0.0):
        raise ValueError(f"{owner}.attenuation coefficients must be finite and >= 0, "
                         f"got {value!r}")
    if not np.any(k > 0.0):
        raise ValueError(f"{owner}.attenuation must have a coefficient > 0, got {value!r}")
    return (float(k[0]), float(k[1]), float(k[2]))


@dataclass(frozen=True)
class PointLight:
    """An isotropic point light.

    Parameters
    ----------
    position : array_like, shape (3,)
        Position of the light [m].
    intensity : float or array_like (3,)
        Radiant intensity I [W sr^-1], the same in every direction; RGB allowed.
    color : float or array_like (3,)
        Multiplies ``intensity`` channel by channel (Hadamard product) [1].
    attenuation : "inverse_square" or (kc, kl, kq)
        Distance law: the physical 1/d², or the OpenGL fixed-function factor
        1/(kc + kl d + kq d²) (OpenGL 2.1 specification §2.14.1), with kc [m²], kl [m] and
        kq [1] so that the factor has the unit of 1/d². A mapping with keys ``constant``,
        ``linear``, ``quadratic`` is accepted too.

    Notes
    -----
    .. math:: E = I\\,\\max(\\mathbf n\\cdot\\mathbf l, 0)\\,f_{att}(d), \\quad
              f_{att} = 1/d^2 \\text{ or } 1/(k_c + k_l d + k_q d^2)

    Distances |x_L − p| from 1e-150 m to 1e150 m are supported (d² must not under- or overflow).

    A receiver exactly at the light's position has no direction towards the light, and the
    limit of E there depends on the direction of approach (0 along the receiver's plane, +inf
    along its normal): E is undefined and returned as NaN, like any undefined input. Just in
    front of the light E grows as I/d².

    Examples
    --------
    >>> light = PointLight((0.0, 0.0, 2.0), 4.0)
    >>> float(light.irradiance([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])[0])  # 4/2²
    1.0
    """

    position: ArrayLike
    intensity: ArrayLike
    color: ArrayLike = 1.0
    attenuation: str | tuple[float, float, float] = "inverse_square"
    spectrum: FloatArray = field(init=False, repr=False, compare=False)

    is_delta: ClassVar[bool] = True
    dim: ClassVar[int] = 3

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", as_position(self.position, 3, "PointLight",
                                                       "position", MAX_DELTA_COORDINATE))
        object.__setattr__(self, "attenuation",
                           parse_attenuation(self.attenuation, "PointLight"))
        object.__setattr__(self, "spectrum",
                           spectrum(self.intensity, self.color, "PointLight", "intensity"))

    @classmethod
    def from_power(cls, power: ArrayLike, position: ArrayLike, **kwargs: object) -> PointLight:
        """Point light emitting the radiant flux ``power`` [W] (scalar or RGB): I = Φ/(4π)."""
        phi = spectrum(power, 1.0, "PointLight", "power")
        return cls(position, phi / (4.0 * np.pi), **kwargs)  # type: ignore[arg-type]

    def power(self) -> float | FloatArray:
        """Radiant flux [W]: Φ = 4π I (the attenuation model does not change what is emitted)."""
        p = 4.0 * np.pi * self.spectrum
        return float(p) if p.ndim == 0 else p

    @receiver_rule(3, "PointLight.irradiance")
    def irradiance(self, p: FloatArray, n: FloatArray) -> FloatArray:
        """Irradiance [W m^-2] at points (N, 3) [m] with unit normals (N, 3); (N,) or (N, 3).

        Exactly 0 for receivers facing away from the light (n·l <= 0); NaN at its position
        and for receivers with a non-finite coordinate.
        """
        if _compiled.enabled(p.shape[0]):
            # The same formulas in the same order, compiled (the ``fast`` extra).
            e = _compiled_delta.point_irradiance(p, n, self.position, GRAZING, self.attenuation)
        else:
            e = delta_irradiance(self.position, p, n, self.attenuation)
        return apply_spectrum(e, self.spectrum)
