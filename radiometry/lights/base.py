"""The protocol every light follows, and the helpers they share (colour, sides, validation).

A light is a frozen dataclass with

* ``irradiance(points, normals)``: irradiance [W m^-2] on Lambertian receivers at ``points``
  (N, d) [m] with unit ``normals`` (N, d), shape (N,) for a scalar light or (N, 3) for an RGB one.
  Every light's ``irradiance`` is decorated with :func:`receiver_rule`, which coerces its
  receivers with :func:`radiometry.vectors.receivers`: normals must be unit to 1e-6
  (``ValueError`` otherwise, never a silent scaling), and a receiver with a NaN or infinite
  coordinate gets NaN ("undefined in, NaN out");
* ``power()``: total radiant flux [W] (for 2D lights, infinite along z: flux per unit length
  [W m^-1]), a float or an RGB array of shape (3,);
* ``spectrum``: its strength × colour, shape () or (3,) (what :func:`apply_spectrum` applies);
* ``is_delta``: True when the light has no extent (point, spot, directional);
* ``dim``: 3, or 2 for lights of the 2D (z-invariant) mode.

Colours: a light's scalar strength (intensity, radiance, irradiance) may itself be an RGB triple,
and ``color`` multiplies it channel by channel (Hadamard product); when both are scalars the
light is scalar and ``irradiance`` returns shape (N,).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, ClassVar, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from radiometry.vectors import receivers

__all__ = [
    "Light",
    "Sides",
    "SIDES",
    "spectrum",
    "apply_spectrum",
    "receiver_rule",
    "check_sides",
    "positive",
    "non_negative",
]

Sides = Literal["front", "back", "both"]
SIDES: tuple[str, ...] = ("front", "back", "both")


@runtime_checkable
class Light(Protocol):
    """What the solver, the rasterizer and the quadrature need from a light."""

    is_delta: ClassVar[bool]
    dim: ClassVar[int]
    #: Strength × colour, shape () or (3,): what multiplies the unit-strength irradiance (the
    #: intensity [W sr^-1], radiance [W m^-2 sr^-1] or irradiance [W m^-2] of the light).
    spectrum: NDArray[np.float64]

    def irradiance(self, points: ArrayLike, normals: ArrayLike) -> NDArray[np.float64]:
        """Irradiance [W m^-2], shape (N,) or (N, 3), at points (N, d) [m] with unit normals."""
        ...

    def power(self) -> float | NDArray[np.float64]:
        """Radiant flux [W] (2D lights: [W m^-1])."""
        ...


def spectrum(strength: ArrayLike, color: ArrayLike, owner: str, field: str,
             allow_zero: bool = True) -> NDArray[np.float64]:
    """Combine a scalar-or-RGB strength and a scalar-or-RGB colour into shape () or (3,).

    Raises ``ValueError`` naming ``owner.field`` (or ``owner.color``) for a negative, NaN or
    infinite value, or a vector that is not of length 3.
    """
    s = _scalar_or_rgb(strength, owner, field)
    c = _scalar_or_rgb(color, owner, "color")
    if not allow_zero and np.all(s == 0.0):
        raise ValueError(f"{owner}.{field} must be > 0, got {strength!r}")
    return s * c


def _scalar_or_rgb(value: ArrayLike, owner: str, field: str) -> NDArray[np.float64]:
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{field} must be a number or an RGB triple, "
                         f"got {value!r}") from None
    if v.shape not in ((), (3,)):
        raise ValueError(f"{owner}.{field} must be a number or an RGB triple, got {value!r}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{owner}.{field} must be finite, got {value!r}")
    if np.any(v < 0.0):
        raise ValueError(f"{owner}.{field} must be >= 0, got {value!r}")
    return v


def apply_spectrum(e: NDArray[np.float64], s: NDArray[np.float64]) -> NDArray[np.float64]:
    """Scale a unit-strength irradiance (N,) by a spectrum of shape () → (N,) or (3,) → (N, 3)."""
    return e * s if s.ndim == 0 else e[:, None] * s[None, :]


Irradiance = Callable[[Any, ArrayLike, ArrayLike], NDArray[np.float64]]


def receiver_rule(dim: int, owner: str) -> Callable[[Irradiance], Irradiance]:
    """Decorate a light's ``irradiance(self, p, n)`` with the receiver rule of every light.

    The decorated method is called as ``irradiance(points, normals)`` with any array-like
    receivers; it receives them from :func:`radiometry.vectors.receivers` as C-contiguous
    float64 arrays (N, dim) with unit normals and finite placeholders in the rows that have a
    non-finite coordinate, and those rows of its answer become NaN in every channel ("undefined
    in, NaN out"). A non-unit normal is refused there with a ValueError naming ``owner``.

    Parameters
    ----------
    dim : int
        Dimension of the receivers (3, or 2 for the 2D mode).
    owner : str
        Named in the error messages, e.g. ``"PointLight.irradiance"``.
    """
    def decorate(method: Irradiance) -> Irradiance:
        @functools.wraps(method)
        def irradiance(self: Any, points: ArrayLike, normals: ArrayLike) -> NDArray[np.float64]:
            p, n, undefined = receivers(points, normals, dim=dim, owner=owner)
            out = method(self, p, n)
            if undefined is not None:
                out[undefined] = np.nan
            return out

        del irradiance.__wrapped__  # help() shows (points, normals), the public signature
        return irradiance

    return decorate


def check_sides(sides: str, owner: str) -> str:
    """Validate a ``sides`` value: "front", "back" or "both"."""
    if sides not in SIDES:
        raise ValueError(f"{owner}.sides must be one of {SIDES}, got {sides!r}")
    return sides


def positive(value: float, owner: str, field: str) -> float:
    """A finite number > 0, or ``ValueError`` naming the field."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{field} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{owner}.{field} must be a finite number > 0, got {value!r}")
    return v


def non_negative(value: float, owner: str, field: str) -> float:
    """A finite number >= 0, or ``ValueError`` naming the field."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{field} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v < 0.0:
        raise ValueError(f"{owner}.{field} must be a finite number >= 0, got {value!r}")
    return v
