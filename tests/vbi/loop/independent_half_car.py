"""An independently written half car on a modal beam: measured-style datasets for the loop.

Issue 21: the measured-data loop (``vbi loop``) must be tried on data that the package's own
model did not make. This module is that other model, written from first principles with numpy
and scipy only (no import from ``vbi``, ``bridges`` or ``vehicles``; its own equations, profile
generator, contact, suspension and effect definitions). :func:`make_dataset` writes a dataset
folder in the loop's format (``dataset.toml``, the *declared* ``scenario.toml``, one CSV per
passage, ``profile.csv`` when the profile is known): the records are the declared model plus
ONE undeclared effect of :data:`EFFECTS` (or none), plus white sensor noise.

Model (state: deviations from static equilibrium on a rigid flat track)
----------------------------------------------------------------------
Half car (Yang, Yau and Wu, Vehicle-Bridge Interaction Dynamics, 2004; Newton's law per
body): body bounce ``z`` and pitch ``theta`` (nose up), axle displacements ``z_i`` (up),
suspension points at lever arms ``x_f = +l_f``, ``x_r = -l_r`` from the body centre::

    e_i  = z + x_i theta + psi_i eta - z_i                  suspension extension [m]
    P_i  = k_s e_i + c_s e_i'                              suspension force (pulls body down)
    M z''      = -sum P_i,     J theta'' = -sum x_i P_i
    m_a z_i''  = P_i + k_c d_i + c_c d_i'
    d_i  = w(s_i) + r_i(s_i) - z_i                         contact compression beyond static

with ``eta`` the car-body bending coordinate of the ``car_body_bending`` effect (absent
otherwise). The contact force on wheel ``i`` is ``F_i = F_si + k_c d_i + c_c d_i'`` with the
static wheel load ``F_si = M g l_other / (l_f + l_r) + m_a g``; lift-off is not modelled and
:func:`simulate_passage` raises if any ``F_i`` reaches 0.

Beam (Fryba, Vibration of Solids and Structures under Moving Loads, 1999, ch. 1; eq. 1.13
for the frequencies): simply supported, span ``L``, bending stiffness ``EI``, mass ``mu`` per
length, modes ``phi_n(x) = sin(n pi x / L)`` on ``0 <= x <= L`` (0 off the span), ``omega_n =
(n pi / L)^2 sqrt(EI / mu)``, modal mass ``mu L / 2``, modal damping ``zeta``::

    (mu L / 2)(q_n'' + 2 zeta omega_n q_n' + omega_n^2 q_n) = -sum_i phi_n(s_i) F_i
    w(s) = sum_n phi_n(s) q_n,   dw(s_i(t))/dt = sum_n phi_n q_n' + v phi_n'(s_i) q_n

(the convective term of a load moving at speed ``v``). Contact ``i`` is at ``s_i = s_0 - a_i
+ v t`` (``a = (0, l_f + l_r)`` behind the front wheel). Displacement and acceleration are up
positive. Integrated by the classical fourth-order Runge-Kutta method at a fixed 0.5 ms step
(:func:`integrate_linear`: the model is linear, so each step is an affine map built
vectorized; the times a wheel enters or leaves the span are grid points); channels are the
states at the sample times, point-sampled (no anti-alias filter), accelerations from the
right-hand side at those states.

Irregularity: one-sided spatial PSD ``S(Omega)`` [m^2/(rad/m)] sampled by the spectral
representation (Shinozuka and Deodatis, Appl. Mech. Rev. 44(4), 1991):
``r(s) = sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k s + phi_k)``, ``Omega_k`` the midpoints
of ``K`` equal cells of the band, phases uniform; a raised-cosine ramp over the first
``ramp_m`` after the vehicle's start keeps both wheels on a flat track at t = 0. The PSD is the
FRA class 5 vertical profile (:func:`fra_psd`).

Effects (:data:`EFFECTS`; each a frozen dataclass whose fields are its parameters)
:class:`MainsLine`, :class:`ImpulseTrain`, :class:`IrregularityLevel`,
:class:`OutOfRoundWheel`, :class:`CarBodyBending`, or ``"none"``. Their size at the defaults
(RMS of effect minus clean, noise-free, 12 and 18 m/s, against 0.01 m/s^2 noise): mains 0.035
m/s^2 on the car body; impulses 0.043 m/s^2 on the bridge; level x1.6: 0.23-0.27 (car body),
0.5-0.9 (axle), 0.016-0.021 m/s^2 (bridge), 2-3e-5 m; out-of-round (order 3, 0.2 mm, front
wheel): 0.37-0.47 m/s^2 on the axle, 0.008-0.016 on the car body; car-body bending (9.5 Hz, 2 %,
15.49 m body, shape 0.387 at the suspension points): 0.016-0.023 m/s^2 on the car body.

Usage
-----
pytest puts this folder on ``sys.path`` (rootdir-relative imports, no ``__init__.py``), so a
test beside it writes::

    import independent_half_car as ihc

    made = ihc.make_dataset(tmp_path / "bend", effect="car_body_bending", profile_known=False,
                            seed=3)                       # 3 passages, 12, 15, 18 m/s
    made = ihc.make_dataset(tmp_path / "oor", seed=3,
                            effect=ihc.OutOfRoundWheel(order=4, amplitude_m=1e-4))
    # made.folder is the dataset for `vbi loop`; made.passages hold the noise-free truth

A dataset of three passages takes about 5 s (profile known) or 8 s (unknown: longer records)
on one core.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

GRAVITY_MPS2 = 9.81
SAMPLE_RATE_HZ = 200.0
#: the recorded channels: (name in the files, column of the package's model, noise rms)
CHANNELS = (
    ("carbody_front_az_mps2", "vehicle_sensor_carbody_front_acceleration_mps2", 0.01),
    ("axle_front_az_mps2", "vehicle_sensor_axle_front_acceleration_mps2", 0.01),
    ("bridge_midspan_az_mps2", "bridge_span1_midspan_acceleration_mps2", 0.01),
    ("bridge_midspan_uz_m", "bridge_span1_midspan_displacement_m", 1e-6),
)
CHANNEL_NAMES = tuple(c[0] for c in CHANNELS)


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class HalfCar:
    """Two-axle half car: rigid body (bounce, pitch), two axle masses, linear suspension and
    contact springs with dampers (the vehicle of ``/work/shared/datasets/half_car_clean``)."""

    body_mass_kg: float = 20000.0
    body_pitch_inertia_kgm2: float = 4.0e5
    axle_mass_kg: float = 1500.0
    front_arm_m: float = 5.0  #: body centre to the front suspension and wheel [m]
    rear_arm_m: float = 5.0  #: body centre to the rear suspension and wheel [m]
    suspension_stiffness_N_per_m: float = 6.0e5
    suspension_damping_Ns_per_m: float = 2.0e4
    contact_stiffness_N_per_m: float = 3.0e6
    contact_damping_Ns_per_m: float = 1.2e4
    wheel_radius_m: float = 0.5

    @property
    def arms_m(self) -> np.ndarray:
        """Lever arms ``x_i`` of the front and rear suspension points (forward positive) [m]."""
        return np.array([self.front_arm_m, -self.rear_arm_m])

    @property
    def wheelbase_m(self) -> float:
        return self.front_arm_m + self.rear_arm_m

    @property
    def static_wheel_loads_N(self) -> np.ndarray:
        """``F_s`` [N]: body weight shared by the lever rule plus the axle's weight."""
        share = np.array([self.rear_arm_m, self.front_arm_m]) / self.wheelbase_m
        return GRAVITY_MPS2 * (self.body_mass_kg * share + self.axle_mass_kg)

    def declared_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``M, C, K`` over ``(body_z, body_pitch, axle_front_z, axle_rear_z)`` without the
        contact springs (Yang, Yau and Wu 2004, half-car model): what ``scenario.toml``
        declares."""
        m = np.diag(
            [self.body_mass_kg, self.body_pitch_inertia_kgm2, self.axle_mass_kg, self.axle_mass_kg]
        )

        def spring(k: float) -> np.ndarray:
            lf, lr = self.front_arm_m, self.rear_arm_m
            return k * np.array(
                [
                    [2.0, lf - lr, -1.0, -1.0],
                    [lf - lr, lf**2 + lr**2, -lf, lr],
                    [-1.0, -lf, 1.0, 0.0],
                    [-1.0, lr, 0.0, 1.0],
                ]
            )

        return (
            m,
            spring(self.suspension_damping_Ns_per_m),
            spring(self.suspension_stiffness_N_per_m),
        )


@dataclass(frozen=True)
class Beam:
    """Simply supported Euler-Bernoulli beam by modal superposition (Fryba 1999, ch. 1)."""

    length_m: float = 25.0
    bending_stiffness_Nm2: float = 2.0e10
    mass_per_length_kg_per_m: float = 6000.0
    damping_ratio: float = 0.02
    n_modes: int = 4  #: 4.6 to 73 Hz: every mode below the records' 100 Hz Nyquist frequency

    @property
    def omega_rad_s(self) -> np.ndarray:
        """``omega_n = (n pi / L)^2 sqrt(EI / mu)`` [rad/s] (Fryba 1999, eq. 1.13)."""
        n = np.arange(1, self.n_modes + 1)
        return (n * np.pi / self.length_m) ** 2 * math.sqrt(
            self.bending_stiffness_Nm2 / self.mass_per_length_kg_per_m
        )

    @property
    def modal_mass_kg(self) -> float:
        """``mu L / 2`` [kg] of every sine mode."""
        return 0.5 * self.mass_per_length_kg_per_m * self.length_m

    def shapes(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``phi_n(x)`` and ``dphi_n/dx`` [1/m], shape ``(n_modes, *x.shape)``; 0 off the span."""
        x = np.asarray(x, dtype=float)
        k = (np.arange(1, self.n_modes + 1) * np.pi / self.length_m).reshape((-1,) + (1,) * x.ndim)
        on = (x >= 0.0) & (x <= self.length_m)
        return np.sin(k * x) * on, k * np.cos(k * x) * on


