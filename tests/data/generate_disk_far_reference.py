"""Generate disk_far_reference.json: 30-digit mpmath references of the defining integral for
receivers just beyond the lower end of each far-field quadrature tier of the disk light (r/R = 3,
4.5, 6, 16), in random directions (half of them close to the disk's plane) and with random
normals, so that both whole disks and segments cut by the receiver's horizon are covered.

Run once from the repository root (well under a minute):

    python tests/data/generate_disk_far_reference.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from generate_disk_reference import unit, write_references  # noqa: E402


def far_cases():
    rng = np.random.default_rng(59)
    cases = []
    for ratio in (3.0001, 4.5001, 6.0001, 16.0001):
        for k in range(24):
            c = rng.normal(size=3)
            ell = unit(rng.normal(size=3))
            radius = float(rng.uniform(0.3, 1.5))
            d = unit(rng.normal(size=3))
            if k % 2:                                   # close to the disk's plane
                d = unit(d - (d @ ell) * ell + rng.uniform(0.001, 0.1) * ell)
            elif d @ ell < 0:
                d = d - 2.0 * (d @ ell) * ell
            p = c + ratio * radius * d
            n = unit(-d + 0.8 * rng.normal(size=3))     # roughly towards the disk
            cases.append(dict(label=f"far-tier-{ratio:g}-{k}", center=c, normal=ell,
                              radius=radius, sides="front", p=p, n=n, rtol=1e-13))
    return cases


def main() -> None:
    write_references(far_cases(), "disk_far_reference.json", skip_zero=True)


if __name__ == "__main__":
    main()
