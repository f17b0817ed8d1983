"""The fused vehicle-contact-bridge system against the Diagram of the three separate systems.

:class:`~vbi.systems.vertical_vbi.VerticalVbi` evaluates the equations of
:class:`LinearVehicle`, :class:`WheelTrackContact` and :class:`ModalBridge` (vertical
interface) in one callback, in the same order of floating-point operations: derivatives and
outputs must equal those of the three-system Diagram (reference: the same model assembled
from the separate systems, :func:`vehicles.linear_kinds.composed_systems`).
"""

from pathlib import Path

import numpy as np
import pytest

from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario
from vbi.simulate import run
from vbi.systems.vertical_vbi import VerticalVbi
from vehicles.linear_kinds import composed_systems

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"

CASES = {
    # rubber-tyred bogie on three spans (24 modes), US level-5 irregularity
    "bogie_us5": {},
    # 10-DOF car on Hertz wheel-rail contact (nonlinear law), smooth track
    "railway_car_seed004": {},
    # the moving sprung mass with 100 modes
    "sprung_mass": {},
    # bogie with a bilateral linear tyre law: the contact pulls when lifted off
    "bogie_us5_tension": {"contact.no_tension": False},
}


def _pair(case: str):
    name = case.removesuffix("_tension")
    sc = load_scenario(EXAMPLES / f"{name}.toml").replace(**CASES[case])
    with composed_systems():
        old = build_coupled_model(sc)
    return old, build_coupled_model(sc)


def _permutation(model) -> np.ndarray:
    """Fused state [u, q, u', q'] from the three-system state [u, u', q, q']."""
    n, nm = model.vehicle_model.n_dofs, model.modal_model.n_modes
    return np.r_[0:n, 2 * n : 2 * n + nm, n : 2 * n, 2 * n + nm : 2 * n + 2 * nm]


def _random_states(old, rng, lift_off: bool):
    """Static equilibrium (three-system Diagram) plus random perturbations of the size of the
    static deflections; with ``lift_off`` the wheels are raised by 1.5 times their static
    contact deflection at random, so that some contacts leave the surface."""
    ctx = old.diagram.CreateDefaultContext()
    ctx.SetTime(0.4 * old.duration_s)
    from vbi.simulate import static_equilibrium

    static_equilibrium(old, ctx)
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    scale = np.maximum(np.abs(x0), 1e-4)
    states = [x0 + 0.3 * scale * rng.standard_normal(x0.size) for _ in range(4)]
    if lift_off:
        vm = old.vehicle_model
        d0 = old.contact.contact_deflections_port.Eval(old.contact.GetMyContextFromRoot(ctx))
        for x in states:
            lift = 1.5 * d0 * (rng.random(vm.n_contacts) < 0.6)
            # raise every DOF mapped to a lifted contact (the wheels: rows of T)
            x[: vm.n_dofs] += vm.contact_map.T @ lift
    return states


def _compare_at(old, new, states, t):
    perm = _permutation(new)
    c_old, c_new = old.diagram.CreateDefaultContext(), new.diagram.CreateDefaultContext()
    worst = 0.0
    diff, size = {}, {}
    for x in states:
        c_old.SetTime(t)
        c_new.SetTime(t)
        c_old.SetContinuousState(x)
        c_new.SetContinuousState(x[perm])
        d_old = old.diagram.EvalTimeDerivatives(c_old).CopyToVector()[perm]
        d_new = new.diagram.EvalTimeDerivatives(c_new).CopyToVector()
        worst = max(worst, np.max(np.abs(d_new - d_old)) / np.max(np.abs(d_old)))
        for key, item in old.logged.items():
            a = item.port.Eval(item.port.get_system().GetMyContextFromRoot(c_old))
            port = new.logged[key].port
            b = port.Eval(port.get_system().GetMyContextFromRoot(c_new))
            diff[key] = max(diff.get(key, 0.0), float(np.max(np.abs(a - b), initial=0.0)))
            size[key] = max(size.get(key, 0.0), float(np.max(np.abs(a), initial=0.0)))
    # each port's largest difference relative to its largest value (0 for a port that is 0)
    ports = {k: diff[k] / size[k] if size[k] > 0 else diff[k] for k in diff}
    return worst, ports


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("lift_off", [False, True], ids=["in_contact", "lift_off"])
def test_fused_derivative_equals_three_system_diagram(case, lift_off):
    old, new = _pair(case)
    assert isinstance(new.bridge, VerticalVbi) and new.vehicle is new.bridge
    assert list(new.logged) == list(old.logged)
    assert all(new.logged[k].columns == old.logged[k].columns for k in old.logged)
    states = _random_states(old, np.random.default_rng(7), lift_off)
    if lift_off:  # the perturbation does lift wheels off
        ctx = old.diagram.CreateDefaultContext()
        ctx.SetTime(0.4 * old.duration_s)
        lifted = 0
        for x in states:
            ctx.SetContinuousState(x)
            d = old.contact.contact_deflections_port.Eval(old.contact.GetMyContextFromRoot(ctx))
            lifted += int(np.sum(d < 0.0))
        assert lifted > 0
    worst, ports = _compare_at(old, new, states, 0.4 * old.duration_s)
    print(f"{case}: derivative {worst:.1e} relative, ports {max(ports.values()):.1e}")
    # the same operations in the same order: equal to the bit (derivative asserted to 1e-12
    # relative). The logged ports too with numpy's Haswell (and Zen) kernel; Prescott's sums
    # a matrix-vector product in another order: measured 3.3e-17 relative (sprung_mass's
    # bridge displacement, 2026-12-23), a fraction of one ulp; asserted to 1e-15 (4.5 eps)
    assert worst <= 1e-12
    assert max(ports.values()) <= 1e-15, ports


