"""The Drake integrators a scenario may name, with their order of accuracy and whether they
control their error (``simulation.fixed_step = false``).

References
----------
.. [1] Drake ``IntegratorBase`` and ``ResetIntegratorFromFlags``
   (https://drake.mit.edu/doxygen_cxx/group__integrators.html).
"""

from __future__ import annotations

import numpy as np

from vbi.config import ScenarioError

INTEGRATORS = (
    "runge_kutta2",
    "runge_kutta3",
    "runge_kutta5",
    "bogacki_shampine3",
    "explicit_euler",
    "semi_explicit_euler",
    "implicit_euler",
    "radau1",
    "radau3",
    "velocity_implicit_euler",
    "exponential_rk4",
    "newmark",
)

#: Order of accuracy of each integrator in fixed-step mode (``exponential_rk4``:
#: :mod:`vbi.exponential`, ``newmark``: :mod:`vbi.newmark_vbi` with average acceleration;
#: linear vehicles only).
INTEGRATOR_ORDER = {
    "exponential_rk4": 4,
    "newmark": 2,
    "explicit_euler": 1,
    "semi_explicit_euler": 1,
    "runge_kutta2": 2,
    "runge_kutta3": 3,
    "bogacki_shampine3": 3,
    "runge_kutta5": 5,
    "implicit_euler": 1,
    "radau1": 1,
    "radau3": 3,
    "velocity_implicit_euler": 1,
}
ERROR_CONTROLLED = {
    "runge_kutta3",
    "runge_kutta5",
    "bogacki_shampine3",
    "implicit_euler",
    "radau1",
    "radau3",
    "velocity_implicit_euler",
}


#: Stability polynomials R(z) (coefficients of z^0, z^1, ...) of the explicit Runge-Kutta
#: integrators in fixed-step mode: one step of y' = lambda y gives y1 = R(lambda h) y0.
#: An s-stage method of order p = s has the truncated exponential; Drake's
#: ``RungeKutta5Integrator`` is Dormand-Prince 5(4), whose fifth-order solution adds
#: z^6 / 600 (Hairer, Norsett & Wanner, Solving ODEs I, 2nd ed., sec. II.5; Hairer & Wanner,
#: Solving ODEs II, sec. IV.2). ``bogacki_shampine3`` advances with its three-stage
#: third-order solution (the fourth stage is first-same-as-last).
STABILITY_POLYNOMIALS: dict[str, tuple[float, ...]] = {
    "explicit_euler": (1.0, 1.0),
    "runge_kutta2": (1.0, 1.0, 1 / 2),
    "runge_kutta3": (1.0, 1.0, 1 / 2, 1 / 6),
    "bogacki_shampine3": (1.0, 1.0, 1 / 2, 1 / 6),
    "runge_kutta5": (1.0, 1.0, 1 / 2, 1 / 6, 1 / 24, 1 / 120, 1 / 600),
    # not a Drake integrator: the explicit part of ``exponential_rk4`` (Krogstad's scheme is
    # the classical RK4 where its linear part vanishes: the vehicle and its contact springs)
    "runge_kutta4": (1.0, 1.0, 1 / 2, 1 / 6, 1 / 24),
}


def step_amplification(
    integrator: str, omega_rad_s: np.ndarray, zeta: np.ndarray, dt_s: float
) -> np.ndarray | None:
    """Growth factor per fixed step of the free oscillators ``x'' + 2 zeta w x' + w^2 x = 0``.

    The spectral radius of the one-step map of each oscillator (above 1: the integrator is
    unstable for that mode, whose amplitude grows by this factor every step).

    Parameters
    ----------
    integrator : str
        A name of ``INTEGRATORS``.
    omega_rad_s : ndarray
        Undamped circular frequencies w [rad/s].
    zeta : ndarray
        Damping ratios [-] (broadcast against ``omega_rad_s``).
    dt_s : float
        Fixed step h [s].

    Returns
    -------
    ndarray or None
        The growth factors, or ``None`` for an integrator that is stable for every damped
        oscillator (the implicit ones and ``exponential_rk4``, exact on the linear part).

    Notes
    -----
    Explicit Runge-Kutta: ``|R(lambda h)|`` at the eigenvalues
    ``lambda = w (-zeta +- sqrt(zeta^2 - 1))`` (:data:`STABILITY_POLYNOMIALS`). Drake's
    ``semi_explicit_euler`` updates the velocity first and the position with the new velocity,
    ``v1 = v0 + h (-w^2 x0 - 2 zeta w v0)``, ``x1 = x0 + h v1``: the spectral radius of that
    2 x 2 map (for ``zeta = 0`` it is 1 up to ``w h = 2``, above it grows).
    """
    w = np.asarray(omega_rad_s, dtype=float)
    z = np.broadcast_to(np.asarray(zeta, dtype=float), w.shape)
    root = np.sqrt(np.asarray(z**2 - 1.0, dtype=complex))
    lam = w[..., None] * np.stack([-z + root, -z - root], axis=-1)
    if integrator in STABILITY_POLYNOMIALS:
        coeffs = STABILITY_POLYNOMIALS[integrator]
        r = np.polyval(coeffs[::-1], lam * dt_s)
        return np.abs(r).max(axis=-1)
    if integrator == "semi_explicit_euler":
        h = dt_s
        a = np.zeros(w.shape + (2, 2))
        a[..., 0, 0] = 1.0 - h * h * w**2  # x1 = x0 + h v1
        a[..., 0, 1] = h * (1.0 - 2.0 * z * w * h)
        a[..., 1, 0] = -h * w**2  # v1 = v0 + h (-w^2 x0 - 2 zeta w v0)
        a[..., 1, 1] = 1.0 - 2.0 * z * w * h
        return np.abs(np.linalg.eigvals(a)).max(axis=-1)
    return None


def check_newmark(gamma: float, beta: float) -> None:
    """Raise :class:`ScenarioError` unless Newmark's ``gamma``, ``beta`` are unconditionally
    stable: ``gamma >= 1/2`` and ``beta >= (gamma + 1/2)^2 / 4`` (Chopra 2012, sec. 5.5)."""
    if gamma < 0.5:
        raise ScenarioError(
            f"simulation.newmark_gamma = {gamma!r} is out of range: allowed >= 0.5 (below it "
            "Newmark's method amplifies the response: negative numerical damping)"
        )
    bound = (gamma + 0.5) ** 2 / 4.0
    if beta < bound - 1e-15:
        raise ScenarioError(
            f"simulation.newmark_beta = {beta!r} is outside the stable range: allowed >= "
            f"(gamma + 1/2)^2 / 4 = {bound:g} for simulation.newmark_gamma = {gamma:g} "
            "(unconditional stability; the track's modes reach kHz)"
        )
