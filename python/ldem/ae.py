"""The AE toolkit of ldem on NumPy arrays: the features of a waveform taken as one hit and the
arrival pickers, with the definitions of ``ldem ae features`` and ``ldem ae pick`` (vallenae's:
``docs/theory.md`` §7). A contiguous float64 array is read in place, without a copy."""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _ldem

if TYPE_CHECKING:
    from . import Table

__all__ = ["bvalue", "features", "hits", "locate", "pick", "read"]


def _waveform(signal: ArrayLike) -> NDArray[np.float64]:
    x = np.ascontiguousarray(signal, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"signal: one waveform, a 1-D array, not {x.ndim}-D")
    return x


def features(signal: ArrayLike, samplerate: float, threshold: float) -> Dict[str, Any]:
    """The features of ``signal`` (any unit, sampled at ``samplerate`` Hz) taken as one hit above
    ``threshold`` (the signal's unit), by the keys of ``ldem ae features --json``: ``amplitude``,
    ``amplitude_db`` (dB re 1 µ-unit), ``first_crossing_index``, ``rise_time_s``,
    ``duration_s``, ``counts``, ``energy_eu`` (1 eu = 1e-14 unit²·s), ``signal_strength_nvs``,
    ``rms``, ``ra_s_per_v`` and ``af_hz``. Raises ``ValueError`` for an empty or non-finite
    signal, a threshold that is never crossed, or a rate or threshold that is not positive."""
    x = _waveform(signal)
    result: Dict[str, Any] = json.loads(_ldem.features_json(x, float(samplerate), float(threshold)))
    return result


def pick(
    signal: ArrayLike, method: str = "aic", alpha: float = 5.0, window: int = 100
) -> Tuple[int, NDArray[np.float64]]:
    """The arrival in ``signal`` by the picker ``method`` (``"hinkley"`` with divisor ``alpha``,
    ``"aic"``, ``"energy-ratio"`` or ``"modified-energy-ratio"`` over ``window`` samples), as
    ``ldem ae pick``: the sample index of the arrival, and the picker's function (one value a
    sample). Raises ``ValueError`` for an unknown method, or a signal too short or not finite."""
    index, function = _ldem.pick(_waveform(signal), method, float(alpha), int(window))
    return index, function


def bvalue(
    magnitudes: ArrayLike,
    method: str = "tinti-mulargia",
    mc: Optional[float] = None,
    delta_m: float = 0.1,
) -> Dict[str, Any]:
    """The b-value of ``magnitudes`` by ``method`` (``"aki"``, ``"utsu"``, ``"tinti-mulargia"``
    or ``"least-squares"``), as ``ldem ae bvalue --json`` gives it: binned by ``delta_m`` (0 for
    none), above the completeness magnitude ``mc`` (by default that of the maximum curvature of
    the binned magnitudes). The keys are ``b``, ``sigma`` (Shi–Bolt, or the slope's error for
    least squares), ``n``, ``mc``, ``mc_method``, ``delta_m`` and ``method``. An AE magnitude of
    an amplitude in dB is ``amplitude_db / 20``."""
    m = np.ascontiguousarray(magnitudes, dtype=np.float64).reshape(-1)
    result: Dict[str, Any] = json.loads(_ldem.bvalue_json(m, method, mc, float(delta_m)))
    return result


def hits(
    signal: ArrayLike,
    samplerate: float,
    threshold: float,
    hdt: float = _ldem.DEFAULT_HDT_S,
    hlt: float = _ldem.DEFAULT_HLT_S,
    max_duration: float = _ldem.DEFAULT_MAX_DURATION_S,
    pdt: Optional[float] = None,
    floating: Union[bool, Tuple[float, float]] = True,
    t0: float = 0.0,
) -> "Table":
    """The hits of a continuous ``signal`` (sampled at ``samplerate`` Hz, its first sample at
    ``t0`` s) above ``threshold``, as ``ldem ae hits`` finds them: the hit definition, lockout
    and maximum times ``hdt``, ``hlt`` and ``max_duration`` (s), the peak definition time
    ``pdt`` (none: each hit's largest peak), and a floating threshold, ``(factor, window_s)``
    (``True``: the analysis's default, 3 × the mean \|x\| over the last millisecond; ``False``: a
    fixed threshold). Returns a :class:`ldem.Table`, a row per hit: ``hit``, ``start_index``,
    ``end_index``, ``time_s``, ``threshold``, the features of :func:`features` and
    ``ended_by`` (``hdt``, ``max_duration`` or ``end_of_signal``)."""
    from . import Table

    shape: Optional[Tuple[float, float]]
    if floating is True:
        shape = _ldem.DEFAULT_FLOATING
    elif floating is False:
        shape = None
    else:
        shape = (float(floating[0]), float(floating[1]))
    columns = _ldem.hits(
        _waveform(signal), float(samplerate), float(threshold), float(hdt), float(hlt),
        float(max_duration), pdt, shape, float(t0),
    )
    return Table(columns)


def locate(sensors: ArrayLike, arrivals: ArrayLike, speed: float) -> Dict[str, float]:
    """The source of the arrival times ``arrivals`` (s, one per sensor) at ``sensors`` (one row
    of 2 or 3 coordinates per sensor, m) for the wave speed ``speed`` (m/s), as ``ldem ae
    locate`` finds it (least squares over position and origin time): ``x_m``, ``y_m``
    (``z_m`` in 3-D), ``origin_time_s`` and ``residual_s``, the RMS of the time residuals."""
    s = np.ascontiguousarray(sensors, dtype=np.float64)
    if s.ndim != 2:
        raise ValueError(f"sensors: one row per sensor, a 2-D array, not {s.ndim}-D")
    t = np.ascontiguousarray(arrivals, dtype=np.float64).reshape(-1)
    result: Dict[str, float] = json.loads(_ldem.locate_json(s, t, float(speed)))
    return result


def read(path: Union[str, "os.PathLike[str]"], trai: Optional[int] = None, samples: bool = True) -> Dict[str, Any]:
    """A Vallen file as ``ldem ae read --json`` prints it: for a ``.pridb``
    ``{"kind": "pridb", "hits": [...], "status": [...], "parametric": [...], "markers": [...]}``
    (each record's fields in SI units, energy in eu, signal strength in nVs); for a ``.tradb``
    ``{"kind": "tradb", "records": [...]}`` in TRAI order (only ``trai``'s when given), each
    record with its ``samples_v`` as a NumPy array of volts unless ``samples`` is false; for a
    ``.trfdb`` ``{"kind": "trfdb", "features": [...]}``, each feature named with its unit."""
    p = os.fspath(path)
    if p.endswith(".pridb") or p.endswith(".trfdb"):
        reader = _ldem.read_pridb_json if p.endswith(".pridb") else _ldem.read_trfdb_json
        result: Dict[str, Any] = json.loads(reader(p))
        return result
    if p.endswith(".tradb"):
        records: List[Dict[str, Any]] = []
        for text, volts in _ldem.read_tradb(p, trai, samples):
            record: Dict[str, Any] = json.loads(text)
            if samples:
                record["samples_v"] = volts
            records.append(record)
        return {"kind": "tradb", "records": records}
    raise ValueError(f"{p}: give a Vallen .pridb (hits), .tradb (transient records) or .trfdb (features)")