def test_batch_outputs_equal_the_ports():
    # VerticalVbi.output_values (all samples at once, used by exponential_rk4) against the
    # ports at the same times and states: the same equations, products summed in another
    # order (einsum), so equal to rounding
    _, new = _pair("bogie_us5")
    system = new.bridge
    rng = np.random.default_rng(3)
    ctx = new.diagram.CreateDefaultContext()
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    times = np.array([0.5, 1.7, 3.1])
    xs = np.array([x0 + 1e-3 * rng.standard_normal(x0.size) for _ in times])
    batch = system.output_values(times, xs, system.speed(system.GetMyContextFromRoot(ctx)))
    for i, (t, x) in enumerate(zip(times, xs, strict=True)):
        ctx.SetTime(t)
        ctx.SetContinuousState(x)
        sub = system.GetMyContextFromRoot(ctx)
        for j in range(system.num_output_ports()):
            port = system.get_output_port(j)
            want = port.Eval(sub)
            got = batch[port.get_name()][i]
            scale = max(np.max(np.abs(want), initial=0.0), 1e-30)
            assert np.max(np.abs(got - want), initial=0.0) <= 1e-12 * scale, port.get_name()


def test_unchanged_integrator_gives_the_same_run_bit_for_bit():
    # bogie_us5 keeps runge_kutta3: the fused Diagram reproduces every logged sample of the
    # three-system Diagram exactly (2 s of the run: the bogie on the first span, irregular
    # track)
    sc = load_scenario(EXAMPLES / "bogie_us5.toml").replace(**{"simulation.duration_s": 2.0})
    with composed_systems():
        old = run(build_coupled_model(sc))
    new = run(build_coupled_model(sc))
    assert list(new.data.columns) == list(old.data.columns)
    assert np.array_equal(new.data.to_numpy(), old.data.to_numpy())
    assert new.summary == old.summary


@pytest.mark.parametrize("spans", [[25.0], [25.0, 30.0]], ids=["one_span", "two_spans"])
def test_vertical_shapes_are_the_modal_models_own(spans):
    # VerticalShapes (shared by ModalBridge and VerticalVbi; a short path for one simply
    # supported span) against SineModeShapes.evaluate: phi and s' dphi/ds bit for bit, on the
    # span, at its ends and off it
    from bridges.modal_model import simply_supported_beam
    from vbi.systems.modal_bridge import VerticalShapes

    modal = simply_supported_beam(
        spans_m=spans,
        youngs_modulus_Pa=3.5e10,
        second_moment_m4=1.39,
        mass_per_length_kg_per_m=18358.0,
        n_modes=40,
    )
    shapes = VerticalShapes(modal)
    for s in (np.array([3.1, 12.5]), np.array([0.0, 25.0]), np.array([-1.0, 7.0, 26.0])):
        phi, conv = shapes(s, 17.3)
        want_phi, want_dphi = modal.vertical.evaluate(s)
        assert np.array_equal(phi, want_phi)
        assert np.array_equal(conv, want_dphi * 17.3)


def test_fused_derivative_on_a_tabulated_bridge(tmp_path):
    # a modal table (shapes sampled every 0.125 m, HermiteShapeTable in both routes), the
    # bogie on it: the same derivative bit for bit
    from bridges.modal_model import save_modal_table, simply_supported_beam

    beam = simply_supported_beam(
        spans_m=[25.0],
        youngs_modulus_Pa=3.5e10,
        second_moment_m4=1.3901,
        mass_per_length_kg_per_m=18358.0,
        n_modes=8,
        damping_ratio=0.02,
    )
    save_modal_table(beam, tmp_path / "beam8.npz", s_grid_m=np.linspace(0, 25, 201))
    sc = load_scenario(EXAMPLES / "bogie_us5.toml").replace(
        **{
            "bridge.kind": "modal_table",
            "bridge.table": str(tmp_path / "beam8.npz"),
            "bridge.n_modes": 8,
        }
    )
    with composed_systems():
        old = build_coupled_model(sc)
    new = build_coupled_model(sc)
    states = _random_states(old, np.random.default_rng(11), lift_off=False)
    worst, ports = _compare_at(old, new, states, 0.3 * old.duration_s)
    print(f"modal table: derivative {worst:.1e} relative, ports {max(ports.values()):.1e}")
    assert worst <= 1e-12
    assert max(ports.values()) <= 1e-15, ports  # as in test_fused_derivative_equals_...
