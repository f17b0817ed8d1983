"""Effects on a linear vehicle's matrices: suspension and mass factors, car-body flexibility.

Pure functions on :class:`~vbi.systems.linear_vehicle.LinearVehicleModel` (``M u'' + C u' +
K u = f_g + T^T F``, with ``K`` and ``C`` holding only the suspension; the contacts are
separate), and the scenario keys of every linear kind that set them
(:class:`LinearEffectParameters`, a base of the kinds' parameter dataclasses):

- ``stiffness_factor``, ``damping_factor``: ``K -> f_k K``, ``C -> f_c C``
  (:func:`with_suspension_factors`);
- ``body_mass_factor``: the mass and inertia of the DOFs named ``body*`` (the car body)
  multiplied by ``f_m`` (:func:`with_body_mass_factor`);
- ``flexible_body``: one more DOF ``body_bending``, the first free-free bending mode of the car
  body as a uniform beam, driven at the suspension points (:func:`with_flexible_body`);
- ``wheel_radius_m``: the rolling radius the wheel defects of ``[contact]`` need, carried by
  the prepared model (a :class:`LinearVehicleModel` with its ``wheel_radius_m``).

References
----------
.. [1] R.D. Blevins, *Formulas for Natural Frequency and Mode Shape*, Van Nostrand Reinhold,
   1979, Table 8-1, case "free-free" (beam modes ``lambda_1 = 4.73004074``, ``sigma_1 =
   0.982502215``).
.. [2] W. Zhai, *Vehicle-Track Coupled Dynamics*, Springer, 2020, sec. 2.3 (car body as a free
   beam on the secondary suspension).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vbi.config import ScenarioError, from_table, non_negative, positive, value
from vbi.systems.linear_vehicle import LinearVehicleModel

__all__ = [
    "BENDING_DOF",
    "FREE_FREE_BETA_L",
    "FlexibleBody",
    "LinearEffectParameters",
    "apply_linear_effects",
    "bending_sensor_coefficient",
    "free_free_mode_shape",
    "with_body_mass_factor",
    "with_flexible_body",
    "with_suspension_factors",
]

#: name of the car-body bending DOF added by :func:`with_flexible_body`
BENDING_DOF = "body_bending"
#: first root of ``cos(beta L) cosh(beta L) = 1`` (free-free beam; Blevins Table 8-1)
FREE_FREE_BETA_L = 4.730040744862704


@dataclass(frozen=True, kw_only=True)
class LinearEffectParameters:
    """Keys every linear kind's ``[vehicle.parameters]`` has (a base of their dataclasses)."""

    sensors: dict[str, list[float]] = value(
        "named point sensors: name = [row over the DOFs in their order], e.g. "
        "{ front = [1.0, 5.0, 0.0, 0.0] } for z_body + 5 m theta_body; logged as "
        "vehicle_sensor_<name>_displacement_m, _velocity_mps, _acceleration_mps2",
        {},
    )
    wheel_radius_m: float = positive(
        "wheel rolling radius R [m] for the wheel defects of [contact] (and the Hertz constant "
        "of railway_car_10dof); estimate: a 920 mm railway wheel (CRH3)",
        0.46,
    )
    stiffness_factor: float = positive(
        "factor on the suspension stiffness matrix K (the contact law is separate) [-]", 1.0
    )
    damping_factor: float = positive(
        "factor on the suspension damping matrix C (the contact law is separate) [-]", 1.0
    )
    body_mass_factor: float = positive(
        "factor on the mass and inertia of the DOFs named body* (payload) [-]", 1.0
    )
    flexible_body: dict[str, Any] = value(
        "first vertical bending mode of the car body: {frequency_hz, damping_ratio, "
        "modal_mass_kg, length_m, attachment_m = [x of each suspension point, forward "
        "positive, one per body DOF among body_z / body_pitch]}; {} for a rigid body",
        {},
    )
    cars: list[dict[str, Any]] = value(
        "a train of cars of this kind (vehicles.linear_train): one table per car, "
        "{front_m = distance of its front reference point (front axle) behind the train's "
        "front [m], 0 for the first; any key of these parameters that differs for this car}; "
        "logged per car (contact_car2_wheelset1_force_N); [] for one vehicle",
        [],
    )


