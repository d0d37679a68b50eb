"""Writes vallenae_files.json: what vallenae (PyPI) reads from the Vallen files of this folder,
the expected values of crates/ldem-ae/tests/vallen_files.rs. Every hit of sample.pridb with its
fields in SI units, and every transient record of sample.tradb (FLAC) and sample_plain.tradb
(raw) with, of its samples (vallenae's float32 volts), the count, the sum, the sum of squares,
the largest magnitude and every 997th value.

    pip install vallenae
    python crates/ldem-ae/tests/data/vallen_steel_plate/vallenae_files.py
"""

import json
from importlib.metadata import version
from pathlib import Path

import numpy as np
import vallenae as vae

HERE = Path(__file__).resolve().parent


def hits():
    with vae.io.PriDatabase(str(HERE / "sample.pridb")) as db:
        df = db.read_hits()
    out = []
    for set_id, h in df.iterrows():
        out.append({
            "set_id": int(set_id), "time_s": float(h["time"]), "channel": int(h["channel"]),
            "param_id": int(h["param_id"]), "threshold_v": float(h["threshold"]),
            "amplitude_v": float(h["amplitude"]), "rise_time_s": float(h["rise_time"]),
            "duration_s": float(h["duration"]), "energy_eu": float(h["energy"]),
            "rms_v": float(h["rms"]), "signal_strength_nvs": float(h["signal_strength"]),
            "counts": int(h["counts"]), "trai": int(h["trai"]),
        })
    return out


def records(name):
    out = []
    with vae.io.TraDatabase(str(HERE / name)) as db:
        for r in db.iread():
            x = np.asarray(r.data, dtype=np.float64)
            out.append({
                "trai": int(r.trai), "time_s": float(r.time), "channel": int(r.channel),
                "samplerate_hz": float(r.samplerate), "samples": int(r.samples),
                "pretrigger": int(r.pretrigger), "threshold_v": float(r.threshold),
                "sum_v": float(x.sum()), "sum_squares_v2": float((x * x).sum()),
                "max_abs_v": float(np.abs(x).max()), "every_997th_v": x[::997].tolist(),
            })
    return sorted(out, key=lambda r: r["trai"])


def main():
    data = {
        "source": "vallenae " + version("vallenae") + " reading sample.pridb, sample.tradb and sample_plain.tradb",
        "hits": hits(),
        "tradb": records("sample.tradb"),
        "tradb_plain": records("sample_plain.tradb"),
    }
    (HERE / "vallenae_files.json").write_text(json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()
