#!/usr/bin/env python3
"""Per-family Pareto fronts of a finished softening-vs-hardening study [issue 10 §2].

Usage: python3 studies/compare-fronts.py OUT_DIR

OUT_DIR is the --out folder of `tirelab study studies/softening-vs-hardening.toml` (or of
softening-vs-hardening-envelope.toml). A run's family is its name up to the first '-'
(linear, softening, hardening). From the run journals (feasible evaluations only: no failed
simulation, no failed constraint) it prints, per family: its non-dominated set, how many
designs of each other family's front it dominates, its exact hypervolume with the study's own
reference point (results.json `hypervolume.reference_point`; the per-run values agree with
`hypervolume.runs`), and the best comfort at a tip angle of at least t degrees.
Objectives: unladen and laden mean γRMS (minimised) and lateral_tip (maximised), in that order.
Standard library only.
"""
import glob
import json
import os
import sys

SENSE = [1, 1, -1]  # min, min, max: the study's objectives in order
TIPS = [12.0, 12.2, 12.4, 12.6, 12.8, 13.0, 13.2]


def dominates(a, b):
    a2 = [s * x for s, x in zip(SENSE, a)]
    b2 = [s * x for s, x in zip(SENSE, b)]
    return all(x <= y for x, y in zip(a2, b2)) and any(x < y for x, y in zip(a2, b2))


def front(points):
    return [p for p in points if not any(dominates(q, p) for q in points)]


def hv2(points, ref):
    v, best = 0.0, ref[1]
    for x, y in sorted(points):
        if x < ref[0] and y < best:
            v += (ref[0] - x) * (best - y)
            best = y
    return v


def hv3(points, ref):
    """Exact hypervolume (all minimised) by slicing along the third objective."""
    pts = sorted((p for p in points if all(a < b for a, b in zip(p, ref))), key=lambda p: p[2])
    v = 0.0
    for i, p in enumerate(pts):
        top = pts[i + 1][2] if i + 1 < len(pts) else ref[2]
        v += hv2([(q[0], q[1]) for q in pts[: i + 1]], ref[:2]) * (top - p[2])
    return v


def main(out):
    res = json.load(open(os.path.join(out, "results.json")))
    r = res["hypervolume"]["reference_point"]
    ref = [r["unladen"], r["laden"], -r["lateral_tip"]]
    fam = {}
    for j in sorted(glob.glob(os.path.join(out, "journals", "*.jsonl"))):
        f = os.path.basename(j)[: -len(".jsonl")].split("-")[0]
        fam.setdefault(f, [])
        for line in open(j).readlines()[1:]:
            e = json.loads(line)
            if e.get("failed") or e.get("objectives") is None or e.get("failed_constraints"):
                continue
            fam[f].append(e["objectives"])
    fronts = {f: front(p) for f, p in fam.items()}
    for f, fr in fronts.items():
        print(f"{f}: {len(fam[f])} feasible evaluations, front of {len(fr)}")
        if not fr:
            continue
        hv = hv3([[u, l, -t] for u, l, t in fr], ref)
        print(f"  hypervolume {hv:.4f} (reference {ref[0]:.4f}, {ref[1]:.4f}, {-ref[2]:.3f} deg)")
        for g, other in fronts.items():
            if g != f and other:
                n = sum(1 for p in other if any(dominates(q, p) for q in fr))
                print(f"  dominates {n} of {len(other)} designs of the {g} front")
        print("  tip >= t: best unladen / laden / 0.5 unladen + 0.5 laden")
        for t in TIPS:
            ok = [p for p in fr if p[2] >= t]
            if ok:
                u = min(p[0] for p in ok)
                lad = min(p[1] for p in ok)
                w = min(0.5 * p[0] + 0.5 * p[1] for p in ok)
                print(f"    {t:5.1f}: {u:.3f} / {lad:.3f} / {w:.3f}")
        print(f"  largest tip {max(p[2] for p in fr):.2f} deg")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: compare-fronts.py OUT_DIR")
    main(sys.argv[1])
