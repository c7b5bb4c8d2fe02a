"""The compiled path of point, spot and directional lights (the ``fast`` extra) against the same
30-digit references as the numpy path, and against the numpy path itself to the rounding
error each path's formulas allow (in ulps, from the answer's own condition numbers).

The compiled kernels are used from ``_compiled.MIN_RECEIVERS`` receivers on; here that threshold
is lowered to 1 so that every reference configuration goes through them.
"""

import numpy as np
import pytest

import tests.lights.test_cie171_point as cie171
import tests.lights.test_directional as directional_tests
import tests.lights.test_point as point_tests
import tests.lights.test_spot as spot_tests
from radiometry.lights import _compiled, _compiled_delta
from radiometry.lights.directional import DirectionalLight
from radiometry.lights.point import GRAZING, PointLight
from radiometry.lights.spot import SpotLight

pytestmark = pytest.mark.skipif(not _compiled.AVAILABLE, reason="the 'fast' extra (numba) "
                                "is not installed")


@pytest.fixture
def compiled(monkeypatch):
    monkeypatch.setattr(_compiled, "MIN_RECEIVERS", 1)


# --- the reference configurations of the numpy path, through the compiled kernels -------------

@pytest.mark.parametrize("case", list(point_tests._random_cases(24)), ids=lambda c: "")
def test_compiled_point_random_configurations_match_mpmath(compiled, case):
    pos, intensity, p, n, att = case
    expected = point_tests.reference_irradiance(pos, intensity, p, n, att)
    got = PointLight(pos, intensity, attenuation=att).irradiance(p, n)[0]
    assert got == pytest.approx(expected, rel=1e-13, abs=1e-300)


@pytest.mark.parametrize("case", list(point_tests._stress_cases()), ids=lambda c: "")
def test_compiled_point_stress_configurations_match_mpmath(compiled, case):
    pos, intensity, p, n, att = case
    expected = point_tests.reference_irradiance(pos, intensity, p, n, att, dps=40)
    got = PointLight(pos, intensity, attenuation=att).irradiance(p, n)[0]
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-300)


def test_compiled_point_grazing_cosine_keeps_its_sign(compiled):
    for pos, intensity, p, n, _ in point_tests._grazing_cases():
        e = PointLight(pos, intensity).irradiance(p, n)[0]
        assert (e > 0.0) == (point_tests.reference_irradiance(pos, intensity, p, n, dps=40) > 0)


def test_compiled_point_edge_cases(compiled):
    for att in ("inverse_square", (1.0, 0.0, 0.0), (0.0, 1.0, 1.0)):
        light = PointLight((1.0, 2.0, 3.0), 5.0, attenuation=att)
        # At the light the irradiance is undefined (I/r² with r = 0): NaN, as numpy's 1/0·0.
        assert np.isnan(light.irradiance([[1.0, 2.0, 3.0]], [[0.0, 0.0, 1.0]])[0])
    light = PointLight((0.0, 0.0, 1.0), 1.0)
    p = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    n = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])  # away, in-plane, above
    assert np.array_equal(light.irradiance(p, n), np.zeros(3))
    gl = PointLight((0.0, 0.0, 5.0), 2.0, attenuation={"constant": 1.0, "linear": 0.5,
                                                       "quadratic": 0.25})
    assert gl.irradiance([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])[0] == pytest.approx(
        2.0 / (1.0 + 2.5 + 6.25), rel=1e-15)


@pytest.mark.parametrize("case", list(spot_tests._random_cases(24)), ids=lambda c: "")
def test_compiled_spot_random_configurations_match_mpmath(compiled, case):
    args, p, n = case
    expected = spot_tests.reference_irradiance(args, p, n)
    assert spot_tests._light(args).irradiance(p, n)[0] == pytest.approx(expected, rel=1e-13,
                                                                         abs=1e-300)


@pytest.mark.parametrize("case", list(spot_tests._stress_cases()), ids=lambda c: "")
def test_compiled_spot_stress_configurations_match_mpmath(compiled, case):
    args, p, n = case
    expected = spot_tests.reference_irradiance(args, p, n, dps=40)
    assert expected > 0.0
    assert spot_tests._light(args).irradiance(p, n)[0] == pytest.approx(expected, rel=1e-12)


