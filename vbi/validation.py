"""One validation pass before any simulation: can this scenario run, and how big is the run?

:func:`check_runnable` is shared by ``vbi validate``, ``vbi run``, :func:`vbi.simulate.simulate` and
:func:`~vbi.simulate.run`, the convergence studies and the measured-data loop. It builds no Diagram
(and no modal model but the analytic one of simply supported spans or a modal table's, for the
stability of a fixed explicit step): it reads the bridge's extent from its table (the spans of
``bridge.spans_m``, of the library line :func:`bridges.library.get_bridge`, or the modal table
file), the vehicle's reach from its kind (:class:`~vbi.systems.vehicle_kind.Reach`), and opens every
file the scenario names (:mod:`vbi.file_checks`). Each check that fails raises
:class:`~vbi.config.ScenarioError` naming the key, the value and what is allowed. The per-key and
cross-key schema checks made when a file is read (:func:`vbi.scenario.validate`, including the keys
a vehicle kind does not read) stay there; this pass adds what needs the whole run.

The rules, with ``V`` the speed, ``dt`` the (maximum) time step and ``T`` the duration:

- the run has at least :data:`MIN_STEPS` steps and logs at least :data:`MIN_SAMPLES` samples;
  a default duration (until the last contact leaves the bridge) above
  :data:`MAX_DEFAULT_DURATION_S` and a run of more than :data:`MAX_STEPS` steps are refused;
- a contact crosses the shortest span in :data:`STEPS_PER_SPAN` steps or more
  (``V dt <= L_min / 10``): the first mode of a span is loaded by the half sine
  ``sin(pi V t / L)`` during the crossing, which 10 steps sample at 10 points; a step that
  carries a contact over a span (or the whole bridge) makes the bridge miss the load;
- ``V dt`` is at most half the shortest non-zero spacing of consecutive contacts, so the
  axle-passing frequency ``V / d`` of the contacts (the resonance of a train of equal axles,
  ``V = f d``) is sampled at two points per period or more (Nyquist);
- the vehicle is not wholly past the bridge end ``L`` at ``t = 0`` (it would only move away);
  a run whose front does not reach ``s = 0`` by ``t = T`` (an explicit duration: a run on the
  rigid approach, as for wheel defects) is a note, not an error;
- bridge sensors (``bridge.sensors_m``) lie on the bridge;
- the alignment of ``[track] segments`` (3D vehicles) reaches as far as the run on the bridge
  (to the bridge end, or the vehicle's front at the end of a shorter run): beyond its last
  segment the track would continue straight, unseen;
- a measured profile covers ``[start_m - reach.behind_m, start_m + V T + reach.ahead_m]``
  (otherwise the run would pad it with zeros: steps at its ends); a PSD profile has
  ``wavelength_min_m >= 2 spacing_m`` (Nyquist), and ``wavelength_max_m`` above half the
  profile's length is clipped to it (a note);
- the radial contact law has its constants (Hertz ``G``, linear ``k1``) and a matrix vehicle's
  stiffness and damping are positive semi-definite;
- an error-controlled run asks for an accuracy of at most :data:`MAX_ACCURACY`; the
  exponential integrators (:data:`~vbi.exponential.EXPONENTIAL_INTEGRATORS`) run a linear
  vehicle (a :class:`~vbi.systems.linear_vehicle.LinearVehicleModel`), and
  ``exponential_rk4`` also moving forces (exactly, :mod:`vbi.moving_force_route`);
- the columns named in ``[sensors]`` are logged by the run, for every kind and bridge (a
  multibody kind's from its plant built alone, a library line's sensors from its mesh);
- a fixed-step explicit integrator is stable for every bridge mode: a mode whose amplitude
  the integrator's one-step map (:func:`vbi.integrators.step_amplification`) would multiply by
  more than :data:`MAX_GROWTH` over the run's steps is an error naming the mode, its frequency
  and ``2 pi f dt`` and the largest stable step (checked for the analytic simply supported
  spans and modal tables, whose frequencies are known without a build; a library line's
  modes are checked by the run's divergence monitor);
- ``exponential_rk4`` on a linear vehicle is stable for its explicit contact springs: the
  wheel on the law's tangent stiffness at its static load against the running surface's
  modal mass under it (:mod:`vbi.contact.explicit_stability`) keeps RK4's one-step map at
  most 1 (``omega_c dt <= 2 sqrt(2)`` undamped); a larger step is an error naming the contact,
  its frequency and the largest stable step;
- at most :data:`MAX_MODES` bridge modes; the logged table and the model (bridge tables,
  profiles and, for implicit integrators, the dense Jacobian) each below :data:`MAX_BYTES`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from bridges.modal_model import ModalModel
from vbi.config import ScenarioError
from vbi.contact.explicit_stability import contact_oscillators, surface_mass, wheel_masses
from vbi.diagram import bridge_columns
from vbi.exponential import EXPONENTIAL_INTEGRATORS
from vbi.file_checks import check_profile_csv
from vbi.frequency.linear_system import static_contact_forces
from vbi.integrators import ERROR_CONTROLLED, INTEGRATOR_ORDER, step_amplification
from vbi.run_plan import (
    BridgeExtent,
    ResolvedRun,
    analytic_modal,
    library_sensor_names,
    resolve_run,
)
from vbi.scenario import Scenario, check_output_rate
from vbi.scenario_parts import build_alignment
from vbi.sensor_effects import check_columns
from vbi.systems.linear_vehicle import LinearVehicleModel
from vbi.systems.vehicle_kind import Reach, VehicleKind, VehicleSetup
from vehicles.linear_kinds import AxleLoads, build_contact_law

#: largest growth of a bridge mode's amplitude over a fixed-step explicit run (the one-step
#: growth factor to the power of the steps) accepted: an integrator unstable for a mode but
#: over too few steps for it to matter (an explicit Euler step on a lightly damped beam grows
#: every mode a little) is allowed, a mode that would grow tenfold is not
MAX_GROWTH = 10.0
#: longest default duration [s] (simulated time until the last contact leaves the bridge)
MAX_DEFAULT_DURATION_S = 3600.0
#: fewest integration steps of a run
MIN_STEPS = 10
#: fewest logged samples of a run
MIN_SAMPLES = 10
#: fewest steps for a contact to cross the shortest span
STEPS_PER_SPAN = 10
#: most integration steps of a run
MAX_STEPS = 10**8
#: most bridge modes
MAX_MODES = 10**5
#: largest logged table and largest model [bytes] (4 GiB each)
MAX_BYTES = 4 * 2**30
#: loosest target accuracy of an error-controlled run
MAX_ACCURACY = 1e-2
#: integrators that factor a dense iteration matrix (Drake's implicit integrators)
IMPLICIT = frozenset({"implicit_euler", "radau1", "radau3", "velocity_implicit_euler"})


@dataclass(frozen=True)
class RunPlan:
    """What :func:`check_runnable` found: the run's extent and size.

    Attributes
    ----------
    duration_s : float
        Simulated time [s].
    default_duration : bool
        The duration is the default (until the last contact leaves the bridge).
    time_step_s : float
        Fixed step, or maximum step of an error-controlled run [s].
    fixed_step : bool
        The run is fixed-step.
    steps : int
        Steps of the run (the least number for an error-controlled run).
    samples : int
        Logged samples.
    bridge_length_m : float
        Length of the bridge [m].
    spans_m : tuple of float
        Span lengths [m] (the whole length for a modal table).
    n_modes, directions : int
        Bridge modes and the deck directions coupled (1 vertical, 3 with lateral and torsion).
    vehicle_dofs : int or None
        Vehicle degrees of freedom (``None``: not known before the build).
    n_states : int
        Continuous states: ``2 vehicle_dofs + 2 n_modes`` (a mode of a 3D deck is one
        coordinate whatever its directions).
    log_columns : int
        Columns of the logged table (an estimate).
    log_bytes, model_bytes : int
        Memory of the logged table and of the model (estimates) [bytes].
    files : tuple of str
        The files opened and checked, each with what was found.
    notes : tuple of str
        Things changed or worth knowing (a clipped wavelength...).
    columns : tuple of str or None
        The columns the run logs (``None``: known only once the model is built).
    resolved : ResolvedRun or None
        The run's facts (:func:`vbi.run_plan.resolve_run`): the scenario, the vehicle kind,
        its prepared description and reach, the bridge's extent, the irregularity's extent.
        The assembly and the simulation take them from here (:func:`build_coupled_model
        <vbi.diagram.build_coupled_model>` given this plan derives nothing again).
    modal : ModalModel or None
        The bridge's modal model where the checks built it (simply supported spans, a modal
        table, a span line when a check needs it), for the assembly to reuse.
    """

    duration_s: float
    default_duration: bool
    time_step_s: float
    fixed_step: bool
    steps: int
    samples: int
    bridge_length_m: float
    spans_m: tuple[float, ...]
    n_modes: int
    directions: int
    vehicle_dofs: int | None
    n_states: int
    log_columns: int
    log_bytes: int
    model_bytes: int
    files: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)
    columns: tuple[str, ...] | None = None
    resolved: ResolvedRun | None = field(default=None, repr=False, compare=False)
    modal: ModalModel | None = field(default=None, repr=False, compare=False)

    @property
    def scenario(self) -> Scenario:
        """The scenario the plan is for."""
        return self._resolved.scenario

    @property
    def kind(self) -> VehicleKind:
        """The vehicle kind."""
        return self._resolved.kind

    @property
    def prepared(self) -> Any:
        """The kind's description of the vehicle (``kind.prepare``, run once)."""
        return self._resolved.prepared

    @property
    def reach(self) -> Reach:
        """How far the contacts reach about ``vehicle.start_m`` [m]."""
        return self._resolved.reach

    @property
    def profile_extent_m(self) -> tuple[float, float] | None:
        """``(start, end)`` [m] of the irregularity the run covers (``None``: none read)."""
        return self._resolved.profile_extent_m

    @property
    def integrator(self) -> str:
        """The integrator of the run."""
        return self.scenario.simulation.integrator

    @property
    def _resolved(self) -> ResolvedRun:
        if self.resolved is None:
            raise ValueError("this RunPlan was made without its resolved run (resolved=None)")
        return self.resolved

    def lines(self) -> list[str]:
        """What was checked, one line each (``vbi validate`` prints them)."""
        how = "default: until the last contact leaves the bridge" if self.default_duration else ""
        steps = f"{self.steps} steps of {self.time_step_s:g} s" + (
            "" if self.fixed_step else " at most (error-controlled: at least that many steps)"
        )
        dofs = "?" if self.vehicle_dofs is None else str(self.vehicle_dofs)
        out = [
            f"bridge: {self.bridge_length_m:g} m, spans {', '.join(f'{s:g}' for s in self.spans_m)}"
            f" m, {self.n_modes} modes x {self.directions} direction(s)",
            f"duration: {self.duration_s:.6g} s" + (f" ({how})" if how else ""),
            f"steps: {steps}; samples: {self.samples}"
            + (f"; integrator: {self.integrator}" if self.resolved is not None else ""),
            f"states: {self.n_states} (2 x {dofs} vehicle DOFs + 2 x {self.n_modes} modes)",
            f"log: {self.samples} x about {self.log_columns} columns = {_size(self.log_bytes)}; "
            f"model: "
            f"about {_size(self.model_bytes)} (limits {_size(MAX_BYTES)} each)",
        ]
        out += [f"file: {f}" for f in self.files]
        out += [f"note: {n}" for n in self.notes]
        return out


