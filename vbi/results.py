"""Simulation results: the time-series table, the summary of peaks and RMS, and saving."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from vbi.provenance import file_sha256, manifest, seeds
from vbi.signals import BRIDGE_ACCELERATION_CUTOFF_HZ, lowpass  # noqa: F401 (vbi.plots)
from vbi.systems.vehicle_kind import SummaryQuantity

if TYPE_CHECKING:
    from vbi.diagram import CoupledModel
    from vbi.scenario import Scenario


@dataclass
class Result:
    """What :func:`vbi.simulate.simulate` returns.

    Attributes
    ----------
    scenario : Scenario
        The scenario that was run (with overrides applied).
    data : pandas.DataFrame
        Logged outputs, indexed by ``time_s``; column names carry their units
        (``bridge_span1_midspan_displacement_m``, ``vehicle_body_z_acceleration_mps2``...).
    summary : dict
        The quantities the bridge and the vehicle kind declare
        (``bridge_midspan_min_displacement_m``, ``vehicle_max_abs_acceleration_mps2``...:
        :func:`summarize`) and, per column, ``<column>:max``, ``:min``, ``:peak`` (``max |x|``),
        ``:rms``.
    stats : dict
        Wall time, real-time factor, steps and derivative evaluations of the run.
    warnings : list of str
        Quantities of the finished run beyond the limits of :mod:`vbi.run_warnings` (a
        contact lifted off, a bridge deflecting beyond a small-deflection model), one line
        each; ``summary.json`` records them.
    """

    scenario: Scenario
    data: pd.DataFrame
    summary: dict[str, float]
    stats: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)

    def save(
        self,
        out_dir: str | Path,
        *,
        fmt: str = "csv",
        overrides: dict[str, Any] | None = None,
        extra_files: dict[str, Path] | None = None,
    ) -> dict[str, Path]:
        """Write ``timeseries.csv`` (or ``.parquet``), ``summary.json`` and ``manifest.json``.

        ``summary.json`` carries the scenario hash (:func:`vbi.provenance.scenario_hash`), the
        seeds and the overrides; ``manifest.json`` (:func:`vbi.provenance.manifest`) the whole
        resolved scenario, versions and the list of files written with their SHA-256. The
        files go straight into ``out_dir``: for a folder that is published only when complete
        use :class:`vbi.run_folder.RunFolder` (as ``vbi run`` does).

        Parameters
        ----------
        out_dir : path
            Output folder (created).
        fmt : {"csv", "parquet"}
            Format of the time series. Parquet needs ``pyarrow`` (extra ``vbi[parquet]``).
        overrides : dict, optional
            The overrides that made :attr:`scenario` from the file's scenario, as given.
        extra_files : dict, optional
            Other files of the run already in ``out_dir`` (figures) to list in the manifest.
        """
        if fmt not in ("csv", "parquet"):
            raise ValueError(f"fmt = {fmt!r}: allowed 'csv' or 'parquet'")
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        series = out / f"timeseries.{fmt}"
        if fmt == "csv":
            self.data.to_csv(series, float_format="%.9g")
        else:
            self.data.to_parquet(series)
        info = manifest(self.scenario, overrides)
        summary = out / "summary.json"
        payload = {
            "scenario": self.scenario.name,
            "description": self.scenario.description,
            "scenario_hash": info["scenario_hash"],
            "seeds": seeds(self.scenario),
            "overrides": dict(overrides or {}),
            "vbi_version": info["versions"]["vbi"],
            "summary": self.summary,
            "warnings": list(self.warnings),
            "run": self.stats,
        }
        _write_json(summary, payload)
        files = {"timeseries": series, "summary": summary, **(extra_files or {})}
        write_manifest(out, info, files)
        return {**files, "manifest": out / MANIFEST_NAME}


#: name of the manifest file in an output folder
MANIFEST_NAME = "manifest.json"


def _write_json(path: Path, payload: dict) -> None:
    path.write_text(json.dumps(payload, indent=2, default=_jsonable) + "\n")


def write_manifest(out_dir: str | Path, info: dict[str, Any], files: dict[str, Path]) -> Path:
    """Write ``manifest.json`` into ``out_dir``: ``info`` (:func:`vbi.provenance.manifest`)
    with ``files``, each file's name (relative to ``out_dir``), size and SHA-256."""
    out = Path(out_dir)
    listed = {}
    for key, p in files.items():
        p = Path(p)
        listed[key] = {
            "file": str(p.relative_to(out)) if p.is_relative_to(out) else str(p),
            "bytes": p.stat().st_size,
            "sha256": file_sha256(p),
        }
    path = out / MANIFEST_NAME
    _write_json(path, {**info, "files": listed})
    return path


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.generic):
        return x.item()
    return str(x)


def summarize(data: pd.DataFrame, model: CoupledModel | None = None) -> dict[str, float]:
    """The declared summary quantities of ``model`` and per-column max/min/peak/RMS.

    The quantities are those the bridge and the vehicle kind declare
    (:attr:`CoupledModel.summary`: name, unit, logged output, columns, statistic), in their
    order, with the kind's derived quantities (:attr:`VehicleKind.summary`) after the bridge's
    first group; nothing is inferred from column names. A quantity whose columns the table
    does not hold is left out. Then, per column, ``<column>:max``, ``:min``, ``:peak``
    (``max |x|``) and ``:rms``.
    """
    out: dict[str, float] = {}
    if model is not None:
        groups = model.summary or ((),)
        for k, group in enumerate(groups):
            out.update(summary_values(group, data, model.logged))
            if k == 0 and model.kind is not None:
                out.update(model.kind.summary(data, model.vehicle_model))
    values = data.to_numpy()
    for j, col in enumerate(data.columns):
        x = values[:, j]
        out[f"{col}:max"] = float(np.max(x))
        out[f"{col}:min"] = float(np.min(x))
        out[f"{col}:peak"] = float(np.max(np.abs(x)))
        out[f"{col}:rms"] = float(np.sqrt(np.mean(x * x)))
    return out


def summary_values(
    quantities: tuple[SummaryQuantity, ...], data: pd.DataFrame, logged: dict[str, Any]
) -> dict[str, float]:
    """Each of ``quantities`` (:class:`~vbi.systems.vehicle_kind.SummaryQuantity`) from the
    columns of ``data`` it names (all of its logged output's, ``logged[output].columns``,
    when it names none), in the table's column order; those with no such column are left
    out, as a low-pass of fewer than two samples."""
    out: dict[str, float] = {}
    for q in quantities:
        port = logged.get(q.output)
        if port is None:
            continue
        wanted = set(port.columns if q.columns is None else q.columns)
        cols = [c for c in data.columns if c in wanted]
        if not cols or (q.statistic == "max_abs_lowpass" and len(data) < 2):
            continue
        out[q.name] = _statistic(q, data, cols)
    return out


def _statistic(q: SummaryQuantity, data: pd.DataFrame, cols: list[str]) -> float:
    x = data[cols].to_numpy()
    if q.statistic == "max":
        return float(np.max(x))
    if q.statistic == "min":
        return float(np.min(x))
    if q.statistic == "max_abs":
        return float(np.max(np.abs(x)))
    if q.statistic == "max_half_range":
        return float(np.max(0.5 * (x.max(axis=0) - x.min(axis=0))))
    if q.statistic == "fraction_zero":
        return float(1.0 - x.mean())
    # max_abs_lowpass (SummaryQuantity checks the name)
    t = data.index.to_numpy(dtype=float)
    fs = 1.0 / float(np.median(np.diff(t)))
    return float(np.max(np.abs(lowpass(x, fs, q.cutoff_hz))))
