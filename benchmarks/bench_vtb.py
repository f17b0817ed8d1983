"""Benchmark: seed 004's vehicle-track-bridge system by Newmark, exponential RK4 and Drake.

One scenario, several routes over the same fused model (a linear vehicle on the modal slab
track, :class:`~vbi.systems.vertical_vbi.VerticalVbi`):

- ``car`` (default): ``railway_car_seed004_track`` (one CRH3 car of Table 1, 300 km/h, the
  32 m girder with 24 m of track each side, 440 modes), 0.3 s from ``vehicle.start_m = 8``
  (the leading wheelset over the mid-span sensors at 16 m);
- ``train``: ``railway_train_seed004_track`` (four cars 25 m apart) with 60 m of track each
  side (issue 23's benchmark) and its modes to the same 4.3 kHz, 0.3 s from 40 m.

Routes: ``exponential_rk4`` at 0.1 ms (the examples' step: the baseline of the wall-time
ratios, run first in the same session), ``newmark`` (seed 004 sec. 3.2, average
acceleration) at 0.1 ms and at 24 us (the rail's accuracy step of the study,
studies/seed004_steps.py), ``exponential_rk4`` at 25 us, and Drake's ``runge_kutta3`` fixed at
25 us (explicit: the package's step check allows at most 30.7 us, the damped 3.7 kHz slab track
mode 408 leaving RK3's stability region beyond it) and
``radau3`` fixed at 0.1 ms. The reference is ``exponential_rk4`` at 5 us (its error against
2.5 us measured and printed). All routes log at 2 kHz, so their samples coincide.

The ``train`` case runs, beside the baseline, each integrator at the step its time-step
study on the train recommends (issue 23 item 7, ``studies/seed004_steps_train.toml``): the
largest of Table 3's steps that keeps every component within 20 % in both of seed 004's
deviations at 300 km/h on the smooth rail (:data:`TRAIN_STEPS`, measured; ``--study DIR``
reads them from a finished study folder instead; ``radau3``'s from its four steps, 1/20 to
1/200 m, the only ones the study runs for it); the baseline is ``exponential_rk4`` at 0.12
ms, the reference ``exponential_rk4`` at 6 us (checked against 3 us), all logged every 0.48
ms (:data:`TRAIN_PERIOD_S`).

Each row: states, microseconds per derivative (Drake: the fused Diagram's
``CalcTimeDerivatives`` at a new time each call; the exponential and Newmark routes: wall time
per step and per contact-law evaluation), wall time, real-time factor, wall-time ratio to the
baseline, and the largest error against the reference relative to its range (wheel force) or
peak (rail and girder mid-span accelerations, car-body acceleration).

Run: ``python benchmarks/bench_vtb.py [car] [train] [--quick] [--study DIR]`` (``--quick``:
0.1 s and no ``radau3``).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

# this checkout's package first (not an installed copy)
sys.path[:0] = [str(Path(__file__).resolve().parents[1])]
from vbi.diagram import build_coupled_model  # noqa: E402
from vbi.scenario import load_scenario  # noqa: E402
from vbi.simulate import simulate, static_equilibrium  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "vbi" / "examples"
#: label -> logged column (a train's are prefixed by car: the leading car's, ``car1_``)
COLUMNS = {
    "F wheel": "contact_{car}wheelset1_force_N",
    "a rail": "bridge_rail_span1_midspan_acceleration_mps2",
    "a girder": "bridge_span1_midspan_acceleration_mps2",
    "a body": "vehicle_{car}body_z_acceleration_mps2",
}
ROUTES = (  # (integrator, step [s])
    ("exponential_rk4", 1e-4),
    ("newmark", 1e-4),
    ("newmark", 2.4e-5),
    ("exponential_rk4", 2.5e-5),
    ("runge_kutta3", 2.5e-5),
    ("radau3", 1e-4),
)
#: integrator -> the step [s] the train's study recommends (see the module docstring):
#: measured with studies/seed004_steps_train.toml (Newmark limited by the rail's accuracy,
#: RK3 by its stability check, the exponential RK4 by the rail's stability deviation and its
#: contact check (at most 3.6e-4 s), radau3 by the rail's and the wheelset's accuracy: 20.5 and
#: 23.5 % at 6e-4 s)
TRAIN_STEPS = {
    "newmark": 1.2e-4,
    "exponential_rk4": 2.4e-4,
    "runge_kutta3": 2.4e-5,
    "radau3": 2.4e-4,
}
#: the train's output period [s]: a whole number of every train route's steps (Table 3's
#: 2.4e-4, 1.2e-4, 2.4e-5 s and the 6 and 3 us references), so that no step is shortened
TRAIN_PERIOD_S = 4.8e-4
REFERENCE = ("exponential_rk4", 5e-6)
CHECK = ("exponential_rk4", 2.5e-6)


def scenario(case: str, duration: float):
    """The benchmark's scenario (see the module docstring)."""
    common = {
        "simulation.duration_s": duration,
        "simulation.output_rate_hz": 2000.0,
        "simulation.fixed_step": True,
        "vehicle.start_m": 8.0,
    }
    if case == "car":
        return load_scenario(EXAMPLES / "railway_car_seed004_track.toml").replace(**common)
    # 60 m each side: 60.25 m makes (2 x 60.25 + 32) / 0.625 = 244 whole bays; modes to
    # ~4.3 kHz as the examples (440 on 80 m; 1250 on 230 m): ~840 on 152.5 m. The 93.75 m
    # train fits on the rail with its front at 40 m (the last wheelset at -53.75 m, 6.5 m
    # from the rail's end), cars 2 and 3 on the girder
    sc = load_scenario(EXAMPLES / "railway_train_seed004_track.toml")
    common["vehicle.start_m"] = 40.0
    common["simulation.output_rate_hz"] = 1.0 / TRAIN_PERIOD_S
    return sc.replace(**common, **{"track.slab": {"embankment_m": 60.25, "n_modes": 840}})


