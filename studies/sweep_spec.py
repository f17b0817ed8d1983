"""The study file of a sweep: a base scenario, the parameters to vary and the outputs to keep.

A study file is TOML::

    name = "speed_sweep"
    scenario = "moving_force"      # a scenario file (relative to this file) or a bundled example
    design = "grid"                # grid | zip | random | lhs

    [set]                          # fixed overrides of every case, as `vbi run --set` names them
    "bridge.n_modes" = 10

    [parameters]                   # the keys varied, as `--set` names them
    "vehicle.speed_kmh" = [36.0, 72.0, 108.0]       # grid / zip: the values
    "bridge.damping_ratio" = [0.0, 0.02]

    [outputs]
    summary = ["bridge_midspan_min_displacement_m"] # Result.summary keys (units in the names)
    series = ["bridge_span1_midspan_displacement_m"] # optional: time series kept per case

A parameter without a dot is a *study variable*: not a scenario key itself, it is put into
the ``[set]`` values that name it as ``"${name}"`` (anywhere inside lists and tables), so one
number can drive a whole table, e.g. a curve radius into every segment of the alignment::

    [set]
    "track.segments" = [{type = "straight", length_m = 10.0},
                        {type = "arc", length_m = 40.0, radius_m = "${radius_m}"}]
    [parameters]
    radius_m = [100.0, 170.0]

For ``design = "random"`` or ``"lhs"`` each parameter is a range ``{low = 30.0, high = 120.0}``
(``integer = true`` rounds the samples) and the file gives ``samples`` (number of cases) and
``seed``. ``grid`` takes every combination (the first parameter varies slowest), ``zip`` the
i-th value of every list. Keys may be quoted (``"vehicle.speed_kmh" = ...``) or written as
TOML tables (``[parameters.vehicle]`` ``speed_kmh = ...``): both name the same key.

:func:`load_study` checks the file as a scenario is checked: every problem is a
:class:`~vbi.config.ScenarioError` naming the file, the key, the value and what is allowed.
Whether every case can run is checked by :func:`studies.sweep_cases.resolve_cases`, before the
first simulation.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vbi.config import ScenarioError
from vbi.overrides import apply_overrides
from vbi.scenario import Scenario, load_scenario

#: bundled example scenarios (``scenario = "moving_force"``)
EXAMPLES_DIR = Path(__file__).resolve().parents[1] / "vbi" / "examples"
DESIGNS = ("grid", "zip", "random", "lhs")
#: keys of a study file
STUDY_KEYS = ("name", "description", "scenario", "design", "samples", "seed", "set", "parameters",
              "outputs")  # fmt: skip
RANGE_KEYS = ("low", "high", "integer")
OUTPUT_KEYS = ("summary", "series")


@dataclass(frozen=True)
class Parameter:
    """One swept scenario key.

    Attributes
    ----------
    key : str
        The dotted scenario key (as ``vbi run --set`` names it), e.g. ``vehicle.speed_kmh``.
    values : tuple, optional
        The values (``grid`` / ``zip``).
    low, high : float, optional
        The range (``random`` / ``lhs``), in the key's units.
    integer : bool
        Round the sampled values to integers (``random`` / ``lhs``).
    """

    key: str
    values: tuple[Any, ...] = ()
    low: float | None = None
    high: float | None = None
    integer: bool = False


@dataclass(frozen=True)
class Study:
    """A parsed and checked study file (see the module docstring).

    Attributes
    ----------
    name : str
        The study's name (default: the file's stem).
    scenario : Scenario
        The base scenario with the ``[set]`` overrides applied.
    scenario_path : Path
        The base scenario's file.
    fixed : dict
        The ``[set]`` overrides without a study variable (applied to :attr:`scenario`).
    templated : dict
        The ``[set]`` overrides that name a study variable (``"${name}"``), applied per case.
    design : str
        One of ``DESIGNS``.
    parameters : tuple of Parameter
        The swept keys, in the file's order.
    summary : tuple of str
        :attr:`vbi.results.Result.summary` keys kept per case.
    series : tuple of str
        Time-series columns kept per case (may be empty).
    samples, seed : int, optional
        Number of cases and random seed (``random`` / ``lhs``).
    source : Path, optional
        The study file.
    """

    name: str
    scenario: Scenario
    scenario_path: Path
    fixed: dict[str, Any]
    design: str
    parameters: tuple[Parameter, ...]
    summary: tuple[str, ...]
    series: tuple[str, ...] = ()
    samples: int | None = None
    seed: int | None = None
    description: str = ""
    source: Path | None = None
    templated: dict[str, Any] = field(default_factory=dict)

    @property
    def keys(self) -> tuple[str, ...]:
        """The swept keys, in order."""
        return tuple(p.key for p in self.parameters)


def _where(source: Path | str | None) -> str:
    return f"study file {str(source)!r}: " if source else "study: "


def flatten(table: dict[str, Any], prefix: str = "", *, stop=lambda v: False) -> dict[str, Any]:
    """``{"vehicle": {"speed_kmh": 1}}`` -> ``{"vehicle.speed_kmh": 1}``; a sub-table for which
    ``stop`` is true is kept as a value (a range ``{low, high}``)."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict) and v and not stop(v):
            out.update(flatten(v, f"{name}.", stop=stop))
        else:
            out[name] = v
    return out


