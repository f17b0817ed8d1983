"""The 10-DOF car of seed 004 on the slab track (track.kind = 'slab_on_elastic_layers'):
static equilibrium, rail-mode convergence, bad input."""

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from bridges.slab_track import slab_track_modes
from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario, track_parameters
from vbi.simulate import simulate, static_equilibrium
from vehicles.linear_models import RailwayCarParameters

EXAMPLE = (
    Path(__file__).resolve().parents[2] / "vbi" / "examples" / "railway_car_seed004_track.toml"
)


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(EXAMPLE)


def _static_wheel_forces(sc):
    """The coupled model of ``sc``, its contact system's context and the wheel loads [N] in
    static equilibrium."""
    model = build_coupled_model(sc)
    ctx = model.diagram.CreateDefaultContext()
    static_equilibrium(model, ctx)
    sub = model.contact.GetMyContextFromRoot(ctx)
    return model, sub, model.contact.wheel_forces_port.Eval(sub)


def _share(body_mass_kg=None):
    """A wheel's share of seed 004's symmetric car [N]: (m_body / 4 + m_bogie / 2 + m_w) g."""
    p = RailwayCarParameters()
    body = p.body_mass_kg if body_mass_kg is None else body_mass_kg
    return 9.81 * (body / 4 + p.bogie_mass_kg / 2 + p.wheelset_mass_kg)


def test_car_on_the_track_carries_its_axle_load_shares(scenario):
    sc = scenario.replace(**{"vehicle.start_m": 25.0})  # the car on the bridge
    model, sub, forces = _static_wheel_forces(sc)
    # symmetric car (L1 = L2), statically determinate on its two bogies and four wheelsets:
    # each wheel carries (m_body / 4 + m_bogie / 2 + m_w) g whatever the track's stiffness
    share = _share()
    # measured 2.8e-13 (Zen, Haswell), 2.2e-13 (Prescott): the Newton solve's round-off; 3.6x
    np.testing.assert_allclose(forces, share, rtol=1e-12)
    # the rail under the wheels: the modal static deflection against the full FE track under
    # the four loads (400 of its 1136 modes kept)
    deck = model.contact.deck_kinematics_port.Eval(sub)[:4]
    b = sc.bridge
    modes = slab_track_modes(
        track_parameters(sc.track),
        spans_m=b.spans_m,
        girder_flexural_rigidity_Nm2=b.youngs_modulus_Pa * b.second_moment_m4,
        girder_mass_per_length_kg_per_m=b.mass_per_length_kg_per_m,
    )
    track = modes.track
    s = 25.0 - _offsets()
    f = sum(track.load_vector(si, -share) for si in s)
    u = spla.spsolve(track.stiffness.tocsc(), f)
    w_full = _rail_at(track, u, s)
    # measured 8.6e-4 relative at 440 of 1232 modes (the truncated modes' static tail, cf.
    # tests/bridges); 3x
    np.testing.assert_allclose(deck, w_full, rtol=2.6e-3)


def test_train_on_the_track_carries_each_cars_axle_load_shares(scenario):
    # two cars of seed 004, the second 5 t heavier in the body, front axles 25 m apart, on the
    # bridge and the embankment behind it
    sc = scenario.replace(
        **{
            "track.slab": {"embankment_m": 49.0, "n_modes": 300},
            "vehicle.parameters": {"cars": [{}, {"front_m": 25.0, "body_mass_kg": 24800.0}]},
            "vehicle.start_m": 20.0,
        }
    )
    forces = _static_wheel_forces(sc)[2]
    share = _share(np.array([RailwayCarParameters().body_mass_kg, 24800.0]))
    # each car statically determinate on its own wheelsets, whatever the track: measured
    # 2.4e-14 (Zen, Haswell), 3.7e-14 (Prescott); 3x
    np.testing.assert_allclose(forces, np.repeat(share, 4), rtol=1.1e-13)


TRAIN = EXAMPLE.with_name("railway_train_seed004_track.toml")


def test_four_car_train_example_carries_each_axle_load_share(scenario):
    # seed 004 sec. 3.3: the example's four CRH3 cars of Table 1, 25 m front axle to front
    # axle (estimate, see the example), on the car example's girder and track (the same
    # system: only the track's length and mode count differ), here on 49 m of embankment each
    # side (the mesh of the two-car test above) with the front at 60 m: cars 1-2 partly on
    # the girder, cars 3-4 on the embankment
    train = load_scenario(TRAIN)
    assert train.bridge == scenario.bridge
    assert track_parameters(train.track).fastener_spacing_m == pytest.approx(0.625)
    sc = train.replace(
        **{
            "track.slab": {"embankment_m": 49.0, "n_modes": 300},
            "vehicle.start_m": 60.0,
            "simulation.duration_s": 0.1,
        }
    )
    forces = _static_wheel_forces(sc)[2]
    # each car statically determinate on its own four wheelsets (L1 = L2): every wheel carries
    # (m_body / 4 + m_bogie / 2 + m_w) g = 66 217.5 N, on the girder or the embankment alike;
    # measured 3.7e-12 relative (Zen, Haswell), 2.1e-12 (Prescott), 4.0e-12 (under pytest, BLAS
    # threaded): the Newton solve's round-off on 16 contacts; 3x
    share = _share()
    assert forces.shape == (16,)
    np.testing.assert_allclose(forces, share, rtol=1.2e-11)


