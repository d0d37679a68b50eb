#!/usr/bin/env python3
"""Where and when the first cracks of each run of a study start (docs/notes/mesh-orientation.md, the
Brazilian orientation study): for every run folder STUDY_DIR/<case>/seed-<n>/, the first N
ruptures of its events.csv (in time order), their median distance from a centre in the x-y
plane, the fraction of them within BAND of the loaded rim (distance from the centre above
RADIUS - BAND), and the normalized time of the first and of the N-th rupture. Then the mean of
each case. Python 3 standard library only.

Usage: scripts/first-cracks.py STUDY_DIR [--centre X,Y] [--radius R] [--band B] [--first N]
(defaults: the brazilian-disk preset, centre 0.075,0.075 m, radius 0.075 m, band 0.02 m, N 100)
"""

import argparse
import csv
import statistics
import sys
from pathlib import Path


def first_ruptures(events: Path, n: int):
    rows = []
    with events.open(newline="") as f:
        for r in csv.DictReader(f):
            if r["kind"] == "rupture":
                rows.append((float(r["time_s"]), float(r["t_norm"]), float(r["x_m"]), float(r["y_m"])))
    rows.sort()
    return rows[:n]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study_dir", type=Path)
    ap.add_argument("--centre", default="0.075,0.075")
    ap.add_argument("--radius", type=float, default=0.075)
    ap.add_argument("--band", type=float, default=0.02)
    ap.add_argument("--first", type=int, default=100)
    a = ap.parse_args()
    cx, cy = (float(v) for v in a.centre.split(","))
    out = csv.writer(sys.stdout)
    out.writerow(["case", "seed", "ruptures", "median_distance_m", "near_rim_fraction", "t_norm_first", "t_norm_last"])
    per_case = {}
    for events in sorted(a.study_dir.glob("*/seed-*/events.csv")):
        run = events.parent
        rows = first_ruptures(events, a.first)
        if not rows:
            continue
        d = [((x - cx) ** 2 + (y - cy) ** 2) ** 0.5 for _, _, x, y in rows]
        near = sum(1 for v in d if v > a.radius - a.band) / len(d)
        line = (statistics.median(d), near, rows[0][1], rows[-1][1])
        out.writerow([run.parent.name, run.name.removeprefix("seed-"), len(rows)] + [f"{v:.4g}" for v in line])
        per_case.setdefault(run.parent.name, []).append(line)
    print()
    out.writerow(["case", "runs", "mean_median_distance_m", "mean_near_rim_fraction", "mean_t_norm_first", "mean_t_norm_last"])
    for case, lines in per_case.items():
        means = [statistics.mean(col) for col in zip(*lines)]
        out.writerow([case, len(lines)] + [f"{v:.4g}" for v in means])
    return 0


if __name__ == "__main__":
    sys.exit(main())
