"""Run a study: its cases in this process, in local worker processes, or on a Dask cluster.

:func:`run_study` resolves and checks every case first (
:func:`studies.sweep_cases.resolve_cases`: a bad value stops the study before the first
simulation), reuses every case already in the folder (:func:`studies.sweep_store.read_case`, by
scenario hash), records the cases that cannot run (:func:`vbi.validation.check_runnable`) as failed
without simulating, and computes the others with :func:`compute_case`:

- ``serial`` (default): one after another in this process;
- ``processes``: a :class:`concurrent.futures.ProcessPoolExecutor` of ``workers`` processes
  started by ``forkserver`` (or ``spawn``), never ``fork``: each worker imports Drake itself
  and builds its own Diagram (pydrake systems are not shared across processes);
- ``dask``: a :class:`dask.distributed.Client` on a ``LocalCluster(processes=True)`` of
  ``workers`` single-threaded workers, or on the scheduler at ``scheduler`` (a cluster whose
  workers have ``vbi`` installed and the scenario's files at the same paths).

Every back-end runs the same function on the same scenario, so the tables are identical. The
main process writes each case as it arrives (its own file, atomically), so a study killed at
any moment loses only the cases being computed; a rerun recomputes nothing finished. A case
that fails (diverges, raises anything) is stored with its error type and message and the
others go on; a rerun retries failed cases only with ``retry_failed``.
"""

from __future__ import annotations

import multiprocessing
import os
import tempfile
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import as_completed
from pathlib import Path
from typing import Any, TextIO

import pandas as pd

from studies.sweep_cases import Case, resolve_cases
from studies.sweep_progress import StudyProgress
from studies.sweep_spec import Study
from studies.sweep_store import cases_dir, make_record, read_case, write_case
from studies.sweep_table import build_table, write_manifest, write_parquet
from vbi import simulate as _sim
from vbi.config import ScenarioError
from vbi.scenario import Scenario
from vbi.worker_threads import process_pool

BACKENDS = ("serial", "processes", "dask")
RESULTS_FILE = "results.parquet"

#: what :func:`compute_case` returns: (record, series or None, missing summary keys,
#: missing series columns, available summary keys, available series columns)
Outcome = tuple[dict[str, Any], pd.DataFrame | None, list[str], list[str], list[str], list[str]]


def compute_case(
    scenario: Scenario,
    key: str,
    values: dict[str, Any],
    summary: Sequence[str] = (),
    series: Sequence[str] = (),
) -> Outcome:
    """Simulate one case; never raises for a failure of the case itself.

    Returns
    -------
    tuple
        The case record (:func:`studies.sweep_store.make_record`, ``failed`` with the error
        type and message if :func:`vbi.simulate.simulate` raised), the chosen series columns
        (a DataFrame indexed by ``time_s``, or ``None``), the requested summary keys and
        series columns the result lacks, and the names it has (for the error message).
    """
    t0 = time.perf_counter()
    try:
        result = _sim.simulate(scenario=scenario)
    except Exception as exc:  # noqa: BLE001 - a failed case is recorded, the others go on
        kind = type(exc).__name__
        text = str(exc) or "".join(traceback.format_exception_only(exc)).strip()
        rec = make_record(key, "failed", values, error_type=kind, error=text,
                          wall_time_s=time.perf_counter() - t0)  # fmt: skip
        return rec, None, [], [], [], []
    named = {k: float(v) for k, v in result.summary.items()}
    missing = [q for q in summary if q not in named]
    cols = list(result.data.columns)
    missing_series = [c for c in series if c not in cols]
    data = result.data[[c for c in series if c in cols]] if series else None
    rec = make_record(key, "done", values, summary=named, wall_time_s=time.perf_counter() - t0)
    return rec, data, missing, missing_series, sorted(named), cols


def _serial(jobs: Sequence[Case], summary, series) -> Iterator[Outcome]:
    for c in jobs:
        yield compute_case(c.scenario, c.key, c.values, summary, series)


