"""Physical mode shapes sampled along the running surface of a line model, as a modal model.

:class:`RunningSurfaceSampler` turns mode shapes on the global DOFs of a
:class:`~bridges.line.BridgeLine` (frame or shell) into the shapes the coupled simulation
evaluates at the moving contacts. It reads them through the line's sparse running-surface
operators (:meth:`bridges.line.RunningSurface.operators`), so the same code serves both
models:

* ``vertical`` = ``centre.vertical`` (mean of the two driving-tyre lines) [m per unit q],
* ``lateral`` = ``centre.lateral`` [m per unit q],
* ``torsion`` = ``centre.torsion`` (section rotation from the driving lines) [rad per unit q],

at the stations ``s`` of all spans in running order; and, per tyre line (``drive_left``,
``drive_right``, ``guide_left``, ``guide_right``), its vertical and lateral motion at the
contact point (:attr:`LineModalModel.contact_lines`).

Interpolation
    Between stations the shapes are cubic Hermite polynomials
    (:class:`~bridges.modal_model.TabulatedModeShapes`) with the slopes estimated *within each
    span* by second-order finite differences (``numpy.gradient``, one-sided at the girder
    ends), so a slope never straddles an expansion joint; across the joint gap the
    interpolant joins the two girder ends. At the stations the interpolant returns the
    operator values exactly. :meth:`RunningSurfaceSampler.weights` gives the interpolation as
    a matrix on the station values, so that a load on the full FE model can be made
    work-equivalent to the load the modal model sees (:meth:`RunningSurfaceSampler.load_vector`).

Curvatures
    The vertical shapes carry curvatures for strain output: the slopes differenced again
    within each span (second-order differences of the FE station values, one-sided at the
    girder ends), interpolated linearly between stations.

Sensors
    One named sensor per span, ``span{k}_midspan`` (the name the other modal models and
    :func:`vbi.results.summarize` use), at the station of the line's mid-span
    :class:`~bridges.line.SensorPoint` ``span{k}_mid`` (a grid point, so the sensor reads the
    operator row exactly).

References
----------
.. [1] A. K. Chopra, *Dynamics of Structures*, 4th ed., Prentice Hall, 2012, ch. 12-13 (modal
   superposition, modal forces ``phi_n(s)^T F``).
.. [2] F. N. Fritsch, R. E. Carlson, "Monotone piecewise cubic interpolation", SIAM J. Numer.
   Anal. 17(2), 1980, 238-246 (cubic Hermite form).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from bridges.modal_model import ModalModel, TabulatedModeShapes

if TYPE_CHECKING:
    from bridges.line import BridgeLine

__all__ = ["DIRECTIONS", "LineModalModel", "RunningSurfaceSampler", "midspan_sensor_stations"]

#: Centreline quantities of the modal model and the operator rows they come from.
DIRECTIONS: dict[str, str] = {
    "vertical": "centre.vertical",
    "lateral": "centre.lateral",
    "torsion": "centre.torsion",
}
_LINE_COMPONENTS = ("vertical", "lateral")


def midspan_sensor_stations(line: BridgeLine) -> dict[str, int]:
    """The line's own sensors by name, each with its row in the running-surface operators:
    ``span<k>_midspan`` (the :class:`~bridges.modal_model.ModalModel` convention, and
    :mod:`vbi.results`' named peaks). Known from the mesh alone, before any reduction."""
    return {f"span{p.span + 1}_midspan": int(p.station) for p in line.sensors.values()}


def _truncate(shapes: TabulatedModeShapes, n: int) -> TabulatedModeShapes:
    return TabulatedModeShapes(
        shapes.s_m, shapes.values[:, :n], shapes.slopes[:, :n], shapes.taper_m
    )


@dataclass(frozen=True)
class LineModalModel(ModalModel):
    """A :class:`~bridges.modal_model.ModalModel` of a line that also carries the tyre lines.

    Attributes
    ----------
    contact_lines : dict of str to TabulatedModeShapes
        ``"<line>.<vertical|lateral>"`` (e.g. ``"guide_left.lateral"``): motion of the contact
        point of each tyre line along the track-frame direction [m per unit q], on the same
        stations as ``vertical``.
    """

    contact_lines: dict[str, TabulatedModeShapes] = field(default_factory=dict)

    def truncated(self, n_modes: int) -> LineModalModel:
        """The model with only its first ``n_modes`` modes (contact lines included)."""
        base = ModalModel.truncated(self, n_modes)
        return dataclasses.replace(
            base, contact_lines={k: _truncate(v, n_modes) for k, v in self.contact_lines.items()}
        )


class RunningSurfaceSampler:
    """Sample mode shapes of a line model along its running surface.

    The instance is a ``bridges.cms_result.Sampler`` (``sampler(shapes)`` returns
    ``{"vertical" | "lateral" | "torsion": (s [m], values (n_stations, n_modes))}``), so it
    also works with :meth:`bridges.cms_result.ReducedModel.modal_model`.

    Parameters
    ----------
    line : BridgeLine
        The line (frame or shell model) whose DOFs the shapes live on.
    lines : sequence of str, optional
        Tyre lines sampled for :attr:`LineModalModel.contact_lines` (default all of
        ``line.running.lines``).

    Attributes
    ----------
    s_m : ndarray, shape (n_stations,)
        Stations [m], strictly increasing over the spans.
    span : ndarray of int, shape (n_stations,)
        Span index (0-based) of each station.
    operators : dict of str to scipy.sparse.csr_matrix
        ``"vertical"``, ``"lateral"``, ``"torsion"`` and ``"<line>.<component>"`` rows,
        shape (n_stations, n_dofs).
    sensors_m : dict of str to float
        Mid-span sensor stations [m].
    sensor_stations : dict of str to int
        Row of each sensor in the operators.
    length_m : float
        Length of the line, first pier to last pier [m].
    approach_m : float
        Length of the rigid approach spans beyond the ends (the shorter end span) [m]: the
        shapes' end taper (:meth:`tabulate`).
    """

    def __init__(self, line: BridgeLine, *, lines: Sequence[str] | None = None) -> None:
        ops = line.running.operators(line.n_dofs)
        names = list(line.running.lines) if lines is None else list(lines)
        unknown = sorted(set(names) - set(line.running.lines))
        if unknown:
            raise ValueError(f"unknown running lines {unknown}; known {list(line.running.lines)}")
        self.s_m = np.asarray(line.running.s_m, dtype=float)
        self.span = np.asarray(line.running.lines["drive_left"].span)
        self.n_dofs = int(line.n_dofs)
        self.operators: dict[str, sp.csr_matrix] = {k: ops[v] for k, v in DIRECTIONS.items()}
        for name in names:
            for comp in _LINE_COMPONENTS:
                self.operators[f"{name}.{comp}"] = ops[f"{name}.{comp}"]
        self.line_names = names
        self.sensor_stations = midspan_sensor_stations(line)
        self.sensors_m = {k: float(self.s_m[i]) for k, i in self.sensor_stations.items()}
        self.length_m = float(line.spec.pier_stations_m[-1])
        spans = line.spec.spans
        self.approach_m = float(min(spans[0].length_m, spans[-1].length_m))
        self._gradient = self._gradient_matrix()

    @property
    def n_stations(self) -> int:
        """Number of stations."""
        return int(self.s_m.size)

    def _gradient_matrix(self) -> np.ndarray:
        """``G`` with ``slopes = G @ values``: second-order differences within each span."""
        n = self.n_stations
        G = np.zeros((n, n))
        for k in np.unique(self.span):
            idx = np.flatnonzero(self.span == k)
            s = self.s_m[idx]
            order = 2 if idx.size > 2 else 1
            G[np.ix_(idx, idx)] = np.gradient(np.eye(idx.size), s, axis=0, edge_order=order)
        return G

    def slopes(self, values: np.ndarray) -> np.ndarray:
        """Slopes ``d phi / ds`` [1/m] of station values (n_stations, ...), span by span."""
        v = np.asarray(values, dtype=float)
        return (self._gradient @ v.reshape(self.n_stations, -1)).reshape(v.shape)

    def tabulate(self, values: np.ndarray) -> TabulatedModeShapes:
        """Interpolable shapes from station values (n_stations, n_modes).

        Beyond the line's ends the shapes ramp linearly to zero over ``approach_m``, the
        length of an end span: the line continues onto a rigid approach span hinged on the
        end pier's cap and on fixed ground at its far end, so the running surface there
        follows the cap's motion with a linear decay (no kink where a tyre leaves the line).
        """
        v = np.asarray(values, dtype=float)
        return TabulatedModeShapes(self.s_m, v, self.slopes(v), taper_m=self.approach_m)

    def weights(self, s_m: ArrayLike) -> np.ndarray:
        """Interpolation matrix ``W`` with ``phi(s) = W @ phi(stations)``.

        Parameters
        ----------
        s_m : array_like, shape (n,)
            Arc lengths [m]; rows outside the stations are zero (off the bridge).

        Returns
        -------
        ndarray, shape (n, n_stations)
        """
        s = np.atleast_1d(np.asarray(s_m, dtype=float))
        eye = TabulatedModeShapes(self.s_m, np.eye(self.n_stations), self._gradient)
        return eye.evaluate(s)[0]

    def load_vector(self, s_m: float, force_N: float, *, direction: str = "vertical") -> np.ndarray:
        """Nodal load of a point force on the running-surface centreline.

        Work-equivalent to the modal model: ``F = force W(s) A`` with ``A`` the operator rows
        of ``direction``, so that ``phi^T F = force phi_direction(s)`` for every shape.

        Parameters
        ----------
        s_m : float
            Arc length of the force [m].
        force_N : float
            Force along the track-frame ``direction`` [N] (a moment [N m] for ``"torsion"``).
        direction : str
            ``"vertical"``, ``"lateral"``, ``"torsion"`` or ``"<line>.<component>"``.

        Returns
        -------
        ndarray, shape (n_dofs,)
        """
        A = self.operators[direction]
        return force_N * np.asarray(A.T @ self.weights([s_m])[0]).ravel()

    def __call__(self, shapes: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """``{"vertical" | "lateral" | "torsion": (s [m], values (n_stations, n_modes))}``."""
        phi = np.asarray(shapes, dtype=float)
        phi = phi[:, None] if phi.ndim == 1 else phi
        return {k: (self.s_m, np.asarray(self.operators[k] @ phi)) for k in DIRECTIONS}

    def modal_model(
        self,
        frequencies_hz: ArrayLike,
        shapes: np.ndarray,
        *,
        damping_ratios: ArrayLike = 0.0,
        modal_masses_kg: ArrayLike = 1.0,
        descriptions: Sequence[str] = (),
        sensors_m: Mapping[str, float] | None = None,
        source: str = "",
    ) -> LineModalModel:
        """The modal model of the given modes.

        Parameters
        ----------
        frequencies_hz : array_like, shape (n_modes,)
            Natural frequencies [Hz].
        shapes : ndarray, shape (n_dofs, n_modes)
            Mode shapes on the line's global DOFs [m, rad per unit q].
        damping_ratios : array_like, shape (n_modes,) or scalar
            Modal damping ratios [-].
        modal_masses_kg : array_like, shape (n_modes,) or scalar
            Generalized masses ``phi^T M phi`` of ``shapes`` [kg] (1 for mass-normalized).
        descriptions : sequence of str
            One label per mode.
        sensors_m : mapping, optional
            Sensor stations [m] (default: the mid-span sensors).
        source : str
            Provenance text.

        Returns
        -------
        LineModalModel
        """
        f = np.asarray(frequencies_hz, dtype=float).ravel()
        phi = np.asarray(shapes, dtype=float)
        if phi.shape != (self.n_dofs, f.size):
            raise ValueError(f"shapes {phi.shape} must be (n_dofs={self.n_dofs}, {f.size})")
        tabs = {k: self.tabulate(v) for k, (_, v) in self(phi).items()}
        # vertical curvatures (strain output): the slopes' second-order differences within
        # each span, from the station values of the FE shapes (second order in the spacing)
        vertical = tabs["vertical"]
        tabs["vertical"] = dataclasses.replace(vertical, curvatures=self.slopes(vertical.slopes))
        lines = {}
        for name in self.line_names:
            for comp in _LINE_COMPONENTS:
                key = f"{name}.{comp}"
                lines[key] = self.tabulate(np.asarray(self.operators[key] @ phi))
        return LineModalModel(
            frequencies_hz=f.copy(),
            modal_masses_kg=np.broadcast_to(np.asarray(modal_masses_kg, float), f.shape).copy(),
            damping_ratios=np.broadcast_to(np.asarray(damping_ratios, float), f.shape).copy(),
            vertical=tabs["vertical"],
            lateral=tabs["lateral"],
            torsion=tabs["torsion"],
            sensors_m=dict(self.sensors_m if sensors_m is None else sensors_m),
            descriptions=tuple(descriptions),
            length_m=self.length_m,
            source=source,
            contact_lines=lines,
        )
