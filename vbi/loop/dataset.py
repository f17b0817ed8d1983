"""Read and validate a measured-data dataset folder (the loop's dataset contract, issue 15).

A dataset is a folder::

    DATASET/
      dataset.toml     [dataset] name, scenario, noise_record, time_shift_max_s; [[passage]]
                       file, set; [[channel]] name, model, noise_rms, lowpass_hz,
                       gain_tolerance
      scenario.toml    the declared model (an ordinary vbi scenario; not read here)
      *.csv            one file per passage: a column time_s, then one column per channel

:func:`load_dataset` checks everything that needs no model: the files exist, ``dataset.toml``
is UTF-8 TOML with only the contract's keys, every channel has a column in every passage file,
every value is a finite number, time strictly increases, and each passage has enough samples.
Every mistake raises :class:`DatasetError` naming the file, the line (or row and column) and
what was expected. :func:`check_against_model` makes the checks that need the built model (the
``model`` columns exist in its output, each passage covers its run), still before any long
simulation. :func:`write_dataset` writes a dataset in the same format (synthetic datasets).

The compared band and the noise (:mod:`vbi.loop.band`): ``[[channel]] lowpass_hz`` (a
zero-phase low-pass applied to measured and model alike, below every passage's Nyquist
frequency); ``[dataset] noise_record = "quiet.csv"`` (a record without a train, same columns
and format as a passage file) from which each channel's noise level is taken, the standard
deviation of the record after the channel's low-pass. Where both a record and ``noise_rms``
are given, the record wins (it is measured through the same filter as the compared signals);
``noise_rms`` alone is taken as the noise in the compared band, not rescaled.

``[dataset] time_shift_max_s``: the bound of each passage's arrival-time shift, which the loop
then fits first (:mod:`vbi.loop.registration`; records cut by hand: :data:`DEFAULT_TIME_SHIFT_MAX_S`
is the usual bound); it must be shorter than every record. Not declared, the records are on
the model's clock and nothing is registered: a shift registered against a model that lacks an
effect is biased by it and moves that effect's phase (the catalogue's out-of-round wheel:
phases 0.75 to 0.84 rad against 0.70 with a default bound of 0.5 s).

Lines are counted from 1 as an editor shows them; in a passage file the header is line 1 and
the first data row is line 2.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vbi.checked_csv import decode_utf8, read_csv, suggest
from vbi.loop.band import GRID_JITTER, noise_levels, uniform_rate

__all__ = [
    "DATASET_FILE",
    "DEFAULT_TIME_SHIFT_MAX_S",
    "MIN_SAMPLES",
    "TIME_COLUMN",
    "Channel",
    "Dataset",
    "DatasetError",
    "Passage",
    "check_against_model",
    "load_dataset",
    "write_dataset",
]

DATASET_FILE = "dataset.toml"
TIME_COLUMN = "time_s"
MIN_SAMPLES = 16
"""Default least number of samples of a passage (Welch spectra need several segments)."""
DEFAULT_TIME_SHIFT_MAX_S = 0.5
"""Usual bound of the arrival-time shift of hand-cut windows [s] (+-0.1 s is typical)."""

_TOP_KEYS = ("dataset", "passage", "channel")
_DATASET_KEYS = ("name", "scenario", "description", "noise_record", "time_shift_max_s")
_PASSAGE_KEYS = ("file", "set")
_CHANNEL_KEYS = ("name", "model", "noise_rms", "lowpass_hz", "gain_tolerance")


class DatasetError(ValueError):
    """A dataset folder breaks the contract: the message names the file, line or column."""


@dataclass(frozen=True)
class Channel:
    """One measured channel.

    Attributes
    ----------
    name : str
        Column in the passage files.
    model : str
        Column of the model's ``Result.data`` it is compared with.
    noise_rms : float or None
        Sensor noise standard deviation, in the channel's unit (None: not declared).
    lowpass_hz : float or None
        Cutoff of the zero-phase low-pass applied to measured and model before any residual
        [Hz] (None: the full band; :mod:`vbi.loop.band`).
    gain_tolerance : float or None
        How far the sensor's calibration may be off, as a relative gain error (0.05: the gain
        lies in [0.95, 1.05]); bounds the loop's sensor-gain effect on this channel (None:
        the default of its kind, :data:`vbi.loop.effects.GAIN_TOLERANCE`).
    """

    name: str
    model: str
    noise_rms: float | None = None
    lowpass_hz: float | None = None
    gain_tolerance: float | None = None


@dataclass(frozen=True, eq=False)
class Passage:
    """One recorded passage.

    Attributes
    ----------
    file : str
        The file name as written in ``dataset.toml`` (relative to the dataset folder); the key
        of the passage in :func:`check_against_model`'s ``run_durations``.
    overrides : dict
        Scenario overrides of this passage, flat ``{"table.key": value}`` as ``vbi run --set``.
    data : pandas.DataFrame
        The channels (columns, in the dataset's channel order) indexed by ``time_s`` [s]
        (float64, finite, strictly increasing).
    path : pathlib.Path
        Absolute path of the file.
    """

    file: str
    overrides: dict[str, Any]
    data: pd.DataFrame
    path: Path

    @property
    def name(self) -> str:
        """The file's stem (``pass_13mps``), a label for reports."""
        return Path(self.file).stem

    @property
    def time_s(self) -> np.ndarray:
        """Sample times [s]."""
        return self.data.index.to_numpy(dtype=float)

    @property
    def sample_rate_hz(self) -> float:
        """``1 / median(dt)`` [Hz]."""
        return float(1.0 / np.median(np.diff(self.time_s)))


@dataclass(frozen=True, eq=False)
class Dataset:
    """A validated dataset (see :func:`load_dataset`).

    Attributes
    ----------
    name : str
        ``[dataset] name``.
    root : pathlib.Path
        The dataset folder (absolute).
    scenario : pathlib.Path
        Absolute path of the declared scenario (exists; not loaded here).
    passages : list of Passage
        In the order of ``dataset.toml``.
    channels : list of Channel
        In the order of ``dataset.toml``; names are unique.
    description : str
        Optional ``[dataset] description``.
    noise_record : pathlib.Path or None
        ``[dataset] noise_record``: a quiet record (absolute path).
    record_noise : dict
        ``{channel: std of the noise record after the channel's low-pass}`` (empty without a
        record).
    time_shift_max_s : float or None
        ``[dataset] time_shift_max_s`` as declared (None: the default, :attr:`shift_bound_s`).
    """

    name: str
    root: Path
    scenario: Path
    passages: list[Passage]
    channels: list[Channel]
    description: str = ""
    noise_record: Path | None = None
    record_noise: dict[str, float] = field(default_factory=dict)
    time_shift_max_s: float | None = None

    @property
    def channel_names(self) -> list[str]:
        """Channel names, in order."""
        return [c.name for c in self.channels]

    @property
    def model_columns(self) -> dict[str, str]:
        """``{channel name: model column}``."""
        return {c.name: c.model for c in self.channels}

    @property
    def noise_rms(self) -> dict[str, float]:
        """``{channel name: noise standard deviation}`` in the compared band: from the noise
        record where the dataset names one (it wins over ``noise_rms``), else the declared
        ``noise_rms`` (0.0 where not declared)."""
        return {c.name: self.record_noise.get(c.name, c.noise_rms or 0.0) for c in self.channels}

    @property
    def lowpass_hz(self) -> dict[str, float | None]:
        """``{channel name: low-pass cutoff [Hz] or None}``."""
        return {c.name: c.lowpass_hz for c in self.channels}

    @property
    def shift_bound_s(self) -> float:
        """Bound of the arrival-time shift [s]: ``time_shift_max_s`` as declared, else 0 (the
        records are on the model's clock: nothing is registered)."""
        return self.time_shift_max_s if self.time_shift_max_s is not None else 0.0

    def channel(self, name: str) -> Channel:
        """The channel called ``name`` (KeyError listing the names otherwise)."""
        for c in self.channels:
            if c.name == name:
                return c
        raise KeyError(f"no channel {name!r}; channels: {', '.join(self.channel_names)}")

    def passage(self, file: str) -> Passage:
        """The passage of file ``file`` (as written in dataset.toml) or of stem ``file``."""
        for p in self.passages:
            if file in (p.file, p.name):
                return p
        raise KeyError(f"no passage {file!r}; passages: {', '.join(p.file for p in self.passages)}")


# ------------------------------------------------------------------ locating lines in TOML
class _Locator:
    """Line numbers of tables and keys in a TOML text (for messages; best effort)."""

    def __init__(self, text: str) -> None:
        self.lines = text.splitlines()
        self.beside: set[str] = set()  # [dataset] keys given beside the file
        self.headers: list[tuple[int, str, bool]] = []  # (line, table name, array of tables)
        pattern = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\"' -]+?)\s*\]\]?\s*(#.*)?$")
        for i, line in enumerate(self.lines, start=1):
            m = pattern.match(line)
            if m:
                self.headers.append((i, m.group(2).strip().strip("\"'"), m.group(1) == "[["))

    def table(self, name: str, index: int | None = None) -> int | None:
        """Line of ``[name]`` (index None) or of the ``index``-th ``[[name]]`` (from 0)."""
        hits = [ln for ln, nm, arr in self.headers if nm == name and arr == (index is not None)]
        if index is None:
            return hits[0] if hits else None
        return hits[index] if index < len(hits) else None

    def key(self, name: str, index: int | None, key: str) -> int | None:
        """Line of ``key = ...`` inside that table (or the table's line; none for a
        ``[dataset]`` key given beside the file, :func:`load_dataset` ``settings``)."""
        if name == "dataset" and key in self.beside:
            return None
        start = self.table(name, index)
        if start is None:
            return None
        later = [ln for ln, _, _ in self.headers if ln > start]
        stop = later[0] if later else len(self.lines) + 1
        pat = re.compile(r"^\s*[\"']?" + re.escape(key) + r"[\"']?\s*[=.]")
        for ln in range(start + 1, stop):
            if pat.match(self.lines[ln - 1]):
                return ln
        return start


