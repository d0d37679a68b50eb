"""ldem: the Lattice Discrete Element Method for fracture in quasi-brittle solids and the
acoustic emission it gives off, driven from Python.

The package runs in-process through ldem's Rust library (no ``ldem`` binary is called): a
:class:`Deck` is checked as ``ldem check`` checks it, :func:`run` writes the run folder that
``ldem run`` writes, byte for byte, and :class:`RunFolder` reads any run folder into NumPy
arrays. The AE toolkit on arrays is :mod:`ldem.ae`. Every file and column is described in the
repository's ``docs/files.md``.

Example::

    import ldem
    deck = ldem.Deck.preset("demo")
    deck.set("solver.duration", 2e-4)
    rf = ldem.run(deck, out="runs/demo-short", progress=True)
    rf.history["time_s"], rf.summary["bars_broken"]
"""

from __future__ import annotations

import json
import os
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Union

import numpy as np

if TYPE_CHECKING:
    import pandas

from . import _ldem
from . import ae
from ._ldem import DeckError, RunError

__version__: str = _ldem.__version__
__all__ = [
    "Deck",
    "DeckError",
    "RunError",
    "RunFolder",
    "Snapshot",
    "StudyFolder",
    "Table",
    "run",
    "study",
    "ae",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]
#: A value of a deck key: what a TOML value is in Python.
DeckValue = Union[bool, int, float, str, Sequence["DeckValue"], Mapping[str, "DeckValue"]]
Progress = Union[bool, Callable[[int, int, float], object], None]
Overrides = Union[Mapping[str, DeckValue], Sequence[str], None]


class Deck:
    """An input deck (TOML, ``docs/deck.md``) and the overrides set on it.

    Every change is checked at once with the checks of ``ldem run --set``: a refused key or
    value raises :class:`DeckError` (a ``ValueError``) with the command line's message, which
    names the key, and leaves the deck as it was.
    """

    def __init__(self, inner: _ldem.Deck, name: str = "deck") -> None:
        self._inner = inner
        #: The name of the deck's default run folder, ``runs/<name>``.
        self.name = name

    @classmethod
    def from_file(cls, path: PathLike) -> "Deck":
        """The deck of the TOML file ``path``."""
        return cls(_ldem.Deck.from_file(os.fspath(path)), Path(path).stem)

    @classmethod
    def preset(cls, name: str) -> "Deck":
        """The deck of the preset ``name`` (``ldem preset list``: ``demo``, ``notched-beam``…)."""
        return cls(_ldem.Deck.preset(name), name)

    @classmethod
    def from_toml(cls, text: str) -> "Deck":
        """The deck of the TOML text ``text``."""
        return cls(_ldem.Deck.from_toml(text))

    def set(self, key: str, value: DeckValue) -> "Deck":
        """Sets ``key`` (``material.fracture_energy``, ``platen.0.motion``…) to ``value``, a
        number, string, bool, list or dict, as ``--set KEY=VALUE`` does; returns the deck."""
        self._inner.set(key, value)
        return self

    @property
    def overrides(self) -> List[str]:
        """The overrides set so far, as ``KEY=VALUE``."""
        return list(self._inner.overrides)

    def check(self) -> Dict[str, Any]:
        """Builds the model and returns the derived model, the dict of ``model.json``
        (``ldem check --json``): counts, masses, the time step, the material constants."""
        result: Dict[str, Any] = json.loads(self._inner.check_json())
        return result

    def to_toml(self) -> str:
        """The deck as it runs, overrides included (what the run folder's ``deck.toml`` holds)."""
        return self._inner.to_toml()

    def copy(self) -> "Deck":
        """A copy, whose overrides are its own."""
        inner = _ldem.Deck.from_toml(self._inner.to_toml())
        return Deck(inner, self.name)

    def __repr__(self) -> str:
        return repr(self._inner)


