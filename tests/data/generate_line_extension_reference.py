"""Generate line_extension_reference.json: receivers next to a line light's line, beside the
segment or on its extension beyond an end, for segments whose direction b − a is not exactly
representable (30-digit mpmath references).

Run once from the repository root (a few minutes on two cores):

    python tests/data/generate_line_extension_reference.py

Next to the line the distance D to it is the answer's scale (E ~ 1/D beside the segment, ~ D
beyond an end for the Lambertian strip). When b − a rounds, the rounded direction moves the
line by about eps |v| at a receiver |v| from the nearer end, which is as much as D itself for
the receivers here (D / |v| from 1e-15 to 1e-10); the lights must use the segment as given. The
segments and receivers are those of the adversarial benchmark (``radiometry.bench.adversarial``,
its line families "near line" and "beyond ends", in rotated and shifted frames at the scales
1e-6, 1 and 1e6), kept where b − a is inexact and sorted by D / |v|; plus five receivers the
benchmark found off by 2.5e-11 … 6e-3; plus receivers near the origin beyond the near end of a
segment 1e3 … 1e6 m away along the same line (see ``designed``), where the answer is well
conditioned in the receiver's coordinates and the rounding of b − a alone would make it 1e-4
off. Each row stores ``normal_condition`` as
``generate_line_reference.py`` does (the tests' tolerance follows from it).
"""

from __future__ import annotations

import json
import sys
from multiprocessing import Pool
from pathlib import Path

import mpmath as mp
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from generate_line_reference import reference  # noqa: E402

OUT = Path(__file__).with_name("line_extension_reference.json")

_FOUND_LIGHT = dict(start=[-3.2129950818410235e-06, 3.938065233925855e-07, 1.6091867446153427e-06],
                    end=[-3.5146885422503297e-06, 1.3461418595100502e-06, 1.654336091546318e-06])
_FOUND = [
    ("isotropic", [-3.47243743868492e-06, 1.2127706592847016e-06, 1.6480130849714472e-06],
     [-0.13965105627225408, -0.0909864319575406, 0.9860116894244609]),
    ("isotropic", [-3.459941983821585e-06, 1.1733271023067336e-06, 1.646143102024395e-06],
     [-0.9331427262566433, -0.30466166701371156, 0.19085575989931644]),
    ("lambertian", [1.952903647743546e-05, -7.139442594148814e-05, -1.794227672760249e-06],
     [-0.3016934604093063, 0.9523353361174649, 0.04514934693097539]),
    ("cylinder", [-3.5261178840855216e-06, 1.3822201692564814e-06, 1.656046526173081e-06],
     [0.3016934604093063, -0.9523353361174649, -0.04514934693097539]),
]
_FOUND_STRIP_NORMAL = [-0.195513959554241, -0.015449149959195215, -0.9805792244306224]


def light_case(light) -> dict:
    case = {"profile": light.profile, "start": light.start.tolist(), "end": light.end.tolist()}
    if light.profile == "lambertian":
        case.update(strip_normal=light.normal.tolist(), width=light.width, sides=light.sides)
    if light.profile == "cylinder":
        case["radius"] = light.radius
    return case


def ratio(case: dict) -> float:
    """D / |v| (v from the receiver to the nearer end), in mpmath."""
    mp.mp.dps = 50
    a, b, p = (list(map(mp.mpf, case[k])) for k in ("start", "end", "point"))
    e = [b[i] - a[i] for i in range(3)]
    va, vb = [a[i] - p[i] for i in range(3)], [b[i] - p[i] for i in range(3)]
    na, nb = mp.sqrt(sum(x * x for x in va)), mp.sqrt(sum(x * x for x in vb))
    v = va if na <= nb else vb
    c = [e[1] * v[2] - e[2] * v[1], e[2] * v[0] - e[0] * v[2], e[0] * v[1] - e[1] * v[0]]
    d = mp.sqrt(sum(x * x for x in c)) / mp.sqrt(sum(x * x for x in e))
    return float(d / min(na, nb))