@dataclass(frozen=True)
class FlexibleBody:
    """The table ``vehicle.parameters.flexible_body``."""

    frequency_hz: float = positive("bending frequency of the free car body [Hz]")
    damping_ratio: float = non_negative("modal damping ratio of the bending mode [-]", lt=1.0)
    modal_mass_kg: float = positive("modal mass for phi = 1 at the body ends [kg]")
    length_m: float = positive("car-body length L [m] (the beam of the mode shape)")
    attachment_m: tuple[float, ...] = value(
        "x of the suspension points on the body, from its centre, forward positive [m]",
        nonempty=True,
    )


def free_free_mode_shape(x_m: ArrayLike, length_m: float) -> NDArray[np.float64]:
    """First bending mode of a uniform free-free beam, normalized to 1 at the ends.

    With ``xi = x + L / 2`` in ``[0, L]`` (``x`` from the beam's centre) and
    ``beta = lambda_1 / L``, ``lambda_1 = 4.73004``::

        phi(x) = [cosh(beta xi) + cos(beta xi) - sigma (sinh(beta xi) + sin(beta xi))] / 2,
        sigma = (cosh lambda_1 - cos lambda_1) / (sinh lambda_1 - sin lambda_1) = 0.98250

    (Blevins 1979, Table 8-1). ``phi(+-L/2) = 1``, ``phi(0) = -0.6078``: the centre moves
    against the ends; the nodes are at ``xi = 0.2242 L`` and ``0.7758 L``.

    Parameters
    ----------
    x_m : array_like
        Positions along the beam from its centre [m].
    length_m : float
        Beam length ``L`` [m].
    """
    lam = FREE_FREE_BETA_L
    sigma = (math.cosh(lam) - math.cos(lam)) / (math.sinh(lam) - math.sin(lam))
    b = lam / length_m * (np.asarray(x_m, dtype=float) + 0.5 * length_m)
    return 0.5 * (np.cosh(b) + np.cos(b) - sigma * (np.sinh(b) + np.sin(b)))


def with_suspension_factors(
    model: LinearVehicleModel, *, stiffness_factor: float = 1.0, damping_factor: float = 1.0
) -> LinearVehicleModel:
    """The vehicle with ``K -> f_k K`` and ``C -> f_c C`` (the suspension; contacts apart)."""
    if stiffness_factor == 1.0 and damping_factor == 1.0:
        return model
    return dataclasses.replace(
        model, stiffness=stiffness_factor * model.stiffness, damping=damping_factor * model.damping
    )


def _body_dofs(model: LinearVehicleModel) -> NDArray[np.intp]:
    return np.array([i for i, n in enumerate(model.dof_names) if n.startswith("body")], np.intp)


def with_body_mass_factor(model: LinearVehicleModel, factor: float) -> LinearVehicleModel:
    """The vehicle with the mass and inertia of its ``body*`` DOFs multiplied by ``factor``.

    ``M -> D M D`` with ``D = diag(sqrt(f) on the body DOFs, 1 elsewhere)``: the body block
    scales by ``f`` (a diagonal mass matrix exactly as stated), couplings to other DOFs by
    ``sqrt(f)``, and ``M`` stays positive definite. The static load on the contacts grows by
    ``(f - 1) g r_b^T M_bb r_b``.

    Raises
    ------
    ValueError
        ``factor != 1`` on a vehicle without DOFs named ``body*``.
    """
    if factor == 1.0:
        return model
    body = _body_dofs(model)
    if body.size == 0:
        raise ValueError(
            f"body_mass_factor = {factor!r} has no effect: no DOF of {model.name!r} is named "
            f"body* (DOFs {list(model.dof_names)})"
        )
    d = np.ones(model.n_dofs)
    d[body] = math.sqrt(factor)
    return dataclasses.replace(model, mass=d[:, None] * model.mass * d[None, :])


def bending_sensor_coefficient(
    row: ArrayLike, dof_names: tuple[str, ...], length_m: float
) -> float:
    """Coefficient on ``body_bending`` of a sensor given by ``row`` over the rigid DOFs.

    A row that touches only ``body_z`` / ``body_pitch`` is a point of the body at ``x =
    row[pitch] / row[z]`` (``x = 0`` without a pitch DOF): its displacement ``row[z] (z + x
    theta)`` gains ``row[z] phi(x) q``. Any other row (a bogie, an axle, a pure rotation) gets 0.

    Raises
    ------
    ValueError
        The point is off the body (``|x| > L / 2``).
    """
    row = np.asarray(row, dtype=float)
    names = list(dof_names)
    iz = names.index("body_z") if "body_z" in names else None
    ip = names.index("body_pitch") if "body_pitch" in names else None
    body = [i for i in (iz, ip) if i is not None]
    others = np.delete(row, body)
    if iz is None or row[iz] == 0.0 or np.any(others != 0.0):
        return 0.0
    x = row[ip] / row[iz] if ip is not None else 0.0
    if abs(x) > 0.5 * length_m * (1.0 + 1e-12):
        raise ValueError(f"a sensor at x = {x:g} m is off the car body of length {length_m:g} m")
    return float(row[iz] * free_free_mode_shape(x, length_m))


