"""The exponential integrator's explicit contact springs (issue 23): ``vbi.validation`` refuses
an ``exponential_rk4`` step beyond RK4's stability bound for the wheel on its contact spring
(vbi.contact.explicit_stability), before any build; on seed 004's four-car train on the slab
track the bound lies below the step where the run diverges."""

import math
from pathlib import Path

import numpy as np
import pytest

from vbi.config import ScenarioError
from vbi.scenario import load_scenario
from vbi.validation import check_runnable
from vehicles.linear_models import RailwayCarParameters

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"
G_MPS2 = 9.81
#: RK4 on an undamped oscillator: |R(i y)|^2 = 1 - y^6 / 72 + y^8 / 576 <= 1 for y^2 <= 8
RK4_BOUND = 2.0 * math.sqrt(2.0)


def _car(**changes):
    """Seed 004's 10-DOF car on its 32 m girder with one mode (modal mass m L / 2 at
    mid-span, which the wheels pass), logged at 100 Hz."""
    sc = load_scenario(EXAMPLES / "railway_car_seed004.toml")
    return sc.replace(**{"bridge.n_modes": 1, "simulation.output_rate_hz": 100.0, **changes})


def _limit(k_n_per_m: float) -> float:
    """The largest stable step [s]: the wheelset (m_w) on the contact spring k against the
    girder's first-mode modal mass m L / 2 at mid-span (phi = sin(pi s / L) = 1)."""
    p = RailwayCarParameters()
    m_r = 22250.0 * 32.0 / 2.0  # railway_car_seed004.toml: m = 22 250 kg/m, L = 32 m
    omega = math.sqrt(k_n_per_m * (1.0 / p.wheelset_mass_kg + 1.0 / m_r))
    return RK4_BOUND / omega


def _hertz_stiffness() -> float:
    """Seed 004 eq 1 linearized at the static wheel load: k = 3/2 P^(1/3) / G (G = C^(-2/3)),
    P the axle-load share (m_body / 4 + m_bogie / 2 + m_wheelset) g = 66 217.5 N, G = 4.57e-8
    R^-0.149 (Zhai 2020 eq 2.43)."""
    p = RailwayCarParameters()
    load = (p.body_mass_kg / 4 + p.bogie_mass_kg / 2 + p.wheelset_mass_kg) * G_MPS2
    g = 4.57e-8 * p.wheel_radius_m**-0.149
    return 1.5 * load ** (1 / 3) / g


@pytest.mark.parametrize(
    "law, k",
    [("hertz", _hertz_stiffness()), ("linear", 3.0e9)],  # h* = 2.61e-3 s and 1.63e-3 s
    ids=["hertz", "linear"],
)
def test_exponential_rk4_step_beyond_the_contact_bound_is_refused(law, k):
    changes = {} if law == "hertz" else {"contact.law": "linear", "contact.stiffness_N_per_m": k}
    h = _limit(k)
    # 1e-3 either side of the closed form (the check bisects to 1e-18 s; the path's sampling
    # at 0.02 m puts the mid-span's sin^2 within 4e-7 of 1)
    plan = check_runnable(_car(**changes, **{"simulation.time_step_s": h * (1 - 1e-3)}))
    assert plan.time_step_s == pytest.approx(h * (1 - 1e-3), rel=1e-12)
    with pytest.raises(ScenarioError) as err:
        check_runnable(_car(**changes, **{"simulation.time_step_s": h * (1 + 1e-3)}))
    msg = str(err.value)
    assert "simulation.time_step_s" in msg and "exponential_rk4" in msg
    assert "'wheelset1'" in msg
    # the largest stable step it names is the closed form's
    named = float(msg.split("Take simulation.time_step_s <= ")[1].split(" s")[0])
    assert named == pytest.approx(h, rel=2e-3)
    # Newmark iterates the contact forces within the step: no such limit
    check_runnable(_car(**changes, **{"simulation.time_step_s": h * 1.5,
                                      "simulation.integrator": "newmark"}))  # fmt: skip


TRAIN_STUDY_SET = {
    "simulation.duration_s": 0.3,
    "simulation.fixed_step": True,
    "vehicle.start_m": 40.0,
    "irregularity.kind": "none",
    "track.slab": {"embankment_m": 60.25, "n_modes": 840},
}


def _train(h: float):
    sc = load_scenario(EXAMPLES / "railway_train_seed004_track.toml")
    return sc.replace(**TRAIN_STUDY_SET, **{"simulation.time_step_s": h,
                                            "simulation.output_rate_hz": 1.0 / h})  # fmt: skip


def _wheel_peak(result) -> float:
    """The leading wheelset's largest acceleration [m/s^2] over the last third of the run
    (after the start's transient: a stable run settles, an unstable one grows)."""
    a = result.data["vehicle_car1_wheelset1_z_acceleration_mps2"].to_numpy()
    return float(np.max(np.abs(a[-len(a) // 3 :])))


@pytest.mark.slow
def test_train_runs_at_the_contact_bound_and_diverges_beyond_it(monkeypatch):
    # ~10 s: seed 004's four-car train on the slab track (studies/seed004_steps_train.toml's
    # set, smooth rail, 300 km/h), the exponential RK4 at the bound the check names, at
    # Table 3's 2.4e-4 s (1/50 m) and, the check bypassed, at 6e-4 s (1/20 m)
    import vbi.validation
    from vbi.simulate import simulate

    with pytest.raises(ScenarioError) as err:
        check_runnable(_train(6e-4))
    msg = str(err.value)
    # the rail's modal mass under a wheel: 19.6 kg (840 modes over 152.5 m of rail), the
    # wheelset 1000 kg, the Hertz tangent 1.18e9 N/m: 1249 Hz, h* = 2 sqrt 2 / omega
    bound = float(msg.split("Take simulation.time_step_s <= ")[1].split(" s")[0])
    assert 2.4e-4 < bound < 6e-4, bound  # measured 3.60e-4 s
    check_runnable(_train(bound))
    base = _wheel_peak(simulate(scenario=_train(2.4e-4)))
    at_bound = _wheel_peak(simulate(scenario=_train(bound)))
    # measured 0.304 m/s^2 (2.4e-4 s) and 0.300 (3.6e-4 s): 1.3 %; 10 %
    assert abs(at_bound / base - 1.0) < 0.1, (at_bound, base)
    # the check is conservative: measured stable to 4.2e-4 s (0.304 m/s^2), 55 m/s^2 of the
    # wheelset in the first third at 4.6e-4 s; at 6e-4 s the run diverges: 392 m/s^2, the
    # wheels leave the rail (F min 0)
    monkeypatch.setattr(vbi.validation, "_check_contact_stability", lambda *a, **k: None)
    beyond = _wheel_peak(simulate(scenario=_train(6e-4)))
    assert beyond > 100.0 * base, (beyond, base)  # measured 1290 x
