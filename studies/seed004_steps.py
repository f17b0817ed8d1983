"""Seed 004's time-step study per component, from a finished study folder.

The studies ``studies/seed004_steps_*.toml`` run seed 004's vehicle-track-bridge scenario by
Newmark over the displacement steps of its Table 3 (each step logged). This module reads
their stored series and computes, per case and component (car body, bogie, wheelset, rail,
track slab, bridge), the maximum vertical acceleration, the calculation-accuracy deviation
(sec. 3.4.1) and the calculation-stability deviation against the 1/1000 m step (sec. 3.4.2)
with :mod:`vbi.seed004_indicators`; then the fit of eq 36 per component beside the paper's
Table 4 (or 6) and the largest step within 20 % beside Table 5.

Command line::

    vbi study run studies/seed004_steps_speed.toml --out DIR
    python -m studies.seed004_steps DIR [--table 4|6] [--plot]

References
----------
.. [1] Seed 004, sec. 3.4 and 5, eq 36, Tables 3-6, Figures 9-12.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from studies.sweep_store import read_series
from studies.sweep_table import load_table, read_manifest
from vbi.seed004_indicators import (
    CRITERION,
    STABILITY_DISPLACEMENT_STEP_M,
    accuracy_deviation,
    fit_deviation,
    fitted_step_limit,
    largest_step_within,
    stability_deviation,
)

#: component -> the logged bodies (series prefix); displacement ``<prefix>_m`` or
#: ``<prefix>_displacement_m``, acceleration ``<prefix>_acceleration_mps2``
COMPONENTS: dict[str, tuple[str, ...]] = {
    "car body": ("vehicle_body_z",),
    "bogie": ("vehicle_bogie1_z", "vehicle_bogie2_z"),
    "wheelset": tuple(f"vehicle_wheelset{i}_z" for i in range(1, 5)),
    "rail": ("bridge_rail_span1_midspan",),
    "track slab": ("bridge_slab_span1_midspan",),
    "bridge": ("bridge_span1_midspan",),
}
#: seed 004 Table 4 (smooth track, all speeds): (a [%], b [1/s], c [%]) of eq 36
TABLE_4 = {
    "car body": (28.13, 15.43, -28.22),
    "bogie": (10.88, 217.19, -10.96),
    "wheelset": (22.85, 300.59, -23.32),
    "rail": (1864.13, 23.98, -1863.80),
    "track slab": (1858.71, 21.73, -1859.03),
    "bridge": (119.93, 89.86, -120.24),
}
#: seed 004 Table 6 (300 km/h, short-wave irregularity)
TABLE_6 = {
    "car body": (1.45, 459.56, -1.45),
    "bogie": (8.04, 998.63, -7.85),
    "wheelset": (1908.13, 25.82, -1905.80),
    "rail": (2128.93, 25.94, -2127.17),
    "track slab": (2050.82, 25.94, -2050.17),
    "bridge": (1318.25, 28.99, -1317.64),
}
#: seed 004 Table 5: limit of accuracy [s] (all speeds; the car body's from the fit)
TABLE_5_ACCURACY = {
    "car body": 5.2e-3,
    "bogie": 4.0e-3,
    "wheelset": 2.0e-3,
    "rail": 1.0e-3,
    "track slab": 3.0e-4,
    "bridge": 4.0e-4,
}
#: seed 004 Table 5: limit of stability [s] at 200, 300, 400 km/h (none for the car body and
#: bogie: "-" in the table)
TABLE_5_STABILITY = {
    "wheelset": {200.0: 1.8e-3, 300.0: 1.2e-3, 400.0: 9.0e-4},
    "rail": {200.0: 3.6e-4, 300.0: 2.4e-4, 400.0: 1.8e-4},
    "track slab": {200.0: 3.6e-4, 300.0: 2.4e-4, 400.0: 1.8e-4},
    "bridge": {200.0: 3.6e-4, 300.0: 2.4e-4, 400.0: 1.8e-4},
}
SPEED_KEY = "vehicle.speed_kmh"
STEP_KEY = "simulation.time_step_s"


def _column(series: pd.DataFrame, prefix: str, kind: str) -> np.ndarray:
    names = (
        (f"{prefix}_m", f"{prefix}_displacement_m")
        if kind == "displacement"
        else (f"{prefix}_acceleration_mps2",)
    )
    for n in names:
        if n in series.columns:
            return series[n].to_numpy()
    raise KeyError(f"the study's series lack {' or '.join(names)}: add it to [outputs] series")


def component_indicators(series: pd.DataFrame) -> dict[str, tuple[float, float]]:
    """Per component: (largest absolute vertical acceleration [m/s^2], accuracy deviation [-]) of
    one case's series (indexed by time, sampled at every step)."""
    t = np.asarray(series.index, dtype=float)
    steps = np.diff(t)
    dt = float(np.median(steps))
    if np.max(np.abs(steps - dt)) > 1e-6 * dt:
        raise ValueError("the series are not sampled uniformly: log every step")
    out = {}
    for name, prefixes in COMPONENTS.items():
        a = np.column_stack([_column(series, p, "acceleration") for p in prefixes])
        x = np.column_stack([_column(series, p, "displacement") for p in prefixes])
        out[name] = (float(np.max(np.abs(a[1:-1]))), accuracy_deviation(a, x, dt))
    return out


