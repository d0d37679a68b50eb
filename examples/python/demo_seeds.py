"""Runs the demo (a coarse Brazilian disk) for three seeds, plots their load-displacement curves
and cumulative AE hits with matplotlib (when installed), and prints the peak loads' mean with
its 95 % confidence interval (Student's t, two degrees of freedom).

    pip install ./python matplotlib
    python examples/python/demo_seeds.py [OUT]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import List

import numpy as np

import ldem

T_975_DF2 = 4.302652729911275  # the 97.5 % quantile of Student's t with 2 degrees of freedom


def main(out: Path) -> None:
    deck = ldem.Deck.preset("demo")
    runs: List[ldem.RunFolder] = []
    for seed in (1, 2, 3):
        runs.append(ldem.run(deck, out=out / f"seed-{seed}", set={"solver.seed": seed}, progress=True))
    peaks = np.array([r.summary["channels"]["top"]["peak_force_n"] for r in runs])
    half = T_975_DF2 * peaks.std(ddof=1) / math.sqrt(len(peaks))
    print(f"peak load: mean {peaks.mean():.4e} N, 95 % interval ± {half:.2e} N over {len(peaks)} seeds")
    try:
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return
    fig, (load, hits) = plt.subplots(1, 2, figsize=(10, 4))
    for seed, r in zip((1, 2, 3), runs):
        h = r.history
        load.plot(np.abs(h["top_uy"]) * 1e3, np.abs(h["top_fy"]) * 1e-3, label=f"seed {seed}")
        times = np.sort(r.hits["time_s"])
        hits.step(times * 1e3, np.arange(1, len(times) + 1), where="post", label=f"seed {seed}")
    load.set(xlabel="displacement of the top platen (mm)", ylabel="load (kN)")
    hits.set(xlabel="time (ms)", ylabel="cumulative AE hits")
    load.legend()
    fig.tight_layout()
    fig.savefig(out / "demo_seeds.png", dpi=120)
    print(f"figure: {out / 'demo_seeds.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("runs/demo-seeds"))
