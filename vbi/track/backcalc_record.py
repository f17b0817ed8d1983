"""Read and check an acceleration record for the back-calculation (:mod:`vbi.track.backcalc`).

A record is a UTF-8 CSV file with a header line: the column ``time_s`` [s], then named
channels (any others are ignored). The back-calculation needs two of them, the bogie's
vertical acceleration and the car-body floor's above it [m/s^2]; by default the columns a
``vbi run`` of a linear vehicle logs (``vehicle_bogie1_z_acceleration_mps2`` and
``vehicle_sensor_floor_above_bogie1_acceleration_mps2``), so a simulated run's
``timeseries.csv`` is a record as it stands.

:func:`read_record` checks everything before any computation (:func:`vbi.checked_csv.read_csv`)
and raises :class:`RecordError` located at ``file:line:column`` (as an editor counts them:
the header is line 1): a missing column, an empty cell or a value that is not a finite number,
time that does not strictly increase, irregular sampling (a step off the median by more than
1 %), a rate too low for the band, or a record too short.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vbi.checked_csv import read_csv

__all__ = ["RecordError", "Record", "TIME_COLUMN", "read_record"]

TIME_COLUMN = "time_s"
#: relative deviation of a time step from the median step allowed [-]
SAMPLING_TOLERANCE = 0.01


class RecordError(ValueError):
    """An acceleration record breaks the format: the message names the file, line, column."""


@dataclass(frozen=True, eq=False)
class Record:
    """A checked record: uniform time [s] and the requested channels."""

    path: Path
    time_s: NDArray[np.float64]
    channels: dict[str, NDArray[np.float64]]

    @property
    def rate_hz(self) -> float:
        """Sample rate [Hz] (from the mean step)."""
        return (self.time_s.size - 1) / float(self.time_s[-1] - self.time_s[0])

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0])


def read_record(
    path: str | Path,
    columns: tuple[str, ...],
    *,
    min_rate_hz: float = 0.0,
    min_duration_s: float = 0.0,
) -> Record:
    """Read ``path`` and check it (module docstring).

    Parameters
    ----------
    path : str or Path
        The CSV file.
    columns : tuple of str
        The channels needed besides ``time_s``.
    min_rate_hz : float
        The sample rate must exceed this [Hz] (the back-calculation: twice the band's upper
        edge).
    min_duration_s : float
        The record must last at least this [s].

    Raises
    ------
    RecordError
        Naming the file, and ``file:line:column`` where there is one.
    """
    p = Path(path)
    wanted = [TIME_COLUMN, *columns]
    table = read_csv(
        p,
        wanted,
        error=RecordError,
        where="record ",
        column_use=lambda n: " (the time column)" if n == TIME_COLUMN else " (a needed column)",
    )
    if table.n_rows < 3:
        raise RecordError(f"{table.where}: {table.n_rows} data row(s); a record needs many more")
    values = table.numbers(wanted)
    t = values.pop(TIME_COLUMN)
    table.increasing(TIME_COLUMN, t, "time", " s")
    step = np.diff(t)
    median = float(np.median(step))
    off = np.abs(step - median) > SAMPLING_TOLERANCE * median
    if np.any(off):
        i = int(np.flatnonzero(off)[0]) + 1
        raise RecordError(
            f"{table.at(i, TIME_COLUMN)}: step {step[i - 1]:.6g} s from line "
            f"{i + 1}; the record must be uniformly sampled (median step {median:.6g} s, "
            f"allowed +-{100 * SAMPLING_TOLERANCE:g} %): resample it first"
        )
    record = Record(p, t, values)
    if not record.rate_hz > min_rate_hz:
        raise RecordError(
            f"{table.where}: sampled at {record.rate_hz:.6g} Hz; the back-calculation needs "
            f"more than {min_rate_hz:g} Hz (twice the band's upper edge)"
        )
    if record.duration_s < min_duration_s:
        raise RecordError(
            f"{table.where}: lasts {record.duration_s:.6g} s ({t.size} samples); at least "
            f"{min_duration_s:g} s are needed"
        )
    return record
