"""Radial (normal) contact laws for tyres and steel wheels, vectorized over contacts.

Sign convention: the deflection ``d`` [m] is the interpenetration of the wheel into the running
surface, positive in compression; ``d_rate`` [m/s] is its time derivative. The returned force
[N] pushes the wheel away from the surface (positive in compression). With ``no_tension`` the law
gives zero force once the wheel leaves the surface (``d <= 0``) and never pulls (a damper cannot
make the total force negative).

References
----------
.. [1] Seed 003 (suspended monorail), eqs 20-22: improved FIALA radial law
   F(s) = 2.91e8 s^2 + 2.80e6 s, c = 12.4 kN s/m.
.. [2] Seed 004 eq 1: Hertz wheel-rail contact P = (dz / G)^(3/2).
.. [3] Project Chrono, ``chrono_vehicle/wheeled_vehicle/tire/FialaTire.cpp``: the vertical
   force of a Fiala tyre may be given as a (deflection, force) table, interpolated linearly and
   extrapolated with the slope of the last segment beyond the last deflection.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vbi.contact.tyre_formulas import polynomial_radial

#: Improved FIALA (IWTCM) radial law of seed 003 eqs 20-22: F = K2 s^2 + K1 s + C sdot.
IWTCM_K1_N_PER_M = 2.80e6
IWTCM_K2_N_PER_M2 = 2.91e8
IWTCM_C_NS_PER_M = 12.4e3


def _apply_no_tension(
    force: np.ndarray, d: np.ndarray, no_tension: bool
) -> tuple[np.ndarray, np.ndarray]:
    in_contact = d > 0.0
    if not no_tension:
        return force, np.ones_like(in_contact)
    return np.where(in_contact, np.maximum(force, 0.0), 0.0), in_contact


def polynomial_force(
    d: np.ndarray,
    d_rate: np.ndarray,
    k1: np.ndarray | float,
    k2: np.ndarray | float = 0.0,
    c: np.ndarray | float = 0.0,
    *,
    no_tension: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Polynomial spring-damper law ``F = k1 d + k2 d^2 + c d_rate``.

    Parameters
    ----------
    d, d_rate : array_like
        Deflection [m] (positive in compression) and its rate [m/s].
    k1 : array_like
        Linear stiffness [N/m].
    k2 : array_like, optional
        Quadratic stiffness [N/m^2].
    c : array_like, optional
        Damping [N s/m].
    no_tension : bool
        Zero force on lift-off (``d <= 0``) and no pulling force.

    Returns
    -------
    force : ndarray
        Contact force [N], positive in compression.
    in_contact : ndarray of bool
        True where the wheel touches the surface (always True without ``no_tension``).
    """
    d = np.asarray(d, dtype=float)  # the formula of the compiled tyre contact too
    return polynomial_radial(d, np.asarray(d_rate, dtype=float), k1, k2, c, no_tension)


def polynomial_stiffness(d: np.ndarray, k1: np.ndarray | float, k2: np.ndarray | float = 0.0):
    """Tangent stiffness ``dF/dd = k1 + 2 k2 d`` [N/m] of :func:`polynomial_force`."""
    return k1 + 2.0 * k2 * np.asarray(d, dtype=float)