def _augment_sensors(sensors: Any, dof_names: tuple[str, ...], length_m: float) -> Any:
    """Sensor rows (a dict name -> row, or a matrix of rows) with the ``body_bending`` entry."""
    if isinstance(sensors, dict):
        return {
            k: np.append(np.asarray(r, float), bending_sensor_coefficient(r, dof_names, length_m))
            for k, r in sensors.items()
        }
    rows = np.atleast_2d(np.asarray(sensors, dtype=float))
    extra = [bending_sensor_coefficient(r, dof_names, length_m) for r in rows]
    return np.hstack([rows, np.asarray(extra)[:, None]])


def with_flexible_body(
    model: LinearVehicleModel,
    *,
    frequency_hz: float,
    damping_ratio: float,
    modal_mass_kg: float,
    length_m: float,
    attachment_m: ArrayLike,
) -> LinearVehicleModel:
    """The vehicle with the first vertical bending mode of its car body as one more DOF.

    The car body is a uniform free-free beam of length ``L`` whose first bending mode
    ``phi`` (:func:`free_free_mode_shape`, 1 at the ends) has the modal coordinate ``q``
    (DOF ``body_bending``, appended last) with ``m_q q'' + 2 zeta omega m_q q' + m_q omega^2 q``
    on the diagonal (``omega = 2 pi f``). The elastic mode is mass-orthogonal to the rigid
    translation and pitch, so ``M_aug = blockdiag(M, m_q)`` and gravity does not load ``q``.

    The suspension sees the body at its attachment points ``x_j``: ``z + x_j theta + phi(x_j)
    q``. With ``P = [[1, x_j]]`` (rows per point, columns the body DOFs among ``body_z``,
    ``body_pitch``; square), the rigid DOFs the suspension elements see are
    ``u_body + P^-1 phi q``, i.e. ``u_eff = G [u; q]`` with ``G = [I | g]``, ``g`` holding
    ``P^-1 phi`` in the body rows; then ``K_aug = G^T K G + m_q omega^2 e_q e_q^T`` and
    ``C_aug = G^T C G + 2 zeta omega m_q e_q e_q^T``. The contact map and ``vertical_dofs`` get a
    zero entry for ``q``; sensor rows (if the model has ``sensors``) get
    :func:`bending_sensor_coefficient`.

    Parameters
    ----------
    model : LinearVehicleModel
        A vehicle with a DOF ``body_z`` (and optionally ``body_pitch``) whose contacts do not
        touch the body DOFs.
    frequency_hz : float
        Bending frequency ``f`` of the free body [Hz], > 0.
    damping_ratio : float
        Modal damping ratio ``zeta`` [-], in [0, 1).
    modal_mass_kg : float
        Modal mass ``m_q = int mu phi^2 dx`` [kg] for ``phi = 1`` at the ends (``m / 4`` for a
        uniform body of mass ``m``: ``int phi^2 dx = L / 4``).
    length_m : float
        Body length ``L`` [m].
    attachment_m : array_like
        ``x_j`` of the suspension points [m], one per body DOF, ``|x_j| <= L / 2``.

    Raises
    ------
    ValueError
        No ``body_z``; contacts on body DOFs; wrong number of attachment points, points off
        the body or coinciding (``P`` singular); parameters out of range.
    """
    names = list(model.dof_names)
    if "body_z" not in names:
        raise ValueError(
            f"flexible_body needs a DOF named body_z (and optionally body_pitch); "
            f"{model.name!r} has {names}"
        )
    body = [names.index(k) for k in ("body_z", "body_pitch") if k in names]
    if np.any(model.contact_map[:, body] != 0.0):
        raise ValueError(
            f"flexible_body: the contacts of {model.name!r} act on the body DOFs directly (the "
            "suspension is the contact), so the bending mode would not be driven"
        )
    for key, v, ok in (
        ("frequency_hz", frequency_hz, frequency_hz > 0),
        ("damping_ratio", damping_ratio, 0 <= damping_ratio < 1),
        ("modal_mass_kg", modal_mass_kg, modal_mass_kg > 0),
        ("length_m", length_m, length_m > 0),
    ):
        if not (np.isfinite(v) and ok):
            raise ValueError(f"flexible_body.{key} = {v!r} is out of range")
    x = np.asarray(attachment_m, dtype=float).ravel()
    if x.size != len(body):
        raise ValueError(
            f"flexible_body.attachment_m has {x.size} points; {model.name!r} has {len(body)} "
            f"body DOFs among body_z / body_pitch: give {len(body)} points"
        )
    if np.any(np.abs(x) > 0.5 * length_m):
        raise ValueError(
            f"flexible_body.attachment_m = {x.tolist()}: every point must lie on the body, "
            f"|x| <= length_m / 2 = {0.5 * length_m:g} m"
        )
    p = np.column_stack([np.ones(x.size), x])[:, : len(body)]
    if abs(np.linalg.det(p)) < 1e-9 * max(1.0, float(np.max(np.abs(x)))):
        raise ValueError(f"flexible_body.attachment_m = {x.tolist()}: the points must differ")
    n = model.n_dofs
    g = np.zeros(n)
    g[body] = np.linalg.solve(p, free_free_mode_shape(x, length_m))
    big_g = np.hstack([np.eye(n), g[:, None]])
    w = 2.0 * math.pi * frequency_hz
    mass = np.zeros((n + 1, n + 1))
    mass[:n, :n] = model.mass
    mass[n, n] = modal_mass_kg
    stiffness = big_g.T @ model.stiffness @ big_g
    stiffness[n, n] += modal_mass_kg * w * w
    damping = big_g.T @ model.damping @ big_g
    damping[n, n] += 2.0 * damping_ratio * w * modal_mass_kg
    # exact symmetry (G^T K G is symmetric up to rounding)
    stiffness, damping = 0.5 * (stiffness + stiffness.T), 0.5 * (damping + damping.T)
    changes: dict[str, Any] = dict(
        mass=mass,
        damping=damping,
        stiffness=stiffness,
        dof_names=(*model.dof_names, BENDING_DOF),
        vertical_dofs=np.append(model.vertical_dofs, 0.0),
        contact_map=np.hstack([model.contact_map, np.zeros((model.n_contacts, 1))]),
        source=f"{model.source}; flexible body {frequency_hz:g} Hz",
    )
    sensors = getattr(model, "sensors", None)
    if sensors is not None and len(sensors):
        changes["sensors"] = _augment_sensors(sensors, model.dof_names, length_m)
    return dataclasses.replace(model, **changes)