def _size(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} TiB"  # pragma: no cover


def _check_time(scenario: Scenario, duration: float, default: bool) -> tuple[int, int]:
    """Steps and samples of the run; too few or too many is an error."""
    sim = scenario.simulation
    dt, rate = sim.time_step_s, sim.output_rate_hz
    run = f"the run's {duration:.6g} s" + (
        " (the default duration: until the last contact leaves the bridge)"
        if default
        else " (simulation.duration_s)"
    )
    steps = math.ceil(duration / dt * (1 - 1e-12))
    if steps < MIN_STEPS:
        raise ScenarioError(
            f"simulation.time_step_s = {dt:g} s is too long for {run}: {steps} step(s), at "
            f"least {MIN_STEPS} are needed, so time_step_s <= {duration / MIN_STEPS:.6g} s"
        )
    if steps > MAX_STEPS:
        raise ScenarioError(
            f"simulation.time_step_s = {dt:g} s makes {steps:.4g} steps of {run}, more than the "
            f"limit of {MAX_STEPS:.0e}: take a longer step or a shorter simulation.duration_s"
        )
    samples = math.floor(duration * rate * (1 + 1e-12)) + 1
    if samples < MIN_SAMPLES:
        raise ScenarioError(
            f"simulation.output_rate_hz = {rate:g} Hz logs {samples} sample(s) over {run}: at "
            f"least {MIN_SAMPLES} are needed, so output_rate_hz >= "
            f"{(MIN_SAMPLES - 1) / duration:.6g} Hz"
        )
    return steps, samples