def iwtcm_force(
    d: np.ndarray, d_rate: np.ndarray, *, no_tension: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Improved FIALA (IWTCM) radial law of seed 003 eqs 20-22.

    ``F = 2.91e8 d^2 + 2.80e6 d + 12.4e3 d_rate`` [N] for ``d`` in m; see
    :func:`polynomial_force` for the arguments and returns.
    """
    return polynomial_force(
        d, d_rate, IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2, IWTCM_C_NS_PER_M, no_tension=no_tension
    )


def hertz_force(
    d: np.ndarray,
    d_rate: np.ndarray,
    G: np.ndarray | float,
    c: np.ndarray | float = 0.0,
    *,
    no_tension: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Hertz wheel-rail law ``F = (d / G)^(3/2) + c d_rate`` (seed 004 eq 1).

    Parameters
    ----------
    d, d_rate : array_like
        Deflection [m] (positive in compression) and its rate [m/s].
    G : array_like
        Hertz contact constant [m / N^(2/3)]; for a conical wheel on a rail
        ``G = 4.57 R^-0.149 1e-8`` (R wheel radius in m).
    c : array_like, optional
        Contact damping [N s/m].
    no_tension : bool
        Zero force on lift-off. Without it the law is extended as an odd function.

    Returns
    -------
    force : ndarray
        Contact force [N], positive in compression.
    in_contact : ndarray of bool
        True where the wheel touches the rail.
    """
    d = np.asarray(d, dtype=float)
    x = d / G
    force = np.sign(x) * np.abs(x) ** 1.5 + c * np.asarray(d_rate, dtype=float)
    return _apply_no_tension(force, d, no_tension)


def _tabulated_segments(
    d: np.ndarray, deflection_table_m: np.ndarray, force_table_N: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Start deflection [m], start force [N] and slope [N/m] of the table segment holding ``d``."""
    dt = np.asarray(deflection_table_m, dtype=float)
    ft = np.asarray(force_table_N, dtype=float)
    if dt.ndim != 1 or dt.shape != ft.shape or dt.size < 2:
        raise ValueError("deflection and force tables must be 1-D of equal length >= 2")
    if np.any(np.diff(dt) <= 0.0):
        raise ValueError("deflection table must be strictly increasing")
    idx = np.clip(np.searchsorted(dt, d, side="right") - 1, 0, dt.size - 2)
    slope = (ft[idx + 1] - ft[idx]) / (dt[idx + 1] - dt[idx])
    return dt[idx], ft[idx], slope


def tabulated_force(
    d: np.ndarray,
    d_rate: np.ndarray,
    deflection_table_m: np.ndarray,
    force_table_N: np.ndarray,
    c: np.ndarray | float = 0.0,
    no_tension: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Tabulated force-deflection law with a linear damper, ``F = F_tab(d) + c d_rate``.

    ``F_tab`` interpolates the table linearly; outside the table it continues the first or the
    last segment linearly (Chrono's ``FialaTire`` vertical table, module reference [3], uses the
    slope of the last segment beyond the maximum deflection). The table should contain the point
    ``(0, 0)`` so that the force vanishes at touch-down; one table is shared by all contacts.

    Parameters
    ----------
    d, d_rate : array_like
        Deflection [m] (positive in compression) and its rate [m/s].
    deflection_table_m : array_like, shape (n,)
        Strictly increasing deflections [m], ``n >= 2``.
    force_table_N : array_like, shape (n,)
        Static force [N] at each tabulated deflection.
    c : array_like, optional
        Damping [N s/m].
    no_tension : bool
        Zero force on lift-off (``d <= 0``) and no pulling force.

    Returns
    -------
    force : ndarray
        Contact force [N], positive in compression.
    in_contact : ndarray of bool
        True where the wheel touches the surface (always True without ``no_tension``).
    """
    d = np.asarray(d, dtype=float)
    d_start, f_start, slope = _tabulated_segments(d, deflection_table_m, force_table_N)
    force = f_start + slope * (d - d_start) + c * np.asarray(d_rate, dtype=float)
    return _apply_no_tension(force, d, no_tension)


def tabulated_stiffness(
    d: np.ndarray, deflection_table_m: np.ndarray, force_table_N: np.ndarray
) -> np.ndarray:
    """Tangent stiffness [N/m] of :func:`tabulated_force`: the slope of the segment holding ``d``.

    At a table point the slope of the segment to its right is returned (the last segment beyond
    the table, the first one before it).
    """
    d = np.asarray(d, dtype=float)
    return _tabulated_segments(d, deflection_table_m, force_table_N)[2]


def hertz_deflection(force: np.ndarray, G: np.ndarray | float) -> np.ndarray:
    """Static deflection [m] of the Hertz law under ``force`` [N]: ``d = G F^(2/3)``."""
    return G * np.asarray(force, dtype=float) ** (2.0 / 3.0)


@dataclass(frozen=True)
class RadialLaw:
    """A radial law with per-contact parameters, evaluated for all contacts in one call.

    Attributes
    ----------
    kind : str
        ``"polynomial"`` (covers ``"linear"`` with ``k2 = 0``), ``"hertz"`` or ``"tabulated"``.
    k1 : ndarray
        Linear stiffness per contact [N/m] (polynomial).
    k2 : ndarray
        Quadratic stiffness per contact [N/m^2] (polynomial).
    c : ndarray
        Damping per contact [N s/m].
    hertz_G : ndarray
        Hertz constant per contact [m / N^(2/3)] (hertz).
    no_tension : bool
        Lift-off gives zero force and the law never pulls.
    table_deflection : ndarray or None
        Strictly increasing deflections [m] of the force table (tabulated), shared by all
        contacts; see :func:`tabulated_force`.
    table_force : ndarray or None
        Static forces [N] at ``table_deflection`` (tabulated); must increase for
        :meth:`static_deflection`.
    """

    kind: str
    k1: np.ndarray
    k2: np.ndarray
    c: np.ndarray
    hertz_G: np.ndarray
    no_tension: bool = True
    table_deflection: np.ndarray | None = None
    table_force: np.ndarray | None = None

    @classmethod
    def from_table(
        cls,
        deflection_table_m: np.ndarray,
        force_table_N: np.ndarray,
        c: np.ndarray | float = 0.0,
        *,
        no_tension: bool = True,
    ) -> RadialLaw:
        """Tabulated law (``kind="tabulated"``) from a force-deflection table [m], [N]."""
        dt = np.asarray(deflection_table_m, dtype=float)
        ft = np.asarray(force_table_N, dtype=float)
        _tabulated_segments(np.zeros(1), dt, ft)  # validates the table
        zero = np.zeros(1)
        return cls(
            kind="tabulated",
            k1=zero,
            k2=zero,
            c=np.asarray(c, dtype=float),
            hertz_G=zero,
            no_tension=no_tension,
            table_deflection=dt,
            table_force=ft,
        )

    def force(self, d: np.ndarray, d_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Contact force [N] and contact flags for deflections ``d`` [m] and rates [m/s]."""
        if self.kind == "hertz":
            return hertz_force(d, d_rate, self.hertz_G, self.c, no_tension=self.no_tension)
        if self.kind == "tabulated":
            return tabulated_force(
                d,
                d_rate,
                self.table_deflection,
                self.table_force,
                self.c,
                no_tension=self.no_tension,
            )
        return polynomial_force(d, d_rate, self.k1, self.k2, self.c, no_tension=self.no_tension)

    def stiffness(self, d: np.ndarray) -> np.ndarray:
        """Tangent stiffness ``dF/dd`` [N/m] of the static part of the law at deflection ``d`` [m].

        Zero where the wheel is off the surface (``d <= 0``) when ``no_tension`` is set.
        """
        d = np.asarray(d, dtype=float)
        if self.kind == "hertz":
            x = np.abs(d) / self.hertz_G
            k = 1.5 * np.sqrt(x) / self.hertz_G
        elif self.kind == "tabulated":
            k = tabulated_stiffness(d, self.table_deflection, self.table_force)
        else:
            k = polynomial_stiffness(d, self.k1, self.k2)
        k = k + np.zeros_like(d)
        return np.where(d > 0.0, k, 0.0) if self.no_tension else k

    def static_deflection(self, force: np.ndarray) -> np.ndarray:
        """Deflection [m] carrying a static ``force`` [N] per contact."""
        f = np.asarray(force, dtype=float)
        if self.kind == "hertz":
            return hertz_deflection(f, self.hertz_G)
        if self.kind == "tabulated":
            # Inverse of the tabulated curve: swap the table's axes (force must increase).
            return tabulated_force(
                f, 0.0, self.table_force, self.table_deflection, no_tension=False
            )[0]
        f, k1, k2 = np.broadcast_arrays(f, self.k1, self.k2)
        lin = f / k1
        disc = np.sqrt(np.maximum(k1 * k1 + 4.0 * k2 * f, 0.0))
        quad = np.divide(2.0 * f, k1 + disc, out=lin.copy(), where=(k1 + disc) != 0)
        return np.where(k2 == 0.0, lin, quad)


def force_function(law: RadialLaw) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """``force(d, d_rate)`` [N] of ``law``: :meth:`RadialLaw.force` without the contact flags,
    for hot paths (a right-hand side), with a short path for the linear law ``k1 d + c d'``
    (``k2 = 0``: the same floating-point result as :func:`polynomial_force`, whose
    ``(k1 + 0 d) d`` is ``k1 d``)."""
    if law.kind == "polynomial" and not np.any(law.k2):
        k1, c = law.k1, law.c
        if not np.any(c):  # an undamped spring: c d' is zero, k1 d + 0 is k1 d

            def spring(d: np.ndarray, d_rate: np.ndarray) -> np.ndarray:
                return k1 * d

            linear = spring
        else:

            def linear(d: np.ndarray, d_rate: np.ndarray) -> np.ndarray:
                return k1 * d + c * d_rate

        if law.no_tension:

            def linear_no_tension(d: np.ndarray, d_rate: np.ndarray) -> np.ndarray:
                return np.where(d > 0.0, np.maximum(linear(d, d_rate), 0.0), 0.0)

            return linear_no_tension
        return linear
    return lambda d, d_rate: law.force(d, d_rate)[0]
