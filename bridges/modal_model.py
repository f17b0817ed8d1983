"""Modal models of bridges: frequencies, modal masses, damping and mode shapes along the track.

A :class:`ModalModel` is what the coupled simulation needs from a bridge, whatever produced it:
the analytic simply supported beam (:func:`simply_supported_beam`), a table of modes loaded
from disk (:func:`load_modal_table`), or the finite-element / component-mode-synthesis chain of
the ``bridges`` package. Mode shapes are evaluated at arbitrary arc lengths ``s`` along the
running surface together with their slopes ``d phi / ds`` (needed for the convective term of the
deck velocity seen by a moving contact).

References
----------
.. [1] L. Fryba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed., Thomas
   Telford, 1999, ch. 1 (simply supported beam modes sin(n pi x / L)).
.. [2] Y.B. Yang, J.D. Yau, Vehicle-bridge interaction element for dynamic analysis, J. Struct.
   Eng. 123(11), 1997.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from vbi.track.load_spread import (
    DiscreteSpreadShapes,
    LoadSpread,
    WinklerSineShapes,
    hermite_pieces,
    tabulated_spread_values,
    winkler_hermite_pieces,
    winkler_hermite_values,
)


class ModeShapes(Protocol):
    """Mode shapes along the track, evaluated for many points at once."""

    n_modes: int

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Shapes ``phi`` [-] and slopes ``dphi/ds`` [1/m], each of shape (len(s), n_modes)."""
        ...


@dataclass(frozen=True)
class SineModeShapes:
    """Modes of simply supported spans: ``phi(s) = sin(k (s - s0))`` on ``[s0, s0 + L]``, else 0.

    Attributes
    ----------
    span_start_m : ndarray, shape (n_modes,)
        Arc length where each mode's span starts [m].
    span_length_m : ndarray, shape (n_modes,)
        Length of each mode's span [m].
    wavenumber_per_m : ndarray, shape (n_modes,)
        ``k = n pi / L`` of each mode [1/m].
    """

    span_start_m: np.ndarray
    span_length_m: np.ndarray
    wavenumber_per_m: np.ndarray

    @property
    def n_modes(self) -> int:
        return int(self.wavenumber_per_m.size)

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(s, dtype=float)[:, None] - self.span_start_m
        inside = (x >= 0.0) & (x <= self.span_length_m)
        kx = self.wavenumber_per_m * x
        phi = np.sin(kx)
        phi *= inside
        dphi = np.cos(kx)
        dphi *= self.wavenumber_per_m * inside
        return phi, dphi

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """Curvatures ``d2 phi / ds2 = -k^2 sin(k (s - s0))`` [1/m^2], shape (len(s), n_modes)."""
        x = np.asarray(s, dtype=float)[:, None] - self.span_start_m
        inside = (x >= 0.0) & (x <= self.span_length_m)
        return -(self.wavenumber_per_m**2) * np.sin(self.wavenumber_per_m * x) * inside


