"""The contact frequency that limits an integrator taking the wheel-rail springs explicitly.

The exponential integrator (:mod:`vbi.exponential`) takes the bridge's (or track's) modes
exactly but the vehicle and its contact forces explicitly, as the classical RK4 does (Krogstad's
scheme is RK4 where the linear part vanishes). A stiff contact spring ``k`` between a wheel of
effective mass ``m_w`` and a running surface of effective mass ``m_r`` oscillates at::

    omega_c = sqrt(k (1 / m_w + 1 / m_r)),   zeta_c = c / (2 sqrt(k mu)),   1/mu = 1/m_w + 1/m_r

(the two-mass oscillator on the contact spring, ``mu`` the reduced mass; Zhai 2020, sec. 2.4,
the wheel-rail contact resonance), and the explicit step is stable while RK4's stability
polynomial ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24`` keeps ``|R(lambda h)| <= 1`` at the
oscillator's eigenvalues ``lambda`` (undamped: ``omega_c h <= 2 sqrt(2)``; real eigenvalues:
``2.785``; Hairer & Wanner, Solving ODEs II, sec. IV.2).

- ``k``: the law's tangent stiffness at the static wheel load ``P``; Hertz (seed 004 eq 1)
  ``k = 3/2 P^(1/3) / G`` (``G = C^(-2/3)``: ``k = 3/2 C^(2/3) P^(1/3)``).
- ``m_w``: ``1 / (T M^-1 T^T)_ii``, the vehicle's mass seen at contact ``i`` (the unsprung mass
  of a wheelset on its primary springs, which are soft beside ``k``).
- ``m_r``: ``1 / sum_n phi_n(s)^2 / m_n``, the running surface's modal mass at the contact
  point (a rail on pads: the rail's mass over about half the shortest wavelength its modes
  carry, so it falls as rail modes are added), the smallest along the run; infinite on rigid
  ground.

References
----------
.. [1] W. Zhai, Vehicle-Track Coupled Dynamics, Springer 2020, sec. 2.4 (wheel-rail contact).
.. [2] E. Hairer, G. Wanner, Solving Ordinary Differential Equations II, 2nd ed., sec. IV.2.
.. [3] Seed 004 eq 1 (Hertz wheel-rail contact).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vbi.contact.radial import RadialLaw

#: evaluate the mode shapes at this many points at a time (memory: points x modes x 16 bytes)
CHUNK_POINTS = 2000


def wheel_masses(mass: ArrayLike, contact_map: ArrayLike) -> NDArray[np.float64]:
    """Mass [kg] of the vehicle seen at each contact: ``1 / diag(T M^-1 T^T)``.

    Parameters
    ----------
    mass : array_like (n, n)
        The vehicle's mass matrix [kg, kg m^2].
    contact_map : array_like (nc, n)
        Contact displacement per DOF ``T`` [-, m].
    """
    t = np.asarray(contact_map, dtype=float)
    flex = np.einsum("ij,ij->i", t, np.linalg.solve(np.asarray(mass, dtype=float), t.T).T)
    return 1.0 / flex


def surface_mass(shapes, modal_masses_kg: ArrayLike, s_m: ArrayLike) -> float:
    """Smallest modal mass [kg] of the running surface at the points ``s_m``:
    ``1 / max_s sum_n phi_n(s)^2 / m_n`` (``inf`` where no mode moves the points).

    Parameters
    ----------
    shapes : ModeShapes
        The shapes the contacts see (``ModalModel.contact_vertical``).
    modal_masses_kg : array_like (n_modes,)
        Generalized masses ``m_n`` [kg].
    s_m : array_like
        Arc lengths [m] the contacts pass.
    """
    inv_m = 1.0 / np.asarray(modal_masses_kg, dtype=float)
    s = np.asarray(s_m, dtype=float).ravel()
    worst = 0.0
    for i in range(0, s.size, CHUNK_POINTS):
        phi = shapes.evaluate(s[i : i + CHUNK_POINTS])[0]
        worst = max(worst, float(np.max(phi**2 @ inv_m, initial=0.0)))
    return 1.0 / worst if worst > 0.0 else float("inf")


def contact_oscillators(
    law: RadialLaw,
    static_load_N: ArrayLike,
    wheel_mass_kg: ArrayLike,
    surface_mass_kg: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Per contact: tangent stiffness [N/m], circular frequency [rad/s] and damping ratio [-]
    of the wheel on its contact spring against the surface (see the module docstring).

    Parameters
    ----------
    law : RadialLaw
        The contact law (its tangent at the static deflection, its damping ``c``).
    static_load_N : array_like (nc,)
        Static wheel loads [N] (a contact without load has no Hertz stiffness).
    wheel_mass_kg : array_like (nc,)
        The vehicle's mass at each contact (:func:`wheel_masses`) [kg].
    surface_mass_kg : float
        The running surface's modal mass at the contact (:func:`surface_mass`) [kg].
    """
    p = np.maximum(np.asarray(static_load_N, dtype=float), 0.0)
    k = np.asarray(law.stiffness(law.static_deflection(p)), dtype=float)
    inv_mu = 1.0 / np.asarray(wheel_mass_kg, dtype=float) + 1.0 / surface_mass_kg
    omega = np.sqrt(k * inv_mu)
    c = np.broadcast_to(np.asarray(law.c, dtype=float), omega.shape)
    zeta = np.divide(c * inv_mu, 2.0 * omega, out=np.zeros_like(omega), where=omega > 0.0)
    return k, omega, zeta
