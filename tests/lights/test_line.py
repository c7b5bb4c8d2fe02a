"""LineLight against 30-digit quadrature of its defining integral, published limits, invariants.

The stored references (tests/data/line_reference.json) come from
tests/data/generate_line_reference.py, which integrates the definition with mpmath only.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from numpy.polynomial.legendre import leggauss
from scipy import integrate

from radiometry.lights.line import LineLight
from radiometry.lights.strip import StripLight

DATA = json.loads((Path(__file__).parents[1] / "data" / "line_reference.json").read_text())


def build(case: dict, strength: float = 1.0) -> LineLight:
    """The light a reference row describes, with unit strength unless told."""
    profile = case["profile"]
    if profile == "isotropic":
        return LineLight(case["start"], case["end"], profile, intensity_per_length=strength)
    if profile == "lambertian":
        return LineLight(case["start"], case["end"], profile, radiance=strength,
                         width=case["width"], normal=case["strip_normal"], sides=case["sides"])
    return LineLight(case["start"], case["end"], profile, radiance=strength,
                     radius=case["radius"])


def _ids(case: dict) -> str:
    return f"{case['profile']}-{case['label']}-{case.get('sides', '')}".replace(" ", "_")


@pytest.mark.parametrize("case", DATA, ids=[_ids(c) for c in DATA])
def test_line_light_matches_30_digit_quadrature_of_defining_integral(case):
    # Random configurations carry float64 input rounding (rtol 1e-13); the stress set (far
    # field 1e6 L, 1e-6 L from the segment or its ends, on the line's extension, grazing
    # n·l ~ 1e-8, horizon crossings, scales 1e-6 and 1e6) has dyadic geometry (rtol 1e-12).
    # Receiver normals are float64 unit vectors, whose products n_i d_i round: the answer's own
    # sensitivity to that is the stored condition number κ = ∫ Σ|n_i d_i| … / E (1e8 at
    # grazing n·d ~ 1e-8 |d|), and the dot products and differences that carry n round at
    # most ~8 times, so the tolerance also allows 8 κ units of 2^-53.
    got = build(case).irradiance(case["point"], case["normal"])
    assert got.shape == (1,)
    if case["E"] == 0.0:
        assert got[0] == 0.0
    else:
        assert got[0] == pytest.approx(case["E"], rel=reference_rtol(case), abs=0.0)


def reference_rtol(case: dict) -> float:
    """Relative tolerance against a row of line_reference.json (see the test above)."""
    rtol = 1e-13 if case["kind"] == "random" else 1e-12
    return rtol + 8.0 * 2.0**-53 * case["normal_condition"]


def test_line_light_reference_set_covers_every_profile_and_stress_case():
    for profile in ("isotropic", "lambertian", "cylinder"):
        rows = [c for c in DATA if c["profile"] == profile]
        assert len([c for c in rows if c["E"] > 0.0]) >= 20
        labels = " ".join(c["label"] for c in rows)
        for word in ("far field", "1e-6 L", "grazing", "horizon", "scale 1e-6", "scale 1e6",
                     "on the line"):
            assert word in labels


def test_line_light_on_the_segment_is_infinite_or_edge_on_zero():
    p, n = [[0.3, 0.0, 0.0]], [[0.0, 0.6, 0.8]]
    iso = LineLight((0, 0, 0), (1, 0, 0), intensity_per_length=1.0)
    cyl = LineLight((0, 0, 0), (1, 0, 0), "cylinder", radiance=1.0, radius=0.01)
    lam = LineLight((0, 0, 0), (1, 0, 0), "lambertian", radiance=1.0, width=0.01,
                    normal=(0, 0, 1), sides="both")
    assert iso.irradiance([[0.3, 0.0, 0.0]], [[1.0, 0.0, 0.0]])[0] == np.inf
    assert cyl.irradiance([[0.3, 0.0, 0.0]], [[1.0, 0.0, 0.0]])[0] == np.inf
    assert lam.irradiance(p, n)[0] == 0.0
    # On the line's extension the tube and the strip are seen edge on: exactly 0.
    assert cyl.irradiance([[2.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0]])[0] == 0.0
    assert lam.irradiance([[2.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0]])[0] == 0.0
    # An isotropic line seen end on: ∫ ds / s² from 1 to 2 = 1/2.
    e = iso.irradiance([[2.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0]])[0]
    assert e == pytest.approx(0.5, rel=1e-15)


def test_line_light_shapes_rgb_broadcast_and_blocks():
    light = LineLight((-1, 0, 1), (1, 0.5, 1.2), intensity_per_length=[1.0, 0.5, 0.0],
                      color=[0.5, 1.0, 1.0])
    scalar = LineLight((-1, 0, 1), (1, 0.5, 1.2), intensity_per_length=1.0)
    rng = np.random.default_rng(3)
    p = rng.uniform(-2, 2, size=(20000, 3))  # more than one evaluation block
    e = scalar.irradiance(p, [0.0, 0.0, 1.0])
    assert e.shape == (20000,)
    one_by_one = np.array([scalar.irradiance(q, [0.0, 0.0, 1.0])[0] for q in p[::997]])
    # The isotropic line calls no library function: the same correctly rounded operations on a
    # row alone or in a block give the same bits.
    np.testing.assert_array_equal(e[::997], one_by_one)
    rgb = light.irradiance(p[:5], np.tile([0.0, 0.0, 1.0], (5, 1)))
    assert rgb.shape == (5, 3)
    np.testing.assert_allclose(rgb, e[:5, None] * np.array([0.5, 0.5, 0.0]), rtol=1e-15)
    assert scalar.irradiance(np.empty((0, 3)), np.empty((0, 3))).shape == (0,)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"end": (0, 0, 0), "intensity_per_length": 1.0}, "LineLight.end must differ"),
    ({"end": (1, np.nan, 0), "intensity_per_length": 1.0}, "LineLight.end must be finite"),
    ({"end": (1, 0), "intensity_per_length": 1.0}, "LineLight.end must be a vector of 3"),
    ({"profile": "tube", "radiance": 1.0}, "LineLight.profile"),
    ({}, "LineLight.intensity_per_length is required"),
    ({"intensity_per_length": -1.0}, "LineLight.intensity_per_length must be >= 0"),
    ({"intensity_per_length": np.nan}, "LineLight.intensity_per_length must be finite"),
    ({"intensity_per_length": 1.0, "radius": 0.1}, "LineLight.radius is not used"),
    ({"profile": "lambertian", "radiance": 1.0, "width": 0.1},
     "LineLight.normal is required"),
    ({"profile": "lambertian", "radiance": 1.0, "normal": (0, 0, 1)},
     "LineLight.width is required"),
    ({"profile": "lambertian", "radiance": 1.0, "width": 0.1, "normal": (0, 0, 0)},
     "LineLight.normal must be a non-zero"),
    ({"profile": "lambertian", "radiance": 1.0, "width": 0.1, "normal": (0.1, 0, 1)},
     "LineLight.normal must be perpendicular"),
    ({"profile": "lambertian", "radiance": 1.0, "width": -0.1, "normal": (0, 0, 1)},
     "LineLight.width must be a finite number > 0"),
    ({"profile": "lambertian", "radiance": 1.0, "width": 0.1, "normal": (0, 0, 1),
      "sides": "up"}, "LineLight.sides"),
    ({"profile": "cylinder", "radiance": 1.0}, "LineLight.radius is required"),
    ({"profile": "cylinder", "radiance": 1.0, "radius": 0.0}, "LineLight.radius must be"),
    ({"profile": "cylinder", "radiance": 1.0, "radius": np.nan}, "LineLight.radius must be"),
    ({"profile": "cylinder", "radiance": -2.0, "radius": 0.1}, "LineLight.radiance must be"),
    ({"profile": "cylinder", "radius": 0.1}, "LineLight.radiance is required"),
    ({"intensity_per_length": 1.0, "color": (1, 2)}, "LineLight.color"),
])
def test_line_light_invalid_parameters_raise_naming_the_field(kwargs, match):
    args = {"start": (0, 0, 0), "end": (1, 0, 0)} | kwargs
    with pytest.raises(ValueError, match=match):
        LineLight(**args)


def test_line_light_power_closed_forms_and_from_power_inverts_them():
    a, b = (0, 0, 0), (3, 0, 4)  # L = 5
    iso = LineLight(a, b, intensity_per_length=2.0)
    assert iso.power() == pytest.approx(4 * np.pi * 2.0 * 5, rel=1e-15)
    lam = LineLight(a, b, "lambertian", radiance=2.0, width=0.1, normal=(0, 1, 0), sides="both")
    assert lam.power() == pytest.approx(2 * np.pi * 2.0 * 0.1 * 5, rel=1e-15)
    cyl = LineLight(a, b, "cylinder", radiance=2.0, radius=0.1)
    assert cyl.power() == pytest.approx(np.pi * 2.0 * 2 * np.pi * 0.1 * 5, rel=1e-15)
    for light, kwargs in [(iso, {}),
                          (lam, {"width": 0.1, "normal": (0, 1, 0), "sides": "both"}),
                          (cyl, {"radius": 0.1})]:
        again = LineLight.from_power(light.power(), a, b, light.profile, **kwargs)
        assert float(again.spectrum) == pytest.approx(2.0, rel=1e-15)
    rgb = LineLight.from_power([1.0, 2.0, 0.0], a, b, "cylinder", radius=0.1)
    np.testing.assert_allclose(rgb.power(), [1.0, 2.0, 0.0], rtol=1e-15)
    with pytest.raises(ValueError, match="LineLight.power"):
        LineLight.from_power(-1.0, a, b)


def test_line_light_cylinder_power_equals_the_integral_of_its_intensity():
    # Φ = ∫ dl ∫ dI dω = L · 2R Le · ∫ sin ψ dω, ∫ sin ψ dω = 2π ∫_0^π sin² ψ dψ (quadrature).
    sin_integral = 2 * np.pi * integrate.quad(lambda t: np.sin(t) ** 2, 0.0, np.pi,
                                              epsabs=0, epsrel=1e-13)[0]
    cyl = LineLight((0, 0, 0), (0, 0, 2.0), "cylinder", radiance=1.5, radius=0.2)
    assert cyl.power() == pytest.approx(2.0 * 2 * 0.2 * 1.5 * sin_integral, rel=1e-13)


# --- published limits: the infinitely long line ------------------------------------------

@pytest.mark.parametrize("x", [0.0, 0.7, 3.0, 40.0])
def test_line_light_isotropic_long_line_matches_infinite_line_source(x):
    # Infinite line source of intensity I' per length at height h, horizontal receiver at
    # lateral offset x: E = 2 I' h / (h² + x²) (Moon 1936, linear sources; ∫ h ds / (s² + D²)^1.5
    # = 2h/D²). A line of half-length 1e8 D differs from it by D²/(2·1e16) relative.
    h, half = 1.3, 1e8
    light = LineLight((-half, 0.0, h), (half, 0.0, h), intensity_per_length=2.5)
    got = light.irradiance([[0.0, x, 0.0]], [[0.0, 0.0, 1.0]])[0]
    assert got == pytest.approx(2 * 2.5 * h / (h * h + x * x), rel=1e-13)


@pytest.mark.parametrize(("x", "tilt"), [(0.0, 0.0), (0.8, 0.3), (-2.0, -0.6), (5.0, 1.2)])
def test_line_light_lambertian_long_thin_strip_matches_2d_strip_and_view_factor(x, tilt):
    # A differential strip of width w parallel to the receiver: dF = cos θ1 cos θ2 w / (2 D)
    # (Howell, A Catalog of Radiation Heat Transfer Configuration Factors: differential element
    # to an infinitely long strip of differential width), E = π Le dF; the exact 2D StripLight
    # of the same width differs by O((w/D)²) = 1e-14.
    h, w, half = 1.0, 1e-7, 1e7
    normal = np.array([0.0, np.sin(tilt), -np.cos(tilt)])  # front faces down, tilted
    light = LineLight((-half, 0.0, h), (half, 0.0, h), "lambertian", radiance=1.7, width=w,
                      normal=normal)
    got = light.irradiance([[0.0, x, 0.0]], [[0.0, 0.0, 1.0]])[0]
    d = np.hypot(x, h)
    cos_r, cos_e = h / d, (normal[1] * (x - 0.0) + normal[2] * (0.0 - h)) / d
    assert got == pytest.approx(np.pi * 1.7 * cos_r * cos_e * w / (2 * d), rel=1e-13)
    # The same strip in the 2D mode: its cross-section in the (y, z) plane.
    t = np.array([np.cos(tilt), np.sin(tilt)])  # across the strip, normal rotated clockwise
    c = np.array([0.0, h])
    strip = StripLight(c - 0.5 * w * t, c + 0.5 * w * t, radiance=1.7)
    np.testing.assert_allclose(strip.normal, normal[1:], atol=1e-15)
    e2d = strip.irradiance([[x, 0.0]], [[0.0, 1.0]])[0]
    assert got == pytest.approx(e2d, rel=1e-12)


@pytest.mark.parametrize("dist", [0.05, 1.0, 30.0])
def test_line_light_cylinder_long_tube_matches_infinite_cylinder_view_factor(dist):
    # Differential planar element facing the axis of an infinitely long parallel cylinder of
    # radius R at distance D: F = R / D (Howell's catalog; in the cross-section the tube spans
    # the tangent directions ±asin(R/D), and F = (sin φ2 − sin φ1)/2), so E = π Le R / D —
    # exact for the projected-width model at any R <= D; a tube of half-length 1e6 D is long
    # enough.
    radius, half = 0.01, 1e6 * dist
    light = LineLight((-half, 0.0, 0.0), (half, 0.0, 0.0), "cylinder", radiance=3.0,
                      radius=radius)
    got = light.irradiance([[0.0, 0.6 * dist, -0.8 * dist]], [[0.0, -0.6, 0.8]])[0]
    assert got == pytest.approx(np.pi * 3.0 * radius / dist, rel=1e-13)


# --- energy identity ---------------------------------------------------------------------

def _plane_integral(light: LineLight, y_kink: float | None = None, order: int = 96) -> float:
    """∫∫ E dx dy over the plane z = 0 (normal +z), in coordinates adapted to a segment that
    runs mostly along x at height ~H: y = H tan ψ, and for each y, x = x0 + ρ tan φ with
    ρ = (y² + H²)^½ the distance to the line, so both integrands stay smooth and bounded out
    to infinity. The inner integral is a Gauss–Legendre rule on panels split at the ends of
    the segment's shadow, the outer one scipy's adaptive quad, split at ψ = 0 and where the
    strip's plane meets the floor (a kink of E for a one-sided strip)."""
    xs = sorted({float(light.start[0]), float(light.end[0])})
    x0 = 0.5 * (xs[0] + xs[1])
    height = 0.5 * float(light.start[2] + light.end[2])
    nodes, weights = leggauss(order)

    def strip_of_plane(psi: float) -> float:
        y = height * np.tan(psi)
        rho = np.hypot(y, height)
        cuts = [-np.pi / 2, np.arctan((xs[0] - x0) / rho), np.arctan((xs[1] - x0) / rho),
                np.pi / 2]
        phi = np.concatenate([0.5 * (b - a) * nodes + 0.5 * (b + a)
                              for a, b in zip(cuts[:-1], cuts[1:], strict=True)])
        wts = np.concatenate([0.5 * (b - a) * weights
                              for a, b in zip(cuts[:-1], cuts[1:], strict=True)])
        x = x0 + rho * np.tan(phi)
        p = np.column_stack([x, np.full_like(x, y), np.zeros_like(x)])
        inner = (wts * rho / np.cos(phi) ** 2) @ light.irradiance(p, [0.0, 0.0, 1.0])
        return float(inner * height / np.cos(psi) ** 2)

    cuts = sorted({-np.pi / 2, 0.0, np.pi / 2}
                  | ({float(np.arctan(y_kink / height))} if y_kink is not None else set()))
    return sum(integrate.quad(strip_of_plane, lo, hi, epsabs=0.0, epsrel=1e-11, limit=200)[0]
               for lo, hi in zip(cuts[:-1], cuts[1:], strict=True))


