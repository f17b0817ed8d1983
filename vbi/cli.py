"""The ``vbi`` command line.

``vbi run [SCENARIO.toml] --out DIR`` runs a scenario (the bundled default without one) and
writes the time series, ``summary.json`` and figures. ``vbi --help`` lists every subcommand.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from studies.sweep_cli import add_study_parser

EXAMPLES_DIR = Path(__file__).parent / "examples"
DEFAULT_SCENARIO = EXAMPLES_DIR / "sprung_mass.toml"


def _resolve_scenario(name: str | None) -> Path:
    if name is None:
        return DEFAULT_SCENARIO
    p = Path(name)
    if p.exists():
        return p
    bundled = EXAMPLES_DIR / (name if name.endswith(".toml") else f"{name}.toml")
    if bundled.exists():
        return bundled
    return p  # _read_scenario reports the missing file


def _read_scenario(name: str | None):
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    """The scenario file and its :class:`Scenario`; every problem of the file itself (missing,
    a folder, unreadable, not UTF-8) is a :class:`ScenarioError` naming the file (and line),
    from :func:`vbi.scenario.load_scenario`."""
    from vbi.config import ScenarioError
    from vbi.scenario import load_scenario

    path = _resolve_scenario(name)
    if not path.exists() and not path.is_dir():
        raise ScenarioError(
            f"scenario file {str(path)!r} does not exist, and no bundled example has that "
            "name (`vbi examples` lists them)"
        )
    return path, load_scenario(path)


def _cmd_run(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from vbi.config import ScenarioError
    from vbi.overrides import apply_overrides, parse_overrides
    from vbi.run_folder import RunFolder
    from vbi.validation import check_runnable

    path, scenario = _read_scenario(args.scenario)
    overrides = parse_overrides(args.set or [])
    scenario = apply_overrides(scenario, overrides)
    plan = check_runnable(scenario)  # the whole validation pass, before the folder and model
    if not args.quiet:
        for note in plan.notes:
            print(f"vbi: note: {note}", file=sys.stderr)
    if args.progress_every is not None and not args.progress_every >= 0:
        raise ScenarioError(f"--progress-every {args.progress_every}: must be >= 0 seconds")
    if args.format == "parquet":
        import importlib.util

        if importlib.util.find_spec("pyarrow") is None:
            raise ScenarioError("--format parquet needs pyarrow (pip install pyarrow); or use csv")
    out = Path(args.out) if args.out else Path("vbi_out") / scenario.name
    folder = RunFolder(out, overwrite=args.overwrite)
    folder.open()  # writable and not in the way: checked before any computation
    try:
        files, result = _run_into(folder.path, plan, overrides, args, path)
        names = {k: Path(p).relative_to(folder.path) for k, p in files.items()}
        final = folder.commit()
    except BaseException:
        folder.discard()
        if folder.final.exists():
            print(f"vbi: {out} left as it was (the previous run)", file=sys.stderr)
        raise
    named = {k: v for k, v in result.summary.items() if ":" not in k}
    for k, v in named.items():
        print(f"  {k:45s} {v: .6g}")
    for warning in result.warnings:  # also with --quiet: the run's numbers are suspect
        print(f"vbi: warning: {warning}", file=sys.stderr)
    st = result.stats
    print(
        f"  simulated {st['simulated_time_s']:.3g} s in {st['wall_time_s']:.3g} s wall "
        f"(real-time factor {st['real_time_factor']:.3g}), {st['steps']} steps, "
        f"{st['derivative_evaluations']} derivative evaluations"
    )
    for k, name in names.items():
        print(f"  wrote {k}: {final / name}")
    return 0


def _run_into(tmp: Path, plan, overrides: dict, args: argparse.Namespace, path: Path):
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    """Simulate the checked ``plan`` (:func:`vbi.validation.check_runnable`) and write every
    file of the run into ``tmp``; (files, result)."""
    from vbi.diagram import build_coupled_model
    from vbi.plots import plot_acceleration_psd, plot_paper_panels, plot_time_histories
    from vbi.progress import ProgressReporter
    from vbi.simulate import run

    scenario = plan.scenario
    if not args.quiet:
        print(f"vbi: running {scenario.name} ({path})")
    model = build_coupled_model(plan)  # from the plan: nothing derived or checked again
    reporter = (
        None if args.quiet else ProgressReporter(model.duration_s, interval_s=args.progress_every)
    )
    try:
        result = run(model, progress=reporter)
    finally:
        if reporter is not None:
            reporter.close()
    figures: dict[str, Path] = {}
    if not args.no_figures:
        figures["time_histories"] = plot_time_histories(result, tmp / "time_histories.png")
        psd = plot_acceleration_psd(result, tmp / "acceleration_psd.png")
        if psd:
            figures["acceleration_psd"] = psd
        panels = plot_paper_panels(result, tmp / "paper_panels.png")
        if panels:
            figures["paper_panels"] = panels
    files = result.save(tmp, fmt=args.format, overrides=overrides, extra_files=figures)
    return files, result


def _cmd_validate(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from vbi.validation import check_runnable

    path, scenario = _read_scenario(args.scenario)
    plan = check_runnable(scenario)  # the same pass as `vbi run`
    print(f"vbi: {scenario.name}: valid ({path})")
    for line in plan.lines():
        print(f"  {line}")
    return 0


def _cmd_examples(args: argparse.Namespace) -> int:
    import tomllib

    for p in sorted(EXAMPLES_DIR.glob("*.toml")):
        with p.open("rb") as fh:
            desc = tomllib.load(fh).get("description", "").split("\n")[0]
        print(f"{p.stem:28s} {desc}")
    return 0


def key_tables() -> dict[str, type]:
    """Every table ``vbi keys`` lists, by its heading, with its checked dataclass.

    The scenario's tables (``vbi.scenario.TABLES``), ``[vehicle.parameters]`` once per
    registered kind and ``[track.slab]``; ``vbi keys`` and the documentation's key reference
    (``docs/gen_keys.py``) both read this one list.
    """
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from bridges.slab_track import SlabTrackParameters
    from vbi import kinds
    from vbi.scenario import TABLES

    tables = dict(TABLES)
    for name in kinds.kind_names():
        tables[f"vehicle.parameters  (kind = {name!r})"] = kinds.get_kind(name).parameters
    tables["track.slab  (track.kind = 'slab_on_elastic_layers')"] = SlabTrackParameters
    return tables


def _cmd_keys(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from vbi import kinds
    from vbi.config import table_doc

    print("vehicle kinds (vehicle.kind):")
    for name in kinds.kind_names():
        print(f"  {name:30s} {kinds.get_kind(name).description}")
    print()
    for name, cls in key_tables().items():
        if not table_doc(cls):
            continue
        print(f"[{name}]")
        for key, tp, default, doc in table_doc(cls):
            print(f"  {key:30s} {tp:8s} default {default:14s} {doc}")
        if name == "simulation":
            _print_integration_defaults()
        print()
    return 0


def integration_defaults() -> tuple[str, list[tuple[str, str, float]]]:
    """The resolved defaults of ``simulation.integrator`` and ``time_step_s`` per vehicle kind.

    Returns
    -------
    bridge : str
        The default bridge they hold for (modes and span).
    rows : list of (str, str, float)
        Kind name, its default integrator, the default step [s] on that bridge
        (:func:`vbi.run_plan.default_time_step`).
    """
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from vbi import kinds
    from vbi.run_plan import analytic_modal, default_time_step
    from vbi.scenario import Scenario

    base = Scenario()
    modal = analytic_modal(base, True)
    rows = []
    for name in kinds.kind_names():
        integrator = kinds.get_kind(name).default_integrator
        rows.append(
            (name, integrator, default_time_step(integrator, base.simulation.fixed_step, modal))
        )
    return f"{base.bridge.n_modes} modes of a {base.bridge.spans_m[0]:g} m span", rows


def _print_integration_defaults() -> None:
    bridge, rows = integration_defaults()
    print(
        "  defaults of integrator and time_step_s by vehicle.kind, on the default bridge "
        f"({bridge}):"
    )
    for name, integrator, step in rows:
        print(f"    {name:28s} {integrator!r} at {step:g} s")


def _cmd_psd(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from vbi.track.psd import get_psd, psd_names

    for name in psd_names():
        e = get_psd(name)
        print(f"{name:34s} {e.formula}   [{e.source}]")
    return 0


def _cmd_bridge_list(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from bridges.library import bridge_names, get_bridge

    for name in bridge_names():
        spec = get_bridge(name)
        spans = ", ".join(
            f"{s.length_m:g} m" + ("" if s.radius_m is None else f" (R = {s.radius_m:g} m)")
            for s in spec.spans
        )
        print(f"{name:24s} {spans}")
    return 0


def _cmd_bridge_modes(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    import time

    import pandas as pd

    from bridges.library import build_bridge
    from bridges.reduction import line_modes
    from bridges.report import classify_modes, plot_span_modes

    t0 = time.perf_counter()
    line = build_bridge(
        args.bridge, kind=args.model, mesh_size_m=args.mesh_size, coarse=args.coarse
    )
    modes, reduced = line_modes(
        line, method=args.method, n_modes=args.n, substructure_modes=args.substructure_modes
    )
    table = classify_modes(line.model, modes, line=line)
    out = Path(args.out) if args.out else Path("vbi_out") / f"{args.bridge}_modes"
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{args.bridge}_{args.model}_{args.method}"
    figure = out / f"{stem}_{args.span}_modes.png"
    plot_span_modes(line, modes, span=args.span, table=table, path=figure)
    csv = out / f"{stem}_modes.csv"
    table.to_csv(csv, index=False)
    how = (
        "full FE eigen-solution"
        if reduced is None
        else f"{args.method} CMS, {args.substructure_modes} modes per substructure, "
        f"{reduced.n_reduced} coordinates"
    )
    print(f"vbi: {line.summary()}")
    print(f"  {modes.n_modes} modes by {how} ({time.perf_counter() - t0:.2f} s)")
    columns = ["mode", "frequency_hz", "description", "group", "half_waves", "pier_fraction"]
    with pd.option_context("display.width", 160, "display.max_rows", None):
        print(table[columns].to_string(index=False, float_format=lambda x: f"{x:.4f}"))
    print(f"  wrote table: {csv}")
    print(f"  wrote figure: {figure}")
    return 0


def _cmd_vehicle_modes(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    import pandas as pd

    from vbi.linearize import scenario_modes
    from vbi.overrides import apply_overrides, parse_overrides
    from vehicles.modes import train_modes

    if args.max_frequency <= 0:
        raise SystemExit(f"vbi: --max-frequency {args.max_frequency:g}: must be above 0 Hz")
    if args.scenario is not None:
        _, scenario = _read_scenario(args.scenario)
        scenario = apply_overrides(scenario, parse_overrides(args.set or []))
        table = scenario_modes(scenario, max_frequency_hz=args.max_frequency)
        title = f"{scenario.name} ({scenario.vehicle.kind}) on a rigid track"
    else:
        if args.cars < 1:
            raise SystemExit(f"vbi: --cars {args.cars}: must be at least 1")
        table = train_modes(n_cars=args.cars, load=args.load, max_frequency_hz=args.max_frequency)
        title = f"suspended monorail, {args.cars} car(s), {args.load} load"
    cols = [c for c in ("frequency_hz", "damping_ratio", "description", "share") if c in table]
    print(f"vbi: {title}: natural modes up to {args.max_frequency:g} Hz")
    with pd.option_context("display.width", 160, "display.max_colwidth", 70):
        print(table[cols].round(3).to_string())
    if args.out:
        table.to_csv(args.out)
        print(f"  wrote {args.out}")
    return 0


def _cmd_spectrum(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    # Small dense matrices (a Schur form of n <= a few hundred): OpenBLAS threads only add
    # contention, badly on a loaded machine (160 states: 10 s threaded, 0.1 s on one thread,
    # measured 2026-12-16). Read once when numpy loads; no effect if it is loaded already.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from vbi.run_folder import RunFolder
    from vbi.spectrum_files import compute_spectrum, frequency_grid, write_spectrum

    path, scenario = _read_scenario(args.scenario)
    frequency_grid(scenario, args.n_freq, args.fmax)  # bad grid: an error before anything
    out = Path(args.out) if args.out else Path("vbi_out") / f"{scenario.name}_spectrum"
    folder = RunFolder(out, overwrite=args.overwrite)
    folder.open()
    try:
        run = compute_spectrum(
            scenario, args.output, n_freq=args.n_freq, f_max_hz=args.fmax, deck=args.deck
        )
        files = write_spectrum(run, folder.path)
        final = folder.commit()
    except BaseException:
        folder.discard()
        raise
    s = run.seconds
    print(f"vbi: {scenario.name} ({path}): response PSD of {run.column}")
    print(
        f"  RMS {run.rms:.6g} {run.unit} over {run.spectrum.f_hz[0]:.4g}-"
        f"{run.spectrum.f_hz[-1]:.4g} Hz ({run.spectrum.f_hz.size} frequencies; linearization "
        f"{s['linearization_s']:.3g} s, PSD {s['psd_s']:.3g} s)"
    )
    for key, p in files.items():
        print(f"  wrote {key}: {final / p.name}")
    return 0


def _cmd_loop(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from vbi.loop.dataset import load_dataset
    from vbi.loop.driver import check_loop_settings, run_loop
    from vbi.loop.predict import predict
    from vbi.loop.report import write_report
    from vbi.overrides import apply_overrides, parse_overrides
    from vbi.run_folder import RunFolder
    from vbi.scenario import load_scenario

    try:  # bad options: exit 2 like bad keys, before the dataset is read
        check_loop_settings(workers=args.workers, max_effects=args.max_effects)
    except ValueError as exc:
        print(f"vbi: option error: {exc}", file=sys.stderr)
        return 2
    settings = {}
    if args.time_shift_max is not None:
        settings["time_shift_max_s"] = args.time_shift_max
    if args.noise_record is not None:
        settings["noise_record"] = str(Path(args.noise_record).resolve())
    # every mistake in the dataset and the keys set before a simulation
    dataset = load_dataset(args.dataset, settings=settings)
    other = load_dataset(args.predict, settings=settings) if args.predict else None
    overrides = parse_overrides(args.set or [])
    apply_overrides(load_scenario(dataset.scenario), overrides)
    out = Path(args.out) if args.out else Path("vbi_out") / f"loop_{dataset.name}"
    folder = RunFolder(out, overwrite=args.overwrite)
    folder.open()
    say = (lambda _m: None) if args.quiet else (lambda m: print(f"  {m}", file=sys.stderr))
    try:
        report = run_loop(
            dataset,
            workers=args.workers,
            max_effects=args.max_effects,
            joint_refit=not args.no_joint_refit,
            log=say,
            scenario_overrides=overrides,
        )
        files = write_report(report, folder.path)
        prediction = None
        if other is not None:
            prediction = predict(report, other, workers=args.workers, log=say)
            files.update(prediction.write(folder.path))
        names = {k: Path(p).relative_to(folder.path) for k, p in files.items()}
        final = folder.commit()
    except BaseException:
        folder.discard()
        raise
    print(f"vbi loop: {dataset.name}: {report.verdict}")
    print(f"  error before {report.error_before['all']:.4g}, after {report.error_after['all']:.4g}")
    for e in report.effects:
        print(f"  added {e.candidate.label}: {e.parameters}")
    for u in report.unexplained:
        print(f"  unexplained: {u}")
    if prediction is not None:
        d, u = prediction.declared["all"]["all"], prediction.updated["all"]["all"]
        print(f"  prediction on {prediction.dataset.name}: error declared {d:.4g}, updated {u:.4g}")
    for k, name in names.items():
        print(f"  wrote {k}: {final / name}")
    return 0


def _cmd_backcalc(args: argparse.Namespace) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    from vbi.backcalc_scenario import back_calculate_record
    from vbi.overrides import apply_overrides, parse_overrides

    path, scenario = _read_scenario(args.scenario)
    scenario = apply_overrides(scenario, parse_overrides(args.set or []))
    result = back_calculate_record(
        args.record,
        scenario,
        bogie=args.bogie,
        bogie_column=args.bogie_column,
        floor_column=args.floor_column,
        spacing_m=args.spacing,
        trim_s=args.trim,
    )
    out = (
        Path(args.out)
        if args.out
        else Path(args.record).with_name(f"{Path(args.record).stem}_profile.csv")
    )
    result.profile.to_csv(out)
    prof = result.profile
    print(f"vbi backcalc: {args.record} with {scenario.name} ({path}), bogie {args.bogie}")
    print(
        f"  profile {prof.s0_m:.6g} .. {prof.end_m:.6g} m, {prof.n_points} samples every "
        f"{prof.ds_m:.4g} m, rms {float(prof.elevation_m.std()):.4g} m"
    )
    if result.notches_hz.size:
        notes = ", ".join(f"{f:.3g}" for f in result.notches_hz)
        print(f"  not observable from the bogie's bounce (axle spacing): {notes} Hz")
    print(f'  wrote {out} (irregularity.kind = "measured", irregularity.file = ...)')
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``vbi`` (all subcommands)."""
    parser = argparse.ArgumentParser(
        prog="vbi",
        description="Coupled vehicle-bridge interaction on Drake: run scenarios, list examples, "
        "scenario keys and track PSDs.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    run = sub.add_parser(
        "run",
        help="run a scenario and write time series, summary.json and figures",
        description="Run SCENARIO (a TOML file or the name of a bundled example; default: "
        "the bundled sprung_mass example) from static equilibrium and write timeseries.csv "
        "(or .parquet), summary.json, time_histories.png and acceleration_psd.png.",
    )
    run.add_argument("scenario", nargs="?", help="scenario TOML file or bundled example name")
    run.add_argument("--out", help="output folder (default vbi_out/<scenario name>)")
    run.add_argument(
        "--format",
        choices=("csv", "parquet"),
        default="csv",
        help="time-series format (parquet needs pyarrow)",
    )
    run.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario key, e.g. --set vehicle.speed_kmh=60 (repeatable)",
    )
    run.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    run.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an output folder that already holds files (all its old files go)",
    )
    run.add_argument("--quiet", action="store_true", help="no progress report on standard error")
    run.add_argument(
        "--progress-every",
        type=float,
        metavar="SECONDS",
        help="wall time between progress lines (default 0.5 on a terminal, else 10)",
    )
    run.set_defaults(func=_cmd_run)
    val = sub.add_parser(
        "validate",
        help="check a scenario file without running it",
        description="Check SCENARIO as `vbi run` does before it simulates (every key, the "
        "combinations of keys, the files it names, the size of the run) and print what was "
        "checked: duration, steps, samples, states and memory.",
    )
    val.add_argument("scenario", help="scenario TOML file or bundled example name")
    val.set_defaults(func=_cmd_validate)
    ex = sub.add_parser("examples", help="list the bundled example scenarios")
    ex.set_defaults(func=_cmd_examples)
    keys = sub.add_parser("keys", help="list every scenario key with its default and range")
    keys.set_defaults(func=_cmd_keys)
    veh = sub.add_parser("vehicle", help="vehicle analyses: natural frequencies and modes")
    vsub = veh.add_subparsers(dest="vehicle_command", metavar="ACTION", required=True)
    vm = vsub.add_parser(
        "modes",
        help="natural frequencies and mode descriptions of a scenario's vehicle",
        description="Linearize a vehicle at static equilibrium on a rigid straight track and "
        "print its natural frequencies, damping ratios and mode descriptions: the vehicle of "
        "SCENARIO (any kind: the linearized Diagram of vbi.linearize), or without SCENARIO "
        "the suspended monorail train of --cars and --load (the seed 003 Table 2 analog).",
    )
    vm.add_argument(
        "scenario", nargs="?", help="scenario TOML file or bundled example name (optional)"
    )
    vm.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a scenario key (SCENARIO)"
    )
    vm.add_argument("--cars", type=int, default=1, help="cars in the train (default 1)")
    vm.add_argument("--load", choices=("empty", "normal"), default="normal", help="load case")
    vm.add_argument("--max-frequency", type=float, default=25.0, help="highest frequency [Hz]")
    vm.add_argument("--out", help="also write the table as CSV to this file")
    vm.set_defaults(func=_cmd_vehicle_modes)
    loop = sub.add_parser(
        "loop",
        help="measured-data loop: find, fit and report what the model lacks",
        description="Simulate the measured passages of DATASET (a folder with dataset.toml, "
        "scenario.toml and one CSV per passage) with the declared model, trace the residual "
        "to an effect of the catalogue, fit it, and write report.md, findings.json, "
        "scenario_updated.toml and figures.",
    )
    loop.add_argument("dataset", help="dataset folder")
    loop.add_argument("--out", help="output folder (default vbi_out/loop_<dataset name>)")
    loop.add_argument("--workers", type=int, default=None, help="worker processes (default: cores)")
    loop.add_argument("--max-effects", type=int, default=2, help="effects added at most")
    loop.add_argument(
        "--no-joint-refit",
        action="store_true",
        help="keep each accepted effect at its own fit (greedy only): by default every "
        "effect accepted so far is refitted together with the new one (effects that trade "
        "against each other, e.g. a load spread and a support continuity)",
    )
    loop.add_argument("--overwrite", action="store_true", help="replace an existing --out folder")
    loop.add_argument("--quiet", action="store_true", help="no progress lines")
    loop.add_argument(
        "--predict",
        metavar="OTHER",
        help="another dataset: apply the updated model to its passages (only their per-passage "
        "nuisance parameters fitted) and report its error beside the declared model's",
    )
    loop.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="set a key of the declared scenario for this run, as in `vbi run` (e.g. "
        "simulation.integrator=exponential_rk4, bridge.n_modes=18); kept in "
        "scenario_updated.toml",
    )
    loop.add_argument(
        "--time-shift-max",
        type=float,
        metavar="S",
        help="[dataset] time_shift_max_s: bound of each passage's arrival-time shift [s], "
        "fitted first (records cut by hand); replaces dataset.toml's",
    )
    loop.add_argument(
        "--noise-record",
        metavar="FILE",
        help="[dataset] noise_record: a quiet record (same columns) whose low-passed standard "
        "deviation is each channel's noise; replaces dataset.toml's",
    )
    loop.set_defaults(func=_cmd_loop)
    bc = sub.add_parser(
        "backcalc",
        help="back-calculate the running-surface profile from bogie and car-body accelerations",
        description="Seed 000's back-calculation (eqs 27-32): from a record of a bogie's "
        "vertical acceleration and the car-body floor's above it, with the bogie of the "
        "scenario's linear vehicle (e.g. straddle_seed000_vertical) at its speed, recover the "
        "excitation under the bogie's front axle (0.5-10 Hz) and write it as a measured-profile "
        "CSV (distance_m, elevation_m; irregularity.kind = 'measured'). RECORD.csv: a header "
        "line, the column time_s [s] (uniform sampling above 20 Hz, t = 0 when the vehicle is at "
        "vehicle.start_m), the column vehicle_bogie<k>_z_acceleration_mps2 and the column "
        "vehicle_sensor_floor_above_bogie<k>_acceleration_mps2 [m/s^2] (other names: "
        "--bogie-column, --floor-column); a `vbi run` timeseries.csv is one.",
    )
    bc.add_argument("record", metavar="RECORD.csv", help="the acceleration record")
    bc.add_argument("--scenario", required=True, help="scenario file or bundled example name")
    bc.add_argument("--out", help="profile CSV to write (default RECORD_profile.csv beside it)")
    bc.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario key as in `vbi run` (the record's run: speed, start...)",
    )
    bc.add_argument("--bogie", type=int, default=1, help="which bogie (1 front, 2 rear)")
    bc.add_argument("--bogie-column", help="the bogie acceleration's column [m/s^2]")
    bc.add_argument("--floor-column", help="the floor acceleration's column [m/s^2]")
    bc.add_argument("--spacing", type=float, help="distance step of the profile [m]")
    bc.add_argument(
        "--trim", type=float, default=3.0, help="seconds dropped at each end (default 3)"
    )
    bc.set_defaults(func=_cmd_backcalc)
    spec = sub.add_parser(
        "spectrum",
        help="response PSD of one logged column from the linearized scenario (seed 002)",
        description="Linearize the scenario's Diagram about static equilibrium and write the "
        "response PSD of one output column to the scenario's irregularity PSD (wheel time "
        "lags, rail coherence): spectrum.csv, summary.json (RMS), spectrum.png.",
    )
    spec.add_argument("scenario", help="scenario TOML file or bundled example name")
    spec.add_argument(
        "--output", required=True, help="logged column, e.g. vehicle_body_z_acceleration_mps2"
    )
    spec.add_argument("--out", help="output folder (default vbi_out/<name>_spectrum)")
    spec.add_argument("--n-freq", type=int, default=1000, help="frequencies (default 1000)")
    spec.add_argument(
        "--fmax", type=float, help="highest frequency [Hz] (default V / wavelength_min_m)"
    )
    spec.add_argument(
        "--deck", choices=("rigid", "modal"), default="rigid",
        help="rigid track (default) or the modal bridge held at vehicle.start_m",
    )  # fmt: skip
    spec.add_argument("--overwrite", action="store_true", help="replace a non-empty --out")
    spec.set_defaults(func=_cmd_spectrum)
    psd = sub.add_parser("psd", help="list the track-irregularity PSD catalogue")
    psd.set_defaults(func=_cmd_psd)
    bridge = sub.add_parser(
        "bridge",
        help="library bridges: list them, frequency table and mode-shape figure",
        description="Library bridges of the bridges package (FE line models, CMS).",
    )
    bsub = bridge.add_subparsers(dest="bridge_command", metavar="BRIDGE_COMMAND")
    blist = bsub.add_parser("list", help="list the library bridges")
    blist.set_defaults(func=_cmd_bridge_list)
    modes = bsub.add_parser(
        "modes",
        help="frequency table with mode descriptions and a mode-shape figure",
        description="Build a library bridge, compute its lowest modes (component mode "
        "synthesis or the full FE model), print the frequency table with mode descriptions, "
        "and write the table (CSV) and the figure of the first mode shapes of a span (PNG).",
    )
    modes.add_argument("bridge", help="library bridge name (see `vbi bridge list`)")
    modes.add_argument("--n", type=int, default=70, help="number of modes (default 70)")
    modes.add_argument(
        "--model", choices=("frame", "shell"), default="frame", help="FE model (default frame)"
    )
    modes.add_argument(
        "--method",
        choices=("paper", "craig_bampton", "full"),
        default="paper",
        help="the paper's CMS (default), Craig-Bampton, or the full FE eigen-solution",
    )
    modes.add_argument(
        "--substructure-modes",
        type=int,
        default=30,
        help="modes kept per substructure (CMS; default 30)",
    )
    modes.add_argument("--mesh-size", type=float, help="girder mesh size [m] (default per model)")
    modes.add_argument("--coarse", action="store_true", help="coarse mesh defaults")
    modes.add_argument("--span", default="span1", help="span drawn in the figure (default span1)")
    modes.add_argument("--out", help="output folder (default vbi_out/<bridge>_modes)")
    modes.set_defaults(func=_cmd_bridge_modes)
    bridge.set_defaults(func=lambda args: bridge.print_help() or 2)
    add_study_parser(sub)  # vbi study run | status | plot (studies/sweep_cli.py)
    return parser


