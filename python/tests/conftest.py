"""What the tests of the Python package share: the repository's root, the ``ldem`` binary the
command-line comparisons run (``LDEM_BIN``, else ``target/release/ldem``), and the comparison of
two run folders byte for byte but for their wall-time fields."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import List

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "examples" / "demo.toml"
VALLEN = ROOT / "crates" / "ldem-ae" / "tests" / "data" / "vallen_steel_plate"

# the keys of summary.json (and their rows in report.html) that depend on the machine
WALL_KEYS = ("wall_seconds", "bar_updates_per_second", "threads", "processes")


def ldem_bin() -> Path:
    path = Path(os.environ.get("LDEM_BIN", ROOT / "target" / "release" / "ldem"))
    if not path.is_file():
        pytest.fail(f"the ldem binary {path} is missing: build it (cargo build --release) or set LDEM_BIN")
    return path


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    """Runs the ``ldem`` binary with ``args``; fails the test on a non-zero exit."""
    done = subprocess.run([str(ldem_bin()), *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


def files(folder: Path) -> List[Path]:
    return sorted(p.relative_to(folder) for p in folder.rglob("*") if p.is_file())


def assert_same_folders(a: Path, b: Path) -> None:
    """Every file of ``a`` and ``b`` byte for byte, but for the machine's keys of summary.json
    and their rows in report.html."""
    assert files(a) == files(b)
    for rel in files(a):
        x, y = (a / rel).read_bytes(), (b / rel).read_bytes()
        if rel.name == "summary.json":
            sx, sy = json.loads(x), json.loads(y)
            for k in WALL_KEYS:
                sx.pop(k, None)
                sy.pop(k, None)
            assert sx == sy, rel
        elif rel.name == "report.html":
            keep = lambda t: [l for l in t.splitlines() if not any(k in l for k in WALL_KEYS)]
            assert keep(x.decode()) == keep(y.decode()), rel
        else:
            assert x == y, rel
