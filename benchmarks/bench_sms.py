"""Benchmark: the two-car suspended monorail train on the R = 100 m curve (issue 5, Performance).

``sms_curve_r100_normal_30kmh``: two normally loaded cars, IWTCM tyres, the curved line reduced
to 65 modes, RK3 at a fixed 2 ms, on the 200 m curved line. Prints

- the number of continuous states (per system),
- microseconds per derivative evaluation of the whole Diagram (``CalcTimeDerivatives`` with a
  new time and state each call, as in an integrator stage: no cached value reused),
- the per-system split: each system timed alone on its own context, its inputs fixed to the
  values they have in the Diagram (``CalcTimeDerivatives`` of the plant and of the bridge; the
  output ports of the stateless systems; inputs re-fixed each call so that no input-driven
  cache is reused), and the Diagram's remainder (framework: port evaluation, caching, copies);
  the car-body accelerometers are outside the derivative path (evaluated at the output
  samples only, 250 Hz) and printed apart,
- the tyre contact in Python: :meth:`TyreTrackContact.evaluate` and its two halves,
  ``kinematics`` (:class:`vbi.systems.tyre_kinematics.TyreKinematics`: plant state to contact
  geometry, of which the carriers' Drake poses and Jacobians, :mod:`vbi.systems.carriers`, are
  printed apart) and ``forces`` (:class:`vbi.systems.tyre_forces.TyreForces`: laws,
  irregularities, ``J^T F`` and deck loads),
- the real-time factor (wall / simulated time) of a run over ``--bridge`` (default
  ``seed003_curved_r100_10x20``: ten curved 20 m spans, R = 100 m, the issue's 200 m of line,
  65 modes) from the example's start (front tyres at the line's start) until the front tyres
  are 1 m before its end: 24 s at 30 km/h (``--duration`` overrides),
- ``--integrators`` (default RK3 and symplectic (semi-explicit) Euler, both at a fixed 2 ms):
  each run for ``--duration`` seconds, its real-time factor, derivative evaluations, and its
  error against a reference run (RK3 at 0.5 ms): the largest difference of the driving-tyre
  radial-force histories relative to their largest value, and the relative errors of the
  summary peaks of seed 003. Symplectic Euler needs one derivative per step against RK3's
  three; it is first order, and its error at 2 ms is printed beside RK3's.

The comparison with the same right-hand side assembled as one function and integrated by
``scipy.integrate.solve_ivp`` is ``benchmarks/bench_sms_scipy.py``.

Every timing is the minimum over ``--repeats`` repeats of ``--calls`` calls (the machine may be
shared: the minimum is the least disturbed).

Run: ``python benchmarks/bench_sms.py [--bridge NAME] [--duration S] [--calls 1000]
[--repeats 5] [--integrators runge_kutta3:2e-3,semi_explicit_euler:2e-3]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from pydrake.systems.framework import PortDataType

from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario
from vbi.simulate import run, simulate, static_equilibrium

EXAMPLES = Path(__file__).resolve().parents[1] / "vbi" / "examples"
NAME = "sms_curve_r100_normal_30kmh"


REPEATS = [5]


def per_call_us(fn, n_calls: int) -> float:
    """Microseconds per call of ``fn``: the minimum over ``REPEATS[0]`` runs of ``n_calls``."""
    fn()
    best = np.inf
    for _ in range(REPEATS[0]):
        t0 = time.perf_counter()
        for _ in range(n_calls):
            fn()
        best = min(best, time.perf_counter() - t0)
    return best / n_calls * 1e6


def standalone(system, sub):
    """A fresh context of ``system`` with the state, time and input values of ``sub``."""
    ctx = system.CreateDefaultContext()
    ctx.SetTime(sub.get_time())
    if sub.num_continuous_states():
        ctx.SetContinuousState(sub.get_continuous_state_vector().CopyToVector())
    for i in range(sub.num_numeric_parameter_groups()):
        ctx.get_mutable_numeric_parameter(i).SetFromVector(sub.get_numeric_parameter(i).get_value())
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        if not port.HasValue(sub):
            continue
        if port.get_data_type() == PortDataType.kVectorValued:
            port.FixValue(ctx, np.array(port.Eval(sub)))
        else:
            port.FixValue(ctx, port.EvalAbstract(sub))
    return ctx


def refix(system, ctx) -> None:
    """Fix each vector input anew to its value: invalidates the caches that depend on it."""
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        if port.HasValue(ctx) and port.get_data_type() == PortDataType.kVectorValued:
            port.FixValue(ctx, port.Eval(ctx))


def time_system(system, sub, n_calls: int) -> tuple[str, float]:
    """Microseconds of one evaluation of ``system`` alone: its derivatives if it has states,
    else all its output ports; the state (or time) nudged each call so nothing is cached."""
    ctx = standalone(system, sub)
    if ctx.num_continuous_states():
        x = ctx.get_continuous_state_vector().CopyToVector()
        deriv = system.AllocateTimeDerivatives()

        def calc():
            x[0] += 1e-15
            ctx.SetContinuousState(x)
            refix(system, ctx)  # input-driven caches (the bridge's shapes at the contacts)
            system.CalcTimeDerivatives(ctx, deriv)

        return "CalcTimeDerivatives", per_call_us(calc, n_calls)
    ports = [system.get_output_port(i) for i in range(system.num_output_ports())]
    clock = [ctx.get_time()]

    def calc_outputs():
        clock[0] += 1e-9
        ctx.SetTime(clock[0])
        refix(system, ctx)
        for p in ports:
            p.EvalAbstract(ctx)

    return f"all {len(ports)} output ports", per_call_us(calc_outputs, n_calls)


def benchmark_scenario(bridge: str, duration_s: float | None):
    """The example on ``bridge`` (65 modes), the whole train on the line for ``duration_s``
    (default: from the start until the front tyres are 1 m before the line's end)."""
    sc = load_scenario(EXAMPLES / f"{NAME}.toml").replace(**{"bridge.name": bridge})
    if duration_s is None:
        from bridges.library import get_bridge
        from vehicles.suspended_monorail_params import SMSParameters

        p = SMSParameters()
        length = get_bridge(bridge).alignment().total_length
        front = sc.vehicle.start_m + p.bogie_half_distance_m + p.guide_half_wheelbase_m
        duration_s = (length - 1.0 - front) / sc.vehicle.speed_mps
    return sc.replace(**{"simulation.duration_s": duration_s})


def bench(scenario, n_calls: int) -> None:
    duration_s = scenario.simulation.duration_s
    line_s = duration_s
    t0 = time.perf_counter()
    model = build_coupled_model(scenario)
    t_build = time.perf_counter() - t0
    diagram = model.diagram
    ctx = diagram.CreateDefaultContext()
    static_equilibrium(model, ctx)
    model.motion.start(ctx)
    t_mid = 0.5 * duration_s
    ctx.SetTime(t_mid)
    x = ctx.get_continuous_state_vector().CopyToVector()
    deriv = diagram.AllocateTimeDerivatives()
    clock = [t_mid]

    def whole():
        clock[0] += 1e-9
        x[0] += 1e-15
        ctx.SetTime(clock[0])
        ctx.SetContinuousState(x)
        diagram.CalcTimeDerivatives(ctx, deriv)

    us_whole = per_call_us(whole, n_calls)
    diagram.CalcTimeDerivatives(ctx, deriv)  # fill every cache at this state

    sc = scenario
    print(f"== {sc.name}: {sc.vehicle.parameters.get('n_cars', '?')} cars, "
          f"{sc.bridge.n_modes} bridge modes, tyre model {sc.contact.tyre_model}, "
          f"{sc.simulation.integrator} at {sc.simulation.time_step_s * 1e3:g} ms")  # fmt: skip
    print(f"  model build (CMS from cache or computed) {t_build:8.2f} s")
    print(f"  continuous states                        {x.size:8d}")
    for system in diagram.GetSystems():
        n = system.GetMyContextFromRoot(ctx).num_continuous_states()
        if n:
            print(f"    {system.get_name():36s} {n:8d}")
    print(f"  whole-Diagram derivative evaluation      {us_whole:8.1f} us")
    print("  per-system split (each alone, inputs fixed to their Diagram values):")
    in_path = {model.vehicle.get_name(), model.contact.get_name(), model.bridge.get_name()}
    total, aside = 0.0, []
    for system in diagram.GetSystems():
        if system.num_output_ports() == 0:  # log sinks: publish only
            continue
        sub = system.GetMyContextFromRoot(ctx)
        what, us = time_system(system, sub, n_calls)
        if system.get_name() in in_path:
            total += us
            print(f"    {system.get_name():28s} {what:22s} {us:8.1f} us")
        else:
            aside.append((system.get_name(), what, us))
    print(f"    {'sum of the parts':51s} {total:8.1f} us")
    print(f"    {'Diagram remainder (framework, repeated work)':51s} {us_whole - total:8.1f} us")
    for name, what, us in aside:
        print(f"  not in the derivative path (output samples only): {name} {what} {us:.1f} us")
    c = model.contact
    cctx = c.GetMyContextFromRoot(ctx)
    plant_state = np.array(c.plant_state_port.Eval(cctx))
    deck = np.array(c.deck_kinematics_port.Eval(cctx))
    spin = np.array(c.wheel_spin_port.Eval(cctx)) if c.wheel_spin_port.HasValue(cctx) else None
    v, s0 = cctx.get_numeric_parameter(0).get_value()
    kw = dict(time_s=t_mid, deck=deck, wheel_spin=spin, speed_mps=v, start_m=s0)
    us_eval = per_call_us(lambda: c.evaluate(plant_state, **kw), n_calls)
    kin = c.kinematics(plant_state, t_mid)
    us_kin = per_call_us(lambda: c.kinematics(plant_state, t_mid), n_calls)
    fkw = dict(deck=deck, wheel_spin=spin, time_s=t_mid, speed_mps=v, start_m=s0)
    us_forces = per_call_us(lambda: c.forces(kin, **fkw), n_calls)
    us_carriers = per_call_us(lambda: c.carriers.kinematics(plant_state), n_calls)
    print(
        f"  tyre contact in Python ({c.tyres.n} tyres): evaluate {us_eval:.1f} us = kinematics "
        f"{us_kin:.1f} (carriers {us_carriers:.1f}) + forces {us_forces:.1f} us"
    )

    calls = {"kinematics": 0, "forces": 0}

    def counting(name):
        original = getattr(c, name)

        def counted(*a, **k):
            calls[name] += 1
            return original(*a, **k)

        return counted

    for name in calls:
        setattr(c, name, counting(name))
    whole()
    print(
        f"  per whole-Diagram evaluation the contact computes kinematics {calls['kinematics']}x "
        f"and forces {calls['forces']}x"
    )
    for name in calls:
        delattr(c, name)

    result = run(model)
    st = result.stats
    rtf = st["real_time_factor"]
    print(
        f"  run of {duration_s:g} s: wall {st['wall_time_s']:.2f} s, real-time factor {rtf:.3g}, "
        f"{st['derivative_evaluations']} evaluations "
        f"({st['wall_time_s'] / st['derivative_evaluations'] * 1e6:.1f} us each, with logging)"
    )
    travel = line_s * sc.vehicle.speed_mps
    print(
        f"  {travel:.0f} m of travel on {sc.bridge.name} ({line_s:.1f} s at "
        f"{sc.vehicle.speed_kmh:g} km/h): wall {st['wall_time_s']:.1f} s (target: factor < 0.5)"
    )


PEAKS = (
    "driving_tyre_max_radial_force_N",
    "driving_tyre_min_radial_force_N",
    "guide_tyre_max_radial_force_N",
    "car_body_floor_max_abs_vertical_acceleration_mps2",
    "car_body_floor_max_abs_lateral_acceleration_mps2",
    "bogie_max_abs_vertical_acceleration_mps2",
    "bridge_midspan_max_abs_acceleration_lowpass_20Hz_mps2",
    "bridge_midspan_min_displacement_m",
)


def compare_integrators(scenario, cases: list[tuple[str, float]]) -> None:
    """Real-time factor and error against RK3 at 0.5 ms of each ``(integrator, step)``."""
    sc = scenario.replace(**{"simulation.output_rate_hz": 250.0})
    duration_s = sc.simulation.duration_s
    ref = simulate(scenario=sc, integrator="runge_kutta3", time_step_s=5e-4)
    fz = [c for c in ref.data.columns if "_drive_" in c and c.endswith("_Fz_N")]
    f_ref = ref.data[fz].to_numpy()
    print(f"== integrators, {duration_s:g} s, against RK3 at 0.5 ms "
          f"(real-time factor {ref.stats['real_time_factor']:.3g})")  # fmt: skip
    print(f"  {'integrator':22s} {'step':>7s} {'RTF':>7s} {'evals':>7s} {'tyre Fz':>9s}  "
          "largest peak error")  # fmt: skip
    for integrator, h in cases:
        r = simulate(scenario=sc, integrator=integrator, time_step_s=h)
        err = np.max(np.abs(r.data[fz].to_numpy() - f_ref)) / np.max(np.abs(f_ref))
        peak_err = {q: abs(r.summary[q] / ref.summary[q] - 1.0) for q in PEAKS}
        worst = max(peak_err, key=peak_err.get)
        st = r.stats
        print(
            f"  {integrator:22s} {h * 1e3:5.2g}ms {st['real_time_factor']:7.3f} "
            f"{st['derivative_evaluations']:7d} {err:9.2e}  {peak_err[worst]:.2e} ({worst})"
        )
        for q in PEAKS:
            print(f"      {q:55s} {r.summary[q]: .5g} (ref {ref.summary[q]: .5g}, "
                  f"{peak_err[q]:.1e})")  # fmt: skip


def _cases(text: str) -> list[tuple[str, float]]:
    out = []
    for item in text.split(","):
        name, _, step = item.partition(":")
        out.append((name.strip(), float(step or 2e-3)))
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument(
        "--duration",
        type=float,
        default=None,
        help="simulated seconds of the runs (default: the whole train over the line)",
    )
    ap.add_argument(
        "--bridge",
        default="seed003_curved_r100_10x20",
        help="library bridge (default: ten curved 20 m spans, the issue's 200 m of line)",
    )
    ap.add_argument("--calls", type=int, default=1000, help="evaluations per timing")
    ap.add_argument("--repeats", type=int, default=5, help="repeats per timing (minimum kept)")
    ap.add_argument(
        "--integrators",
        default="runge_kutta3:2e-3,semi_explicit_euler:2e-3",
        help="comma-separated integrator:step cases compared against RK3 at 0.5 ms ('' skips)",
    )
    args = ap.parse_args(argv)
    REPEATS[0] = max(1, args.repeats)
    scenario = benchmark_scenario(args.bridge, args.duration)
    bench(scenario, args.calls)
    if args.integrators:
        compare_integrators(scenario, _cases(args.integrators))


if __name__ == "__main__":
    main()