#: where a kind's description lists its contacts' distances behind ``start_m``, and the key
_OFFSETS = (
    ("contact_offsets_m", "the contact offsets of the vehicle"),  # LinearVehicleModel
    ("offsets_m", "vehicle.offsets_m"),  # the axles of a moving force
)


def _contact_offsets(prepared: Any) -> tuple[np.ndarray | None, str]:
    """Distances of the contacts behind ``start_m`` [m] and the key that sets them, if the
    kind's description lists them (linear vehicles, moving forces); ``(None, "")`` otherwise."""
    for attr, key in _OFFSETS:
        offsets = getattr(prepared, attr, None)
        if offsets is not None:
            return np.asarray(offsets, dtype=float).ravel(), key
    return None, ""


def _check_motion(
    scenario: Scenario,
    bridge: BridgeExtent,
    offsets: tuple[np.ndarray | None, str],
    reach: Reach,
    duration: float,
    notes: list[str],
) -> None:
    """Speed and step against the spans and the contact spacing; where the vehicle meets the
    bridge (a run that ends before it does is a note)."""
    v, dt = scenario.vehicle, scenario.simulation.time_step_s
    speed = v.speed_mps
    per_step = speed * dt
    moving = (
        f"vehicle.speed_kmh = {v.speed_kmh:g} ({speed:.4g} m/s) with simulation.time_step_s = "
        f"{dt:g} s moves a contact {per_step:.4g} m per step"
    )
    shortest = min(bridge.spans_m)
    if per_step * STEPS_PER_SPAN > shortest:
        what = (
            f"crosses the whole bridge ({bridge.length_m:g} m) in one step"
            if per_step >= bridge.length_m
            else f"crosses the shortest span ({shortest:g} m, {bridge.spans_key}) in "
            f"{shortest / per_step:.3g} step(s)"
        )
        raise ScenarioError(
            f"{moving}: it {what}; at least {STEPS_PER_SPAN} steps per span are needed, so "
            f"time_step_s <= {shortest / (STEPS_PER_SPAN * speed):.4g} s at this speed"
        )
    distances, key = offsets
    if distances is not None and distances.size > 1:
        gaps = np.diff(np.sort(distances))
        gaps = gaps[gaps > 1e-9]
        if gaps.size and per_step > gaps.min() / 2:
            d = float(gaps.min())
            raise ScenarioError(
                f"{moving}, more than half the shortest contact spacing {d:g} m ({key}): the "
                f"axle-passing frequency V / d = {speed / d:.4g} Hz needs two steps per period, "
                f"so time_step_s <= {d / (2 * speed):.4g} s at this speed"
            )
    if v.start_m - reach.last_contact_m >= bridge.length_m:
        raise ScenarioError(
            f"vehicle.start_m = {v.start_m:g} m puts the whole vehicle (its last contact "
            f"{reach.last_contact_m:g} m behind start_m) past the bridge end at "
            f"{bridge.length_m:g} m at t = 0: it only moves away, the bridge is never loaded; "
            f"give a start_m below {bridge.length_m + reach.last_contact_m:g} m"
        )
    # the front of the vehicle: start_m plus its reach ahead (contacts ahead of start_m on a
    # multibody vehicle, a margin on the others)
    front_end = v.start_m + reach.ahead_m + speed * duration
    if front_end <= 0.0:
        # a deliberate run on the rigid approach (wheel defects, ride on rigid track) is
        # allowed with an explicit duration, and said
        notes.append(
            f"the vehicle stays on the rigid approach: its front (vehicle.start_m = "
            f"{v.start_m:g} m plus {reach.ahead_m:g} m) reaches s = {front_end:.4g} m by the end "
            f"of the run (simulation.duration_s = {duration:g} s at {speed:.4g} m/s), so the "
            "bridge is not loaded"
        )