@dataclass(frozen=True)
class TabulatedModeShapes:
    """Mode shapes sampled on a grid of arc lengths, interpolated by cubic Hermite polynomials.

    Values and slopes at the grid points define a C1 interpolant. Outside the grid the contact
    is off the bridge: the shapes ramp linearly from their end values to zero over
    ``taper_m`` (a transition onto rigid ground, so that a deck whose ends move, e.g. girders
    hung from flexible pier caps, gives the wheel no step; a line model uses the length of a
    rigid approach span hinged on the end cap,
    :class:`bridges.running_sampler.RunningSurfaceSampler`), and are zero beyond.

    Attributes
    ----------
    s_m : ndarray, shape (n_grid,)
        Strictly increasing arc lengths [m].
    values : ndarray, shape (n_grid, n_modes)
        Shape values at the grid points [-] (or [m] per unit modal coordinate).
    slopes : ndarray, shape (n_grid, n_modes)
        ``d phi / ds`` at the grid points [1/m]. Estimated from the values (second-order
        finite differences) when not given.
    taper_m : float
        Length of the linear ramps beyond the grid ends [m].
    curvatures : ndarray, shape (n_grid, n_modes), optional
        ``d2 phi / ds2`` at the grid points [1/m^2] (e.g. from the beam elements' shape
        functions), interpolated linearly between them (zero on the linear end ramps);
        ``None`` when the shapes carry none (:meth:`curvature` then raises).
    """

    s_m: np.ndarray
    values: np.ndarray
    slopes: np.ndarray
    taper_m: float = 1.0
    curvatures: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not self.taper_m > 0:
            raise ValueError(f"taper_m = {self.taper_m}: must be > 0 [m]")
        s = np.asarray(self.s_m, dtype=float)
        if s.ndim != 1 or s.size < 2 or np.any(np.diff(s) <= 0):
            raise ValueError("s_m must be a strictly increasing 1-D array of at least 2 points")
        if self.values.shape != (s.size, self.values.shape[1]) or self.slopes.shape != (
            self.values.shape
        ):
            raise ValueError(
                f"values {self.values.shape} and slopes {self.slopes.shape} must both have "
                f"shape (len(s_m)={s.size}, n_modes)"
            )
        if self.curvatures is not None and np.shape(self.curvatures) != self.values.shape:
            raise ValueError(
                f"curvatures {np.shape(self.curvatures)} must have the shape of values "
                f"{self.values.shape}"
            )

    @classmethod
    def from_values(cls, s_m: np.ndarray, values: np.ndarray) -> TabulatedModeShapes:
        """Build from sampled values, estimating slopes with ``numpy.gradient`` (2nd order)."""
        s = np.asarray(s_m, dtype=float)
        v = np.asarray(values, dtype=float)
        return cls(s, v, np.gradient(v, s, axis=0, edge_order=2))

    @property
    def n_modes(self) -> int:
        return int(self.values.shape[1])

    def _packed(self) -> np.ndarray:
        """Per interval the rows [y_i, h m_i, y_i+1, h m_i+1], shape (n_grid - 1, 4, n_modes):
        one gather per evaluation instead of four."""
        packed = self.__dict__.get("_packed_cache")
        if packed is None:
            h = np.diff(self.s_m)[:, None]
            packed = np.stack(
                [self.values[:-1], h * self.slopes[:-1], self.values[1:], h * self.slopes[1:]],
                axis=1,
            )
            object.__setattr__(self, "_packed_cache", packed)
        return packed

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.asarray(s, dtype=float)
        grid = self.s_m
        i = np.clip(np.searchsorted(grid, s, side="right") - 1, 0, grid.size - 2)
        h = grid[i + 1] - grid[i]
        t = (s - grid[i]) / h
        t2 = t * t
        t3 = t2 * t
        # cubic Hermite basis (values) and its derivative / h (slopes), per point
        w = np.stack([2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2], axis=1)
        dw = np.stack([6 * t2 - 6 * t, 3 * t2 - 4 * t + 1, -6 * t2 + 6 * t, 3 * t2 - 2 * t], axis=1)
        dw /= h[:, None]
        rows = self._packed()[i]
        phi = np.einsum("pk,pkm->pm", w, rows)
        dphi = np.einsum("pk,pkm->pm", dw, rows)
        before, after = (s < grid[0])[:, None], (s > grid[-1])[:, None]
        if not (before.any() or after.any()):
            return phi, dphi
        # linear ramps to zero over taper_m beyond each end
        w0 = np.clip(1.0 - (grid[0] - s) / self.taper_m, 0.0, 1.0)[:, None]
        w1 = np.clip(1.0 - (s - grid[-1]) / self.taper_m, 0.0, 1.0)[:, None]
        r0 = ((w0 > 0) & before) / self.taper_m
        r1 = ((w1 > 0) & after) / self.taper_m
        phi = np.where(before, w0 * self.values[0], np.where(after, w1 * self.values[-1], phi))
        dphi = np.where(before, r0 * self.values[0], np.where(after, -r1 * self.values[-1], dphi))
        return phi, dphi

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """Curvatures [1/m^2] at ``s``, shape (len(s), n_modes): the tabulated ones
        interpolated linearly, zero off the grid (the end ramps are straight).

        Raises
        ------
        ValueError
            The shapes were tabulated without curvatures.
        """
        if self.curvatures is None:
            raise ValueError(
                "these tabulated mode shapes carry no curvatures (a modal table needs the "
                "array 'vertical_curvature')"
            )
        s = np.asarray(s, dtype=float)
        grid = self.s_m
        i = np.clip(np.searchsorted(grid, s, side="right") - 1, 0, grid.size - 2)
        t = ((s - grid[i]) / (grid[i + 1] - grid[i]))[:, None]
        out = (1.0 - t) * self.curvatures[i] + t * self.curvatures[i + 1]
        out *= ((s >= grid[0]) & (s <= grid[-1]))[:, None]
        return out


def has_curvature(shapes: ModeShapes | None) -> bool:
    """Whether ``shapes`` give curvatures (:meth:`SineModeShapes.curvature`, or tabulated
    shapes with :attr:`TabulatedModeShapes.curvatures`)."""
    if isinstance(shapes, TabulatedModeShapes):
        return shapes.curvatures is not None
    return callable(getattr(shapes, "curvature", None))