def step_table(out_dir: str | Path) -> pd.DataFrame:
    """One row per finished case and component: speed [km/h], time step [s], displacement
    step [m], peak acceleration [m/s^2], accuracy and stability deviations [-]."""
    table = load_table(out_dir, warn=False)
    done = table[table.status == "done"]
    rows = []
    for _, case in done.iterrows():
        speed = float(case[SPEED_KEY]) if SPEED_KEY in case else math.nan
        h = float(case[STEP_KEY])
        for comp, (peak, eta) in component_indicators(read_series(out_dir, case["key"])).items():
            rows.append({
                "speed_kmh": speed, "time_step_s": h, "displacement_step_m": h * speed / 3.6,
                "component": comp, "peak_mps2": peak, "accuracy_deviation": eta,
            })  # fmt: skip
    steps = pd.DataFrame(rows)
    if steps.empty:
        raise ValueError(f"{out_dir}: no finished case to evaluate")
    stab = np.full(len(steps), math.nan)
    for _, part in steps.groupby(["speed_kmh", "component"]):
        dx = part.displacement_step_m.to_numpy()
        ref = int(np.argmin(np.abs(np.log(dx / STABILITY_DISPLACEMENT_STEP_M))))
        if abs(math.log(dx[ref] / STABILITY_DISPLACEMENT_STEP_M)) < 1e-6:
            peaks = part.peak_mps2.to_numpy()
            stab[part.index] = stability_deviation(peaks, peaks[ref])
    steps["stability_deviation"] = stab
    return steps.sort_values(["component", "speed_kmh", "time_step_s"]).reset_index(drop=True)


def fit_table(steps: pd.DataFrame, paper: dict[str, tuple[float, float, float]] = TABLE_4):
    """Per component: eq 36 fitted to the accuracy deviation [%] against the step over all
    speeds, the step at which the fit reaches 20 %, and the paper's parameters and step."""
    rows = []
    for comp in COMPONENTS:
        part = steps[steps.component == comp]
        a, b, c = fit_deviation(part.time_step_s, 100.0 * part.accuracy_deviation)
        pa, pb, pc = paper[comp]
        rows.append({
            "component": comp, "a_pct": a, "b_per_s": b, "c_pct": c,
            "fit_limit_s": fitted_step_limit(a, b, c),
            "paper_a_pct": pa, "paper_b_per_s": pb, "paper_c_pct": pc,
            "paper_fit_limit_s": fitted_step_limit(pa, pb, pc),
        })  # fmt: skip
    return pd.DataFrame(rows)