def _check_alignment(
    scenario: Scenario, kind: VehicleKind, bridge: BridgeExtent, front_m: float
) -> None:
    """The ``[track]`` segments of a 3D vehicle cover the run on the bridge (module rules)."""
    segments = scenario.track.segments
    if not (kind.needs_alignment and segments):
        return
    length = sum(float(seg["length_m"]) for seg in segments)
    need = min(front_m, bridge.length_m)
    if length < need - 1e-9:
        where = (
            f"the bridge ends at {bridge.length_m:g} m"
            if need == bridge.length_m
            else f"the vehicle's front reaches s = {front_m:.6g} m at the end of the run"
        )
        raise ScenarioError(
            f"track.segments: the alignment is {length:g} m long (the sum of its segments' "
            f"length_m) but the run needs it to s = {need:.6g} m ({where}): beyond its last "
            "segment the track would continue straight; give segments at least "
            f"{need:.6g} m long"
        )


def _check_sensors(scenario: Scenario, bridge: BridgeExtent) -> None:
    for name, s in scenario.bridge.sensors_m.items():
        if not 0.0 <= s <= bridge.length_m:
            raise ScenarioError(
                f"bridge.sensors_m.{name} = {s:g} m is off the bridge: allowed 0 to "
                f"{bridge.length_m:g} m (the bridge length)"
            )


