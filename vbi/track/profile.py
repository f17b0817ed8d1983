"""Uniformly sampled irregularity profiles: fast evaluation, CSV input and output.

A :class:`Profile` stores ``z_i = z(s0 + i ds)`` [m] along the arc length ``s`` [m] and
evaluates elevation and slope by piecewise-linear interpolation with one index computation
per call (no Python loop), so it can sit inside an ODE right-hand side.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from vbi.checked_csv import ErrorClass, read_csv

__all__ = ["Profile", "load_profile_csv", "read_profile_samples"]


def _positive(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be finite and > 0; got {value!r}")
    return v


def _finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite; got {value!r}")
    return v


@dataclass(frozen=True, eq=False)
class Profile:
    """Uniformly sampled irregularity profile ``z(s)``.

    Parameters
    ----------
    s0_m : float
        Arc length of the first sample [m].
    ds_m : float
        Sample spacing [m], > 0.
    elevation_m : array_like
        Samples ``z_i = z(s0_m + i ds_m)`` [m], at least 2, finite. Stored as a read-only
        float64 copy.
    name : str, optional
        Label (e.g. the PSD name or the file name).
    source : str, optional
        Provenance (generator, seed, file path...).

    Notes
    -----
    Between samples the profile is linear; the slope ``dz/ds`` is piecewise constant, taken
    from the segment to the right of a sample point (the last sample uses the last segment).
    Outside ``[s0_m, end_m]`` elevation and slope are 0: a profile that does not end at 0
    gives a step there (use :meth:`with_taper` to ramp the ends). Arc lengths must be
    finite.
    """

    s0_m: float
    ds_m: float
    elevation_m: NDArray[np.float64]
    name: str = ""
    source: str = ""
    _slope: NDArray[np.float64] = field(init=False, repr=False)
    _inv_ds: float = field(init=False, repr=False)
    _last: float = field(init=False, repr=False)
    _last_seg: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        s0 = _finite("s0_m", self.s0_m)
        ds = _positive("ds_m", self.ds_m)
        z = np.array(self.elevation_m, dtype=float)
        if z.ndim != 1 or z.size < 2:
            raise ValueError(
                f"elevation_m must be a 1-D array of at least 2 samples; got shape {z.shape}"
            )
        if not np.all(np.isfinite(z)):
            raise ValueError(
                f"elevation_m must be finite; first bad sample at index "
                f"{int(np.flatnonzero(~np.isfinite(z))[0])}"
            )
        slope = np.diff(z) / ds  # segment i: [s_i, s_i+1]; s == end_m uses the last one
        z.setflags(write=False)
        slope.setflags(write=False)
        for key, value in (
            ("s0_m", s0),
            ("ds_m", ds),
            ("elevation_m", z),
            ("_slope", slope),
            ("_inv_ds", 1.0 / ds),
            ("_last", float(z.size - 1)),
            ("_last_seg", float(z.size - 2)),
        ):
            object.__setattr__(self, key, value)

    # ----------------------------------------------------------------- geometry
    @property
    def n_points(self) -> int:
        """Number of samples."""
        return int(self.elevation_m.size)

    @property
    def end_m(self) -> float:
        """Arc length of the last sample [m]."""
        return self.s0_m + self._last * self.ds_m

    @property
    def length_m(self) -> float:
        """Extent ``end_m - s0_m`` [m]."""
        return self._last * self.ds_m

    @property
    def distance_m(self) -> NDArray[np.float64]:
        """Arc lengths of the samples [m]."""
        return self.s0_m + self.ds_m * np.arange(self.n_points)

    # --------------------------------------------------------------- evaluation
    def evaluate(self, s: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Elevation [m] and slope dz/ds [-] at arc lengths ``s`` [m], in one pass.

        Parameters
        ----------
        s : array_like
            Arc lengths [m] (any shape, finite).

        Returns
        -------
        elevation, slope : numpy.ndarray
            Same shape as ``s``; 0 outside the profile.
        """
        u = (np.asarray(s, dtype=float) - self.s0_m) * self._inv_ds
        inside = (u >= 0.0) & (u <= self._last)
        i = np.clip(u, 0.0, self._last_seg).astype(np.intp)
        k = self._slope[i]
        z = self.elevation_m[i] + (u - i) * self.ds_m * k
        return np.where(inside, z, 0.0), np.where(inside, k, 0.0)

    def elevation(self, s: ArrayLike) -> NDArray[np.float64]:
        """Elevation [m] at arc lengths ``s`` [m] (0 outside the profile)."""
        u = (np.asarray(s, dtype=float) - self.s0_m) * self._inv_ds
        i = np.clip(u, 0.0, self._last_seg).astype(np.intp)
        z = self.elevation_m[i] + (u - i) * self.ds_m * self._slope[i]
        return np.where((u >= 0.0) & (u <= self._last), z, 0.0)

    def slope(self, s: ArrayLike) -> NDArray[np.float64]:
        """Slope dz/ds [-] at arc lengths ``s`` [m] (0 outside the profile)."""
        u = (np.asarray(s, dtype=float) - self.s0_m) * self._inv_ds
        i = np.clip(u, 0.0, self._last_seg).astype(np.intp)
        return np.where((u >= 0.0) & (u <= self._last), self._slope[i], 0.0)

    # ------------------------------------------------------------ constructors
    @classmethod
    def from_samples(
        cls,
        distance_m: ArrayLike,
        elevation_m: ArrayLike,
        *,
        spacing_m: float | None = None,
        name: str = "",
        source: str = "",
    ) -> Profile:
        """Resample scattered samples onto a uniform grid (linear interpolation).

        Parameters
        ----------
        distance_m : array_like
            Strictly increasing arc lengths [m].
        elevation_m : array_like
            Elevations [m] at ``distance_m``.
        spacing_m : float, optional
            Grid spacing [m]; default the median spacing of ``distance_m``. Samples already
            uniform (to 1e-9 relative) at that spacing are kept as they are.
        name, source : str, optional
            Labels stored on the profile.

        Raises
        ------
        ValueError
            Mismatched lengths, fewer than 2 samples, non-finite values, or a distance that
            does not increase (the message gives the first offending index).
        """
        d = np.asarray(distance_m, dtype=float).ravel()
        z = np.asarray(elevation_m, dtype=float).ravel()
        if d.size != z.size:
            raise ValueError(
                f"distance_m and elevation_m must have the same length; got {d.size} and {z.size}"
            )
        if d.size < 2:
            raise ValueError(f"need at least 2 samples; got {d.size}")
        for label, arr in (("distance_m", d), ("elevation_m", z)):
            if not np.all(np.isfinite(arr)):
                idx = int(np.flatnonzero(~np.isfinite(arr))[0])
                raise ValueError(f"{label} must be finite; bad value at index {idx}")
        step = np.diff(d)
        if np.any(step <= 0.0):
            idx = int(np.flatnonzero(step <= 0.0)[0]) + 1
            raise ValueError(
                f"distance_m must be strictly increasing; distance_m[{idx}] = {d[idx]!r} <= "
                f"distance_m[{idx - 1}] = {d[idx - 1]!r}"
            )
        ds = float(np.median(step)) if spacing_m is None else _positive("spacing_m", spacing_m)
        span = d[-1] - d[0]
        uniform_ds = span / (d.size - 1)
        if np.all(np.abs(step - uniform_ds) <= 1e-9 * uniform_ds) and (
            abs(ds - uniform_ds) <= 1e-9 * uniform_ds
        ):
            # Already on a uniform grid (e.g. written by Profile.to_csv): keep the samples.
            return cls(float(d[0]), uniform_ds, z, name=name, source=source)
        if ds > span:
            raise ValueError(f"spacing_m must be <= the profile extent {span} m; got {ds}")
        n = int(math.floor(span / ds * (1.0 + 1e-12))) + 1
        grid = d[0] + ds * np.arange(n)
        return cls(float(d[0]), ds, np.interp(grid, d, z), name=name, source=source)

    def with_taper(self, ramp_m: float) -> Profile:
        """Return a copy faded in and out with raised-cosine ramps of length ``ramp_m`` [m].

        Removes the elevation step at the profile ends (the profile is 0 outside).
        """
        ramp = _positive("ramp_m", ramp_m)
        if 2.0 * ramp > self.length_m:
            raise ValueError(
                f"ramp_m must be <= half the profile length {0.5 * self.length_m} m; got {ramp}"
            )
        x = self.ds_m * np.arange(self.n_points)
        w = np.ones(self.n_points)
        for dist in (x, self.length_m - x):
            m = dist < ramp
            w[m] *= 0.5 * (1.0 - np.cos(math.pi * dist[m] / ramp))
        return Profile(
            self.s0_m,
            self.ds_m,
            self.elevation_m * w,
            name=self.name,
            source=f"{self.source} (tapered {ramp} m)".strip(),
        )

    def to_csv(
        self,
        path: str | os.PathLike[str],
        *,
        distance_column: str = "distance_m",
        elevation_column: str = "elevation_m",
    ) -> Path:
        """Write the samples as a two-column CSV (readable by :func:`load_profile_csv`).

        Returns
        -------
        pathlib.Path
            The written path.
        """
        out = Path(path)
        pd.DataFrame({distance_column: self.distance_m, elevation_column: self.elevation_m}).to_csv(
            out, index=False
        )
        return out