def limits_table(steps: pd.DataFrame, limit: float = CRITERION) -> pd.DataFrame:
    """Per speed and component: the largest computed step [s] within ``limit`` for the
    accuracy and the stability deviation, beside the paper's Table 5."""
    rows = []
    for (speed, comp), part in steps.groupby(["speed_kmh", "component"], sort=False):
        rows.append({
            "speed_kmh": speed, "component": comp,
            "accuracy_limit_s": largest_step_within(part.time_step_s, part.accuracy_deviation,
                                                    limit),
            "stability_limit_s": largest_step_within(part.time_step_s,
                                                     part.stability_deviation, limit),
            "paper_accuracy_limit_s": TABLE_5_ACCURACY[comp],
            "paper_stability_limit_s": TABLE_5_STABILITY.get(comp, {}).get(speed, math.nan),
        })  # fmt: skip
    order = {c: i for i, c in enumerate(COMPONENTS)}
    out = pd.DataFrame(rows)
    return out.sort_values(["speed_kmh", "component"], key=lambda s: s.map(order) if
                           s.name == "component" else s).reset_index(drop=True)  # fmt: skip


def plot_steps(steps: pd.DataFrame, fits: pd.DataFrame, folder: str | Path) -> list[Path]:
    """Figures like seed 004's 9 and 10: per component (one panel each) the accuracy deviation
    [%] with the fit of eq 36, and the maximum acceleration [m/s^2], against the step [s]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for what, column, unit in (
        ("accuracy", "accuracy_deviation", "accuracy deviation [%]"),
        ("peak", "peak_mps2", "max. vertical acceleration [m/s^2]"),
    ):
        fig, axes = plt.subplots(2, 3, figsize=(11, 6.5), layout="constrained")
        for ax, comp in zip(axes.flat, COMPONENTS, strict=True):
            part = steps[steps.component == comp]
            for speed, p in part.groupby("speed_kmh"):
                y = 100.0 * p[column] if what == "accuracy" else p[column]
                ax.semilogx(p.time_step_s, y, "o", ms=4, label=f"{speed:g} km/h")
            if what == "accuracy":
                f = fits[fits.component == comp].iloc[0]
                t = np.geomspace(part.time_step_s.min(), part.time_step_s.max(), 200)
                ax.semilogx(t, f.a_pct * np.exp(f.b_per_s * t) + f.c_pct, "k-", lw=1,
                            label="eq 36 fit")  # fmt: skip
            ax.set_title(comp)
            ax.set_xlabel("time step [s]")
            ax.set_ylabel(unit)
            ax.grid(True, alpha=0.3)
        axes.flat[0].legend(fontsize="small")
        path = folder / f"seed004_{what}_vs_step.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path)
    return files


def main(argv: Sequence[str] | None = None) -> int:
    """Print the step, fit and limit tables of a finished seed 004 study folder."""
    p = argparse.ArgumentParser(prog="python -m studies.seed004_steps", description=__doc__)
    p.add_argument("dir", help="folder of a finished studies/seed004_steps_*.toml run")
    p.add_argument("--table", choices=("4", "6"), default="4", help="the paper's fit table")
    p.add_argument("--plot", action="store_true", help="figures in DIR/figures")
    args = p.parse_args(argv)
    try:
        read_manifest(args.dir)
        steps = step_table(args.dir)
        fits = fit_table(steps, TABLE_4 if args.table == "4" else TABLE_6)
    except (OSError, ValueError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    with pd.option_context("display.width", 160, "display.max_rows", 500,
                           "display.float_format", "{:.4g}".format):  # fmt: skip
        print(steps.to_string(index=False))
        print(f"\neq 36 fitted per component, beside the paper's Table {args.table}:")
        print(fits.to_string(index=False))
        print("\nlargest step within 20 %, beside the paper's Table 5:")
        print(limits_table(steps).to_string(index=False))
    if args.plot:
        for f in plot_steps(steps, fits, Path(args.dir) / "figures"):
            print(f"wrote {f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
