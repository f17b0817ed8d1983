"""Seed 004's time-step study per component, from a finished study folder.

The studies ``studies/seed004_steps_*.toml`` run seed 004's vehicle-track-bridge scenario by
Newmark over the displacement steps of its Table 3 (each step logged): one CRH3 car
(``_speed``, ``_short_wave``, ``_long_wave``) or the paper's four-car train (``_train``: every
group in one study, with the exponential RK4 and Drake's RK3 beside Newmark). This module
reads their stored series and computes, per case and component (car body, bogie, wheelset,
rail, track slab, bridge; a train's components over all its cars), the maximum vertical
acceleration, the calculation-accuracy deviation (sec. 3.4.1) and the calculation-stability
deviation against the 1/1000 m step of the same group (integrator, irregularity, speed; sec.
3.4.2) with :mod:`vbi.seed004_indicators`; then the fit of eq 36 per component beside the
paper's Table 4 (or 6) and the largest step within 20 % beside Table 5 (or 7).

Command line::

    vbi study run studies/seed004_steps_speed.toml --out DIR
    python -m studies.seed004_steps DIR [--table 4|6] [--plot]

``vbi study plot DIR`` draws the same figures for a seed 004 study (:func:`plot_steps`).

References
----------
.. [1] Seed 004, sec. 3.4 and 5, eq 36, Tables 3-7, Figures 9-12.
"""

from __future__ import annotations

import argparse
import math
import re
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
#: ``<prefix>_displacement_m``, acceleration ``<prefix>_acceleration_mps2``; a train's
#: vehicle columns carry the car (``vehicle_car2_body_z_m``): all its cars are taken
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
#: seed 004 Table 7 (300 km/h): limits of accuracy and stability [s] per irregularity (the
#: short-wave and medium-long-wave states; the stability limit of the car body is "-")
TABLE_7_ACCURACY = {
    "sato_short_wave": {"car body": 5.9e-3, "bogie": 1.5e-3, "wheelset": 2.4e-4, "rail": 2.4e-4,
                        "track slab": 2.4e-4, "bridge": 4.0e-4},
    "german_low_interference": TABLE_5_ACCURACY,
}  # fmt: skip
TABLE_7_STABILITY = {
    "sato_short_wave": {"bogie": 3.0e-4, "wheelset": 6.0e-5, "rail": 3.0e-5,
                        "track slab": 2.4e-4, "bridge": 1.5e-4},
    "german_low_interference": {"bogie": 2.0e-3, "wheelset": 2.0e-3, "rail": 1.5e-3,
                                "track slab": 3.0e-4, "bridge": 1.0e-3},
}  # fmt: skip
SPEED_KEY = "vehicle.speed_kmh"
STEP_KEY = "simulation.time_step_s"
INTEGRATOR_KEY = "simulation.integrator"
#: the study files' integrator where it is not swept (their ``[set]``)
DEFAULT_INTEGRATOR = "newmark"
#: a case's group: the time steps of one group form one curve (one stability reference)
GROUP = ["integrator", "irregularity", "speed_kmh"]
#: the stability reference of a group without its own 1/1000 m case: this integrator's at
#: 1/1000 m on the same irregularity and speed (it takes the track's modes exactly: its rail
#: peak at 2.4e-4 s is 3.5 % from its 1/1000 m run's)
FALLBACK_REFERENCE = "exponential_rk4"


def _columns(series: pd.DataFrame, prefix: str, kind: str) -> list[np.ndarray]:
    """The columns of ``prefix`` (of every car of a train: ``vehicle_<car>_...``)."""
    suffixes = ("_m", "_displacement_m") if kind == "displacement" else ("_acceleration_mps2",)
    head, _, body = prefix.partition("_")
    for suffix in suffixes:
        found = [series[n].to_numpy() for n in series.columns
                 if n == prefix + suffix or (head == "vehicle" and re.fullmatch(
                     rf"vehicle_car\d+_{re.escape(body + suffix)}", n))]  # fmt: skip
        if found:
            return found
    names = " or ".join(prefix + x for x in suffixes)
    raise KeyError(f"the study's series lack {names}: add it to [outputs] series")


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
        a = np.column_stack([c for p in prefixes for c in _columns(series, p, "acceleration")])
        x = np.column_stack([c for p in prefixes for c in _columns(series, p, "displacement")])
        out[name] = (float(np.max(np.abs(a[1:-1]))), accuracy_deviation(a, x, dt))
    return out


