"""The cases of a study: parameter values by design, each resolved into a checked scenario.

- ``grid``: every combination of the value lists (the first parameter varies slowest);
- ``zip``: the i-th value of every list;
- ``random``: ``samples`` independent uniform draws in each range
  (:func:`numpy.random.default_rng` with the study's seed);
- ``lhs``: a Latin hypercube of ``samples`` points (:class:`scipy.stats.qmc.LatinHypercube`
  with the study's seed; McKay, Beckman & Conover 1979): each range cut into ``samples``
  equal strata, one sample in each.

:func:`resolve_cases` applies each case's values to the base scenario (the study's
``[set]`` already in it) and runs :func:`vbi.validation.check_runnable` on it, for every case
before the first simulation; the study variables (``"${name}"`` in ``[set]``) are put in
first. A value the scenario rejects (unknown key, wrong type, out of
range) stops the study with a :class:`~vbi.config.ScenarioError` naming the case; a case that
is valid but cannot run (:func:`check_runnable`: e.g. a time step too coarse for its modes) is
kept with its error, to be recorded as failed without simulating.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.stats import qmc

from studies.sweep_spec import Study, substitute
from vbi.config import ScenarioError
from vbi.overrides import apply_overrides
from vbi.provenance import scenario_hash
from vbi.scenario import Scenario
from vbi.validation import check_runnable


@dataclass(frozen=True)
class Case:
    """One case of a study.

    Attributes
    ----------
    index : int
        Position in the study (0-based).
    values : dict
        The swept keys' values.
    scenario : Scenario
        The resolved scenario.
    key : str
        :func:`vbi.provenance.scenario_hash` of :attr:`scenario` (package version included).
    invalid : str
        The :func:`check_runnable` error if the case cannot run, else ``""``.
    """

    index: int
    values: dict[str, Any]
    scenario: Scenario
    key: str
    invalid: str = ""


def _python(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v


def case_values(study: Study) -> list[dict[str, Any]]:
    """The swept keys' values of every case, in order (see the module docstring)."""
    params = study.parameters
    keys = [p.key for p in params]
    if study.design == "grid":
        return [dict(zip(keys, combo, strict=True)) for combo in
                itertools.product(*(p.values for p in params))]  # fmt: skip
    if study.design == "zip":
        return [dict(zip(keys, combo, strict=True)) for combo in
                zip(*(p.values for p in params), strict=True)]  # fmt: skip
    n = int(study.samples)
    if study.design == "random":
        unit = np.random.default_rng(study.seed).random((n, len(params)))
    else:
        unit = qmc.LatinHypercube(d=len(params), rng=np.random.default_rng(study.seed)).random(n)
    low = np.array([p.low for p in params])
    high = np.array([p.high for p in params])
    x = low + unit * (high - low)
    out = []
    for row in x:
        out.append({
            p.key: int(round(v)) if p.integer else float(v)
            for p, v in zip(params, row, strict=True)
        })  # fmt: skip
    return out


def resolve_cases(study: Study) -> list[Case]:
    """Every case's scenario, key and runnability, before any simulation.

    Raises
    ------
    ScenarioError
        A case's value is rejected by the scenario (names the case and its values).
    """
    cases = []
    for i, values in enumerate(case_values(study)):
        values = {k: _python(v) for k, v in values.items()}
        label = ", ".join(f"{k} = {v!r}" for k, v in values.items())
        variables = {k: v for k, v in values.items() if "." not in k}
        changes = {k: substitute(v, variables) for k, v in study.templated.items()}
        changes.update({k: v for k, v in values.items() if k not in variables})
        try:
            scenario = apply_overrides(study.scenario, changes)
        except ScenarioError as exc:
            raise ScenarioError(f"study {study.name!r}, case {i} ({label}): {exc}") from None
        invalid = ""
        try:
            check_runnable(scenario)
        except ScenarioError as exc:
            invalid = str(exc)
        cases.append(Case(i, values, scenario, scenario_hash(scenario), invalid))
    return cases
