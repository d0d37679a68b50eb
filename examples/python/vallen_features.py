"""The AE features of the four Vallen waveforms bundled with the tests (vallenae's example data
set, steel plate, MIT licence: crates/ldem-ae/tests/data/vallen_steel_plate/), computed by
``ldem.ae.features`` and, when vallenae is installed, by vallenae, side by side.

    pip install ./python vallenae
    python examples/python/vallen_features.py
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Dict

import numpy as np

import ldem

DATA = Path(__file__).resolve().parents[2] / "crates" / "ldem-ae" / "tests" / "data" / "vallen_steel_plate"


def waveform(path: Path) -> np.ndarray:
    """The volts of an exported waveform (columns time_s, voltage_v)."""
    with open(path, newline="") as f:
        return np.array([float(row[1]) for row in list(csv.reader(f))[1:]])


def vallenae_features(x: np.ndarray, fs: float, threshold: float) -> Dict[str, float]:
    """vallenae's features of the same waveform, or none when vallenae is not installed."""
    try:
        import vallenae.features as vf
    except ImportError:
        return {}
    first = vf.first_threshold_crossing(x, threshold)
    return {
        "amplitude": float(vf.peak_amplitude(x)),
        "rise_time_s": float(vf.rise_time(x, threshold, int(fs), first)),
        "energy_eu": float(vf.energy(x, int(fs))),
        "signal_strength_nvs": float(vf.signal_strength(x, int(fs))),
        "counts": float(vf.counts(x, threshold)),
        "rms": float(vf.rms(x)),
    }


def main() -> None:
    expected = json.loads((DATA / "expected.json").read_text())["waveforms"]
    for name, e in expected.items():
        x = waveform(DATA / name)
        fs, threshold = float(e["sample_rate_hz"]), float(e["threshold_v"])
        ours = ldem.ae.features(x, fs, threshold)
        theirs = vallenae_features(x, fs, threshold)
        print(f"{name} ({len(x)} samples, threshold {threshold:.3e} V)")
        for key in ("amplitude", "rise_time_s", "energy_eu", "signal_strength_nvs", "counts", "rms"):
            other = f"{theirs[key]:>14.6e}" if key in theirs else "  (no vallenae)"
            print(f"  {key:<20} ldem {float(ours[key]):>14.6e}   vallenae {other}")


if __name__ == "__main__":
    main()