def irregularity_label(case: pd.Series) -> str:
    """``"none"`` for a smooth rail (no ``irregularity.kind = "psd"`` swept, or its
    ``irregularity.scale`` 0), else the swept ``irregularity.psd``; ``"fixed"`` where the
    study file sets the irregularity for every case (its name says which)."""
    if "irregularity.scale" in case and float(case["irregularity.scale"]) == 0.0:
        return "none"
    if "irregularity.psd" not in case:
        return "fixed"
    return str(case["irregularity.psd"])


def step_table(out_dir: str | Path) -> pd.DataFrame:
    """One row per finished case and component: integrator, irregularity
    (:func:`irregularity_label`), speed [km/h], time step [s], displacement step [m], peak
    acceleration [m/s^2], accuracy and stability deviations [-] (the stability against the
    1/1000 m case of the same integrator, irregularity and speed, else the
    :data:`FALLBACK_REFERENCE`'s; NaN without one) and the stability reference's integrator."""
    table = load_table(out_dir, warn=False)
    done = table[table.status == "done"]
    rows = []
    for _, case in done.iterrows():
        speed = float(case[SPEED_KEY]) if SPEED_KEY in case else math.nan
        h = float(case[STEP_KEY])
        integrator = str(case[INTEGRATOR_KEY]) if INTEGRATOR_KEY in case else DEFAULT_INTEGRATOR
        irregularity = irregularity_label(case)
        for comp, (peak, eta) in component_indicators(read_series(out_dir, case["key"])).items():
            rows.append({
                "integrator": integrator, "irregularity": irregularity,
                "speed_kmh": speed, "time_step_s": h, "displacement_step_m": h * speed / 3.6,
                "component": comp, "peak_mps2": peak, "accuracy_deviation": eta,
            })  # fmt: skip
    steps = pd.DataFrame(rows)
    if steps.empty:
        raise ValueError(f"{out_dir}: no finished case to evaluate")
    stab = np.full(len(steps), math.nan)
    source = np.full(len(steps), "", dtype=object)
    at_ref = np.abs(np.log(steps.displacement_step_m / STABILITY_DISPLACEMENT_STEP_M)) < 1e-6
    for (_, irr, speed, comp), part in steps.groupby([*GROUP, "component"]):
        ref = part[at_ref[part.index]]
        if ref.empty:  # none of its own (radau3's costs 25 000 steps): the exponential RK4's
            same = (steps.irregularity == irr) & (steps.speed_kmh == speed)
            ref = steps[at_ref & same & (steps.component == comp)
                        & (steps.integrator == FALLBACK_REFERENCE)]  # fmt: skip
        if not ref.empty:
            stab[part.index] = stability_deviation(part.peak_mps2.to_numpy(),
                                                   float(ref.peak_mps2.iloc[0]))  # fmt: skip
            source[part.index] = ref.integrator.iloc[0]
    steps["stability_deviation"] = stab
    steps["stability_reference"] = source
    return steps.sort_values([*GROUP, "component", "time_step_s"]).reset_index(drop=True)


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


def paper_limits(irregularity: str, speed: float, comp: str) -> tuple[float, float]:
    """The paper's (accuracy, stability) limits [s] of Newmark for a component: Table 7 for
    the irregularities at 300 km/h, Table 5 otherwise (NaN where it gives none)."""
    if irregularity in TABLE_7_ACCURACY:
        return (TABLE_7_ACCURACY[irregularity][comp],
                TABLE_7_STABILITY[irregularity].get(comp, math.nan))  # fmt: skip
    return TABLE_5_ACCURACY[comp], TABLE_5_STABILITY.get(comp, {}).get(speed, math.nan)