def test_compiled_spot_outside_the_cone_or_behind_gives_exactly_zero(compiled):
    spot = SpotLight((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), 5.0, cutoff_deg=30.0, exponent=2.0)
    p = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0], [0.1, 0.0, 0.0],
                  [0.0, 0.0, 1.0]])
    n = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [0.0, 0.0, 1.0],
                  [0.0, 0.0, 1.0]])
    e = spot.irradiance(p, n)
    assert np.all(e[[0, 1, 2]] == 0.0)  # away; 45° > 30°; behind
    assert e[3] > 0.0
    assert np.isnan(e[4])  # at the light: undefined, NaN


def test_compiled_cie171_case_5_2_illuminance_is_exact(compiled):
    labels, points, normals = cie171._case()
    e = cie171.LAMBERTIAN_SOURCE.irradiance(points, normals)
    for label, got in zip(labels, e, strict=True):
        x, y, _, published = cie171.TABLE_11[label]
        assert got == pytest.approx(cie171.exact_illuminance(x, y), rel=1e-14)
        assert got == pytest.approx(published, rel=cie171.E_TABLE_REL_DEVIATION)
        point = PointLight((0.0, 0.0, cie171.HEIGHT), cie171.exact_intensity(x, y))
        assert point.irradiance([x, y, 0.0], [0.0, 0.0, 1.0])[0] == pytest.approx(
            cie171.exact_illuminance(x, y), rel=1e-14)


@pytest.mark.parametrize("case", list(directional_tests._random_cases(24))
                         + list(directional_tests._stress_cases()), ids=lambda c: "")
def test_compiled_directional_configurations_match_mpmath(compiled, case):
    d, e_normal, p, n = case
    expected = directional_tests.reference_irradiance(d, e_normal, n, dps=40)
    got = DirectionalLight(d, e_normal).irradiance(p, n)[0]
    assert got == pytest.approx(expected, rel=1e-13, abs=1e-300)


def test_compiled_directional_facing_away_or_edge_on_gives_exactly_zero(compiled):
    sun = DirectionalLight((0.0, 0.0, -1.0), 3.0)
    n = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(sun.irradiance(np.zeros((3, 3)), n), [0.0, 0.0, 3.0])


# --- agreement with the numpy path ----------------------------------------------------------

EPS = np.finfo(np.float64).eps   # 2^-52: one ulp of a value in [1, 2), relative


def _paths(monkeypatch, light, p, n):
    """(compiled, numpy) irradiance of ``light`` at p, n."""
    monkeypatch.setattr(_compiled, "MIN_RECEIVERS", 1)
    fast = light.irradiance(p, n)
    monkeypatch.setattr(_compiled, "MIN_RECEIVERS", 10**18)
    slow = light.irradiance(p, n)
    return fast, slow