def _plane_integral_polar(light: LineLight, order: int = 96) -> float:
    """∫∫ E dA over z = 0 in polar coordinates about the point where the segment's line meets
    the plane: the tube's E = 2 R Le D ∫ … vanishes there like a cone (D → 0), a kink for any
    Cartesian rule but smooth in (ρ, θ). ρ = H tan χ on a Gauss–Legendre rule, θ by quad."""
    a, b = light.start, light.end
    pierce = a - a[2] / (b[2] - a[2]) * (b - a)
    height = float(np.linalg.norm(0.5 * (a + b) - pierce))
    nodes, weights = leggauss(order)
    chi = np.concatenate([np.pi / 8 * (nodes + 1), np.pi / 8 * (nodes + 3)])  # (0, π/2)
    wts = np.concatenate([np.pi / 8 * weights] * 2)
    rho = height * np.tan(chi)
    jac = wts * height / np.cos(chi) ** 2 * rho

    def ray(theta: float) -> float:
        p = pierce + rho[:, None] * np.array([np.cos(theta), np.sin(theta), 0.0])
        p[:, 2] = 0.0
        return float(jac @ light.irradiance(p, [0.0, 0.0, 1.0]))

    return integrate.quad(ray, 0.0, 2 * np.pi, epsabs=0.0, epsrel=1e-11, limit=200)[0]