def recommended_steps(study_dir: str | None) -> dict[str, float]:
    """Integrator -> the largest computed step [s] within 20 % for every component and both
    deviations (smooth rail, 300 km/h) of a finished train study; :data:`TRAIN_STEPS`
    without one."""
    if study_dir is None:
        return dict(TRAIN_STEPS)
    from studies.seed004_steps import integrator_table, limits_table, step_table

    table = integrator_table(limits_table(step_table(study_dir)))
    out = {}
    for integ in TRAIN_STEPS:
        cols = [c for c in table.columns if c.startswith(f"{integ} ")]
        if cols:
            out[integ] = float(table[cols].min().min())
    return out


def routes(case: str, study_dir: str | None) -> list[tuple[str, float]]:
    """(integrator, step [s]) of the case: :data:`ROUTES` for the car; for the train the
    baseline and each integrator at its recommended step."""
    if case == "car":
        return list(ROUTES)
    steps = recommended_steps(study_dir)
    base = ("exponential_rk4", 1.2e-4)  # the car's baseline step shortened to divide the period
    return [base, *((k, h) for k, h in steps.items() if h > 0.0)]


def drake_us(sc, n_calls: int = 200) -> float:
    """Microseconds per derivative of the fused Diagram (a new time each call)."""
    model = build_coupled_model(sc)
    ctx = model.diagram.CreateDefaultContext()
    static_equilibrium(model, ctx)
    deriv = model.diagram.AllocateTimeDerivatives()
    t0 = ctx.get_time()
    start = time.perf_counter()
    for i in range(n_calls):
        ctx.SetTime(t0 + 1e-6 * (i + 1))
        model.diagram.CalcTimeDerivatives(ctx, deriv)
    return (time.perf_counter() - start) / n_calls * 1e6


def errors(data, ref) -> dict[str, float]:
    """Largest error against the reference at the common samples: of the range (force) or of
    the peak (accelerations)."""
    out = {}
    n = min(len(data), len(ref))
    car = "car1_" if "contact_car1_wheelset1_force_N" in ref.columns else ""
    for label, col in COLUMNS.items():
        col = col.format(car=car)
        got, want = data[col].to_numpy()[:n], ref[col].to_numpy()[:n]
        scale = np.ptp(want) if label.startswith("F") else np.max(np.abs(want))
        out[label] = float(np.max(np.abs(got - want)) / scale)
    return out


def run(sc, integrator: str, step: float):
    return simulate(
        scenario=sc.replace(**{"simulation.integrator": integrator, "simulation.time_step_s": step})
    )


def bench_case(case: str, quick: bool, study_dir: str | None = None) -> None:
    duration = 0.1 if quick else 0.3
    sc = scenario(case, duration)
    t0 = time.perf_counter()
    reference, check_route = (REFERENCE, CHECK) if case == "car" else (
        ("exponential_rk4", 6e-6), ("exponential_rk4", 3e-6))  # fmt: skip
    ref = run(sc, *reference).data
    t_ref = time.perf_counter() - t0
    check = errors(run(sc, *check_route).data, ref) if not quick else {}
    n_states = build_coupled_model(sc).diagram.CreateDefaultContext().num_continuous_states()
    print(f"== {case}: {n_states} states, {duration:g} s at 300 km/h, {os.cpu_count()} cores")
    print(f"   reference {reference[0]} at {reference[1] * 1e6:g} us ({t_ref:.1f} s)", end="")
    if check:
        pairs = ", ".join(f"{k} {v:.1e}" for k, v in check.items())
        print(f", its error against {check_route[1] * 1e6:g} us: {pairs}")
    else:
        print()
    print(
        f"   {'integrator':16s} {'step':>7s} {'us/step':>9s} {'us/deriv':>9s} {'wall s':>8s} "
        f"{'RTF':>7s} {'/base':>6s} " + " ".join(f"{k:>9s}" for k in COLUMNS)
    )
    base = None
    us_drake = None
    for integrator, step in routes(case, study_dir):
        if quick and integrator == "radau3":
            continue
        res = run(sc, integrator, step)
        wall = res.stats["wall_time_s"]
        steps = res.stats["steps"]
        evals = res.stats["derivative_evaluations"]
        if integrator in ("exponential_rk4", "newmark"):
            per_deriv = wall / max(evals, 1) * 1e6  # per stage / contact-law evaluation
        else:
            us_drake = us_drake or drake_us(sc)
            per_deriv = us_drake
        base = base or wall
        err = errors(res.data, ref)
        print(
            # the step taken: the exponential and Newmark routes shorten it to divide the
            # 0.5 ms output period (0.12 ms -> 0.1 ms)
            f"   {integrator:16s} {duration / steps * 1e6:5.1f}us {wall / steps * 1e6:9.1f} "
            f"{per_deriv:9.1f} {wall:8.2f} {wall / duration:7.2f} {wall / base:6.2f} "
            + " ".join(f"{v:9.1e}" for v in err.values())
        )


def main(argv: list[str]) -> None:
    quick = "--quick" in argv
    study_dir = argv[argv.index("--study") + 1] if "--study" in argv else None
    cases = [a for a in argv if not a.startswith("--") and a != study_dir] or ["car"]
    load = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f}")
    for case in cases:
        bench_case(case, quick, study_dir)


if __name__ == "__main__":
    main(sys.argv[1:])
