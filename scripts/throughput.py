#!/usr/bin/env python3
"""Throughput of `ldem bench` against model size and threads, as docs/img/throughput.png.

    python3 scripts/throughput.py --run     # runs the benches (minutes), writes the CSV, plots
    python3 scripts/throughput.py           # plots docs/img/throughput.csv again

Two families of box lattices from about 1e5 to 4e6 bars: the notched beam's cross-section
(NX x 20 x 20 modules, NX growing) and cubes (N x N x N), each with 1 and 2 threads, and the
plain reference step of `ldem bench --reference` (a bar loop into a force buffer, then a node
loop that gathers it) with 1 and 2 threads on the NX x 20 x 20 family. Needs a release build (`cargo build --release -p ldem-cli`) and matplotlib.
"""
import csv
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LDEM = ROOT / "target" / "release" / "ldem"
CSV = ROOT / "docs" / "img" / "throughput.csv"
PNG = ROOT / "docs" / "img" / "throughput.png"
BEAMS = [(18, 20, 20), (45, 20, 20), (84, 20, 20), (168, 20, 20), (336, 20, 20), (700, 20, 20)]
CUBES = [(19, 19, 19), (30, 30, 30), (40, 40, 40), (52, 52, 52), (65, 65, 65)]


def steps_for(bars):
    return max(50, min(400, int(4e7 / bars)))


def run():
    rows = []
    for family, shapes in (("NXx20x20", BEAMS), ("cube", CUBES)):
        for m in shapes:
            for threads in (1, 2):
                mod = "x".join(map(str, m))
                # the bars are known after the first run; the step count follows the size
                probe = 14 * m[0] * m[1] * m[2]
                steps = steps_for(probe)
                args = [str(LDEM), "bench", "--modules", mod, "--steps", str(steps),
                        "--threads", str(threads), "--json"]
                if family == "NXx20x20":
                    args.append("--reference")
                out = json.loads(subprocess.run(args, check=True, capture_output=True,
                                                text=True).stdout)
                ref = out.get("reference", {}).get("bar_updates_per_second", "")
                row = {"family": family, "modules": mod, "bars": out["bars"],
                       "threads": out["threads"], "steps": steps,
                       "bar_updates_per_second": out["bar_updates_per_second"],
                       "reference_bar_updates_per_second": ref,
                       "bytes_per_bar": out["bytes_per_bar"],
                       "peak_memory_per_bar": out["peak_memory_per_bar"],
                       "events": out["events"]}
                print(row, flush=True)
                rows.append(row)
    with open(CSV, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def cpu_name():
    """The processor's model name as /proc/cpuinfo gives it."""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def plot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(CSV)))
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    styles = {("NXx20x20", "1"): ("C0", "o", "-"), ("NXx20x20", "2"): ("C0", "o", "--"),
              ("cube", "1"): ("C1", "s", "-"), ("cube", "2"): ("C1", "s", "--")}
    for (fam, th), (color, marker, ls) in styles.items():
        sel = [r for r in rows if r["family"] == fam and r["threads"] == th]
        if not sel:
            continue
        ax.plot([int(r["bars"]) for r in sel], [float(r["bar_updates_per_second"]) for r in sel],
                color=color, marker=marker, ls=ls,
                label=f"ldem, {fam} modules, {th} thread{'s' if th != '1' else ''}")
    for th, ls in (("1", "-"), ("2", "--")):
        sel = [r for r in rows if r["family"] == "NXx20x20" and r["threads"] == th
               and r["reference_bar_updates_per_second"]]
        if sel:
            ax.plot([int(r["bars"]) for r in sel],
                    [float(r["reference_bar_updates_per_second"]) for r in sel],
                    color="0.5", marker="x", ls=ls,
                    label=f"reference step, NXx20x20, {th} thread{'s' if th != '1' else ''}")
    ax.set_xscale("log")
    ax.set_xlabel("bars")
    ax.set_ylabel("bar updates per second")
    ax.set_ylim(bottom=0)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"ldem bench throughput ({cpu_name()}, 2 cores)")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(PNG, dpi=120)
    print(f"wrote {PNG}")


if __name__ == "__main__":
    if "--run" in sys.argv:
        run()
    plot()