@pytest.mark.parametrize("profile", ["isotropic", "cylinder"])
def test_line_light_energy_identity_over_a_plane_below(profile):
    # Each element of an isotropic line or a tube sends half its flux into the half-space
    # below (the patterns are symmetric under ω -> −ω): ∫ E dA = Φ / 2, tilted or not.
    kwargs = {"intensity_per_length": 1.0} if profile == "isotropic" else {
        "radiance": 1.0, "radius": 0.05}
    level = LineLight((-1.0, 0.0, 1.0), (1.0, 0.0, 1.0), profile, **kwargs)
    assert _plane_integral(level) == pytest.approx(level.power() / 2.0, rel=1e-8)
    tilted = LineLight((-0.5, 0.0, 0.7), (0.5, 0.3, 1.5), profile, **kwargs)
    assert _plane_integral_polar(tilted) == pytest.approx(tilted.power() / 2.0, rel=1e-8)


@pytest.mark.parametrize("tilt", [0.0, 0.5, 1.2])
def test_line_light_lambertian_energy_identity_over_a_plane_below(tilt):
    # A Lambertian element whose front normal makes an angle τ with −z sends
    # π Le w (1 + cos τ)/2 per length into the lower half-space (front only).
    normal = np.array([0.0, np.sin(tilt), -np.cos(tilt)])
    light = LineLight((-1.0, 0.0, 1.0), (1.0, 0.0, 1.0), "lambertian", radiance=1.0,
                      width=0.1, normal=normal)
    kink = None if tilt == 0.0 else 1.0 * np.tan(tilt)  # where the strip's plane meets z = 0
    got = _plane_integral(light, y_kink=kink)
    expected = np.pi * 1.0 * 0.1 * 2.0 * (1.0 + np.cos(tilt)) / 2.0
    assert got == pytest.approx(expected, rel=1e-8)


