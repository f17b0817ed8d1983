"""Simulating a dataset's passages: the declared scenario with each passage's overrides and a
candidate effect's keys, in parallel worker processes, each simulation cached by its scenario.

Each worker process builds its own Diagrams (pydrake objects are not shared between
processes); a case is keyed by :func:`vbi.provenance.scenario_hash` of its resolved scenario,
so a candidate evaluated twice (screening, fit, held-out test) is simulated once.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

import pandas as pd
from threadpoolctl import threadpool_limits

from vbi.config import ScenarioError
from vbi.loop.dataset import Dataset
from vbi.overrides import apply_overrides
from vbi.provenance import scenario_hash
from vbi.scenario import Scenario
from vbi.sensor_effects import SensorsConfig, apply_sensor_effects
from vbi.simulate import simulate
from vbi.validation import check_runnable
from vbi.worker_threads import process_pool

#: simulations per worker process before the pool is replaced by fresh processes: pydrake
#: keeps every Python LeafSystem alive after its Diagram is gone (RobotLocomotion/drake#22515),
#: and with it the bridge's modal model, some 3-70 MB per run of a span line; a loop of a
#: thousand runs grew a worker to 10 GB
RECYCLE_SIMULATIONS = 20


class PassageSimulationError(RuntimeError):
    """A passage's simulation failed (diverged, no equilibrium, bad key): names the passage."""


@dataclass(frozen=True)
class Job:
    """One simulation: passage ``index`` with extra scenario ``overrides`` (dotted keys)."""

    index: int
    overrides: tuple[tuple[str, object], ...] = ()


def _simulate_columns(scenario: Scenario, columns: tuple[str, ...]) -> pd.DataFrame:
    result = simulate(scenario=scenario)
    missing = [c for c in columns if c not in result.data.columns]
    if missing:
        raise PassageSimulationError(
            f"the model has no column {missing[0]!r}; it logs e.g. "
            + ", ".join(list(result.data.columns)[:12])
        )
    return result.data[list(columns)].copy()


