"""Static influence lines of a finite-element line model on its running-surface stations.

The static correction of the sensor outputs (:mod:`vbi.systems.bridge_sensors`) needs the
quasi-static response of a sensor quantity to a unit point force anywhere on the running
surface. For a line model (:class:`~bridges.line.BridgeLine`, frame or shell) the force at
``s`` enters the FE model as the work-equivalent nodal load ``A^T W(s)^T`` of
:meth:`~bridges.running_sampler.RunningSurfaceSampler.load_vector` (``A`` the vertical
running-surface operator, ``W(s)`` the Hermite interpolation on the stations), so the static
vertical displacements of the stations under unit forces at the stations are the
*station flexibility*

    F = A K^-1 A^T            (n_stations x n_stations, symmetric, [m/N]),

one sparse factorization of the free-DOF stiffness and one solve per station. A sensor
quantity with station rows ``R`` (the interpolation ``W`` for the deflection; for the
curvature the linear interpolation of the span-wise second differences, as the modal
curvatures of :class:`~bridges.running_sampler.RunningSurfaceSampler`) has the influence
line ``W(s) F R^T``: tabulated like a mode shape. It is the all-modes limit of the modal
model's own static response, so the corrected sensor output of a static load is exact with
any number of modes.

References
----------
.. [1] R. R. Craig, A. J. Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., Wiley,
   2006, sec. 14.5 (mode-acceleration method: the static part from the flexibility).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse.linalg as spla

from bridges.modal_model import TabulatedModeShapes

if TYPE_CHECKING:
    from bridges.line import BridgeLine
    from bridges.running_sampler import RunningSurfaceSampler

__all__ = ["StationInfluence", "station_influence"]


@dataclass(frozen=True)
class StationInfluence:
    """Station flexibility of a line model and what turns it into influence lines.

    Attributes
    ----------
    s_m : ndarray, (n,)
        Running-surface stations [m].
    gradient : ndarray, (n, n)
        Span-wise slope operator (:meth:`RunningSurfaceSampler.slopes`).
    flexibility_m_per_N : ndarray, (n, n)
        ``F = A K^-1 A^T`` [m/N].
    taper_m : float
        End taper of the tabulated lines [m] (the modal shapes').
    stiffness_factor : float
        Factor on the stiffness (the flexibility is divided by it).
    """

    s_m: np.ndarray
    gradient: np.ndarray
    flexibility_m_per_N: np.ndarray
    taper_m: float
    stiffness_factor: float = 1.0

    def _rows(self, sensors_m: np.ndarray, quantity: str) -> np.ndarray:
        s = self.s_m
        n = s.size
        if quantity == "displacement":
            eye = TabulatedModeShapes(s, np.eye(n), self.gradient, self.taper_m)
            return eye.evaluate(sensors_m)[0]
        if quantity != "curvature":
            raise ValueError(f"quantity = {quantity!r}: use 'displacement' or 'curvature'")
        second = self.gradient @ self.gradient
        lin = TabulatedModeShapes(s, second, second, self.taper_m, curvatures=second)
        return lin.curvature(sensors_m)  # linear interpolation of the station rows

    def lines(self, sensors_m: np.ndarray, quantity: str) -> TabulatedModeShapes:
        """Influence lines of ``quantity`` (``"displacement"`` [m/N] or ``"curvature"``
        [1/(N m^2)]) at ``sensors_m`` [m], one column per sensor, per unit upward force."""
        rows = self._rows(np.asarray(sensors_m, dtype=float), quantity)
        values = self.flexibility_m_per_N @ rows.T / self.stiffness_factor
        return TabulatedModeShapes(self.s_m, values, self.gradient @ values, self.taper_m)

    def scaled(self, stiffness_factor: float) -> StationInfluence:
        """The lines with the stiffness multiplied by ``stiffness_factor``."""
        return dataclasses.replace(self, stiffness_factor=self.stiffness_factor * stiffness_factor)


def station_influence(line: BridgeLine, sampler: RunningSurfaceSampler) -> StationInfluence:
    """The :class:`StationInfluence` of ``line`` (module docstring): one sparse LU of the
    free-DOF stiffness, one solve per station."""
    stiffness, _ = line.model.assemble()
    free = line.model.free_dofs
    a = sampler.operators["vertical"][:, free]
    lu = spla.splu(stiffness[free][:, free].tocsc())
    z = lu.solve(np.asarray(a.T.todense()))
    flexibility = np.asarray(a @ z)
    return StationInfluence(
        sampler.s_m.copy(),
        sampler.slopes(np.eye(sampler.n_stations)),
        0.5 * (flexibility + flexibility.T),
        float(sampler.approach_m),
    )
