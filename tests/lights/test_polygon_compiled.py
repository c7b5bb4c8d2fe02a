"""The compiled closed forms of polygon and rectangle lights (the ``fast`` extra)
against the same 30-digit references as the numpy path, and against the numpy path itself.

The compiled kernels are used from ``_compiled.MIN_RECEIVERS`` receivers on; here that threshold
is lowered to 1 so that every reference configuration goes through them.
"""

import json
from pathlib import Path

import numpy as np
import pytest

import radiometry.lights.polygon as polygon_module
from radiometry.lights import _compiled
from radiometry.lights.polygon import PolygonLight, RectLight

pytestmark = pytest.mark.skipif(not _compiled.AVAILABLE, reason="the 'fast' extra (numba) "
                                "is not installed")

DATA = Path(__file__).parent.parent / "data"
POLYGON = json.loads((DATA / "polygon_reference.json").read_text())
HORIZON = json.loads((DATA / "polygon_horizon_reference.json").read_text())
RECT = json.loads((DATA / "rect_reference.json").read_text())


@pytest.fixture
def compiled(monkeypatch):
    monkeypatch.setattr(_compiled, "MIN_RECEIVERS", 1)


def _light(case):
    if "corner" in case:
        return RectLight(case["corner"], case["edge1"], case["edge2"], radiance=1.0,
                         sides=case["sides"])
    if case.get("kind") == "rect":
        return RectLight([-0.5, -0.5, 1.5], [0.0, 0.8, 0.2], [1.0, 0.0, 0.0], radiance=1.0)
    return PolygonLight(case["vertices"], radiance=1.0, sides=case["sides"])


@pytest.mark.parametrize("case", POLYGON + HORIZON + RECT,
                         ids=[c["label"] for c in POLYGON + HORIZON + RECT])
def test_compiled_contour_matches_quadrature_of_defining_integral(compiled, case):
    got = _light(case).irradiance(case["p"], case["n"])[0]
    assert got == pytest.approx(case["expected"], rel=case["rtol"], abs=1e-300)


LIGHTS = {
    "rect": RectLight((-0.5, -0.5, 1.5), (0.0, 0.8, 0.2), (1.0, 0.0, 0.0), radiance=1.0),
    "pentagon-back": PolygonLight(
        [[0.6 * np.cos(t), 0.6 * np.sin(t), 1.0] for t in np.linspace(0, 2 * np.pi, 6)[:-1]],
        radiance=1.0, sides="back"),
    "non-convex-both": PolygonLight([[0, 0, 1], [1, 0, 1], [1, 1, 1], [0.5, 0.3, 1], [0, 1, 1]],
                                    radiance=2.0, sides="both"),
    "comb": PolygonLight([[0, 0, 1], [3, 0, 1], [3, 2, 1], [2, 2, 1], [2, 0.5, 1], [1.5, 0.5, 1],
                          [1.5, 2, 1], [0.5, 2, 1], [0.5, 0.5, 1], [0, 0.5, 1]], radiance=1.0,
                         sides="front"),
}


@pytest.mark.parametrize("name", list(LIGHTS))
def test_compiled_contour_agrees_with_the_numpy_path(monkeypatch, name):
    light = LIGHTS[name]
    rng = np.random.default_rng(11)
    p = rng.uniform(-2.5, 2.5, size=(30000, 3))
    n = rng.normal(size=p.shape)
    n /= np.linalg.norm(n, axis=1)[:, None]
    _assert_contour_paths_agree(monkeypatch, light, p, n, lit_at_least=3000)


EPS = np.finfo(np.float64).eps   # 2^-52: one ulp of a value in [1, 2), relative
#: Rounding of one edge term, in ulps of its magnitude: a math library's atan2 (< 1 ulp in
#: glibc, <= 4 in numpy's AVX-512 SVML) and ~4 for its products, square root and quotient.
TERM_ULPS = 8.0


def _contour_amplification(light, p, n):
    """The compiled contour sum's amplification of its terms' rounding, Σ|terms| / |Σ terms|
    (each term counted by its parts' magnitudes), per receiver; 0 where nothing emits."""
    loop = light._polygon._loop if isinstance(light, RectLight) else light._loop
    in_plane = ((loop.off_plane, polygon_module.PLANE_ULPS) if hasattr(loop, "off_plane")
                else ())
    _, amp, _ = _compiled.polygon_contour(p, n, loop.vx, loop.vy, loop.frame, loop.centroid,
                                          light.sides, loop.convex,
                                          (polygon_module.FAR_FIELD_RATIO * loop.radius) ** 2,
                                          *in_plane)
    return amp


def _assert_contour_paths_agree(monkeypatch, light, p, n, lit_at_least):
    """Exactly 0 on both paths where nothing emits towards the receiver (a convention), and
    elsewhere |fast − slow| <= 2 · TERM_ULPS · amplification ulps of the value: each path's sum
    is within TERM_ULPS ulps of its terms' magnitudes, which the sum amplifies by ``amp``
    relative to its value (receivers redone by the numpy code keep the smaller of the two)."""
    monkeypatch.setattr(_compiled, "MIN_RECEIVERS", 1)
    fast = light.irradiance(p, n)
    monkeypatch.setattr(_compiled, "MIN_RECEIVERS", 10**18)
    slow = light.irradiance(p, n)
    amp = _contour_amplification(light, p, n)
    dark = amp == 0.0
    assert np.all(fast[dark] == 0.0) and np.all(slow[dark] == 0.0)  # nothing emits: exactly 0
    assert (slow > 0.0).sum() > lit_at_least
    rows = ~dark & np.isfinite(amp)       # amp = inf: a sum of exactly 0, redone on both paths
    assert rows.sum() > 0.99 * (~dark).sum()
    gap = np.abs(fast - slow)[rows]
    allowed = 2.0 * TERM_ULPS * EPS * amp[rows] * np.maximum(fast, slow)[rows]
    assert np.all(gap <= allowed), f"worst gap {np.max(gap / np.maximum(allowed, 1e-300)):.3g}"


def test_compiled_contour_redoes_the_receivers_it_flags(compiled):
    # A sliver above the horizon: the contour sum cancels by ~10^4, so the receiver must be
    # redone by the quadrature (the horizon references hold it to 1e-13 on both paths).
    light = LIGHTS["rect"]
    loop = light._polygon._loop
    case = next(c for c in HORIZON if c["kind"] == "rect" and c["rtol"] <= 1e-13)
    p, n = np.array([case["p"]]), np.array([case["n"]])
    e, amp, far = _compiled.polygon_contour(p, n, loop.vx, loop.vy, loop.frame, loop.centroid,
                                            "front", loop.convex,
                                            (polygon_module.FAR_FIELD_RATIO * loop.radius) ** 2)
    assert amp[0] > polygon_module.AMPLIFICATION_LIMIT
    assert light.irradiance(p, n)[0] == pytest.approx(case["expected"], rel=1e-13)