_VARIABLE = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}")


def variables_in(value: Any) -> set[str]:
    """The study variables a ``[set]`` value names (``"${name}"`` in any string inside it)."""
    if isinstance(value, str):
        return set(_VARIABLE.findall(value))
    if isinstance(value, dict):
        return set().union(*(variables_in(v) for v in value.values())) if value else set()
    if isinstance(value, list | tuple):
        return set().union(*(variables_in(v) for v in value)) if value else set()
    return set()


def substitute(value: Any, variables: dict[str, Any]) -> Any:
    """``value`` with each ``"${name}"`` replaced by ``variables[name]``: a string that is only
    the reference takes the variable's value (a number stays a number), a longer string gets
    its text."""
    if isinstance(value, str):
        m = _VARIABLE.fullmatch(value)
        if m:
            return variables[m.group(1)]
        return _VARIABLE.sub(lambda g: str(variables[g.group(1)]), value)
    if isinstance(value, dict):
        return {k: substitute(v, variables) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [substitute(v, variables) for v in value]
    return value


def _is_range(v: dict[str, Any]) -> bool:
    return "low" in v or "high" in v


def _resolve_path(name: str, base: Path) -> Path:
    p = Path(name)
    if not p.is_absolute():
        p = base / p
    if p.exists():
        return p
    bundled = EXAMPLES_DIR / (name if name.endswith(".toml") else f"{name}.toml")
    if bundled.exists():
        return bundled
    raise ScenarioError(
        f"scenario = {name!r}: no such file (looked in {str(base)!r}) and no bundled example "
        "has that name (`vbi examples` lists them)"
    )


def _number(where: str, key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ScenarioError(f"{where}{key} = {v!r}: must be a finite number")
    return float(v)


def _parameter(where: str, key: str, spec: Any, design: str) -> Parameter:
    name = f"parameters.{key!r}"
    if design in ("grid", "zip"):
        if isinstance(spec, dict):
            raise ScenarioError(
                f"{where}{name} = {spec!r}: design {design!r} takes a list of values, e.g. "
                f"{key!r} = [36.0, 72.0]; a range {{low, high}} is for design 'random' or 'lhs'"
            )
        if not isinstance(spec, list):
            raise ScenarioError(
                f"{where}{name} = {spec!r}: must be a list of values, e.g. {key!r} = [36.0, 72.0]"
            )
        if not spec:
            raise ScenarioError(f"{where}{name} = []: empty list; give at least one value")
        return Parameter(key, values=tuple(spec))
    if not isinstance(spec, dict):
        raise ScenarioError(
            f"{where}{name} = {spec!r}: design {design!r} takes a range, e.g. "
            f"{key!r} = {{low = 30.0, high = 120.0}}"
        )
    unknown = sorted(set(spec) - set(RANGE_KEYS))
    if unknown:
        raise ScenarioError(
            f"{where}{name}.{unknown[0]}: unknown key of a range; allowed {', '.join(RANGE_KEYS)}"
        )
    for k in ("low", "high"):
        if k not in spec:
            raise ScenarioError(f"{where}{name}: the range has no {k!r}; give low and high")
    low = _number(where, f"{name}.low", spec["low"])
    high = _number(where, f"{name}.high", spec["high"])
    if not low < high:
        raise ScenarioError(f"{where}{name}: low = {low:g} must be below high = {high:g}")
    integer = spec.get("integer", False)
    if not isinstance(integer, bool):
        raise ScenarioError(f"{where}{name}.integer = {integer!r}: must be true or false")
    return Parameter(key, low=low, high=high, integer=integer)


def _strings(where: str, key: str, v: Any, *, required: bool) -> tuple[str, ...]:
    if v is None and not required:
        return ()
    if not isinstance(v, list) or not all(isinstance(s, str) and s for s in v):
        raise ScenarioError(f"{where}{key} = {v!r}: must be a list of non-empty strings")
    if required and not v:
        raise ScenarioError(f"{where}{key} = []: empty list; name at least one summary key")
    if len(set(v)) != len(v):
        raise ScenarioError(f"{where}{key} = {v!r}: a name is repeated")
    return tuple(v)


def study_from_dict(
    data: dict[str, Any], *, base_dir: Path | str = ".", source: Path | str | None = None
) -> Study:
    """Build and check a :class:`Study` from a parsed study file.

    Raises
    ------
    ScenarioError
        An unknown or missing key, a value of the wrong type, an empty list, zip lists of
        unequal length, a range with ``low >= high``, a swept key that is not a scenario key,
        or a ``[set]`` override the scenario rejects.
    """
    where = _where(source)
    base_dir = Path(base_dir)
    unknown = sorted(set(data) - set(STUDY_KEYS))
    if unknown:
        raise ScenarioError(f"{where}{unknown[0]}: unknown key; allowed {', '.join(STUDY_KEYS)}")
    for k in ("name", "description"):
        if k in data and not isinstance(data[k], str):
            raise ScenarioError(f"{where}{k} = {data[k]!r}: must be a string")
    if "scenario" not in data:
        raise ScenarioError(
            f"{where}no 'scenario': name the base scenario, a file or a bundled example "
            '(scenario = "moving_force")'
        )
    if not isinstance(data["scenario"], str):
        raise ScenarioError(f"{where}scenario = {data['scenario']!r}: must be a string (a path)")
    try:
        path = _resolve_path(data["scenario"], base_dir)
    except ScenarioError as exc:
        raise ScenarioError(f"{where}{exc}") from None
    base = load_scenario(path)
    design = data.get("design", "grid")
    if design not in DESIGNS:
        raise ScenarioError(f"{where}design = {design!r}: allowed {', '.join(DESIGNS)}")
    samples = seed = None
    if design in ("random", "lhs"):
        for k in ("samples", "seed"):
            if k not in data:
                raise ScenarioError(f"{where}design {design!r} needs {k!r} (an integer)")
        samples, seed = data["samples"], data["seed"]
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ScenarioError(f"{where}samples = {samples!r}: must be an integer >= 1")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ScenarioError(f"{where}seed = {seed!r}: must be an integer >= 0")
    else:
        for k in ("samples", "seed"):
            if k in data:
                raise ScenarioError(
                    f"{where}{k} = {data[k]!r}: only for design 'random' or 'lhs' (design is "
                    f"{design!r})"
                )
    fixed_raw = data.get("set", {})
    if not isinstance(fixed_raw, dict):
        raise ScenarioError(f"{where}set = {fixed_raw!r}: must be a table of KEY = VALUE")
    every = flatten(fixed_raw)
    templated = {k: v for k, v in every.items() if variables_in(v)}
    fixed = {k: v for k, v in every.items() if k not in templated}
    try:
        scenario = apply_overrides(base, fixed)
    except ScenarioError as exc:
        raise ScenarioError(f"{where}[set]: {exc}") from None
    params_raw = data.get("parameters")
    if not isinstance(params_raw, dict) or not params_raw:
        raise ScenarioError(
            f"{where}no [parameters]: give at least one key to vary, e.g. "
            '[parameters] "vehicle.speed_kmh" = [36.0, 72.0]'
        )
    flat = flatten(params_raw, stop=_is_range)
    parameters = tuple(_parameter(where, k, v, design) for k, v in flat.items())
    names = {p.key for p in parameters if "." not in p.key}
    referenced = set().union(*(variables_in(v) for v in templated.values())) if templated else set()
    if referenced - names:
        missing = sorted(referenced - names)[0]
        raise ScenarioError(
            f"{where}[set] names the study variable ${{{missing}}}, which is not in "
            f"[parameters]; give its values there ({missing} = [...])"
        )
    if names - referenced:
        unused = sorted(names - referenced)[0]
        raise ScenarioError(
            f"{where}parameters.{unused}: neither a scenario key (TABLE.KEY, e.g. "
            f'vehicle.speed_kmh) nor a study variable named in [set] as "${{{unused}}}"'
        )
    for p in parameters:
        if p.key in fixed or p.key in templated:
            raise ScenarioError(f"{where}{p.key!r} is both in [set] and in [parameters]: keep one")
        if p.key in names:
            continue
        probe = p.values[0] if p.values else (int(p.low) if p.integer else p.low)
        try:
            apply_overrides(scenario, {p.key: probe})
        except ScenarioError as exc:
            if "unknown" in str(exc):  # the key itself; a bad value is found per case
                raise ScenarioError(f"{where}parameters: {exc}") from None
    if design == "zip":
        lengths = {p.key: len(p.values) for p in parameters}
        if len(set(lengths.values())) > 1:
            listed = ", ".join(f"{k} ({n})" for k, n in lengths.items())
            raise ScenarioError(f"{where}design 'zip' needs lists of equal length; got {listed}")
    outputs = data.get("outputs")
    if not isinstance(outputs, dict):
        raise ScenarioError(
            f"{where}no [outputs]: give summary = [...] (Result.summary keys, e.g. "
            '"bridge_midspan_min_displacement_m")'
        )
    unknown = sorted(set(outputs) - set(OUTPUT_KEYS))
    if unknown:
        raise ScenarioError(
            f"{where}outputs.{unknown[0]}: unknown key; allowed {', '.join(OUTPUT_KEYS)}"
        )
    summary = _strings(where, "outputs.summary", outputs.get("summary"), required=True)
    series = _strings(where, "outputs.series", outputs.get("series"), required=False)
    clash = sorted(set(summary) & {p.key for p in parameters})
    if clash:
        raise ScenarioError(f"{where}outputs.summary: {clash[0]!r} is also a swept parameter")
    name = data.get("name") or (Path(source).stem if source else "study")
    return Study(
        name=name,
        scenario=scenario,
        scenario_path=path,
        fixed=fixed,
        design=design,
        parameters=parameters,
        summary=summary,
        series=series,
        samples=samples,
        seed=seed,
        description=data.get("description", ""),
        source=Path(source) if source else None,
        templated=templated,
    )


def load_study(path: str | Path) -> Study:
    """Read and check a study file (see the module docstring).

    Raises
    ------
    ScenarioError
        The file is missing, not TOML, or any key is wrong (:func:`study_from_dict`).
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(
            f"study file {str(path)!r}: " + ("is a folder" if path.is_dir() else "does not exist")
        )
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ScenarioError(f"study file {str(path)!r}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"study file {str(path)!r}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise ScenarioError(f"study file {str(path)!r}: {exc.strerror}") from None
    return study_from_dict(data, base_dir=path.parent, source=path)
