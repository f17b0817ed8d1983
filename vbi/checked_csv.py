"""One checked reader of measured CSV files, with one way to locate and explain a mistake.

Profiles (:func:`vbi.track.profile.load_profile_csv`, :mod:`vbi.file_checks`), the loop's
passage files (:mod:`vbi.loop.dataset`) and back-calculation records
(:mod:`vbi.track.backcalc_record`) are all a UTF-8 text file with a header line of column
names and rows of numbers. :func:`read_csv` reads and checks one completely before any
computation; every mistake raises the caller's error class with a message that starts with the
place, as compilers and editors give it::

    WHERE PATH:LINE:COLUMN: what is wrong, the value, and what is allowed

``LINE`` counts from 1 as an editor shows it (the header is line 1, the first data row line 2)
and ``COLUMN`` is the character column (from 1) where the offending cell or byte starts. The
helpers used by every reader of the package's text files live here too: :func:`suggest` (one
"did you mean" for a misspelt name), :func:`decode_utf8` (one UTF-8 locator) and
:func:`read_file` (missing, folder, unreadable).
"""

from __future__ import annotations

import csv
import difflib
import io
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.typing import NDArray

__all__ = [
    "CsvTable",
    "check_file",
    "decode_utf8",
    "read_csv",
    "read_file",
    "show_number",
    "suggest",
]

#: an error class taking one message (ValueError, ScenarioError, DatasetError, ...)
ErrorClass = Callable[[str], Exception]