def _where(path: Path, line: int | None) -> str:
    return f"{path}: line {line}" if line else f"{path}"


# ------------------------------------------------------------------ dataset.toml
def _check_keys(
    table: Mapping,
    allowed: Sequence[str],
    what: str,
    path: Path,
    line_of: Callable[[str], int | None],
) -> None:
    for key in table:
        if key not in allowed:
            raise DatasetError(
                f"{_where(path, line_of(key))}: unknown key {key!r} in {what}"
                f"{suggest(key, allowed)}; allowed: {', '.join(allowed)}"
            )


def _string(
    table: Mapping, key: str, what: str, path: Path, line: int | None, required: bool = True
) -> str:
    if key not in table:
        if not required:
            return ""
        raise DatasetError(f"{_where(path, line)}: {what} has no {key!r} (a string is required)")
    v = table[key]
    if not isinstance(v, str) or (required and not v.strip()):
        raise DatasetError(
            f"{_where(path, line)}: {what} {key} = {v!r}: must be a non-empty string"
        )
    return v


def _flatten(prefix: str, table: Mapping, out: dict[str, Any]) -> None:
    for k, v in table.items():
        key = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, Mapping):
            _flatten(key, v, out)
        else:
            out[key] = v


def _overrides(raw: Any, what: str, path: Path, line: int | None) -> dict[str, Any]:
    if raw is None:
        return {}
    if not isinstance(raw, Mapping):
        raise DatasetError(
            f"{_where(path, line)}: {what} set = {raw!r}: must be a table of scenario overrides, "
            'e.g. set = { "vehicle.speed_kmh" = 54.0 }'
        )
    flat: dict[str, Any] = {}
    _flatten("", raw, flat)
    for key in flat:
        parts = key.split(".")
        if len(parts) < 2 or not all(p.strip() for p in parts):
            raise DatasetError(
                f"{_where(path, line)}: {what} set key {key!r}: must be TABLE.KEY as in "
                "`vbi run --set`, e.g. vehicle.speed_kmh"
            )
    return flat


