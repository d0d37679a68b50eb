"""Studies from Python: ``ldem.study`` of a study file writes the tables of ``ldem study``
byte for byte, a study given as a dict runs the same, and ``StudyFolder`` reads them: the
summary's mean of a peak is the mean of the runs' own peaks."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import ldem
from conftest import DEMO, cli

STUDY = f'deck = "{DEMO}"\nseeds = [1, 2]\nset = ["solver.duration=4e-4", "output.snapshots=0"]\n'


def test_a_study_writes_the_tables_of_ldem_study(tmp_path: Path) -> None:
    file = tmp_path / "s.toml"
    file.write_text(STUDY)
    cli("study", str(file), "--out", str(tmp_path / "by-cli"), "--no-report")
    table = ldem.study(file, out=tmp_path / "by-python", report=False, progress=False)
    folder = ldem.StudyFolder(tmp_path / "by-python")
    for name in ("study.csv", "summary.csv"):
        assert (tmp_path / "by-cli" / name).read_bytes() == (folder.path / name).read_bytes(), name
    assert table.columns == folder.table.columns
    assert list(table["case"]) == ["base", "base"] and list(table["seed"]) == [1.0, 2.0]
    peaks = [folder.run("base", s).summary["channels"]["top"]["peak_force_n"] for s in (1, 2)]
    summary = folder.summary
    row = [i for i, m in enumerate(summary["metric"]) if m == "top_peak_force_n"][0]
    # summary.csv prints the mean with its shortest exact form
    assert abs(summary["mean"][row] - np.mean(peaks)) <= 1e-12 * abs(np.mean(peaks))
    ldem.study(
        {"deck": str(DEMO), "seeds": [1, 2], "set": ["solver.duration=4e-4", "output.snapshots=0"], "title": "from a dict"},
        out=tmp_path / "by-dict",
        report=False,
        progress=False,
    )
    assert (tmp_path / "by-dict" / "study.csv").read_bytes() == (folder.path / "study.csv").read_bytes()
