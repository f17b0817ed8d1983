"""Read and check an acceleration record for the back-calculation (:mod:`vbi.track.backcalc`).

A record is a UTF-8 CSV file with a header line: the column ``time_s`` [s], then named
channels (any others are ignored). The back-calculation needs two of them, the bogie's
vertical acceleration and the car-body floor's above it [m/s^2]; by default the columns a
``vbi run`` of a linear vehicle logs (``vehicle_bogie1_z_acceleration_mps2`` and
``vehicle_sensor_floor_above_bogie1_acceleration_mps2``), so a simulated run's
``timeseries.csv`` is a record as it stands.

:func:`read_record` checks everything before any computation and raises
:class:`RecordError` naming the file, the line (as an editor counts them: the header is line
1) and the column: a missing column, an empty cell or a value that is not a finite number,
time that does not strictly increase, irregular sampling (a step off the median by more than
1 %), a rate too low for the band, or a record too short.
"""

from __future__ import annotations

import csv
import difflib
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.typing import NDArray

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


def _suggest(name: str, options: list[str]) -> str:
    close = difflib.get_close_matches(name, options, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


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
        Naming the file, and the line and column where there is one.
    """
    p = Path(path)
    if p.is_dir():
        raise RecordError(f"record {p} is a folder, not a CSV file")
    if not p.exists():
        raise RecordError(f"record {p} does not exist")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise RecordError(f"record {p} cannot be read: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8-sig").rstrip("\r\n\t ")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise RecordError(f"{p}: line {line}: not UTF-8 text (save the file as UTF-8)") from None
    wanted = [TIME_COLUMN, *columns]
    if not text:
        raise RecordError(f"{p}: the file is empty; expected a header line {','.join(wanted)}")
    header = [h.strip() for h in next(csv.reader([text.split("\n", 1)[0].rstrip("\r")]))]
    for name in wanted:
        if name not in header:
            what = "the time column" if name == TIME_COLUMN else "a needed column"
            raise RecordError(
                f"{p}: line 1: no column {name!r} ({what}){_suggest(name, header)}; the file has "
                f"columns {', '.join(header)}"
            )
    try:
        frame = pd.read_csv(
            io.StringIO(text), skip_blank_lines=False, dtype=str, keep_default_na=False
        )
    except (pd.errors.ParserError, ValueError) as exc:
        raise RecordError(f"{p}: not a valid CSV table: {str(exc).strip()}") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    if len(frame) < 3:
        raise RecordError(f"{p}: {len(frame)} data row(s); a record needs many more")
    values = {}
    for col in wanted:
        cells = frame[col].str.strip()
        num = pd.to_numeric(cells, errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(num))
        if bad.size:
            i = int(bad[0])
            shown = "an empty cell" if not cells.iloc[i] else repr(cells.iloc[i])
            raise RecordError(
                f"{p}: line {i + 2}, column {col!r}: {shown} is not a finite number "
                f"({bad.size} such value(s) in the column)"
            )
        values[col] = num
    t = values.pop(TIME_COLUMN)
    step = np.diff(t)
    if np.any(step <= 0.0):
        i = int(np.flatnonzero(step <= 0.0)[0]) + 1
        raise RecordError(
            f"{p}: line {i + 2}, column {TIME_COLUMN!r}: time {t[i]!r} s after {t[i - 1]!r} s "
            f"on line {i + 1}: time must strictly increase"
        )
    median = float(np.median(step))
    off = np.abs(step - median) > SAMPLING_TOLERANCE * median
    if np.any(off):
        i = int(np.flatnonzero(off)[0]) + 1
        raise RecordError(
            f"{p}: line {i + 2}, column {TIME_COLUMN!r}: step {step[i - 1]:.6g} s from line "
            f"{i + 1}; the record must be uniformly sampled (median step {median:.6g} s, "
            f"allowed +-{100 * SAMPLING_TOLERANCE:g} %): resample it first"
        )
    record = Record(p, t, values)
    if not record.rate_hz > min_rate_hz:
        raise RecordError(
            f"{p}: sampled at {record.rate_hz:.6g} Hz; the back-calculation needs more than "
            f"{min_rate_hz:g} Hz (twice the band's upper edge)"
        )
    if record.duration_s < min_duration_s:
        raise RecordError(
            f"{p}: lasts {record.duration_s:.6g} s ({t.size} samples); at least "
            f"{min_duration_s:g} s are needed"
        )
    return record
