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


def test_the_pickers_give_the_arrivals_of_ldem_ae_pick_and_vallenae() -> None:
    """Each picker on the first 5 000 samples of each Vallen waveform: the index that
    expected.json records of vallenae's pickers (``pickers_first_5000``) and the one the command
    line prints."""
    expected: Dict[str, Any] = json.loads((VALLEN / "expected.json").read_text())["waveforms"]
    methods = {
        "aic": ("aic", {}),
        "energy_ratio_L100": ("energy-ratio", {"window": 100}),
        "modified_energy_ratio_L100": ("modified-energy-ratio", {"window": 100}),
        "hinkley_alpha5": ("hinkley", {"alpha": 5.0}),
        "hinkley_alpha10": ("hinkley", {"alpha": 10.0}),
    }
    for name, e in expected.items():
        x = waveform(VALLEN / name)[:5000]
        for key, (method, options) in methods.items():
            index, function = ldem.ae.pick(x, method, **options)  # type: ignore[arg-type]
            assert index == e["pickers_first_5000"][key], (name, key)
            assert len(function) == len(x)
        args = ["ae", "pick", str(VALLEN / name), "--method", "aic", "--samples", "5000", "--json"]
        assert json.loads(cli(*args).stdout)["index"] == ldem.ae.pick(x, "aic")[0]
    with pytest.raises(ValueError, match="one of"):
        ldem.ae.pick(x, "nonsense")


def test_the_b_value_of_a_gutenberg_richter_sample_and_of_the_command_line(tmp_path: Path) -> None:
    """20 000 magnitudes drawn from a Gutenberg–Richter law with b = 1 above 1.95 (exponential
    with rate b·ln 10), so that the bin of 2.0 by 0.1 is whole: every method with m_c = 2.0
    within 5 % of b = 1 (the Shi–Bolt standard error is b/√n = 0.7 %; a least-squares fit of
    the tail scatters more), and ldem.ae.bvalue gives what ``ldem ae bvalue --json`` prints for
    the same file."""
    rng = np.random.default_rng(7)
    m = 1.95 + rng.exponential(1.0 / np.log(10.0), 20_000)
    for method in ("aki", "utsu", "tinti-mulargia", "least-squares"):
        b = ldem.ae.bvalue(m, method, mc=2.0, delta_m=0.1)
        assert b["b"] == pytest.approx(1.0, rel=0.05), method
    path = tmp_path / "m.csv"
    path.write_text("magnitude\n" + "\n".join(repr(float(v)) for v in m) + "\n")
    out = json.loads(cli("ae", "bvalue", str(path), "--column", "magnitude", "--method", "tinti", "--json").stdout)
    assert ldem.ae.bvalue(m, "tinti-mulargia") == out
    with pytest.raises(ValueError, match="one of"):
        ldem.ae.bvalue(m, "nonsense")


def test_the_hits_of_a_waveform_are_those_of_ldem_ae_hits() -> None:
    """The hits of a Vallen waveform with the default timing and floating threshold, and with a
    fixed one: those ``ldem ae hits --json`` prints, feature by feature to the last bit (the
    time of each to 1e-12 s: the command line takes it from the file's time column)."""
    name = VALLEN / "steel_plate_trai1.csv"
    x = waveform(name)
    for extra, floating in (([], True), (["--no-float"], False)):
        out = json.loads(cli("ae", "hits", str(name), "--threshold", "1e-3", "--json", *extra).stdout)
        table = ldem.ae.hits(x, 5e6, 1e-3, floating=floating, t0=-1e-4)
        assert table.rows == len(out) > 0
        for i, want in enumerate(out):
            for key, value in want.items():
                if key == "time_s":
                    assert abs(table[key][i] - value) < 1e-12
                elif key == "ended_by":
                    assert table[key][i] == value
                else:
                    assert table[key][i] == value, (i, key)


def test_locate_finds_a_known_source_as_ldem_ae_locate_does(tmp_path: Path) -> None:
    """Arrivals computed from a source at (0.12, 0.31) m, origin 1 ms, at four sensors of a
    0.5 m square and 4 000 m/s: the source to 1e-9 m and 1e-12 s (exact arrivals: only the
    solver's convergence limits it), the same in 3-D, and the numbers of ``ldem ae locate``."""
    sensors = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5]])
    source, origin, speed = np.array([0.12, 0.31]), 1e-3, 4000.0
    times = origin + np.linalg.norm(sensors - source, axis=1) / speed
    found = ldem.ae.locate(sensors, times, speed)
    assert abs(found["x_m"] - 0.12) < 1e-9 and abs(found["y_m"] - 0.31) < 1e-9
    assert abs(found["origin_time_s"] - origin) < 1e-12
    path = tmp_path / "arrivals.csv"
    rows = [f"{x!r},{y!r},{t!r}" for (x, y), t in zip(sensors.tolist(), times.tolist())]
    path.write_text("x_m,y_m,time_s\n" + "\n".join(rows) + "\n")
    assert json.loads(cli("ae", "locate", str(path), "--speed", "4000", "--json").stdout) == found
    cube = np.array([[0, 0, 0], [0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.5], [0.5, 0.5, 0.5]], dtype=float)
    at = np.array([0.2, 0.1, 0.3])
    found3 = ldem.ae.locate(cube, origin + np.linalg.norm(cube - at, axis=1) / speed, speed)
    assert max(abs(found3[k] - v) for k, v in zip(("x_m", "y_m", "z_m"), at)) < 1e-9
    with pytest.raises(ValueError, match="2 or 3"):
        ldem.ae.locate(np.zeros((4, 4)), times, speed)


def test_read_gives_the_vallen_files_as_ldem_ae_read_does() -> None:
    """``ldem.ae.read`` of the steel-plate ``.pridb``, ``.trfdb`` and ``.tradb``: the JSON of ``ldem ae read
    --json``, the samples as arrays equal to those it prints (the same doubles)."""
    for name in ["sample.pridb", "sample.trfdb"]:
        ours = ldem.ae.read(VALLEN / name)
        assert ours == json.loads(cli("ae", "read", str(VALLEN / name), "--json").stdout)
    assert len(ldem.ae.read(VALLEN / "sample.pridb")["markers"]) == 5
    tradb = ldem.ae.read(VALLEN / "sample.tradb", trai=2)
    out = json.loads(cli("ae", "read", str(VALLEN / "sample.tradb"), "--json", "--trai", "2", "--samples").stdout)
    (ours,), (theirs,) = tradb["records"], out["records"]
    assert np.array_equal(ours.pop("samples_v"), np.array(theirs.pop("samples_v")))
    assert ours == theirs
    with pytest.raises(ValueError, match="DataFormat|give a Vallen"):
        ldem.ae.read(VALLEN / "expected.json")
