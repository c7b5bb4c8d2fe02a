"""What a scene needs computed, and how: skip, closed form, quadrature or radiosity — and why.

``plan(scene, tol)`` looks at every light × surface pair (direct light) and every ordered
surface × surface pair (light reflected from a source surface onto a receiver) and decides:

* **skip** — the pair provably contributes nothing, or nothing the output needs: the light is
  wholly behind the receiver's plane, the receiver lies wholly on the light's non-emitting side
  (or outside a spot's cone), a source surface has ρ = 0, the two surfaces do not see each other,
  or the receiver is neither the output surface nor a surface whose radiosity reaches it;
* **closed form** — the light's exact irradiance (every light type has one; rounding error);
* **quadrature** — a light without a closed form, integrated numerically (error ≈ tol);
* **radiosity** — interreflection between the two surfaces (discretised integral equation,
  error ≈ tol, with an a-posteriori estimate).

The geometric tests are exact and conservative: a pair is skipped only when its contribution is
exactly zero. Every surface and every light is treated as a convex set (vertices plus recession
rays: a half-line is its origin plus the ray along its direction), so "does A reach the open
half-space in front of B" is the supremum of a linear function over A, taken at a vertex or
infinite along a ray. Two flat surfaces see each other if and only if each has a point strictly
in front of the other's plane (then the segment between those points leaves both on their front
sides); occluders between them (opaque lights, other surfaces) are left to the solver, which
clips them exactly.

Costs are rough: closed forms ~1e-7 s per point and light, adaptive quadrature ~1e-4 s per point,
radiosity ≈ 0.12 s + 1.8e-7 s × N² for N unknowns (dense assembly dominates), with
N ≈ 244 − 3.5 d + 10.5 d² per surface for d = log10(1/tol) digits (both fitted to the
measurements in docs/performance.md on ``problems/bonus2.toml``, tol 1e-4 … 1e-12).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Decision", "Plan", "plan", "light_reaches_surface", "surfaces_see_each_other"]

FloatArray = NDArray[np.float64]

SKIP, CLOSED_FORM, QUADRATURE, RADIOSITY = "skip", "closed form", "quadrature", "radiosity"

#: Relative tolerance [1] under which a signed distance counts as zero (touching is not seeing).
GEOMETRY_RTOL = 1e-12

#: Rough costs [s] used for the expected-cost column.
SECONDS_PER_CLOSED_FORM_POINT = 1e-7
SECONDS_PER_QUADRATURE_POINT = 1e-4
RADIOSITY_SECONDS = (0.12, 1.8e-7)   # (fixed, per unknown²)
#: Unknowns per reflecting surface as a polynomial in the digits d = log10(1/tol).
UNKNOWNS_PER_SURFACE = (244.0, -3.5, 10.5)


@dataclass(frozen=True)
class Decision:
    """One pair's verdict.

    Attributes
    ----------
    pair : {"light-surface", "surface-surface"}
    source : str
        ``"lights[i] (Kind)"`` or the source surface's name.
    target : str
        The receiving surface's name.
    action : {"skip", "closed form", "quadrature", "radiosity"}
    reason : str
        Why, in words.
    cost : str
        Expected cost, rough (operations and seconds).
    error : str
        Expected relative error of this contribution.
    seconds : float
        The rough cost in seconds (0 for skipped pairs) [s].
    """

    pair: str
    source: str
    target: str
    action: str
    reason: str
    cost: str = "-"
    error: str = "-"
    seconds: float = 0.0


@dataclass(frozen=True)
class Plan:
    """The decisions for one scene; ``explain()`` is what ``radiometry solve --explain`` prints.

    Attributes
    ----------
    title : str
    output : str
        Name of the output surface.
    points : int
        Number of output points.
    tol : float
        Target relative error [1].
    decisions : list of Decision
    needs_interreflection : bool
        True when some surface × surface pair is solved by radiosity; False when every albedo
        is 0, no two surfaces see each other, or no reflected light can reach the output. When
        False, the indirect irradiance is exactly 0 and computing it is skipped.
    notes : list of str
    """

    title: str
    output: str
    points: int
    tol: float
    decisions: list[Decision]
    needs_interreflection: bool
    notes: list[str] = field(default_factory=list)

    def by_action(self, action: str) -> list[Decision]:
        """The decisions with this action."""
        return [d for d in self.decisions if d.action == action]

    @property
    def seconds(self) -> float:
        """Rough total expected cost [s]."""
        return float(sum(d.seconds for d in self.decisions))

    def explain(self) -> str:
        """Multi-line human-readable plan."""
        lines = [f"Plan for {self.title!r}: output {self.output!r}, {self.points} point(s), "
                 f"tol = {self.tol:.1e}"]
        groups = (("light-surface", "Direct light (light -> surface)"),
                  ("surface-surface", "Interreflection (source surface -> receiving surface)"))
        for pair, heading in groups:
            ds = [d for d in self.decisions if d.pair == pair]
            lines.append(f"{heading}:")
            if not ds:
                lines.append("  (none)")
            for d in ds:
                lines.append(f"  {d.source} -> {d.target}: {d.action.upper()} - {d.reason}")
                if d.action != SKIP:
                    lines.append(f"      cost {d.cost}; expected error {d.error}")
        counts = {a: len(self.by_action(a)) for a in (CLOSED_FORM, QUADRATURE, RADIOSITY, SKIP)}
        lines.append("Summary: " + ", ".join(f"{n} {a}" for a, n in counts.items()) + "; "
                     + ("interreflection needed" if self.needs_interreflection
                        else "no interreflection: E_indirect = 0 exactly, not computed")
                     + f"; expected total time ~{self.seconds:.2g} s")
        lines += [f"Note: {n}" for n in self.notes]
        return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Geometry: surfaces and lights as convex sets (vertices, recession rays)
# --------------------------------------------------------------------------------------------

def _surface_set(surface: Any) -> tuple[FloatArray, FloatArray]:
    """Vertices (k, d) and recession rays (m, d) of a surface."""
    o, d, n = surface.origin, surface.direction, surface.normal
    kind = surface.kind
    if surface.dim == 2:
        if kind == "segment":
            return np.array([o, o + surface.s_max * d]), np.zeros((0, 2))
        return o[None, :], d[None, :]  # half-line
    e = np.cross(n, d)  # in-plane, perpendicular to d
    if kind == "plane":
        return o[None, :], np.array([d, -d, e, -e])
    if kind == "half-plane":
        return o[None, :], np.array([d, e, -e])
    if kind == "rect":
        e2 = surface.edge2
        a = surface.s_max * d
        return np.array([o, o + a, o + a + e2, o + e2]), np.zeros((0, 3))
    raise ValueError(f"planner: unknown surface kind {kind!r} of {surface.name!r}")


def _sup(vertices: FloatArray, rays: FloatArray, u: FloatArray, p0: FloatArray,
         radius: float = 0.0, disk_normal: FloatArray | None = None) -> float:
    """sup over the convex set of u·(y − p0), relative to the set's size; +inf along a ray.

    A disk of ``radius`` about its single vertex with unit ``disk_normal`` adds
    radius·|u − (u·m)m| (its farthest point along u).
    """
    values = (vertices - p0[None, :]) @ u
    best = float(values.max())
    if disk_normal is not None:
        best += radius * float(np.linalg.norm(u - (u @ disk_normal) * disk_normal))
    scale = float(np.abs(vertices - p0[None, :]).max()) + radius + 1e-300
    if rays.size and np.any(rays @ u > GEOMETRY_RTOL * float(np.linalg.norm(u))):
        return np.inf
    return best / scale


def _light_set(light: Any) -> tuple[FloatArray, FloatArray, float, FloatArray | None]:
    """Vertices, rays, disk radius and disk normal of a light's emitting geometry."""
    name = type(light).__name__
    if name in ("PointLight", "SpotLight"):
        return np.atleast_2d(light.position), np.zeros((0, light.position.shape[0])), 0.0, None
    if name in ("StripLight", "LineLight"):
        return np.array([light.start, light.end]), np.zeros((0, light.start.shape[0])), 0.0, None
    if name in ("PolygonLight", "RectLight"):
        v = np.asarray(light.vertices, dtype=np.float64)
        return v, np.zeros((0, 3)), 0.0, None
    if name == "DiskLight":
        return (np.atleast_2d(light.center), np.zeros((0, 3)), float(light.radius),
                np.asarray(light.normal, dtype=np.float64))
    raise ValueError(f"planner: no geometry for lights of kind {name}")


