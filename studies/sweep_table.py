"""The table of a study: one tidy row per case, as a DataFrame, Parquet file or xarray Dataset.

Columns, in order: ``case`` (its index in the study), the swept keys (named as ``--set`` names
them, units in the names: ``vehicle.speed_kmh``), the output summary keys (units in the names:
``bridge_midspan_min_displacement_m``), ``status`` (``done``, ``failed`` or ``pending``),
``error_type``, ``error``, ``wall_time_s`` and ``key`` (the case's scenario hash). A failed or
pending case has NaN outputs.

The study folder's ``study.json`` (:func:`write_manifest`) lists the cases with their values
and keys, so :func:`load_table` rebuilds the table from the case files alone (a study that was
stopped, ``vbi study status``).
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from studies.sweep_store import read_case
from vbi.atomic_file import atomic_write_bytes
from vbi.provenance import package_version

#: format tag of ``study.json``
MANIFEST_FORMAT = "vbi-study/1"
TAIL_COLUMNS = ("status", "error_type", "error", "wall_time_s", "key")


def manifest_path(out_dir: str | Path) -> Path:
    """``DIR/study.json``."""
    return Path(out_dir) / "study.json"


def write_manifest(
    out_dir: str | Path,
    *,
    name: str,
    design: str,
    keys: Sequence[str],
    summary: Sequence[str],
    series: Sequence[str],
    cases: Sequence[dict[str, Any]],
    source: str = "",
    scenario: str = "",
) -> dict[str, Any]:
    """Write ``DIR/study.json`` atomically: the study's name, design, swept keys, outputs and
    its cases (``{"index", "values", "key"}`` each)."""
    data = {
        "format": MANIFEST_FORMAT,
        "name": name,
        "design": design,
        "source": source,
        "scenario": scenario,
        "vbi": package_version("vbi"),
        "keys": list(keys),
        "summary": list(summary),
        "series": list(series),
        "cases": [dict(c) for c in cases],
    }
    atomic_write_bytes(manifest_path(out_dir), json.dumps(data, indent=1).encode())
    return data


def read_manifest(out_dir: str | Path) -> dict[str, Any]:
    """``DIR/study.json``.

    Raises
    ------
    ValueError
        ``DIR`` is not a study folder (no readable ``study.json`` of this format).
    """
    path = manifest_path(out_dir)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(
            f"{str(out_dir)!r} is not a study folder (no study.json): give the --out folder of "
            "`vbi study run`"
        ) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: unreadable study manifest ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT:
        raise ValueError(f"{path}: not a study manifest of format {MANIFEST_FORMAT!r}")
    return data


def build_table(
    keys: Sequence[str],
    summary: Sequence[str],
    cases: Sequence[dict[str, Any]],
    records: dict[str, dict[str, Any] | None],
) -> pd.DataFrame:
    """One row per case (see the module docstring) from the case records by key (``None``:
    pending)."""
    rows = []
    for c in cases:
        rec = records.get(c["key"])
        status = rec["status"] if rec else "pending"
        values = rec["summary"] if rec and status == "done" else {}
        rows.append({
            "case": int(c["index"]),
            **{k: c["values"][k] for k in keys},
            **{q: float(values.get(q, math.nan)) for q in summary},
            "status": status,
            "error_type": rec["error_type"] if rec else "",
            "error": rec["error"] if rec else "",
            "wall_time_s": float(rec["wall_time_s"]) if rec else math.nan,
            "key": c["key"],
        })  # fmt: skip
    columns = ["case", *keys, *summary, *TAIL_COLUMNS]
    return pd.DataFrame(rows, columns=columns)


def load_table(out_dir: str | Path, *, warn: bool = True) -> pd.DataFrame:
    """The table of a study folder from its ``study.json`` and case files (pending cases
    included); damaged case files count as pending."""
    m = read_manifest(out_dir)
    records = {c["key"]: read_case(out_dir, c["key"], tuple(m["series"])) for c in m["cases"]}
    return build_table(m["keys"], m["summary"], m["cases"], records)


def write_parquet(table: pd.DataFrame, path: str | Path) -> Path:
    """Write ``table`` as Parquet atomically (``DIR/results.parquet``)."""
    buf = io.BytesIO()
    table.to_parquet(buf, index=False)
    path = Path(path)
    atomic_write_bytes(path, buf.getvalue())
    return path


def is_grid(table: pd.DataFrame, keys: Sequence[str]) -> bool:
    """Whether the rows are exactly the full grid of the unique values of ``keys``."""
    if not keys:
        return False
    sub = table[list(keys)]
    try:
        if sub.duplicated().any():
            return False
        return len(sub) == int(np.prod([sub[k].nunique() for k in keys]))
    except TypeError:  # list values (a swept list-valued key) are no coordinates
        return False


def to_xarray(table: pd.DataFrame, keys: Sequence[str], outputs: Sequence[str] | None = None):
    """The table as an :class:`xarray.Dataset` with one dimension per swept key and one data
    variable per output (and ``status``).

    Raises
    ------
    ValueError
        The cases are not a full grid of the keys (a ``zip``, ``random`` or ``lhs`` study).
    """
    keys = list(keys)
    if not is_grid(table, keys):
        raise ValueError(
            f"the study's cases are not a full grid of {', '.join(keys)}: an xarray Dataset "
            "needs design = 'grid' (use the DataFrame for zip, random and lhs studies)"
        )
    if outputs is None:
        outputs = [c for c in table.columns if c not in ("case", *keys, *TAIL_COLUMNS)]
    return table.set_index(keys)[[*outputs, "status"]].to_xarray()