def _check_irregularity(
    scenario: Scenario, need: tuple[float, float], files: list[str], notes: list[str]
) -> int:
    """Profile files and PSD band against the run's extent ``need`` [m]; the number of
    profile samples the run generates."""
    irr = scenario.irregularity
    a, b = need
    if irr.kind == "measured":
        for key in ("file", "file_right"):
            name = getattr(irr, key)
            if not name:
                continue
            prof = check_profile_csv(f"irregularity.{key}", name, scenario.base_dir)
            if prof.start_m > a + 1e-9 or prof.end_m < b - 1e-9:
                raise ScenarioError(
                    f"irregularity.{key} = {name!r}: {prof.path} covers {prof.start_m:g} to "
                    f"{prof.end_m:g} m, but the run needs {a:g} to {b:g} m (from the last "
                    "contact at t = 0 to the leading one at the end, with the vehicle's "
                    "margins): a shorter profile would be padded with zeros (steps at its "
                    "ends); give a profile over the whole range or a shorter "
                    "simulation.duration_s"
                )
            files.append(
                f"irregularity.{key} {prof.path}: {prof.n_samples} samples every "
                f"{prof.spacing_m:g} m over {prof.start_m:g} to {prof.end_m:g} m (the run needs "
                f"{a:g} to {b:g} m)"
            )
        return 0
    if irr.kind != "psd":
        return 0
    if irr.wavelength_min_m < 2.0 * irr.spacing_m:
        raise ScenarioError(
            f"irregularity.wavelength_min_m = {irr.wavelength_min_m:g} m is shorter than twice "
            f"irregularity.spacing_m = {irr.spacing_m:g} m (Nyquist: a wavelength needs two "
            f"samples): take wavelength_min_m >= {2 * irr.spacing_m:g} m or spacing_m <= "
            f"{irr.wavelength_min_m / 2:g} m"
        )
    length = b - a
    if 2.0 * irr.spacing_m > length:
        raise ScenarioError(
            f"irregularity.spacing_m = {irr.spacing_m:g} m is more than half the profile the "
            f"run needs ({length:.4g} m): take spacing_m <= {length / 2:.4g} m"
        )
    top = min(irr.wavelength_max_m, length / 2)
    if irr.wavelength_min_m >= top:
        raise ScenarioError(
            f"irregularity.wavelength_min_m = {irr.wavelength_min_m:g} m is not below the "
            f"longest wavelength the run's profile of {length:.4g} m holds ({top:.4g} m: "
            "half its length): take a shorter wavelength_min_m"
        )
    if top < irr.wavelength_max_m:
        notes.append(
            f"irregularity.wavelength_max_m = {irr.wavelength_max_m:g} m is clipped to "
            f"{top:.4g} m, half the length of the run's profile ({length:.4g} m)"
        )
    sides = 1 if irr.same_left_right else 2
    faces = 0
    if irr.lateral_psd:
        same = irr.same_left_right
        if irr.lateral_same_left_right is not None:
            same = irr.lateral_same_left_right
        faces = (1 if same else 2) * (2 if irr.stabilizing_psd else 1)
    return int(length / irr.spacing_m + 1) * (sides + faces)


def _check_vehicle_model(scenario: Scenario, prepared: Any) -> None:
    """What the kind's ``prepare`` does not check of a matrix vehicle: the contact law's
    constants, the vectors' lengths and the positivity of stiffness and damping."""
    if not isinstance(prepared, LinearVehicleModel):
        return
    try:
        build_contact_law(scenario.contact, prepared)
    except ValueError as exc:
        raise ScenarioError(f"{exc} (vehicle.kind = {scenario.vehicle.kind!r})") from None
    n = prepared.n_dofs
    if np.shape(prepared.vertical_dofs) != (n,):
        raise ScenarioError(
            f"vehicle.parameters.vertical_dofs has {np.size(prepared.vertical_dofs)} entries; "
            f"the vehicle has {n} DOFs ({', '.join(prepared.dof_names)}): give one per DOF"
        )
    if np.any(np.asarray(prepared.contact_offsets_m) < 0):
        raise ScenarioError(
            f"vehicle.parameters.contact_offsets_m = {prepared.contact_offsets_m.tolist()}: the "
            "distances behind the leading contact must be >= 0"
        )
    names = list(prepared.contact_names)
    if len(set(names)) != len(names):
        twice = sorted({c for c in names if names.count(c) > 1})
        raise ScenarioError(f"vehicle.parameters.contact_names: {twice[0]!r} is given twice")
    for key in ("stiffness", "damping"):
        matrix = np.asarray(getattr(prepared, key), dtype=float)
        eig = np.linalg.eigvalsh(matrix)
        if eig.min() < -1e-9 * max(abs(eig).max(), 1.0):
            raise ScenarioError(
                f"vehicle.parameters.{key}: the matrix has the negative eigenvalue "
                f"{eig.min():.4g}; a {key} matrix must be positive semi-definite"
            )


def _check_accuracy(scenario: Scenario, notes: list[str]) -> bool:
    """Whether the run is fixed-step; a loose error-controlled accuracy is an error."""
    sim = scenario.simulation
    if sim.fixed_step:
        return True
    if sim.integrator not in ERROR_CONTROLLED:
        notes.append(
            f"simulation.integrator = {sim.integrator!r} has no error control: the run takes "
            f"fixed steps of simulation.time_step_s = {sim.time_step_s:g} s"
        )
        return True
    if sim.accuracy > MAX_ACCURACY:
        raise ScenarioError(
            f"simulation.accuracy = {sim.accuracy:g} is too loose for an error-controlled run "
            f"(the integrator accepts local errors of about that relative size): allowed "
            f"<= {MAX_ACCURACY:g}"
        )
    return False


def _check_integrator(scenario: Scenario, prepared: Any) -> None:
    """The exponential integrator needs a linear vehicle (the fused vertical system) or moving
    forces (:mod:`vbi.moving_force_route`); Newmark a linear vehicle."""
    sim = scenario.simulation
    if sim.integrator == "exponential_rk4" and isinstance(prepared, AxleLoads):
        return
    if sim.integrator in EXPONENTIAL_INTEGRATORS and not isinstance(prepared, LinearVehicleModel):
        raise ScenarioError(
            f"simulation.integrator = {sim.integrator!r} integrates a linear vehicle on a "
            f"vertical bridge (the linear vehicle kinds); vehicle.kind = "
            f"{scenario.vehicle.kind!r} needs a Drake integrator: use one of "
            + ", ".join(repr(k) for k in INTEGRATOR_ORDER if k not in EXPONENTIAL_INTEGRATORS)
        )