@dataclass(frozen=True)
class SimplySupportedInfluence:
    """Static influence lines of simply supported spans (closed form).

    For a unit upward point force at ``a`` on a span ``[s0, s0 + L]`` (``b = L - a``, local
    coordinates) the upward deflection and the curvature at ``x`` on the same span are
    (Euler-Bernoulli, e.g. Roark's Formulas for Stress and Strain, 7th ed., table 8.1 case 1e;
    Gere and Goodno, Mechanics of Materials, app. G table G-2 case 5)::

        w(x)   = b x (L^2 - b^2 - x^2) / (6 EI L),   w''(x) = -b x / (EI L)          x <= a
        w(x)   = a (L - x) (L^2 - a^2 - (L - x)^2) / (6 EI L),
        w''(x) = -a (L - x) / (EI L)                                                 x >= a

    and zero when sensor and load are on different spans (the spans are independent).
    ``w'' = M / EI`` with the sagging moment ``M`` positive (``w`` upward).

    Attributes
    ----------
    span_start_m, span_length_m : ndarray, shape (n_spans,)
        Where each span starts and its length [m].
    flexural_rigidity_Nm2 : float
        ``EI`` [N m^2].
    """

    span_start_m: np.ndarray
    span_length_m: np.ndarray
    flexural_rigidity_Nm2: float

    def lines(self, sensors_m: np.ndarray, quantity: str) -> ModeShapes:
        """The influence lines of ``quantity`` (``"displacement"`` [m/N] or ``"curvature"``
        [1/(N m^2)]) at the points ``sensors_m`` [m], as shapes of the load position whose
        columns are the sensors."""
        return _SimplySupportedLines(self, np.asarray(sensors_m, dtype=float), quantity)

    def scaled(self, stiffness_factor: float) -> SimplySupportedInfluence:
        """The lines of the spans with ``EI`` multiplied by ``stiffness_factor``."""
        return dataclasses.replace(
            self, flexural_rigidity_Nm2=self.flexural_rigidity_Nm2 * stiffness_factor
        )


