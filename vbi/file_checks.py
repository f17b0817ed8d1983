"""The files a scenario names, opened and checked before any simulation.

A measured profile (``irregularity.file``, ``irregularity.file_right``) and a modal table
(``bridge.table``) are read here once, completely, so that every problem of the file itself is a
:class:`~vbi.config.ScenarioError` naming the key, the file and (for text) the line: missing, a
folder, unreadable, not UTF-8, not a CSV or not an ``.npz``, a missing column or array, a value
that is not a number or not finite, a distance that does not increase. :mod:`vbi.validation`
calls these functions; they return what the run needs to know of the file (the profile's extent,
the table's length and size).
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vbi.checked_csv import check_file
from vbi.config import ScenarioError
from vbi.track.profile import Profile, read_profile_samples

#: the columns of a measured profile CSV (:func:`vbi.track.profile.load_profile_csv`)
PROFILE_COLUMNS = ("distance_m", "elevation_m")
#: the arrays a modal table must hold (:func:`bridges.modal_model.load_modal_table`)
TABLE_ARRAYS = ("frequencies_hz", "modal_masses_kg", "s_m", "vertical")


def check_path(key: str, name: str, path: Path, what: str) -> None:
    """A :class:`ScenarioError` unless the file ``key = name`` (at ``path``) exists and is not
    a folder (``what`` it should be, for the message)."""
    check_file(path, what, ScenarioError, f"{key} = {name!r}: ")


@dataclass(frozen=True)
class ProfileFile:
    """A checked measured profile: its extent [m] as the run will use it."""

    path: Path
    start_m: float
    end_m: float
    spacing_m: float
    n_samples: int


def check_profile_csv(key: str, name: str, base_dir: Path) -> ProfileFile:
    """Open and check the measured profile ``key = name`` (relative to ``base_dir``).

    The file must be UTF-8 CSV text with a header row holding the columns ``distance_m`` and
    ``elevation_m``, at least two data rows of finite numbers and a strictly increasing
    distance (so a sample spacing > 0): :func:`vbi.track.profile.read_profile_samples`, the
    reader the run uses.

    Returns
    -------
    ProfileFile
        The extent of the profile the run builds from it (the file's samples on a uniform
        grid: :func:`vbi.track.profile.load_profile_csv`).

    Raises
    ------
    ScenarioError
        Naming ``key``, the file and, where there is one, ``file:line:column``.
    """
    path = base_dir / name
    where = f"{key} = {name!r}: "
    d, z = read_profile_samples(path, PROFILE_COLUMNS, error=ScenarioError, where=where)
    try:  # the very resampling the run does (load_profile_csv)
        profile = Profile.from_samples(d, z, name=path.stem, source=f"measured: {path}")
    except ValueError as exc:
        raise ScenarioError(f"{where}{path}: {exc}") from None
    return ProfileFile(path, profile.s0_m, profile.end_m, profile.ds_m, profile.n_points)


@dataclass(frozen=True)
class ModalTableFile:
    """A checked modal table: its length [m], modes, grid points and named sensors."""

    path: Path
    length_m: float
    n_modes: int
    n_grid: int
    n_sensors: int


def check_modal_table(key: str, name: str, base_dir: Path) -> ModalTableFile:
    """Open and check the modal table ``key = name`` (an ``.npz`` written by
    :func:`bridges.modal_model.save_modal_table`, relative to ``base_dir``) without building
    the modal model: the arrays :data:`TABLE_ARRAYS` present, frequencies and modal masses
    finite and > 0, the grid ``s_m`` finite and strictly increasing, ``vertical`` of shape
    (grid points, modes) and finite.

    Raises
    ------
    ScenarioError
        Naming ``key`` and the file.
    """
    path = base_dir / name
    where = f"{key} = {name!r}: {path}"
    check_path(key, name, path, "a modal table (.npz)")
    if not zipfile.is_zipfile(path):
        raise ScenarioError(
            f"{where} is not a modal table (.npz): not a zip archive (an .npz is written by "
            "numpy.savez, e.g. bridges.modal_model.save_modal_table)"
        )
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [a for a in TABLE_ARRAYS if a not in data.files]
            if missing:
                raise ScenarioError(
                    f"{where} lacks the array(s) {', '.join(missing)} (a modal table holds "
                    f"{', '.join(TABLE_ARRAYS)}: bridges.modal_model.save_modal_table)"
                )
            f = np.asarray(data["frequencies_hz"], dtype=float).ravel()
            m = np.asarray(data["modal_masses_kg"], dtype=float).ravel()
            s = np.asarray(data["s_m"], dtype=float).ravel()
            shapes = np.asarray(data["vertical"], dtype=float)
            length = float(data["length_m"]) if "length_m" in data.files else None
            n_sensors = int(np.size(data["sensor_names"])) if "sensor_names" in data.files else 0
    except ScenarioError:
        raise
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise ScenarioError(f"{where} is not a modal table (.npz): {exc}") from None
    for label, arr in (("frequencies_hz", f), ("modal_masses_kg", m)):
        if arr.size == 0 or not np.all(np.isfinite(arr) & (arr > 0)):
            raise ScenarioError(f"{where}: {label} must hold finite values > 0")
    if m.size != f.size:
        raise ScenarioError(
            f"{where}: {f.size} frequencies_hz but {m.size} modal_masses_kg (one per mode)"
        )
    if s.size < 2 or not np.all(np.isfinite(s)) or np.any(np.diff(s) <= 0):
        raise ScenarioError(f"{where}: s_m must be 2 or more finite, strictly increasing stations")
    if shapes.shape != (s.size, f.size) or not np.all(np.isfinite(shapes)):
        raise ScenarioError(
            f"{where}: vertical must be finite with shape (len(s_m), modes) = ({s.size}, "
            f"{f.size}); got {shapes.shape}"
        )
    return ModalTableFile(
        path, float(s[-1] - s[0]) if length is None else length, f.size, s.size, n_sensors
    )