def apply_linear_effects(model: LinearVehicleModel, params: Any) -> LinearVehicleModel:
    """The prepared model of a linear kind: ``model`` with the effect keys of ``params``
    (a :class:`LinearEffectParameters`) applied in the order suspension factors, body mass,
    flexible body (whose modal mass is its own key, not scaled by ``body_mass_factor``), and
    the wheel radius attached.

    Raises
    ------
    ScenarioError
        A key that cannot apply to this vehicle (a factor on an all-zero matrix, no body DOF,
        a flexible body the suspension cannot drive...), naming the key and the value.
    """
    key = "vehicle.parameters"
    for name, matrix in (("stiffness_factor", model.stiffness), ("damping_factor", model.damping)):
        f = getattr(params, name)
        if f != 1.0 and not np.any(matrix):
            raise ScenarioError(
                f"{key}.{name} = {f!r} has no effect: the suspension matrix of {model.name!r} "
                "is zero (its contact is the suspension: set the [contact] law instead)"
            )
    model = with_suspension_factors(
        model, stiffness_factor=params.stiffness_factor, damping_factor=params.damping_factor
    )
    try:
        model = with_body_mass_factor(model, params.body_mass_factor)
    except ValueError as exc:
        raise ScenarioError(f"{key}.{exc}") from None
    if params.flexible_body:
        body = from_table(FlexibleBody, params.flexible_body, f"{key}.flexible_body")
        try:
            model = with_flexible_body(model, **dataclasses.asdict(body))
        except ValueError as exc:
            raise ScenarioError(f"{key}.{exc}") from None
    return dataclasses.replace(model, wheel_radius_m=params.wheel_radius_m)
