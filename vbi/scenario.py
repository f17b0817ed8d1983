"""Typed scenario: what to simulate, as frozen dataclasses loaded from TOML.

A scenario file has the top-level keys ``name`` and ``description`` and the tables
``[simulation]``, ``[bridge]``, ``[vehicle]``, ``[contact]``, ``[irregularity]``, ``[track]``
and ``[sensors]``. Every key is checked when the file is read (:func:`load_scenario`); an error
names the key, the value and the allowed range. ``vbi keys`` prints every key with its default
and range.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bridges.library import bridge_names, get_bridge, is_straddle
from bridges.slab_track import RAIL_END_MARGIN_M, SlabTrack, SlabTrackParameters
from vbi import kinds
from vbi.checked_csv import decode_utf8
from vbi.config import ScenarioError, choice, from_table, non_negative, positive, value
from vbi.file_checks import check_modal_table
from vbi.integrators import INTEGRATORS, check_newmark
from vbi.sensor_effects import SensorsConfig
from vbi.track.contact_profile import parse_wheel_defects
from vbi.track.irregularity import psd_names
from vbi.track.load_spread import KERNELS
from vbi.track.segment_tables import alignment_from_tables

CONTACT_LAWS = ("linear", "polynomial", "iwtcm", "hertz")


@dataclass(frozen=True)
class SimulationConfig:
    """How to integrate and log."""

    integrator: str | None = choice(
        "integration scheme; default: the vehicle kind's (exponential_rk4 for the linear "
        "kinds and a moving force (exact for its time-only loads), runge_kutta3 for the "
        "multibody kinds: listed below)",
        INTEGRATORS,
        None,
    )
    time_step_s: float | None = value(
        "fixed step, or maximum step when error-controlled [s]; default: 1 ms, or for an "
        "explicit integrator at a fixed step the longest of 1, 0.5, 0.2, 0.1 ms... stable for "
        "every mode of simply supported spans or a modal table (listed below)",
        None,
        gt=0.0,
    )
    fixed_step: bool = value("fixed step (true) or error-controlled (false)", True)
    accuracy: float = positive("target accuracy of error-controlled integration", 1e-6, lt=1.0)
    output_rate_hz: float = positive("logging rate [Hz]", 1000.0)
    duration_s: float | None = value(
        "simulated time [s]; default: until the last contact leaves the bridge", None, gt=0.0
    )
    gravity_mps2: float = non_negative("gravitational acceleration [m/s^2]", 9.81)
    static_equilibrium: bool = value("start from static equilibrium under gravity", True)
    steady_start: bool = value(
        "start in quasi-static steady motion at speed (in a curve: swung out, the centripetal "
        "load on guide and side forces) instead of at rest; multibody vehicles",
        False,
    )
    divergence_limit: float = positive("any |state| above this stops the run as diverged", 1e6)
    newmark_gamma: float = value(
        "Newmark's gamma for integrator = 'newmark' (seed 004 eq 35; 0.5 average acceleration)",
        0.5,
    )
    newmark_beta: float = value(
        "Newmark's beta for integrator = 'newmark' (seed 004 eq 34; 0.25 average acceleration; "
        "at least (gamma + 1/2)^2 / 4, unconditionally stable)",
        0.25,
    )


@dataclass(frozen=True)
class BridgeConfig:
    """The bridge as a modal model."""

    kind: str = choice(
        "bridge model: independent simply supported spans (analytic), a line of spans on "
        "elastic supports (span_line: beam elements reduced to modes), a modal table, a "
        "library bridge",
        ("simply_supported", "span_line", "modal_table", "library"),
        "simply_supported",
    )
    spans_m: tuple[float, ...] = value("span lengths [m]", (25.0,), gt=0.0, nonempty=True)
    youngs_modulus_Pa: float = positive("Young's modulus E [Pa]", 3.5e10)
    second_moment_m4: float = positive("second moment of area I [m^4]", 1.3901)
    mass_per_length_kg_per_m: float = positive("mass per unit length [kg/m]", 18358.0)
    n_modes: int = positive("number of modes kept", 20)
    damping_ratio: float = non_negative("modal damping ratio of every mode [-]", 0.0, lt=1.0)
    rayleigh_frequencies_hz: tuple[float, ...] = value(
        "two frequencies [Hz] for Rayleigh damping (replaces damping_ratio)", (), gt=0.0
    )
    rayleigh_damping_ratios: tuple[float, ...] = value(
        "damping ratios at rayleigh_frequencies_hz", (), ge=0.0, lt=1.0
    )
    table: str = value("modal table (.npz) for kind = 'modal_table', relative to the file", "")
    sensors_m: dict[str, float] = value("extra named sensor points {name = s [m]}", {}, ge=0.0)
    name: str = value(
        "library bridge for kind = 'library' (bridges.library.bridge_names(), e.g. "
        "'seed003_mixed_line')",
        "",
    )
    model: str = choice("FE model of a library bridge", ("frame", "shell"), "frame")
    method: str = choice(
        "reduction of a library bridge: the paper's CMS, Craig-Bampton or the full FE modes",
        ("paper", "craig_bampton", "full"),
        "paper",
    )
    substructure_modes: int = positive("modes kept per substructure (library CMS)", 30)
    mesh_size_m: float | None = value(
        "girder mesh size of a library bridge [m] (default 0.5 frame, 0.2 shell)", None, gt=0.0
    )
    stiffness_factor: float = positive(
        "factor on the bridge stiffness: frequencies x sqrt(stiffness_factor / mass_factor)", 1.0
    )
    mass_factor: float = positive("factor on the bridge mass: modal masses x mass_factor", 1.0)
    strain_fibre_m: dict[str, float] = value(
        "strain output {sensor = z [m]}: height of the gauge's fibre above the neutral axis "
        "(negative below) for sensors of bridge.sensors_m; logs bridge_<sensor>_strain = "
        "-z w'' (tension positive; w upward) and, where EI is known (simply_supported, "
        "span_line), bridge_<sensor>_moment_Nm = EI w'' (sagging positive); |z| at most a "
        "quarter of the shortest span (a deeper member is no Euler-Bernoulli beam). "
        "Curvatures: analytic (simply_supported, straddle library lines), the beam elements "
        "(span_line), second-order differences of the FE shapes (library FE/CMS lines), or "
        "a modal table's vertical_curvature",
        {},
    )
    static_correction: bool = value(
        "static correction of the bridge sensor outputs (mode-acceleration method: the exact "
        "quasi-static response to the contact forces plus the retained modes' dynamic part; "
        "simply_supported, span_line and library FE lines (their station flexibility), "
        "moving_force and linear vehicles)",
        False,
    )
    support_vertical_stiffness_N_per_m: tuple[float, ...] = value(
        "span_line: vertical spring of each support, in order (one value: all); default rigid",
        (),
        gt=0.0,
    )
    support_rotational_stiffness_Nm_per_rad: tuple[float, ...] = value(
        "span_line: rotational spring to ground at each support, on each span end there "
        "(one value: all); default 0 (pinned)",
        (),
        ge=0.0,
    )
    support_fixity: tuple[float, ...] = value(
        "span_line: the rotational springs to ground as fixity factors f in [0, 1] (0 pinned, "
        "1 clamped), k = 3 EI f / (L (1 - f)) with L the span at an end support, the mean of "
        "the two spans at an interior one (Monforton and Wu 1963); instead of "
        "support_rotational_stiffness_Nm_per_rad",
        (),
        ge=0.0,
        le=1.0,
    )
    continuity_stiffness_Nm_per_rad: tuple[float, ...] = value(
        "span_line: rotational spring joining the two spans across each interior support "
        "(one value: all); default 0 (a hinge: simply supported spans)",
        (),
        ge=0.0,
    )
    continuity_fixity: tuple[float, ...] = value(
        "span_line: the continuity springs as fixity factors f in [0, 1] (0 hinge, 1 "
        "continuous), k = 3 EI f / (L (1 - f)) with L the mean of the two spans; instead of "
        "continuity_stiffness_Nm_per_rad",
        (),
        ge=0.0,
        le=1.0,
    )
    elements_per_span: int | None = value(
        "span_line: Euler-Bernoulli beam elements per span; default max(40, 8 (n_modes / "
        "spans + 2)): 8 or more elements per half wave of the highest mode",
        None,
        gt=0,
    )


@dataclass(frozen=True)
class VehicleConfig:
    """The vehicle: kind, speed, start position and the kind's own parameters."""

    kind: str = value("vehicle model: a registered kind (`vbi keys` lists them)", "sprung_mass")
    speed_kmh: float = positive("forward speed [km/h]", 90.0)
    start_m: float = value(
        "arc length of the leading contact at t = 0 [m]; with direction = -1 its distance "
        "travelled measured from the far end (s = bridge length - start_m: -5 is 5 m before "
        "the far end)",
        0.0,
    )
    direction: int = value(
        "moving_force: direction of travel, 1 towards increasing s (enters at s = 0), -1 towards "
        "s = 0 (enters at the far end; the other axles behind the first at larger s)",
        1,
        choices=(1, -1),
    )
    loads_N: tuple[float, ...] = value("moving_force: load of each axle [N]", (), gt=0.0)
    offsets_m: tuple[float, ...] = value(
        "moving_force: distance of each axle behind the first [m]", (), ge=0.0
    )
    axle_groups: dict[str, tuple[int, ...]] = value(
        "moving_force: named groups of axles (cars, bogies), {name = [axle indices from 0]}, "
        "each axle in one group at most",
        {},
        ge=0,
    )
    group_load_factors: dict[str, float] = value(
        "moving_force: factor on loads_N of the axles of a group {name = factor}; a group "
        "without one: 1",
        {},
        gt=0.0,
    )
    parameters: dict[str, Any] = value("the vehicle kind's own parameters", {})

    @property
    def speed_mps(self) -> float:
        """Forward speed [m/s]."""
        return self.speed_kmh / 3.6