def load_profile_csv(
    path: str | os.PathLike[str],
    *,
    distance_column: str = "distance_m",
    elevation_column: str = "elevation_m",
    spacing_m: float | None = None,
    name: str | None = None,
) -> Profile:
    """Read a measured profile from CSV and resample it onto a uniform grid.

    Parameters
    ----------
    path : str or path-like
        CSV file with a header row.
    distance_column, elevation_column : str
        Column names of the arc length [m] and elevation [m].
    spacing_m : float, optional
        Grid spacing [m]; default the median spacing of the file.
    name : str, optional
        Profile name; default the file stem.

    Returns
    -------
    Profile
        Linear interpolation of the file's samples on the uniform grid.

    Raises
    ------
    ValueError
        At ``path:line:column`` (:func:`read_profile_samples`): a missing column (with the
        file's columns), a value that is not a finite number, a distance that does not
        increase, fewer than 2 rows, a file that is not UTF-8 CSV.
    """
    p = Path(path)
    d, z = read_profile_samples(p, (distance_column, elevation_column))
    return Profile.from_samples(
        d, z, spacing_m=spacing_m, name=p.stem if name is None else name, source=f"measured: {p}"
    )


def read_profile_samples(
    path: Path,
    columns: tuple[str, str] = ("distance_m", "elevation_m"),
    *,
    error: ErrorClass = ValueError,
    where: str = "",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The samples (distance [m], elevation [m]) of a measured profile CSV, checked by
    :func:`vbi.checked_csv.read_csv`: the two ``columns`` present, finite numbers, two rows
    or more, the distance strictly increasing; else ``error`` (prefixed by ``where``) at the
    file's line and column."""
    table = read_csv(
        path,
        columns,
        error=error,
        where=where,
        what="a profile CSV file",
        column_use=lambda _: f" (a profile CSV has the columns {', '.join(columns)})",
    )
    values = table.numbers(columns)
    d, z = values[columns[0]], values[columns[1]]
    if d.size < 2:
        raise error(f"{table.where}: {d.size} data row(s); a profile needs 2 or more")
    table.increasing(columns[0], d, "the distance")
    return d, z
