"""StripLight (2D) against 30-digit quadrature of its defining integral, and its invariants."""

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from radiometry.lights.strip import StripLight


def reference_irradiance(light: StripLight, p, n, dps: int = 30) -> float:
    """E = ∫ Le (π/2) max(cos θr, 0) · cos θe / r dl, split at the receiver's horizon."""
    mp.mp.dps = dps
    a = [mp.mpf(float(v)) for v in light.start]
    b = [mp.mpf(float(v)) for v in light.end]
    p = [mp.mpf(float(v)) for v in p]
    n = [mp.mpf(float(v)) for v in n]
    e = [b[0] - a[0], b[1] - a[1]]
    length = mp.sqrt(e[0] ** 2 + e[1] ** 2)
    nl = [e[1] / length, -e[0] / length]

    def f(t):
        d = [a[0] + t * e[0] - p[0], a[1] + t * e[1] - p[1]]
        r = mp.sqrt(d[0] ** 2 + d[1] ** 2)
        cos_r = max((n[0] * d[0] + n[1] * d[1]) / r, 0)
        cos_e = -(nl[0] * d[0] + nl[1] * d[1]) / r
        cos_e = {"front": max(cos_e, 0), "back": max(-cos_e, 0), "both": abs(cos_e)}[light.sides]
        return mp.pi / 2 * cos_r * cos_e / r

    breaks = {mp.mpf(0), mp.mpf(1)}
    ne = n[0] * e[0] + n[1] * e[1]
    if ne != 0:  # the receiver's horizon crossing (a kink)
        breaks.add(-(n[0] * (a[0] - p[0]) + n[1] * (a[1] - p[1])) / ne)
    # the foot of the perpendicular and a geometric grading around it (near-singular peak)
    foot = ((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / length**2
    h = abs((p[0] - a[0]) * e[1] - (p[1] - a[1]) * e[0]) / length**2
    breaks.add(foot)
    for k in range(0, 40):
        breaks.update({foot - h * mp.mpf(4) ** k, foot + h * mp.mpf(4) ** k})
    breaks = sorted(t for t in breaks if 0 <= t <= 1)
    return float(mp.quad(f, breaks) * length)


def _random_cases(count: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    for i in range(count):
        light = StripLight(rng.normal(size=2), rng.normal(size=2),
                           sides=("front", "back", "both")[i % 3])
        p = 2.0 * rng.normal(size=2)
        t = rng.uniform(0.0, 2.0 * np.pi)
        yield light, p, np.array([np.cos(t), np.sin(t)])


@pytest.mark.parametrize("case", list(_random_cases(24)), ids=lambda c: "")
def test_strip_light_random_configurations_match_quadrature(case):
    light, p, n = case
    expected = reference_irradiance(light, p, n)
    got = light.irradiance(p, n)[0]
    assert got == pytest.approx(expected, rel=1e-13, abs=1e-300)


@pytest.mark.parametrize("x", [10.0, 1e3, 1e6])
def test_strip_light_far_field_keeps_full_relative_precision(x):
    light = StripLight.from_center((2.0, 1.5), 1.0, 30.0)
    p, n = np.array([x, 0.0]), np.array([0.0, 1.0])
    expected = reference_irradiance(light, p, n, dps=40)
    assert light.irradiance(p, n)[0] == pytest.approx(expected, rel=1e-13)


@pytest.mark.parametrize("eps", [1e-3, 1e-6, 1e-9])
def test_strip_light_crossing_the_horizon_far_away_is_precise(eps):
    # A unit strip 1e6 away, straddling the receiver's horizon by eps on one side.
    light = StripLight((1e6, -1.0 + eps), (1e6, eps), sides="both")
    p, n = np.array([0.0, 0.0]), np.array([0.0, 1.0])
    expected = reference_irradiance(light, p, n, dps=40)
    assert light.irradiance(p, n)[0] == pytest.approx(expected, rel=1e-12)


def test_strip_light_behind_or_on_its_back_side_gives_exactly_zero():
    light = StripLight((-1.0, 1.0), (1.0, 1.0))  # front normal (0, -1): faces down
    n_up = np.array([[0.0, 1.0]])
    assert light.irradiance([[0.0, 2.0]], n_up)[0] == 0.0  # above: sees the back side
    assert light.irradiance([[0.0, 0.0]], -n_up)[0] == 0.0  # facing away
    assert light.irradiance([[3.0, 1.0]], [[-1.0, 0.0]])[0] == 0.0  # on the strip's line
    assert light.irradiance([[0.0, 0.0]], n_up)[0] > 0.0


def test_strip_light_rgb_color_is_a_hadamard_product():
    light = StripLight((-1.0, 1.0), (1.0, 1.0), radiance=[1.0, 0.5, 0.0], color=[0.5, 1.0, 1.0])
    scalar = StripLight((-1.0, 1.0), (1.0, 1.0))
    e = light.irradiance([[0.0, 0.0], [0.3, 0.2]], [[0.0, 1.0], [0.0, 1.0]])
    e1 = scalar.irradiance([[0.0, 0.0], [0.3, 0.2]], [[0.0, 1.0], [0.0, 1.0]])
    np.testing.assert_allclose(e, e1[:, None] * np.array([0.5, 0.5, 0.0]), rtol=1e-15)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"start": (0, 0), "end": (0, 0)}, "zero length"),
    ({"start": (0, np.nan), "end": (1, 0)}, "StripLight.start must be finite"),
    ({"start": (0, 0), "end": (1, 0), "radiance": -1.0}, "StripLight.radiance must be >= 0"),
    ({"start": (0, 0), "end": (1, 0), "sides": "top"}, "StripLight.sides"),
    ({"start": (0, 0, 0), "end": (1, 0)}, "StripLight.start must be a vector of 2"),
])
def test_strip_light_invalid_parameters_raise_naming_the_field(kwargs, match):
    with pytest.raises(ValueError, match=match):
        StripLight(**kwargs)