def _check_columns(
    scenario: Scenario,
    kind: VehicleKind,
    prepared: Any,
    modal: ModalModel | None,
    lateral: bool,
    notes: list[str],
) -> tuple[str, ...] | None:
    """The run's logged columns, and the ``[sensors]`` names checked against them, before
    anything of the coupled model is built.

    A linear kind states its columns (:attr:`VehicleKind.columns`); a multibody kind's come
    from its plant, which is built here alone (no bridge, a smooth track: under a second)
    only when ``[sensors]`` names columns, else ``None`` (nothing to check). A library
    line's sensors come from its mesh (:func:`vbi.run_plan.library_sensor_names`): its reduced
    model carries no single EI, so it logs strain but no moment."""
    cfg = scenario.sensors
    if not (cfg.gain or cfg.delay_s) and (kind.columns is None or modal is None):
        return None  # nothing to check, and the columns wait for the build
    c = scenario.contact
    profile = bool(c.wheel_out_of_round or c.wheel_flats) or (
        "irregularity" in kind.scenario_keys and scenario.irregularity.kind != "none"
    )
    strains = list(scenario.bridge.strain_fibre_m)
    if modal is not None:
        sensors = list(modal.sensors_m)
        strains = list(modal.strain_fibres_m)
        moments = bool(strains) and modal.flexural_rigidity_Nm2 is not None
    else:  # a library line: every other bridge's modes are known here (analytic_modal)
        sensors, moments = library_sensor_names(scenario), False
    bridge = bridge_columns(sensors, strains, moments, lateral)
    if kind.columns is not None:
        vehicle = kind.columns(prepared, profile)
    else:
        vehicle = _plant_columns(scenario, kind, prepared)
    columns = [n for names in bridge.values() for n in names] + vehicle
    check_columns(cfg, columns)
    return tuple(columns)


def _plant_columns(scenario: Scenario, kind: VehicleKind, prepared: Any) -> list[str]:
    """The columns a multibody kind logs, from its plant built alone on a scratch builder."""
    setup = VehicleSetup(
        prepared=prepared,
        vehicle=scenario.vehicle,
        contact=scenario.contact,
        gravity_mps2=scenario.simulation.gravity_mps2,
        irregularity=None,
        alignment=build_alignment(scenario),
        modal=None,
        irregularity_input=False,
    )
    handles = kind.build(DiagramBuilder(), setup)
    return [name for port in handles.logged.values() for name in port.columns]


def _check_stability(scenario: Scenario, steps: int, model: ModalModel | None) -> None:
    """A fixed explicit step must be stable for the bridge's modes (see the module rules)."""
    sim = scenario.simulation
    if model is None:
        return
    omega, zeta = model.omegas, model.damping_ratios
    growth = step_amplification(sim.integrator, omega, zeta, sim.time_step_s)
    if growth is None:
        return
    total = steps * np.log(np.maximum(growth, 1.0))
    bad = np.flatnonzero(total > math.log(MAX_GROWTH))
    if bad.size == 0:
        return
    k = int(bad[0])
    f = model.frequencies_hz[k]
    duration = steps * sim.time_step_s

    def ok(dt: float) -> bool:
        g = step_amplification(sim.integrator, omega, zeta, dt)
        return bool(np.all(duration / dt * np.log(np.maximum(g, 1.0)) <= math.log(MAX_GROWTH)))

    lo, hi = 0.0, sim.time_step_s  # bisection on the largest stable step
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid > 0 and ok(mid) else (lo, mid)
    keep = int(np.flatnonzero(total > math.log(MAX_GROWTH))[0])
    modes_key = "track.slab.n_modes" if scenario.track.kind != "none" else "bridge.n_modes"
    raise ScenarioError(
        f"simulation.integrator = {sim.integrator!r} at the fixed simulation.time_step_s = "
        f"{sim.time_step_s:g} s is unstable for bridge mode {k + 1} ({model.descriptions[k]}; "
        f"{f:.4g} Hz, 2 pi f dt = {2 * math.pi * f * sim.time_step_s:.3g}): its amplitude would "
        f"grow {growth[k]:.4g} times per step, {math.exp(min(total[k], 700.0)):.3g} times over "
        f"the run's {steps} steps (allowed: {MAX_GROWTH:g}). Take simulation.time_step_s <= "
        f"{lo:.3g} s, keep {modes_key} <= {keep} (the modes this step carries), or use an "
        "implicit integrator (radau3; exponential_rk4 for a linear vehicle)"
    )


#: sampling of the contacts' path for the running surface's modal mass [m] (a rail's 4.7 kHz
#: bending wave is 0.67 m long), and the most points sampled
PATH_SPACING_M = 0.02
PATH_POINTS = 10_000
#: a wheel's static load on a rigid track is its share of the weight: a stiff linear spring
#: per contact gives it (exactly for a statically determinate vehicle, whatever the law)
RIGID_CONTACT_N_PER_M = 1e9