def _emitting_normal(light: Any) -> FloatArray | None:
    """Unit normal of the emitting side of a one-sided flat light, else None."""
    sides = getattr(light, "sides", "both")
    name = type(light).__name__
    if name == "LineLight" and getattr(light, "profile", "") != "lambertian":
        return None
    if sides == "both" or not hasattr(light, "normal"):
        return None
    nrm = np.asarray(light.normal, dtype=np.float64)
    nrm = nrm / np.linalg.norm(nrm)
    return nrm if sides == "front" else -nrm


def light_reaches_surface(light: Any, surface: Any) -> tuple[bool, str]:
    """Whether ``light`` can send direct light onto ``surface``'s front side, and why not.

    Returns ``(False, reason)`` only when the irradiance is exactly zero everywhere on it.
    """
    n, o = surface.normal, surface.origin
    name = type(light).__name__
    if name == "DirectionalLight":
        facing = float(-np.asarray(light.direction) @ n)
        if facing <= GEOMETRY_RTOL:
            return False, "facing away: the beam does not hit the surface's front side"
        return True, "the beam hits the front side"
    try:
        vertices, rays, radius, disk_normal = _light_set(light)
    except ValueError:
        return True, f"no geometric test for {name}: assumed to reach it"
    if _sup(vertices, rays, n, o, radius, disk_normal) <= GEOMETRY_RTOL:
        return False, "behind: the light lies wholly behind (or in) the surface's plane"
    s_vert, s_rays = _surface_set(surface)
    emit = _emitting_normal(light)
    if emit is not None:
        anchor = vertices[0]
        if _sup(s_vert, s_rays, emit, anchor) <= GEOMETRY_RTOL:
            return False, ("facing away: the surface lies wholly on the light's non-emitting "
                           "side")
    if name == "SpotLight" and float(light.cutoff_deg) <= 90.0:
        axis = np.asarray(light.direction, dtype=np.float64)
        axis = axis / np.linalg.norm(axis)
        if _sup(s_vert, s_rays, axis, light.position) <= GEOMETRY_RTOL:
            return False, "outside the spot's cone: the surface lies wholly behind the spot"
    return True, "the light has a part in front of the surface and faces it"


