"""Failures the adversarial sweep (``radiometry.bench.adversarial``) found, each against
30-digit mpmath references (generators in tests/data/): far receivers facing a polygon light.
"""

import json
from pathlib import Path

import pytest

from radiometry.bench import adversarial as adv
from radiometry.lights import PolygonLight, _compiled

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
