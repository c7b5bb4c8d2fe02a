"""Failures the adversarial sweep (``radiometry.bench.adversarial``) found, each against
30-digit mpmath references (generators in tests/data/): far receivers facing a polygon light,
receivers next to a line light's line whose direction b − a rounds, and 2D receivers next to an
end of a long strip.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from radiometry.bench import adversarial as adv
from radiometry.lights import LineLight, PolygonLight, StripLight, _compiled

EPS = 2.0**-52
DATA = Path(__file__).parent.parent / "data"
PATHS = adv.PATHS if _compiled.AVAILABLE else adv.PATHS[:1]


# --------------------------------------------------------------------------------------------
# Failures the sweep found, against 30-digit references


def _on(path, light, p, n):
    with adv.use_path(path):
        return light.irradiance(p, n)[0]


FAR_FACING = json.loads((DATA / "polygon_far_facing_reference.json").read_text())


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("case", FAR_FACING, ids=[c["label"] for c in FAR_FACING])
def test_polygon_far_away_facing_the_receiver_matches_reference(case, path):
    # Each contour term was off by eps (r/ℓ)² (1.5e-5 at r = 1.2e6 ℓ, 1.3e-4 for the rectangle)
    # while the terms all had one sign; tolerance: the answer's one-ulp sensitivity plus 8 ulps
    # of evaluation (generate_polygon_far_facing_reference.py).
    light = PolygonLight(case["vertices"], radiance=1.0, sides=case["sides"])
    got = _on(path, light, [case["p"]], [case["n"]])
    rtol = case["ulp_sensitivity"] + 8.0 * EPS
    assert got == pytest.approx(case["expected"], rel=rtol, abs=0.0)


def test_polygon_far_facing_set_reaches_a_million_sizes_at_every_scale():
    labels = " ".join(c["label"] for c in FAR_FACING)
    for word in ("convex-1e-06-1e+06", "non-convex-1-1e+06", "rect-1e+06-1e+06"):
        assert word in labels
    assert all(c["ulp_sensitivity"] < 1e-15 for c in FAR_FACING)


LINE = json.loads((DATA / "line_extension_reference.json").read_text())


def _line(case):
    kw = {"intensity_per_length": 1.0}
    if case["profile"] == "lambertian":
        kw = {"radiance": 1.0, "width": case["width"], "normal": case["strip_normal"],
              "sides": case["sides"]}
    elif case["profile"] == "cylinder":
        kw = {"radiance": 1.0, "radius": case["radius"]}
    return LineLight(case["start"], case["end"], case["profile"], **kw)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("case", LINE, ids=[c["label"] for c in LINE])
def test_line_next_to_its_line_with_an_inexact_direction_matches_reference(case, path):
    # The rounding of b − a moved the line by eps |v| at the receiver, as much as its distance
    # D (errors 2.5e-11 … 6e-3). Tolerance as test_line's for its stress set: 1e-12 plus
    # 8 ulps × the condition number in the normal (generate_line_extension_reference.py).
    got = _on(path, _line(case), [case["point"]], [case["normal"]])
    rtol = 1e-12 + 8.0 * 2.0**-53 * case["normal_condition"]
    assert got == pytest.approx(case["E"], rel=rtol, abs=0.0)


def test_line_extension_set_covers_every_profile_next_to_and_beyond_the_segment():
    for profile in ("isotropic", "lambertian", "cylinder"):
        rows = [c for c in LINE if c["profile"] == profile]
        assert any("beyond ends" in c["label"] for c in rows)
        assert any("near line" in c["label"] for c in rows)
        assert any("designed" in c["label"] for c in rows)


STRIP = json.loads((DATA / "strip_end_reference.json").read_text())


@pytest.mark.parametrize("case", STRIP, ids=[c["label"] for c in STRIP])
def test_strip_next_to_an_end_of_a_long_strip_matches_reference(case):
    # sin δ came from a × e, formed from the far end: 10^-4 m² of rounding against |a × b|
    # (errors up to 3.4e-3, and values above π Le). Tolerance: the answer's one-ulp
    # sensitivity plus 8 ulps of evaluation (generate_strip_end_reference.py).
    light = StripLight(case["start"], case["end"], radiance=1.0, sides=case["sides"])
    got = light.irradiance([case["point"]], [case["normal"]])[0]
    rtol = case["ulp_sensitivity"] + 8.0 * EPS
    assert got == pytest.approx(case["E"], rel=rtol, abs=0.0)


def test_strip_seen_edge_on_from_its_own_line_gives_zero_in_any_frame():
    # A receiver on the strip's line beyond an end, its normal along the strip's: the exact
    # answer is 0 (cos θ = 0 along the whole strip); in a rotated frame the point is off the
    # line by rounding only, which gave π Le before.
    rot = np.array([[0.6, -0.8], [0.8, 0.6]])
    for scale in (1e-6, 1.0, 1e6):
        a, b = rot @ [-0.5 * scale, 0.0], rot @ [0.5 * scale, 0.0]
        light = StripLight(a, b, radiance=1.0, sides="both")
        p = rot @ [0.52 * scale, 0.0]
        for n in (light.normal, -light.normal):
            assert light.irradiance([p], [n])[0] == 0.0
    # Axis-aligned, exactly on its line: 0, and just off it the value grows from 0.
    light = StripLight([-0.5, 0.0], [0.5, 0.0], sides="both")
    assert light.irradiance([[0.52, 0.0]], [[0.0, 1.0]])[0] == 0.0
    assert 0.0 < light.irradiance([[0.52, 1e-9]], [[0.0, -1.0]])[0] < 1e-6