# ----------------------------------------------------------------------------- irregularity
def fra_psd(omega: np.ndarray, *, a_v: float = 0.2095, omega_c: float = 0.8245) -> np.ndarray:
    """FRA track-class vertical profile PSD, one-sided in ``Omega`` [m^2/(rad/m)].

    ``S = 0.25 A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))`` with ``A_v`` in cm^2 rad/m,
    giving cm^2/(rad/m), times 1e-4 for m^2 (Hamid and Yang, Transp. Res. Rec. 838, 1981; FRA
    class 5: ``A_v = 0.2095``, ``Omega_c = 0.8245 rad/m``). vbi's catalogue key is
    ``fra_class_5`` (checked in the tests).
    """
    w2 = np.asarray(omega, dtype=float) ** 2
    return 1e-4 * 0.25 * a_v * omega_c**2 / (w2 * (w2 + omega_c**2))


#: the declared spectrum: catalogue key and wavelength band [m]
PSD_KEY = "fra_class_5"
WAVELENGTH_BAND_M = (1.0, 40.0)


@dataclass(frozen=True)
class Irregularity:
    """A profile ``r(s) = h(s) scale sum_k A_k cos(Omega_k s + phi_k)`` [m] with the ramp
    ``h`` (0 before ``ramp_start_m``, raised cosine over ``ramp_m``, then 1)."""

    omega: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    ramp_start_m: float = -math.inf
    ramp_m: float = 5.0
    scale: float = 1.0

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope [-] at arc lengths ``s`` (any 1-D array)."""
        return self.derivatives(s)[:2]

    def derivatives(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Elevation [m], slope [-] and curvature [1/m] at arc lengths ``s`` (1-D array)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        z, dz, d2z = np.empty(s.size), np.empty(s.size), np.empty(s.size)
        for lo in range(0, s.size, 2048):  # blocks bound the (points x frequencies) array
            arg = self.omega[None, :] * s[lo : lo + 2048, None] + self.phase[None, :]
            c, sn = np.cos(arg), np.sin(arg)
            z[lo : lo + 2048] = c @ self.amplitude
            dz[lo : lo + 2048] = -sn @ (self.amplitude * self.omega)
            d2z[lo : lo + 2048] = -c @ (self.amplitude * self.omega**2)
        k = np.pi / self.ramp_m
        u = np.clip((s - self.ramp_start_m) / self.ramp_m, 0.0, 1.0)
        inside = (u > 0.0) & (u < 1.0)
        h = 0.5 * (1.0 - np.cos(np.pi * u))
        dh = np.where(inside, 0.5 * k * np.sin(np.pi * u), 0.0)
        d2h = np.where(inside, 0.5 * k**2 * np.cos(np.pi * u), 0.0)
        g = self.scale
        return g * h * z, g * (dh * z + h * dz), g * (d2h * z + 2.0 * dh * dz + h * d2z)


@dataclass(frozen=True)
class ProfileTable:
    """A profile tabulated with its slope and curvature on a uniform grid and evaluated by
    cubic Hermite interpolation of the elevation (from elevation and slope) and of the slope
    (from slope and curvature): error about ``(Omega ds)^4 / 384`` of the amplitude, 4e-8 for
    1 m waves at the default 10 mm, and one cheap look-up per right-hand side."""

    s0_m: float
    ds_m: float
    values: np.ndarray  #: (3, n): elevation, slope, curvature at ``s0_m + j ds_m``

    @classmethod
    def build(cls, profile: Irregularity, lo_m: float, hi_m: float, ds_m: float = 0.01):
        n = int(math.ceil((hi_m - lo_m) / ds_m)) + 2
        s = lo_m + ds_m * np.arange(n)
        return cls(lo_m, ds_m, np.vstack(profile.derivatives(s)))

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope [-] at ``s`` (1-D array inside the table)."""
        x = (np.asarray(s, dtype=float) - self.s0_m) / self.ds_m
        j = np.floor(x).astype(int)
        if j.min() < 0 or j.max() > self.values.shape[1] - 2:
            raise ValueError(
                f"arc length {float(np.max(s))} or {float(np.min(s))} m outside the profile "
                f"table [{self.s0_m}, {self.s0_m + self.ds_m * (self.values.shape[1] - 1)}] m"
            )
        u = x - j
        u2, u3 = u * u, u * u * u
        h00, h10, h01, h11 = 2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, 3 * u2 - 2 * u3, u3 - u2
        v0, v1, h = self.values[:, j], self.values[:, j + 1], self.ds_m

        def herm(a: int) -> np.ndarray:
            return h00 * v0[a] + h10 * h * v0[a + 1] + h01 * v1[a] + h11 * h * v1[a + 1]

        return herm(0), herm(1)


