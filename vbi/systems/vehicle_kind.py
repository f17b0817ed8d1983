"""What a vehicle kind declares so the assembly can build it: the plug-in contract.

A vehicle kind (``vehicle.kind`` in a scenario) is one :class:`VehicleKind` registered in
:mod:`vbi.kinds`. It declares

- ``parameters``: the frozen dataclass of ``[vehicle.parameters]`` (checked fields, as
  :func:`vbi.config.from_table` reads them);
- ``prepare``: parameters (and the ``[vehicle]`` table) -> the kind's own description (a
  :class:`~vbi.systems.linear_vehicle.LinearVehicleModel`, the loads of a moving force, the
  parameters themselves...), built once per Diagram;
- ``reach``: how far its contacts reach ahead of and behind ``vehicle.start_m``
  (:class:`Reach`), which sets the default duration and the extent of the irregularity;
- ``build``: adds the vehicle (and its contact system) to a ``DiagramBuilder`` and returns
  :class:`VehicleHandles`: the ports the bridge is wired to, the logged outputs with their
  column names, and the :class:`~vbi.motion.VehicleMotion` that gives the simulation its
  initial state (static equilibrium, steady motion);
- ``summary``: the kind's derived summary quantities from the logged table (a computation
  over several columns, as the suspended monorail's car-body swing); the quantities that are a
  statistic of logged columns are declared by ``build`` instead
  (:attr:`VehicleHandles.summary`, :class:`SummaryQuantity`);
- ``scenario_keys``: the kind-specific scenario keys it reads (``contact.tyre_model``,
  ``track.segments``...); any other kind-specific key set in a scenario is an error;
- ``n_dofs`` (optional): its number of degrees of freedom, for the size estimate of the
  validation pass (:mod:`vbi.validation`) before anything is built;
- ``columns`` (optional): the names of the columns it logs, for the validation pass's check
  of the ``[sensors]`` keys before anything is built;
- ``default_integrator``: ``simulation.integrator`` for a scenario that gives none.

The assembly (:func:`vbi.diagram.build_coupled_model`) creates the modal bridge and joins it
to the vehicle through one of two interfaces: ``"vertical"`` (one vertical force and vertical
deck kinematics per contact) or ``"3d"`` (deck loads in the track frame and the deck's
vertical, lateral and torsional kinematics per contact).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import pandas as pd
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import VectorLogSink

from vbi.motion import VehicleMotion

#: the two ways a vehicle meets the bridge (see the module docstring)
INTERFACES = ("vertical", "3d")


@dataclass
class LoggedPort:
    """An output port to log, with one column name (unit included) per element."""

    port: OutputPort
    columns: list[str]
    sink: VectorLogSink | None = None


#: the statistics a :class:`SummaryQuantity` takes over all samples and all its columns:
#: ``max``, ``min``, ``max_abs`` (``max |x|``), ``max_half_range`` (the largest half peak-to-peak
#: ``(max - min) / 2`` of one column), ``max_abs_lowpass`` (``max |x|`` of the columns low-passed
#: at ``cutoff_hz``, zero phase: :func:`vbi.signals.lowpass`), ``fraction_zero`` (``1 -`` the
#: mean of 0/1 flags: the share of samples and columns at 0, as a lifted-off contact)
STATISTICS = ("max", "min", "max_abs", "max_half_range", "max_abs_lowpass", "fraction_zero")


@dataclass(frozen=True)
class SummaryQuantity:
    """One named quantity of a run's summary, declared by the part that logs its columns.

    Attributes
    ----------
    name : str
        Its key in the summary (the unit in the name, as ``contact_max_force_N``).
    unit : str
        Its unit (``"N"``, ``"m"``, ``"m/s^2"``, ``"-"``...).
    output : str
        The logged output it reads (a key of :attr:`VehicleHandles.logged` or of the
        bridge's outputs, :func:`vbi.diagram.bridge_columns`).
    statistic : str
        One of :data:`STATISTICS`.
    columns : tuple of str or None
        The output's columns it reads (``None``: all of them); a quantity whose columns the
        run does not log is left out of the summary.
    cutoff_hz : float or None
        Cut-off of ``max_abs_lowpass`` [Hz].
    """

    name: str
    unit: str
    output: str
    statistic: str
    columns: tuple[str, ...] | None = None
    cutoff_hz: float | None = None

    def __post_init__(self) -> None:
        if self.statistic not in STATISTICS:
            raise ValueError(
                f"SummaryQuantity {self.name!r}: statistic = {self.statistic!r} is not one of "
                f"{', '.join(STATISTICS)}"
            )
        if (self.statistic == "max_abs_lowpass") != (self.cutoff_hz is not None):
            raise ValueError(
                f"SummaryQuantity {self.name!r}: cutoff_hz is given with (and only with) "
                "statistic = 'max_abs_lowpass'"
            )


#: the contacts' summary quantities of every kind that logs ``contact_force`` (vertical
#: contact or deck forces [N]) or ``contact_status`` (1 in contact, 0 lifted off)
CONTACT_SUMMARY = (
    SummaryQuantity("contact_max_force_N", "N", "contact_force", "max"),
    SummaryQuantity("contact_min_force_N", "N", "contact_force", "min"),
    SummaryQuantity("contact_lift_off_fraction", "-", "contact_status", "fraction_zero"),
)


@dataclass(frozen=True)
class Reach:
    """How far a vehicle's contacts reach from ``vehicle.start_m`` [m].

    Attributes
    ----------
    ahead_m : float
        Ahead of ``start_m`` (plus a margin): the irregularity extends so far beyond the
        distance travelled.
    behind_m : float
        Behind ``start_m`` (plus a margin): the irregularity starts so far behind it.
    last_contact_m : float
        The last contact's distance behind ``start_m``: the default run ends when it leaves
        the bridge.
    """

    ahead_m: float
    behind_m: float
    last_contact_m: float


@dataclass(frozen=True)
class VehicleSetup:
    """Everything a kind's ``build`` reads, prepared by the assembly from the scenario.

    Attributes
    ----------
    prepared : object
        What the kind's ``prepare`` returned.
    vehicle : object
        The scenario's ``[vehicle]`` table (:class:`vbi.scenario.VehicleConfig`).
    contact : object
        The scenario's ``[contact]`` table (:class:`vbi.scenario.ContactConfig`).
    gravity_mps2 : float
        Gravitational acceleration [m/s^2].
    irregularity : TrackIrregularity or None
        Track irregularity covering the run (:mod:`vbi.track.irregularity`).
    alignment : Alignment or None
        3D alignment the vehicle runs on (kinds with ``needs_alignment``).
    modal : ModalModel or None
        The bridge's modal model, for kinds that build the bridge with the vehicle in one
        system (:attr:`VehicleHandles.bridge`).
    irregularity_input : bool
        Give the contact an input port for the irregularity under each contact
        (:attr:`VehicleHandles.irregularity_input`), for the linearization
        (:mod:`vbi.linearize`); a kind that cannot leaves the handle ``None``.
    """

    prepared: Any
    vehicle: Any
    contact: Any
    gravity_mps2: float
    irregularity: Any = None
    alignment: Any = None
    modal: Any = None
    irregularity_input: bool = False


@dataclass
class VehicleHandles:
    """What a kind's ``build`` returns.

    Attributes
    ----------
    vehicle : System
        The vehicle system (a LeafSystem or a MultibodyPlant).
    contact : System or None
        The wheel/tyre-track contact system, if separate.
    contact_names : list of str
        One name per contact (wheel, axle, tyre).
    contact_points : OutputPort
        ``s`` [m] then ``ds/dt`` [m/s] of every contact, to the bridge.
    deck_forces : OutputPort
        Forces on the deck: ``nc`` vertical forces (interface ``"vertical"``) or ``3 nc``
        loads in the track frame (``"3d"``).
    deck_kinematics : InputPort or None
        Deck motion at the contacts, from the bridge (``None``: the vehicle does not feel it,
        as a moving force).
    interface : str
        ``"vertical"`` or ``"3d"`` (:data:`INTERFACES`).
    logged : dict of str to LoggedPort
        The vehicle's logged outputs.
    motion : VehicleMotion
        Speed control, Newton start and start of motion for the simulation.
    model : object
        The kind's description (``prepare``'s result), for summaries and users.
    bridge : System or None
        The bridge, when the kind built it together with the vehicle (one fused system with
        the ports of :class:`~vbi.systems.modal_bridge.ModalBridge`); ``None``: the assembly
        adds a :class:`ModalBridge` and wires it through ``interface``.
    irregularity_input : InputPort or None
        With :attr:`VehicleSetup.irregularity_input`: the port taking the irregularity under
        each contact, ``r`` [m] then ``dr/dt`` [m/s] (2 nc, contacts in
        ``contact_names`` order).
    summary : tuple of SummaryQuantity
        The vehicle's and its contacts' summary quantities, each a statistic of some of
        :attr:`logged`'s columns (:func:`vbi.results.summarize` applies them).
    """

    vehicle: Any
    contact: Any
    contact_names: list[str]
    contact_points: OutputPort
    deck_forces: OutputPort
    deck_kinematics: InputPort | None
    interface: str
    logged: dict[str, LoggedPort]
    motion: VehicleMotion
    model: Any = None
    bridge: Any = None
    irregularity_input: InputPort | None = None
    summary: tuple[SummaryQuantity, ...] = ()


def _no_summary(data: pd.DataFrame, prepared: Any) -> dict[str, float]:
    return {}


def _identity(params: Any, vehicle: Any) -> Any:
    return params


@dataclass(frozen=True)
class VehicleKind:
    """One vehicle kind: see the module docstring.

    Attributes
    ----------
    name : str
        The ``vehicle.kind`` value.
    description : str
        One line for ``vbi keys``.
    parameters : type
        Frozen dataclass of ``[vehicle.parameters]``.
    build : callable
        ``build(builder, setup: VehicleSetup) -> VehicleHandles``.
    reach : callable
        ``reach(prepared) -> Reach``.
    prepare : callable
        ``prepare(params, vehicle_table) -> prepared`` (default: the parameters).
    summary : callable
        ``summary(data, prepared) -> dict`` of derived named quantities with units (the
        statistics of logged columns are :attr:`VehicleHandles.summary`).
    needs_alignment : bool
        The vehicle runs on a 3D alignment (``[track]`` or a library bridge's line).
    multibody : bool
        A MultibodyPlant vehicle (steady-motion start available).
    scenario_keys : frozenset of str
        Kind-specific scenario keys this kind reads (``"contact.tyre_model"``, ``"track"`` for
        a whole table...).
    n_dofs : callable or None
        ``n_dofs(prepared) -> int``: the vehicle's degrees of freedom, for the size estimate
        of :func:`vbi.validation.check_runnable` (``None``: not known before the build).
    columns : callable or None
        ``columns(prepared, profile) -> list of str``: the columns the vehicle and its
        contacts log (``profile``: the contacts see a track irregularity or wheel defects),
        the names its ``build`` gives; for the ``[sensors]`` check of
        :func:`vbi.validation.check_runnable` (``None``: known only from the built plant).
    default_integrator : str
        ``simulation.integrator`` when a scenario gives none (default ``radau3``, L-stable for
        any bridge; the linear kinds and the moving force ``exponential_rk4``, the multibody kinds
        ``runge_kutta3``); its default step: :func:`vbi.run_plan.default_time_step`.
    """

    name: str
    description: str
    parameters: type
    build: Callable[[DiagramBuilder, VehicleSetup], VehicleHandles]
    reach: Callable[[Any], Reach]
    prepare: Callable[[Any, Any], Any] = _identity
    summary: Callable[[pd.DataFrame, Any], dict[str, float]] = _no_summary
    needs_alignment: bool = False
    multibody: bool = False
    scenario_keys: frozenset[str] = field(default_factory=frozenset)
    n_dofs: Callable[[Any], int] | None = None
    columns: Callable[[Any, bool], list[str]] | None = None
    default_integrator: str = "radau3"
