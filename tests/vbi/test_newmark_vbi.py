"""simulation.integrator = 'newmark' (vbi.newmark_vbi): seed 004's Newmark scheme on the
fused vertical VBI, against exponential_rk4, its order, and its stable range."""

from pathlib import Path

import numpy as np
import pytest

from vbi.config import ScenarioError
from vbi.scenario import load_scenario
from vbi.simulate import simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"
COLUMNS = (
    "contact_wheelset1_force_N",
    "vehicle_body_z_acceleration_mps2",
    "bridge_span1_midspan_displacement_m",
)


def _errors(data, ref) -> np.ndarray:
    """Largest difference over the run per column, relative to the reference's range."""
    out = []
    for c in COLUMNS:
        r = ref[c].to_numpy()
        out.append(np.max(np.abs(data[c].to_numpy() - r)) / np.max(np.abs(r - r[0])))
    return np.array(out)


# measured (2026-12-23), per column of COLUMNS (wheel force, body acceleration, girder
# deflection): the difference at 50 us, and the order between 100 and 50 us
MEASURED = {
    "railway_car_seed004": ([8.55e-3, 1.45e-5, 4.82e-7], [2.00, 2.00, 2.07]),
    # the wheel on the stiff rail: force and body orders still pre-asymptotic at 100 us
    "railway_car_seed004_track": ([1.95e-2, 1.38e-5, 3.55e-7], [1.90, 1.76, 2.00]),
}


@pytest.mark.parametrize(
    "example",
    ["railway_car_seed004", pytest.param("railway_car_seed004_track", marks=pytest.mark.slow)],
)
def test_newmark_matches_exponential_rk4_and_converges_at_second_order(example):
    # the 10-DOF car of seed 004 (Hertz wheels) on the bare girder and on the slab track,
    # 0.25 s at 300 km/h; reference: exponential_rk4 (order 4) at 25 us
    base = load_scenario(EXAMPLES / f"{example}.toml").replace(**{"simulation.duration_s": 0.25})
    ref = simulate(scenario=base.replace(**{"simulation.time_step_s": 2.5e-5})).data
    errors = {
        dt: _errors(
            simulate(
                scenario=base.replace(
                    **{"simulation.integrator": "newmark", "simulation.time_step_s": dt}
                )
            ).data,
            ref,
        )
        for dt in (1e-4, 5e-5)
    }
    order = np.log2(errors[1e-4] / errors[5e-5])
    measured, orders = MEASURED[example]
    # the same responses: within 3x the measured difference
    assert np.all(errors[5e-5] < 3.0 * np.array(measured))
    # average acceleration is second order (Newmark 1959; Chopra 2012 sec. 5.5): the girder's
    # deflection converges at 2; the measured orders reproduced to 0.15
    assert order[2] == pytest.approx(2.0, abs=0.2)
    np.testing.assert_allclose(order, orders, atol=0.15)


#: measured (2026-12-24) on railway_car_seed004, 0.25 s: Drake's runge_kutta3 at 25 us against
#: itself at 10 us (wheel force, body acceleration, girder deflection, as COLUMNS)
RK3_ERRORS = [2.70e-5, 4.63e-8, 2.95e-9]


@pytest.mark.slow
def test_newmark_matches_drakes_runge_kutta3_on_the_same_scenario():
    # ~15 s: issue 23, Newmark against a Drake integrator on the same scenario at a small
    # step. Drake's RK3 (fixed 25 us; 10 us: its error measured) on the fused Diagram, Newmark
    # at 50 us on the same model: their difference is Newmark's own (the MEASURED one above
    # against exponential_rk4: 8.55e-3, 1.45e-5, 4.82e-7), RK3's a thousand times smaller
    base = load_scenario(EXAMPLES / "railway_car_seed004.toml").replace(
        **{"simulation.duration_s": 0.25}
    )

    def run(integrator, dt):
        sc = base.replace(**{"simulation.integrator": integrator, "simulation.time_step_s": dt})
        return simulate(scenario=sc).data

    drake = run("runge_kutta3", 2.5e-5)
    newmark = _errors(run("newmark", 5e-5), drake)
    assert np.all(newmark < 3.0 * np.array(MEASURED["railway_car_seed004"][0])), newmark
    # and the package's exponential RK4 at 25 us is Drake's RK3 (measured 1.8e-6, 3.2e-9,
    # 2.1e-10 against RK3 at 10 us: RK3's error at 25 us dominates)
    exp = _errors(run("exponential_rk4", 2.5e-5), drake)
    assert np.all(exp < 3.0 * np.array(RK3_ERRORS)), exp


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"simulation.newmark_beta": 0.2}, r"simulation\.newmark_beta = 0\.2 is outside the "
         r"stable range: allowed >= \(gamma \+ 1/2\)\^2 / 4 = 0\.25"),
        ({"simulation.newmark_gamma": 0.4}, r"simulation\.newmark_gamma = 0\.4 is out of range"),
        ({"simulation.newmark_gamma": 0.6, "simulation.newmark_beta": 0.25},
         r"= 0\.3025 for simulation\.newmark_gamma = 0\.6"),
    ],
    ids=["beta", "gamma", "beta_of_gamma"],
)  # fmt: skip
def test_newmark_outside_its_stable_range_is_named(changes, match):
    base = load_scenario(EXAMPLES / "railway_car_seed004.toml")
    with pytest.raises(ScenarioError, match=match):
        base.replace(**{"simulation.integrator": "newmark", **changes})