def spectral_profile(
    rng: np.random.Generator,
    *,
    psd=fra_psd,
    band_m: tuple[float, float] = WAVELENGTH_BAND_M,
    n_frequencies: int = 600,
    ramp_start_m: float = -math.inf,
    ramp_m: float = 5.0,
) -> Irregularity:
    """Draw a profile of one-sided PSD ``psd`` over the wavelength band ``band_m`` by the
    spectral representation (Shinozuka and Deodatis 1991): ``K`` equal cells of width
    ``dOmega``, amplitudes ``sqrt(2 S(Omega_k) dOmega)`` at the midpoints, random phases.
    The sample is periodic with period ``2 pi / dOmega`` (about 1 km for the default)."""
    lo, hi = 2.0 * np.pi / band_m[1], 2.0 * np.pi / band_m[0]
    d_omega = (hi - lo) / n_frequencies
    omega = lo + d_omega * (np.arange(n_frequencies) + 0.5)
    amp = np.sqrt(2.0 * psd(omega) * d_omega)
    phase = rng.uniform(0.0, 2.0 * np.pi, n_frequencies)
    return Irregularity(omega, amp, phase, ramp_start_m=ramp_start_m, ramp_m=ramp_m)


# ----------------------------------------------------------------------------- effects
@dataclass(frozen=True)
class MainsLine:
    """A sinusoid added to one channel (electrical pick-up), speed-independent; the phase is
    drawn per passage."""

    frequency_hz: float = 50.0
    amplitude: float = 0.05
    channel: str = "carbody_front_az_mps2"
    name = "mains_line"


