"""Light constructors at the ends of float64: directions of any finite length, positions refused
beyond vectors.MAX_COORDINATE with the field named, never NaN, a wrong number or a warning."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from radiometry.lights.directional import DirectionalLight
from radiometry.lights.disk import DiskLight
from radiometry.lights.line import LineLight
from radiometry.lights.point import PointLight
from radiometry.lights.polygon import PolygonLight, RectLight
from radiometry.lights.spot import SpotLight
from radiometry.lights.strip import StripLight
from radiometry.vectors import MAX_COORDINATE, MAX_DELTA_COORDINATE

P = np.array([[0.1, -0.2, 0.0], [0.4, 0.3, 0.1], [-0.6, 0.2, -0.1]])
N = np.array([[0.0, 0.0, 1.0], [0.0, 0.6, 0.8], [0.6, 0.0, 0.8]])

#: Light with a direction d (unit-length or not), by kind.
DIRECTED = {
    "spot": lambda d: SpotLight((0.0, 0.0, 2.0), d, 5.0, cutoff_deg=60.0, exponent=2.0),
    "directional": lambda d: DirectionalLight(d, 10.0),
    "disk": lambda d: DiskLight((0.0, 0.0, 2.0), d, 0.5, radiance=1.0),
    "line-lambertian": lambda d: LineLight((-0.5, 0.0, 2.0), (0.5, 0.0, 2.0), "lambertian",
                                           radiance=1.0, width=0.05, normal=d),
}


@pytest.mark.parametrize("kind", sorted(DIRECTED))
@pytest.mark.parametrize("scale", [1e308, 2.0**600, 1e-300, 2.0**-1060])
def test_a_direction_of_any_finite_length_gives_the_unit_directions_answer(kind, scale):
    make = DIRECTED[kind]
    d = np.array([0.0, 0.375, -1.0])  # dyadic: scaled by 2^-1060 it stays exact
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow or underflow on the way
        got = make(scale * d).irradiance(P, N)
    ref = make(d / np.linalg.norm(d)).irradiance(P, N)
    # Scaled by a power of two and normalised, the direction is the unit one to an ulp or two of
    # its components; these receivers are far from grazing (condition < 10): 1e-14.
    assert np.all(np.isfinite(got)) and np.any(ref > 0.0)
    np.testing.assert_allclose(got, ref, rtol=1e-14, atol=0.0)


@pytest.mark.parametrize("make, field", [
    (lambda x: LineLight(x, (0.0, 0.0, 2.0), "isotropic", intensity_per_length=1.0),
     "LineLight.start"),
    (lambda x: DiskLight(x, (0.0, 0.0, -1.0), 0.5), "DiskLight.center"),
    (lambda x: RectLight(x, (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)), "RectLight.corner"),
    (lambda x: RectLight((0.0, 0.0, 2.0), (1.0, 0.0, 0.0), (0.0, x[2], 0.0)),
     "RectLight.edge2"),
    (lambda x: PolygonLight([x, (1.0, 0.0, 2.0), (0.0, 1.0, 2.0)]), "PolygonLight.vertices"),
    (lambda x: StripLight(x[:2], (0.0, 1.0)), "StripLight.start"),
])
@pytest.mark.parametrize("big", [1e308, 1e100, 2.0 * MAX_COORDINATE])
def test_a_position_beyond_the_float64_range_of_the_closed_forms_is_refused_by_name(make, field,
                                                                                   big):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=rf"^{field} coordinates must be within ±1e\+50 m"):
            make(np.array([big, 0.0, big]))


@pytest.mark.parametrize("make, field", [
    (lambda x: PointLight(x, 1.0), "PointLight.position"),
    (lambda x: SpotLight(x, (0.0, 0.0, -1.0), 1.0, cutoff_deg=30.0), "SpotLight.position"),
])
@pytest.mark.parametrize("big", [1e308, 2.0 * MAX_DELTA_COORDINATE])
def test_a_delta_light_beyond_its_range_is_refused_by_name(make, field, big):
    # A point or spot light squares one distance only: it is held to 1e150 m, not 1e50.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=rf"^{field} coordinates must be within ±1e\+150 m"):
            make(np.array([big, 0.0, big]))


def test_positions_at_the_limit_are_accepted_and_answer_finite_numbers():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        light = PointLight((MAX_COORDINATE, 0.0, 0.0), 1.0)
        e = light.irradiance([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])
    assert e[0] == pytest.approx(1.0 / MAX_COORDINATE**2, rel=1e-15)