def _context():
    """``forkserver`` with this module preloaded (Drake and the package imported once, in the
    server, and each worker forked from it before it builds anything), else ``spawn``."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload([__name__])
    return ctx


def _processes(jobs: Sequence[Case], summary, series, workers: int) -> Iterator[Outcome]:
    # fresh workers every 50 cases: pydrake keeps each case's Python systems alive
    ex = process_pool(workers, _context(), max_tasks_per_child=50)
    finished = False
    try:
        futures = [ex.submit(compute_case, c.scenario, c.key, c.values, summary, series)
                   for c in jobs]  # fmt: skip
        for f in as_completed(futures):
            yield f.result()
        finished = True
    finally:
        # interrupted: the queued cases are cancelled and the study returns at once (a
        # running case ends in its worker and is lost: it is not on disk)
        ex.shutdown(wait=finished, cancel_futures=True)


def _dask(
    jobs: Sequence[Case], summary, series, workers: int, scheduler: str | None
) -> Iterator[Outcome]:
    import dask
    from dask.distributed import Client, LocalCluster
    from dask.distributed import as_completed as dask_completed

    cluster = None
    if scheduler is None:
        # the workers' statistical profiler samples the running case's stack every 10 ms
        # (deep, through the Diagram's Python systems): about 10 % more CPU time per case
        # (measured), and nobody reads it here
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = [
            client.submit(compute_case, c.scenario, c.key, c.values, summary, series, pure=False)
            for c in jobs
        ]
        try:
            for f in dask_completed(futures):
                yield f.result()
        finally:
            client.cancel(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def check_folder(out_dir: Path) -> None:
    """A :class:`ScenarioError` unless ``out_dir`` is new, empty or a study folder and
    ``out_dir/cases`` can be created and written (checked before any case runs)."""
    if out_dir.exists() and not out_dir.is_dir():
        raise ScenarioError(f"--out {str(out_dir)!r}: is a file; give a folder")
    if out_dir.is_dir() and not (out_dir / "study.json").exists() and any(out_dir.iterdir()):
        raise ScenarioError(
            f"--out {str(out_dir)!r}: holds other files and is not a study folder (no "
            "study.json): give a new or empty folder, or the folder of an earlier study run"
        )
    try:
        cases_dir(out_dir).mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=cases_dir(out_dir)):
            pass
    except OSError as exc:
        raise ScenarioError(
            f"--out {str(out_dir)!r}: cannot be written ({exc.strerror or exc})"
        ) from None


def _check_outputs(study: Study, outcome: Outcome) -> None:
    rec, _, missing, missing_series, names, cols = outcome
    if rec["status"] != "done":
        return
    if missing:
        some = ", ".join(n for n in names if ":" not in n) or ", ".join(names[:20])
        raise ScenarioError(
            f"study {study.name!r}: outputs.summary {missing[0]!r} is not a summary key of "
            f"this scenario; its named summary keys are {some} (and '<column>:max', ':min', "
            "':peak', ':rms' of every time-series column)"
        )
    if missing_series:
        raise ScenarioError(
            f"study {study.name!r}: outputs.series {missing_series[0]!r} is not a time-series "
            f"column of this scenario; its columns are {', '.join(cols)}"
        )


def run_study(
    study: Study,
    out_dir: str | Path,
    *,
    backend: str = "serial",
    workers: int = 2,
    scheduler: str | None = None,
    retry_failed: bool = False,
    quiet: bool = False,
    stream: TextIO | None = None,
    on_case: Callable[[dict[str, Any]], None] | None = None,
) -> pd.DataFrame:
    """Run every case of ``study`` not yet in ``out_dir`` and return the study's table.

    Parameters
    ----------
    study : Study
        From :func:`studies.sweep_spec.load_study`.
    out_dir : path
        The study folder: ``cases/`` (one file per case), ``study.json``, ``results.parquet``.
    backend : {"serial", "processes", "dask"}
        Where the cases run (see the module docstring).
    workers : int
        Worker processes (``processes``, and ``dask`` without ``scheduler``).
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); implies ``backend = "dask"``.
    retry_failed : bool
        Compute again the cases stored as failed (else they are reused as they are).
    quiet : bool
        No progress on ``stream`` (standard error).
    on_case : callable, optional
        Called with each newly written case record (after it is on disk).

    Returns
    -------
    pandas.DataFrame
        :func:`studies.sweep_table.build_table`, also written to ``DIR/results.parquet``.

    Raises
    ------
    ScenarioError
        A bad option, an unwritable folder, a case value the scenario rejects (before any
        simulation), or an output the scenario does not have (after the first case).
    """
    if scheduler is not None:
        backend = "dask"
    if backend not in BACKENDS:
        raise ScenarioError(f"backend = {backend!r}: allowed {', '.join(BACKENDS)}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ScenarioError(f"--workers {workers!r}: must be an integer >= 1")
    out = Path(out_dir)
    cases = resolve_cases(study)  # every case checked before the first simulation
    check_folder(out)
    entries = [{"index": c.index, "values": c.values, "key": c.key} for c in cases]
    write_manifest(
        out, name=study.name, design=study.design, keys=study.keys, summary=study.summary,
        series=study.series, cases=entries, source=str(study.source or ""),
        scenario=str(study.scenario_path),
    )  # fmt: skip
    records: dict[str, dict[str, Any] | None] = {}
    todo: list[Case] = []
    queued: set[str] = set()
    reused = invalid = 0
    for c in cases:
        if c.key in records or c.key in queued:
            continue  # two cases resolving to one scenario are computed once
        rec = read_case(out, c.key, study.series)
        if rec is not None and (rec["status"] == "done" or not retry_failed):
            records[c.key] = rec
            reused += 1
        elif c.invalid:
            bad = make_record(
                c.key, "failed", c.values, error_type="ScenarioError", error=c.invalid
            )
            records[c.key] = write_case(out, bad)
            invalid += 1
            if on_case is not None:
                on_case(records[c.key])
        else:
            todo.append(c)
            queued.add(c.key)
    unique = len(records) + len(todo)
    progress = StudyProgress(study.name, unique, reused=reused, stream=stream, quiet=quiet)
    progress.failed = invalid  # recorded without a simulation
    if backend == "serial" or not todo:
        outcomes = _serial(todo, study.summary, study.series)
    elif backend == "processes":
        outcomes = _processes(todo, study.summary, study.series, workers)
    else:
        outcomes = _dask(todo, study.summary, study.series, workers, scheduler)
    try:
        for outcome in outcomes:
            rec = write_case(out, outcome[0], outcome[1])  # kept even if an output is wrong
            _check_outputs(study, outcome)
            records[rec["key"]] = rec
            progress.case(rec["status"])
            if on_case is not None:
                on_case(rec)
    finally:
        close = getattr(outcomes, "close", None)
        if close is not None:
            close()  # stops the workers of a study that is interrupted
        progress.close()
    table = build_table(study.keys, study.summary, entries, records)
    write_parquet(table, out / RESULTS_FILE)
    return table


def default_workers() -> int:
    """The cores this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)
