"""Sensor gain and delay: the ``[sensors]`` table applied to a run's logged columns.

A real sensor chain reports ``y_meas(t) = g y(t - tau)``: a calibration gain ``g`` and a
delay ``tau`` (anti-aliasing filters, unsynchronised clocks). :func:`apply_sensor_effects`
applies both to the named columns of a result table, by linear interpolation in time; the
samples before ``t0 + tau`` hold the first value (and, for a negative ``tau``, the samples
after ``t_end + tau`` hold the last value). :func:`check_columns` checks the names against the
model's columns before any simulation.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from vbi.checked_csv import suggest
from vbi.config import ScenarioError, value

__all__ = ["SensorsConfig", "apply_sensor_effects", "check_columns"]


@dataclass(frozen=True)
class SensorsConfig:
    """Gain and delay of named logged columns: ``column(t) -> gain * column(t - delay_s)``."""

    gain: dict[str, float] = value(
        "gain of a logged column {column = g} [-] (any column of the run's table)", {}, gt=0.0
    )
    delay_s: dict[str, float] = value(
        "delay of a logged column {column = tau} [s]: the column becomes y(t - tau) by linear "
        "interpolation, the first samples held (a negative tau advances it)",
        {},
    )


def check_columns(cfg: SensorsConfig, columns: Iterable[str]) -> None:
    """Raise :class:`ScenarioError` if ``[sensors]`` names a column the model does not log.

    The message names the key and the column and lists the closest column names.
    """
    known = list(columns)
    for key in ("gain", "delay_s"):
        for name in getattr(cfg, key):
            if name not in known:
                raise ScenarioError(
                    f"sensors.{key}.{name}: unknown column {name!r} of this model"
                    f"{suggest(name, known, n=5, cutoff=0.5)}; the run logs {len(known)} "
                    "columns (`Result.data.columns`)"
                )


def apply_sensor_effects(data: pd.DataFrame, cfg: SensorsConfig) -> pd.DataFrame:
    """``data`` with each named column replaced by ``gain * y(t - delay_s)``.

    Parameters
    ----------
    data : pandas.DataFrame
        A run's table, indexed by increasing time [s].
    cfg : SensorsConfig
        Gains [-] and delays [s] per column name.

    Returns
    -------
    pandas.DataFrame
        ``data`` itself when ``cfg`` is empty, else a copy with the columns changed.

    Raises
    ------
    ScenarioError
        A column of ``cfg`` is not in ``data``.
    """
    if not cfg.gain and not cfg.delay_s:
        return data
    check_columns(cfg, data.columns)
    out = data.copy()
    t = data.index.to_numpy(dtype=float)
    for name, tau in cfg.delay_s.items():
        if tau != 0.0:
            out[name] = np.interp(t - tau, t, data[name].to_numpy(dtype=float))
    for name, g in cfg.gain.items():
        out[name] = g * out[name].to_numpy(dtype=float)
    return out