@dataclass(frozen=True)
class ContactConfig:
    """Radial wheel-track law; unset keys take the vehicle's own tyre or wheel values."""

    law: str | None = value("radial law", None, choices=CONTACT_LAWS)
    stiffness_N_per_m: float | None = value("linear stiffness k1 [N/m]", None, gt=0.0)
    quadratic_stiffness_N_per_m2: float | None = value("k2 of F = k1 d + k2 d^2 [N/m^2]", None)
    damping_Ns_per_m: float | None = value("radial damping [N s/m]", None, ge=0.0)
    hertz_G_m_per_N23: float | None = value("Hertz constant G [m/N^(2/3)]", None, gt=0.0)
    no_tension: bool = value("zero force on lift-off (no tension)", True)
    tyre_model: str | None = value(
        "3D tyre model of multibody vehicles: 'linear' (constant radial stiffness, linear slip), "
        "'fiala' (constant radial stiffness, FIALA slip), 'iwtcm' (seed 003 eq 20 radial law, "
        "FIALA slip); default the vehicle's ('iwtcm')",
        None,
        choices=("linear", "fiala", "iwtcm"),
    )
    tyre_radial_stiffness_N_per_m: float | None = value(
        "driving-tyre radial stiffness of tyre_model 'linear' / 'fiala' [N/m] (seed 003: 3, 5, "
        "7 MN/m); default the vehicle's",
        None,
        gt=0.0,
    )
    tyre_quadratic_stiffness_N_per_m2: float | None = value(
        "driving-tyre quadratic radial stiffness k2 of tyre_model 'linear' / 'fiala', "
        "F = k d + k2 d^2 [N/m^2] (the IWTCM's: 2.91e8); default 0 (sms_train, bogie_3d)",
        None,
    )
    wheel_out_of_round: list[dict[str, Any]] = value(
        "linear vehicles and the tyred 3D kinds (sms_train, bogie_3d): out-of-round wheels or "
        "tyres, each {wheel = contact or tyre name, order = n (integer >= 1), amplitude_m = a "
        "(>= 0), phase_rad = phi (default 0)}: a radius deviation a cos(n x / R + phi) under "
        "that wheel, x the distance rolled, R vehicle.parameters.wheel_radius_m (a tyre's own "
        "radius)",
        [],
    )
    wheel_flats: list[dict[str, Any]] = value(
        "linear vehicles: wheel flats, each {wheel = contact name, depth_m (>= 0), length_m "
        "(> 0), angle_rad (default 0: the turn until the flat reaches the contact)}: a "
        "haversine dip once per revolution 2 pi R",
        [],
    )