def surfaces_see_each_other(a: Any, b: Any) -> tuple[bool, str]:
    """Whether two flat surfaces see each other (ignoring occluders), and why not.

    True if and only if each has a point strictly in front of the other's plane.
    """
    va, ra = _surface_set(a)
    vb, rb = _surface_set(b)
    if _sup(vb, rb, a.normal, a.origin) <= GEOMETRY_RTOL:
        return False, f"{b.name!r} lies wholly behind (or in) the plane of {a.name!r}"
    if _sup(va, ra, b.normal, b.origin) <= GEOMETRY_RTOL:
        return False, f"{a.name!r} lies wholly behind (or in) the plane of {b.name!r}"
    return True, "each has points in front of the other"


# --------------------------------------------------------------------------------------------
# The plan
# --------------------------------------------------------------------------------------------

def _reflects(surface: Any) -> bool:
    return bool(np.any(np.asarray(surface.albedo) > 0.0))


def _light_label(i: int, light: Any) -> str:
    return f"lights[{i}] ({type(light).__name__})"


def _n_points(scene: Any) -> int:
    out = scene.output
    for attr in ("s", "points"):
        v = getattr(out, attr, None)
        if v is not None:
            return int(np.asarray(v).shape[0])
    return 0


def _closed_form_name(light: Any) -> str:
    return {
        "PointLight": "inverse-square cosine law",
        "SpotLight": "cone profile x inverse-square cosine law",
        "DirectionalLight": "E = E_perp max(-d.n, 0)",
        "StripLight": "sin-difference rule, clipped at the horizon",
        "LineLight": "line integral in closed form, clipped at the horizon",
        "PolygonLight": "Lambert's contour formula after horizon clipping",
        "RectLight": "Lambert's contour formula after horizon clipping",
        "DiskLight": "vector-irradiance closed form of a disk",
    }.get(type(light).__name__, "closed form")


#: The thin-strip model error of a Lambertian line light, relative, is about this times
#: (w / d)² for width w at distance d (measured against the exact RectLight of the same
#: w × L: 0.162 (w/d)² below the centre of 5 cm × 1.2 m at 2 m, 0.125 for an infinite strip,
#: where the exact ratio is √(1 + (w/2d)²)).
THIN_STRIP_COEFFICIENT = 1.0 / 6.0


