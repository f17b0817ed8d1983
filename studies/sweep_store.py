"""The case files of a study folder: one file per case, written atomically, checked on reading.

``DIR/cases/<key>.json`` holds one computed case (``<key>`` is its
:func:`vbi.provenance.scenario_hash`): its status (``done`` or ``failed``), the whole
:attr:`~vbi.results.Result.summary` (so another choice of outputs needs no rerun), the error
type and message of a failed case, the wall time, and a SHA-256 checksum of all that. The
chosen time series of a case go to ``DIR/cases/<key>.series.parquet``, whose SHA-256 the JSON
file records. Every file is written to a temporary file beside it, synced and renamed into
place (:func:`os.replace`), so a killed run leaves the complete file or none.

:func:`read_case` returns ``None`` for a case to compute: no file, or a damaged one (not JSON,
another key inside, a field missing or of the wrong type, a checksum that does not match, a
series file missing or altered). A damaged file is reported once with a
:class:`DamagedCaseWarning` and is overwritten when its case is computed again.
"""

from __future__ import annotations

import hashlib
import io
import json
import warnings
from pathlib import Path
from typing import Any

import pandas as pd

from vbi.atomic_file import atomic_write_bytes

#: format tag of a case file
CASE_FORMAT = "vbi-study-case/1"
STATUSES = ("done", "failed")
#: fields of a case file and their JSON types
FIELDS: dict[str, type | tuple[type, ...]] = {
    "format": str,
    "key": str,
    "status": str,
    "values": dict,
    "summary": dict,
    "error_type": str,
    "error": str,
    "wall_time_s": (int, float),
    "series_sha256": str,
    "checksum": str,
}


class DamagedCaseWarning(UserWarning):
    """A case file is damaged (cut short, edited, not of this format): its case runs again."""


def cases_dir(out_dir: str | Path) -> Path:
    """``DIR/cases``."""
    return Path(out_dir) / "cases"


def case_path(out_dir: str | Path, key: str) -> Path:
    """``DIR/cases/<key>.json``."""
    return cases_dir(out_dir) / f"{key}.json"


def series_path(out_dir: str | Path, key: str) -> Path:
    """``DIR/cases/<key>.series.parquet``."""
    return cases_dir(out_dir) / f"{key}.series.parquet"


def _checksum(record: dict[str, Any]) -> str:
    body = {k: v for k, v in record.items() if k != "checksum"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def make_record(
    key: str,
    status: str,
    values: dict[str, Any],
    *,
    summary: dict[str, float] | None = None,
    error_type: str = "",
    error: str = "",
    wall_time_s: float = 0.0,
) -> dict[str, Any]:
    """A case record (without its series checksum and checksum, set by :func:`write_case`)."""
    if status not in STATUSES:
        raise ValueError(f"status = {status!r}: allowed {', '.join(STATUSES)}")
    return {
        "format": CASE_FORMAT,
        "key": key,
        "status": status,
        "values": dict(values),
        "summary": {k: float(v) for k, v in (summary or {}).items()},
        "error_type": error_type,
        "error": error,
        "wall_time_s": float(wall_time_s),
        "series_sha256": "",
    }


def write_case(out_dir: str | Path, record: dict[str, Any], series: pd.DataFrame | None = None):
    """Write a case record (and its series, first) atomically into ``DIR/cases``."""
    record = dict(record)
    if series is not None:
        buf = io.BytesIO()
        series.to_parquet(buf)
        data = buf.getvalue()
        atomic_write_bytes(series_path(out_dir, record["key"]), data)
        record["series_sha256"] = hashlib.sha256(data).hexdigest()
    record["checksum"] = _checksum(record)
    text = json.dumps(record, indent=1, sort_keys=True, allow_nan=True)
    atomic_write_bytes(case_path(out_dir, record["key"]), text.encode())
    return record


def _damaged(path: Path, why: str) -> None:
    warnings.warn(
        f"{path}: damaged case file ({why}): its case runs again", DamagedCaseWarning, stacklevel=3
    )


def read_case(out_dir: str | Path, key: str, series: tuple[str, ...] = ()) -> dict | None:
    """The stored record of case ``key``, or ``None`` if it must be computed (no file, or a
    damaged one: see the module docstring). With ``series``, a done case must also hold a
    series file with those columns."""
    path = case_path(out_dir, key)
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        _damaged(path, f"not JSON: {exc}")
        return None
    if not isinstance(record, dict):
        _damaged(path, "not a JSON object")
        return None
    for name, kind in FIELDS.items():
        if name not in record:
            _damaged(path, f"no field {name!r}")
            return None
        if not isinstance(record[name], kind) or isinstance(record[name], bool):
            _damaged(path, f"field {name!r} of the wrong type")
            return None
    if record["format"] != CASE_FORMAT:
        _damaged(path, f"format {record['format']!r}, expected {CASE_FORMAT!r}")
        return None
    if record["key"] != key:
        _damaged(path, f"holds case {record['key'][:12]}..., not {key[:12]}...")
        return None
    if record["status"] not in STATUSES:
        _damaged(path, f"status {record['status']!r}")
        return None
    if record["checksum"] != _checksum(record):
        _damaged(path, "checksum does not match its contents")
        return None
    if record["status"] == "done" and series:
        sp = series_path(out_dir, key)
        if not record["series_sha256"] or not sp.exists():
            return None  # computed without these series (or the file is gone): run again
        if hashlib.sha256(sp.read_bytes()).hexdigest() != record["series_sha256"]:
            _damaged(sp, "series file does not match its checksum")
            return None
        try:
            cols = pd.read_parquet(sp).columns
        except Exception:  # noqa: BLE001 - any unreadable file is damaged
            _damaged(sp, "series file unreadable")
            return None
        if not set(series) <= set(cols):
            return None
    return record


def read_series(out_dir: str | Path, key: str) -> pd.DataFrame:
    """The stored time series of case ``key`` (indexed by ``time_s``)."""
    return pd.read_parquet(series_path(out_dir, key))