def suggest(word: str, options: Sequence[str], *, n: int = 1, cutoff: float = 0.6) -> str:
    """``" (did you mean 'x'?)"`` for the option closest to ``word``, or ``""`` if none is
    close (:func:`difflib.get_close_matches`, ratio >= ``cutoff``); with ``n > 1`` up to ``n``
    of them, ``" (did you mean 'x', 'y'?)"``."""
    close = difflib.get_close_matches(word, [str(o) for o in options], n=n, cutoff=cutoff)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def decode_utf8(raw: bytes, where: str, error: ErrorClass = ValueError) -> str:
    """``raw`` as UTF-8 text (a leading byte-order mark dropped), or ``error`` located at
    ``where:line:column`` of the first byte that is not UTF-8 (its value in hex)."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise error(
            f"{where}:{line}:{column}: byte 0x{raw[exc.start]:02x} is not UTF-8 text (save the "
            "file as UTF-8)"
        ) from None


def check_file(path: Path, what: str, error: ErrorClass = ValueError, where: str = "") -> None:
    """``error`` (prefixed by ``where``) unless ``path`` exists and is not a folder (``what``
    it should be, for the message)."""
    if path.is_dir():
        raise error(f"{where}{path} is a folder, not {what}")
    if not path.exists():
        raise error(f"{where}file {path} does not exist")


def read_file(path: Path, what: str, error: ErrorClass = ValueError, where: str = "") -> bytes:
    """The bytes of ``path``, or ``error`` (prefixed by ``where``) saying why not: it does not
    exist, is a folder (``what`` it should be, for the message), or cannot be read."""
    check_file(path, what, error, where)
    try:
        return path.read_bytes()
    except OSError as exc:
        raise error(f"{where}file {path} cannot be read: {exc.strerror}") from None


def show_number(v: float) -> str:
    """``v`` in the fewest digits that give it back (``10``, ``0.19``, ``12.345678``)."""
    return np.format_float_positional(float(v), trim="-")


def _field_starts(line: str) -> list[int]:
    """Character columns (from 1) where the comma-separated fields of ``line`` start (a comma
    inside double quotes does not separate)."""
    starts, quoted = [1], False
    for i, ch in enumerate(line):
        if ch == '"':
            quoted = not quoted
        elif ch == "," and not quoted:
            starts.append(i + 2)
    return starts


@dataclass(frozen=True, eq=False)
class CsvTable:
    """A CSV file read as text cells, with its lines for locating a cell.

    Attributes
    ----------
    where : str
        The prefix of every message: the caller's context and the path.
    header : list of str
        Column names (stripped), in file order.
    cells : pandas.DataFrame
        One column per header name, cells as stripped strings; row ``i`` is line ``i + 2``.
    lines : list of str
        The file's lines (for character columns).
    error : callable
        The error class raised.
    """

    where: str
    header: list[str]
    cells: pd.DataFrame
    lines: list[str]
    error: ErrorClass

    @property
    def n_rows(self) -> int:
        """Number of data rows."""
        return len(self.cells)

    def at(self, row: int, column: str | None = None) -> str:
        """``where:line:col`` of data row ``row`` (from 0) and the cell of ``column`` (the
        start of the line if None)."""
        line = row + 2
        col = 1
        if column is not None and line - 1 < len(self.lines):
            starts = _field_starts(self.lines[line - 1])
            j = self.header.index(column)
            col = starts[j] if j < len(starts) else len(self.lines[line - 1]) + 1
        return f"{self.where}:{line}:{col}"

    def numbers(self, columns: Sequence[str]) -> dict[str, NDArray[np.float64]]:
        """The cells of ``columns`` as finite floats; the first cell that is not (empty, text,
        NaN or infinite) raises the error at its line and column."""
        out = {}
        for col in columns:
            cells = self.cells[col]
            num = pd.to_numeric(cells, errors="coerce").to_numpy(dtype=float)
            bad = np.flatnonzero(~np.isfinite(num))
            if bad.size:
                i = int(bad[0])
                cell = cells.iloc[i]
                empty = "" if cell else "an empty cell; "
                raise self.error(
                    f"{self.at(i, col)}: {col} = {cell!r} is not a finite number ({empty}"
                    f"{bad.size} such value(s) in the column)"
                )
            out[col] = num
        return out

    def increasing(
        self, column: str, values: NDArray[np.float64], what: str, unit: str = ""
    ) -> None:
        """The error at the first row where ``values`` (of ``column``) does not strictly
        increase (``what`` names the quantity, ``unit`` follows each value)."""
        bad = np.flatnonzero(np.diff(values) <= 0.0)
        if bad.size:
            i = int(bad[0]) + 1
            raise self.error(
                f"{self.at(i, column)}: {column} = {show_number(values[i])}{unit} after "
                f"{show_number(values[i - 1])}{unit} on line {i + 1}: {what} must strictly "
                "increase"
            )


def read_csv(
    path: str | Path,
    columns: Sequence[str],
    *,
    error: ErrorClass = ValueError,
    where: str = "",
    what: str = "a CSV file",
    first: str | None = None,
    column_use: Callable[[str], str] | None = None,
) -> CsvTable:
    """Read the CSV file ``path`` and check its form (module docstring).

    Checked here: the file exists, is not a folder and is readable; UTF-8; not empty; a header
    whose names are unique, that starts with ``first`` (if given) and holds every name of
    ``columns``; every row has as many fields as the header and no line inside the data is
    blank. Trailing blank lines are dropped. The numbers are checked by
    :meth:`CsvTable.numbers` and the order by :meth:`CsvTable.increasing`.

    Parameters
    ----------
    path : str or Path
        The file.
    columns : sequence of str
        The columns the caller needs (others are kept, unchecked).
    error : callable
        The error class to raise (one message argument).
    where : str
        Context before the path in every message (e.g. ``"irregularity.file = 'p.csv': "``).
    what : str
        What the file should be, for a folder given instead.
    first : str, optional
        The name the first column must have.
    column_use : callable, optional
        ``name -> text`` said after a missing column's name (e.g. ``" for channel 'x'"``).

    Returns
    -------
    CsvTable

    Raises
    ------
    error
        Located at ``path:line:column`` where there is one.
    """
    p = Path(path)
    label = f"{where}{p}"
    text = decode_utf8(read_file(p, what, error, where), label, error)
    lines = text.replace("\r\n", "\n").replace("\r", "\n").rstrip("\n\t ").split("\n")
    if lines == [""]:
        raise error(
            f"{label}: the file is empty; expected a header line {','.join(columns)} and data rows"
        )
    header = [h.strip() for h in next(csv.reader([lines[0]]))]
    starts = _field_starts(lines[0])
    if first is not None and header[0] != first:
        raise error(f"{label}:1:1: the first column is {header[0]!r}; expected {first!r}")
    for j, name in enumerate(header):
        if name in header[:j]:
            raise error(f"{label}:1:{starts[j]}: column {name!r} appears twice in the header")
    for name in columns:
        if name not in header:
            use = column_use(name) if column_use else ""
            raise error(
                f"{label}:1: no column {name!r}{use}{suggest(name, header)}; the file has the "
                f"columns {', '.join(header)}"
            )
    for n, fields in enumerate(csv.reader(lines[1:]), start=2):
        if not fields or (len(fields) == 1 and not fields[0].strip()):
            raise error(f"{label}:{n}:1: line {n} is empty: expected a row of numbers")
        if len(fields) != len(header):
            cut = _field_starts(lines[n - 1])
            col = cut[len(header)] if len(fields) > len(header) else len(lines[n - 1]) + 1
            raise error(
                f"{label}:{n}:{col}: {len(fields)} fields where the header has {len(header)}: "
                "not a valid CSV table"
            )
    frame = pd.read_csv(
        io.StringIO("\n".join(lines)),
        dtype=str,
        keep_default_na=False,
        skip_blank_lines=False,
        header=0,
    )
    frame.columns = header
    return CsvTable(label, header, frame.apply(lambda s: s.str.strip()), lines, error)