def _report(exc: BaseException) -> int:
    # lazy: the subcommands import drake and the package on demand (fast --help, psd)
    """Print ``exc`` as a one-line error for a person; the exit code."""
    from vbi.config import ScenarioError
    from vbi.run_folder import OutputFolderError

    if isinstance(exc, ScenarioError):
        print(f"vbi: scenario error: {exc}", file=sys.stderr)
        return 2
    if isinstance(exc, OutputFolderError):
        print(f"vbi: output error: {exc}", file=sys.stderr)
        return 2
    from vbi.loop.dataset import DatasetError
    from vbi.loop.passages import PassageSimulationError
    from vbi.simulate import SimulationDiverged, StaticEquilibriumError

    if isinstance(exc, DatasetError):  # bad input, as a scenario's
        print(f"vbi: dataset error: {exc}", file=sys.stderr)
        return 2

    if isinstance(exc, PassageSimulationError):
        print(f"vbi: error: {exc}", file=sys.stderr)
        return 1
    if isinstance(exc, SimulationDiverged):
        print(f"vbi: error: {exc}", file=sys.stderr)
        if exc.frequency_hz is not None:
            print(
                "vbi: hint: keep fewer bridge modes (bridge.n_modes), take a smaller "
                "simulation.time_step_s, or an implicit integrator (radau3)",
                file=sys.stderr,
            )
        return 1
    if isinstance(exc, StaticEquilibriumError | ValueError):
        print(f"vbi: error: {exc}", file=sys.stderr)
        return 1
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"vbi: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1
    print(
        f"vbi: internal error: {type(exc).__name__}: {exc} (this is a bug: please report it "
        "with the scenario; VBI_TRACEBACK=1 shows the traceback)",
        file=sys.stderr,
    )
    return 3


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``vbi`` command; returns the exit code. No input makes it print a
    traceback: every error is one line naming the file, key or quantity (``VBI_TRACEBACK=1``
    re-raises unexpected errors for debugging)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("vbi: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - a clear one-line error, no traceback
        if os.environ.get("VBI_TRACEBACK") and not isinstance(exc, ValueError | OSError):
            raise
        return _report(exc)


if __name__ == "__main__":
    sys.exit(main())
