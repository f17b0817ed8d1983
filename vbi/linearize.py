"""A scenario's coupled Diagram linearized about static equilibrium, and its response PSD.

:func:`linearize_scenario` builds the scenario's Diagram (:func:`vbi.diagram.build_coupled_model`)
with the irregularity under every contact as the exported input port ``"irregularity"``
(``r`` [m] then ``dr/dt`` [m/s] per contact) instead of a profile, finds the static equilibrium
under gravity (:func:`vbi.equilibrium.solve_static_equilibrium`), holds the vehicle at its
position (speed 0: fixed contact positions on the modal bridge, or no bridge with
``deck="rigid"``; a multibody vehicle instead in steady motion at the running speed, its
static pose moving with the track frame, so that its tyres' slip laws have their running
tangents ``c / V`` rather than the standstill regularization ``c / v_eps``; the Diagram is then
linearized at that instant, frozen) and linearizes the Diagram there by central differences
(:func:`vbi.frequency.state_space.linearize_diagram`): ``x' = A x + B [r; r']``,
``y = C x + D [r; r']`` for any logged output columns ``y``.

For a harmonic input ``r_j = e^{i w t}`` (so ``r_j' = i w r_j``) the frequency response of the
outputs is ``H(f) = C (i w I - A)^{-1} (B_r + i w B_r') + D_r + i w D_r'``
(:meth:`LinearizedScenario.frequency_response`), and the response PSD to the scenario's
irregularity PSD at the running speed, with the wheels' time lags ``tau_j = offset_j / V``
and the rails' coherence, is seed 002 eq 5 (:func:`vbi.frequency.spectra.wheel_response_psd`;
:func:`response_spectrum`).

What is linearized: the vehicle (linear matrices or a multibody plant), its contact law
(tangent at the static load: Hertz, polynomial/IWTCM) and, with ``deck="modal"``, the modal
bridge with the contacts fixed at the vehicle's position (``vehicle.start_m``; the convective
terms vanish at speed 0). What is not: wheel flats and out-of-round wheels (excitations
outside the irregularity), lift-off (a contact that is not loaded at equilibrium).

References
----------
.. [002] Seed 002 (Gangadharan et al. 2008), eqs 4-9 (receptances, time lags).
.. [D] Drake ``systems::Linearize`` (what :mod:`vbi.frequency.state_space` stands in for).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from vbi.checked_csv import suggest
from vbi.config import ScenarioError
from vbi.diagram import CoupledModel, build_coupled_model
from vbi.equilibrium import StaticEquilibriumError, solve_static_equilibrium
from vbi.frequency.spectra import temporal_psd, wheel_response_psd
from vbi.frequency.state_space import (
    OutputSelection,
    StateSpace,
    frequency_response,
    linearize_diagram,
)
from vbi.scenario import Scenario
from vbi.systems.tyre_set import RUNNING
from vehicles.modes import LinearizedVehicle, vehicle_modes

__all__ = [
    "DECKS",
    "LinearizedScenario",
    "output_columns",
    "linearize_scenario",
    "mode_table",
    "response_spectrum",
    "scenario_modes",
    "select_outputs",
]

#: how the bridge enters the linearization
DECKS = ("rigid", "modal")
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class LinearizedScenario:
    """The linearized coupled model of a scenario (module docstring).

    Attributes
    ----------
    scenario : Scenario
    model : CoupledModel
        The Diagram that was linearized (irregularity input, bridge or rigid deck).
    state_space : StateSpace
        ``A, B, C, D`` about the equilibrium; inputs ``[r (nc), r' (nc)]``.
    state_names, output_names, contact_names : list of str
        Names of the states, output columns (units in the names) and contacts.
    offsets_m : ndarray (nc,)
        Distance of each contact behind the vehicle's reference point [m].
    sides : ndarray of int (nc,)
        Rail of each contact (0 left, 1 right).
    directions : tuple of str (nc,)
        Irregularity component of each input: ``"vertical"`` (profile of a running surface)
        or ``"lateral"`` (alignment of a side face, 3D kinds).
    speed_mps : float
        Running speed of the scenario [m/s] (for the time lags and the temporal PSD).
    deck : str
        ``"rigid"`` or ``"modal"``.
    """

    scenario: Scenario
    model: CoupledModel
    state_space: StateSpace
    state_names: list[str]
    output_names: list[str]
    contact_names: list[str]
    offsets_m: np.ndarray
    sides: np.ndarray
    directions: tuple[str, ...]
    speed_mps: float
    deck: str

    @property
    def n_contacts(self) -> int:
        return len(self.contact_names)

    def eigenvalues(self) -> NDArray[np.complex128]:
        """Eigenvalues of ``A`` [1/s], by increasing ``|lambda|``."""
        lam = np.linalg.eigvals(self.state_space.a)
        return lam[np.argsort(np.abs(lam))]

    def frequency_response(
        self, f_hz: ArrayLike, outputs: list[str] | None = None
    ) -> NDArray[np.complex128]:
        """``H(f)`` (n_f, n_out, nc): each output per unit harmonic irregularity [m] under each
        contact (module docstring); ``outputs`` a subset of :attr:`output_names`."""
        ss, nc = self.state_space, self.n_contacts
        rows = list(range(len(self.output_names)))
        if outputs is not None:
            rows = [self.output_names.index(o) for o in select_outputs(outputs, self.output_names)]
        h = frequency_response(ss.a, ss.b, ss.c[rows], ss.d[rows], f_hz)
        w = _TWO_PI * np.asarray(f_hz, dtype=float)
        return h[..., :nc] + 1j * w[:, None, None] * h[..., nc:]


def output_columns(model: CoupledModel) -> list[str]:
    """Every logged column of a built model, in port order."""
    return [c for item in model.logged.values() for c in item.columns]


def select_outputs(names: list[str] | str, available: list[str]) -> list[str]:
    """``names`` checked against ``available`` (a ScenarioError lists close names)."""
    names = [names] if isinstance(names, str) else list(names)
    for name in names:
        if name not in available:
            hint = suggest(name, available, n=5, cutoff=0.5)
            raise ScenarioError(
                f"output column {name!r} is not logged by this scenario{hint} (the run's "
                f"{len(available)} columns: `vbi run` writes them, or see "
                "vbi.linearize.output_columns)"
            )
    return names


def _selections(model: CoupledModel, names: list[str]) -> list[OutputSelection]:
    where = {}
    for item in model.logged.values():
        for i, col in enumerate(item.columns):
            where[col] = (item.port, i)
    out = []
    for name in names:
        port, i = where[name]
        out.append(OutputSelection(port.get_system(), port, (i,)))
    return out


def _check_smooth(scenario: Scenario) -> None:
    c = scenario.contact
    if c.wheel_flats or c.wheel_out_of_round:
        key = "contact.wheel_flats" if c.wheel_flats else "contact.wheel_out_of_round"
        raise ScenarioError(
            f"{key} is set: a wheel defect is an excitation outside the track irregularity "
            "and a flat's impact is not smooth; the linearization cannot carry it (remove it)"
        )


def linearize_scenario(
    scenario: Scenario,
    outputs: list[str] | None = None,
    *,
    deck: str = "rigid",
    position_m: float | None = None,
    step: float = 1e-7,
) -> LinearizedScenario:
    """Linearize the scenario's coupled Diagram about its static equilibrium.

    Parameters
    ----------
    scenario : Scenario
        The scenario (a linear vehicle kind: its contact takes the irregularity input).
    outputs : list of str, optional
        Logged column names to keep as outputs (default all).
    deck : {"rigid", "modal"}
        ``"rigid"``: no bridge (the vehicle on a rigid track); ``"modal"``: the scenario's
        modal bridge with the contacts held at ``position_m``.
    position_m : float, optional
        Arc length of the vehicle's reference point [m] (default ``vehicle.start_m``).
    step : float
        Relative central-difference step (:func:`linearize_diagram`).

    Returns
    -------
    LinearizedScenario

    Raises
    ------
    ScenarioError
        An unknown ``deck`` or output column, a part that is not smooth (wheel defects, a
        contact lifted off at equilibrium), a kind without an irregularity input, no static
        equilibrium.
    """
    if deck not in DECKS:
        raise ScenarioError(f"deck must be one of {', '.join(DECKS)}; got {deck!r}")
    _check_smooth(scenario)
    if position_m is not None:
        if not math.isfinite(position_m):
            raise ScenarioError(f"position_m must be finite [m]; got {position_m!r}")
        scenario = scenario.replace(**{"vehicle.start_m": float(position_m)})
    model = build_coupled_model(scenario, irregularity_input=True, rigid_deck=deck == "rigid")
    available = output_columns(model)
    names = available if outputs is None else select_outputs(outputs, available)
    diagram = model.diagram
    context = diagram.CreateDefaultContext()
    port = diagram.GetInputPort("irregularity")
    nc = port.size() // 2
    port.FixValue(context, np.zeros(2 * nc))
    try:
        solve_static_equilibrium(
            diagram, context, motion=model.motion, gravity_mps2=scenario.simulation.gravity_mps2
        )
    except StaticEquilibriumError as exc:
        raise ScenarioError(f"no static equilibrium to linearize about: {exc}") from None
    if model.kind is not None and model.kind.multibody:
        # steady motion at the running speed: the static pose moving with the track frame
        # (slip angles and ratios have their tangents c / V; at rest they would be c / v_eps)
        model.motion.set_speed(context, float(scenario.vehicle.speed_mps))
        model.motion.start(context)
    else:
        model.motion.set_speed(context, 0.0)
    _check_contacts(model, context)
    ss = linearize_diagram(
        diagram, context, input_port=port, outputs=_selections(model, names), step=step
    )
    names_c, offsets, sides, directions = _input_layout(model, context)
    return LinearizedScenario(
        scenario=scenario,
        model=model,
        state_space=ss,
        state_names=model.state_names(),
        output_names=list(names),
        contact_names=names_c,
        offsets_m=offsets,
        sides=sides,
        directions=directions,
        speed_mps=float(scenario.vehicle.speed_mps),
        deck=deck,
    )


def _input_layout(model: CoupledModel, context) -> tuple:
    """Names, offsets behind the leading contact [m], sides and components of the inputs."""
    tyres = getattr(model.contact, "tyres", None)
    if tyres is None:  # a linear vehicle: its contacts, offsets and rails
        vm = model.vehicle_model
        nc = vm.n_contacts
        sides = np.asarray(getattr(vm, "contact_sides", np.zeros(nc, dtype=int)), dtype=int)
        offsets = np.asarray(vm.contact_offsets_m, dtype=float)
        return list(vm.contact_names), offsets, sides, ("vertical",) * nc
    contact = model.contact
    s = np.asarray(contact.contact_points_port.Eval(contact.GetMyContextFromRoot(context)))
    s = s[: tyres.n]
    directions = tuple("vertical" if k == RUNNING else "lateral" for k in tyres.surface)
    return list(tyres.names), float(s.max()) - s, np.asarray(tyres.side, dtype=int), directions


def _check_contacts(model: CoupledModel, context) -> None:
    """Every contact loaded at the equilibrium (lift-off is where the law is not smooth)."""
    contact = model.contact
    port = getattr(contact, "contact_status_port", None)
    if port is None:
        return
    status = np.asarray(port.Eval(contact.GetMyContextFromRoot(context)))
    off = np.flatnonzero(status < 0.5)
    if off.size:
        tyres = getattr(contact, "tyres", None)
        all_names = tyres.names if tyres is not None else model.vehicle_model.contact_names
        names = [all_names[i] for i in off]
        raise ScenarioError(
            f"contact(s) {', '.join(names)} lifted off at static equilibrium: the contact law "
            "is not smooth at lift-off, so the scenario cannot be linearized there"
        )


@dataclass(frozen=True)
class Spectrum:
    """Response PSDs of outputs to the scenario's irregularity.

    Attributes
    ----------
    f_hz : ndarray (n_f,)
        Frequencies [Hz].
    psd : ndarray (n_f, n_out)
        One-sided PSD [output unit^2/Hz].
    input_psd : ndarray (n_f,)
        Temporal PSD of one rail's irregularity [m^2/Hz].
    outputs : list of str
        Output column names.
    coherence : float
        Coherence of the left and right rails (1 identical, 0 independent).
    """

    f_hz: np.ndarray
    psd: np.ndarray
    input_psd: np.ndarray
    outputs: list[str]
    coherence: float


def response_spectrum(
    lin: LinearizedScenario, f_hz: ArrayLike, outputs: list[str] | None = None
) -> Spectrum:
    """Response PSD of outputs to the scenario's ``[irregularity]`` PSD (seed 002 eq 5).

    The input is the catalogue PSD ``irregularity.psd`` in the band ``wavelength_min_m ..
    wavelength_max_m`` times ``scale^2``, at the running speed ``vehicle.speed_mps``, the same
    on both rails with coherence 1 (``same_left_right = true``) or 0 (independent rails); for
    the side faces of 3D kinds ``irregularity.lateral_psd`` (none if empty), uncorrelated with
    the vertical profile (seed 002 sec. 3): the two components' PSDs add.

    Raises
    ------
    ScenarioError
        ``irregularity.kind`` is not ``"psd"``; bad frequencies.
    """
    cfg = lin.scenario.irregularity
    if cfg.kind != "psd":
        raise ScenarioError(
            f"irregularity.kind = {cfg.kind!r}: the response PSD needs kind = 'psd' (a "
            "catalogue spectrum, `vbi psd`)"
        )
    names = lin.output_names if outputs is None else select_outputs(outputs, lin.output_names)
    f = np.asarray(f_hz, dtype=float)

    def rail_psd(name: str) -> np.ndarray:
        try:
            s_in = temporal_psd(
                name,
                f,
                lin.speed_mps,
                wavelength_min_m=cfg.wavelength_min_m,
                wavelength_max_m=cfg.wavelength_max_m,
            )
        except ValueError as exc:
            raise ScenarioError(f"irregularity: {exc}") from None
        return s_in * cfg.scale**2

    s_r = rail_psd(cfg.psd)
    s_lat = rail_psd(cfg.lateral_psd) if cfg.lateral_psd else None
    gamma = 1.0 if cfg.same_left_right else 0.0
    h = lin.frequency_response(f, names)
    direction = np.asarray(lin.directions)
    psd = np.zeros((f.size, len(names)))
    components = (("vertical", s_r), ("lateral", s_lat))
    for component, s_in in components:
        cols = np.flatnonzero(direction == component)
        if cols.size == 0 or s_in is None:
            continue
        psd += wheel_response_psd(
            h[:, :, cols],
            f,
            s_in,
            lin.offsets_m[cols],
            lin.speed_mps,
            sides=lin.sides[cols],
            coherence=gamma,
        )
    return Spectrum(f_hz=f, psd=psd, input_psd=s_r, outputs=list(names), coherence=gamma)


def mode_table(lin: LinearizedScenario, **kwargs) -> pd.DataFrame:
    """The mode table (:func:`vehicles.modes.vehicle_modes`) of a linearized multibody kind.

    ``M`` is the plant's mass matrix at the equilibrium, ``K = -M A_vq`` and ``C = -M A_vv``
    the blocks of the linearized Diagram (everything the Diagram holds: tyres, slip forces at
    the running speed, the travel servo).

    Parameters
    ----------
    lin : LinearizedScenario
        Of a multibody kind with ``deck="rigid"`` (the state is the plant's).
    **kwargs
        Passed to :func:`vehicles.modes.vehicle_modes` (``max_frequency_hz``...).

    Raises
    ------
    ScenarioError
        Not a multibody kind, or a Diagram with states besides the plant's.
    """
    vehicle = lin.model.vehicle_model
    plant = getattr(vehicle, "plant", None)
    if plant is None:
        raise ScenarioError("mode_table needs a multibody vehicle kind (bogie_3d, sms_train)")
    ss = lin.state_space
    nq, nv = plant.num_positions(), plant.num_velocities()
    if ss.a.shape[0] != nq + nv or nq != nv:
        raise ScenarioError(
            "mode_table needs deck = 'rigid' (the Diagram's state the plant's, q' = v)"
        )
    context = lin.model.diagram.CreateDefaultContext()
    pctx = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositionsAndVelocities(pctx, ss.x0)
    m = plant.CalcMassMatrix(pctx)
    k, c = -m @ ss.a[nq:, :nq], -m @ ss.a[nq:, nq:]
    second = LinearizedVehicle(
        M=m, C=c, K=k, q0=ss.x0[:nq], plant=plant, context=pctx,
        K_plant=k, C_plant=c, K_tyres=np.zeros_like(k), C_tyres=np.zeros_like(c),
    )  # fmt: skip
    layout = getattr(vehicle, "layout", None)
    if layout is not None:
        kwargs.setdefault("kinds", layout.kinds)
        kwargs.setdefault("cars", layout.car_of)
    return vehicle_modes(second, **kwargs)


def scenario_modes(scenario: Scenario, *, max_frequency_hz: float = 25.0) -> pd.DataFrame:
    """Natural modes of the scenario's vehicle on a rigid track, at its static equilibrium.

    Multibody kinds: :func:`mode_table` (frequency, damping ratio, description and energy
    shares of :func:`vehicles.modes.vehicle_modes`). Linear kinds: the eigenvalues ``lambda``
    of the linearized Diagram's ``A``, one row per oscillatory pair (``Im lambda > 0``):
    ``frequency_hz = |lambda| / 2 pi`` (undamped), ``damping_ratio = -Re lambda / |lambda|``
    and, as description, the vehicle DOF with the largest share of the mode's displacement.

    Parameters
    ----------
    scenario : Scenario
    max_frequency_hz : float
        Highest frequency listed [Hz].

    Returns
    -------
    pandas.DataFrame
        Indexed by mode number from 1, by increasing frequency.
    """
    lin = linearize_scenario(scenario, deck="rigid")
    if getattr(lin.model.vehicle_model, "plant", None) is not None:
        return mode_table(lin, max_frequency_hz=max_frequency_hz)
    a = lin.state_space.a
    lam, vec = np.linalg.eig(a)
    keep = (lam.imag > 1e-9 * np.abs(lam)) & (np.abs(lam) / _TWO_PI <= max_frequency_hz)
    lam, vec = lam[keep], vec[:, keep]
    order = np.argsort(np.abs(lam))
    lam, vec = lam[order], vec[:, order]
    n = a.shape[0] // 2  # [q; v]: the positions first
    names = lin.state_names[:n]
    share = np.abs(vec[:n]) ** 2
    share /= share.sum(axis=0, keepdims=True)
    table = pd.DataFrame(
        {
            "frequency_hz": np.abs(lam) / _TWO_PI,
            "damping_ratio": -lam.real / np.abs(lam),
            "description": [names[k] for k in np.argmax(share, axis=0)],
            "share": share.max(axis=0),
        },
        index=pd.RangeIndex(1, lam.size + 1, name="mode"),
    )
    return table
