"""AE on arrays (issue 34, test 4): ``ldem.ae.features`` of the four Vallen waveforms gives
vallenae's values (the tolerances of crates/ldem-ae/tests/vallen_fixtures.rs, which says why)
and exactly the output of ``ldem ae features --json``."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import ldem
from conftest import VALLEN, cli


def waveform(path: Path) -> np.ndarray:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))[1:]
    return np.array([float(r[1]) for r in rows])


def test_features_of_the_vallen_waveforms_match_vallenae_and_the_command_line() -> None:
    expected: Dict[str, Any] = json.loads((VALLEN / "expected.json").read_text())["waveforms"]
    assert len(expected) == 4
    for name, e in expected.items():
        x = waveform(VALLEN / name)
        thr = e["threshold_v"]
        ours = ldem.ae.features(x, e["sample_rate_hz"], thr)
        v = e["vallenae"]
        for key, theirs in [("amplitude", "peak_amplitude_v"), ("energy_eu", "energy_eu"),
                            ("signal_strength_nvs", "signal_strength_nvs"), ("rms", "rms_v")]:
            assert ours[key] == pytest.approx(v[theirs], rel=1e-4), (name, key)
        assert ours["amplitude_db"] == pytest.approx(v["peak_amplitude_db"], abs=1e-3)
        assert ours["first_crossing_index"] == v["first_threshold_crossing_index"]
        assert ours["counts"] == v["counts"]
        for key in ("rise_time_s", "duration_s"):
            assert abs(ours[key] - v[key]) <= 1.0 / e["sample_rate_hz"], (name, key)
        # the command line reads the rate from the time column: given that rate, the same
        # numbers to the last bit
        out = json.loads(cli("ae", "features", str(VALLEN / name), "--threshold", repr(thr), "--json").stdout)
        again = ldem.ae.features(x, out["sample_rate_hz"], thr)
        for key, value in again.items():
            assert value == out[key], (name, key)
    # a strided view is read as the values it shows
    x = waveform(VALLEN / "steel_plate_trai1.csv")
    assert ldem.ae.features(x[::2], 2.5e6, 1e-4) == ldem.ae.features(x[::2].copy(), 2.5e6, 1e-4)
    with pytest.raises(ValueError, match="threshold"):
        ldem.ae.features(x, 5e6, 1.0)