def _offsets() -> np.ndarray:
    """Contact distances behind the front wheelset [m] (seed 004 Table 1 geometry)."""
    p = RailwayCarParameters()
    lt, ll = p.half_axle_base_m, p.half_bogie_distance_m
    return np.array([0.0, 2 * lt, 2 * ll, 2 * ll + 2 * lt])


def _rail_at(track, u: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Rail deflection [m] at ``s`` of the FE solution ``u`` (its Hermite interpolation)."""
    return track.tabulate(u[:, None], "rail").evaluate(s)[0][:, 0]


@pytest.mark.slow
def test_wheel_rail_force_and_rail_acceleration_converge_in_the_track_modes(scenario):
    # ~40 s: three runs of the example (0.65 s at 300 km/h, exponential RK4 at 0.1 ms) with
    # 220, 440 and 880 of the mesh's 1232 modes
    runs = {}
    for n in (220, 440, 880):
        sc = scenario.replace(**{"track.slab": {"embankment_m": 24.0, "n_modes": n}})
        d = simulate(scenario=sc).data
        runs[n] = (
            d["contact_wheelset1_force_N"].to_numpy(),
            d["bridge_rail_span1_midspan_acceleration_mps2"].to_numpy(),
        )
    # largest difference over the run between N and 2N modes; order log2(e(200) / e(400))
    orders = []
    for k in range(2):
        e1 = np.max(np.abs(runs[220][k] - runs[440][k]))
        e2 = np.max(np.abs(runs[440][k] - runs[880][k]))
        orders.append(np.log2(e1 / e2))
    # measured (2026-12-23): force 887 N then 163 N (0.25 % of the 66.2 kN wheel load), order
    # 2.45, near the N^-3 of the static tail under the wheel (tests/bridges/test_slab_track);
    # rail acceleration at mid-span 15.1 then 6.3 m/s^2, order 1.26: the wheel passing over
    # the sensor gives a ~ v^2 w'', whose tail sums k^2 / (EI k^4), N^-1
    assert orders[0] == pytest.approx(2.45, abs=0.6)
    assert orders[1] == pytest.approx(1.26, abs=0.45)
    assert np.max(np.abs(runs[440][0] - runs[880][0])) < 525.0


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"track.slab": {"embankment_m": 60.0}}, r"track\.slab\.fastener_spacing_m = 0\.625 does "
         r"not divide the rail: .*embankment_m = 59\.9375, 60\.25\)"),
        ({"track.slab": {"embankment_m": 600.25}}, r"track\.slab\.embankment_m = 600\.25 .* "
         r"longer than the mesh allows"),
        ({"track.slab": {"n_modes": 5000}}, r"track\.slab\.n_modes = 5000 is out of range"),
        ({"track.slab": {"fastener_stiffness_N_per_m": -1.0}},
         r"track\.slab\.fastener_stiffness_N_per_m = -1\.0 is out of range"),
        ({"track.slab": {"pad_stiffness": 1.0}}, r"track\.slab\.pad_stiffness: unknown key"),
        ({"vehicle.start_m": -1.0}, r"vehicle\.start_m = -1\.0: the contacts reach back to "
         r"s = -19\.75 m, closer than 5 m to the rail's start at -24 m"),
        ({"simulation.duration_s": 1.0}, r"within 5 m of the rail's end at 56 m"),
        ({"bridge.kind": "span_line"}, r"does not take bridge\.kind = 'span_line'"),
        ({"track.load_spread_m": 0.6}, r"does not take track\.load_spread_m = 0\.6"),
        ({"track.kind": "none"}, r"\[track\.slab\] applies to track\.kind"),
        ({"bridge.n_modes": 40}, r"does not take bridge\.n_modes = 40 \(the coupled modes are "
         r"track\.slab\.n_modes\)"),
    ],
    ids=["bays", "too_long", "modes", "negative", "unknown", "start", "end", "bridge", "spread",
         "no_kind", "bridge_modes"],
)  # fmt: skip
def test_bad_track_input_is_named_before_anything_is_built(scenario, changes, match):
    with pytest.raises(ScenarioError, match=match):
        scenario.replace(**changes)
