"""Generate polygon_far_facing_reference.json: receivers far from a polygon or rectangle light
(10^2 … 10^6 × its size) whose normals face it (30-digit mpmath references).

Run once from the repository root (about half a minute):

    python tests/data/generate_polygon_far_facing_reference.py

Seen from a receiver that faces the light, every term of Lambert's contour sum has the same
sign and is of order (ℓ/r)², but each is formed from parts of order ℓ/r and 1 (n·(d_i × d_{i+1})
with d_i of length r): the loss is inside the terms, and Σ|terms| / |Σ terms| = 1 does not show
it (the contour sum was 1.5e-5 off at r = 1.2e6 ℓ). The lights are the adversarial benchmark's
(``radiometry.bench.adversarial``: a convex and a non-convex pentagon and a 1.2 m × 0.8 m
rectangle), rotated, shifted and scaled by 1e-6, 1 and 1e6; normals point at the centroid or
are tilted from it by up to 30°. ``ulp_sensitivity`` is the largest relative change of the
reference under the six one-ulp moves of the receiver's point and normal: the answer's own
conditioning, from which the test's tolerance follows.
"""

from __future__ import annotations

import json
import sys
from multiprocessing import Pool
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from reference_polygon_disk import polygon_reference  # noqa: E402

HERE = Path(__file__).parent

CONVEX = [[1.0, 0.0], [0.4, 0.9], [-0.7, 0.6], [-0.8, -0.5], [0.3, -0.8]]
NON_CONVEX = [[-1.0, -0.8], [1.0, -0.8], [1.0, 1.2], [0.0, -0.5], [-1.0, 1.2]]
RECT = [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]]


def rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0.0:
        q[:, 0] = -q[:, 0]
    return q


def cases() -> list[dict]:
    rng = np.random.default_rng(11)
    out = [dict(label="pentagon-shifted-1.2e6-found", sides="front",
                vertices=[[-2.269192602085429, 0.8133683024917234, -2.8099823354145106],
                          [-3.3491323247235707, 0.8100789095736302, -2.8709690172596765],
                          [-3.7291632523002813, -0.19215214894176977, -2.4822410925716167],
                          [-2.8836028445819273, -0.8312904482949321, -2.1715485899277356],
                          [-2.011307743489355, -0.1355826220356026, -2.4062651787991194]],
                p=[-909931.5630795298, 842293.9684472826, -54618.26131056661],
                n=[0.7331433459266075, -0.6786489656513308, 0.044004724109096685])]
    for name, v2, sides in (("convex", CONVEX, "front"), ("non-convex", NON_CONVEX, "both"),
                            ("rect", RECT, "front")):
        v3 = np.concatenate([np.array(v2), np.zeros((len(v2), 1))], axis=1)
        for scale in (1e-6, 1.0, 1e6):
            rot = rotation(rng)
            shift = rng.uniform(-4.0, 4.0, 3)
            verts = (v3 @ rot.T + shift) * scale
            centroid = verts.mean(axis=0)
            nl = rot[:, 2]
            for k, ratio in enumerate((1e2, 1e4, 1e6)):
                # Above the front, in a direction up to 80° from the light's normal.
                w = rng.normal(size=3)
                w -= (w @ nl) * nl
                w /= np.linalg.norm(w)
                a = rng.uniform(0.0, np.deg2rad(80.0))
                d = np.cos(a) * nl + np.sin(a) * w
                p = centroid + ratio * 2.0 * scale * d
                toward = -d
                if k == 1:                      # tilted from the light by up to 30°
                    t = rng.normal(size=3)
                    t -= (t @ toward) * toward
                    t /= np.linalg.norm(t)
                    b = rng.uniform(0.0, np.deg2rad(30.0))
                    toward = np.cos(b) * toward + np.sin(b) * t
                n = toward / np.linalg.norm(toward)
                out.append(dict(label=f"{name}-{scale:g}-{ratio:g}", sides=sides,
                                vertices=verts.tolist(), p=p.tolist(), n=n.tolist()))
    return out


def evaluate(case: dict) -> dict:
    value = float(polygon_reference(case["vertices"], case["sides"], case["p"], case["n"]))
    worst = 0.0
    for name in ("p", "n"):
        for k in range(3):
            q = list(case[name])
            q[k] = float(np.nextafter(q[k], np.inf))
            args = {"p": case["p"], "n": case["n"], name: q}
            moved = float(polygon_reference(case["vertices"], case["sides"], args["p"],
                                            args["n"]))
            worst = max(worst, abs(moved - value) / value)
    return dict(case, expected=value, ulp_sensitivity=worst)


def main() -> None:
    with Pool(2) as pool:
        out = pool.map(evaluate, cases())
    (HERE / "polygon_far_facing_reference.json").write_text(json.dumps(out, indent=1))
    print(f"{len(out)} cases")


if __name__ == "__main__":
    main()