class PassageSimulator:
    """Simulate passages of ``dataset`` on ``scenario`` plus overrides.

    Parameters
    ----------
    scenario : Scenario
        The declared model (each passage's ``set`` overrides are applied on top of it).
    dataset : Dataset
        The passages and the model columns to keep.
    workers : int
        Worker processes (1: in this process).
    columns : sequence of str, optional
        Model columns to keep (default: the channels' model columns).
    """

    def __init__(
        self,
        scenario: Scenario,
        dataset: Dataset,
        *,
        workers: int = 1,
        columns: Sequence[str] | None = None,
    ) -> None:
        self.scenario = scenario
        self.dataset = dataset
        self.workers = max(1, int(workers))
        self.columns = tuple(columns or dict.fromkeys(dataset.model_columns.values()))
        self.simulations = 0
        #: scenario overrides of the effects accepted so far, per passage
        self.accepted: list[dict] = [{} for _ in dataset.passages]
        self._cache: dict[str, pd.DataFrame] = {}
        self._pool: ProcessPoolExecutor | None = None
        self._pool_runs = 0  # simulations the current pool has run

    def scenario_for(self, job: Job) -> Scenario:
        """The resolved scenario of ``job``: the passage's overrides, the accepted effects'
        overrides of that passage, then the job's."""
        passage = self.dataset.passages[job.index]
        merged = {**passage.overrides, **self.accepted[job.index], **dict(job.overrides)}
        return apply_overrides(self.scenario, merged) if merged else self.scenario

    def check(self) -> None:
        """Check every passage's scenario as a run would (:func:`vbi.validation.check_runnable`)
        before any is simulated.

        Raises
        ------
        ScenarioError
            Naming the passage file and what is wrong.
        """
        for index, passage in enumerate(self.dataset.passages):
            try:
                check_runnable(self.scenario_for(Job(index)))
            except ScenarioError as exc:
                raise ScenarioError(f"passage {passage.file}: {exc}") from None

    def accept(self, per_passage: list[dict]) -> None:
        """Add an effect's overrides (one dict per passage) to the model."""
        self.accepted = [{**a, **b} for a, b in zip(self.accepted, per_passage, strict=True)]

    def run(self, jobs: Sequence[Job]) -> list[pd.DataFrame]:
        """Simulate ``jobs`` (cached ones are not run again); their model columns, in order.

        A job's ``[sensors]`` gain and delay act on the logged table only: the run without them
        is simulated (or taken from the cache) and :func:`vbi.sensor_effects.apply_sensor_effects`
        applied to it, as :func:`vbi.simulate.run` does.

        Raises
        ------
        PassageSimulationError
            A simulation failed: the message names the passage file and the error.
        """
        full = [self.scenario_for(j) for j in jobs]
        plain = [dataclasses.replace(s, sensors=SensorsConfig()) for s in full]
        data = self._run(jobs, plain)
        return [
            d if s.sensors == SensorsConfig() else apply_sensor_effects(d, s.sensors)
            for d, s in zip(data, full, strict=True)
        ]

    def _run(self, jobs: Sequence[Job], scenarios: Sequence[Scenario]) -> list[pd.DataFrame]:
        keys = [scenario_hash(s) for s in scenarios]
        todo = {k: (j, s) for k, j, s in zip(keys, jobs, scenarios, strict=True)}
        todo = {k: v for k, v in todo.items() if k not in self._cache}
        if todo:
            items = list(todo.items())
            if self.workers > 1 and len(items) > 1:
                if self._pool_runs >= RECYCLE_SIMULATIONS * self.workers:
                    self.close()  # fresh workers (forked from this process: instant)
                outcomes = self._in_pool(items)
            else:
                # one BLAS thread, as in the workers (vbi.worker_threads): beside other
                # processes OpenBLAS's spinning threads wait on each other (Lerelva's span
                # line, a 480-DOF eigen-problem: 11.5 s with two threads at a load of 7, 0.19 s
                # with one)
                with threadpool_limits(limits=1):
                    outcomes = [
                        self._outcome(lambda s=s: _simulate_columns(s, self.columns), j)
                        for _, (j, s) in items
                    ]
            for (key, _), data in zip(items, outcomes, strict=True):
                self._cache[key] = data
            self.simulations += len(items)
        return [self._cache[k] for k in keys]

    def _in_pool(self, items: list) -> list[pd.DataFrame]:
        """Simulate ``items`` (key, (job, scenario)) in the worker processes; a pool broken by
        a worker's death (killed for memory, say) is replaced and the batch run once more."""
        for attempt in (1, 2):
            pool = self._executor()
            self._pool_runs += len(items)
            futures = [pool.submit(_simulate_columns, s, self.columns) for _, (_, s) in items]
            try:
                return [
                    self._outcome(f.result, j)
                    for f, (_, (j, _)) in zip(futures, items, strict=True)
                ]
            except BrokenProcessPool:
                self._pool = None  # its processes are gone: no shutdown
                self._pool_runs = 0
                if attempt == 2:
                    raise PassageSimulationError(
                        "the worker processes died twice on the same batch (out of memory?): "
                        "run with fewer workers"
                    ) from None
        raise AssertionError("unreachable")

    def _outcome(self, get: Callable[[], pd.DataFrame], job: Job) -> pd.DataFrame:
        try:
            return get()
        except BrokenProcessPool:
            raise
        except Exception as exc:  # noqa: BLE001 - named and re-raised for the report
            file = self.dataset.passages[job.index].file
            extra = dict(job.overrides)
            raise PassageSimulationError(
                f"passage {file}{' with ' + str(extra) if extra else ''}: {exc}"
            ) from None

    def _executor(self) -> ProcessPoolExecutor:
        if self._pool is None:
            # fork where the platform has it: the workers start at once, need no import guard
            # in the user's script, and build their own Diagrams (nothing of pydrake is shared)
            methods = multiprocessing.get_all_start_methods()
            ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
            self._pool = process_pool(self.workers, ctx)
        return self._pool

    def close(self) -> None:
        """Stop the worker processes."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
            self._pool_runs = 0
