"""The files of ``vbi spectrum``: response PSD table (CSV), summary (JSON) and figure (PNG).

:func:`compute_spectrum` linearizes a scenario (:func:`vbi.linearize.linearize_scenario`) and
evaluates the response PSD of one logged column to the scenario's irregularity PSD on a
geometric frequency grid; :func:`write_spectrum` writes ``spectrum.csv`` (``frequency_hz`` and
``psd``, the PSD in the column's unit squared per Hz), ``summary.json`` (RMS, band, unit, speed,
linearization; for a vertical or lateral acceleration Sperling's ``Wz`` and the ISO 2631-1
weighted RMS, :mod:`vbi.frequency.ride`) and ``spectrum.png`` (log axes, units on the labels).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from vbi.config import ScenarioError  # noqa: E402
from vbi.frequency.ride import iso2631_weighted_rms, sperling_index  # noqa: E402
from vbi.frequency.spectra import rms_from_psd  # noqa: E402
from vbi.linearize import Spectrum, linearize_scenario, response_spectrum  # noqa: E402
from vbi.scenario import Scenario  # noqa: E402

__all__ = ["SpectrumRun", "column_unit", "compute_spectrum", "write_spectrum"]

#: column-name suffix -> unit (longest suffix first)
_UNITS = (
    ("_rad_per_s2", "rad/s^2"),
    ("_rad_per_s", "rad/s"),
    ("_mps2", "m/s^2"),
    ("_mps", "m/s"),
    ("_rad", "rad"),
    ("_Nm", "N m"),
    ("_N", "N"),
    ("_m", "m"),
)


def column_unit(column: str) -> str:
    """Unit of a logged column from its name's suffix (``"-"`` when it has none)."""
    for suffix, unit in _UNITS:
        if column.endswith(suffix):
            return unit
    return "-"


def ride_direction(column: str) -> str | None:
    """``"vertical"`` or ``"lateral"`` for a translational acceleration column [m/s^2] whose
    name says its direction (``_z_`` / ``vertical``, ``_y_`` / ``lateral``); else ``None``."""
    if not column.endswith("_acceleration_mps2"):
        return None
    if "lateral" in column or "_y_" in column:
        return "lateral"
    if "vertical" in column or "_z_" in column:
        return "vertical"
    return None


def ride_indices(f_hz: np.ndarray, psd: np.ndarray, direction: str) -> dict[str, object]:
    """Sperling's ``Wz`` (0.5-30 Hz, clipped to the grid) and the ISO 2631-1 weighted RMS
    (``Wk`` vertical, ``Wd`` lateral) of an acceleration PSD [(m/s^2)^2/Hz]."""
    band = (max(0.5, float(f_hz[0])), min(30.0, float(f_hz[-1])))
    weighting = "Wk" if direction == "vertical" else "Wd"
    return {
        "ride_direction": direction,
        "sperling_wz": float(sperling_index(f_hz, psd, direction, f_min=band[0], f_max=band[1])),
        "sperling_band_hz": list(band),
        "iso2631_weighting": weighting,
        "iso2631_weighted_rms_mps2": float(iso2631_weighted_rms(f_hz, psd, weighting)),
    }


def _squared(unit: str) -> str:
    return f"({unit})^2" if (" " in unit or "/" in unit) else f"{unit}^2"


@dataclass(frozen=True)
class SpectrumRun:
    """One response PSD of a scenario.

    Attributes
    ----------
    scenario : Scenario
    column : str
        The output column.
    unit : str
        Its unit; the PSD is in ``unit^2/Hz``.
    spectrum : Spectrum
        Frequencies [Hz], PSD, input PSD.
    rms : float
        ``sqrt(int psd df)`` over the grid [unit].
    deck : str
        ``"rigid"`` or ``"modal"``.
    seconds : dict of str to float
        Wall time of the linearization and of the PSD [s].
    """

    scenario: Scenario
    column: str
    unit: str
    spectrum: Spectrum
    rms: float
    deck: str
    seconds: dict[str, float]