def cases() -> list[dict]:
    from radiometry.bench import adversarial

    mp.mp.dps = 50
    out = []
    for k, (profile, p, n) in enumerate(_FOUND):
        case = dict(_FOUND_LIGHT, profile=profile, label=f"found-{k}-{profile}")
        if profile == "lambertian":
            case.update(strip_normal=_FOUND_STRIP_NORMAL, width=5e-08, sides="both")
        if profile == "cylinder":
            case["radius"] = 2e-08
        out.append(dict(case, point=p, normal=n))
    picked: dict[tuple, list] = {}
    every = [c for seed in (5, 11, 17, 23) for c in adversarial.cases("line", 40_000, seed=seed)]
    for c in every:
        light = c.light
        exact = all(mp.mpf(light.end[i]) - mp.mpf(light.start[i]) == mp.mpf(light.end[i]
                                                                              - light.start[i])
                    for i in range(3))
        if exact:
            continue
        fam = np.array([c.family_names[i] for i in c.family])
        for where in ("near line", "beyond ends"):
            rows = np.flatnonzero(fam == where)[:40]
            for i in rows:
                case = dict(light_case(light), point=c.points[i].tolist(),
                            normal=c.normals[i].tolist())
                r = ratio(case)
                if 1e-15 <= r <= 1e-10:
                    key = (c.label, c.frame.scale, where)
                    mp.mp.dps = 50
                    picked.setdefault(key, []).append((r, case))
    out += designed()
    for (label, scale, where), rows in sorted(picked.items()):
        rows.sort(key=lambda t: t[0])
        for j, (r, case) in enumerate(rows[:2]):
            out.append(dict(case, label=f"{label}-{scale:g}-{where}-{j}", d_over_v=r))
    return out


def designed() -> list[dict]:
    """Receivers near the origin (coordinates with small ulps: the answer is well conditioned
    in them) beyond the near end of a segment that lies far away along the same line: b − a
    rounds by eps |a| ~ 1e-10 m, which turns the line by 1e-16 and moves it by 1e-13 m at the
    receiver, against D = 1e-9 m."""
    rng = np.random.default_rng(19)
    out = []
    for k, profile in enumerate(("isotropic", "lambertian", "cylinder") * 2):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        q = rng.normal(size=3)
        q -= (q @ d) * d
        q *= 1e-9 / np.linalg.norm(q)
        p = rng.uniform(-1e-3, 1e-3, 3)
        a, b = p + q - 1e6 * d, p + q - 1e3 * d
        case = {"profile": profile, "start": a.tolist(), "end": b.tolist(),
                "point": p.tolist(), "label": f"designed-{k}-{profile}"}
        toward = b - p
        n = toward / np.linalg.norm(toward)
        case["normal"] = n.tolist()
        if profile == "lambertian":
            nl = q - (q @ d) * d                  # the strip faces the receiver
            case.update(strip_normal=(-nl / np.linalg.norm(nl)).tolist(), width=1e-2,
                        sides="both")
        if profile == "cylinder":
            case["radius"] = 1e-2
        out.append(case)
    return out


def evaluate(case: dict) -> dict:
    value = reference(case, 40)
    check = reference(case, 60)
    if abs(value - check) > mp.mpf(10) ** -20 * abs(check):
        raise RuntimeError(f"quadrature did not settle for {case['label']}")
    case = dict(case, E=float(check), E_digits=mp.nstr(check, 30))
    if check != 0:
        # At 40 digits (not 20 as generate_line_reference.py): its on-the-axis test is relative
        # to the working precision, and D / |v| goes down to 1e-15 here.
        case["normal_condition"] = float(reference(case, 40, condition=True) / check)
    return case


def main() -> None:
    rows = cases()
    with Pool(2) as pool:
        rows = pool.map(evaluate, rows)
    rows = [r for r in rows if r["E"] > 0.0]
    OUT.write_text(json.dumps(rows, indent=1) + "\n")
    print(f"wrote {len(rows)} cases to {OUT}")


if __name__ == "__main__":
    main()