@dataclass(frozen=True)
class IrregularityConfig:
    """Track irregularity: vertical profile of the running surfaces and, for 3D (multibody)
    vehicles, an optional lateral (alignment) profile of the side faces the guide and
    stabilizing tyres run on."""

    kind: str = choice("irregularity source", ("none", "psd", "measured"), "none")
    psd: str = value("PSD name (see `vbi psd`)", "fra_class_5")
    lateral_psd: str = value(
        "PSD of the side faces' lateral (alignment) profile, 3D vehicles only; '' for none", ""
    )
    lateral_same_left_right: bool | None = value(
        "one side-face profile for both faces (a pure alignment of the beam); false: independent "
        "left and right faces (seed 000 eq 22's z_GLe, z_GRe) even when the running surfaces "
        "share one profile; default: same_left_right",
        None,
    )
    lateral_seed: int | None = value(
        "random seed of the side-face profiles; default seed + 2000029", None, ge=0
    )
    stabilizing_psd: str = value(
        "PSD of the lower side faces' lateral profile (the straddle stabilizing tyres' faces, "
        "seed 000 eq 22's z_SLe, z_SRe; seed lateral seed + 3000017, left/right as the faces); "
        "'' : they share the guide faces' profiles",
        "",
    )
    seed: int = value("random seed of the phases", 1, ge=0)
    wavelength_min_m: float = positive("shortest wavelength [m]", 1.0)
    wavelength_max_m: float = positive("longest wavelength [m]", 80.0)
    spacing_m: float = positive("sample spacing of the profile [m]", 0.05)
    same_left_right: bool = value("one profile for both sides", True)
    file: str = value("measured profile CSV (distance_m, elevation_m), relative to the file", "")
    file_right: str = value("right-side measured profile CSV (default: same as file)", "")
    scale: float = non_negative(
        "factor on the vertical and lateral profiles, generated or measured (irregularity level)",
        1.0,
    )


