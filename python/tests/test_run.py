"""Runs from Python (issue 34, tests 1, 3 and 5): the folder of ``ldem.run`` is ``ldem run``'s
byte for byte, ``RunFolder`` reads every column as the CSV holds it, a run stopped by a
KeyboardInterrupt resumes to the uninterrupted result, and two runs from two threads at once
equal their runs alone."""

from __future__ import annotations

import csv
import math
import shutil
import threading
from pathlib import Path
from typing import Dict, List

import numpy as np
import pytest

import ldem
from conftest import DEMO, assert_same_folders, cli

SHORT = "solver.duration=4e-4"


def csv_columns(path: Path) -> Dict[str, List[str]]:
    """The columns of a CSV file as text, read with Python's own csv module."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(rows[0])}


def test_a_run_from_python_writes_the_folder_of_ldem_run(tmp_path: Path) -> None:
    out = tmp_path / "run"
    cli("run", str(DEMO), "--out", str(out), "--quiet", "--set", SHORT)
    by_cli = tmp_path / "cli"
    shutil.copytree(out, by_cli)
    # the same folder path, so that the AE summary's paths are the same too
    rf = ldem.run(DEMO, out=out, set=[SHORT], threads=2)
    assert_same_folders(by_cli, out)
    assert rf.summary["steps"] > 0
    for name, table in [("history.csv", rf.history), ("events.csv", rf.events), ("sensors.csv", rf.sensors)]:
        text = csv_columns(out / name)
        assert table.columns == list(text), name
        for col, values in text.items():
            got = table[col]
            assert len(got) == len(values), (name, col)
            if got.dtype.kind == "f":
                # float() reads the shortest form the engine wrote to the same double
                assert np.array_equal(got, np.array([float(v) for v in values]), equal_nan=True), (name, col)
            else:
                assert list(got) == values, (name, col)
    assert rf.events.rows == rf.summary["damage_events"] + rf.summary["rupture_events"]
    # every snapshot's arrays as the VTU holds them, read here with the standard library
    assert len(rf.snapshots) >= 2 and rf.snapshots == sorted(rf.snapshots)
    for i in (0, -1):
        snap = rf.snapshot(i)
        arrays = vtu_arrays(snap.path)
        assert np.array_equal(snap.points, arrays["Points"].reshape(-1, 3))
        assert np.array_equal(snap.bars, arrays["connectivity"].reshape(-1, 2))
        for name, values in {**snap.point_data, **snap.cell_data}.items():
            assert np.array_equal(values.reshape(-1), arrays[name].astype(np.float64), equal_nan=True), name


def vtu_arrays(path: Path) -> Dict[str, np.ndarray]:
    """Every DataArray of a VTU written by ldem (inline binary: base64 of a UInt64 byte count
    and the little-endian values), by name, decoded with xml.etree, base64 and NumPy."""
    import base64
    import xml.etree.ElementTree as ET

    kinds = {"Float64": "<f8", "Float32": "<f4", "Int32": "<i4", "Int64": "<i8", "UInt8": "<u1"}
    out: Dict[str, np.ndarray] = {}
    for a in ET.parse(path).iter("DataArray"):
        raw = base64.b64decode((a.text or "").strip())
        size = int.from_bytes(raw[:8], "little")
        out[a.get("Name") or "Points"] = np.frombuffer(raw[8 : 8 + size], dtype=kinds[a.get("type", "")])
    return out


def test_a_keyboard_interrupt_stops_the_run_and_resume_completes_it(tmp_path: Path) -> None:
    whole = tmp_path / "whole"
    ldem.run(DEMO, out=whole, report=False)
    cut = tmp_path / "cut"
    calls: List[int] = []

    def stop(step: int, steps: int, time_s: float) -> None:
        calls.append(step)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ldem.run(DEMO, out=cut, progress=stop, report=False)
    summary = ldem.RunFolder(cut).summary
    assert calls and summary["stopped_by"] == "interrupt" and not summary["completed"]
    assert 0 < summary["steps"] < ldem.RunFolder(whole).summary["steps"]
    assert (cut / "checkpoint.bin").is_file()
    ldem.run(DEMO, out=cut, resume=True, report=False)
    assert_same_folders(whole, cut)


def test_two_runs_from_two_threads_at_once_equal_their_runs_alone(tmp_path: Path) -> None:
    seeds = [1, 2]
    for s in seeds:
        ldem.run(DEMO, out=tmp_path / f"alone-{s}", set=[SHORT, f"solver.seed={s}"], threads=1, report=False)
    errors: List[BaseException] = []

    def one(s: int) -> None:
        try:
            ldem.run(DEMO, out=tmp_path / f"thread-{s}", set=[SHORT, f"solver.seed={s}"], threads=1, report=False)
        except BaseException as e:  # the assertion below names it
            errors.append(e)

    threads = [threading.Thread(target=one, args=(s,)) for s in seeds]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for s in seeds:
        assert_same_folders(tmp_path / f"alone-{s}", tmp_path / f"thread-{s}")


def test_a_folder_in_use_is_refused_naming_its_owner(tmp_path: Path) -> None:
    out = tmp_path / "busy"
    out.mkdir()
    with open(out / ".ldem.lock", "w") as f:
        import fcntl

        fcntl.flock(f, fcntl.LOCK_EX)
        f.write("pid 1 on host elsewhere (ldem run)\n")
        f.flush()
        with pytest.raises(ldem.RunError, match="in use by pid 1 on host elsewhere"):
            ldem.run(DEMO, out=out, set=[SHORT])


def test_sigint_stops_a_run_in_a_script_as_ctrl_c_stops_ldem_run(tmp_path: Path) -> None:
    """A script whose run gets SIGINT (Ctrl-C) while it steps: it ends with KeyboardInterrupt,
    and the folder says the run was interrupted and keeps its checkpoint, to be resumed."""
    import signal
    import subprocess
    import sys
    import time

    out, started = tmp_path / "run", tmp_path / "started"
    script = (
        "import pathlib, ldem\n"
        f"started = pathlib.Path({str(started)!r})\n"
        f"ldem.run({str(DEMO)!r}, out={str(out)!r}, report=False, threads=1,\n"
        "         progress=lambda step, steps, t: started.touch())\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not started.exists():
        assert time.time() < deadline and child.poll() is None, "the run never reported progress"
        time.sleep(0.01)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode != 0 and "KeyboardInterrupt" in err, err
    summary = ldem.RunFolder(out).summary
    assert summary["stopped_by"] == "interrupt" and (out / "checkpoint.bin").is_file()
