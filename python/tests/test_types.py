"""The package's types (issue 34, test 6): the stubs of the native module match it (mypy's
stubtest), and the package and the examples type-check under ``mypy --strict``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from conftest import ROOT


def mypy(*args: str, cwd: Path = ROOT / "python") -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=cwd)


def test_the_stubs_match_the_native_module() -> None:
    # from the repository's root, so that the package imported is the one installed
    config = str(ROOT / "python" / "pyproject.toml")
    done = mypy("mypy.stubtest", "--mypy-config-file", config, "ldem._ldem", cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_package_and_the_examples_type_check_strictly() -> None:
    examples = sorted(str(p) for p in (ROOT / "examples" / "python").glob("*.py"))
    assert examples, "no examples/python/*.py"
    done = mypy("mypy", "--strict", "ldem", *examples)
    assert done.returncode == 0, done.stdout + done.stderr
