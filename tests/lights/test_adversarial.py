"""Adversarial receivers for every light kind (``radiometry.bench.adversarial``): a seeded
sample of 10^4 receivers per kind gives no NaN, no inf, nothing negative or above the physical
bound, the same bits for every input layout, NaN exactly where a receiver is at a point or spot
light, and a line light's documented limit on its segment; on the numpy path and on the
compiled one. The benchmark runs the same checks on 10^6 receivers per kind.

Then the failures that sweep found, each against 30-digit mpmath references (generators in
tests/data/): far receivers facing a polygon light, receivers next to a line light's line whose
direction b − a rounds, and 2D receivers next to an end of a long strip.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from radiometry.bench import adversarial as adv
from radiometry.lights import LineLight, PolygonLight, StripLight, _compiled

EPS = 2.0**-52
DATA = Path(__file__).parent.parent / "data"
#: Receivers per light kind, and the seed (not the benchmark's: another sample of the set).
SAMPLE = 10_000
SEED = 20261222

#: The paths this run can take: the compiled one only with numba and without
#: RADIOMETRY_COMPILED=0 (then "compiled" would silently be the numpy path again).
PATHS = adv.PATHS if _compiled.enabled(_compiled.MIN_RECEIVERS) else adv.PATHS[:1]


@pytest.fixture(scope="module", params=adv.KINDS)
def report(request):
    # Every layout on the numpy path; C float64 and float32 on the compiled one (the layouts
    # reach both paths as the same C-contiguous float64 array, vectors.receivers).
    return adv.check_kind(request.param, SAMPLE, seed=SEED, all_layouts=("numpy",))


def _examples(report) -> str:
    return "\n".join(f"{e}" for e in report.examples[:8])


def test_sample_has_no_nan_inf_negative_or_value_above_the_bound(report):
    c = report.counts
    assert c["receivers"] >= SAMPLE
    assert (c["nan"], c["inf"], c["negative"], c["above bound"]) == (0, 0, 0, 0), \
        _examples(report)


def test_sample_gives_the_same_bits_for_every_layout(report):
    # Equality is legitimate: each layout holds the same float64 values and takes the same
    # code path (float32 inputs are compared with the float64 array of their values).
    assert report.counts["layout mismatch"] == 0, _examples(report)


def test_sample_raises_no_warning_and_no_exception(report):
    assert (report.counts["warnings"], report.counts["exceptions"]) == (0, 0), \
        _examples(report)


def test_singular_receivers_get_nan_or_the_documented_limit(report):
    assert report.counts["singular wrong"] == 0, _examples(report)
    if report.kind in ("point", "spot", "line"):
        assert report.counts["singular"] > 0


def test_sample_runs_on_every_path_and_the_bound_is_reached(report):
    assert report.paths == (PATHS if report.kind in adv.COMPILED_KINDS else adv.PATHS[:1])
    # The bounds are attained (facing receivers, receivers next to an area light): a bound
    # far above every value would let wrong values through.
    assert report.worst_ratio > 0.99


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("kind", ["point", "spot"])
def test_receiver_at_a_delta_light_is_nan_in_every_layout(kind, path):
    made = adv.singular_cases(kind)
    assert made
    with adv.use_path(path):
        for light, p, n in made:
            for name, pts, nrm, p64, _ in adv.layouts(p, n):
                # (the float32 copy of a position is, in general, beside the light)
                at = adv.singular(light, p64)
                assert at.all() or name == "float32"
                e = light.irradiance(pts, nrm)
                assert np.all(np.isnan(e[at])) and np.all(np.isfinite(e[~at]))


@pytest.mark.parametrize("path", PATHS)
def test_receiver_on_a_line_light_gets_its_documented_limit(path):
    made = adv.segment_cases("line")
    assert len(made) >= 12
    infinite = dict.fromkeys(("isotropic", "lambertian", "cylinder"), 0)
    with adv.use_path(path):
        for light, p, n in made:
            expected, alternative = adv.segment_limit(light, p, n)
            got = light.irradiance(p, n)
            assert np.all((got == expected) | (got == alternative))
            infinite[light.profile] += int(np.sum(got == np.inf))
    assert infinite["isotropic"] > 0 and infinite["cylinder"] > 0
    assert infinite["lambertian"] == 0


def test_bounds_are_the_closed_forms_where_those_are_known():
    from radiometry.lights import DirectionalLight, PointLight

    p, n = np.array([[0.0, 0.0, -2.0]]), np.array([[0.0, 0.0, 1.0]])
    assert adv.bound(PointLight([0.0, 0.0, 0.0], 3.0), p, n) == pytest.approx(3.0 / 4.0)
    opengl = PointLight([0.0, 0.0, 0.0], 2.0, attenuation=(1.0, 0.5, 0.25))
    assert adv.bound(opengl, p, n) == pytest.approx(2.0 / (1.0 + 1.0 + 1.0))
    assert adv.bound(DirectionalLight([0.0, 0.0, -1.0], 2.0), p, n) == pytest.approx(2.0)
    # Isotropic line, receiver on the perpendicular bisector of a long segment: 2 I' sin(δ/2)/ρ.
    line = LineLight([-1e3, 0.0, 0.0], [1e3, 0.0, 0.0], intensity_per_length=1.0)
    q = np.array([[0.0, 0.5, 0.0]])
    assert adv.bound(line, q, np.array([[0.0, -1.0, 0.0]])) == pytest.approx(4.0, rel=1e-6)
    # Area lights: π Le next to the emitter, 0 on the non-emitting side.
    sq = PolygonLight([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], radiance=2.0)
    assert adv.bound(sq, np.array([[0.0, 0.0, 1e-9]]), n) == pytest.approx(2.0 * np.pi)
    assert adv.bound(sq, np.array([[0.0, 0.0, -1.0]]), n) == 0.0
    strip = StripLight([-0.5, 0.0], [0.5, 0.0])       # front normal (0, −1)
    assert adv.bound(strip, np.array([[0.0, -1e-9]]), np.array([[0.0, 1.0]])) == \
        pytest.approx(np.pi)
    assert adv.bound(strip, np.array([[0.0, 1.0]]), np.array([[0.0, -1.0]])) == 0.0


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