class Table(Mapping[str, np.ndarray]):
    """A CSV file of a run folder: a mapping from each column's name to a NumPy array (float64,
    NaN where a field is not a number; text columns as arrays of str), in the file's order."""

    def __init__(self, columns: Dict[str, Any], problems: Sequence[str] = ()) -> None:
        self._columns: Dict[str, np.ndarray] = {
            k: v if isinstance(v, np.ndarray) else np.asarray(v, dtype=str)
            for k, v in columns.items()
        }
        #: What was wrong reading the file (a row cut short by a killed run, left out).
        self.problems: List[str] = list(problems)

    @property
    def columns(self) -> List[str]:
        """The column names, in the file's order."""
        return list(self._columns)

    @property
    def rows(self) -> int:
        """The number of data rows."""
        return len(next(iter(self._columns.values()))) if self._columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self._columns[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    def to_pandas(self) -> "pandas.DataFrame":
        """The table as a ``pandas.DataFrame`` (pandas must be installed)."""
        import pandas

        return pandas.DataFrame(self._columns)

    def __repr__(self) -> str:
        return f"Table({self.rows} rows: {', '.join(self.columns)})"


class Snapshot:
    """One snapshot of a run (``snapshots/snapshot_NNNN.vtu``): the lattice at one time.

    ``points`` are the nodes' positions (n × 3, m), ``bars`` the node indices of each bar
    (m × 2), ``point_data`` and ``cell_data`` the arrays by name (``displacement`` n × 3,
    ``damage``, ``state``, ``max_strain``…: ``docs/files.md``), as float64."""

    def __init__(self, time_s: float, path: Path) -> None:
        #: The simulated time of the snapshot, s.
        self.time_s = time_s
        #: Its file.
        self.path = path
        points, bars, point_data, cell_data = _ldem.read_vtu(os.fspath(path))
        self.points: np.ndarray = points
        self.bars: np.ndarray = bars
        self.point_data: Dict[str, np.ndarray] = dict(point_data)
        self.cell_data: Dict[str, np.ndarray] = dict(cell_data)

    def __repr__(self) -> str:
        return f"Snapshot(t = {self.time_s:.4e} s, {len(self.points)} points, {len(self.bars)} bars)"


class RunFolder:
    """A run folder (``docs/files.md``), written by :func:`run` or by ``ldem run``, also one that
    was cut short. Each file is read when first asked for, through ldem's own readers."""

    def __init__(self, path: PathLike) -> None:
        self.path = Path(path)
        if not self.path.is_dir():
            raise FileNotFoundError(f"{self.path}: no such run folder")

    def _json(self, name: str) -> Dict[str, Any]:
        result: Dict[str, Any] = json.loads(_ldem.read_json(os.fspath(self.path), name))
        return result

    def _table(self, name: str, text: Sequence[str] = ()) -> Table:
        columns, problems = _ldem.read_table(os.fspath(self.path), name, list(text))
        return Table(columns, problems)

    @property
    def summary(self) -> Dict[str, Any]:
        """``summary.json``: how the run ended, its peaks, counts and energies."""
        return self._json("summary.json")

    @property
    def model(self) -> Dict[str, Any]:
        """``model.json``: the derived model."""
        return self._json("model.json")

    @property
    def ae_summary(self) -> Dict[str, Any]:
        """``ae/ae_summary.json``: the AE analysis's options, b-values and location."""
        return self._json("ae/ae_summary.json")

    @property
    def history(self) -> Table:
        """``history.csv``: time, loads, displacements, energies, bar counts."""
        return self._table("history.csv")

    @property
    def events(self) -> Table:
        """``events.csv``: each bar that reached ``ε_p`` (damage) or ``ε_r`` (rupture)."""
        return self._table("events.csv", ("kind", "type"))

    @property
    def sensors(self) -> Table:
        """``sensors.csv``: each virtual sensor's acceleration, m/s²."""
        return self._table("sensors.csv")

    @property
    def hits(self) -> Table:
        """``ae/hits.csv``: the AE hits of each sensor and their features."""
        return self._table("ae/hits.csv", ("sensor", "class"))

    @property
    def catalogue(self) -> Table:
        """``ae/catalogue_events.csv``: the bar events grouped into AE events."""
        return self._table("ae/catalogue_events.csv")

    @property
    def snapshots(self) -> List[float]:
        """The times of the snapshots (``snapshots.pvd``), s; empty without snapshots."""
        if not (self.path / "snapshots.pvd").is_file():
            return []
        return [t for t, _ in _ldem.read_pvd(os.fspath(self.path))]

    def snapshot(self, i: int) -> Snapshot:
        """Snapshot ``i`` (in the order of :attr:`snapshots`; ``-1`` the last) as arrays."""
        entries = _ldem.read_pvd(os.fspath(self.path))
        time_s, file = entries[i]
        return Snapshot(time_s, self.path / file)

    def report(self) -> List[str]:
        """Draws the report again (``ldem report``): ``report.html`` and ``plots/``; returns the
        names of the figures drawn. The problems met are printed on standard error."""
        names, problems = _ldem.report(os.fspath(self.path))
        for p in problems:
            print(f"problem: {p}", file=sys.stderr)
        return list(names)

    def __repr__(self) -> str:
        return f"RunFolder({os.fspath(self.path)!r})"


def _numbers_where_they_are(columns: Dict[str, Any]) -> Dict[str, Any]:
    """The text columns of a study's table, each as floats where every field is a number."""
    out: Dict[str, Any] = {}
    for name, words in columns.items():
        try:
            out[name] = np.array([float(w) for w in words])
        except ValueError:
            out[name] = words
    return out


class StudyFolder:
    """The folder of a study (``ldem study``; ``docs/files.md``, "Studies"): ``table`` is
    ``study.csv`` (a row per run), ``summary`` is ``summary.csv`` (per case and metric the mean,
    standard deviation, CV and 95 % interval), and each run is a :class:`RunFolder`."""

    def __init__(self, path: PathLike) -> None:
        self.path = Path(path)
        if not (self.path / "study.csv").is_file():
            raise FileNotFoundError(f"{self.path}: no study.csv (not a study's folder, or not run yet)")

    def _table(self, name: str) -> Table:
        columns, problems = _ldem.read_table(os.fspath(self.path), name, ["*"])
        return Table(_numbers_where_they_are(columns), problems)

    @property
    def table(self) -> Table:
        """``study.csv``: the case, its varied values, the seed and each run's results."""
        return self._table("study.csv")

    @property
    def summary(self) -> Table:
        """``summary.csv``: per case and metric, ``n``, ``mean``, ``std``, ``cv``, ``ci95_low``,
        ``ci95_high``."""
        return self._table("summary.csv")

    def run(self, case: str, seed: int) -> RunFolder:
        """The run folder of ``case`` (its name in ``study.csv``) and ``seed``."""
        return RunFolder(self.path / case / f"seed-{seed}")

    def __repr__(self) -> str:
        return f"StudyFolder({os.fspath(self.path)!r})"


def study(
    study_file_or_dict: Union[PathLike, Mapping[str, DeckValue]],
    out: Optional[PathLike] = None,
    jobs: int = 1,
    cores: Optional[int] = None,
    report: bool = True,
    progress: bool = True,
) -> Table:
    """Runs a study as ``ldem study`` does and returns its table, ``study.csv`` (a row per run;
    ``StudyFolder(out)`` reads the rest): a study file (TOML, the user guide's "Run a study"),
    or the same keys as a dict (``{"deck": "beam.toml", "seeds": [1, 2],
    "vary": [{"key": "material.fracture_energy", "values": [60.0, 90.0]}]}``; a relative
    ``deck`` is taken from the working folder; the dict is kept as ``OUT/study.toml``).

    ``out`` defaults to ``runs/<study file name>`` (``runs/<title>`` for a dict). ``jobs`` runs
    go at a time, sharing ``cores`` (all by default). Runs already finished are skipped, and a
    stopped run is resumed. ``progress`` prints a line per run on standard error; Ctrl-C stops
    the runs at their checkpoints and is raised after them. Refused study files raise
    :class:`DeckError`; failed runs, :class:`RunError` once all have ended.
    """
    if isinstance(study_file_or_dict, Mapping):
        keys: Dict[str, object] = dict(study_file_or_dict)
        if isinstance(keys.get("deck"), str):
            keys["deck"] = os.fspath(Path(str(keys["deck"])).resolve())
        name = re.sub(r"[^A-Za-z0-9=+.-]", "_", str(keys.get("title", "study")))
        out_dir = Path(out) if out is not None else Path("runs") / name
        out_dir.mkdir(parents=True, exist_ok=True)
        file = out_dir / "study.toml"
        file.write_text(_ldem.toml_text(keys))
    else:
        file = Path(study_file_or_dict)
        out_dir = Path(out) if out is not None else Path("runs") / file.stem
    say = (lambda line: print(line, file=sys.stderr)) if progress else None
    _ldem.study(os.fspath(file), os.fspath(out_dir), jobs=jobs, cores=cores or 0, report=report, say=say)
    return StudyFolder(out_dir).table


def _deck_of(deck_or_path: Union[Deck, PathLike]) -> Deck:
    if isinstance(deck_or_path, Deck):
        return deck_or_path.copy()
    return Deck.from_file(deck_or_path)


def _apply(deck: Deck, overrides: Overrides) -> None:
    if overrides is None:
        return
    if isinstance(overrides, Mapping):
        for key, value in overrides.items():
            deck.set(key, value)
        return
    for assignment in overrides:
        deck._inner.set_override(assignment)


def _progress_callback(progress: Progress) -> Optional[Callable[[int, int, float], object]]:
    if progress is None or progress is False:
        return None
    if callable(progress):
        return progress
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return _ProgressLine()
    return _Tqdm(tqdm)


class _ProgressLine:
    """A progress line on standard error, rewritten in place."""

    def __call__(self, step: int, steps: int, time_s: float) -> None:
        done = 100.0 * step / max(steps, 1)
        line = f"\rstep {step}/{steps} ({done:.1f} %), t = {time_s:.4e} s"
        print(line, end="", file=sys.stderr, flush=True)

    def finish(self, summary: Dict[str, Any]) -> None:
        """Ends the line with how the run ended."""
        steps, how = summary["steps"], summary["stopped_by"]
        print(f"\r{steps} steps, stopped by {how}, in {summary['wall_seconds']:.1f} s", file=sys.stderr)


class _Tqdm:
    """A tqdm bar over the run's steps."""

    def __init__(self, tqdm: Any) -> None:
        self._tqdm = tqdm
        self._bar: Any = None

    def __call__(self, step: int, steps: int, time_s: float) -> None:
        if self._bar is None:
            self._bar = self._tqdm(total=steps, unit="step")
        self._bar.update(step - self._bar.n)

    def finish(self, summary: Dict[str, Any]) -> None:
        """Closes the bar at the step the run ended (its failure may come before its last)."""
        if self._bar is not None:
            self._bar.total = summary["steps"]
            self._bar.update(summary["steps"] - self._bar.n)
            self._bar.set_postfix_str(summary["stopped_by"])
            self._bar.close()


def run(
    deck_or_path: Union[Deck, PathLike],
    out: Optional[PathLike] = None,
    threads: Optional[int] = None,
    set: Overrides = None,
    progress: Progress = None,
    resume: bool = False,
    report: bool = True,
) -> RunFolder:
    """Runs a deck (a :class:`Deck` or the path of a TOML file) into the run folder ``out``
    (default ``runs/<deck name>``) and returns it as a :class:`RunFolder`: the same folder as
    ``ldem run``, byte for byte but for the wall-time fields, with its AE analysis and report
    (``report=False``: neither, as ``--no-report``).

    ``set`` overrides keys (a dict, or ``KEY=VALUE`` strings as ``--set`` takes) of a copy of
    the deck. ``threads`` is the number of worker threads (all cores by default; the results do
    not depend on it). ``progress=True`` shows a progress bar (tqdm when installed, a line
    otherwise); a callable is called about twice a second with ``(step, steps, time_s)``.
    ``resume=True`` goes on from the checkpoint of ``out`` with the folder's own ``deck.toml``.

    The GIL is released while the run steps. Ctrl-C (KeyboardInterrupt), or an exception raised
    by the progress callable, stops the run as Ctrl-C stops ``ldem run``: the folder is closed,
    kept and resumable, and the exception is raised.
    """
    deck: Optional[Deck] = None
    if not resume:
        deck = _deck_of(deck_or_path)
        _apply(deck, set)
    if out is None:
        if resume:
            raise RunError("resume=True needs out=, the run folder to go on from")
        assert deck is not None
        out = Path("runs") / deck.name
    shown = _progress_callback(progress)
    try:
        _ldem.run(
            None if deck is None else deck._inner,
            os.fspath(out),
            threads=threads or 0,
            resume=resume,
            progress=shown,
            report=report,
        )
    finally:
        finish = getattr(shown, "finish", None)
        if finish is not None and (Path(out) / "summary.json").is_file():
            finish(RunFolder(out).summary)
    return RunFolder(out)
