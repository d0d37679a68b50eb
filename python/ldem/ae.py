"""The AE toolkit of ldem on NumPy arrays: the features of a waveform taken as one hit and the
arrival pickers, with the definitions of ``ldem ae features`` and ``ldem ae pick`` (vallenae's:
``docs/theory.md`` §7). A contiguous float64 array is read in place, without a copy."""

from __future__ import annotations

import json
from typing import Any, Dict, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _ldem

__all__ = ["bvalue", "features", "pick"]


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