def _noise(v: Any, what: str, path: Path, line: int | None) -> float | None:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v < 0:
        raise DatasetError(
            f"{_where(path, line)}: {what} noise_rms = {v!r}: must be a finite number >= 0 "
            "(the sensor noise standard deviation, in the channel's unit)"
        )
    return float(v)


def _positive(v: Any, what: str, key: str, path: Path, line: int | None, hint: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
        raise DatasetError(
            f"{_where(path, line)}: {what} {key} = {v!r}: must be a number > 0 {hint}"
        )
    return float(v)


def _check_band(
    channels: Sequence[Channel],
    records: Sequence[tuple[Path, pd.DataFrame]],
    path: Path,
    loc: _Locator,
) -> None:
    """Every low-pass below the Nyquist frequency of every record, on uniform time bases."""
    for i, ch in enumerate(channels):
        if ch.lowpass_hz is None:
            continue
        line = loc.key("channel", i, "lowpass_hz")
        for rpath, frame in records:
            fs = uniform_rate(frame.index.to_numpy(dtype=float))
            if fs is None:
                raise DatasetError(
                    f"{_where(path, line)}: [[channel]] #{i + 1} ({ch.name!r}) lowpass_hz needs "
                    f"uniformly sampled records; {rpath} has time stamps more than "
                    f"{GRID_JITTER:g} of a step off the uniform grid through its first and last "
                    "(a dropped, repeated or irregular sample)"
                )
            if ch.lowpass_hz >= 0.5 * fs:
                raise DatasetError(
                    f"{_where(path, line)}: [[channel]] #{i + 1} ({ch.name!r}) lowpass_hz = "
                    f"{ch.lowpass_hz!r}: at or above the Nyquist frequency {0.5 * fs:g} Hz of "
                    f"{rpath} (sampled at {fs:g} Hz); allowed: 0 < lowpass_hz < {0.5 * fs:g}"
                )


def _array_of_tables(data: Mapping, key: str, path: Path) -> list:
    items = data.get(key)
    if items is None:
        raise DatasetError(
            f"{path}: no [[{key}]] table; at least one is required"
            + (' (file = "...csv", set = {...})' if key == "passage" else " (name, model)")
        )
    if not isinstance(items, list) or not all(isinstance(t, Mapping) for t in items) or not items:
        raise DatasetError(f"{path}: {key} = {items!r}: must be one or more [[{key}]] tables")
    return items


def _parse_toml(path: Path) -> tuple[dict, _Locator]:
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise DatasetError(
            f"{path}: file does not exist (every dataset has a {DATASET_FILE})"
        ) from None
    except IsADirectoryError:
        raise DatasetError(f"{path}: is a folder, expected the file {DATASET_FILE}") from None
    text = decode_utf8(raw, str(path), DatasetError)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DatasetError(f"{path}: not valid TOML: {exc}") from None
    return data, _Locator(text)


# ------------------------------------------------------------------ passage CSV files
def _read_passage(path: Path, channels: Sequence[str], min_samples: int) -> pd.DataFrame:
    table = read_csv(
        path,
        channels,
        error=DatasetError,
        first=TIME_COLUMN,
        column_use=lambda name: f" for channel {name!r}",
    )
    if table.n_rows < min_samples:
        raise DatasetError(
            f"{path}: {table.n_rows} data rows; at least {min_samples} samples are needed "
            "(resampling and Welch spectra)"
        )
    cols = [TIME_COLUMN, *channels]
    numbers = table.numbers(cols)
    values = np.column_stack([numbers[c] for c in cols])
    t = values[:, 0]
    table.increasing(TIME_COLUMN, t, "time", " s")
    data = pd.DataFrame(values[:, 1:], columns=list(channels), index=pd.Index(t, name=TIME_COLUMN))
    return data


# ------------------------------------------------------------------ public API
#: ``[dataset]`` keys that may be given beside ``dataset.toml`` (:func:`load_dataset`
#: ``settings``; ``vbi loop --time-shift-max``, ``--noise-record``)
SETTABLE_KEYS = ("noise_record", "time_shift_max_s")


def load_dataset(
    path: str | Path,
    *,
    min_samples: int = MIN_SAMPLES,
    settings: Mapping[str, Any] | None = None,
) -> Dataset:
    """Read and validate a dataset folder (or its ``dataset.toml``).

    Parameters
    ----------
    path : str or path-like
        The dataset folder, or the path of its ``dataset.toml``.
    min_samples : int
        Least number of data rows of each passage file.
    settings : mapping, optional
        ``[dataset]`` keys of :data:`SETTABLE_KEYS` that replace or complete the file's (for a
        dataset in a read-only folder: the arrival-time bound of hand-cut records, a quiet
        record); checked as if written in the file (a relative ``noise_record`` is taken
        from the dataset folder, so give an absolute path for another place).

    Returns
    -------
    Dataset
        Passages with their data (only the declared channels, in channel order; extra columns
        of a passage file are ignored) and channels. The scenario is not loaded.

    Raises
    ------
    DatasetError
        Any breach of the contract, naming the file, the line (and column) and what was
        expected: missing folder, dataset.toml, scenario or passage file; non-UTF-8 text; TOML
        syntax errors (with line and column); unknown or missing keys; wrong value types;
        duplicate channel names or passage files; a channel column missing from a passage
        file; empty, non-numeric, NaN or infinite values; time not strictly increasing; too
        few samples.
    """
    p = Path(path).expanduser()
    if not p.exists():
        raise DatasetError(f"{p}: dataset folder does not exist")
    toml_path = p if p.is_file() else p / DATASET_FILE
    root = toml_path.parent.resolve()
    toml_path = root / toml_path.name
    data, loc = _parse_toml(toml_path)

    _check_keys(
        data,
        _TOP_KEYS,
        "the top level (tables [dataset], [[passage]], [[channel]])",
        toml_path,
        lambda k: loc.table(k) or loc.table(k, 0),
    )
    head = data.get("dataset")
    if settings:
        bad = [k for k in settings if k not in SETTABLE_KEYS]
        if bad:
            raise DatasetError(
                f"dataset setting {bad[0]!r}: allowed {', '.join(SETTABLE_KEYS)} (the other "
                f"[dataset] keys are written in {toml_path})"
            )
        if isinstance(head, Mapping):
            head = {**head, **settings}
            data = {**data, "dataset": head}
            loc.beside = set(settings)
    if not isinstance(head, Mapping):
        raise DatasetError(
            f'{toml_path}: no [dataset] table (name = "...", scenario = "scenario.toml")'
        )
    line = loc.table("dataset")
    _check_keys(head, _DATASET_KEYS, "[dataset]", toml_path, lambda k: loc.key("dataset", None, k))
    name = _string(head, "name", "[dataset]", toml_path, line)
    scen_name = _string(
        head, "scenario", "[dataset]", toml_path, loc.key("dataset", None, "scenario")
    )
    description = _string(head, "description", "[dataset]", toml_path, line, required=False)

    channels: list[Channel] = []
    for i, tab in enumerate(_array_of_tables(data, "channel", toml_path)):
        what = f"[[channel]] #{i + 1}"
        _check_keys(tab, _CHANNEL_KEYS, what, toml_path, lambda k, i=i: loc.key("channel", i, k))
        cname = _string(tab, "name", what, toml_path, loc.key("channel", i, "name"))
        model = _string(tab, "model", what, toml_path, loc.key("channel", i, "model"))
        noise = _noise(tab.get("noise_rms"), what, toml_path, loc.key("channel", i, "noise_rms"))
        cutoff = None
        if "lowpass_hz" in tab:
            cutoff = _positive(
                tab["lowpass_hz"], what, "lowpass_hz", toml_path,
                loc.key("channel", i, "lowpass_hz"),
                "(the cutoff of the zero-phase low-pass, in Hz, below the Nyquist frequency)",
            )  # fmt: skip
        tolerance = None
        if "gain_tolerance" in tab:
            tline = loc.key("channel", i, "gain_tolerance")
            tolerance = _positive(
                tab["gain_tolerance"], what, "gain_tolerance", toml_path, tline,
                "and < 1 (the relative gain error the sensor's calibration allows)",
            )  # fmt: skip
            if tolerance >= 1.0:
                raise DatasetError(
                    f"{_where(toml_path, tline)}: {what} gain_tolerance = {tolerance!r}: must "
                    "be a number > 0 and < 1 (the relative gain error the sensor's "
                    "calibration allows)"
                )
        if cname == TIME_COLUMN:
            raise DatasetError(
                f"{_where(toml_path, loc.key('channel', i, 'name'))}: {what} name = {cname!r}: "
                f"{TIME_COLUMN!r} is the time column, not a channel"
            )
        for j, other in enumerate(channels):
            if other.name == cname:
                raise DatasetError(
                    f"{_where(toml_path, loc.key('channel', i, 'name'))}: {what} name = {cname!r} "
                    f"repeats [[channel]] #{j + 1}: channel names must be unique"
                )
        channels.append(Channel(cname, model, noise, cutoff, tolerance))

    specs: list[tuple[str, dict[str, Any], Path]] = []
    for i, tab in enumerate(_array_of_tables(data, "passage", toml_path)):
        what = f"[[passage]] #{i + 1}"
        _check_keys(tab, _PASSAGE_KEYS, what, toml_path, lambda k, i=i: loc.key("passage", i, k))
        fline = loc.key("passage", i, "file")
        file = _string(tab, "file", what, toml_path, fline)
        overrides = _overrides(tab.get("set"), what, toml_path, loc.key("passage", i, "set"))
        fpath = (root / file).resolve()
        for j, (other, _, opath) in enumerate(specs):
            if opath == fpath:
                raise DatasetError(
                    f"{_where(toml_path, fline)}: {what} file = {file!r} repeats [[passage]] "
                    f"#{j + 1} ({other!r}): each passage needs its own file"
                )
        specs.append((file, overrides, fpath))

    scenario = (root / scen_name).resolve()
    if not scenario.is_file():
        raise DatasetError(
            f"{_where(toml_path, loc.key('dataset', None, 'scenario'))}: [dataset] scenario = "
            f"{scen_name!r}: file {scenario} does not exist"
        )
    names = [c.name for c in channels]
    passages = []
    for i, (file, overrides, fpath) in enumerate(specs):
        if not fpath.is_file():
            raise DatasetError(
                f"{_where(toml_path, loc.key('passage', i, 'file'))}: [[passage]] #{i + 1} file = "
                f"{file!r}: file {fpath} does not exist"
            )
        frame = _read_passage(fpath, names, min_samples)
        passages.append(Passage(file, overrides, frame, fpath))
    records = [(p.path, p.data) for p in passages]
    noise_path, record_noise = None, {}
    if "noise_record" in head:
        nline = loc.key("dataset", None, "noise_record")
        nfile = _string(head, "noise_record", "[dataset]", toml_path, nline)
        noise_path = (root / nfile).resolve()
        if not noise_path.is_file():
            raise DatasetError(
                f"{_where(toml_path, nline)}: [dataset] noise_record = {nfile!r}: file "
                f"{noise_path} does not exist"
            )
        quiet = _read_passage(noise_path, names, min_samples)
        records.append((noise_path, quiet))
    _check_band(channels, records, toml_path, loc)
    if noise_path is not None:
        record_noise = noise_levels(quiet, {c.name: c.lowpass_hz for c in channels})
    shift_max = None
    if "time_shift_max_s" in head:
        sline = loc.key("dataset", None, "time_shift_max_s")
        v = head["time_shift_max_s"]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v < 0:
            raise DatasetError(
                f"{_where(toml_path, sline)}: [dataset] time_shift_max_s = {v!r}: must be a "
                "number >= 0 [s] (the bound of each passage's arrival-time shift; 0: none)"
            )
        shift_max = float(v)
        for p in passages:
            length = float(p.time_s[-1] - p.time_s[0])
            if shift_max >= length:
                raise DatasetError(
                    f"{_where(toml_path, sline)}: [dataset] time_shift_max_s = {v!r} s is not "
                    f"shorter than the record {p.file} ({length:g} s): allowed 0 <= "
                    f"time_shift_max_s < {length:g}"
                )
    return Dataset(
        name, root, scenario, passages, channels, description, noise_path, record_noise,
        shift_max,
    )  # fmt: skip


def check_against_model(
    dataset: Dataset,
    model_columns: set[str] | Sequence[str],
    run_durations: Mapping[str, float],
    *,
    run_start_s: float = 0.0,
) -> None:
    """The checks that need the built model, to make before any long simulation.

    Parameters
    ----------
    dataset : Dataset
        From :func:`load_dataset`.
    model_columns : set of str
        Columns of the model's ``Result.data`` (e.g. the logged output names of the diagram).
    run_durations : mapping
        ``{passage.file: duration of its run [s]}`` (``simulation.duration_s`` with the
        passage's overrides applied), one entry per passage.
    run_start_s : float
        Time of the run's first logged sample [s] (the scenario's time starts at 0).

    Raises
    ------
    DatasetError
        A channel's ``model`` is not a model column (with the closest column name), or a
        passage's record does not cover its run ``[run_start_s, run_start_s + duration]`` to
        within one of its sample intervals.
    ValueError
        ``run_durations`` has no entry for a passage, or a duration is not a positive number.
    """
    toml_path = dataset.root / DATASET_FILE
    try:
        loc = _Locator(toml_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError):
        loc = _Locator("")
    cols = sorted(set(model_columns))
    for i, ch in enumerate(dataset.channels):
        if ch.model not in model_columns:
            shown = ", ".join(cols[:40]) + (", ..." if len(cols) > 40 else "")
            raise DatasetError(
                f"{_where(toml_path, loc.key('channel', i, 'model'))}: [[channel]] #{i + 1} "
                f"({ch.name!r}) model = {ch.model!r} is not a column of the model's output"
                f"{suggest(ch.model, cols)}; the model has: {shown}"
            )
    for p in dataset.passages:
        if p.file not in run_durations:
            raise ValueError(
                f"run_durations has no entry for passage {p.file!r}; keys must be the passage "
                f"files: {', '.join(q.file for q in dataset.passages)}"
            )
        dur = run_durations[p.file]
        if isinstance(dur, bool) or not isinstance(dur, int | float) or not dur > 0:
            raise ValueError(f"run_durations[{p.file!r}] = {dur!r}: must be a number > 0 [s]")
        t = p.time_s
        tol = float(np.median(np.diff(t))) + 1e-9
        end = run_start_s + float(dur)
        if t[-1] < end - tol:
            raise DatasetError(
                f"{p.path}: the record ends at t = {t[-1]:g} s (line {t.size + 1}) but its run "
                f"lasts until t = {end:g} s (simulation.duration_s of this passage): the passage "
                "is shorter than the run"
            )
        if t[0] > run_start_s + tol:
            raise DatasetError(
                f"{p.path}: line 2: the record starts at t = {t[0]:g} s, after the run's start "
                f"t = {run_start_s:g} s: the passage does not cover the run (time_s is the "
                "scenario's time, 0 when the leading contact is at vehicle.start_m)"
            )


# ------------------------------------------------------------------ writing
def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | np.integer):
        return str(int(v))
    if isinstance(v, float | np.floating):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list | tuple | np.ndarray):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return (
            "{ "
            + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}" for k, x in v.items())
            + " }"
        )
    raise TypeError(f"cannot write {v!r} ({type(v).__name__}) as a TOML value")