@dataclass(frozen=True)
class TrackConfig:
    """Horizontal alignment for 3D (multibody) vehicles, and the load spread by the rail and
    sleepers for the vertical kinds (:mod:`vbi.track.load_spread`).

    Each segment is a table ``{type = "straight" | "arc" | "clothoid", length_m = ...}`` with
    ``radius_m`` and ``direction`` (+1 left, -1 right) for arcs, ``radius_start_m`` /
    ``radius_end_m`` for clothoids (``inf`` for a straight end) and an optional cant
    (``cant_rad``; ``cant_start_rad`` / ``cant_end_rad`` on clothoids). Without segments a
    library bridge brings its own alignment, and any other bridge a straight track.
    """

    segments: list[dict[str, Any]] = value("alignment segments, in order", [])
    start_heading_rad: float = value("heading of the first segment [rad]", 0.0)
    design_speed_kmh: float | None = value(
        "design speed for the equilibrium cant atan(V^2/(g R)) of arcs without a cant [km/h]",
        None,
        gt=0.0,
    )
    load_spread_m: float = non_negative(
        "moving_force and linear vehicles on a modal bridge: length over which the rail and "
        "sleepers spread each contact force onto the deck [m], the rail's characteristic length "
        "(4 EI_rail / k)^(1/4) for load_spread_kernel 'winkler', the sleeper spacing for "
        "'en1991_sleepers'; 0: point loads",
        0.0,
    )
    kind: str = choice(
        "the track between the wheels and the bridge: 'none' (the wheels on the deck) or "
        "'slab_on_elastic_layers' (seed 004's rail on fastenings on a slab on CA mortar, on "
        "simply supported girders and an embankment each side, reduced to its modes; "
        "parameters in [track.slab], bridge.kind = 'simply_supported')",
        ("none", "slab_on_elastic_layers"),
        "none",
    )
    slab: dict[str, Any] = value(
        "parameters of track.kind = 'slab_on_elastic_layers' (bridges.slab_track."
        "SlabTrackParameters; `vbi keys` lists them under [track.slab])",
        {},
    )
    load_spread_kernel: str = choice(
        "the load spread: 'winkler' (rail on an elastic foundation, Hetenyi 1946) or "
        "'en1991_sleepers' (EN 1991-2 6.3.6.1: 1/4, 1/2, 1/4 on three sleepers)",
        KERNELS,
        "winkler",
    )


