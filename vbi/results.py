"""Simulation results: the time-series table, the summary of peaks and RMS, and saving."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from vbi.provenance import file_sha256, manifest, seeds
from vbi.signals import lowpass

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
        Named peaks: ``bridge_midspan_min_displacement_m``, ``vehicle_max_abs_acceleration_mps2``
        and, per column, ``<column>:max``, ``:min``, ``:peak`` (max |x|), ``:rms``.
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
    """Named peak values and per-column max/min/peak/RMS of a result table."""
    out: dict[str, float] = {}
    mid_disp = [c for c in data.columns if c.endswith("_midspan_displacement_m")]
    if mid_disp:
        out["bridge_midspan_min_displacement_m"] = float(data[mid_disp].min().min())
        out["bridge_midspan_max_displacement_m"] = float(data[mid_disp].max().max())
    mid_acc = [c for c in data.columns if c.endswith("_midspan_acceleration_mps2")]
    if mid_acc:
        out["bridge_midspan_max_abs_acceleration_mps2"] = float(data[mid_acc].abs().max().max())
    if model is not None and model.kind is not None:
        out.update(model.kind.summary(data, model.vehicle_model))
    forces = [c for c in data.columns if c.endswith("_force_N")]
    if forces:
        out["contact_max_force_N"] = float(data[forces].max().max())
        out["contact_min_force_N"] = float(data[forces].min().min())
    status = [c for c in data.columns if c.endswith("_in_contact")]
    if status:
        out["contact_lift_off_fraction"] = float(1.0 - data[status].to_numpy().mean())
    out.update(_paper_peaks(data))
    values = data.to_numpy()
    for j, col in enumerate(data.columns):
        x = values[:, j]
        out[f"{col}:max"] = float(np.max(x))
        out[f"{col}:min"] = float(np.min(x))
        out[f"{col}:peak"] = float(np.max(np.abs(x)))
        out[f"{col}:rms"] = float(np.sqrt(np.mean(x * x)))
    return out


#: cut-off of the low-pass applied to bridge accelerations in the summaries (seed 003) [Hz]
BRIDGE_ACCELERATION_CUTOFF_HZ = 20.0


def _paper_peaks(data: pd.DataFrame) -> dict[str, float]:
    """Seed 003's output quantities of a multibody (tyred) vehicle, each peak with its unit.

    Tyre columns ``tyre_<name>_{Fy_N,Fz_N,Mz_Nm}`` (``drive`` / ``guide`` in the name), point
    accelerations ``vehicle_<point>_<direction>_acceleration_<unit>`` of
    :class:`~vbi.sensors_3d.PointAccelerometers`, bridge mid-span series; bridge accelerations
    also low-passed at 20 Hz (:func:`vbi.signals.lowpass`, zero phase).
    """
    out: dict[str, float] = {}
    cols = list(data.columns)

    def pick(*parts: str, end: str) -> list[str]:
        return [c for c in cols if c.endswith(end) and all(p in c for p in parts)]

    def peak(name: str, selected: list[str], how: str = "abs") -> None:
        if not selected:
            return
        x = data[selected].to_numpy()
        out[name] = float(
            np.max(np.abs(x)) if how == "abs" else (np.max(x) if how == "max" else np.min(x))
        )

    drive_fz = pick("tyre_", "_drive_", end="_Fz_N")
    peak("driving_tyre_max_radial_force_N", drive_fz, "max")
    peak("driving_tyre_min_radial_force_N", drive_fz, "min")
    if drive_fz:
        x = data[drive_fz].to_numpy()
        out["driving_tyre_max_radial_force_amplitude_N"] = float(
            np.max(0.5 * (x.max(axis=0) - x.min(axis=0)))
        )
    peak("guide_tyre_max_radial_force_N", pick("tyre_", "_guide_", end="_Fz_N"), "max")
    peak("driving_tyre_max_abs_side_force_N", pick("tyre_", "_drive_", end="_Fy_N"))
    peak("driving_tyre_max_abs_aligning_torque_Nm", pick("tyre_", "_drive_", end="_Mz_Nm"))
    for direction in ("vertical", "lateral"):
        peak(
            f"car_body_floor_max_abs_{direction}_acceleration_mps2",
            pick("_floor_", end=f"_{direction}_acceleration_mps2"),
        )
    for direction in ("roll", "pitch"):
        peak(
            f"car_body_max_abs_{direction}_acceleration_radps2",
            pick("_body_cg_", end=f"_{direction}_acceleration_radps2"),
        )
    peak(
        "bogie_max_abs_vertical_acceleration_mps2",
        pick("_bogie_", end="_vertical_acceleration_mps2"),
    )
    peak(
        "bridge_midspan_max_abs_lateral_displacement_m", pick(end="_midspan_lateral_displacement_m")
    )
    if len(data) > 1:
        t = data.index.to_numpy(dtype=float)
        fs = 1.0 / float(np.median(np.diff(t)))
        fc = BRIDGE_ACCELERATION_CUTOFF_HZ
        for tag, end in (
            ("", "_midspan_acceleration_mps2"),
            ("lateral_", "_midspan_lateral_acceleration_mps2"),
        ):
            selected = pick("bridge_", end=end)
            if selected:
                x = lowpass(data[selected].to_numpy(), fs, fc)
                out[f"bridge_midspan_max_abs_{tag}acceleration_lowpass_20Hz_mps2"] = float(
                    np.max(np.abs(x))
                )
    return out
