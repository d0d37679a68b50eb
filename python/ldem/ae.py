"""The AE toolkit of ldem on NumPy arrays: the features of a waveform taken as one hit, with
the definitions of ``ldem ae features`` (vallenae's: ``docs/theory.md`` §7). A contiguous
float64 array is read in place, without a copy."""

from __future__ import annotations

import json
from typing import Any, Dict

import numpy as np
from numpy.typing import ArrayLike

from . import _ldem

__all__ = ["features"]


def features(signal: ArrayLike, samplerate: float, threshold: float) -> Dict[str, Any]:
    """The features of ``signal`` (any unit, sampled at ``samplerate`` Hz) taken as one hit above
    ``threshold`` (the signal's unit), by the keys of ``ldem ae features --json``: ``amplitude``,
    ``amplitude_db`` (dB re 1 µ-unit), ``first_crossing_index``, ``rise_time_s``,
    ``duration_s``, ``counts``, ``energy_eu`` (1 eu = 1e-14 unit²·s), ``signal_strength_nvs``,
    ``rms``, ``ra_s_per_v`` and ``af_hz``. Raises ``ValueError`` for an empty or non-finite
    signal, a threshold that is never crossed, or a rate or threshold that is not positive."""
    x = np.ascontiguousarray(signal, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"signal: one waveform, a 1-D array, not {x.ndim}-D")
    result: Dict[str, Any] = json.loads(_ldem.features_json(x, float(samplerate), float(threshold)))
    return result
