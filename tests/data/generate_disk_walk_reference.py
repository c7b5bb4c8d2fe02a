"""Generate disk_walk_reference.json: 30-digit mpmath references of the defining integral along
short walks through the receiver of the disk's rim repro (2.3e-12 R inside the rim, 4e-13 above
the disk's plane, a tilted disk in world coordinates), where DiskLight gave NaN, and 2.81 or 0
for points 1e-12 apart.

Walks: along the disk's outward radial direction through the receiver's foot in steps of 1e-13
and 1e-12 (across the rim), and along the disk's normal in steps of 1e-13 (down to 1e-13 above
the plane; the plane itself is 4e-13 below). Each point gets ``expected`` and ``sensitivity`` as
in generate_disk_rim_reference.py (same evaluation). Run once from the repository root:

    python tests/data/generate_disk_walk_reference.py
"""

from __future__ import annotations

import json
import sys
from multiprocessing import Pool
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from generate_disk_rim_reference import EXTRA, HERE, _evaluate, _unit  # noqa: E402


def walk_cases():
    _, _, _, _, c, nl, radius, sides, p0, n0 = EXTRA[0]
    c, ell, p0, n0 = np.asarray(c), _unit(nl), np.asarray(p0), _unit(n0)
    foot = (p0 - c) - ((p0 - c) @ ell) * ell
    out_r = foot / np.linalg.norm(foot)
    steps = ([("radial", k * 1e-13, out_r) for k in range(-10, 11, 2)]
             + [("radial", k * 1e-12, out_r) for k in (-3, -2, 2, 3)]
             + [("normal", k * 1e-13, ell) for k in (-3, -2, -1, 1, 2, 3)])
    cases = []
    for what, t, d in steps:
        p = p0 + t * d
        cases.append(dict(label=f"walk-{what}-{t:+.0e}", center=c.tolist(), normal=ell.tolist(),
                          radius=radius, radiance=1.0, sides=sides, p=p.tolist(),
                          n=n0.tolist()))
    return cases


def main() -> None:
    with Pool(2) as pool:
        out = [c for c in pool.map(_evaluate, walk_cases(), chunksize=1) if c is not None]
    (HERE / "disk_walk_reference.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