def test_line_light_plane_integral_rule_is_converged():
    light = LineLight((-1.0, 0.0, 1.0), (1.0, 0.0, 1.0), intensity_per_length=1.0)
    assert _plane_integral(light, order=48) == pytest.approx(_plane_integral(light), rel=1e-10)


# --- properties --------------------------------------------------------------------------

coord = st.floats(-2.0, 2.0)
vec = st.tuples(coord, coord, coord)
profiles = st.sampled_from(["isotropic", "lambertian", "cylinder"])


def _light(profile: str, a, b, strip_normal=None, k: float = 1.0, **extra) -> LineLight:
    if profile == "isotropic":
        return LineLight(a, b, profile, intensity_per_length=extra.get("strength", 1.0))
    if profile == "lambertian":
        return LineLight(a, b, profile, radiance=extra.get("strength", 1.0), width=0.1 * k,
                         normal=strip_normal, sides=extra.get("sides", "both"))
    return LineLight(a, b, profile, radiance=extra.get("strength", 1.0), radius=0.05 * k)


def _setup(a, b, p, nrm, aux):
    """Arrays for one random configuration, or None when it is too degenerate to compare:
    receiver within 0.02 of the segment's line, a segment shorter than 0.05, a zero normal."""
    a, b, p, nrm, aux = (np.array(v, dtype=float) for v in (a, b, p, nrm, aux))
    e = b - a
    if np.linalg.norm(e) < 0.05 or np.linalg.norm(nrm) < 0.1:
        return None
    u = e / np.linalg.norm(e)
    if np.linalg.norm(np.cross(u, p - a)) < 0.02:
        return None
    side = np.cross(u, aux)
    if np.linalg.norm(side) < 0.1:
        return None
    return a, b, p, nrm / np.linalg.norm(nrm), side / np.linalg.norm(side)


