"""Generate tests/data/line_reference.json: 30-digit irradiance of line lights by quadrature.

Each value is mpmath's tanh-sinh quadrature of the defining integral

    E(p) = ∫ dI(y → p) max(n·(y − p), 0) / r³ dl

over the segment, split at the receiver's horizon crossing, at the point of the segment closest
to p and at geometric distances around it (so that receivers 1e-6 L away are resolved). It is
computed at 40 digits (at least 30 survive the cancellation of the far-field cases) and checked
by a second evaluation at 60 digits (agreement to 1e-20). It uses only mpmath and the profile
definitions, never radiometry's closed forms. Receiver normals are float64 unit vectors (the
lights refuse others), and each non-zero row also stores ``normal_condition``, the answer's
condition number with respect to the normal's components (see ``reference``), from which the
tests derive their tolerance. Run from the repository root:

    python tests/data/generate_line_reference.py
"""

from __future__ import annotations

import json
from pathlib import Path

import mpmath as mp
import numpy as np

OUT = Path(__file__).with_name("line_reference.json")

# Exactly representable geometry for the stress set: e ⊥ w, z = e × w, all dyadic, so the
# float64 inputs are the intended ones and the test measures the formulas, not input rounding.
A = np.array([0.25, -0.5, 1.0])
E = np.array([1.0, 1.25, 0.5])
W = np.array([1.25, -1.0, 0.0])
Z = np.cross(E, W)  # (0.5, 0.625, -2.5625)
B = A + E
STRIP_NORMAL = W + 0.5 * Z  # perpendicular to E


def mpvec(v) -> list:
    return [mp.mpf(float(x)) for x in v]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def reference(case: dict, dps: int, condition: bool = False) -> mp.mpf:
    """E for unit strength (I' = 1 or Le = 1) at 'dps' digits.

    With ``condition``, the same integral with n·d replaced by Σ_i |n_i d_i| over the part of
    the segment above the receiver's horizon: its ratio to E is the amplification of the
    rounding of the receiver's normal and of the products n_i d_i (the receiver's condition
    number with respect to its normal, 1 when n is along d, 1e8 at grazing n·d ~ 1e-8 |d|).
    """
    mp.mp.dps = dps
    a, b = mpvec(case["start"]), mpvec(case["end"])
    p, n = mpvec(case["point"]), mpvec(case["normal"])
    e = [b[i] - a[i] for i in range(3)]
    length = mp.sqrt(dot(e, e))
    u = [x / length for x in e]
    profile = case["profile"]
    if profile == "lambertian":
        nl = mpvec(case["strip_normal"])
        nl = [x / mp.sqrt(dot(nl, nl)) for x in nl]
        along = dot(nl, u)  # the model's normal is exactly perpendicular to the segment
        nl = [nl[i] - along * u[i] for i in range(3)]
        nl = [x / mp.sqrt(dot(nl, nl)) for x in nl]
        width = mp.mpf(case["width"])
        pa = [p[i] - a[i] for i in range(3)]
        if abs(dot(nl, pa)) <= mp.mpf(10) ** (8 - dps) * mp.sqrt(dot(pa, pa)):
            return mp.mpf(0)  # the receiver is in the strip's plane: seen edge on
    if profile == "cylinder":
        radius = mp.mpf(case["radius"])
        pa = [p[i] - a[i] for i in range(3)]
        c = cross(u, pa)
        if mp.sqrt(dot(c, c)) <= mp.mpf(10) ** (8 - dps) * mp.sqrt(dot(pa, pa)):
            return mp.mpf(0)  # the receiver is on the tube's axis: sin ψ = 0 everywhere

    def integrand(t):
        d = [a[i] + t * e[i] - p[i] for i in range(3)]  # y − p
        r = mp.sqrt(dot(d, d))
        cos_r = max(dot(n, d), 0) / r
        if condition:
            cos_r = sum(abs(n[i] * d[i]) for i in range(3)) / r if cos_r > 0 else 0
        if profile == "isotropic":
            di = 1
        elif profile == "lambertian":
            cos_e = -dot(nl, d) / r
            cos_e = {"front": max(cos_e, 0), "back": max(-cos_e, 0),
                     "both": abs(cos_e)}[case["sides"]]
            di = width * cos_e
        else:
            c = cross(u, d)
            di = 2 * radius * mp.sqrt(dot(c, c)) / r  # projected width 2R sin ψ
        return di * cos_r / r**2

    breaks = {mp.mpf(0), mp.mpf(1)}
    ca = dot(n, [a[i] - p[i] for i in range(3)])
    cb = dot(n, [b[i] - p[i] for i in range(3)])
    if ca * cb < 0:
        breaks.add(ca / (ca - cb))
    t0 = dot([p[i] - a[i] for i in range(3)], e) / length**2
    tc = min(max(t0, mp.mpf(0)), mp.mpf(1))
    y = [a[i] + tc * e[i] - p[i] for i in range(3)]
    gap = mp.sqrt(dot(y, y)) / length  # distance to the segment, in units of t
    breaks.add(tc)
    for k in range(0, 12):
        for t in (tc - gap * 4**k, tc + gap * 4**k):
            if 0 < t < 1:
                breaks.add(t)
    return mp.quad(integrand, sorted(breaks)) * length


def unit_list(v) -> list[float]:
    """A receiver normal rounded to a float64 unit vector (the lights refuse non-unit normals);
    the reference is computed for these float64 components exactly."""
    v = np.asarray(v, dtype=np.float64)
    return list(map(float, v / np.linalg.norm(v)))


