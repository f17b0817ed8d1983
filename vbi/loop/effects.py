"""The catalogue of effects the measured-data loop can add to a model, as scenario keys.

Each effect is a model feature that any scenario can use (its key is documented in ``vbi
keys``); the loop only chooses it and fits its parameters. A :class:`Candidate` is one effect
on one target (a wheel, a channel, a suspension element) with its continuous parameters (bounds,
null value, per-passage or shared) and the function that turns parameter values into scenario
overrides. :func:`candidates` lists them for a declared scenario, ranked first by the
signatures of the residual (:mod:`vbi.loop.signatures`, ../shared/DESIGN.md sec. 8):

=========================  ==============================================  ======================
effect                     scenario keys                                   signature
=========================  ==============================================  ======================
wheel_out_of_roundness     contact.wheel_out_of_round                      lines at wheel orders
wheel_flat                 contact.wheel_flats                             impulsive, all orders
car_body_flexibility       vehicle.parameters.flexible_body                speed-independent line
nonlinear_contact          contact.law = polynomial, k2                    (fit from 6 starts)
irregularity_level         irregularity.scale                              ratio on every channel
suspension_change          vehicle.parameters.stiffness/damping_factor     (ranked by the fit)
bridge_properties          bridge.stiffness_factor, mass_factor, zeta      (factors: 5 starts)
vehicle_mass               vehicle.parameters.body_mass_factor             (ranked by the fit)
                           (every car; and per car of a train: cars[k])
axle_loads                 vehicle.loads_N (moving forces), per passage    (ranked by the fit)
                           or vehicle.group_load_factors per group
supports                   bridge.kind = span_line: support_fixity,        (fixity: 3 starts)
                           continuity_fixity, support_vertical_stiffness
load_spread                track.load_spread_m                             (ranked by the fit)
sensor                     sensors.gain, sensors.delay_s                   ratio on one channel
=========================  ==============================================  ======================

Supports (the declared bridge a ``simply_supported`` or ``span_line`` line of spans; its
supports switch to ``span_line``, whose all-zero line is the simply supported one, the null):
``fixity`` of the rotational springs to ground at every support, ``continuity`` fixity across
every interior support (several spans), both fixity factors in [0, 0.99]; and the supports'
vertical ``flexibility`` ``x = k_ref / k_v`` with ``k_ref = 48 EI / L^3`` (the shortest span's
mid-span stiffness; 0 rigid). A declared value of these keys is the start, and the null.
The supports and the load spread are candidates where a channel measures curvature (a
``bridge_<sensor>_strain`` or ``_moment_Nm`` column): a deflection or an acceleration alone
confounds them with the bridge stiffness.

The sensor's gain is a factor on any declared gain (``[sensors] gain``) and its delay adds to
any declared delay: the fitted values never replace what the user declared. The gain lies
within the channel's ``gain_tolerance`` (``[[channel]]``), by default
:data:`GAIN_TOLERANCE`: a bonded foil strain gauge is calibrated by its gauge factor (data
sheet: +-1 %), and a quarter bridge loses ``R_lead / R_gauge`` to its leads (1-3 %) and
``1 - cos^2`` to a misalignment of a few degrees: +-5 % in all, so a strain channel that
reads a quarter low is not "explained" by its gauge but left to the structure; other
channels (accelerometers, displacement transducers of unknown mounting) keep a wide range.
The axle loads of a moving-force train are scaled by one factor per passage (real trains
carry passengers and fuel; the declared loads are nominal), tested by leaving a channel out
(:mod:`vbi.loop.holdout`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vbi import kinds
from vbi.loop.dataset import Dataset
from vbi.loop.signatures import Signatures
from vbi.scenario import Scenario, prepare_vehicle
from vbi.systems.linear_vehicle import LinearVehicleModel

#: the catalogue's names, in the order of the issue's table
EFFECTS = (
    "wheel_out_of_roundness",
    "wheel_flat",
    "car_body_flexibility",
    "nonlinear_contact",
    "irregularity_level",
    "suspension_change",
    "bridge_properties",
    "vehicle_mass",
    "axle_loads",
    "supports",
    "load_spread",
    "sensor",
)


#: screening starts of a factor on a stiffness or mass that sets a structural frequency:
#: steps of 1.2 in the factor (about 10 % in the frequency, a quarter-cycle phase drift after
#: 2.5 cycles), covering frequency changes of -16 % to +20 %
FREQUENCY_STARTS = (0.7, 0.83, 1.2, 1.44)


#: screening starts of the quadratic contact stiffness, in units of ``k1 / d0`` (``d0`` the
#: static deflection of the linear law): ``k2 = a k1 / d0`` makes the tangent stiffness at the
#: new static deflection ``k1 sqrt(1 + 4 a)``, so these ``a = (rho^4 - 1) / 4`` step the
#: contact-resonance frequency by about ``rho = 1.15^j`` (j = 1..5; the suspension neglected)
CONTACT_STARTS = tuple((1.15 ** (4 * j) - 1.0) / 4.0 for j in range(1, 6))


@dataclass(frozen=True)
class Parameter:
    """A continuous parameter of a candidate.

    Attributes
    ----------
    name : str
        With its unit (``amplitude_m``).
    lower, upper : float
        Bounds.
    start : float
        Where the fit starts.
    null : float or None
        The value at which the effect is absent (``None``: no null, e.g. a phase).
    per_passage : bool
        One value per passage (a wheel's phase) instead of one shared by all passages.
    starts : tuple of float
        Further values the screening tries before its Gauss-Newton step
        (:func:`vbi.loop.fit.screen`): a parameter that sets a natural frequency shifts the
        phase of a free vibration by ``2 pi N df/f`` after ``N`` cycles, so the residual is far
        from quadratic about the null value once that drift nears a quarter cycle, and one step
        from the null value cannot see the true change.
    """

    name: str
    lower: float
    upper: float
    start: float
    null: float | None = None
    per_passage: bool = False
    starts: tuple[float, ...] = ()

    @property
    def scale(self) -> float:
        """Typical size of a change (for finite differences and the fit's scaling)."""
        return max(abs(self.start), 0.05 * (self.upper - self.lower), 1e-12)


@dataclass(frozen=True)
class Candidate:
    """One effect on one target, ready to fit.

    Attributes
    ----------
    effect : str
        A name of :data:`EFFECTS`.
    target : str
        What it acts on (wheel, channel, element), ``""`` for the whole model.
    parameters : tuple of Parameter
        Continuous parameters.
    overrides : callable
        ``overrides(values, scenario) -> {scenario key: value}`` for one passage: ``values``
        maps each parameter name to its value on that passage, ``scenario`` is the passage's
        current scenario (effects already accepted add to its lists and tables).
    fixed : dict
        Discrete choices made before the fit (``{"order": 3}``).
    prior : float
        Ranking from the signatures (larger first).
    why : str
        The signature or reason that makes it a candidate.
    """

    effect: str
    target: str
    parameters: tuple[Parameter, ...]
    overrides: Callable[[dict[str, float], Scenario], dict[str, Any]]
    fixed: dict[str, Any] = field(default_factory=dict)
    prior: float = 0.0
    why: str = ""

    @property
    def label(self) -> str:
        extra = ", ".join(f"{k}={v}" for k, v in self.fixed.items())
        return f"{self.effect}[{self.target}{'; ' + extra if extra else ''}]"


def vehicle_model(scenario: Scenario) -> Any:
    """The declared vehicle's description (a LinearVehicleModel for linear kinds), prepared
    once per ``[vehicle]`` table (:func:`vbi.scenario.prepare_vehicle`, which the run plan
    uses too)."""
    return prepare_vehicle(scenario)


def _wheel_radius(scenario: Scenario) -> float | None:
    r = scenario.vehicle.parameters.get("wheel_radius_m")
    if r is None:
        kind = kinds.get_kind(scenario.vehicle.kind)
        default = getattr(kind.parameters, "__dataclass_fields__", {}).get("wheel_radius_m")
        r = None if default is None else default.default
    return None if r is None else float(r)


def _body_attachments(model: LinearVehicleModel) -> list[float] | None:
    """Positions [m] of the suspension points on a car body with DOFs body_z, body_pitch:
    ``x_j = K[pitch, j] / K[z, j]`` for each DOF ``j`` the body's vertical row couples to
    (springs of connection vectors ``(1, x_j, ..., -1)``)."""
    names = list(model.dof_names)
    if "body_z" not in names or "body_pitch" not in names:
        return None
    z, p = names.index("body_z"), names.index("body_pitch")
    k = model.stiffness
    xs = [
        float(k[p, j] / k[z, j])
        for j in range(len(names))
        if j not in (z, p) and abs(k[z, j]) > 1e-9 * abs(k[z, z])
    ]
    return xs or None


def _body_mass(model: LinearVehicleModel) -> float:
    names = list(model.dof_names)
    return float(model.mass[names.index("body_z"), names.index("body_z")])


def _merge_parameters(scenario: Scenario, extra: dict[str, Any]) -> dict[str, Any]:
    return {"vehicle.parameters": {**scenario.vehicle.parameters, **extra}}


def _body_masses(scenario: Scenario, factor: float, car: int | None = None) -> dict[str, Any]:
    """``body_mass_factor`` times ``factor`` on every car (``car`` None) or on car ``car``
    (0-based) of a train: a car's own declared factor is multiplied, not replaced; a car
    without one has the kind's (``vehicle.parameters.body_mass_factor``, default 1)."""
    params = scenario.vehicle.parameters
    common = float(params.get("body_mass_factor", 1.0))
    cars = [dict(c) for c in params.get("cars") or ()]
    if car is None:
        for c in cars:
            if "body_mass_factor" in c:
                c["body_mass_factor"] = float(c["body_mass_factor"]) * factor
        extra: dict[str, Any] = {"body_mass_factor": common * factor}
    else:
        cars[car]["body_mass_factor"] = float(cars[car].get("body_mass_factor", common)) * factor
        extra = {}
    return _merge_parameters(scenario, {**extra, **({"cars": cars} if cars else {})})


def candidates(
    scenario: Scenario,
    dataset: Dataset,
    signatures: Signatures | None = None,
    *,
    known_profile: bool = True,
) -> list[Candidate]:
    """The catalogue's candidates for ``scenario`` and ``dataset``, best prior first.

    Discrete choices come from the signatures: the orders of the wheel-order line families,
    the frequency of a speed-independent line as the start of a body mode's frequency.
    """
    out: list[Candidate] = []
    model = vehicle_model(scenario)
    linear = isinstance(model, LinearVehicleModel)
    sig = signatures
    radius = _wheel_radius(scenario)
    channels = dataset.channel_names

    # --- wheel out-of-roundness: lines at orders n of the wheel revolution
    if linear and radius is not None and sig is not None:
        for order in sig.wheel_orders:
            for wheel in model.contact_names:
                out.append(_out_of_round(scenario, wheel, order, known_profile))
    # --- wheel flat: impulsive residual
    if linear and radius is not None and sig is not None and sig.impulsive_channels:
        for wheel in model.contact_names:
            out.append(_flat(scenario, wheel, known_profile))
    # --- car-body flexibility: a speed-independent line starts the fit's frequency, every
    # other peak the signature stage saw in the mode's band is a further start
    if linear and _body_attachments(model) is not None:
        out.append(_flexible_body(scenario, model, sig))
    if linear:
        out.append(_nonlinear_contact(scenario, model))
    if kinds.get_kind(scenario.vehicle.kind).multibody:
        out += _multibody_candidates(scenario, model, dataset, sig, known_profile)
    if scenario.irregularity.kind != "none":
        prior = 0.0
        if sig is not None and sig.broadband.kind == "common":
            prior = 6.0
        elif sig is not None and not known_profile:
            # with the profile unknown a level change raises every channel the profile drives
            # but not the bridge's deterministic part: two or more channels off the same way
            levels = [sig.broadband.per_channel[c].level_db for c in sig.broadband.channels]
            if sum(x > 0 for x in levels) >= 2 or sum(x < 0 for x in levels) >= 2:
                prior = 6.0
        out.append(
            Candidate(
                "irregularity_level",
                "",
                (Parameter("factor", 0.1, 10.0, 1.0, null=1.0),),
                lambda v, sc: {"irregularity.scale": v["factor"]},
                prior=prior,
                why="broadband ratio common to all channels" if prior else "",
            )
        )
    if linear:
        for what in ("stiffness", "damping"):
            key = f"{what}_factor"
            # a stiffness factor moves the suspension's resonances: screened from several starts
            starts = FREQUENCY_STARTS if what == "stiffness" else ()
            out.append(
                Candidate(
                    "suspension_change",
                    what,
                    (Parameter("factor", 0.1, 10.0, 1.0, null=1.0, starts=starts),),
                    lambda v, sc, key=key: _merge_parameters(sc, {key: v["factor"]}),
                )
            )
        out.append(
            Candidate(
                "vehicle_mass",
                "body",
                (Parameter("factor", 0.3, 3.0, 1.0, null=1.0, starts=FREQUENCY_STARTS),),
                lambda v, sc: _body_masses(sc, v["factor"]),
            )
        )
        # a train (vehicle.parameters.cars): each car's body mass on its own (passengers)
        n_cars = len(scenario.vehicle.parameters.get("cars") or ())
        for k in range(n_cars if n_cars > 1 else 0):
            out.append(
                Candidate(
                    "vehicle_mass",
                    f"car{k + 1}",
                    (Parameter("factor", 0.3, 3.0, 1.0, null=1.0, starts=FREQUENCY_STARTS),),
                    lambda v, sc, k=k: _body_masses(sc, v["factor"], car=k),
                )
            )
    if scenario.vehicle.kind == "moving_force" and scenario.vehicle.loads_N:
        out.append(
            Candidate(
                "axle_loads",
                "passage",
                (Parameter("factor", 0.5, 2.0, 1.0, null=1.0, per_passage=True),),
                lambda v, sc: {"vehicle.loads_N": [v["factor"] * f for f in sc.vehicle.loads_N]},
            )
        )
    groups = list(scenario.vehicle.axle_groups) if scenario.vehicle.kind == "moving_force" else []
    if groups:
        out.append(_group_loads(groups))
    # the supports and the load spread shape the moment line that strain gauges see; a
    # deflection or acceleration alone confounds them with the bridge stiffness
    curvature = any(_CURVATURE.match(dataset.channel(ch).model) for ch in channels)
    if curvature:
        out += _supports(scenario)
    if curvature and scenario.bridge.kind in ("simply_supported", "span_line"):
        spread = float(scenario.track.load_spread_m)
        out.append(
            Candidate(
                "load_spread",
                "",
                # the moment at a gauge changes as the square of a short spread except where
                # the load passes over it: one step from the point load sees little of it
                (Parameter("length_m", 0.0, 2.0, spread, null=spread, starts=SPREAD_STARTS),),
                lambda v, sc: {"track.load_spread_m": v["length_m"]},
            )
        )
    for what, lo, hi in (("stiffness", 0.3, 3.0), ("mass", 0.3, 3.0)):
        out.append(
            Candidate(
                "bridge_properties",
                what,
                (Parameter("factor", lo, hi, 1.0, null=1.0, starts=FREQUENCY_STARTS),),
                lambda v, sc, what=what: {f"bridge.{what}_factor": v["factor"]},
            )
        )
    zeta = scenario.bridge.damping_ratio
    if not scenario.bridge.rayleigh_frequencies_hz:
        out.append(
            Candidate(
                "bridge_properties",
                "damping",
                (Parameter("damping_ratio", 0.0, 0.2, max(zeta, 0.005), null=zeta),),
                lambda v, sc: {"bridge.damping_ratio": v["damping_ratio"]},
            )
        )
    # --- sensor gain and delay: a flat ratio on one channel only
    single = set()
    if sig is not None and sig.broadband.kind in ("single_channel", "mixed"):
        single = set(sig.broadband.channels)
    for ch in channels:
        col = dataset.channel(ch).model
        prior = 6.0 if ch in single else 0.0
        lo, hi = gain_bounds(dataset.channel(ch).gain_tolerance, col)
        out.append(
            Candidate(
                "sensor",
                ch,
                # a spectrum does not see a delay: with the profile unknown, the gain only
                (Parameter("gain", lo, hi, 1.0, null=1.0),)
                + ((Parameter("delay_s", -0.05, 0.05, 0.0, null=0.0),) if known_profile else ()),
                lambda v, sc, col=col: _sensor_overrides(sc, col, v["gain"], v.get("delay_s", 0.0)),
                prior=prior,
                why="flat spectral ratio on this channel only" if prior else "",
            )
        )
    return sorted(out, key=lambda c: -c.prior)


def _group_loads(groups: list[str]) -> Candidate:
    """Axle-load factors per group and per passage, on any declared group factor."""

    def overrides(v: dict[str, float], sc: Scenario) -> dict[str, Any]:
        declared = dict(sc.vehicle.group_load_factors)
        return {
            "vehicle.group_load_factors": {
                **declared,
                **{g: float(declared.get(g, 1.0)) * v[f"factor_{g}"] for g in groups},
            }
        }

    params = tuple(
        Parameter(f"factor_{g}", 0.5, 2.0, 1.0, null=1.0, per_passage=True) for g in groups
    )
    return Candidate("axle_loads", "groups", params, overrides)


_CURVATURE = re.compile(r"^bridge_.+_(strain|moment_Nm)$")

#: screening starts of the load spread [m] (about one and two sleeper spacings)
SPREAD_STARTS = (0.5, 1.0)

#: screening starts of a fixity factor (a quarter, a half and nine tenths of rigid)
FIXITY_STARTS = (0.25, 0.5, 0.9)


def _supports(scenario: Scenario) -> list[Candidate]:
    """Support fixity, continuity and vertical flexibility of a line of spans (module
    docstring); none for other bridge kinds."""
    b = scenario.bridge
    if b.kind not in ("simply_supported", "span_line"):
        return []
    spans = list(b.spans_m)
    ei = float(b.youngs_modulus_Pa) * float(b.second_moment_m4)
    k_ref = 48.0 * ei / min(spans) ** 3
    line = {"bridge.kind": "span_line"}

    def declared(values: tuple[float, ...]) -> float:
        return float(values[0]) if len(values) == 1 else 0.0

    out = []
    fix = declared(b.support_fixity) if b.kind == "span_line" else 0.0
    out.append(
        Candidate(
            "supports",
            "fixity",
            (Parameter("fixity", 0.0, 0.99, fix, null=fix, starts=FIXITY_STARTS),),
            lambda v, sc: {**line, "bridge.support_fixity": [v["fixity"]]},
        )
    )
    if len(spans) > 1:
        cont = declared(b.continuity_fixity) if b.kind == "span_line" else 0.0
        out.append(
            Candidate(
                "supports",
                "continuity",
                (Parameter("fixity", 0.0, 0.99, cont, null=cont, starts=FIXITY_STARTS),),
                lambda v, sc: {**line, "bridge.continuity_fixity": [v["fixity"]]},
            )
        )
    kv = b.support_vertical_stiffness_N_per_m if b.kind == "span_line" else ()
    flex = k_ref / float(kv[0]) if len(kv) == 1 else 0.0

    def vertical(v: dict[str, float], sc: Scenario) -> dict[str, Any]:
        x = v["flexibility"]
        return {**line, "bridge.support_vertical_stiffness_N_per_m": [k_ref / x]} if x > 0 else line

    out.append(
        Candidate(
            "supports",
            "vertical",
            (Parameter("flexibility", 0.0, 10.0, flex, null=flex),),
            vertical,
        )
    )
    return out


#: default relative gain tolerance of a channel by the kind of its model column (suffix):
#: strain and moment from bonded foil gauges (module docstring); others: none (wide range)
GAIN_TOLERANCE = {"_strain": 0.05, "_moment_Nm": 0.05}

#: the gain range of a channel without a tolerance (an unknown or badly mounted sensor)
WIDE_GAIN = (0.2, 5.0)


def gain_bounds(tolerance: float | None, column: str) -> tuple[float, float]:
    """Bounds of a channel's sensor gain: ``1 -+ tolerance`` (declared, else the default of
    the column's kind, :data:`GAIN_TOLERANCE`), else :data:`WIDE_GAIN`."""
    if tolerance is None:
        tolerance = next((t for k, t in GAIN_TOLERANCE.items() if column.endswith(k)), None)
    if tolerance is None:
        return WIDE_GAIN
    return 1.0 - tolerance, 1.0 + tolerance


def _sensor_overrides(sc: Scenario, col: str, gain: float, delay_s: float) -> dict[str, Any]:
    """``[sensors]`` of column ``col``: the declared gain times ``gain``, the declared delay
    plus ``delay_s`` (a fitted sensor effect never replaces a declared one)."""
    gains = _existing(_sensors(sc), "gain", {})
    delays = _existing(_sensors(sc), "delay_s", {})
    return {
        "sensors.gain": {**gains, col: float(gains.get(col, 1.0)) * gain},
        "sensors.delay_s": {**delays, col: float(delays.get(col, 0.0)) + delay_s},
    }


def _sensors(scenario: Scenario) -> Any:
    return getattr(scenario, "sensors", None)


def _existing(table: Any, key: str, default: Any = ()) -> Any:
    """The value of ``key`` already in a scenario table (effects add to it)."""
    value = getattr(table, key, None) if table is not None else None
    if value is None:
        return list(default) if isinstance(default, tuple) else dict(default)
    return list(value) if isinstance(value, list | tuple) else dict(value)


def _out_of_round(scenario: Scenario, wheel: str, order: int, known: bool) -> Candidate:
    def overrides(v: dict[str, float], sc: Scenario) -> dict[str, Any]:
        return {
            "contact.wheel_out_of_round": [
                *_existing(sc.contact, "wheel_out_of_round"),
                {
                    "wheel": wheel,
                    "order": order,
                    "amplitude_m": v["amplitude_m"],
                    "phase_rad": v.get("phase_rad", 0.0),
                },
            ]
        }

    params = [Parameter("amplitude_m", 0.0, 5e-3, 1e-4, null=0.0)]
    if known:  # the phase of the wheel at t = 0 differs from passage to passage
        params.append(Parameter("phase_rad", -2 * math.pi, 2 * math.pi, 0.5, per_passage=True))
    return Candidate(
        "wheel_out_of_roundness",
        wheel,
        tuple(params),
        overrides,
        fixed={"order": int(order)},
        prior=10.0,
        why=f"spectral lines at order {order} of the wheel revolution in every passage",
    )


def _flat(scenario: Scenario, wheel: str, known: bool) -> Candidate:
    def overrides(v: dict[str, float], sc: Scenario) -> dict[str, Any]:
        return {
            "contact.wheel_flats": [
                *_existing(sc.contact, "wheel_flats"),
                {
                    "wheel": wheel,
                    "depth_m": v["depth_m"],
                    "length_m": v["length_m"],
                    "angle_rad": v.get("angle_rad", 0.0),
                },
            ]
        }

    params = [
        Parameter("depth_m", 0.0, 3e-3, 2e-4, null=0.0),
        Parameter("length_m", 0.01, 0.2, 0.05),
    ]
    if known:
        params.append(Parameter("angle_rad", 0.0, 2 * math.pi, 1.0, per_passage=True))
    return Candidate(
        "wheel_flat",
        wheel,
        tuple(params),
        overrides,
        prior=9.0,
        why="impulsive (high-kurtosis) residual",
    )


#: the band of a car body's first bending mode [Hz] (rail and road vehicles: 6-20 Hz)
BODY_MODE_BAND_HZ = (3.0, 40.0)
#: lines of that band (speed-independent first, then by excess) the frequency starts from: each
#: start costs a simulation per passage, and a comb of lines would otherwise cost dozens
BODY_MODE_STARTS = 4
#: the line families that are evidence of a body mode (the others only start its frequency)
EVIDENCE = {"speed_independent": "speed-independent line", "band_excess": "band excess"}


def _sensor_positions(model: LinearVehicleModel) -> list[float]:
    """``x`` [m] of the named sensors that are points of the car body (rows on body_z and
    body_pitch only: ``x = row[pitch] / row[z]``)."""
    names = list(model.dof_names)
    iz, ip = names.index("body_z"), names.index("body_pitch")
    out = []
    for row in getattr(model, "sensors", {}).values():
        r = np.asarray(row, float)
        if r[iz] != 0.0 and not np.any(np.delete(r, [iz, ip]) != 0.0):
            out.append(float(r[ip] / r[iz]))
    return out


def _flexible_body(
    scenario: Scenario, model: LinearVehicleModel, sig: Signatures | None
) -> Candidate:
    """The first bending mode of the car body (``vehicle.parameters.flexible_body``).

    The mode shape at the suspension points and at the body's sensors is what the records
    see, and the dataset declares no body length: the beam's length is a parameter (with the
    suspension points where the declared stiffness puts them), from the shortest body that
    holds every attachment and sensor to three times that; with the modal mass it sets the
    mode's participation at the suspension (``phi(x_j)^2 / m``) and at each sensor
    (``phi(x_j) phi(x_s) / m``). The frequency starts at the strongest speed-independent line
    of the band :data:`BODY_MODE_BAND_HZ` and is screened from the other lines the signatures
    saw in it (a line seen in one passage, or one that may be an order, as well), the
    :data:`BODY_MODE_STARTS` strongest.
    """
    xs = _body_attachments(model) or [0.0]
    reach = max([abs(x) for x in xs] + [abs(x) for x in _sensor_positions(model)])
    shortest = 2.0 * reach * (1.0 + 1e-6)
    mass = _body_mass(model)
    lo, hi = BODY_MODE_BAND_HZ
    fams = [] if sig is None else [f for f in sig.families if f.kind != "wheel_order"]
    fams = [f for f in fams if lo <= f.frequency_hz <= hi]
    # a speed-independent line or a band-local excess beyond the clean draws' (the Whittle
    # form's band gate, vbi.loop.band_excess) is evidence of a mode; other lines only starts
    fams.sort(key=lambda f: (f.kind not in EVIDENCE, -f.excess_db))
    peaks = list(dict.fromkeys(round(float(f.frequency_hz), 2) for f in fams))[:BODY_MODE_STARTS]
    f0 = peaks[0] if peaks and fams[0].kind in EVIDENCE else None

    def overrides(v: dict[str, float], sc: Scenario) -> dict[str, Any]:
        body = {
            "frequency_hz": v["frequency_hz"],
            "damping_ratio": v["damping_ratio"],
            "modal_mass_kg": v["modal_mass_kg"],
            "length_m": v["length_m"],
            "attachment_m": list(xs),
        }
        return _merge_parameters(sc, {"flexible_body": body})

    start = f0 if f0 is not None else (peaks[0] if peaks else 10.0)
    return Candidate(
        "car_body_flexibility",
        "body",
        (
            Parameter("frequency_hz", lo, hi, start, starts=tuple(p for p in peaks if p != start)),
            Parameter("damping_ratio", 0.005, 0.3, 0.03),
            Parameter("modal_mass_kg", 0.02 * mass, 5.0 * mass, 0.5 * mass),
            # bogie centres about 70 % of the body length
            Parameter("length_m", shortest, 3.0 * shortest, max(shortest, 2.0 * reach / 0.7)),
        ),
        overrides,
        prior=8.0 if f0 is not None else 0.0,
        why=f"{EVIDENCE[fams[0].kind]} at {f0:g} Hz" if f0 is not None else "",
    )


def _nonlinear_contact(scenario: Scenario, model: LinearVehicleModel) -> Candidate:
    c = scenario.contact
    own = dict(model.contact_law)
    k1 = c.stiffness_N_per_m or own.get("stiffness_N_per_m") or 1e6
    share = model.total_mass_kg * scenario.simulation.gravity_mps2 / model.n_contacts
    scale = k1 / max(share / k1, 1e-6)  # k2 that doubles the stiffness at the static deflection

    def overrides(v: dict[str, float], sc: Scenario) -> dict[str, Any]:
        return {
            "contact.law": "polynomial",
            "contact.stiffness_N_per_m": float(k1),
            "contact.quadratic_stiffness_N_per_m2": v["k2_N_per_m2"],
        }

    return Candidate(
        "nonlinear_contact",
        "",
        (
            Parameter(
                "k2_N_per_m2",
                -0.5 * scale,
                5.0 * scale,
                0.1 * scale,
                null=0.0,
                starts=tuple(a * scale for a in CONTACT_STARTS),
            ),
        ),
        overrides,
    )


#: secondary-suspension fields of the multibody kinds a suspension change may scale
_MULTIBODY_SUSPENSION = (
    "air_spring_vertical_damping_Ns_per_m",
    "air_spring_vertical_stiffness_N_per_m",
    "secondary_lateral_damping_Ns_per_m",
)

#: a bogie named in a model column of a multibody vehicle (its own or the car-body floor's
#: accelerometer above it): ``car1_front_bogie_...``, ``car1_floor_front_...``
_BOGIE_IN_COLUMN = re.compile(r"(car\d+)_(?:(front|rear)_bogie|floor_(front|rear))")


def _driving_tyres_seen(params: Any, dataset: Dataset, family: Any) -> list[str]:
    """The driving tyres of the bogie whose accelerometer (on the bogie, or on the car-body
    floor above it) sees the line ``family`` the most clearly (the largest excess over the
    noise of its member lines); all driving tyres when no channel names a bogie."""
    names = [n for n in getattr(params, "contact_names", ()) if "drive" in n]
    best: dict[str, float] = {}
    for line in family.lines:
        m = _BOGIE_IN_COLUMN.search(dataset.channel(line.channel).model)
        if m:
            tag = f"{m.group(1)}_{m.group(2) or m.group(3)}_"
            best[tag] = max(best.get(tag, -np.inf), float(line.excess_db))
    if not best:
        return names
    bogie = max(best, key=best.__getitem__)
    return [n for n in names if n.startswith(bogie)] or names


def _multibody_candidates(
    scenario: Scenario,
    params: Any,
    dataset: Dataset,
    sig: Signatures | None,
    known_profile: bool,
) -> list[Candidate]:
    """Out-of-round driving tyres, the tyre law and the secondary suspension of a multibody
    (tyred) vehicle.

    An order family of the signatures makes candidates of the driving tyres of the bogie
    whose channels see it best (:func:`_driving_tyres_seen`): a train has 16 of them, and
    each screening costs a simulation per passage and parameter. A linear or FIALA declared tyre
    gets the quadratic radial stiffness ``k2`` of ``F = k1 d + k2 d^2`` (the IWTCM's form,
    ``contact.tyre_quadratic_stiffness_N_per_m2``) and a changed ``k1``.
    """
    out = []
    if sig is not None and getattr(params, "contact_names", None):
        for fam in sig.families:
            if fam.kind != "wheel_order" or fam.order is None:
                continue
            for tyre in _driving_tyres_seen(params, dataset, fam):
                out.append(_out_of_round(scenario, tyre, fam.order, known_profile))
    c = scenario.contact
    model = c.tyre_model or "iwtcm"
    if model in ("linear", "fiala"):
        k = c.tyre_radial_stiffness_N_per_m or getattr(
            params, "driving_radial_stiffness_N_per_m", 5e6
        )
        out.append(
            Candidate(
                "nonlinear_contact",
                "driving tyres",
                (Parameter("k2_N_per_m2", 0.0, 2e9, 5e7, null=0.0),),
                lambda v, sc: {"contact.tyre_quadratic_stiffness_N_per_m2": v["k2_N_per_m2"]},
                why=f"a stiffening radial law F = k1 d + k2 d^2 in place of {model} at {k:g} N/m",
            )
        )
        out.append(
            Candidate(
                "nonlinear_contact",
                "driving tyre stiffness",
                (Parameter("stiffness_N_per_m", 0.5e6, 2e7, float(k), null=float(k)),),
                lambda v, sc: {"contact.tyre_radial_stiffness_N_per_m": v["stiffness_N_per_m"]},
            )
        )
    for name in _MULTIBODY_SUSPENSION:
        declared = getattr(params, name, None)
        if declared is None:
            continue
        out.append(
            Candidate(
                "suspension_change",
                name,
                (Parameter("factor", 0.1, 10.0, 1.0, null=1.0),),
                lambda v, sc, name=name, d=float(declared): _merge_parameters(
                    sc, {name: d * v["factor"]}
                ),
            )
        )
    return out


def expand(candidate: Candidate, x: np.ndarray, n_passages: int) -> list[dict[str, float]]:
    """Per-passage parameter values from the fit vector ``x`` (shared ones first, then each
    per-passage parameter's ``n_passages`` values)."""
    values: list[dict[str, float]] = [{} for _ in range(n_passages)]
    i = 0
    for p in candidate.parameters:
        if p.per_passage:
            for k in range(n_passages):
                values[k][p.name] = float(x[i + k])
            i += n_passages
        else:
            for k in range(n_passages):
                values[k][p.name] = float(x[i])
            i += 1
    return values


def layout(candidate: Candidate, n_passages: int) -> list[tuple[Parameter, int | None]]:
    """``(parameter, passage or None)`` of each entry of the fit vector."""
    out: list[tuple[Parameter, int | None]] = []
    for p in candidate.parameters:
        if p.per_passage:
            out += [(p, k) for k in range(n_passages)]
        else:
            out.append((p, None))
    return out