def _scale(light: LineLight, p, n) -> float:
    """A natural size for absolute errors, > 0 even where E is 0, grazing or edge on:
    I' ∫ (|c_x| + |c_y| + |c_z|) / r³ dl ≥ I' ∫ dl / r² (both faces of three axis-aligned
    receivers) for an isotropic line of I' = 1, w or 2R, which bounds the isotropic line's, the
    Lambertian strip's and the tube's E from above (|cos| ≤ 1, |c_L| ≤ r, D ≤ r)."""
    size = {"isotropic": 1.0, "lambertian": light.width, "cylinder": 2.0 * (light.radius or 0)}
    iso = LineLight(light.start, light.end, intensity_per_length=size[light.profile])
    axes = np.vstack([np.eye(3), -np.eye(3)])
    return float(iso.irradiance(np.tile(p, (6, 1)), axes).sum())


@given(profile=profiles, a=vec, b=vec, p=vec, nrm=vec, aux=vec, t=st.floats(0.05, 0.95))
def test_line_light_split_in_two_sums_to_the_whole(profile, a, b, p, nrm, aux, t):
    cfg = _setup(a, b, p, nrm, aux)
    assume(cfg is not None)
    a, b, p, n, side = cfg
    m = a + t * (b - a)
    whole = _light(profile, a, b, side)
    parts = _light(profile, a, m, side), _light(profile, m, b, side)
    e = whole.irradiance(p, n)[0]
    total = parts[0].irradiance(p, n)[0] + parts[1].irradiance(p, n)[0]
    assert total == pytest.approx(e, rel=1e-12, abs=1e-14 * _scale(whole, p, n))