def limits_table(steps: pd.DataFrame, limit: float = CRITERION) -> pd.DataFrame:
    """Per group (integrator, irregularity, speed) and component: the largest computed step
    [s] within ``limit`` for the accuracy and the stability deviation, beside the paper's
    Newmark limits (:func:`paper_limits`: Table 5 or 7)."""
    rows = []
    for (integ, irr, speed, comp), part in steps.groupby([*GROUP, "component"], sort=False):
        paper = paper_limits(irr, speed, comp)
        rows.append({
            "integrator": integ, "irregularity": irr, "speed_kmh": speed, "component": comp,
            "accuracy_limit_s": largest_step_within(part.time_step_s, part.accuracy_deviation,
                                                    limit),
            "stability_limit_s": largest_step_within(part.time_step_s,
                                                     part.stability_deviation, limit),
            "paper_accuracy_limit_s": paper[0], "paper_stability_limit_s": paper[1],
        })  # fmt: skip
    order = {c: i for i, c in enumerate(COMPONENTS)}
    out = pd.DataFrame(rows)
    return out.sort_values([*GROUP, "component"], key=lambda s: s.map(order) if
                           s.name == "component" else s).reset_index(drop=True)  # fmt: skip


def fit_groups(steps: pd.DataFrame, table: str | None = None) -> pd.DataFrame:
    """:func:`fit_table` per integrator and irregularity (over its speeds), beside Table 6 for
    the short-wave irregularity and Table 4 otherwise (sec. 5.2.1: the medium-long-wave fits
    are "consistent with" the smooth ones), or beside ``table`` ("4" or "6") for all."""
    parts = []
    for (integ, irr), part in steps.groupby(["integrator", "irregularity"], sort=False):
        if part.time_step_s.nunique() < 3:
            continue  # eq 36 needs three steps
        paper = {"4": TABLE_4, "6": TABLE_6}.get(
            table or "", TABLE_6 if irr == "sato_short_wave" else TABLE_4
        )
        fits = fit_table(part, paper)
        fits.insert(0, "irregularity", irr)
        fits.insert(0, "integrator", integ)
        parts.append(fits)
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def integrator_table(limits: pd.DataFrame) -> pd.DataFrame:
    """Per component, the largest step within 20 % [s] of every integrator (accuracy and
    stability, one column each) on the smooth rail at 300 km/h (or the study's one case),
    beside the paper's Newmark limits (Table 5): issue 23 item 7."""
    sub = limits[limits.irregularity.isin(["none", "fixed"])]
    if 300.0 in set(sub.speed_kmh):
        sub = sub[sub.speed_kmh == 300.0]
    wide = sub.pivot_table(
        index="component", columns="integrator", values=["accuracy_limit_s",
                                                         "stability_limit_s"], sort=False,
    )  # fmt: skip
    wide.columns = [f"{integ} {what.split('_')[0]} [s]" for what, integ in wide.columns]
    paper = sub.drop_duplicates("component").set_index("component")
    wide["paper accuracy [s]"] = paper.paper_accuracy_limit_s
    wide["paper stability [s]"] = paper.paper_stability_limit_s
    return wide.reindex([c for c in COMPONENTS if c in wide.index])


def _group_label(row: pd.Series, varying: list[str]) -> str:
    parts = [f"{row[k]:g} km/h" if k == "speed_kmh" else str(row[k]) for k in varying]
    return ", ".join(parts) or "study"


#: the deviation panels' scale ends here [%] (beyond: a run that diverged)
CLIP_PERCENT = 150.0