def light_fields(profile: str, start, end, sides: str = "front", scale: float = 1.0) -> dict:
    case = {"profile": profile, "start": list(map(float, start)), "end": list(map(float, end))}
    if profile == "lambertian":
        # The stress receivers sit on the +W side: a back-emitting strip is turned to face them.
        facing = -STRIP_NORMAL if sides == "back" else STRIP_NORMAL
        case.update(strip_normal=list(map(float, facing)), width=0.0625 * scale, sides=sides)
    if profile == "cylinder":
        case["radius"] = 0.03125 * scale
    return case


def stress_cases(profile: str) -> list[dict]:
    """Far field, near field, the line's extension, grazing, horizon crossings, scales."""
    rows = []
    sides = ("front", "back", "both")
    geometry = [
        ("far field broadside 1e6 L", A + 0.5 * E + 2.0**20 * W, [-W, -W + Z, -W - 0.5 * E]),
        ("far field along the line 1e6 L", A + 2.0**20 * E + 2.0**-10 * W, [-E, -E + W, -W]),
        ("far field behind the start 1e6 L", A - 2.0**20 * E - W, [E, E + 0.5 * W]),
        ("1e-6 L from the middle", A + 0.375 * E + 2.0**-20 * W, [-W, E, -W + E, W + 2.0**-10 * E]),
        ("1e-6 L beyond the end on the line", B + 2.0**-20 * E, [-E, -E + W, W - 2.0**-10 * E]),
        ("1e-6 L beside the end", B + 2.0**-20 * W, [-W, -W + E, Z - W]),
        ("horizon crossing", A + 0.5 * E + W, [E - 0.5 * W, -E - 0.5 * W, Z - W]),
        ("grazing n·l ~ 1e-8", A + 0.5 * E + W, [Z - 2.0**-27 * W]),
        ("grazing far", A + 0.5 * E + 2.0**20 * W, [Z - 2.0**-27 * W]),
    ]
    i = 0
    for label, point, normals in geometry:
        for normal in normals:
            side = sides[i % 3]
            i += 1
            case = light_fields(profile, A, B, side)
            case.update(label=label, point=list(map(float, point)),
                        normal=unit_list(normal), kind="stress")
            rows.append(case)
    # Rounded (not dyadic) coordinates next to an end: b − p is then exact (Sterbenz) while
    # a − p is not, so only the nearer end keeps D to full precision.
    a_g, b_g = np.array([0.1, 0.2, 0.3]), np.array([0.8, -0.2, 0.5])
    u_g = (b_g - a_g) / np.linalg.norm(b_g - a_g)
    perp = np.cross(u_g, [0.3, 0.4, 0.5])
    perp /= np.linalg.norm(perp)
    for label, point, normal in [("1e-6 L beside the end, rounded", b_g + 1e-6 * perp,
                                  -perp + 0.3 * u_g),
                                 ("1e-6 L beside the start, rounded", a_g + 1e-6 * perp,
                                  -perp - 0.2 * u_g)]:
        side = sides[i % 3]
        i += 1
        case = light_fields(profile, a_g, b_g, side)
        if profile == "lambertian":
            facing = np.cross(u_g, perp)
            facing = facing + perp if side != "back" else -facing - perp
            case["strip_normal"] = list(map(float, facing - (facing @ u_g) * u_g))
        case.update(label=label, point=list(map(float, point)),
                    normal=unit_list(normal), kind="stress")
        rows.append(case)
    for k, name in ((2.0**-20, "scale 1e-6"), (2.0**20, "scale 1e6")):
        for label, point, normal in [("near", A + 0.375 * E + 2.0**-20 * W, -W + E),
                                     ("horizon", A + 0.5 * E + W, E - 0.5 * W),
                                     ("far", A + 0.5 * E + 2.0**20 * W, -W + Z)]:
            side = sides[i % 3]
            i += 1
            case = light_fields(profile, k * A, k * B, side, scale=k)
            case.update(label=f"{name} {label}", point=list(map(float, k * point)),
                        normal=unit_list(normal), kind="stress")
            rows.append(case)
    return rows


def random_cases(profile: str, count: int, seed: int) -> list[dict]:
    """Random segments and receivers; normals tilted at random from the direction of the
    segment's middle, so that most receivers see part of it and many cut it at the horizon."""
    rng = np.random.default_rng(seed)
    rows = []
    while len(rows) < count:
        i = len(rows)
        a, b = rng.normal(size=3), rng.normal(size=3)
        case = light_fields(profile, a, b, ("front", "back", "both")[i % 3])
        if profile == "lambertian":
            case["strip_normal"] = list(map(float, np.cross(b - a, rng.normal(size=3))))
        point = 2.0 * rng.normal(size=3)
        to_middle = 0.5 * (a + b) - point
        normal = to_middle / np.linalg.norm(to_middle) + 0.9 * rng.normal(size=3)
        case.update(label=f"random {i}", point=list(map(float, point)),
                    normal=list(map(float, normal / np.linalg.norm(normal))), kind="random")
        if reference(case, 20) != 0 or i % 7 == 6:  # a few exact zeros, the rest lit
            rows.append(case)
    return rows


def main() -> None:
    rows = []
    for seed, profile in enumerate(("isotropic", "lambertian", "cylinder")):
        rows += random_cases(profile, 16, seed + 11) + stress_cases(profile)
    for case in rows:
        value = reference(case, 40)
        check = reference(case, 60)
        if abs(value - check) > mp.mpf(10) ** -20 * abs(check):
            raise RuntimeError(f"quadrature did not settle for {case}")
        case["E"] = float(check)
        case["E_digits"] = mp.nstr(check, 30)
        if check != 0:
            case["normal_condition"] = float(reference(case, 20, condition=True) / check)
    OUT.write_text(json.dumps(rows, indent=1) + "\n")
    print(f"wrote {len(rows)} cases to {OUT}")


if __name__ == "__main__":
    main()