def thin_strip_note(light: Any, surface: Any) -> str | None:
    """The model error of a Lambertian line light (the thin-strip limit), in words; else None.

    The ``"lambertian"`` line light is a flat strip of width w shrunk to its centre line: it
    integrates exactly along the length and takes the width as infinitesimal, so it is off the
    exact w × L rectangle by about THIN_STRIP_COEFFICIENT · (w / d)² relative at distance d.
    """
    if getattr(light, "profile", "") != "lambertian":  # only line lights have profiles
        return None
    w = float(light.width)
    ends = np.array([light.start, light.end], dtype=np.float64) - surface.origin[None, :]
    d = float(np.min(np.abs(ends @ surface.normal)))  # the nearer end's height above the plane
    size = (f"about {THIN_STRIP_COEFFICIENT * (w / d) ** 2:.1e} relative at its height "
            f"d = {d:.3g} m above {surface.name!r}" if d > 0.0 else
            "growing without bound next to it")
    return (f"a Lambertian line light is the thin-strip limit of a flat w x L emitter "
            f"(w = {w:.3g} m shrunk to its centre line), exact along its length: its model "
            f"error against the exact rectangle grows as (w/d)^2/6, {size} (measured: 1.0e-4 "
            f"below a 5 cm x 1.2 m strip at 2 m); a rect light gives the exact rectangle")