def _write_csv(path: Path, frame: pd.DataFrame, names: Sequence[str]) -> None:
    table = frame.set_index(TIME_COLUMN) if TIME_COLUMN in frame.columns else frame
    table = table[list(names)].copy()
    table.index = pd.Index(np.asarray(table.index, dtype=float), name=TIME_COLUMN)
    table.to_csv(path, float_format="%.17g")


def write_dataset(
    root: str | Path,
    *,
    name: str,
    passages: Sequence[tuple[str, Mapping[str, Any], pd.DataFrame]],
    channels: Sequence[Channel],
    scenario: str = "scenario.toml",
    scenario_source: str | Path | None = None,
    description: str = "",
    noise_record: tuple[str, pd.DataFrame] | None = None,
    time_shift_max_s: float | None = None,
) -> Path:
    """Write a dataset folder in the contract's format (synthetic datasets, tests).

    Parameters
    ----------
    root : path
        The dataset folder (created).
    name : str
        ``[dataset] name``.
    passages : sequence of (file, overrides, frame)
        Per passage: the CSV file name, its scenario overrides ``{"table.key": value}`` and a
        frame of the channels indexed by time [s] (or with a ``time_s`` column).
    channels : sequence of Channel
        The channels (their names are the frame columns written).
    scenario : str
        ``[dataset] scenario`` file name.
    scenario_source : path or str, optional
        A scenario file to copy to ``root / scenario`` (otherwise the caller writes it).
    description : str
        Optional ``[dataset] description``.
    noise_record : (file, frame), optional
        A quiet record to write and name as ``[dataset] noise_record``.
    time_shift_max_s : float, optional
        ``[dataset] time_shift_max_s`` [s].

    Returns
    -------
    pathlib.Path
        The folder.
    """
    out = Path(root)
    out.mkdir(parents=True, exist_ok=True)
    lines = ["[dataset]", f"name = {_toml_value(name)}", f"scenario = {_toml_value(scenario)}"]
    if description:
        lines.append(f"description = {_toml_value(description)}")
    if time_shift_max_s is not None:
        lines.append(f"time_shift_max_s = {_toml_value(float(time_shift_max_s))}")
    names = [c.name for c in channels]
    if noise_record is not None:
        lines.append(f"noise_record = {_toml_value(noise_record[0])}")
        _write_csv(out / noise_record[0], noise_record[1], names)
    for file, overrides, frame in passages:
        lines += ["", "[[passage]]", f"file = {_toml_value(file)}"]
        if overrides:
            lines.append(f"set = {_toml_value(dict(overrides))}")
        _write_csv(out / file, frame, names)
    for c in channels:
        lines += [
            "",
            "[[channel]]",
            f"name = {_toml_value(c.name)}",
            f"model = {_toml_value(c.model)}",
        ]
        if c.noise_rms is not None:
            lines.append(f"noise_rms = {_toml_value(float(c.noise_rms))}")
        if c.lowpass_hz is not None:
            lines.append(f"lowpass_hz = {_toml_value(float(c.lowpass_hz))}")
        if c.gain_tolerance is not None:
            lines.append(f"gain_tolerance = {_toml_value(float(c.gain_tolerance))}")
    (out / DATASET_FILE).write_text("\n".join(lines) + "\n", encoding="utf-8")
    if scenario_source is not None:
        shutil.copyfile(scenario_source, out / scenario)
    return out