@dataclass(frozen=True)
class ImpulseTrain:
    """Half-sine pulses of ``width_s`` and ``amplitude`` every ``period_s`` on one channel (a
    loose fitting knocking at a fixed rate, not with speed); the first pulse's time is drawn in
    ``[0, period_s)`` per passage."""

    period_s: float = 0.37
    amplitude: float = 0.3
    width_s: float = 0.015
    channel: str = "bridge_midspan_az_mps2"
    name = "impulse_train"


@dataclass(frozen=True)
class IrregularityLevel:
    """The profile under the wheels is ``factor`` times the declared one (PSD x factor^2)."""

    factor: float = 1.6
    name = "irregularity_level"


@dataclass(frozen=True)
class OutOfRoundWheel:
    """Radius deviation ``amplitude_m cos(order (s - s_start) / R + phase)`` of one wheel,
    entering its contact as an extra irregularity; the phase is drawn per passage."""

    order: int = 3
    amplitude_m: float = 2e-4
    wheel: int = 0  #: 0 front, 1 rear
    name = "out_of_round_wheel"


@dataclass(frozen=True)
class CarBodyBending:
    """First free-free bending mode of the car body, a uniform beam of ``body_length_m``
    (default ``sqrt(12 J / M)`` = 15.49 m, the uniform beam of the declared mass and pitch
    inertia), at ``frequency_hz`` with ``damping_ratio``. Shape ``psi(xi) = cosh b xi + cos b
    xi - sigma (sinh b xi + sin b xi)``, ``b L = 4.730041``, ``sigma = (cosh bL - cos bL) /
    (sinh bL - sin bL)`` (Blevins, Formulas for Natural Frequency and Mode Shape, 1979, table
    8-1), scaled to unit mean square so the modal mass is the body mass. Orthogonal to bounce
    and pitch for a uniform body, so they keep their declared masses."""

    frequency_hz: float = 9.5
    damping_ratio: float = 0.02
    body_length_m: float = math.sqrt(12.0 * 4.0e5 / 2.0e4)
    name = "car_body_bending"

    def shape(self, x: np.ndarray) -> np.ndarray:
        """``psi`` at body abscissae ``x`` (from the centre, forward positive) [-]."""
        bl = 4.730040744862704
        sig = (math.cosh(bl) - math.cos(bl)) / (math.sinh(bl) - math.sin(bl))
        length = self.body_length_m

        def raw(xi: np.ndarray) -> np.ndarray:
            b = bl / length * xi
            return np.cosh(b) + np.cos(b) - sig * (np.sinh(b) + np.sin(b))

        grid = np.linspace(0.0, length, 20001)
        norm = math.sqrt(np.trapezoid(raw(grid) ** 2, grid) / length)
        return raw(np.asarray(x, dtype=float) + 0.5 * length) / norm


EFFECTS = {
    "none": None,
    "mains_line": MainsLine,
    "impulse_train": ImpulseTrain,
    "irregularity_level": IrregularityLevel,
    "out_of_round_wheel": OutOfRoundWheel,
    "car_body_bending": CarBodyBending,
}


def resolve_effect(effect):
    """An effect instance from a name of :data:`EFFECTS` (default parameters) or an instance."""
    if effect is None or effect == "none":
        return None
    if isinstance(effect, str):
        if effect not in EFFECTS:
            raise ValueError(f"effect = {effect!r}: use one of {', '.join(EFFECTS)}")
        return EFFECTS[effect]()
    if not any(isinstance(effect, cls) for cls in EFFECTS.values() if cls is not None):
        raise ValueError(f"effect = {effect!r} is not one of the effects {', '.join(EFFECTS)}")
    return effect


# ----------------------------------------------------------------------------- dynamics
@dataclass(frozen=True)
class Passage:
    """Noise-free channels of one passage (:func:`simulate_passage`)."""

    time_s: np.ndarray
    channels: dict[str, np.ndarray]
    contact_force_N: np.ndarray  #: (2, n) total contact forces at the sample times
    speed_mps: float
    start_m: float
    wheel_phase: float = 0.0
    file: str = ""  #: the passage's file in the dataset (:func:`make_dataset`)