def _check_contact_stability(
    scenario: Scenario,
    prepared: Any,
    modal: ModalModel | None,
    offsets: np.ndarray | None,
    duration: float,
) -> None:
    """``exponential_rk4`` takes the contact springs explicitly (RK4): the contact frequency
    at the static wheel loads against RK4's stability polynomial (see the module rules)."""
    sim, v = scenario.simulation, scenario.vehicle
    if sim.integrator != "exponential_rk4" or not isinstance(prepared, LinearVehicleModel):
        return
    law = build_contact_law(scenario.contact, prepared)
    proxy = {"law": "linear", "stiffness_N_per_m": RIGID_CONTACT_N_PER_M}
    loads = static_contact_forces(prepared, gravity_mps2=sim.gravity_mps2, law=proxy)
    m_w = wheel_masses(prepared.mass, prepared.contact_map)
    m_r = math.inf
    if modal is not None:
        behind = float(np.max(offsets, initial=0.0)) if offsets is not None else 0.0
        lo, hi = v.start_m - behind, v.start_m + v.speed_mps * duration
        n = int(min(PATH_POINTS, max(2, (hi - lo) / PATH_SPACING_M + 1)))
        m_r = surface_mass(modal.contact_vertical, modal.modal_masses_kg, np.linspace(lo, hi, n))
    k, omega, zeta = contact_oscillators(law, loads, m_w, m_r)
    growth = step_amplification("runge_kutta4", omega, zeta, sim.time_step_s)
    if np.all(growth <= 1.0 + 1e-12):
        return
    i = int(np.argmax(growth))

    def ok(dt: float) -> bool:
        return bool(np.all(step_amplification("runge_kutta4", omega, zeta, dt) <= 1.0 + 1e-12))

    lo_h, hi_h = 0.0, sim.time_step_s  # bisection on the largest stable step
    for _ in range(60):
        mid = 0.5 * (lo_h + hi_h)
        lo_h, hi_h = (mid, hi_h) if ok(mid) else (lo_h, mid)
    surface = f"{m_r:.4g} kg" if math.isfinite(m_r) else "rigid"
    digits = 10.0 ** (math.floor(math.log10(lo_h)) - 3)
    lo_h = math.floor(lo_h / digits) * digits  # 4 digits, rounded down: a step it accepts
    raise ScenarioError(
        f"simulation.integrator = 'exponential_rk4' at simulation.time_step_s = "
        f"{sim.time_step_s:g} s is unstable for the contact {prepared.contact_names[i]!r}: it "
        f"takes the contact springs explicitly (RK4), and the wheel ({m_w[i]:.4g} kg) on the "
        f"contact stiffness {k[i]:.4g} N/m at its static load {loads[i]:.4g} N against the "
        f"running surface's modal mass under it ({surface}) oscillates at "
        f"{omega[i] / (2 * math.pi):.4g} Hz (omega dt = {omega[i] * sim.time_step_s:.3g}, "
        f"allowed: at most {omega[i] * lo_h:.3g}, RK4's stability bound). Take "
        f"simulation.time_step_s <= {lo_h:.4g} s, or simulation.integrator = 'newmark' (its "
        "contact forces iterated within the step)"
    )


def _check_modes(scenario: Scenario) -> None:
    b = scenario.bridge
    if b.n_modes <= MAX_MODES:
        return
    extra = ""
    if b.kind == "simply_supported":  # omega_n = (n pi / L)^2 sqrt(EI / m) (Fryba 1999 eq 1.13)
        span = min(b.spans_m)
        per_span = math.ceil(b.n_modes / len(b.spans_m))
        f = (
            (per_span * math.pi / span) ** 2
            * math.sqrt(b.youngs_modulus_Pa * b.second_moment_m4 / b.mass_per_length_kg_per_m)
            / (2 * math.pi)
        )
        extra = f" (the highest is near {f:.3g} Hz)"
    raise ScenarioError(
        f"bridge.n_modes = {b.n_modes} is above the limit of {MAX_MODES} modes{extra}: keep "
        "the modes the run can resolve"
    )