def _rotation(q) -> np.ndarray:
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@given(profile=profiles, a=vec, b=vec, p=vec, nrm=vec, aux=vec,
       q=st.tuples(coord, coord, coord, coord), shift=vec)
def test_line_light_is_invariant_under_rotation_and_translation(profile, a, b, p, nrm, aux, q,
                                                                shift):
    cfg = _setup(a, b, p, nrm, aux)
    assume(cfg is not None and np.linalg.norm(q) > 0.1)
    a, b, p, n, side = cfg
    rot, s = _rotation(q), np.array(shift)
    light = _light(profile, a, b, side)
    moved = _light(profile, rot @ a + s, rot @ b + s, rot @ side)
    e = light.irradiance(p, n)[0]
    e_moved = moved.irradiance(rot @ p + s, rot @ n)[0]
    # Rotating the inputs rounds them: the comparison carries the problem's conditioning.
    assert e_moved == pytest.approx(e, rel=1e-10, abs=1e-12 * _scale(light, p, n))


@given(profile=profiles, k=st.floats(1e-6, 1e6), x=st.floats(-3.0, 3.0),
       tilt=st.floats(-1.2, 1.2))
def test_line_light_scaling_laws(profile, k, x, tilt):
    # Under x -> k x with I' fixed, E_iso = I' ∫ c / r³ dl scales as k·k / k³ = 1/k; with the
    # width w or radius R scaled too, E = Le (w|c_L| or 2R D) ∫ c / r⁴ dl scales as k^0.
    a, b = np.array([-0.4, 0.1, 1.0]), np.array([0.9, -0.2, 1.3])
    side = np.cross(b - a, [0.3, 1.0, 0.2])
    p, n = np.array([[x, 0.5, 0.0]]), np.array([[0.0, np.sin(tilt), np.cos(tilt)]])
    e1 = _light(profile, a, b, side).irradiance(p, n)[0]
    ek = _light(profile, k * a, k * b, side, k=k).irradiance(k * p, n)[0]
    law = 1.0 / k if profile == "isotropic" else 1.0
    assert ek == pytest.approx(e1 * law, rel=1e-12)