@dataclass(frozen=True)
class _SimplySupportedLines:
    """Influence lines of :class:`SimplySupportedInfluence` at fixed sensor points."""

    spans: SimplySupportedInfluence
    sensors_m: np.ndarray
    quantity: str

    def __post_init__(self) -> None:
        if self.quantity not in ("displacement", "curvature"):
            raise ValueError(f"quantity = {self.quantity!r}: use 'displacement' or 'curvature'")

    @property
    def n_modes(self) -> int:
        return int(self.sensors_m.size)

    @property
    def breakpoints_m(self) -> np.ndarray:
        """Span ends and sensors [m]: the lines are cubics between them and zero outside
        (what :func:`spread_shapes` spreads exactly)."""
        sp = self.spans
        return np.unique(
            np.concatenate([sp.span_start_m, sp.span_start_m + sp.span_length_m, self.sensors_m])
        )

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Influence values at load positions ``s`` (len(s), n_sensors); slopes not given
        (zeros)."""
        sp = self.spans
        s = np.asarray(s, dtype=float)
        starts, lengths = sp.span_start_m, sp.span_length_m
        # span of each sensor (the first that holds it) and of each load
        j = np.argmax(
            (self.sensors_m[:, None] >= starts - 1e-12)
            & (self.sensors_m[:, None] <= starts + lengths + 1e-12),
            axis=1,
        )
        length = lengths[j]
        x = self.sensors_m - starts[j]  # (ns,)
        a = s[:, None] - starts[j]  # (nl, ns)
        on = (a >= 0.0) & (a <= length)
        b = length - a
        left = x <= a  # sensor left of the load
        ei = sp.flexural_rigidity_Nm2
        if self.quantity == "curvature":
            g = np.where(left, -b * x, -a * (length - x)) / (ei * length)
        else:
            xr = length - x
            g = np.where(
                left,
                b * x * (length**2 - b**2 - x**2),
                a * xr * (length**2 - a**2 - xr**2),
            ) / (6.0 * ei * length)
        g = g * on
        return g, np.zeros_like(g)


@dataclass(frozen=True)
class ModalModel:
    """Modal description of a bridge for modal superposition.

    The modal equations are ``m_n q_n'' + 2 zeta_n omega_n m_n q_n' + omega_n^2 m_n q_n = Q_n``
    with ``Q_n = sum_i phi_n(s_i) F_i`` for vertical contact forces ``F_i`` [N] (upward positive)
    applied at arc lengths ``s_i``; the vertical deck displacement is ``w(s) = sum phi_n(s) q_n``.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n_modes,)
        Natural frequencies [Hz].
    modal_masses_kg : ndarray, shape (n_modes,)
        Generalized masses ``int m phi_n^2 ds`` for the shapes as given [kg].
    damping_ratios : ndarray, shape (n_modes,)
        Modal damping ratios [-].
    vertical : ModeShapes
        Vertical mode shapes along the running surface [m per unit q].
    lateral : ModeShapes or None
        Lateral mode shapes (track-frame y, to the left) [m per unit q]; ``None`` if the model
        is vertical only.
    torsion : ModeShapes or None
        Rotation about the track tangent [rad per unit q]; ``None`` if not modelled.
    sensors_m : dict[str, float]
        Named sensor points (arc length [m]), e.g. ``{"span1_midspan": 12.5}``.
    descriptions : tuple[str, ...]
        A short description per mode (e.g. ``"span 1 vertical bending 2"``).
    length_m : float
        Total length of the bridge [m] (contacts beyond it are on rigid ground).
    source : str
        Where the model comes from.
    flexural_rigidity_Nm2 : float or None
        Vertical bending stiffness ``EI`` [N m^2] where the model knows it (the sensor moment
        ``M = EI w''``), else ``None``.
    static_influence : object or None
        Static influence lines of the deck (an object with ``lines(sensors_m, quantity)`` and
        ``scaled(stiffness_factor)``, e.g. :class:`SimplySupportedInfluence`): what the static
        correction (mode-acceleration method) needs; ``None`` if the model has none.
    strain_fibres_m : dict[str, float]
        Output request: strain fibre height ``z`` [m] above the neutral axis (negative below)
        per sensor name; the bridge systems log strain (and moment) there.
    static_correction : bool
        Output request: sensor displacements, curvatures, strains and moments with the static
        correction (:mod:`vbi.systems.bridge_sensors`).
    load_spread : LoadSpread or None
        How the rail and sleepers spread a contact force onto the deck
        (:mod:`vbi.track.load_spread`); ``None``: point loads. The contacts load the deck and
        see it through :attr:`contact_vertical`; sensors stay at their points.
    contact_shapes : ModeShapes or None
        The running surface's own vertical shapes where it is not the deck (a track on elastic
        layers, :mod:`bridges.slab_track`: the rail), the shapes the contacts see and load
        (:attr:`contact_vertical`); ``None``: the deck (:attr:`vertical`).
    sensor_layers : dict[str, ModeShapes]
        Sensors that read another layer than the deck (a rail or a slab,
        :mod:`bridges.slab_track`): sensor name -> the shapes it reads (:meth:`sensor_rows`); the
        others read :attr:`vertical`.
    """

    frequencies_hz: np.ndarray
    modal_masses_kg: np.ndarray
    damping_ratios: np.ndarray
    vertical: ModeShapes
    sensors_m: dict[str, float] = field(default_factory=dict)
    descriptions: tuple[str, ...] = ()
    length_m: float = 0.0
    source: str = ""
    lateral: ModeShapes | None = None
    torsion: ModeShapes | None = None
    flexural_rigidity_Nm2: float | None = None
    static_influence: object | None = None
    strain_fibres_m: dict[str, float] = field(default_factory=dict)
    static_correction: bool = False
    load_spread: LoadSpread | None = None
    contact_shapes: ModeShapes | None = None
    sensor_layers: dict = field(default_factory=dict)

    def sensor_rows(self, names: list[str]) -> np.ndarray:
        """Vertical shape rows (len(names), n_modes) [m per unit q] of the named sensors, each
        from its layer (:attr:`sensor_layers`, else :attr:`vertical`)."""
        out = np.zeros((len(names), self.n_modes))
        groups: dict[int, list[int]] = {}
        for i, k in enumerate(names):
            groups.setdefault(id(self.sensor_layers.get(k, self.vertical)), []).append(i)
        for rows in groups.values():
            shapes = self.sensor_layers.get(names[rows[0]], self.vertical)
            out[rows] = shapes.evaluate(np.array([self.sensors_m[names[i]] for i in rows]))[0]
        return out

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.size)

    @property
    def contact_vertical(self) -> ModeShapes:
        """The vertical shapes a contact force acts through (and the deck displacement a wheel
        sees): :attr:`vertical` for point loads, else ``sum_j w_j vertical(s + d_j)``
        (:attr:`load_spread`, by :func:`spread_shapes`, once per model)."""
        spread = self.load_spread
        if self.contact_shapes is not None:
            if spread is not None:
                raise ValueError("a load spread on a model with its own contact shapes")
            return self.contact_shapes
        if spread is None:
            return self.vertical
        cached = self.__dict__.get("_contact_vertical")
        if cached is None or cached[0] is not spread:
            cached = (spread, spread_shapes(self.vertical, spread, self.length_m))
            object.__setattr__(self, "_contact_vertical", cached)
        return cached[1]

    def with_load_spread(self, spread: LoadSpread | None) -> ModalModel:
        """The same model with contact forces spread by ``spread`` (``None``: point loads)."""
        if spread is None and self.load_spread is None:
            return self
        return dataclasses.replace(self, load_spread=spread)

    @property
    def omegas(self) -> np.ndarray:
        """Natural circular frequencies [rad/s]."""
        return 2.0 * np.pi * self.frequencies_hz

    def truncated(self, n_modes: int) -> ModalModel:
        """The model with only its first ``n_modes`` modes (the model's order is kept)."""
        if not 1 <= n_modes <= self.n_modes:
            raise ValueError(
                f"n_modes = {n_modes} is out of range: this bridge has {self.n_modes} modes "
                f"(allowed 1..{self.n_modes})"
            )
        return dataclasses.replace(
            self,
            frequencies_hz=self.frequencies_hz[:n_modes],
            modal_masses_kg=self.modal_masses_kg[:n_modes],
            damping_ratios=self.damping_ratios[:n_modes],
            vertical=_truncate_shapes(self.vertical, n_modes),
            lateral=None if self.lateral is None else _truncate_shapes(self.lateral, n_modes),
            torsion=None if self.torsion is None else _truncate_shapes(self.torsion, n_modes),
            contact_shapes=None
            if self.contact_shapes is None
            else _truncate_shapes(self.contact_shapes, n_modes),
            sensors_m=dict(self.sensors_m),
            sensor_layers={k: _truncate_shapes(v, n_modes) for k, v in self.sensor_layers.items()},
            descriptions=tuple(self.descriptions[:n_modes]),
        )

    def with_damping(self, damping_ratios: np.ndarray) -> ModalModel:
        """The same model with other modal damping ratios."""
        z = np.broadcast_to(np.asarray(damping_ratios, dtype=float), self.frequencies_hz.shape)
        return dataclasses.replace(self, damping_ratios=z.copy())

    def scaled(self, *, stiffness_factor: float = 1.0, mass_factor: float = 1.0) -> ModalModel:
        """The same bridge with its stiffness and mass multiplied by factors.

        With ``K -> f_k K`` and ``M -> f_m M`` the mode shapes are unchanged, the modal masses
        become ``f_m m_n`` and the circular frequencies ``sqrt(f_k / f_m) omega_n`` (the
        generalized eigenproblem ``K phi = omega^2 M phi``); modal damping ratios are kept.
        The static response to a load scales by ``1 / f_k`` (the static influence lines and
        ``EI`` follow).

        Parameters
        ----------
        stiffness_factor, mass_factor : float
            ``f_k`` and ``f_m`` [-], > 0.

        Raises
        ------
        ValueError
            A factor that is not a finite number > 0.
        """
        for key, f in (("stiffness_factor", stiffness_factor), ("mass_factor", mass_factor)):
            if not (np.isfinite(f) and f > 0):
                raise ValueError(f"{key} = {f!r} is out of range: allowed > 0")
        if stiffness_factor == 1.0 and mass_factor == 1.0:
            return self
        ei, influence = self.flexural_rigidity_Nm2, self.static_influence
        return dataclasses.replace(
            self,
            frequencies_hz=self.frequencies_hz * np.sqrt(stiffness_factor / mass_factor),
            modal_masses_kg=self.modal_masses_kg * mass_factor,
            flexural_rigidity_Nm2=None if ei is None else ei * stiffness_factor,
            static_influence=None if influence is None else influence.scaled(stiffness_factor),
            source=f"{self.source} (stiffness x {stiffness_factor:g}, mass x {mass_factor:g})",
        )

    def with_sensors(self, sensors_m: dict[str, float]) -> ModalModel:
        """The same model with extra (or replaced) named sensor points."""
        return dataclasses.replace(self, sensors_m={**self.sensors_m, **sensors_m})

    def with_strain_output(
        self, fibres_m: dict[str, float], *, static_correction: bool = False
    ) -> ModalModel:
        """The same model asking the bridge systems for strain at the fibres ``fibres_m``
        (sensor name -> ``z`` [m] above the neutral axis) and, optionally, the static
        correction of the sensor outputs.

        Raises
        ------
        ValueError
            A fibre on a name not in :attr:`sensors_m`, strain asked of shapes without
            curvatures, or the static correction of a model without influence lines.
        """
        unknown = sorted(set(fibres_m) - set(self.sensors_m))
        if unknown:
            raise ValueError(
                f"strain fibre on {unknown[0]!r}, which is not a sensor of the bridge "
                f"(sensors: {', '.join(self.sensors_m) or 'none'})"
            )
        if fibres_m and not has_curvature(self.vertical):
            raise ValueError(
                f"strain output needs curvatures of the mode shapes; this model's "
                f"{type(self.vertical).__name__} gives none ({self.source})"
            )
        if static_correction and self.static_influence is None:
            raise ValueError(
                f"the static correction needs static influence lines; this model has none "
                f"({self.source})"
            )
        return dataclasses.replace(
            self, strain_fibres_m=dict(fibres_m), static_correction=bool(static_correction)
        )


#: a continuous kernel's spread shapes are tabulated this far beyond the deck, in kernel
#: lengths (the Winkler kernel is below 1e-9 of its peak there)
SPREAD_TABLE_REACH = 21.0

#: grid points of the spread table per kernel length
SPREAD_TABLE_DENSITY = 8

#: the spread table's finest spacing [m]: a kernel far shorter than a millimetre (a fit's
#: finite-difference step from a point load, 1e-4 m) would otherwise ask for millions of grid
#: points and gigabytes per worker (the Lerelva loop: 2.9 GB per worker and 30 s per run at
#: 1e-4 m); a millimetre smooths the point load's kinks only within a millimetre of them
SPREAD_TABLE_MIN_SPACING_M = 1e-3


#: spread tables kept per process (:func:`spread_shapes`), the most recently used
SPREAD_MEMO_SIZE = 16
_SPREAD_MEMO: OrderedDict[str, ModeShapes] = OrderedDict()


def _spread_key(shapes: ModeShapes, spread: LoadSpread, length_m: float) -> str | None:
    """A digest of everything a continuous spread table depends on (``None``: not kept)."""
    if isinstance(shapes, SineModeShapes):
        arrays = (shapes.span_start_m, shapes.span_length_m, shapes.wavenumber_per_m)
    elif isinstance(shapes, TabulatedModeShapes):
        arrays = (shapes.s_m, shapes.values, shapes.slopes, np.array([shapes.taper_m]))
    else:
        return None
    h = hashlib.sha256(type(shapes).__name__.encode())
    extra = np.array([spread.length_m, spread.reach_m, float(length_m)], dtype=float)
    for a in (*arrays, spread.offsets_m, spread.weights, extra):
        a = np.ascontiguousarray(a, dtype=float)
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    h.update(spread.kernel.encode())
    return h.hexdigest()


def spread_shapes(shapes: ModeShapes, spread: LoadSpread, length_m: float = 0.0) -> ModeShapes:
    """:func:`spread_table`, kept per process for the last :data:`SPREAD_MEMO_SIZE` inputs
    (the passages of one bridge, and the loop's runs that change only the vehicle, share
    their tables; keyed by a digest of the shapes' arrays and the kernel)."""
    key = _spread_key(shapes, spread, length_m) if spread.smooth else None
    if key is None:
        return spread_table(shapes, spread, length_m)
    table = _SPREAD_MEMO.get(key)
    if table is None:
        table = spread_table(shapes, spread, length_m)
        _SPREAD_MEMO[key] = table
        while len(_SPREAD_MEMO) > SPREAD_MEMO_SIZE:
            _SPREAD_MEMO.popitem(last=False)
    else:
        _SPREAD_MEMO.move_to_end(key)
    return table


def spread_table(shapes: ModeShapes, spread: LoadSpread, length_m: float = 0.0) -> ModeShapes:
    """Any point-load shapes ``f(s)`` (mode shapes, or influence lines tabulated as
    :class:`TabulatedModeShapes` with one column per quantity) as the shapes of the load
    spread by ``spread``: ``sum_j w_j f(s + d_j)``, the one route of the contacts' shapes
    (:attr:`ModalModel.contact_vertical`), so that a static correction spreads its influence
    lines exactly as the modes.

    A kernel of a few points (EN 1991-2's sleepers) is evaluated directly
    (:class:`vbi.track.load_spread.DiscreteSpreadShapes`). A continuous kernel (Winkler) is
    tabulated as cubic Hermite values and slopes on a grid of :data:`SPREAD_TABLE_DENSITY`
    points per kernel length (at most one per :data:`SPREAD_TABLE_MIN_SPACING_M`) over the
    deck and :data:`SPREAD_TABLE_REACH` kernel lengths beyond it; in closed form for sine modes
    (:func:`vbi.track.load_spread.winkler_sine_shapes`), piece by piece for a table
    (:func:`vbi.track.load_spread.winkler_hermite_values`) and for shapes that are cubics
    between their ``breakpoints_m`` (the closed-form influence lines of
    :class:`SimplySupportedInfluence`), by the kernel's rule otherwise. On
    a 4.17 m panel (120 modes) the moment under the load is within 1e-6 of its peak of the
    closed-form convolution (tests/vbi/test_load_spread.py).

    Parameters
    ----------
    shapes : ModeShapes
        The point-load shapes.
    spread : LoadSpread
        The kernel's rule.
    length_m : float
        Where shapes other than sines and tables vanish: outside ``[0, length_m]`` [m].
    """
    if not spread.smooth:
        return DiscreteSpreadShapes(shapes, spread)
    lo, hi = _support(shapes, length_m)
    reach = max(SPREAD_TABLE_REACH * spread.length_m, spread.reach_m)
    spacing = max(spread.length_m / SPREAD_TABLE_DENSITY, SPREAD_TABLE_MIN_SPACING_M)
    n = int(np.ceil((hi - lo + 2.0 * reach) / spacing)) + 1
    grid = np.linspace(lo - reach, hi + reach, n)
    if isinstance(shapes, SineModeShapes) and spread.kernel == "winkler":
        values, slopes = WinklerSineShapes(shapes, spread.length_m).evaluate(grid)
    elif isinstance(shapes, TabulatedModeShapes) and spread.kernel == "winkler":
        values, slopes = winkler_hermite_values(
            shapes.s_m, shapes.values, shapes.slopes, shapes.taper_m, spread.length_m, grid
        )
    elif getattr(shapes, "breakpoints_m", None) is not None and spread.kernel == "winkler":
        # cubic between known breakpoints (closed-form influence lines): exact pieces
        pieces = hermite_pieces(lambda s: shapes.evaluate(s)[0], shapes.breakpoints_m)
        values, slopes = winkler_hermite_pieces(*pieces, spread.length_m, grid)
    else:
        values, slopes = tabulated_spread_values(shapes, spread, grid)
    return TabulatedModeShapes(grid, values, slopes, taper_m=spread.length_m)


def _support(shapes: ModeShapes, length_m: float) -> tuple[float, float]:
    """Arc lengths [m] outside which ``shapes`` vanish: the spans of sine modes, a table's
    grid and tapers, else ``[0, length_m]``."""
    if isinstance(shapes, SineModeShapes):
        return float(shapes.span_start_m.min()), float(
            (shapes.span_start_m + shapes.span_length_m).max()
        )
    if isinstance(shapes, TabulatedModeShapes):
        return float(shapes.s_m[0] - shapes.taper_m), float(shapes.s_m[-1] + shapes.taper_m)
    return 0.0, float(length_m)


def _truncate_shapes(shapes: ModeShapes, n: int) -> ModeShapes:
    if isinstance(shapes, SineModeShapes):
        return SineModeShapes(
            shapes.span_start_m[:n], shapes.span_length_m[:n], shapes.wavenumber_per_m[:n]
        )
    if isinstance(shapes, TabulatedModeShapes):
        curv = None if shapes.curvatures is None else shapes.curvatures[:, :n]
        return TabulatedModeShapes(
            shapes.s_m, shapes.values[:, :n], shapes.slopes[:, :n], shapes.taper_m, curv
        )
    raise TypeError(f"cannot truncate mode shapes of type {type(shapes).__name__}")


def rayleigh_damping_ratios(omegas: np.ndarray, alpha: float, beta: float) -> np.ndarray:
    """Modal damping ratios of Rayleigh damping ``C = alpha M + beta K``.

    ``zeta_n = alpha / (2 omega_n) + beta omega_n / 2`` for circular frequencies ``omegas``
    [rad/s], ``alpha`` [1/s] and ``beta`` [s].
    """
    w = np.asarray(omegas, dtype=float)
    return alpha / (2.0 * w) + beta * w / 2.0


def rayleigh_coefficients(
    f1_hz: float, zeta1: float, f2_hz: float, zeta2: float
) -> tuple[float, float]:
    """Rayleigh coefficients ``(alpha [1/s], beta [s])`` giving ``zeta1`` at ``f1`` and
    ``zeta2`` at ``f2`` (Chopra, *Dynamics of Structures*, eq. 11.4.9)."""
    if not (f1_hz > 0 and f2_hz > 0 and f1_hz != f2_hz):
        raise ValueError(
            f"Rayleigh frequencies must be positive and distinct, got {f1_hz}, {f2_hz}"
        )
    w1, w2 = 2 * np.pi * f1_hz, 2 * np.pi * f2_hz
    a = np.array([[1 / (2 * w1), w1 / 2], [1 / (2 * w2), w2 / 2]])
    alpha, beta = np.linalg.solve(a, [zeta1, zeta2])
    return float(alpha), float(beta)


def simply_supported_beam(
    *,
    spans_m: list[float] | tuple[float, ...],
    youngs_modulus_Pa: float,
    second_moment_m4: float,
    mass_per_length_kg_per_m: float,
    n_modes: int,
    damping_ratio: float = 0.0,
) -> ModalModel:
    """Analytic Euler-Bernoulli modes of a line of simply supported spans.

    Each span of length ``L`` has modes ``sin(n pi x / L)`` with circular frequency
    ``omega_n = (n pi / L)^2 sqrt(EI / m)`` and modal mass ``m L / 2`` (Fryba 1999, eq. 1.13).
    The modes of all spans are merged and sorted by frequency; the first ``n_modes`` are kept.

    Parameters
    ----------
    spans_m : sequence of float
        Span lengths [m], laid end to end from s = 0.
    youngs_modulus_Pa : float
        Young's modulus E [Pa].
    second_moment_m4 : float
        Second moment of area I [m^4].
    mass_per_length_kg_per_m : float
        Mass per unit length m [kg/m].
    n_modes : int
        Number of modes kept.
    damping_ratio : float
        Modal damping ratio of every mode [-].

    Returns
    -------
    ModalModel
        Sensors ``span{k}_midspan`` at the middle of every span; curvatures ``-k^2 sin``,
        ``EI`` and the closed-form static influence lines (:class:`SimplySupportedInfluence`).
    """
    spans = np.asarray(spans_m, dtype=float)
    ei, m = youngs_modulus_Pa * second_moment_m4, mass_per_length_kg_per_m
    starts = np.concatenate([[0.0], np.cumsum(spans)[:-1]])
    n = np.arange(1, n_modes + 1)
    k_all = (n[None, :] * np.pi / spans[:, None]).ravel()
    span_idx = np.repeat(np.arange(spans.size), n_modes)
    order_all = np.tile(n, spans.size)
    omega_all = k_all**2 * np.sqrt(ei / m)
    keep = np.argsort(omega_all, kind="stable")[:n_modes]
    shapes = SineModeShapes(starts[span_idx[keep]], spans[span_idx[keep]], k_all[keep])
    descriptions = tuple(f"span {span_idx[j] + 1} vertical bending {order_all[j]}" for j in keep)
    return ModalModel(
        frequencies_hz=omega_all[keep] / (2 * np.pi),
        modal_masses_kg=m * spans[span_idx[keep]] / 2.0,
        damping_ratios=np.full(n_modes, float(damping_ratio)),
        vertical=shapes,
        sensors_m={
            f"span{k + 1}_midspan": float(starts[k] + spans[k] / 2) for k in range(spans.size)
        },
        descriptions=descriptions,
        length_m=float(spans.sum()),
        flexural_rigidity_Nm2=float(ei),
        static_influence=SimplySupportedInfluence(starts, spans, float(ei)),
        source=(
            f"analytic simply supported Euler-Bernoulli spans {spans.tolist()} m, "
            f"EI = {ei:.6g} N m^2, m = {m:.6g} kg/m"
        ),
    )


def save_modal_table(model: ModalModel, path: str | Path, *, s_grid_m: np.ndarray) -> Path:
    """Write a modal model to ``.npz``, sampling its vertical shapes on ``s_grid_m`` [m]
    (their curvatures too, as ``vertical_curvature``, when the shapes give them; ``EI`` as
    ``flexural_rigidity_Nm2`` when known)."""
    grid = np.asarray(s_grid_m, dtype=float)
    phi, dphi = model.vertical.evaluate(grid)
    extra = {}
    if has_curvature(model.vertical):
        extra["vertical_curvature"] = model.vertical.curvature(grid)
    if model.flexural_rigidity_Nm2 is not None:
        extra["flexural_rigidity_Nm2"] = model.flexural_rigidity_Nm2
    path = Path(path)
    np.savez(
        path,
        **extra,
        frequencies_hz=model.frequencies_hz,
        modal_masses_kg=model.modal_masses_kg,
        damping_ratios=model.damping_ratios,
        s_m=np.asarray(s_grid_m, dtype=float),
        vertical=phi,
        vertical_slope=dphi,
        sensor_names=np.array(list(model.sensors_m), dtype=str),
        sensor_s_m=np.array(list(model.sensors_m.values()), dtype=float),
        descriptions=np.array(model.descriptions, dtype=str),
        length_m=model.length_m,
        source=model.source,
    )
    return path


def load_modal_table(path: str | Path) -> ModalModel:
    """Read a modal model written by :func:`save_modal_table` (keys documented there).

    Required arrays: ``frequencies_hz``, ``modal_masses_kg``, ``s_m``, ``vertical``
    (n_grid x n_modes); optional: ``damping_ratios``, ``vertical_slope``,
    ``vertical_curvature`` (n_grid x n_modes, [1/m^2]: needed for strain output),
    ``flexural_rigidity_Nm2`` (a scalar EI [N m^2]: needed for the moment), ``sensor_names``,
    ``sensor_s_m``, ``descriptions``, ``length_m``, ``source``.
    """
    path = Path(path)
    with np.load(path, allow_pickle=False) as data:
        missing = {"frequencies_hz", "modal_masses_kg", "s_m", "vertical"} - set(data.files)
        if missing:
            raise ValueError(f"modal table {path} lacks the arrays {sorted(missing)}")
        f = np.asarray(data["frequencies_hz"], dtype=float)
        masses = np.asarray(data["modal_masses_kg"], dtype=float)
        s = np.asarray(data["s_m"], dtype=float)
        values = np.asarray(data["vertical"], dtype=float)
        if "vertical_slope" in data.files:
            shapes = TabulatedModeShapes(s, values, np.asarray(data["vertical_slope"], float))
        else:
            shapes = TabulatedModeShapes.from_values(s, values)
        if "vertical_curvature" in data.files:
            curv = np.asarray(data["vertical_curvature"], dtype=float)
            shapes = dataclasses.replace(shapes, curvatures=curv)
        ei = float(data["flexural_rigidity_Nm2"]) if "flexural_rigidity_Nm2" in data.files else None
        zeta = data["damping_ratios"] if "damping_ratios" in data.files else np.zeros_like(f)
        names = data["sensor_names"].tolist() if "sensor_names" in data.files else []
        s_sens = data["sensor_s_m"].tolist() if "sensor_s_m" in data.files else []
        desc = tuple(data["descriptions"].tolist()) if "descriptions" in data.files else ()
        length = float(data["length_m"]) if "length_m" in data.files else float(s[-1] - s[0])
        source = str(data["source"]) if "source" in data.files else str(path)
    return ModalModel(
        frequencies_hz=f,
        modal_masses_kg=masses,
        damping_ratios=np.asarray(zeta, dtype=float),
        vertical=shapes,
        sensors_m=dict(zip(names, s_sens, strict=True)),
        descriptions=desc,
        length_m=length,
        source=source,
        flexural_rigidity_Nm2=ei,
    )