def check_runnable(scenario: Scenario) -> RunPlan:
    """Check that ``scenario`` can run, completely and before anything is built.

    See the module docstring for the rules and limits.

    Returns
    -------
    RunPlan
        Duration, steps, samples, states and sizes of the run, the files checked and notes,
        and the resolved run (:attr:`RunPlan.resolved`: its scenario has the default
        integrator and step resolved, :func:`vbi.run_plan.resolve_run`).

    Raises
    ------
    ScenarioError
        The first check that fails, naming the key, its value and what is allowed.
    """
    _check_modes(scenario)
    resolved = resolve_run(scenario)
    scenario = resolved.scenario  # with the integrator and step resolved
    sim, v = scenario.simulation, scenario.vehicle
    check_output_rate(sim)
    kind, prepared, reach = resolved.kind, resolved.prepared, resolved.reach
    bridge = resolved.bridge
    _check_sensors(scenario, bridge)
    duration, default = resolved.duration_s, resolved.default_duration
    if default and duration > MAX_DEFAULT_DURATION_S:
        raise ScenarioError(
            f"vehicle.start_m = {v.start_m:g} m at vehicle.speed_kmh = {v.speed_kmh:g} gives a "
            f"default duration (until the last contact leaves the bridge) of {duration:.4g} s, "
            f"more than the limit of {MAX_DEFAULT_DURATION_S:g} s of simulated time: start "
            f"closer to the bridge (s = 0) or give simulation.duration_s"
        )
    steps, samples = _check_time(scenario, duration, default)
    offsets = _contact_offsets(prepared)
    notes: list[str] = []
    _check_motion(scenario, bridge, offsets, reach, duration, notes)
    _check_alignment(scenario, kind, bridge, v.start_m + reach.ahead_m + v.speed_mps * duration)
    _check_vehicle_model(scenario, prepared)
    fixed = _check_accuracy(scenario, notes)
    _check_integrator(scenario, prepared)
    modal = resolved.modal  # the analytic modes, where the default step needed them
    if modal is None:
        needed = fixed or bool(scenario.sensors.gain or scenario.sensors.delay_s)
        modal = analytic_modal(scenario, needed)
    if fixed:
        _check_stability(scenario, steps, modal)
        _check_contact_stability(scenario, prepared, modal, offsets[0], duration)
    files = list(bridge.files)
    profile_samples = 0
    if resolved.profile_extent_m is not None:
        profile_samples = _check_irregularity(scenario, resolved.profile_extent_m, files, notes)
    # sizes: states, logged table, model
    n_modes = scenario.bridge.n_modes
    directions = 3 if kind.multibody and scenario.bridge.kind == "library" else 1
    logged = _check_columns(scenario, kind, prepared, modal, directions > 1, notes)
    dofs = kind.n_dofs(prepared) if kind.n_dofs is not None else None
    # a mode of a 3D deck is one modal coordinate with vertical, lateral and torsion shapes
    n_states = 2 * (dofs or 0) + 2 * n_modes
    n_sensors = bridge.n_sensors + len(scenario.bridge.sensors_m)
    # the contacts of a multibody vehicle are not known before the build: a guess of one per
    # two DOFs gives 51 and 495 columns for the 6-DOF bogie and the 80-DOF two-car train
    # against the 73 and 475 of their built models
    n_contacts = (dofs or 0) // 2 if offsets[0] is None else offsets[0].size
    columns = n_sensors * (3 + 2 * (directions > 1)) + 3 * (dofs or 0) + 6 * n_contacts
    columns += 2 * len(scenario.bridge.strain_fibre_m)  # strain and moment
    log_bytes = samples * columns * 8
    if log_bytes > MAX_BYTES:
        raise ScenarioError(
            f"the logged table would take {_size(log_bytes)} ({samples:.4g} samples x "
            f"{columns} columns x 8 bytes), more than the limit of {_size(MAX_BYTES)}: lower "
            f"simulation.output_rate_hz = {sim.output_rate_hz:g} Hz or the duration "
            f"({duration:.6g} s)"
        )
    bridge_bytes = 8 * n_modes * directions * (4 * bridge.n_grid + 8 * len(bridge.spans_m))
    jacobian = 8 * n_states**2 if sim.integrator in IMPLICIT else 0
    profile_bytes = 8 * 4 * profile_samples
    model_bytes = bridge_bytes + jacobian + profile_bytes
    if model_bytes > MAX_BYTES:
        parts = [
            f"{what} {_size(n)}"
            for what, n in (
                (f"bridge.n_modes = {n_modes} shape tables", bridge_bytes),
                (f"the dense Jacobian of simulation.integrator = {sim.integrator!r} "
                 f"({n_states} states squared x 8 bytes)", jacobian),
                (f"the irregularity at irregularity.spacing_m = "
                 f"{scenario.irregularity.spacing_m:g} m ({profile_samples:.4g} samples)",
                 profile_bytes),
            )
            if n > 0.1 * MAX_BYTES
        ]  # fmt: skip
        raise ScenarioError(
            f"the model would take about {_size(model_bytes)} ({'; '.join(parts)}), more than "
            f"the limit of {_size(MAX_BYTES)}"
        )
    return RunPlan(
        duration_s=float(duration),
        default_duration=default,
        time_step_s=sim.time_step_s,
        fixed_step=fixed,
        steps=steps,
        samples=samples,
        bridge_length_m=bridge.length_m,
        spans_m=bridge.spans_m,
        n_modes=n_modes,
        directions=directions,
        vehicle_dofs=dofs,
        n_states=n_states,
        log_columns=columns,
        log_bytes=log_bytes,
        model_bytes=model_bytes,
        files=tuple(files),
        notes=tuple(notes),
        columns=logged,
        resolved=resolved,
        modal=modal,
    )