def _rounding_ulps(light, p, n):
    """Bound (N,) on either path's relative rounding error [ulps], from the formula's condition
    numbers (point.py and spot.py notes):

    * 8 for the distance law (d², √, two divisions or the OpenGL polynomial) and the products;
    * the receiver cosine n·d: ~3 roundings of |d|, so 3 |d|/|n·d|, at most 3·64 (below 1/64 it
      is recomputed in double-double: ~2);
    * a spot's cos^e θ: cos θ carries ~3 roundings of the axis offset, amplified by e / cos θ
      (at most 64: the axis offset is recomputed in double-double below 1/64 too), and 4 more
      for a math library's pow (non-integer e: < 1 ulp in glibc, ≤ 4 in numpy's AVX-512 SVML);
    * a smooth edge: ~1e-16·max(θc, 0.1)/(θc − θ) (spot.py notes), i.e. 4·max(θc, 0.1)/(θc − θ).
    """
    p = np.broadcast_to(np.asarray(p, dtype=float), np.broadcast_shapes(np.shape(p),
                                                                        np.shape(n)))
    n = np.broadcast_to(np.asarray(n, dtype=float), p.shape)
    if isinstance(light, DirectionalLight):
        d = np.broadcast_to(-light.direction, p.shape)
    else:
        d = light.position - p
    r = np.linalg.norm(d, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cond = r / np.abs(np.einsum("ij,ij->i", n, d))
    ulps = 8.0 + np.where(cond <= 1.0 / GRAZING, 3.0 * cond, 2.0)
    if isinstance(light, SpotLight) and light.cutoff_deg != 180.0:
        with np.errstate(divide="ignore", invalid="ignore"):
            u = -d / r[:, None]
            cos_t = u @ light.direction
            theta = np.arctan2(np.linalg.norm(np.cross(u, light.direction), axis=1), cos_t)
            if light.exponent != 0.0:
                ulps += 3.0 * light.exponent * np.minimum(1.0 / np.abs(cos_t), 1.0 / GRAZING)
                if light.exponent != int(light.exponent) and light.exponent != 0.5:
                    ulps += 4.0
            if light.penumbra > 0.0:
                edge = (theta > light.cutoff - light.penumbra) & (theta <= light.cutoff)
                ulps += np.where(edge, 4.0 * max(light.cutoff, 0.1) / (light.cutoff - theta), 0.0)
    return np.nan_to_num(ulps, nan=np.inf, posinf=np.inf)


def _assert_paths_agree(monkeypatch, light, p, n, lit_at_least):
    """The compiled and the numpy path give the same exact zeros (behind the receiver, outside
    the cone: a convention, exactly 0) and NaNs (at the light), and elsewhere agree to the sum
    of their rounding bounds (:func:`_rounding_ulps` each); returns the numpy path's values."""
    fast, slow = _paths(monkeypatch, light, p, n)
    assert fast.shape == slow.shape
    lit = slow != 0.0
    assert lit.sum() >= lit_at_least
    # The same receivers are exactly 0 (a convention) and NaN (at the light) on both paths.
    assert np.all((fast == 0.0) == (slow == 0.0))
    assert np.all(np.isnan(fast) == np.isnan(slow))
    ulps = 2.0 * _rounding_ulps(light, p, n)
    if fast.ndim == 2:
        ulps = ulps[:, None]
    both = np.isfinite(slow) & lit
    gap = np.abs(fast - slow)[both]
    allowed = (np.broadcast_to(ulps, slow.shape)[both] * EPS
               * np.maximum(np.abs(fast), np.abs(slow))[both])
    assert np.all(gap <= allowed), f"worst gap {np.max(gap / allowed):.3g} × the bound"
    return slow


def _unit_rows(v):
    return v / np.linalg.norm(v, axis=1)[:, None]


def _box(count, seed, half=2.0):
    """Receivers uniform in a box, normals uniform on the sphere (as the benchmark's)."""
    rng = np.random.default_rng(seed)
    p = rng.uniform(-half, half, size=(count, 3))
    return p, _unit_rows(rng.normal(size=(count, 3)))


def _grazing_normals(position, p, rng):
    """Normals tilted out of the plane perpendicular to p → position by ±10^(−16…−1) rad."""
    l_dir = _unit_rows(position - p)
    t = _unit_rows(np.cross(l_dir, rng.normal(size=p.shape)))
    eps = rng.choice([-1.0, 1.0], p.shape[0]) * 10.0 ** rng.uniform(-16.0, -1.0, p.shape[0])
    return _unit_rows(t + eps[:, None] * l_dir)


ATTENUATIONS = ["inverse_square", (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0),
                (0.3, 0.7, 0.2), {"constant": 1e-3, "quadratic": 2.0}]


@pytest.mark.parametrize("att", ATTENUATIONS, ids=str)
def test_compiled_point_agrees_with_the_numpy_path_on_random_receivers(monkeypatch, att):
    p, n = _box(60000, seed=1)
    light = PointLight((0.2, -0.1, 0.7), 3.0, attenuation=att)
    _assert_paths_agree(monkeypatch, light, p, n, lit_at_least=25000)


@pytest.mark.parametrize("att", ATTENUATIONS[:2] + ATTENUATIONS[4:5], ids=str)
def test_compiled_point_agrees_with_the_numpy_path_at_grazing_incidence(monkeypatch, att):
    rng = np.random.default_rng(2)
    position = np.array([0.3, -0.4, 1.1])
    p = rng.uniform(-3.0, 3.0, size=(20000, 3))
    n = _grazing_normals(position, p, rng)
    light = PointLight(position, 1.7, attenuation=att)
    e = _assert_paths_agree(monkeypatch, light, p, n, lit_at_least=8000)
    # Every receiver is refined; its sign is the mpmath sign.
    for k in range(0, 20000, 997):
        ref = point_tests.reference_irradiance(position, 1.7, p[k], n[k], att, dps=40)
        assert (e[k] > 0.0) == (ref > 0.0)


def test_compiled_point_agrees_with_the_numpy_path_at_extreme_scales_and_at_the_light(monkeypatch):
    rng = np.random.default_rng(3)
    for k in (1e-140, 1e-6, 1e6, 1e140):
        position = k * np.array([0.1, 0.2, -0.3])
        p = k * rng.normal(size=(5000, 3))
        p[:50] = position                        # receivers at the light: NaN
        p[50:100] = position + k * 1e-9 * rng.normal(size=(50, 3))
        n = _unit_rows(rng.normal(size=p.shape))
        # The OpenGL factor's (kc + kl d + kq d²) d overflows beyond d ~ 1e102.
        for att in ("inverse_square",) if abs(np.log10(k)) > 100 else ("inverse_square",
                                                                       (0.3, 0.7, 0.2)):
            e = _assert_paths_agree(monkeypatch, PointLight(position, 2.0, attenuation=att), p,
                                  n, lit_at_least=2000)
            assert np.isnan(e[:50]).all() and np.isfinite(e[50:]).all()


def test_compiled_point_agrees_with_the_numpy_path_for_rgb_and_broadcast_inputs(monkeypatch):
    p, n = _box(30000, seed=4)
    light = PointLight((0.1, 0.0, 1.0), [2.0, 1.0, 0.5], color=[0.5, 0.25, 1.0])
    e = _assert_paths_agree(monkeypatch, light, p, n, lit_at_least=10000)
    assert e.shape == (30000, 3)
    wide = np.zeros((p.shape[0], 6))
    wide[:, ::2] = p                             # a non-contiguous view, one normal for all
    _assert_paths_agree(monkeypatch, light, wide[:, ::2], [0.0, 0.0, 1.0], lit_at_least=10000)


def _cone_receivers(spot, count, seed, max_ratio=1.4):
    """Receivers at angles 0 … max_ratio·θc from the spot's axis (inside, in the smooth edge,
    outside), some behind the spot, at distances 1e-3 … 1e3, normals towards the light tilted
    up to ~60°, plus a tenth grazing; and the angle of each [rad]."""
    rng = np.random.default_rng(seed)
    a = spot.direction
    theta = rng.uniform(0.0, max_ratio * spot.cutoff, count)
    theta[: count // 10] = rng.uniform(0.5 * np.pi, np.pi, count // 10)   # behind the spot
    phi = rng.uniform(0.0, 2.0 * np.pi, count)
    t, b = spot_tests._frame(a)
    u = (np.cos(theta)[:, None] * a + np.sin(theta)[:, None]
         * (np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * b))
    dist = 10.0 ** rng.uniform(-3.0, 3.0, count)
    p = spot.position + dist[:, None] * u
    n = _unit_rows(-u + 0.6 * rng.normal(size=u.shape))
    g = count // 10
    n[-g:] = _grazing_normals(spot.position, p[-g:], rng)
    return p, n, theta


SPOTS = {
    "hard": dict(cutoff_deg=35.0),
    "hard-exponent-8": dict(cutoff_deg=40.0, exponent=8.0),
    "exponent-3.7": dict(cutoff_deg=50.0, exponent=3.7),
    "exponent-100": dict(cutoff_deg=20.0, exponent=100.0),
    "penumbra": dict(cutoff_deg=45.0, penumbra_deg=15.0),
    "penumbra-exponent-2": dict(cutoff_deg=40.0, exponent=2.0, penumbra_deg=10.0),
    "penumbra-full-exponent-0.5": dict(cutoff_deg=60.0, exponent=0.5, penumbra_deg=60.0),
    "narrow-penumbra": dict(cutoff_deg=2.0, exponent=12.0, penumbra_deg=1.5),
    "very-narrow-penumbra": dict(cutoff_deg=0.01, penumbra_deg=0.005),
    "cutoff-90-lambertian": dict(cutoff_deg=90.0, exponent=1.0),
    "cutoff-90-penumbra": dict(cutoff_deg=90.0, exponent=3.0, penumbra_deg=30.0),
    "no-cutoff": dict(cutoff_deg=180.0, exponent=3.0),
}


@pytest.mark.parametrize("att", ATTENUATIONS[:1] + ATTENUATIONS[4:], ids=str)
@pytest.mark.parametrize("name", list(SPOTS))
def test_compiled_spot_agrees_with_the_numpy_path_in_and_around_its_cone(monkeypatch, name, att):
    spot = SpotLight((0.3, -0.4, 1.2), (0.2, 0.1, -1.0), 2.5, attenuation=att, **SPOTS[name])
    p, n, theta = _cone_receivers(spot, 40000, seed=5)
    e = _assert_paths_agree(monkeypatch, spot, p, n, lit_at_least=8000)
    if spot.cutoff_deg == 180.0:
        return
    # The set reaches every region of the cone: full intensity, the smooth edge, outside.
    inner = spot.cutoff - spot.penumbra
    if inner > 0.0:
        assert np.sum((e > 0.0) & (theta < 0.95 * inner)) > 1000
    if spot.cutoff < 0.45 * np.pi:
        assert np.sum((theta > 1.05 * spot.cutoff) & (theta < 0.5 * np.pi)) > 1000
    if spot.penumbra > 0.0:
        edge = (theta > inner) & (theta < spot.cutoff)
        assert np.sum(edge & (e > 0.0)) > 1000


@pytest.mark.parametrize("name", ["hard-exponent-8", "penumbra-exponent-2", "narrow-penumbra"])
def test_compiled_spot_agrees_with_the_numpy_path_on_random_receivers(monkeypatch, name):
    p, n = _box(60000, seed=6)
    spot = SpotLight((0.0, 0.0, 2.0), (0.1, 0.0, -1.0), 5.0, **SPOTS[name])
    _assert_paths_agree(monkeypatch, spot, p, n, lit_at_least=20 if "narrow" in name else 5000)


def test_compiled_spot_agrees_with_the_numpy_path_near_its_own_plane(monkeypatch):
    # Cut-off 90°: cos θ ~ 1e-16 … 1e-2 is recomputed in double-double along the axis.
    rng = np.random.default_rng(7)
    spot = SpotLight((0.1, 0.2, 0.3), (0.3, -0.2, -1.0), 1.0, 90.0, exponent=1.0,
                     penumbra_deg=1.0)
    cos_t = rng.choice([-1.0, 1.0], 20000) * 10.0 ** rng.uniform(-16.0, -1.5, 20000)
    t, b = spot_tests._frame(spot.direction)
    phi = rng.uniform(0.0, 2.0 * np.pi, 20000)
    u = (cos_t[:, None] * spot.direction + np.sqrt(1.0 - cos_t**2)[:, None]
         * (np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * b))
    p = spot.position + rng.uniform(0.5, 3.0, 20000)[:, None] * u
    _assert_paths_agree(monkeypatch, spot, p, _unit_rows(-u), lit_at_least=5000)


def test_compiled_spot_agrees_with_the_numpy_path_for_rgb(monkeypatch):
    spot = SpotLight((0.0, 0.0, 2.0), (0.0, 0.0, -1.0), [1.0, 2.0, 4.0], 40.0, 2.0, 5.0,
                     color=[0.5, 0.5, 0.25])
    p, n, _ = _cone_receivers(spot, 30000, seed=8)
    e = _assert_paths_agree(monkeypatch, spot, p, n, lit_at_least=5000)
    assert e.shape == (30000, 3)


@pytest.mark.parametrize("direction", [(0.3, -0.2, -1.0), (1e-150, 2e-150, -3e-150),
                                       (3e150, -1e150, 2e150), (0.0, 0.0, -1.0)], ids=str)
def test_compiled_directional_agrees_with_the_numpy_path(monkeypatch, direction):
    rng = np.random.default_rng(9)
    sun = DirectionalLight(direction, 2.0)
    p, n = _box(40000, seed=10)
    _assert_paths_agree(monkeypatch, sun, p, n, lit_at_least=15000)
    # Grazing: |cos| from 1e-16 to 1e-1, both signs.
    g = _grazing_normals(np.zeros(3), -sun.direction * np.ones((20000, 1)), rng)
    _assert_paths_agree(monkeypatch, sun, np.zeros((20000, 3)), g, lit_at_least=8000)
    rgb = DirectionalLight(direction, [2.0, 1.0, 3.0], color=[0.5, 1.0, 2.0])
    assert _assert_paths_agree(monkeypatch, rgb, p, n, lit_at_least=15000).shape == (40000, 3)


# --- dispatch -------------------------------------------------------------------------------

@pytest.mark.parametrize("kernel", ["point_irradiance", "spot_irradiance",
                                    "directional_irradiance"])
def test_compiled_path_is_taken_from_the_threshold_read_at_call_time(monkeypatch, kernel):
    monkeypatch.setenv(_compiled.SWITCH, "1")   # the dispatch is under test, whatever the run's
    calls = []
    original = getattr(_compiled_delta, kernel)

    def spy(*args, **kwargs):
        calls.append(args[0].shape[0])
        return original(*args, **kwargs)

    monkeypatch.setattr(_compiled_delta, kernel, spy)
    light = {"point_irradiance": PointLight((0.0, 0.0, 1.0), 1.0),
             "spot_irradiance": SpotLight((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), 1.0, 30.0),
             "directional_irradiance": DirectionalLight((0.0, 0.0, -1.0), 1.0)}[kernel]
    p, n = _box(100, seed=12)
    monkeypatch.setattr(_compiled, "MIN_RECEIVERS", 101)
    light.irradiance(p, n)
    assert calls == []
    monkeypatch.setattr(_compiled, "MIN_RECEIVERS", 100)
    light.irradiance(p, n)
    assert calls == [100]