@given(profile=profiles, strength=st.floats(0.0, 1e6), p=vec, nrm=vec)
def test_line_light_is_linear_in_its_strength(profile, strength, p, nrm):
    a, b, side = (-0.5, 0.0, 0.5), (0.5, 0.2, 0.9), (0.0, 0.9, -0.45)
    assume(np.linalg.norm(nrm) > 0.1)
    n = np.array(nrm) / np.linalg.norm(nrm)
    e1 = _light(profile, a, b, side).irradiance(p, n)[0]
    es = _light(profile, a, b, side, strength=strength).irradiance(p, n)[0]
    assert es == pytest.approx(strength * e1, rel=1e-15, abs=0.0)


@given(profile=profiles, a=vec, b=vec, p=vec, nrm=vec, aux=vec)
def test_line_light_is_exactly_zero_behind_the_receiver(profile, a, b, p, nrm, aux):
    cfg = _setup(a, b, p, nrm, aux)
    assume(cfg is not None)
    a, b, p, n, side = cfg
    # Face the receiver away from both ends (then from the whole segment), with a margin.
    n = -(a - p) / np.linalg.norm(a - p) - (b - p) / np.linalg.norm(b - p) + 0.2 * n
    assume(np.linalg.norm(n) > 1e-3)
    n = n / np.linalg.norm(n)  # a unit normal, as the lights require
    assume(n @ (a - p) < -1e-3 * np.linalg.norm(a - p) and n @ (b - p) < -1e-3 * np.linalg.norm(
        b - p))
    assert _light(profile, a, b, side).irradiance(p, n)[0] == 0.0


@given(a=vec, b=vec, p=vec, nrm=vec, aux=vec)
def test_line_light_lambertian_back_side_is_exactly_zero(a, b, p, nrm, aux):
    cfg = _setup(a, b, p, nrm, aux)
    assume(cfg is not None)
    a, b, p, n, side = cfg
    c_side = side @ (p - a)  # > 0: the receiver is in front of the strip
    assume(abs(c_side) > 1e-3)
    front, back = ("front", "back") if c_side < 0 else ("back", "front")
    assert _light("lambertian", a, b, side, sides=front).irradiance(p, n)[0] == 0.0
    both = _light("lambertian", a, b, side, sides="both").irradiance(p, n)[0]
    assert _light("lambertian", a, b, side, sides=back).irradiance(p, n)[0] == both


ROUNDED = json.loads((Path(__file__).parent.parent / "data"
                      / "line_rounded_reference.json").read_text())


@pytest.mark.parametrize("case", ROUNDED, ids=[_ids(c) for c in ROUNDED])
def test_line_light_beside_the_middle_with_rounded_coordinates_keeps_full_precision(case):
    # D = 1e-6 L, a million times less than the distance to either end, from inputs that are
    # not exactly representable: e × (end − p) cancels by 10^6 unless formed exactly. The
    # answer's own one-ulp sensitivity (~1e-10) is far above the tolerance: the closed form is
    # held to the exact value for the float64 inputs as given.
    assert case["ulp_sensitivity"] > 1e-11
    got = build(case).irradiance(case["point"], case["normal"])[0]
    assert got == pytest.approx(case["E"], rel=1e-14, abs=0.0)
