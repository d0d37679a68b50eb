#!/usr/bin/env python3
"""The notched beam's study figures in numbers (docs/notes/notched-beam.md, issue 14's study 4).

Usage: python3 scripts/beam-study.py STUDY_DIR

For each finished run folder of an `ldem study` of the notched beam (examples/studies/
notched-beam-control.toml), reads history.csv, summary.json and events.csv and prints:
- the peak load and the load roller's travel at it;
- the initial stiffness, a least-squares line through load against the roller's travel over
  the rising branch between 10 % and 40 % of the peak;
- the work of the load roller, the area under load against its travel, and the damage energy,
  at the end of the run, with the load still carried then, against RILEM's G_f·(W − a)·B;
- the trend of the critical strain of the ruptured bars against normalized time: the slope of
  a least-squares line and Spearman's rank correlation (the paper: no trend, the notch decides
  where the bars break).
Plain Python, no packages.
"""

import csv
import json
import sys
from pathlib import Path

# The preset's beam: G_f = 70 N/m, depth W = 100 mm, notch a = 50 mm, thickness B = 100 mm.
RILEM_J = 70.0 * (0.100 - 0.050) * 0.100


def line_slope(x, y):
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    return sum((a - mx) * (b - my) for a, b in zip(x, y)) / sxx


def ranks(v):
    order = sorted(range(len(v)), key=lambda i: v[i])
    r = [0.0] * len(v)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and v[order[j + 1]] == v[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = 0.5 * (i + j)
        i = j + 1
    return r


def spearman(x, y):
    rx, ry = ranks(x), ranks(y)
    n = len(x)
    mx, my = sum(rx) / n, sum(ry) / n
    sxy = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    sxx = sum((a - mx) ** 2 for a in rx)
    syy = sum((b - my) ** 2 for b in ry)
    return sxy / (sxx * syy) ** 0.5


def run_numbers(run):
    rows = list(csv.DictReader(open(run / "history.csv")))
    u = [float(r["load_u"]) for r in rows]
    f = [float(r["load_f"]) for r in rows]
    peak = max(f)
    ip = f.index(peak)
    rise = [(u[i], f[i]) for i in range(ip) if 0.1 * peak <= f[i] <= 0.4 * peak]
    k = line_slope([p[0] for p in rise], [p[1] for p in rise])
    work = sum(0.5 * (f[i] + f[i - 1]) * (u[i] - u[i - 1]) for i in range(1, len(u)))
    summary = json.load(open(run / "summary.json"))
    eps, tn = [], []
    for e in csv.DictReader(open(run / "events.csv")):
        if e["kind"] == "rupture":
            eps.append(float(e["critical_strain"]))
            tn.append(float(e["t_norm"]))
    return {
        "peak_n": peak,
        "u_at_peak_mm": 1e3 * u[ip],
        "stiffness_mn_per_m": k / 1e6,
        "roller_work_j": work,
        "damage_j": summary["energy"]["damage_j"],
        "end_load_n": f[-1],
        "end_u_mm": 1e3 * u[-1],
        "end_cmod_mm": 1e3 * float(rows[-1]["cmod_d"]),
        "ruptures": len(eps),
        "eps_slope": line_slope(tn, eps) if len(eps) > 2 else float("nan"),
        "eps_spearman": spearman(tn, eps) if len(eps) > 2 else float("nan"),
    }


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    study = Path(sys.argv[1])
    runs = sorted(
        p.parent
        for p in study.glob("*/seed-*/summary.json")
        if json.load(open(p)).get("completed")
    )
    if not runs:
        sys.exit(f"{study}: no finished run folders (CASE/seed-N/summary.json)")
    print(f"RILEM G_f·(W − a)·B = {RILEM_J:.3f} J")
    cols = [
        "peak_n", "u_at_peak_mm", "stiffness_mn_per_m", "roller_work_j", "damage_j",
        "end_load_n", "end_u_mm", "end_cmod_mm", "ruptures", "eps_slope", "eps_spearman",
    ]
    print("run," + ",".join(cols))
    for run in runs:
        n = run_numbers(run)
        name = f"{run.parent.name}/{run.name}"
        print(name + "," + ",".join(f"{n[c]:.4g}" for c in cols))


if __name__ == "__main__":
    main()
