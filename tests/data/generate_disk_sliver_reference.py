"""Generate disk_sliver_reference.json: 30-digit mpmath references of the defining integral for
receivers whose tangent plane leaves only a thin segment of a disk above it.

The receiver's plane contains a chord at distance R(1 − δ) from the centre, so the segment above
it has depth δ R along the disk and its highest rim point is δ·s_R above the plane (s_R the half
range of the rim's heights). Run once from the repository root (about a minute):

    python tests/data/generate_disk_sliver_reference.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from generate_disk_reference import unit, write_references  # noqa: E402

SIDES = ("front", "back", "both")


def sliver_cases():
    rng = np.random.default_rng(47)
    cases = []
    k = 0
    for delta in (1e-1, 1e-2, 1e-3, 1e-4, 1e-6):
        for ratio in (1.5, 3.5, 8.0, 40.0):      # receiver distance / R: near, each far tier
            c = rng.normal(size=3)
            ell = unit(rng.normal(size=3))
            radius = float(rng.uniform(0.3, 1.5))
            sides = SIDES[k % 3]
            k += 1
            t1 = unit(np.cross(ell, rng.normal(size=3)))
            t2 = np.cross(ell, t1)
            phi = rng.uniform(0.0, 2.0 * np.pi)
            u = np.cos(phi) * t1 + np.sin(phi) * t2          # towards the sliver
            chord = c + radius * (1.0 - delta) * u
            # The receiver on the emitting side, at ratio·R from the centre.
            d = unit(rng.normal(size=3))
            side = d @ ell
            if sides == "front" or (sides == "both" and side > 0):
                d = d if side > 0 else d - 2.0 * side * ell
            else:
                d = d if side < 0 else d - 2.0 * side * ell
            p = c + ratio * radius * d
            n = unit(np.cross(chord - p, np.cross(ell, u)))  # plane through p and the chord
            if n @ (c + radius * u - p) < 0:                 # the sliver above it
                n = -n
            # A wide segment seen from nearby goes through the contour, whose terms cancel
            # (amplification ~6e3 here): 1e-12 there, as for the other near cut disks.
            rtol = 1e-12 if delta >= 0.05 and ratio < 3.0 else 1e-13
            cases.append(dict(label=f"sliver-{delta:g}-at-{ratio:g}R", center=c, normal=ell,
                              radius=radius, sides=sides, p=p, n=n, rtol=rtol))
    return cases


def main() -> None:
    write_references(sliver_cases(), "disk_sliver_reference.json")


if __name__ == "__main__":
    main()
