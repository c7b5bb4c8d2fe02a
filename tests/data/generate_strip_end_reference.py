"""Generate strip_end_reference.json: 2D receivers next to an end of a long strip light
(30-digit mpmath references).

Run once from the repository root (about a minute):

    python tests/data/generate_strip_end_reference.py

Each value is mpmath's tanh-sinh quadrature of the defining integral of the 2D mode,

    E(p) = π Le ∫ cos θ1 cos θ2 / (2 r) dl = (π Le / 2) |h| ∫ max(n·(y − p), 0) / r³ dl

over the strip on its emitting side (h = n_L·(p − start), n_L the front normal, the direction
end − start turned clockwise), split at the receiver's horizon crossing, at the foot of the
perpendicular and at geometric distances around it. It shares nothing with the closed form
under test. The strips run from 10^6 m away to an end near the origin; the receivers sit
1e-9 … 1e-3 m from that end in every direction, so their coordinates carry small ulps and the
answer is well conditioned in them, while a cross product formed from the far end (a × e, of
size 10^12 m²) would be 10^-4 m² of rounding against an answer of that size. ``ulp_sensitivity``
is the largest relative change of the reference under the four one-ulp moves of the receiver's
point and normal.
"""

from __future__ import annotations

import json
from multiprocessing import Pool
from pathlib import Path

import mpmath as mp
import numpy as np

OUT = Path(__file__).with_name("strip_end_reference.json")


def reference(case: dict, dps: int = 40) -> mp.mpf:
    """E for Le = 1 [W m^-2]."""
    mp.mp.dps = dps
    a, b = [mp.mpf(x) for x in case["start"]], [mp.mpf(x) for x in case["end"]]
    p, n = [mp.mpf(x) for x in case["point"]], [mp.mpf(x) for x in case["normal"]]
    e = [b[0] - a[0], b[1] - a[1]]
    length = mp.sqrt(e[0] ** 2 + e[1] ** 2)
    nl = [e[1] / length, -e[0] / length]
    h = nl[0] * (p[0] - a[0]) + nl[1] * (p[1] - a[1])
    if not {"front": h > 0, "back": h < 0, "both": h != 0}[case["sides"]]:
        return mp.mpf(0)

    def integrand(t):
        d = [a[0] + t * e[0] - p[0], a[1] + t * e[1] - p[1]]
        r2 = d[0] ** 2 + d[1] ** 2
        return max(n[0] * d[0] + n[1] * d[1], 0) / (r2 * mp.sqrt(r2))

    breaks = {mp.mpf(0), mp.mpf(1)}
    ca = n[0] * (a[0] - p[0]) + n[1] * (a[1] - p[1])
    cb = n[0] * (b[0] - p[0]) + n[1] * (b[1] - p[1])
    if ca * cb < 0:
        breaks.add(ca / (ca - cb))
    t0 = ((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / length**2
    tc = min(max(t0, mp.mpf(0)), mp.mpf(1))
    gap = abs(h) / length
    breaks.add(tc)
    for k in range(0, 16):
        for t in (tc - gap * 4**k, tc + gap * 4**k):
            if 0 < t < 1:
                breaks.add(t)
    return mp.pi / 2 * abs(h) * mp.quad(integrand, sorted(breaks)) * length


def cases() -> list[dict]:
    rng = np.random.default_rng(29)
    out = []
    for k in range(40):
        phi = rng.uniform(0.0, 2.0 * np.pi)
        d = np.array([np.cos(phi), np.sin(phi)])
        b = rng.uniform(-1e-3, 1e-3, 2)
        a = b - 1e6 * d
        off = 10.0 ** rng.uniform(-9.0, -3.0)
        psi = rng.uniform(0.0, 2.0 * np.pi)
        p = b + off * np.array([np.cos(psi), np.sin(psi)])
        if k % 2:                                   # facing the end
            n = (b - p) / np.linalg.norm(b - p)
        else:
            t = rng.uniform(0.0, 2.0 * np.pi)
            n = np.array([np.cos(t), np.sin(t)])
        n = n / np.linalg.norm(n)
        out.append(dict(label=f"end-{k}", start=a.tolist(), end=b.tolist(), point=p.tolist(),
                        normal=n.tolist(), sides="both" if k % 4 < 2 else "front",
                        offset=off))
    return out


def evaluate(case: dict) -> dict:
    value = reference(case, 40)
    check = reference(case, 60)
    if abs(value - check) > mp.mpf(10) ** -20 * abs(check):
        raise RuntimeError(f"quadrature did not settle for {case['label']}")
    worst = 0.0
    if check != 0:
        for name in ("point", "normal"):
            for k in range(2):
                q = list(case[name])
                q[k] = float(np.nextafter(q[k], np.inf))
                moved = reference(dict(case, **{name: q}), 40)
                worst = max(worst, float(abs(moved - check) / check))
    return dict(case, E=float(check), E_digits=mp.nstr(check, 30), ulp_sensitivity=worst)


def main() -> None:
    with Pool(2) as pool:
        rows = pool.map(evaluate, cases())
    rows = [r for r in rows if r["E"] > 0.0]
    OUT.write_text(json.dumps(rows, indent=1) + "\n")
    print(f"wrote {len(rows)} cases to {OUT}")


if __name__ == "__main__":
    main()
