"""A simulated test opened as a laboratory's (issue 35, test 3): the demo run's
``ae/hits.pridb`` and ``ae/hits.tradb`` read by vallenae (PyPI), the independent reader of
Vallen's files. Skipped, loudly, only where vallenae cannot be installed.

The run is analysed with no band-pass, so the records are the recorded signal through the
deck's sensitivity (0.01 V per m/s²). vallenae finds every hit of ``ae/hits.csv``, each at its
time within one tick of the file's ``TimeBase``, with its amplitude and threshold within the
channel's ``ADC_µV`` step (the largest / (2³¹ − 1)), and one record per hit whose samples are
``sensors.csv`` × 0.01 within half the record's 16-bit step (its largest sample / 32 767) plus
vallenae's float32 rounding (2⁻²³ of the largest), and equal to ``ldem.ae.read``'s within that
float32 rounding."""

from __future__ import annotations

import csv
import warnings
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import ldem
from conftest import DEMO, cli

try:
    import vallenae as vae  # type: ignore[import-untyped]
except ImportError:  # pragma: no cover - the loud skip the issue allows
    vae = None

SENSITIVITY = 0.01
ACQUISITION = "acquisition = { sensitivity = 0.01, pretrigger = 1e-4, record_length = 5e-4 }"


def rows(path: Path) -> List[Dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("export")
    text = DEMO.read_text()
    for at in ("at = [0.15, 0.075, 0.009375]", "at = [0.0, 0.075, 0.009375]"):
        text = text.replace(at, f"{at}\n{ACQUISITION}")
    deck = folder / "deck.toml"
    deck.write_text(text)
    out = folder / "run"
    cli("run", str(deck), "--out", str(out), "--quiet")
    cli("ae", "analyze", str(out), "--no-band")
    return out


def test_vallenae_reads_the_exported_hits_and_records(run: Path) -> None:
    if vae is None:
        warnings.warn("vallenae cannot be installed here: the export is NOT checked against it")
        pytest.skip("vallenae is not installed: the export is not checked against it")
    ours = rows(run / "ae" / "hits.csv")
    with vae.io.PriDatabase(str(run / "ae" / "hits.pridb")) as db:
        hits = db.read_hits()
        markers = db.read_markers()
        tick = 1.0 / float(db.globalinfo()["TimeBase"])
    assert len(hits) == len(ours) > 10
    channel = {str(m["data"]).split(" = sensor ")[1]: int(str(m["data"]).split()[1])
               for _, m in markers.iterrows() if " = sensor " in str(m["data"])}
    assert sorted(channel) == ["S1", "S2"]
    step = max(abs(float(h["amplitude"])) for h in ours) / (2**31 - 1)
    for h in ours:
        mine = hits[hits["channel"] == channel[h["sensor"]]]
        i = int(np.argmin(np.abs(mine["time"].to_numpy() - float(h["time_s"]))))
        theirs: Any = mine.iloc[i]
        assert abs(theirs["time"] - float(h["time_s"])) <= tick
        assert abs(theirs["amplitude"] - float(h["amplitude"])) <= step
        assert abs(theirs["threshold"] - float(h["threshold"])) <= step
        assert theirs["counts"] == int(h["counts"])
    signal = rows(run / "sensors.csv")
    t = np.array([float(r["time_s"]) for r in signal])
    read = {r["trai"]: r for r in ldem.ae.read(run / "ae" / "hits.tradb")["records"]}
    with vae.io.TraDatabase(str(run / "ae" / "hits.tradb")) as db:
        records = list(db.iread())
    assert len(records) == len(ours)
    names = {c: s for s, c in channel.items()}
    for r in records:
        x = np.array([float(row[names[r.channel]]) for row in signal]) * SENSITIVITY
        at = int(np.searchsorted(t, r.time - 0.5 / r.samplerate))
        own = x[at - r.pretrigger: at - r.pretrigger + r.samples]
        big = float(np.abs(r.data).max())  # the record's range: its largest sample is 32767
        assert np.all(np.abs(r.data - own) <= 0.5 * big / 32767 + big * 2.0**-23), r.trai
        mine = read[r.trai]["samples_v"]
        assert np.all(np.abs(r.data - mine) <= big * 2.0**-23), r.trai
