"""Bridge sensor quantities from modal coordinates: displacement, curvature, strain, moment.

Shared by :class:`~vbi.systems.modal_bridge.ModalBridge` and the fused
:class:`~vbi.systems.vertical_vbi.VerticalVbi` (numpy only, any leading axis of samples).

Sign convention: the deck displacement ``w`` is upward (the modal model's, forces on the deck
upward positive), so a sagging moment (tension below the neutral axis) has ``w'' > 0``. At a
fibre ``z`` above the neutral axis (negative below) the bending strain is
``epsilon = -z w''`` (tension positive) and the sagging moment is ``M = EI w''``.

Modes alone give ``Y = Psi q`` for a sensor quantity ``Y`` (displacement or curvature) with
rows ``Psi`` of the mode shapes (or their curvatures) at the sensor. The static correction
(mode-acceleration method, Craig and Kurdila 2006 sec. 14.5) replaces the retained modes'
quasi-static part by the exact quasi-static response to the current contact forces ``F``
(upward, at arc lengths ``s``)::

    Y = G(s) F + Psi (q - K^-1 Phi(s)^T F),     K = diag(m_n omega_n^2),

with ``G`` the static influence line of ``Y`` (the model's ``static_influence``). It is exact
for a static load with any number of modes; with modes alone a moment under a point load
converges only as ``1 / n^2``.

References
----------
.. [1] R. R. Craig, A. J. Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., Wiley,
   2006, sec. 14.5 (mode-acceleration method).
.. [2] A. K. Chopra, *Dynamics of Structures*, 4th ed., 2012, sec. 12.12 (static correction).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from bridges.modal_model import ModalModel, spread_shapes


class BridgeSensors:
    """Displacements at the model's named sensors, curvatures, strains and moments at the
    fibre sensors.

    Parameters
    ----------
    model : ModalModel
        The bridge (its ``sensors_m``; curvatures of its vertical shapes for strain output;
        ``static_influence`` for the static correction; ``flexural_rigidity_Nm2`` for moments).
    fibres_m : mapping of str to float, optional
        Height ``z`` [m] of the strain fibre above the neutral axis (negative below) for some
        of the model's sensors; default the model's ``strain_fibres_m``.
    static_correction : bool, optional
        Add the static correction (module docstring) to displacements and curvatures; default
        the model's ``static_correction``.

    Raises
    ------
    ValueError
        A fibre on a sensor the model does not have, strain asked of shapes without
        curvatures, or the static correction of a model without influence lines.
    """

    def __init__(
        self,
        model: ModalModel,
        *,
        fibres_m: Mapping[str, float] | None = None,
        static_correction: bool | None = None,
    ) -> None:
        fibres = dict(model.strain_fibres_m if fibres_m is None else fibres_m)
        if static_correction is None:
            static_correction = model.static_correction
        model = model.with_strain_output(fibres, static_correction=static_correction)  # checks
        self.names = list(model.sensors_m)
        self.strain_names = list(fibres)
        self.fibre_z_m = np.array([fibres[k] for k in self.strain_names], dtype=float)
        n = model.n_modes
        s_sens = np.array([model.sensors_m[k] for k in self.names], dtype=float)
        s_fib = np.array([model.sensors_m[k] for k in self.strain_names], dtype=float)
        self.phi = model.sensor_rows(self.names)
        self.psi = model.vertical.curvature(s_fib) if s_fib.size else np.zeros((0, n))
        self.flexural_rigidity_Nm2 = model.flexural_rigidity_Nm2
        self.static_correction = bool(static_correction)
        if self.static_correction:
            influence = model.static_influence
            self._inv_k = 1.0 / (model.modal_masses_kg * model.omegas**2)
            self._g_w = influence.lines(s_sens, "displacement")
            self._g_k = influence.lines(s_fib, "curvature") if s_fib.size else None
            if model.load_spread is not None:
                # the quasi-static part under the spread load, spread as the modes' shapes
                # phi_c are (ModalModel.contact_vertical)
                self._g_w, self._g_k = (
                    None if g is None else spread_shapes(g, model.load_spread, model.length_m)
                    for g in (self._g_w, self._g_k)
                )

    @property
    def has_moments(self) -> bool:
        """Whether moments are known (fibre sensors and ``EI`` given)."""
        return bool(self.strain_names) and self.flexural_rigidity_Nm2 is not None

    def _corrected(self, rows, lines, q, s, force, phi_c) -> np.ndarray:
        """``rows q`` plus the static correction (module docstring) for ``q`` (..., N), contact
        positions ``s`` and upward forces ``force`` (..., nc), shapes ``phi_c`` (..., nc, N)."""
        out = q @ rows.T
        if not self.static_correction or rows.shape[0] == 0:
            return out
        modal_static = np.einsum("...c,...cn->...n", force, phi_c) * self._inv_k
        g = lines.evaluate(np.reshape(s, -1))[0].reshape(*np.shape(s), rows.shape[0])
        return out - modal_static @ rows.T + np.einsum("...c,...cj->...j", force, g)

    def displacements(self, q, s=None, force=None, phi_c=None) -> np.ndarray:
        """Upward displacements [m] at the sensors (..., n_sensors)."""
        return self._corrected(self.phi, getattr(self, "_g_w", None), q, s, force, phi_c)

    def curvatures(self, q, s=None, force=None, phi_c=None) -> np.ndarray:
        """Curvatures ``w''`` [1/m] at the fibre sensors (..., n_fibres)."""
        return self._corrected(self.psi, getattr(self, "_g_k", None), q, s, force, phi_c)

    def strains(self, curvatures: np.ndarray) -> np.ndarray:
        """Bending strains ``-z w''`` [-] (tension positive) from :meth:`curvatures`."""
        return -self.fibre_z_m * curvatures

    def moments(self, curvatures: np.ndarray) -> np.ndarray:
        """Sagging moments ``EI w''`` [N m] from :meth:`curvatures`."""
        return self.flexural_rigidity_Nm2 * curvatures
