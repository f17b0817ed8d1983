"""Convergence studies of a coupled run: number of bridge modes and fixed time step.

Seed 003 section 3.1 checks that the bridge response converges as bridge modes are added
while the vehicle response hardly changes; the fixed-step explicit run must converge as the
step shrinks at the integrator's order. Both studies run :func:`vbi.simulate.simulate` once
per case and tabulate summary peaks:

- :func:`mode_count_study`: one row per mode count, each quantity's value and its relative
  change to the largest count;
- :func:`time_step_study`: one row per step, each quantity's value, its error against the
  finest step and the observed order of accuracy from three successive steps.

With ``out_csv`` each finished case is written to the file at once (a sweep that stops loses
no finished case) and a rerun skips the cases already in the file. A row is keyed by the
scenario hash of its resolved case (:func:`vbi.provenance.scenario_hash`: every key of the
scenario, the ``[simulation]`` overrides included, and the package version), so a row is
reused only for the very same computation (another duration, scenario or version runs again).
The file is rewritten atomically for each row (a temporary file renamed over it), and every
row carries a checksum: a row cut short or altered is detected, dropped and recomputed.

Command line::

    python -m studies.convergence modes vbi/examples/bogie3d_mixed_line.toml --out modes.csv
    python -m studies.convergence steps SCENARIO --duration 3 --out steps.csv
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import sys
import tempfile
import warnings
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vbi import simulate as _sim
from vbi.atomic_file import atomic_open
from vbi.config import ScenarioError
from vbi.provenance import scenario_hash
from vbi.scenario import Scenario, load_scenario
from vbi.validation import check_runnable

#: Default quantities: label -> summary keys tried in turn (the first one present is used).
#: The vehicle acceleration is the car-body floor acceleration of a train, else the bogie's.
QUANTITIES: dict[str, tuple[str, ...]] = {
    "bridge_midspan_min_displacement_m": ("bridge_midspan_min_displacement_m",),
    "bridge_midspan_max_abs_acceleration_lowpass_20Hz_mps2": (
        "bridge_midspan_max_abs_acceleration_lowpass_20Hz_mps2",
    ),
    "vehicle_max_abs_vertical_acceleration_mps2": (
        "car_body_floor_max_abs_vertical_acceleration_mps2",
        "bogie_max_abs_vertical_acceleration_mps2",
        "vehicle_bogie_z_acceleration_mps2:peak",
        "vehicle_max_abs_acceleration_mps2",
    ),
    "driving_tyre_max_radial_force_N": (
        "driving_tyre_max_radial_force_N",
        "contact_max_force_N",
    ),
}
DEFAULT_QUANTITIES = tuple(QUANTITIES)


def _as_scenario(scenario: Scenario | str | Path) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


def _extract(summary: dict[str, float], quantities: Sequence[str]) -> dict[str, float]:
    out = {}
    for q in quantities:
        keys = QUANTITIES.get(q, (q,))
        out[q] = next((float(summary[k]) for k in keys if k in summary), math.nan)
    return out


#: keyword arguments of :func:`vbi.simulate.simulate` that are ``[simulation]`` keys: they are
#: resolved into each case's scenario, so the case hash covers them
SIMULATION_KEYS = (
    "integrator",
    "time_step_s",
    "fixed_step",
    "accuracy",
    "output_rate_hz",
    "duration_s",
)
#: columns of a study CSV that are not quantities: the case's scenario hash and the checksum
HASH_COLUMN = "case_hash"
CHECK_COLUMN = "row_sha256"


class DamagedRowWarning(UserWarning):
    """A row of a study CSV is damaged (cut short, edited): it is dropped and its case rerun."""


def resolve_case(scenario: Scenario, **simulation: Any) -> Scenario:
    """``scenario`` with the ``[simulation]`` keys given (``None``: keep the scenario's)."""
    changes = {f"simulation.{k}": v for k, v in simulation.items() if v is not None}
    return scenario.replace(**changes) if changes else scenario


def _text(v: Any) -> str:
    if isinstance(v, float | np.floating):
        return repr(float(v))  # shortest text that reads back to the same float
    return " ".join(str(v).splitlines())  # one line per row


def row_checksum(row: dict[str, str]) -> str:
    """Checksum of a CSV row's text: SHA-256 of its non-empty cells (name and text), without
    the checksum cell. Empty cells are left out so a column added later keeps it valid."""
    cells = {k: v for k, v in row.items() if k != CHECK_COLUMN and v not in ("", None)}
    text = json.dumps(cells, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def read_rows(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """Columns and valid rows of a study CSV (cell text); damaged rows are left out with a
    :class:`DamagedRowWarning` (their cases run again).

    A row is valid when it has one cell per column and its :func:`row_checksum` matches: a
    row cut short by a killed run, or one glued to the next, is not.

    Raises
    ------
    ValueError
        The file has no ``case_hash`` / ``row_sha256`` columns (not a study CSV of this
        version: its rows cannot be matched to cases).
    """
    if not path.exists() or path.stat().st_size == 0:
        return [], []
    text = path.read_bytes().decode("utf-8", errors="replace")
    # rows end in "\n" (cells hold none, see _text); a last piece without one was cut short
    pieces = text.split("\n")
    lines = [p + "\n" for p in pieces[:-1]] + ([pieces[-1]] if pieces[-1] else [])
    try:
        header = next(csv.reader(lines[:1]))
    except (StopIteration, csv.Error):
        header = []
    if HASH_COLUMN not in header or CHECK_COLUMN not in header:
        raise ValueError(
            f"{path}: not a study CSV of this version (no {HASH_COLUMN!r} and {CHECK_COLUMN!r} "
            "columns), so its rows cannot be matched to cases: move it aside or choose another "
            "output file"
        )
    rows, damaged = [], []
    for number, line in enumerate(lines[1:], start=2):
        try:
            cells = next(csv.reader([line]), [])
        except csv.Error:
            cells = []
        row = dict(zip(header, cells, strict=False))
        if (
            len(cells) != len(header)
            or not line.endswith("\n")
            or row.get(CHECK_COLUMN) != row_checksum(row)
        ):
            damaged.append(number)
            continue
        rows.append(row)
    if damaged:
        warnings.warn(
            f"{path}: line(s) {', '.join(map(str, damaged))} damaged (cut short or altered): "
            "dropped, their cases run again",
            DamagedRowWarning,
            stacklevel=3,
        )
    return header, rows


def check_writable(path: Path) -> None:
    """A :class:`ScenarioError` unless the study CSV ``path`` can be written: not a folder, its
    folder creatable and writable (checked before any case runs)."""
    if path.is_dir():
        raise ScenarioError(f"--out {path}: is a folder; give the path of a CSV file")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path.parent):
            pass
    except OSError as exc:
        raise ScenarioError(f"--out {path}: cannot be written ({exc.strerror})") from None


def write_rows(path: Path, columns: list[str], rows: list[dict[str, str]]) -> None:
    """Write the whole study CSV atomically: a temporary file beside it, synced, then renamed
    over it (a killed run leaves the previous file or the new one, never half a row):
    :func:`vbi.atomic_file.atomic_open`."""
    with atomic_open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)


def _sweep(
    key: str,
    values: Iterable[float],
    make: Callable[[float], Scenario],
    quantities: Sequence[str],
    out_csv: str | Path | None,
    scenario_name: str,
    simulate_kwargs: dict[str, Any],
) -> pd.DataFrame:
    """Run one case per value, reusing the rows of ``out_csv`` whose case hash (the
    :func:`vbi.provenance.scenario_hash` of the resolved case) matches; rows of the
    quantities."""
    path = Path(out_csv) if out_csv is not None else None
    if path is not None:
        check_writable(path)
    columns, stored = read_rows(path) if path is not None else ([], [])
    cases = [(v, make(v)) for v in values]
    for v, case in cases:  # every case can run, before the first one does
        try:
            check_runnable(case)
        except ScenarioError as exc:
            raise ScenarioError(f"{key} = {v}: {exc}") from None
    rows = []
    for v, case in cases:
        digest = scenario_hash(case)
        prev = next((r for r in reversed(stored) if r[HASH_COLUMN] == digest), None)
        if prev is not None and all(prev.get(q, "") != "" for q in quantities):
            rows.append({key: v, **{q: float(prev[q]) for q in quantities}})
            continue
        result = _sim.simulate(scenario=case, **simulate_kwargs)
        row = {
            "scenario": scenario_name,
            key: v,
            **_extract(result.summary, quantities),
            "wall_time_s": float(result.stats.get("wall_time_s", math.nan)),
        }
        if path is not None:
            cells = {**(prev or {}), **{k: _text(x) for k, x in row.items()}}
            cells[HASH_COLUMN] = digest
            cells.pop(CHECK_COLUMN, None)
            cells[CHECK_COLUMN] = row_checksum(cells)
            body = [c for c in columns if c != CHECK_COLUMN]
            columns = [*body, *(c for c in cells if c not in body and c != CHECK_COLUMN)]
            columns.append(CHECK_COLUMN)
            stored = [r for r in stored if r[HASH_COLUMN] != digest] + [cells]
            write_rows(path, columns, stored)
        rows.append(row)
    return pd.DataFrame(rows)


def _split_kwargs(simulate_kwargs: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(``[simulation]`` keys, other keyword arguments of simulate)."""
    sim = {k: simulate_kwargs.pop(k) for k in SIMULATION_KEYS if k in simulate_kwargs}
    return sim, simulate_kwargs


def mode_count_study(
    scenario: Scenario | str | Path,
    n_modes: Sequence[int] = (5, 10, 20, 40, 65, 80),
    quantities: Sequence[str] = DEFAULT_QUANTITIES,
    *,
    duration_s: float | None = None,
    out_csv: str | Path | None = None,
    **simulate_kwargs,
) -> pd.DataFrame:
    """Peaks against the number of bridge modes kept.

    Parameters
    ----------
    scenario : Scenario or path
        The case; ``bridge.n_modes`` is overridden per row.
    n_modes : sequence of int
        Mode counts, one run each.
    quantities : sequence of str
        Labels of :data:`QUANTITIES` or any :attr:`Result.summary` keys.
    duration_s : float, optional
        Duration override.
    out_csv : path, optional
        Write each finished case here; cases already in the file (same case hash) are not
        rerun.
    **simulate_kwargs
        Passed to :func:`vbi.simulate.simulate` (``integrator``, ``time_step_s``...).

    Returns
    -------
    pandas.DataFrame
        Index ``n_modes``; per quantity ``<q>`` and ``<q>:rel_change`` =
        ``|q(n) - q(n_max)| / |q(n_max)|`` (relative change to the largest count).
    """
    sc = _as_scenario(scenario)
    counts = sorted(int(n) for n in n_modes)
    sim, rest = _split_kwargs(dict(simulate_kwargs, duration_s=duration_s))

    def make(n):
        return resolve_case(sc.replace(**{"bridge.n_modes": int(n)}), **sim)

    table = _sweep("n_modes", counts, make, quantities, out_csv, sc.name, rest)
    return mode_convergence(table, quantities, key="n_modes")


def mode_convergence(
    table: pd.DataFrame, quantities: Sequence[str], *, key: str = "bridge.n_modes"
) -> pd.DataFrame:
    """The mode-count table of :func:`mode_count_study` from any table with one row per mode
    count: a sweep engine study of ``bridge.n_modes`` (``studies/modes_bogie3d.toml``, its
    ``results.parquet``) or the rows of this module.

    Returns
    -------
    pandas.DataFrame
        Index ``n_modes`` (ascending); per quantity ``<q>`` and ``<q>:rel_change`` (to the
        largest count).
    """
    table = table.set_index(key)[list(quantities)].sort_index()
    table.index = table.index.astype(int).rename("n_modes")
    ref = table.iloc[-1]
    for q in quantities:
        table[f"{q}:rel_change"] = (table[q] - ref[q]).abs() / abs(ref[q])
    return table


def observed_orders(steps: Sequence[float], values: Sequence[float]) -> np.ndarray:
    """Observed order from three successive steps ``h0 > h1 > h2`` (any constant ratio r):
    ``p = log(|Q0 - Q1| / |Q1 - Q2|) / log(h0 / h1)``, placed at the finest of the three;
    NaN for the first two."""
    h, q = np.asarray(steps, float), np.asarray(values, float)
    p = np.full(h.size, np.nan)
    for i in range(2, h.size):
        d0, d1 = abs(q[i - 2] - q[i - 1]), abs(q[i - 1] - q[i])
        if d0 > 0 and d1 > 0:
            p[i] = math.log(d0 / d1) / math.log(h[i - 2] / h[i - 1])
    return p


def time_step_study(
    scenario: Scenario | str | Path,
    steps: Sequence[float] = (4e-3, 2e-3, 1e-3, 5e-4),
    quantities: Sequence[str] = DEFAULT_QUANTITIES,
    *,
    integrator: str | None = None,
    duration_s: float | None = None,
    out_csv: str | Path | None = None,
    **simulate_kwargs,
) -> pd.DataFrame:
    """Peaks of the fixed-step run against the time step.

    Parameters
    ----------
    scenario : Scenario or path
        The case; run with ``fixed_step = True`` and ``time_step_s`` per row.
    steps : sequence of float
        Time steps [s]; output sample times should be multiples of every step (the default
        250 Hz output and halvings of 4 ms are), so all runs are compared at the same instants.
    integrator : str, optional
        Override of ``simulation.integrator`` (the examples use ``runge_kutta3``).

    Returns
    -------
    pandas.DataFrame
        Index ``time_step_s`` (coarse to fine); per quantity ``<q>``, ``<q>:error`` =
        ``|q(h) - q(h_min)|`` and ``<q>:order`` (:func:`observed_orders`, from successive
        differences, so it does not rely on the finest run being exact).
    """
    sc = _as_scenario(scenario)
    hs = sorted((float(h) for h in steps), reverse=True)
    sim, rest = _split_kwargs(dict(simulate_kwargs, integrator=integrator, duration_s=duration_s))

    def make(h):
        return resolve_case(sc, **{**sim, "time_step_s": h, "fixed_step": True})

    table = _sweep("time_step_s", hs, make, quantities, out_csv, sc.name, rest)
    return step_convergence(table, quantities, key="time_step_s")


def step_convergence(
    table: pd.DataFrame, quantities: Sequence[str], *, key: str = "simulation.time_step_s"
) -> pd.DataFrame:
    """The time-step table of :func:`time_step_study` from any table with one row per fixed
    step: a sweep engine study of ``simulation.time_step_s`` (``studies/steps_bogie3d.toml``)
    or the rows of this module.

    Returns
    -------
    pandas.DataFrame
        Index ``time_step_s`` (coarse to fine); per quantity ``<q>``, ``<q>:error`` against
        the finest step and ``<q>:order`` (:func:`observed_orders`).
    """
    table = table.set_index(key)[list(quantities)].sort_index(ascending=False)
    table.index = table.index.astype(float).rename("time_step_s")
    ref = table.iloc[-1]
    for q in quantities:
        table[f"{q}:error"] = (table[q] - ref[q]).abs()
        table[f"{q}:order"] = observed_orders(table.index, table[q])
    return table


def _values(text: str, convert: Callable[[str], Any], what: str) -> list:
    try:
        return [convert(v) for v in text.split(",")]
    except ValueError:
        raise ScenarioError(
            f"--values {text!r}: expected comma-separated {what}, e.g. "
            + ("--values 10,20,40" if convert is int else "--values 4e-3,2e-3,1e-3")
        ) from None


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m studies.convergence modes|steps SCENARIO [--out CSV]``; returns the exit
    code. Bad input is one line on standard error naming the file, key or option (exit 2),
    checked for every case before the first one runs; no traceback."""
    ap = argparse.ArgumentParser(prog="python -m studies.convergence", description=__doc__)
    ap.add_argument("study", choices=("modes", "steps"))
    ap.add_argument("scenario", help="scenario TOML file")
    ap.add_argument("--out", help="CSV to append each finished case to (resumes)")
    ap.add_argument("--duration", type=float, help="duration override [s]")
    ap.add_argument("--values", help="comma-separated mode counts or time steps")
    args = ap.parse_args(argv)
    try:
        kw = dict(duration_s=args.duration, out_csv=args.out)
        if args.study == "modes":
            if args.values:
                kw["n_modes"] = _values(args.values, int, "mode counts (integers)")
            table = mode_count_study(args.scenario, **kw)
        else:
            if args.values:
                kw["steps"] = _values(args.values, float, "time steps [s]")
            table = time_step_study(args.scenario, **kw)
    except (ValueError, OSError, _sim.SimulationDiverged, _sim.StaticEquilibriumError) as exc:
        bad_input = isinstance(exc, ValueError | OSError)  # else the computation failed
        where = f"{exc.filename}: " if isinstance(exc, OSError) and exc.filename else ""
        text = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        print(f"{ap.prog}: error: {where}{text}", file=sys.stderr)
        return 2 if bad_input else 1
    with pd.option_context("display.width", 200, "display.max_columns", None):
        print(table.T.to_string(float_format=lambda x: f"{x:.6g}"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