def frequency_grid(scenario: Scenario, n_freq: int, f_max_hz: float | None) -> np.ndarray:
    """Geometric grid from ``V / wavelength_max`` to ``f_max`` (default ``V / wavelength_min``:
    the band where the irregularity has power) [Hz].

    Raises
    ------
    ScenarioError
        ``n_freq < 10`` or ``f_max`` not above the lowest frequency.
    """
    if not (isinstance(n_freq, int) and n_freq >= 10):
        raise ScenarioError(f"--n-freq {n_freq!r}: must be an integer >= 10")
    v = scenario.vehicle.speed_mps
    cfg = scenario.irregularity
    f_lo = v / cfg.wavelength_max_m
    f_hi = v / cfg.wavelength_min_m if f_max_hz is None else float(f_max_hz)
    if not (math.isfinite(f_hi) and f_hi > f_lo):
        raise ScenarioError(
            f"--fmax {f_max_hz!r} Hz: must be above the lowest frequency of the irregularity "
            f"band, V / wavelength_max_m = {f_lo:.4g} Hz"
        )
    return np.geomspace(f_lo, f_hi, n_freq)


def compute_spectrum(
    scenario: Scenario,
    column: str,
    *,
    n_freq: int = 1000,
    f_max_hz: float | None = None,
    deck: str = "rigid",
) -> SpectrumRun:
    """Linearize ``scenario`` and compute the response PSD of ``column``.

    Raises
    ------
    ScenarioError
        Bad grid, unknown column (close names listed), a part that is not smooth, an
        irregularity that is not a catalogue PSD.
    """
    if scenario.irregularity.kind != "psd":
        raise ScenarioError(
            f"irregularity.kind = {scenario.irregularity.kind!r}: `vbi spectrum` needs "
            "kind = 'psd' (a catalogue spectrum, `vbi psd`)"
        )
    f = frequency_grid(scenario, n_freq, f_max_hz)
    t0 = time.perf_counter()
    lin = linearize_scenario(scenario, [column], deck=deck)
    t1 = time.perf_counter()
    spec = response_spectrum(lin, f)
    t2 = time.perf_counter()
    rms = float(rms_from_psd(f, spec.psd[:, 0], method="simpson"))
    return SpectrumRun(
        scenario=scenario,
        column=column,
        unit=column_unit(column),
        spectrum=spec,
        rms=rms,
        deck=deck,
        seconds={"linearization_s": t1 - t0, "psd_s": t2 - t1},
    )


def write_spectrum(run: SpectrumRun, folder: str | Path) -> dict[str, Path]:
    """Write ``spectrum.csv``, ``summary.json`` and ``spectrum.png`` into ``folder``."""
    folder = Path(folder)
    spec, unit = run.spectrum, run.unit
    psd_unit = f"{_squared(unit)}/Hz"
    csv = folder / "spectrum.csv"
    pd.DataFrame(
        {"frequency_hz": spec.f_hz, "psd": spec.psd[:, 0], "input_psd_m2_per_Hz": spec.input_psd}
    ).to_csv(csv, index=False, float_format="%.9g")
    cfg = run.scenario.irregularity
    summary = {
        "scenario": run.scenario.name,
        "column": run.column,
        "unit": unit,
        "psd_unit": psd_unit,
        "rms": run.rms,
        "rms_unit": unit,
        "frequency_min_hz": float(spec.f_hz[0]),
        "frequency_max_hz": float(spec.f_hz[-1]),
        "n_frequencies": int(spec.f_hz.size),
        "speed_mps": run.scenario.vehicle.speed_mps,
        "irregularity_psd": cfg.psd,
        "lateral_psd": cfg.lateral_psd,
        "rail_coherence": spec.coherence,
        "deck": run.deck,
        "method": "Diagram linearized about static equilibrium (central differences), "
        "response PSD with wheel time lags (seed 002 eq 5)",
        **run.seconds,
    }
    direction = ride_direction(run.column)
    if direction is not None:
        summary.update(ride_indices(spec.f_hz, spec.psd[:, 0], direction))
    js = folder / "summary.json"
    js.write_text(json.dumps(summary, indent=2) + "\n")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.loglog(spec.f_hz, np.maximum(spec.psd[:, 0], 1e-300), lw=1.2)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"PSD [{psd_unit}]")
    ax.grid(True, which="both", alpha=0.3)
    positive = spec.psd[:, 0][spec.psd[:, 0] > 0.0]
    if positive.size:
        ax.set_ylim(max(positive.min(), positive.max() * 1e-8), positive.max() * 3.0)
    ax.set_title(
        f"{run.scenario.name}: {run.column}\nRMS {run.rms:.4g} {unit}, "
        f"{run.scenario.vehicle.speed_mps * 3.6:.4g} km/h, {cfg.psd}"
        + (f" + {cfg.lateral_psd}" if cfg.lateral_psd else "")
        + f", deck {run.deck}",
        fontsize=10,
        loc="left",
    )
    fig.tight_layout()
    png = folder / "spectrum.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return {"table": csv, "summary": js, "figure": png}