def test_strip_light_power_matches_lambertian_flux_and_from_power_inverts_it():
    light = StripLight.from_power(3.0, (0.0, 0.0), (2.0, 0.0), sides="both")
    assert light.power() == pytest.approx(3.0, rel=1e-15)
    assert float(light.spectrum) == pytest.approx(3.0 / (np.pi * 2.0 * 2.0), rel=1e-15)


finite = st.floats(-3.0, 3.0)


@given(ax=finite, ay=finite, bx=finite, by=finite, t=st.floats(0.05, 0.95),
       px=finite, py=finite, phi=st.floats(0.0, 6.28))
def test_strip_light_split_in_two_sums_to_the_whole(ax, ay, bx, by, t, px, py, phi):
    a, b = np.array([ax, ay]), np.array([bx, by])
    if np.hypot(*(b - a)) < 1e-3:
        return
    m = a + t * (b - a)
    p, n = np.array([[px, py]]), np.array([[np.cos(phi), np.sin(phi)]])
    whole = StripLight(a, b, sides="both").irradiance(p, n)[0]
    parts = (StripLight(a, m, sides="both").irradiance(p, n)[0]
             + StripLight(m, b, sides="both").irradiance(p, n)[0])
    assert parts == pytest.approx(whole, rel=1e-12, abs=1e-15)


@given(k=st.floats(1e-6, 1e6), x=st.floats(-5.0, 5.0))
def test_strip_light_is_invariant_under_uniform_scaling(k, x):
    # 2D irradiance depends on angles only: scaling the whole scene leaves it unchanged.
    p, n = np.array([[x, 0.0]]), np.array([[0.0, 1.0]])
    e1 = StripLight((0.2, 1.0), (1.5, 1.7)).irradiance(p, n)[0]
    ek = StripLight((0.2 * k, 1.0 * k), (1.5 * k, 1.7 * k)).irradiance(p * k, n)[0]
    assert ek == pytest.approx(e1, rel=1e-12)


STRESS = [
    # (start, end, receiver, normal, sides): a unit strip 1e-6 in front of its middle and of an end
    ((-0.5, 1e-6), (0.5, 1e-6), (0.0, 0.0), (0.0, 1.0), "front"),
    ((0.0, 1e-6), (1.0, 1e-6), (0.0, 0.0), (0.0, 1.0), "front"),
    ((1e-6, -0.5), (1e-6, 0.5), (0.0, 0.0), (1.0, 0.0), "both"),
    # grazing: the strip seen at n·l ≈ 1e-8 (just above the receiver's horizon)
    ((1.0, 1e-8), (2.0, 2e-8), (0.0, 0.0), (0.0, 1.0), "both"),
    ((1.0, 0.0), (2.0, 1e-8), (0.0, 0.0), (0.0, 1.0), "both"),
    # far field along several directions at 1e6 lengths
    ((0.0, 1e6), (1.0, 1e6), (0.3, 0.0), (0.0, 1.0), "front"),
    ((1e6, 1e6), (1e6 + 0.6, 1e6 + 0.8), (0.0, 0.0), (0.6, 0.8), "both"),
    # scaled geometry: the Bonus 2 strip at 1e-6 and 1e6
    ((1.5669873e-6, 1.25e-6), (2.4330127e-6, 1.75e-6), (1e-6, 0.0), (0.0, 1.0), "front"),
    ((1.5669873e6, 1.25e6), (2.4330127e6, 1.75e6), (1e6, 0.0), (0.0, 1.0), "front"),
]


@pytest.mark.parametrize(("a", "b", "p", "n", "sides"), STRESS)
def test_strip_light_stress_set_matches_quadrature(a, b, p, n, sides):
    light = StripLight(a, b, sides=sides)
    expected = reference_irradiance(light, np.array(p), np.array(n), dps=40)
    assert expected > 0.0
    assert light.irradiance(p, n)[0] == pytest.approx(expected, rel=1e-12)
