"""The receiver rule, the same for every light (radiometry.vectors.receivers).

- Undefined in, NaN out: a receiver with a NaN or infinite coordinate in its point or its
  normal gets NaN (every channel), and the other receivers of the batch are unaffected.
- Normals are unit vectors: a finite normal whose length differs from 1 by more than
  ``UNIT_TOLERANCE`` (1e-6) is refused with a ValueError that names the light and the argument,
  a zero normal included; within the tolerance it is divided by its length.
- A receiver exactly at a point or spot light's position is undefined: NaN.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from radiometry.lights.directional import DirectionalLight
from radiometry.lights.disk import DiskLight
from radiometry.lights.line import LineLight
from radiometry.lights.point import PointLight
from radiometry.lights.polygon import PolygonLight, RectLight
from radiometry.lights.spot import SpotLight
from radiometry.lights.strip import StripLight

EPS = 2.0**-52

#: One light of every kind (scalar and RGB), with the receivers' dimension.
LIGHTS = {
    "point": (lambda: PointLight((0.2, -0.1, 2.0), 3.0), 3),
    "point-rgb": (lambda: PointLight((0.2, -0.1, 2.0), 3.0, color=(1.0, 0.5, 0.25)), 3),
    "point-opengl": (lambda: PointLight((0.2, -0.1, 2.0), 3.0, attenuation=(1.0, 0.2, 0.1)), 3),
    "spot": (lambda: SpotLight((0.0, 0.0, 2.0), (0.1, 0.0, -1.0), 4.0, cutoff_deg=50.0,
                               exponent=3.7), 3),
    "directional": (lambda: DirectionalLight((0.3, -0.2, -1.0), 100.0), 3),
    "line-isotropic": (lambda: LineLight((-0.5, 0.0, 1.5), (0.5, 0.2, 1.6), "isotropic",
                                         intensity_per_length=2.0), 3),
    "line-lambertian": (lambda: LineLight((-0.5, 0.0, 1.5), (0.5, 0.0, 1.5), "lambertian",
                                          radiance=2.0, width=0.05, normal=(0.0, 0.0, -1.0),
                                          sides="both"), 3),
    "line-cylinder": (lambda: LineLight((-0.5, 0.0, 1.5), (0.5, 0.2, 1.6), "cylinder",
                                        radiance=2.0, radius=0.02), 3),
    # A non-convex pentagon in the tilted plane z = 2 + x/10 + y/20 (all vertices exact).
    "polygon": (lambda: PolygonLight([(0.0, 0.0, 2.0), (1.0, 0.0, 2.1), (1.25, 0.75, 2.1625),
                                      (0.5, 0.5, 2.075), (-0.25, 1.0, 2.025)], radiance=1.5,
                                     sides="both"), 3),
    "rect": (lambda: RectLight((-0.5, -0.5, 2.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0),
                               radiance=(1.0, 2.0, 3.0), sides="both"), 3),
    "disk": (lambda: DiskLight((0.3, -0.2, 1.0), (0.2, 0.1, -1.0), 0.4, radiance=2.0), 3),
    "strip": (lambda: StripLight((-0.5, 1.5), (0.5, 1.6), radiance=2.0, sides="both"), 2),
}
KINDS = sorted(LIGHTS)
#: The class each kind's messages name.
OWNERS = {"point": "PointLight", "spot": "SpotLight", "directional": "DirectionalLight",
          "line": "LineLight", "polygon": "PolygonLight", "rect": "RectLight",
          "disk": "DiskLight", "strip": "StripLight"}


def _receivers(rng: np.random.Generator, m: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """m receivers within 1 m of the origin with unit normals facing up on average."""
    p = rng.uniform(-1.0, 1.0, size=(m, dim))
    n = rng.normal(size=(m, dim))
    n[:, -1] = np.abs(n[:, -1]) + 0.5
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return p, n


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), bad=st.sampled_from([np.nan, np.inf, -np.inf]),
       where=st.sampled_from(["point", "normal", "both"]), data=st.data())
def test_undefined_receivers_give_nan_and_leave_the_others_alone(kind, seed, bad, where, data):
    make, dim = LIGHTS[kind]
    light = make()
    rng = np.random.default_rng(seed)
    m = 24
    p, n = _receivers(rng, m, dim)
    rows = sorted(data.draw(st.sets(st.integers(0, m - 1), min_size=1, max_size=m)))
    cols = data.draw(st.lists(st.integers(0, dim - 1), min_size=len(rows), max_size=len(rows)))
    pb, nb = p.copy(), n.copy()
    for r, c in zip(rows, cols, strict=True):
        if where in ("point", "both"):
            pb[r, c] = bad
        if where in ("normal", "both"):
            nb[r, c] = bad
    got = light.irradiance(pb, nb)
    ref = light.irradiance(p, n)
    undefined = np.zeros(m, dtype=bool)
    undefined[rows] = True
    flat = got.reshape(m, -1)
    assert np.isnan(flat[undefined]).all()
    assert np.isfinite(flat[~undefined]).all()
    # The other rows are the same receivers at the same places of an array of the same length,
    # evaluated by the same code path: each row's value depends on that row alone, so they
    # agree to the last bits; 4 ulps of the largest value leave room for nothing but a
    # different order of the same additions.
    ok = ~undefined
    scale = float(np.max(np.abs(ref), initial=0.0))
    np.testing.assert_allclose(flat[ok], ref.reshape(m, -1)[ok], rtol=4 * EPS,
                               atol=4 * EPS * scale)


@pytest.mark.parametrize("kind", KINDS)
def test_a_batch_of_only_undefined_receivers_is_all_nan(kind):
    make, dim = LIGHTS[kind]
    p = np.full((3, dim), np.nan)
    n = np.zeros((3, dim))
    n[:, -1] = 1.0
    assert np.isnan(make().irradiance(p, n)).all()


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1),
       factor=st.one_of(st.floats(0.0, 1.0 - 2e-6), st.floats(1.0 + 2e-6, 1e6)))
def test_a_normal_that_is_not_unit_is_refused_with_the_light_named(kind, seed, factor):
    make, dim = LIGHTS[kind]
    light = make()
    p, n = _receivers(np.random.default_rng(seed), 5, dim)
    n[3] *= factor  # one bad row among good ones, zero normals included (factor 0)
    owner = OWNERS[kind.split("-")[0]]
    with pytest.raises(ValueError, match=rf"{owner}\.irradiance: normals must be "
                                         r"unit vectors .* at row 3 \(1 such rows\)"):
        light.irradiance(p, n)


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), factor=st.floats(1.0 - 0.9e-6, 1.0 + 0.9e-6))
def test_a_normal_within_the_unit_tolerance_is_normalised(kind, seed, factor):
    make, dim = LIGHTS[kind]
    light = make()
    p, n = _receivers(np.random.default_rng(seed), 8, dim)
    e = light.irradiance(p, n)
    e_scaled = light.irradiance(p, n * factor)
    # Such a normal is divided by its length (vectors.UNIT_ROUNDING), which moves its
    # direction by a few ulps: E(f n) = E(n) to the rounding of n amplified by the receiver's
    # condition number (below 1e3 for these receivers, away from grazing), never scaled by f.
    scale = float(np.max(np.abs(e), initial=0.0))
    np.testing.assert_allclose(e_scaled, e, rtol=1e-12, atol=1e-13 * scale)


@pytest.mark.parametrize("light", [PointLight((1.0, 2.0, 3.0), 5.0),
                                   PointLight((1.0, 2.0, 3.0), 5.0, attenuation=(0.0, 1.0, 1.0)),
                                   SpotLight((1.0, 2.0, 3.0), (0.0, 0.0, -1.0), 5.0,
                                             cutoff_deg=40.0)])
def test_a_receiver_at_a_delta_light_is_nan_and_its_neighbours_finite(light):
    p = np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 2.0], [1.0, 2.0, 3.0 - 2.0**-40]])
    n = np.array([[0.0, 0.0, 1.0]] * 3)
    e = light.irradiance(p, n)
    assert np.isnan(e[0]) and np.isfinite(e[1:]).all() and (e[1:] > 0.0).all()