def plan(scene: Any, tol: float = 1e-10) -> Plan:
    """Decide, for every pair in ``scene``, what to compute and how.

    Parameters
    ----------
    scene : radiometry.problem.Scene
        Or any object with ``title``, ``mode``, ``surfaces``, ``lights`` and ``output``
        (``surface``, ``s``, ``points``).
    tol : float
        Target relative error [1].

    Returns
    -------
    Plan

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from radiometry.lights.strip import StripLight
    >>> from radiometry.surfaces import HalfLine
    >>> floor = HalfLine("floor", (0, 0), (1, 0), (0, 1), 1.0)
    >>> wall = HalfLine("wall", (0, 0), (0, 1), (1, 0), 0.0)
    >>> scene = SimpleNamespace(title="corner", mode="2d", surfaces=(floor, wall),
    ...     lights=(StripLight.from_center((2.0, 1.5), 1.0, 30.0),),
    ...     output=SimpleNamespace(surface="floor", s=[0.5, 1.0], points=None))
    >>> p = plan(scene)
    >>> p.needs_interreflection  # the black wall returns nothing to the floor
    False
    >>> [d.action for d in p.decisions]
    ['closed form', 'skip', 'skip', 'skip']
    """
    if not (np.isfinite(tol) and tol > 0.0):
        raise ValueError(f"plan.tol must be a finite number > 0, got {tol!r}")
    surfaces = list(scene.surfaces)
    lights = list(scene.lights)
    names = [s.name for s in surfaces]
    if scene.output.surface not in names:
        raise ValueError(f"plan: output surface {scene.output.surface!r} is not one of {names}")
    out = scene.output.surface
    npts = _n_points(scene)
    two_d = scene.mode == "2d"
    digits = float(np.clip(-np.log10(tol), 1.0, 16.0))

    visible: dict[tuple[int, int], tuple[bool, str]] = {}
    for i in range(len(surfaces)):
        for j in range(len(surfaces)):
            if i != j:
                visible[i, j] = surfaces_see_each_other(surfaces[i], surfaces[j])

    # Surfaces whose radiosity reaches the output (directly or through other surfaces).
    feeds: set[int] = set()
    changed = True
    while changed:
        changed = False
        for j, sj in enumerate(surfaces):
            if j in feeds or not _reflects(sj):
                continue
            if any(visible[i, j][0] and (surfaces[i].name == out or i in feeds)
                   for i in range(len(surfaces)) if i != j):
                feeds.add(j)
                changed = True

    c0, c1, c2 = UNKNOWNS_PER_SURFACE
    unknowns = int(len(feeds) * (c0 + c1 * digits + c2 * digits * digits))
    radiosity_seconds = RADIOSITY_SECONDS[0] + RADIOSITY_SECONDS[1] * unknowns**2
    decisions: list[Decision] = []
    notes: list[str] = []

    for li, light in enumerate(lights):
        label = _light_label(li, light)
        for k, surf in enumerate(surfaces):
            needed = surf.name == out or k in feeds
            if not needed:
                why = ("not needed: not the output surface and its albedo is 0" if not
                       _reflects(surf) else "not needed: its reflected light cannot reach "
                       f"the output {out!r}")
                decisions.append(Decision("light-surface", label, surf.name, SKIP, why))
                continue
            reaches, why = light_reaches_surface(light, surf)
            if not reaches:
                decisions.append(Decision("light-surface", label, surf.name, SKIP, why))
                continue
            role = "output" if surf.name == out else "source of interreflection"
            n_eval = npts if surf.name == out else 0
            if hasattr(light, "irradiance"):
                occl = ""
                if two_d and (len(surfaces) > 1 or len(lights) > 1):
                    occl = "; occluders (opaque lights, other surfaces) clipped exactly"
                n_eval = max(n_eval, 1)
                secs = SECONDS_PER_CLOSED_FORM_POINT * n_eval
                decisions.append(Decision(
                    "light-surface", label, surf.name, CLOSED_FORM,
                    f"{role}; {_closed_form_name(light)}{occl}",
                    (f"~{n_eval} evaluations, ~{secs:.1g} s" if surf.name == out else
                     "one evaluation per solver node (part of the radiosity cost)"),
                    "rounding, ~1e-15" + (" of the model (thin-strip model error: see the note)"
                                          if thin_strip_note(light, surf) else ""), secs))
            else:
                secs = SECONDS_PER_QUADRATURE_POINT * max(n_eval, 1)
                decisions.append(Decision(
                    "light-surface", label, surf.name, QUADRATURE,
                    f"{role}; no closed form for {type(light).__name__}: adaptive quadrature",
                    f"~{max(n_eval, 1)} adaptive integrals, ~{secs:.1g} s", f"<= {tol:.0e}",
                    secs))

    first_radiosity: str | None = None
    for j, src in enumerate(surfaces):
        for i, rcv in enumerate(surfaces):
            if i == j:
                continue
            if not _reflects(src):
                reason = f"rho = 0 on {src.name!r}: it reflects nothing"
            elif not visible[i, j][0]:
                reason = "no mutual visibility: " + visible[i, j][1]
            elif rcv.name != out and i not in feeds:
                reason = (f"not needed: {rcv.name!r} is not the output and its albedo is 0"
                          if not _reflects(rcv) else
                          f"not needed: {rcv.name!r} does not pass light on to the output")
            else:
                reason = ""
            if reason:
                decisions.append(Decision("surface-surface", src.name, rcv.name, SKIP, reason))
                continue
            secs = radiosity_seconds if first_radiosity is None else 0.0
            cost = (f"~{unknowns} unknowns in one system for all pairs, "
                    f"~{radiosity_seconds:.2g} s" if first_radiosity is None else
                    f"in the same system as {first_radiosity}")
            if first_radiosity is None:
                first_radiosity = f"{src.name} -> {rcv.name}"
            where = ("exact element form factors (crossed strings) with occlusion by opaque "
                     "lights, graded meshes, a-posteriori error estimate" if two_d else
                     "3D interreflection is not implemented yet: solve refuses the scene")
            decisions.append(Decision(
                "surface-surface", src.name, rcv.name, RADIOSITY,
                f"rho > 0 and they see each other; {where}", cost,
                f"<= {tol:.0e} relative (estimated per point)", secs))

    needs = any(d.action == RADIOSITY for d in decisions)
    output_surface = surfaces[names.index(out)]
    for li, light in enumerate(lights):
        note = thin_strip_note(light, output_surface)
        if note is not None:
            notes.append(f"{_light_label(li, light)}: {note}")
    if not lights:
        notes.append("the scene has no lights: every irradiance is 0")
    if needs and not two_d:
        notes.append("3D interreflection is not implemented yet: solve refuses a 3D scene whose "
                     "surfaces exchange light (set their albedos to 0 for the direct term alone)")
    if not needs and len(surfaces) < 2:
        notes.append("a single flat surface does not see itself: no interreflection")
    elif not needs:
        notes.append("no reflected light reaches the output (albedos 0 or no mutual "
                     "visibility): interreflection skipped, the answer is the same as "
                     "computing it")
    return Plan(scene.title, out, npts, float(tol), decisions, needs, notes)
