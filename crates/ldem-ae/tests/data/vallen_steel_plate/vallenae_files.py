"""Writes vallenae_files.json: what vallenae (PyPI) reads from the Vallen files of this folder,
the expected values of crates/ldem-ae/tests/vallen_files.rs. Every hit of sample.pridb with its
fields in SI units, and every transient record of sample.tradb (FLAC) and sample_plain.tradb
(raw) with, of its samples (vallenae's float32 volts), the count, the sum, the sum of squares,
the largest magnitude and every 997th value; the parametric records and the markers of
sample.pridb; the features of sample.trfdb; and the features vallenae computes from each record
of sample.tradb (its float32 samples, the record's own threshold; the duration, which vallenae
has no function for, as (last - first index with |x| >= threshold) / samplerate).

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


def parametric():
    with vae.io.PriDatabase(str(HERE / "sample.pridb")) as db:
        df = db.read_parametric()
    return [
        {"set_id": int(i), "time_s": float(p["time"]), "param_id": int(p["param_id"]),
         "status": int(p["status"]), "pctd": int(p["pctd"]), "pcta": int(p["pcta"])}
        for i, p in df.iterrows()
    ]


def markers():
    with vae.io.PriDatabase(str(HERE / "sample.pridb")) as db:
        df = db.read_markers()
    return [
        {"set_id": int(i), "set_type": int(m["set_type"]), "time_s": float(m["time"]),
         "number": None if m.isna()["number"] else int(m["number"]), "data": str(m["data"])}
        for i, m in df.iterrows()
    ]


def features():
    with vae.io.TrfDatabase(str(HERE / "sample.trfdb")) as db:
        df = db.read()
    return [{"trai": int(t), **{k: float(v) for k, v in f.items()}} for t, f in df.iterrows()]


def tradb_features():
    ae = vae.features
    out = []
    with vae.io.TraDatabase(str(HERE / "sample.tradb")) as db:
        for r in db.iread():
            x, thr, fs = r.data, r.threshold, r.samplerate
            above = np.flatnonzero(np.abs(x) >= thr)
            out.append({
                "trai": int(r.trai), "threshold_v": float(thr),
                "amplitude": float(ae.peak_amplitude(x)),
                "first_crossing_index": int(ae.first_threshold_crossing(x, thr)),
                "rise_time_s": float(ae.rise_time(x, thr, fs)),
                "duration_s": float((above[-1] - above[0]) / fs),
                "energy_eu": float(ae.energy(x, fs)),
                "signal_strength_nvs": float(ae.signal_strength(x, fs)),
                "counts": int(ae.counts(x, thr)), "rms": float(ae.rms(x)),
            })
    return sorted(out, key=lambda r: r["trai"])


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
        "source": "vallenae " + version("vallenae") + " reading sample.pridb, sample.tradb, sample_plain.tradb and sample.trfdb",
        "hits": hits(),
        "tradb": records("sample.tradb"),
        "tradb_plain": records("sample_plain.tradb"),
        "parametric": parametric(),
        "markers": markers(),
        "trfdb": features(),
        "tradb_features": tradb_features(),
    }
    (HERE / "vallenae_files.json").write_text(json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()
