"""Stubs of the native module ``ldem._ldem`` (crates/ldem-py): the types of what the package
wraps. Use the package ``ldem``, not this module."""

from typing import Any, Callable, Dict, List, Optional, Tuple, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "DEFAULT_FLOATING",
    "DEFAULT_HDT_S",
    "DEFAULT_HLT_S",
    "DEFAULT_MAX_DURATION_S",
    "Deck",
    "DeckError",
    "RunError",
    "__version__",
    "bvalue_json",
    "features_json",
    "hits",
    "locate_json",
    "pick",
    "read_json",
    "read_pridb_json",
    "read_pvd",
    "read_table",
    "read_tradb",
    "read_trfdb_json",
    "read_vtu",
    "report",
    "run",
    "study",
    "toml_text",
]
__version__: str
DEFAULT_HDT_S: float
DEFAULT_HLT_S: float
DEFAULT_MAX_DURATION_S: float
DEFAULT_FLOATING: Tuple[float, float]

class DeckError(ValueError): ...
class RunError(RuntimeError): ...

@final
class Deck:
    @staticmethod
    def from_toml(text: str) -> Deck: ...
    @staticmethod
    def from_file(path: str) -> Deck: ...
    @staticmethod
    def preset(name: str) -> Deck: ...
    def set(self, key: str, value: object) -> None: ...
    def set_override(self, assignment: str) -> None: ...
    @property
    def overrides(self) -> List[str]: ...
    def to_toml(self) -> str: ...
    def check_json(self) -> str: ...

def run(
    deck: Optional[Deck],
    out: str,
    threads: int = 0,
    resume: bool = False,
    progress: Optional[Callable[[int, int, float], object]] = None,
    report: bool = True,
) -> str: ...
def study(
    file: str,
    out: str,
    jobs: int = 1,
    cores: int = 0,
    report: bool = True,
    say: Optional[Callable[[str], object]] = None,
) -> int: ...
def toml_text(keys: Dict[str, object]) -> str: ...
def read_json(dir: str, name: str) -> str: ...
def read_table(
    dir: str, name: str, text: List[str] = ...
) -> Tuple[Dict[str, Any], List[str]]: ...
def report(dir: str) -> Tuple[List[str], List[str]]: ...
def read_pvd(dir: str) -> List[Tuple[float, str]]: ...
def read_vtu(
    path: str,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.uint32], Dict[str, npt.NDArray[np.float64]], Dict[str, npt.NDArray[np.float64]]]: ...
def features_json(signal: npt.NDArray[np.float64], samplerate: float, threshold: float) -> str: ...
def bvalue_json(
    magnitudes: npt.NDArray[np.float64], method: str, mc: Optional[float], delta_m: float
) -> str: ...
def hits(
    signal: npt.NDArray[np.float64],
    samplerate: float,
    threshold: float,
    hdt: float,
    hlt: float,
    max_duration: float,
    pdt: Optional[float],
    floating: Optional[Tuple[float, float]],
    t0: float,
) -> Dict[str, Any]: ...
def locate_json(
    sensors: npt.NDArray[np.float64], arrivals: npt.NDArray[np.float64], speed: float
) -> str: ...
def read_pridb_json(path: str) -> str: ...
def read_trfdb_json(path: str) -> str: ...
def read_tradb(
    path: str, trai: Optional[int] = None, samples: bool = True
) -> List[Tuple[str, npt.NDArray[np.float64]]]: ...
def pick(
    signal: npt.NDArray[np.float64], method: str, alpha: float, window: int
) -> Tuple[int, npt.NDArray[np.float64]]: ...