@dataclass(frozen=True)
class Scenario:
    """A whole scenario."""

    name: str = "scenario"
    description: str = ""
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    bridge: BridgeConfig = field(default_factory=BridgeConfig)
    vehicle: VehicleConfig = field(default_factory=VehicleConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    irregularity: IrregularityConfig = field(default_factory=IrregularityConfig)
    track: TrackConfig = field(default_factory=TrackConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    base_dir: Path = Path(".")

    def replace(self, **changes: Any) -> Scenario:
        """A copy with ``changes``; dotted keys reach into tables:
        ``scenario.replace(**{"vehicle.speed_kmh": 60})``."""
        tables: dict[str, dict[str, Any]] = {}
        top = {}
        for key, v in changes.items():
            if "." in key:
                table, sub = key.split(".", 1)
                tables.setdefault(table, {})[sub] = v
            else:
                top[key] = v
        for table, sub in tables.items():
            if table not in TABLES:
                raise ScenarioError(f"{table}: unknown table; allowed {', '.join(TABLES)}")
            current = dataclasses.asdict(getattr(self, table))
            unknown = set(sub) - set(current)
            if unknown:
                raise ScenarioError(f"{table}.{sorted(unknown)[0]}: unknown key")
            current.update(sub)
            top[table] = from_table(TABLES[table], current, table)
        out = dataclasses.replace(self, **top)
        if out.vehicle is self.vehicle and _PREPARED in self.__dict__:
            object.__setattr__(out, _PREPARED, self.__dict__[_PREPARED])  # same vehicle table
        validate(out)
        return out

    def __getstate__(self) -> dict[str, Any]:
        # the prepared vehicle (prepare_vehicle's cache) is not part of the scenario's value
        return {k: v for k, v in self.__dict__.items() if k != _PREPARED}


#: attribute of a :class:`Scenario` holding :func:`prepare_vehicle`'s result (not a field:
#: it is no part of the scenario's value, its equality, hash or ``dataclasses.asdict``)
_PREPARED = "_prepared_vehicle"


def prepare_vehicle(scenario: Scenario) -> Any:
    """The vehicle kind's description of ``scenario``'s vehicle (``kind.prepare``), computed
    once per ``[vehicle]`` table: kept on the scenario and on the copies
    :meth:`Scenario.replace` makes without a change of the ``[vehicle]`` table.

    Raises
    ------
    ScenarioError
        The kind's parameters or its own consistency checks (matrix shapes, loads and
        offsets...) fail.
    """
    v = scenario.vehicle
    kind = kinds.get_kind(v.kind)
    cached = scenario.__dict__.get(_PREPARED)
    if cached is not None and cached[0] is v and cached[1] is kind:
        return cached[2]
    params = from_table(kind.parameters, v.parameters, "vehicle.parameters")
    try:
        prepared = kind.prepare(params, v)
    except ScenarioError:
        raise
    except ValueError as exc:
        raise ScenarioError(f"vehicle.parameters ({v.kind}): {exc}") from None
    object.__setattr__(scenario, _PREPARED, (v, kind, prepared))
    return prepared


TABLES: dict[str, type] = {
    "simulation": SimulationConfig,
    "bridge": BridgeConfig,
    "vehicle": VehicleConfig,
    "contact": ContactConfig,
    "irregularity": IrregularityConfig,
    "track": TrackConfig,
    "sensors": SensorsConfig,
}


def scenario_from_dict(data: dict[str, Any], *, base_dir: Path | str = ".") -> Scenario:
    """Build and validate a :class:`Scenario` from a parsed TOML document."""
    data = dict(data)
    allowed = {"name", "description", *TABLES}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ScenarioError(
            f"{unknown[0]}: unknown top-level key; allowed {', '.join(sorted(allowed))}"
        )
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ScenarioError(f"{key} = {data[key]!r}: must be a string")
    tables = {}
    for key, cls in TABLES.items():
        if key in data and not isinstance(data[key], dict):
            raise ScenarioError(f"{key} = {data[key]!r}: must be a table [{key}]")
        tables[key] = from_table(cls, data.get(key), key)
    # kind-specific vehicle parameters may be written flat in [vehicle]: keep them apart
    scenario = Scenario(
        name=data.get("name", "scenario"),
        description=data.get("description", ""),
        base_dir=Path(base_dir),
        **tables,
    )
    validate(scenario)
    return scenario


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file.

    Raises
    ------
    ScenarioError
        The file is missing, a folder, unreadable or not UTF-8 (the message gives
        ``file:line:column``), not valid TOML, or a key is unknown, missing, mistyped or out
        of range.
    """
    path = Path(path)
    if path.is_dir():
        raise ScenarioError(
            f"scenario {str(path)!r} is a folder, not a scenario file: give a .toml file"
        )
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ScenarioError(f"scenario file {str(path)!r} does not exist") from None
    except OSError as exc:
        raise ScenarioError(f"scenario file {str(path)!r} cannot be read: {exc.strerror}") from None
    text = decode_utf8(raw, str(path), ScenarioError)  # a byte-order mark is dropped
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    data.setdefault("name", path.stem)
    return scenario_from_dict(data, base_dir=path.parent)


def modal_table_size(path: Path) -> int:
    """Number of modes in a modal table file (reads only its frequency array)."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return int(np.asarray(data["frequencies_hz"]).size)
    except FileNotFoundError:
        raise ScenarioError(f"bridge.table = {str(path)!r}: file does not exist") from None
    except (KeyError, ValueError, OSError) as exc:
        raise ScenarioError(f"bridge.table = {str(path)!r}: not a modal table ({exc})") from None


def validate(scenario: Scenario) -> None:
    """Cross-table checks that a single key cannot make (raise :class:`ScenarioError`)."""
    b, v, c, irr = scenario.bridge, scenario.vehicle, scenario.contact, scenario.irregularity
    if b.kind == "modal_table" and not b.table:
        raise ScenarioError("bridge.table is required when bridge.kind = 'modal_table'")
    if b.kind == "library":
        if b.name not in bridge_names():
            raise ScenarioError(
                f"bridge.name = {b.name!r} is not a library bridge: use one of "
                + ", ".join(bridge_names())
            )
    if (
        bool(b.rayleigh_frequencies_hz) != bool(b.rayleigh_damping_ratios)
        or (b.rayleigh_frequencies_hz and len(b.rayleigh_frequencies_hz) != 2)
        or len(b.rayleigh_damping_ratios) not in (0, 2)
    ):
        raise ScenarioError(
            "bridge.rayleigh_frequencies_hz and bridge.rayleigh_damping_ratios must both be "
            f"given with 2 entries, got {list(b.rayleigh_frequencies_hz)} and "
            f"{list(b.rayleigh_damping_ratios)}"
        )
    if v.direction not in (1, -1):
        raise ScenarioError(
            f"vehicle.direction = {v.direction!r} is not allowed: use 1 (towards increasing s) "
            "or -1 (entering at the far end, towards s = 0)"
        )
    kind = kinds.get_kind(v.kind)
    _check_strain_keys(scenario, kind)
    if v.parameters and not dataclasses.fields(kind.parameters):
        raise ScenarioError(f"vehicle.parameters do not apply to vehicle.kind = {v.kind!r}")
    prepared = prepare_vehicle(scenario)  # the kind's own consistency checks
    _check_track(scenario, kind, prepared)
    if scenario.simulation.integrator == "newmark":
        check_newmark(scenario.simulation.newmark_gamma, scenario.simulation.newmark_beta)
    if kind.needs_alignment and scenario.track.segments:
        alignment_from_tables(
            scenario.track.segments,
            start_heading_rad=scenario.track.start_heading_rad,
            design_speed_kmh=scenario.track.design_speed_kmh,
        )
    if b.kind == "modal_table":
        # the whole file checked (vbi.file_checks), not only its frequencies
        n_available = check_modal_table("bridge.table", b.table, scenario.base_dir).n_modes
        if b.n_modes > n_available:
            raise ScenarioError(
                f"bridge.n_modes = {b.n_modes} is more than the bridge has: the modal table "
                f"{b.table!r} holds {n_available} modes (allowed 1..{n_available})"
            )
    if c.law == "hertz" and c.stiffness_N_per_m is not None:
        raise ScenarioError("contact.stiffness_N_per_m does not apply to contact.law = 'hertz'")
    if irr.kind == "psd":
        if irr.wavelength_min_m >= irr.wavelength_max_m:
            raise ScenarioError(
                f"irregularity.wavelength_min_m = {irr.wavelength_min_m} must be smaller than "
                f"irregularity.wavelength_max_m = {irr.wavelength_max_m}"
            )
        for key in ("psd", "lateral_psd"):
            name = getattr(irr, key)
            if (name or key == "psd") and name not in psd_names():
                raise ScenarioError(
                    f"irregularity.{key} = {name!r} is not a known PSD: use one of "
                    + ", ".join(psd_names())
                )
        if irr.lateral_psd and not kind.multibody:
            raise ScenarioError(
                f"irregularity.lateral_psd = {irr.lateral_psd!r} needs a 3D vehicle with side "
                f"faces (vehicle.kind in {sorted(kinds.multibody_kinds())}); got vehicle.kind = "
                f"{v.kind!r}"
            )
    if irr.stabilizing_psd and irr.stabilizing_psd not in psd_names():
        raise ScenarioError(
            f"irregularity.stabilizing_psd = {irr.stabilizing_psd!r} is not a known PSD: use one "
            "of " + ", ".join(psd_names())
        )
    for key, unset in (
        ("lateral_same_left_right", None),
        ("lateral_seed", None),
        ("stabilizing_psd", ""),
    ):
        if getattr(irr, key) != unset and not (irr.kind == "psd" and irr.lateral_psd):
            raise ScenarioError(
                f"irregularity.{key} = {getattr(irr, key)!r} applies to the side faces' "
                "generated profile: set irregularity.kind = 'psd' and irregularity.lateral_psd"
            )
    if irr.kind == "measured" and irr.lateral_psd:
        raise ScenarioError(
            f"irregularity.lateral_psd = {irr.lateral_psd!r} applies to irregularity.kind = "
            "'psd' only (a measured run reads its profiles from files)"
        )
    if irr.kind == "measured" and not irr.file:
        raise ScenarioError("irregularity.file is required when irregularity.kind = 'measured'")
    sim = scenario.simulation
    if sim.steady_start and not kind.multibody:
        raise ScenarioError(
            f"simulation.steady_start = true needs a multibody vehicle (vehicle.kind in "
            f"{sorted(kinds.multibody_kinds())}); got vehicle.kind = {v.kind!r}"
        )
    if sim.time_step_s is not None:  # a default step: checked once resolved (vbi.run_plan)
        check_output_rate(sim)
    _check_kind_keys(scenario, kind)
    if c.wheel_out_of_round or c.wheel_flats:  # a kind that reads them (linear, tyred 3D)
        parse_wheel_defects(
            c.wheel_out_of_round, c.wheel_flats, prepared.contact_names, prepared.wheel_radius_m
        )


def check_output_rate(sim: SimulationConfig) -> None:
    """A fixed step logs at most one sample per step: ``output_rate_hz * time_step_s <= 1``."""
    if sim.output_rate_hz * sim.time_step_s > 1.0 + 1e-9 and sim.fixed_step:
        raise ScenarioError(
            f"simulation.output_rate_hz = {sim.output_rate_hz:g} is faster than the fixed step "
            f"simulation.time_step_s = {sim.time_step_s:g} allows "
            f"(at most {1 / sim.time_step_s:g} Hz)"
        )


def with_simulation(scenario: Scenario, **values: Any) -> Scenario:
    """``scenario`` with the ``[simulation]`` ``values`` a run resolved (the defaults of
    ``integrator`` and ``time_step_s``: :func:`vbi.run_plan.resolve_run`), not validated again;
    the prepared vehicle (:func:`prepare_vehicle`) is kept."""
    out = dataclasses.replace(
        scenario, simulation=dataclasses.replace(scenario.simulation, **values)
    )
    if _PREPARED in scenario.__dict__:
        object.__setattr__(out, _PREPARED, scenario.__dict__[_PREPARED])
    return out


#: the span_line keys (bridges.span_line), each a list over supports or interior supports
SPAN_LINE_KEYS = (
    ("support_vertical_stiffness_N_per_m", 0),
    ("support_rotational_stiffness_Nm_per_rad", 0),
    ("support_fixity", 0),
    ("continuity_stiffness_Nm_per_rad", 1),
    ("continuity_fixity", 1),
)


def _check_strain_keys(scenario: Scenario, kind) -> None:
    """bridge.strain_fibre_m, bridge.static_correction and the span_line keys: names,
    bounds, list lengths and the routes that give curvatures and influence lines."""
    b = scenario.bridge
    n_spans = len(b.spans_m)
    for key, inner in SPAN_LINE_KEYS + (("elements_per_span", None),):
        given = getattr(b, key)
        if b.kind != "span_line":
            if given not in ((), None):
                raise ScenarioError(
                    f"bridge.{key} = {given!r} applies to bridge.kind = 'span_line' only "
                    f"(got bridge.kind = {b.kind!r})"
                )
            continue
        if inner is None:
            continue
        n = n_spans + 1 if inner == 0 else n_spans - 1
        if len(given) not in (0, 1, n):
            where = "support" if inner == 0 else "interior support"
            raise ScenarioError(
                f"bridge.{key} has {len(given)} entries: give one per {where} ({n} for "
                f"{n_spans} spans) or one for all"
            )
    if b.kind == "span_line":
        for a, c in (
            ("support_rotational_stiffness_Nm_per_rad", "support_fixity"),
            ("continuity_stiffness_Nm_per_rad", "continuity_fixity"),
        ):
            if getattr(b, a) and getattr(b, c):
                raise ScenarioError(f"bridge.{a} and bridge.{c} are alternatives: give one")
    unknown = sorted(set(b.strain_fibre_m) - set(b.sensors_m))
    if unknown:
        raise ScenarioError(
            f"bridge.strain_fibre_m.{unknown[0]}: no sensor of that name in bridge.sensors_m "
            f"(defined: {', '.join(b.sensors_m) or 'none'}); add it there with its station"
        )
    if b.strain_fibre_m and b.kind in ("simply_supported", "span_line", "library"):
        spans = b.spans_m
        if b.kind == "library":
            spans = tuple(s.length_m for s in get_bridge(b.name).spans)
        bound = min(spans) / 4.0
        for name, z in b.strain_fibre_m.items():
            if abs(z) > bound:
                raise ScenarioError(
                    f"bridge.strain_fibre_m.{name} = {z!r} is out of range: |z| must be at most "
                    f"a quarter of the shortest span, {bound:g} m (a member deeper than that "
                    "is no Euler-Bernoulli beam)"
                )
    if b.strain_fibre_m and b.kind == "modal_table" and b.table:
        path = scenario.base_dir / b.table
        try:
            with np.load(path, allow_pickle=False) as data:
                has = "vertical_curvature" in data.files
                shapes = (
                    (np.shape(data["vertical_curvature"]), np.shape(data["vertical"]))
                    if has and "vertical" in data.files
                    else None
                )
        except (OSError, ValueError):
            has, shapes = True, None  # the table's own check reports the file
        if shapes is not None and shapes[0] != shapes[1]:
            raise ScenarioError(
                f"bridge.table = {b.table!r}: vertical_curvature has shape {shapes[0]}, not "
                f"that of vertical {shapes[1]} (stations x modes)"
            )
        if not has:
            raise ScenarioError(
                f"bridge.strain_fibre_m = {b.strain_fibre_m!r}: the modal table {b.table!r} "
                "has no array 'vertical_curvature' (n_grid x n_modes, [1/m^2]) to give strain "
                "from (bridges.modal_model.save_modal_table writes it)"
            )
    if b.static_correction:
        if b.kind not in ("simply_supported", "span_line", "library") or (
            b.kind == "library" and is_straddle(b.name)
        ):
            what = f"the straddle line {b.name!r}" if b.kind == "library" else repr(b.kind)
            raise ScenarioError(
                f"bridge.static_correction = true needs static influence lines: bridge.kind "
                f"'simply_supported', 'span_line' or a library FE line (got {what})"
            )
        if kind.multibody:
            raise ScenarioError(
                f"bridge.static_correction = true applies to moving_force and the linear "
                f"vehicle kinds (vertical contacts); vehicle.kind = {scenario.vehicle.kind!r} "
                "is a multibody vehicle"
            )


def _check_kind_keys(scenario: Scenario, kind) -> None:
    """A kind-specific key (one some registered kind lists in ``scenario_keys``) set away from
    its default on a kind that does not read it is an error, not ignored."""
    readers: dict[str, list[str]] = {}
    for name in kinds.kind_names():
        for key in kinds.get_kind(name).scenario_keys:
            readers.setdefault(key, []).append(name)
    for key in sorted(set(readers) - kind.scenario_keys):
        table, _, sub = key.partition(".")
        current, default = getattr(scenario, table), TABLES[table]()
        if sub:
            given, default_value = getattr(current, sub), getattr(default, sub)
        else:
            given, default_value = dataclasses.asdict(current), dataclasses.asdict(default)
        if given != default_value:
            what = f"{key} = {given!r}" if sub else f"the [{table}] table"
            raise ScenarioError(
                f"{what} does not apply to vehicle.kind = {scenario.vehicle.kind!r}: it is read "
                f"by vehicle.kind in {sorted(readers[key])}; remove it"
            )


def track_parameters(track: TrackConfig) -> SlabTrackParameters:
    """The ``[track.slab]`` table as :class:`~bridges.slab_track.SlabTrackParameters`."""
    return from_table(SlabTrackParameters, track.slab, "track.slab")


def _check_track(scenario: Scenario, kind, prepared) -> None:
    """``track.kind = 'slab_on_elastic_layers'``: its table, the bridge and vehicle it takes,
    the mesh (fastening bays, size) and the wheels on the rail, before anything is built."""
    t, b, v = scenario.track, scenario.bridge, scenario.vehicle
    if t.kind == "none":
        if t.slab:
            raise ScenarioError(
                "[track.slab] applies to track.kind = 'slab_on_elastic_layers' (got 'none')"
            )
        return
    p = track_parameters(t)
    for bad, what in (
        (b.kind != "simply_supported", f"bridge.kind = {b.kind!r} (allowed 'simply_supported')"),
        (kind.multibody, f"vehicle.kind = {v.kind!r} (a multibody vehicle; allowed the linear "
                         "kinds and moving_force)"),
        (t.load_spread_m > 0, f"track.load_spread_m = {t.load_spread_m} (the rail spreads the "
                              "loads itself; allowed 0)"),
        (b.static_correction or bool(b.strain_fibre_m), "bridge.static_correction or "
                                                        "bridge.strain_fibre_m"),
        (bool(b.rayleigh_frequencies_hz), "bridge.rayleigh_frequencies_hz (the girders' "
                                          "Rayleigh damping is bridge.damping_ratio)"),
        (b.stiffness_factor != 1.0 or b.mass_factor != 1.0, "bridge.stiffness_factor or "
                                                            "bridge.mass_factor"),
        (b.n_modes != BridgeConfig().n_modes, f"bridge.n_modes = {b.n_modes} (the coupled "
                                              "modes are track.slab.n_modes)"),
        (v.direction != 1, f"vehicle.direction = {v.direction} (allowed 1)"),
    ):  # fmt: skip
        if bad:
            raise ScenarioError(f"track.kind = {t.kind!r} does not take {what}")
    track = SlabTrack.build(
        p,
        spans_m=b.spans_m,
        girder_flexural_rigidity_Nm2=b.youngs_modulus_Pa * b.second_moment_m4,
        girder_mass_per_length_kg_per_m=b.mass_per_length_kg_per_m,
    )
    if p.n_modes > track.n_dofs:
        raise ScenarioError(
            f"track.slab.n_modes = {p.n_modes} is out of range: the track's mesh has "
            f"{track.n_dofs} DOFs (allowed 1..{track.n_dofs})"
        )
    reach = kind.reach(prepared)
    margin = RAIL_END_MARGIN_M  # the wheels this far from the rail's free ends at least
    rail = (-p.embankment_m + margin, sum(b.spans_m) + p.embankment_m - margin)
    first = v.start_m - reach.last_contact_m
    if first < rail[0]:
        raise ScenarioError(
            f"vehicle.start_m = {v.start_m}: the contacts reach back to s = {first:g} m, closer "
            f"than {margin:g} m to the rail's start at {-p.embankment_m:g} m (or off it; "
            f"track.slab.embankment_m = {p.embankment_m}); allowed vehicle.start_m >= "
            f"{rail[0] + reach.last_contact_m:g}"
        )
    end = sum(b.spans_m) + reach.last_contact_m
    if scenario.simulation.duration_s is not None:
        end = v.start_m + v.speed_mps * scenario.simulation.duration_s
    if end > rail[1]:
        raise ScenarioError(
            f"the leading contact runs to s = {end:g} m, within {margin:g} m of the rail's end at "
            f"{rail[1] + margin:g} m (or beyond): "
            f"lengthen track.slab.embankment_m = {p.embankment_m} or shorten "
            "simulation.duration_s"
        )