def plot_steps(steps: pd.DataFrame, fits: pd.DataFrame, folder: str | Path) -> list[Path]:
    """Figures like seed 004's 9-13: per component (one panel each) the accuracy deviation
    [%] with the fit of eq 36, the stability deviation [%], and the maximum acceleration
    [m/s^2], against the step [s]; one curve per group (integrator, irregularity, speed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    varying = [k for k in GROUP if steps[k].nunique() > 1]
    files = []
    for what, column, unit in (
        ("accuracy", "accuracy_deviation", "accuracy deviation [%]"),
        ("stability", "stability_deviation", "stability deviation [%]"),
        ("peak", "peak_mps2", "max. vertical acceleration [m/s^2]"),
    ):
        fig, axes = plt.subplots(2, 3, figsize=(12, 7), layout="constrained")
        for ax, comp in zip(axes.flat, COMPONENTS, strict=True):
            part = steps[steps.component == comp]
            for _, p in part.groupby(GROUP, sort=False):
                y = p[column] if what == "peak" else 100.0 * p[column]
                ax.semilogx(p.time_step_s, y, "o-", ms=4, lw=0.8,
                            label=_group_label(p.iloc[0], varying))  # fmt: skip
            if what == "accuracy" and not fits.empty:
                t = np.geomspace(part.time_step_s.min(), part.time_step_s.max(), 200)
                for _, f in fits[fits.component == comp].iterrows():
                    name = "eq 36 fit" if "integrator" not in f else (
                        f"eq 36 fit, {f.integrator}, {f.irregularity}")  # fmt: skip
                    ax.semilogx(t, f.a_pct * np.exp(f.b_per_s * t) + f.c_pct, "--", lw=1,
                                label=name)  # fmt: skip
            title = comp
            if what != "peak":
                ax.axhline(100.0 * CRITERION, color="k", lw=0.6)
                if what == "stability":
                    ax.axhline(-100.0 * CRITERION, color="k", lw=0.6)
                values = 100.0 * part[column].to_numpy(dtype=float)
                if np.nanmax(np.abs(values), initial=0.0) > CLIP_PERCENT:
                    # a diverged run (the exponential RK4's explicit contact) off the scale
                    low = max(np.nanmin(values), -CLIP_PERCENT)
                    ax.set_ylim(low - 5.0, min(np.nanmax(values), CLIP_PERCENT) + 5.0)
                    title += f" (clipped at {CLIP_PERCENT:g} %)"
            ax.set_title(title)
            ax.set_xlabel("time step [s]")
            ax.set_ylabel(unit)
            ax.grid(True, alpha=0.3)
        axes.flat[0].legend(fontsize="x-small")
        path = folder / f"seed004_{what}_vs_step.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path)
    return files


def plot_folder(out_dir: str | Path) -> list[Path]:
    """The figures of :func:`plot_steps` for a finished seed 004 study folder, in
    ``DIR/figures`` (``vbi study plot`` calls this for a study named ``seed004_steps*``)."""
    steps = step_table(out_dir)
    return plot_steps(steps, fit_groups(steps), Path(out_dir) / "figures")


def main(argv: Sequence[str] | None = None) -> int:
    """Print the step, fit and limit tables of a finished seed 004 study folder."""
    p = argparse.ArgumentParser(prog="python -m studies.seed004_steps", description=__doc__)
    p.add_argument("dir", help="folder of a finished studies/seed004_steps_*.toml run")
    p.add_argument(
        "--table", choices=("4", "6"), default=None,
        help="the paper's fit table (default: 6 for the short wave, else 4)",
    )  # fmt: skip
    p.add_argument("--plot", action="store_true", help="figures in DIR/figures")
    args = p.parse_args(argv)
    try:
        read_manifest(args.dir)
        steps = step_table(args.dir)
        fits = fit_groups(steps, args.table)
    except (OSError, ValueError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    limits = limits_table(steps)
    with pd.option_context("display.width", 200, "display.max_rows", 1000,
                           "display.max_columns", None,
                           "display.float_format", "{:.4g}".format):  # fmt: skip
        print(steps.to_string(index=False))
        print("\neq 36 fitted per component, beside the paper's Table 4 (6 for the short wave):")
        print(fits.to_string(index=False))
        print("\nlargest step within 20 %, beside the paper's Table 5 (7 for the irregularities):")
        print(limits.to_string(index=False))
        if limits.integrator.nunique() > 1:
            print("\nper integrator, the largest step within 20 % (smooth rail, 300 km/h):")
            print(integrator_table(limits).to_string())
    if args.plot:
        for f in plot_steps(steps, fits, Path(args.dir) / "figures"):
            print(f"wrote {f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
