"""Generate disk_reference.json (30-digit mpmath references of the defining integral).

Run once from the repository root (takes several minutes):

    python tests/data/generate_disk_reference.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from reference_polygon_disk import disk_reference  # noqa: E402

HERE = Path(__file__).parent
SIDES = ("front", "back", "both")


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def disk_cases():
    rng = np.random.default_rng(31)
    cases = []
    for i in range(18):
        c = rng.normal(size=3)
        nl = unit(rng.normal(size=3))
        radius = float(rng.uniform(0.3, 1.5))
        sides = SIDES[i % 3]
        p = c + 1.5 * rng.normal(size=3)
        side = (p - c) @ nl
        if (sides == "front" and side < 0) or (sides == "back" and side > 0):
            p = p - 2.0 * side * nl
        n = unit(rng.normal(size=3))
        if n @ (c - p) < 0:
            n = -n
        cases.append(dict(label=f"random-{i}", center=c, normal=nl, radius=radius, sides=sides,
                          p=p, n=n, rtol=1e-13))
    z, up, down = [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]
    cases += [
        dict(label="axis-1e-6", center=z, normal=up, radius=1.0, sides="front",
             p=[0.0, 0.0, 1e-6], n=down, rtol=1e-12),
        dict(label="rim-1e-6", center=z, normal=up, radius=1.0, sides="front",
             p=[1.0 - 1e-6, 0.0, 1e-6], n=unit([0.2, 0.1, -1.0]), rtol=1e-11),
        dict(label="outside-rim-1e-6", center=z, normal=up, radius=1.0, sides="front",
             p=[1.0 + 1e-6, 0.0, 1e-6], n=unit([-1.0, 0.3, -1.0]), rtol=1e-11),
        # Near the rim the answer itself moves by ~1e-10 when the inputs move by one rounding
        # (measured with the reference), so 1e-11 is asked there.
        dict(label="near-centre-tilted-cut", center=z, normal=up, radius=1.0, sides="front",
             p=[0.1, 0.2, 1e-6], n=unit([1.0, 0.5, -0.3]), rtol=1e-12),
        dict(label="axis-cut", center=z, normal=up, radius=1.0, sides="front",
             p=[0.0, 0.0, 0.5], n=unit([1.0, 0.0, -0.2]), rtol=1e-12),
        dict(label="near-axis-1e-9-cut", center=z, normal=up, radius=1.0, sides="front",
             p=[1e-9, 0.0, 0.5], n=unit([0.3, 1.0, -0.1]), rtol=1e-12),
        dict(label="straddle-through-centre", center=z, normal=up, radius=2.0, sides="both",
             p=[0.5, 0.3, -0.4], n=unit([0.4, 0.3, 0.5]), rtol=1e-12),
        dict(label="grazing-1e-8", center=[1.0, 0.0, 1e-8], normal=[-1.0, 0.0, 0.0],
             radius=1e-10, sides="front", p=z, n=up, rtol=1e-12),
        dict(label="grazing-tilted", center=[0.0, 1.0, 2e-8], normal=unit([0.3, -1.0, 0.4]),
             radius=1e-9, sides="front", p=z, n=up, rtol=1e-12),
    ]
    for eps in (1e-3, 1e-6):
        cases.append(dict(label=f"straddle-far-{eps:g}", center=[0.0, 1e6, eps - 0.5],
                          normal=[0.0, -1.0, 0.0], radius=0.5, sides="front", p=z, n=up,
                          rtol=1e-12))
    for k, (pp, nn) in enumerate([([0.3, 0.2, 1e6], down), ([1e6, 2e5, 3e5], unit([-1, 0, -1])),
                                  ([5e5, 5e5, 5e5], unit([-1, -0.5, -1]))]):
        cases.append(dict(label=f"far-1e6-{k}", center=z, normal=up, radius=1.0, sides="front",
                          p=pp, n=nn, rtol=1e-12))
    for ratio in (2.99, 3.01):
        for k, (d, tilt) in enumerate([(unit([0.0, 0.0, 1.0]), [0.3, -0.2, 0.0]),
                                       (unit([1.0, 0.2, 0.05]), [0.0, 0.0, 0.0]),
                                       (unit([0.7, 0.7, 0.2]), [0.0, 0.0, 0.1])]):
            pp = ratio * d
            cases.append(dict(label=f"switch-{ratio}-{k}", center=z, normal=up, radius=1.0,
                              sides="front", p=pp, n=unit(-pp + tilt), rtol=1e-13))
    for ratio in (2.99, 3.01, 4.51, 6.01, 16.01):  # plane cutting the disk; each rule's tier
        pp = ratio * unit([1.0, 0.0, 0.1])
        nn = unit(unit(np.cross(-pp, [0.0, 1.0, 0.0])) + [0.0, 0.05, -0.02])
        cases.append(dict(label=f"switch-cut-{ratio}", center=z, normal=up, radius=1.0,
                          sides="front", p=pp, n=nn, rtol=1e-12))
    for delta, pp in ((1e-3, [1.5, 0.0, 0.3]), (1e-5, [1.2, 0.3, 0.2]), (0.05, [0.2, 0.1, 0.4])):
        # Receiver's plane through the chord x = 1 − δ: a thin segment near (1, 0, 0).
        chord = np.array([1.0 - delta, 0.0, 0.0])
        nn = unit(np.cross(chord - pp, [0.0, 1.0, 0.0]))
        if nn @ (np.array([1.0, 0.0, 0.0]) - pp) < 0:
            nn = -nn
        # For δ = 1e-5 the answer moves by 7e-11 when the inputs move by one rounding
        # (measured with the reference); the thin segment's depth is computed in double-double,
        # so the inputs as given are held to 1e-13 all the same (δ = 0.05 goes through the
        # contour, whose terms cancel: 1e-12).
        cases.append(dict(label=f"sliver-{delta:g}", center=z, normal=up, radius=1.0,
                          sides="front", p=pp, n=nn, rtol=1e-12 if delta > 0.01 else 1e-13))
    base = cases[1]
    for scale in (1e-6, 1e6):
        cases.append(dict(label=f"scale-{scale:g}", center=np.asarray(base["center"]) * scale,
                          normal=base["normal"], radius=base["radius"] * scale,
                          sides=base["sides"], p=np.asarray(base["p"]) * scale, n=base["n"],
                          rtol=1e-13))
    return cases


def write_references(cases, name: str, skip_zero: bool = False) -> None:
    """Each case with its 30-digit value as "expected", written to tests/data/``name``
    (cases where the value is 0 left out when ``skip_zero``)."""
    out = []
    for c in cases:
        value = disk_reference(c["center"], c["normal"], c["radius"], c["sides"], c["p"], c["n"],
                               dps=30)
        if skip_zero and value == 0.0:
            continue
        print(c["label"], repr(value), flush=True)
        out.append({k: (np.asarray(v).tolist() if isinstance(v, (list, np.ndarray)) else v)
                    for k, v in c.items()} | {"expected": value})
    (HERE / name).write_text(json.dumps(out, indent=1))


def main() -> None:
    write_references(disk_cases(), "disk_reference.json")


if __name__ == "__main__":
    main()