@dataclass
class CoupledModel:
    """The right-hand side of the coupled half car and beam (module docstring)."""

    car: HalfCar
    beam: Beam
    profile: Irregularity | ProfileTable | None
    speed: float
    start_m: float
    bending: CarBodyBending | None = None
    out_of_round: OutOfRoundWheel | None = None
    wheel_phase: float = 0.0
    nv: int = field(init=False)

    def __post_init__(self) -> None:
        car, beam = self.car, self.beam
        self.nv = 5 if self.bending is not None else 4
        self.offsets = np.array([0.0, car.wheelbase_m])
        self.psi = self.bending.shape(car.arms_m) if self.bending is not None else np.zeros(2)
        # constants of the right-hand side, computed once
        self._arms, self._psi = car.arms_m[:, None], self.psi[:, None]
        self._f_static = car.static_wheel_loads_N[:, None]
        om = beam.omega_rad_s[:, None]
        self._om2, self._2zom = om**2, 2.0 * beam.damping_ratio * om

    @property
    def n_states(self) -> int:
        return 2 * (self.nv + self.beam.n_modes)

    def wheel_positions(self, t: np.ndarray) -> np.ndarray:
        """Arc lengths of the wheels [m], shape (2, t.size)."""
        return self.start_m - self.offsets[:, None] + self.speed * np.asarray(t)[None, :]

    def rail(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Irregularity ``r_i`` [m] and its time rate [m/s] under each wheel, shape (2, t.size)."""
        s = self.wheel_positions(t)
        if self.profile is not None:
            r, slope = self.profile(s.ravel())
            r, rdot = r.reshape(s.shape), self.speed * slope.reshape(s.shape)
        else:
            r, rdot = np.zeros(s.shape), np.zeros(s.shape)
        oor = self.out_of_round
        if oor is not None:
            rate = oor.order * self.speed / self.car.wheel_radius_m  # [rad/s]
            arg = rate * t + self.wheel_phase
            r[oor.wheel] += oor.amplitude_m * np.cos(arg)
            rdot[oor.wheel] -= oor.amplitude_m * rate * np.sin(arg)
        return r, rdot

    def evaluate(self, t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Accelerations of all generalized coordinates, shape (n, m), and the total contact
        forces [N], shape (2, m), at times ``t`` (m,) and states ``y`` (n_states, m)."""
        car, beam, nv = self.car, self.beam, self.nv
        n = nv + beam.n_modes
        x, v = y[:n], y[n:]
        arms, psi = self._arms, self._psi
        za, zad = x[2:4], v[2:4]
        eta, etad = (x[4], v[4]) if self.bending is not None else (0.0, 0.0)
        q, qd = x[nv:], v[nv:]
        # suspension: extension and force (pulls the body down, the axle up)
        e = x[0] + arms * x[1] + psi * eta - za
        ed = v[0] + arms * v[1] + psi * etad - zad
        p = car.suspension_stiffness_N_per_m * e + car.suspension_damping_Ns_per_m * ed
        # contact: deck under the wheels plus the irregularity, minus the axle
        phi, dphi = beam.shapes(self.wheel_positions(t))  # (modes, 2, m)
        w = (phi * q[:, None, :]).sum(axis=0)
        wd = (phi * qd[:, None, :] + self.speed * dphi * q[:, None, :]).sum(axis=0)
        r, rd = self.rail(t)
        f_dyn = car.contact_stiffness_N_per_m * (w + r - za) + car.contact_damping_Ns_per_m * (
            wd + rd - zad
        )
        force = self._f_static + f_dyn
        acc = np.empty((n, t.size))
        acc[0] = -p.sum(axis=0) / car.body_mass_kg
        acc[1] = -(arms * p).sum(axis=0) / car.body_pitch_inertia_kgm2
        acc[2:4] = (p + f_dyn) / car.axle_mass_kg
        if self.bending is not None:
            wb = 2.0 * np.pi * self.bending.frequency_hz
            m_b = car.body_mass_kg  # unit mean-square shape on a uniform body
            acc[4] = (
                -(psi * p).sum(axis=0) / m_b
                - 2.0 * self.bending.damping_ratio * wb * etad
                - wb**2 * eta
            )
        acc[nv:] = (
            -(phi * force[None, :, :]).sum(axis=1) / beam.modal_mass_kg
            - self._2zom * qd
            - self._om2 * q
        )
        return acc, force

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        acc, _ = self.evaluate(np.array([t]), y[:, None])
        return np.concatenate([y[self.nv + self.beam.n_modes :], acc[:, 0]])


def integrate_linear(acc, n: int, t: np.ndarray, *, y0=None) -> np.ndarray:
    """Classical fourth-order Runge-Kutta over the time grid ``t`` for a linear second-order
    system.

    The state ``y = [x, x']`` (``2 n``) obeys ``y' = A(t) y + b(t)`` with ``x'' = acc(t, y)``
    affine in ``y`` (no lift-off, linear springs): ``b`` is ``acc`` at ``y = 0`` and column
    ``j`` of ``A`` is ``acc(t, e_j) - b``, both from ``acc`` itself, vectorized over the step
    times. One RK4 step of length ``h`` is then the affine map ``y+ = P y + g`` with
    ``K1 = A0, K2 = A_h (I + h K1 / 2), K3 = A_h (I + h K2 / 2), K4 = A_1 (I + h K3)``,
    ``P = I + h (K1 + 2 K2 + 2 K3 + K4) / 6`` and the same recursion on ``b`` for ``g``
    (``A0, A_h, A_1`` at the start, middle and end of the step). Global error O(h^4) when the
    right-hand side is smooth inside every step: put its discontinuities (a wheel entering or
    leaving the span: the deck slope under it jumps) on grid points. Stable for ``|h lambda|
    < 2.78``.

    Parameters
    ----------
    acc : callable
        ``acc(t, y)`` with ``t`` (m,), ``y`` (2 n, m) -> accelerations (n, m).
    n : int
        Number of generalized coordinates.
    t : ndarray (m,)
        Increasing step times [s], from the initial time.
    y0 : array_like, optional
        Initial state (default 0: static equilibrium).

    Returns
    -------
    ndarray (2 n, m)
        States at the times ``t``.
    """
    eye = np.eye(2 * n)
    y = np.empty((2 * n, t.size))
    y[:, 0] = 0.0 if y0 is None else y0

    def linear_parts(tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        m = tt.size
        basis = np.concatenate([np.zeros((2 * n, 1)), eye], axis=1)  # y = 0, then e_j
        cols = acc(np.repeat(tt, 2 * n + 1), np.tile(basis, (1, m))).reshape(n, m, 2 * n + 1)
        b_acc = cols[:, :, 0]
        a_mat = np.zeros((m, 2 * n, 2 * n))
        a_mat[:, :n, n:] = np.eye(n)  # x' = v
        a_mat[:, n:, :] = np.moveaxis(cols[:, :, 1:] - b_acc[:, :, None], 1, 0)
        b_vec = np.zeros((m, 2 * n))
        b_vec[:, n:] = b_acc.T
        return a_mat, b_vec

    def times(m: np.ndarray, a: np.ndarray) -> np.ndarray:
        return np.einsum("mij,mj->mi", m, a)

    chunk = 500
    for lo in range(0, t.size - 1, chunk):
        k = np.arange(lo, min(lo + chunk, t.size - 1))
        h = (t[k + 1] - t[k])[:, None, None]
        eps = 1e-9 * h[:, 0, 0]  # one-sided ends: a jump on a grid point stays outside
        a0, b0 = linear_parts(t[k] + eps)
        ah, bh = linear_parts(t[k] + 0.5 * h[:, 0, 0])
        a1, b1 = linear_parts(t[k + 1] - eps)
        k2 = ah @ (eye + 0.5 * h * a0)
        c2 = times(ah, 0.5 * h[:, 0] * b0) + bh
        k3 = ah @ (eye + 0.5 * h * k2)
        c3 = times(ah, 0.5 * h[:, 0] * c2) + bh
        k4 = a1 @ (eye + h * k3)
        c4 = times(a1, h[:, 0] * c3) + b1
        p_map = eye + h / 6.0 * (a0 + 2.0 * k2 + 2.0 * k3 + k4)
        g_map = h[:, 0] / 6.0 * (b0 + 2.0 * c2 + 2.0 * c3 + c4)
        yk = y[:, k[0]]
        for j, kk in enumerate(k):
            yk = p_map[j] @ yk + g_map[j]
            y[:, kk + 1] = yk
    return y


def step_grid(
    t_end: float, sample_rate_hz: float, steps_per_sample: int, events: Sequence[float] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """A uniform step grid of ``steps_per_sample`` steps per sample up to ``t_end`` with the
    ``events`` inside added (see :func:`integrate_linear`), and the indices of the samples."""
    n_samples = int(round(t_end * sample_rate_hz)) + 1
    fine = np.arange((n_samples - 1) * steps_per_sample + 1) / (sample_rate_hz * steps_per_sample)
    h = fine[1]
    extra = [e for e in events if 0.0 < e < fine[-1] and np.min(np.abs(fine - e)) > 1e-3 * h]
    grid = np.union1d(fine, extra)
    return grid, np.searchsorted(grid, fine[::steps_per_sample])


def moving_force_midspan(
    beam: Beam,
    *,
    force_N: float,
    speed_mps: float,
    time_s: np.ndarray,
    steps_per_sample: int = 10,
) -> np.ndarray:
    """Mid-span displacement [m] of the beam alone under a constant downward force entering at
    ``x = 0`` at t = 0 (Fryba 1999, ch. 1: ``(mu L / 2)(q_n'' + 2 zeta w_n q_n' + w_n^2 q_n) =
    -P phi_n(v t)``), by :func:`integrate_linear` on the uniform sample times ``time_s``."""
    n = beam.n_modes
    om = beam.omega_rad_s[:, None]

    def acc(t: np.ndarray, y: np.ndarray) -> np.ndarray:
        phi, _ = beam.shapes(speed_mps * t)
        return (
            -force_N * phi / beam.modal_mass_kg
            - 2 * beam.damping_ratio * om * y[n:]
            - om**2 * y[:n]
        )

    rate = 1.0 / (time_s[1] - time_s[0])
    grid, samples = step_grid(time_s[-1], rate, steps_per_sample, [beam.length_m / speed_mps])
    y = integrate_linear(acc, n, grid)[:, samples]
    return np.sin(np.arange(1, n + 1) * np.pi / 2) @ y[:n]


def passage_duration_s(
    speed_mps: float, start_m: float, *, car: HalfCar, beam: Beam, tail_s: float = 1.0
) -> float:
    """Until the rear wheel has left the span, plus a free-vibration tail, on the sample grid."""
    t = (beam.length_m + car.wheelbase_m - start_m) / speed_mps + tail_s
    return round(t * SAMPLE_RATE_HZ) / SAMPLE_RATE_HZ


def simulate_passage(
    *,
    speed_mps: float,
    start_m: float,
    duration_s: float,
    profile: Irregularity | None,
    car: HalfCar = HalfCar(),
    beam: Beam = Beam(),
    bending: CarBodyBending | None = None,
    out_of_round: OutOfRoundWheel | None = None,
    wheel_phase: float = 0.0,
    sample_rate_hz: float = SAMPLE_RATE_HZ,
    steps_per_sample: int = 10,
    initial_state: np.ndarray | None = None,
) -> Passage:
    """Integrate one passage from static equilibrium (or ``initial_state``) and sample the
    channels of :data:`CHANNELS` (noise-free) at ``sample_rate_hz``.

    Raises
    ------
    RuntimeError
        The integrator failed, or a wheel lost contact (total contact force <= 0).
    """
    t = np.arange(0.0, duration_s + 0.5 / sample_rate_hz, 1.0 / sample_rate_hz)
    if profile is not None:  # the wheels run over [start - wheelbase, start + v T]
        lo, hi = start_m - car.wheelbase_m - 1.0, start_m + speed_mps * t[-1] + 1.0
        profile = ProfileTable.build(profile, lo, hi)
    sys = CoupledModel(car, beam, profile, speed_mps, start_m, bending, out_of_round, wheel_phase)
    y0 = np.zeros(sys.n_states) if initial_state is None else np.asarray(initial_state, float)
    n = sys.nv + beam.n_modes
    s0 = sys.wheel_positions(np.zeros(1))[:, 0]  # the wheels enter and leave the span at:
    events = np.concatenate([-s0, beam.length_m - s0]) / speed_mps
    t_all, samples = step_grid(t[-1], sample_rate_hz, steps_per_sample, events)
    y_all = integrate_linear(lambda tt, yy: sys.evaluate(tt, yy)[0], n, t_all, y0=y0)
    f_min = sys.evaluate(t_all, y_all)[1].min()  # contact forces at every step
    if f_min <= 0.0:
        raise RuntimeError(f"a wheel lost contact (least contact force {f_min:.4g} N)")
    ys = y_all[:, samples]
    nv = sys.nv
    acc, force = sys.evaluate(t, ys)
    phi_mid = np.sin(np.arange(1, beam.n_modes + 1) * np.pi / 2)
    front = np.array([1.0, car.front_arm_m])
    body_acc = front @ acc[:2] + (sys.psi[0] * acc[4] if bending is not None else 0.0)
    channels = {
        "carbody_front_az_mps2": body_acc,
        "axle_front_az_mps2": acc[2],
        "bridge_midspan_az_mps2": phi_mid @ acc[nv:n],
        "bridge_midspan_uz_m": phi_mid @ ys[nv:n],
    }
    return Passage(t, channels, force, speed_mps, start_m, wheel_phase)


# ----------------------------------------------------------------------------- datasets
def _toml_matrix(a: np.ndarray) -> str:
    return "[" + ", ".join("[" + ", ".join(f"{v:.12g}" for v in row) + "]" for row in a) + "]"


def declared_scenario(
    *, car: HalfCar, beam: Beam, start_m: float, profile_known: bool, name: str
) -> str:
    """The declared model as ``scenario.toml`` text: the half car as vbi's ``linear`` vehicle
    (:meth:`HalfCar.declared_matrices`), the beam as ``simply_supported``, the profile as
    ``profile.csv`` (``profile_known``) or as the catalogue PSD :data:`PSD_KEY` over
    :data:`WAVELENGTH_BAND_M`. Integrated by RK3 at a fixed 1 ms, logged at the records' rate."""
    m, c, k = car.declared_matrices()
    lf = car.front_arm_m
    if profile_known:
        irregularity = 'kind = "measured"\nfile = "profile.csv"'
    else:
        irregularity = (
            f'kind = "psd"\npsd = "{PSD_KEY}"\nseed = 1\n'
            f"wavelength_min_m = {WAVELENGTH_BAND_M[0]}\nwavelength_max_m = {WAVELENGTH_BAND_M[1]}"
        )
    return f"""name = "{name}"
description = "Two-axle half car (body bounce and pitch, two axles) on a simply supported beam."

[simulation]
integrator = "runge_kutta3"
fixed_step = true
time_step_s = 1e-3
output_rate_hz = {SAMPLE_RATE_HZ}
gravity_mps2 = {GRAVITY_MPS2}

[bridge]
kind = "simply_supported"
spans_m = [{beam.length_m}]
youngs_modulus_Pa = {beam.bending_stiffness_Nm2:.12g}
second_moment_m4 = 1.0
mass_per_length_kg_per_m = {beam.mass_per_length_kg_per_m}
n_modes = {beam.n_modes}
damping_ratio = {beam.damping_ratio}

[vehicle]
kind = "linear"
speed_kmh = 54.0
start_m = {start_m}

[vehicle.parameters]
mass = {_toml_matrix(m)}
damping = {_toml_matrix(c)}
stiffness = {_toml_matrix(k)}
dof_names = ["body_z", "body_pitch", "axle_front_z", "axle_rear_z"]
vertical_dofs = [1, 0, 1, 1]
contact_map = [[0, 0, 1, 0], [0, 0, 0, 1]]
contact_offsets_m = [0.0, {car.wheelbase_m}]
contact_names = ["front", "rear"]
wheel_radius_m = {car.wheel_radius_m}
sensors = {{ carbody_front = [1.0, {lf}, 0.0, 0.0], axle_front = [0.0, 0.0, 1.0, 0.0] }}
source = "declared model of the measured vehicle"

[contact]
law = "linear"
stiffness_N_per_m = {car.contact_stiffness_N_per_m:.12g}
damping_Ns_per_m = {car.contact_damping_Ns_per_m:.12g}

[irregularity]
{irregularity}
"""


def _write_csv(path: Path, header: Sequence[str], columns: Sequence[np.ndarray]) -> None:
    rows = np.column_stack(columns)
    lines = [",".join(header)] + [",".join(f"{v:.10g}" for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _add_effect_to_records(
    effect, t: np.ndarray, channels: dict[str, np.ndarray], rng: np.random.Generator
) -> None:
    """The effects that act on the records, not on the dynamics (in place)."""
    if isinstance(effect, MainsLine):
        phase = rng.uniform(0.0, 2.0 * np.pi)
        channels[effect.channel] = channels[effect.channel] + effect.amplitude * np.sin(
            2.0 * np.pi * effect.frequency_hz * t + phase
        )
    elif isinstance(effect, ImpulseTrain):
        tau = np.mod(t - rng.uniform(0.0, effect.period_s), effect.period_s)  # since last pulse
        pulse = np.where(tau < effect.width_s, np.sin(np.pi * tau / effect.width_s), 0.0)
        channels[effect.channel] = channels[effect.channel] + effect.amplitude * pulse


@dataclass(frozen=True)
class Made:
    """What :func:`make_dataset` wrote and the truth behind it (not in the folder)."""

    folder: Path
    effect: object
    profile: Irregularity
    passages: list[Passage]  #: noise-free, with the effect


def make_dataset(
    folder: str | Path,
    *,
    effect="none",
    profile_known: bool = True,
    seed: int = 0,
    speeds: Sequence[float] = (12.0, 15.0, 18.0),
    start_m: float | None = None,
    profile_seed: int | None = None,
    car: HalfCar = HalfCar(),
    beam: Beam = Beam(),
    tail_s: float = 1.0,
    name: str | None = None,
) -> Made:
    """Write a dataset folder in the loop's format from this module's model.

    Parameters
    ----------
    folder : path
        Created if missing; ``dataset.toml``, ``scenario.toml``, ``pass_<v>mps.csv`` per
        speed and, with ``profile_known``, ``profile.csv`` (the declared, unscaled profile).
    effect : str or effect instance
        One of :data:`EFFECTS` (default parameters) or an instance with its own parameters.
    profile_known : bool
        Declare the profile itself (``irregularity.kind = "measured"``) or only its PSD
        (``kind = "psd"``, :data:`PSD_KEY`): then only spectra can compare.
    seed : int
        Seeds the profile (unless ``profile_seed``), the noise and the per-passage phases.
    speeds : sequence of float
        Passage speeds [m/s], all over the same track.
    start_m : float, optional
        Front wheel's arc length at t = 0 [m]: default -12 (profile known) or -50 (unknown:
        longer records, spectra of one draw scatter less).
    beam : Beam
        Default 4 modes (4.6 to 73 Hz): every mode below the 100 Hz Nyquist frequency.

    Returns
    -------
    Made
    """
    effect = resolve_effect(effect)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    start = (-12.0 if profile_known else -50.0) if start_m is None else float(start_m)
    s_profile, s_noise, s_phase, s_effect = np.random.SeedSequence(seed).spawn(4)
    if profile_seed is not None:
        s_profile = np.random.SeedSequence(profile_seed)
    noise_rng, phase_rng = np.random.default_rng(s_noise), np.random.default_rng(s_phase)
    effect_rng = np.random.default_rng(s_effect)  # phases of the record effects
    profile = spectral_profile(np.random.default_rng(s_profile), ramp_start_m=start)
    truth_profile = profile
    if isinstance(effect, IrregularityLevel):
        truth_profile = Irregularity(
            profile.omega, profile.amplitude, profile.phase, start, profile.ramp_m, effect.factor
        )
    bending = effect if isinstance(effect, CarBodyBending) else None
    oor = effect if isinstance(effect, OutOfRoundWheel) else None
    passages, entries = [], []
    for v in speeds:
        duration = passage_duration_s(v, start, car=car, beam=beam, tail_s=tail_s)
        phase = phase_rng.uniform(0.0, 2.0 * np.pi)
        p = simulate_passage(
            speed_mps=v,
            start_m=start,
            duration_s=duration,
            profile=truth_profile,
            car=car,
            beam=beam,
            bending=bending,
            out_of_round=oor,
            wheel_phase=phase,
        )
        records = dict(p.channels)
        _add_effect_to_records(effect, p.time_s, records, effect_rng)
        label_v = f"{v:g}".replace(".", "p")
        fname = f"pass_{label_v}mps.csv"  # pass_12mps.csv, pass_12p5mps.csv
        passages.append(Passage(p.time_s, records, p.contact_force_N, v, start, phase, fname))
        cols = [p.time_s] + [
            records[ch] + noise * noise_rng.standard_normal(p.time_s.size)
            for ch, _, noise in CHANNELS
        ]
        _write_csv(folder / fname, ("time_s", *CHANNEL_NAMES), cols)
        entries.append(
            f'[[passage]]\nfile = "{fname}"\nset = {{ "vehicle.speed_kmh" = {3.6 * v:.10g}, '
            f'"simulation.duration_s" = {duration:.10g} }}\n'
        )
    if profile_known:
        s = np.arange(start - car.wheelbase_m - 5.0, start + 100.0, 0.01)
        hi = max(start + v * p.time_s[-1] for v, p in zip(speeds, passages, strict=True)) + 5.0
        s = s[s <= max(hi, s[0] + 1.0)]
        _write_csv(folder / "profile.csv", ("distance_m", "elevation_m"), [s, profile(s)[0]])
    label = name or folder.name
    (folder / "scenario.toml").write_text(
        declared_scenario(
            car=car, beam=beam, start_m=start, profile_known=profile_known, name=label
        ),
        encoding="utf-8",
    )
    channels = "".join(
        f'[[channel]]\nname = "{ch}"\nmodel = "{col}"\nnoise_rms = {noise:g}\n\n'
        for ch, col, noise in CHANNELS
    )
    (folder / "dataset.toml").write_text(
        f'[dataset]\nname = "{label}"\nscenario = "scenario.toml"\n\n'
        + "\n".join(entries)
        + "\n"
        + channels,
        encoding="utf-8",
    )
    return Made(folder, effect, profile, passages)
