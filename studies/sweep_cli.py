"""``vbi study run | status | plot``: the command line of the sweep engine.

::

    vbi study run STUDY.toml [--workers N [--dask] | --scheduler ADDRESS] [--out DIR]
                  [--retry-failed] [--quiet]
    vbi study status DIR
    vbi study plot DIR [--normalized]

``run`` computes every case not yet in ``DIR`` (default ``vbi_out/study_<name>``): serially,
in ``N`` local processes (``--workers N``), on a Dask LocalCluster of ``N`` workers
(``--workers N --dask``) or on a Dask scheduler (``--scheduler tcp://host:8786``). It prints
the table and exits 0 when every case is done, 1 when some failed (``status`` lists them).
Errors are one line (the ``vbi`` command's error report), never a traceback.

This module imports only :mod:`argparse` at import time: ``vbi --help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_study_parser(sub) -> None:
    """Add ``study`` with its ``run``, ``status`` and ``plot`` actions to the ``vbi`` parser's
    subparsers ``sub``."""
    study = sub.add_parser(
        "study",
        help="parameter studies: run a study file, show its status, plot its outputs",
        description="Sweep any scenario key (as --set names it) over a grid, zipped lists or "
        "random / Latin-hypercube samples; every case stored as it finishes, so a stopped "
        "study resumes where it was.",
    )
    ssub = study.add_subparsers(dest="study_command", metavar="ACTION", required=True)
    run = ssub.add_parser(
        "run",
        help="run the cases of a study file not yet computed",
        description="Run every case of STUDY.toml not yet in the output folder and write "
        "cases/<key>.json per case, study.json and results.parquet.",
    )
    run.add_argument("study", help="study TOML file")
    run.add_argument("--out", help="study folder (default vbi_out/study_<name>)")
    where = run.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address")
    run.add_argument(
        "--dask", action="store_true", help="run on a Dask LocalCluster of --workers workers"
    )
    run.add_argument("--retry-failed", action="store_true", help="compute the failed cases again")
    run.add_argument("--quiet", action="store_true", help="no progress on standard error")
    run.set_defaults(func=cmd_run)
    status = ssub.add_parser("status", help="cases done, failed and pending; the failures")
    status.add_argument("dir", help="study folder")
    status.set_defaults(func=cmd_status)
    plot = ssub.add_parser(
        "plot",
        help="each output against the first swept parameter (PNG files in DIR/figures); a seed 004 "
        "time-step study: its figures per component instead",
    )
    plot.add_argument("dir", help="study folder")
    plot.add_argument(
        "--normalized",
        action="store_true",
        help="also one figure of every output over its largest value (seed 003 Figure 15)",
    )
    plot.set_defaults(func=cmd_plot)


def _values(row, keys) -> str:
    return ", ".join(f"{k} = {row[k]:g}" if isinstance(row[k], float) else f"{k} = {row[k]}"
                     for k in keys)  # fmt: skip


def cmd_run(args: argparse.Namespace) -> int:
    # lazy: `vbi --help` must not import Drake, pandas or the engine
    """``vbi study run``."""
    from studies.sweep_run import run_study
    from studies.sweep_spec import load_study
    from vbi.config import ScenarioError

    if args.workers < 1:
        raise ScenarioError(f"--workers {args.workers}: must be an integer >= 1")
    study = load_study(args.study)
    out = Path(args.out) if args.out else Path("vbi_out") / f"study_{study.name}"
    if args.scheduler:
        backend = "dask"
    elif args.dask:
        backend = "dask"
    else:
        backend = "processes" if args.workers > 1 else "serial"
    table = run_study(
        study, out, backend=backend, workers=args.workers, scheduler=args.scheduler,
        retry_failed=args.retry_failed, quiet=args.quiet,
    )  # fmt: skip
    shown = table[["case", *study.keys, *study.summary, "status"]]
    with _wide():
        print(shown.to_string(index=False, float_format=lambda x: f"{x:.6g}"))
    failed = int((table.status == "failed").sum())
    print(f"  wrote {out / 'results.parquet'}")
    if failed:
        print(
            f"vbi study: {failed} of {len(table)} cases failed (`vbi study status {out}` lists "
            "them; --retry-failed computes them again)",
            file=sys.stderr,
        )
        return 1
    return 0


def _wide():
    # lazy: pandas is imported by the engine only when a study runs
    import pandas as pd

    return pd.option_context("display.width", 200, "display.max_columns", None)


def cmd_status(args: argparse.Namespace) -> int:
    # lazy: `vbi --help` must not import Drake, pandas or the engine
    """``vbi study status``."""
    from studies.sweep_table import load_table, read_manifest

    m = read_manifest(args.dir)
    table = load_table(args.dir)
    counts = table.status.value_counts()
    print(
        f"study {m['name']} ({m['design']}, {len(table)} cases): "
        f"{counts.get('done', 0)} done, {counts.get('failed', 0)} failed, "
        f"{counts.get('pending', 0)} pending"
    )
    for _, row in table[table.status == "failed"].iterrows():
        print(f"  case {row['case']} ({_values(row, m['keys'])}): {row['error_type']}: "
              f"{row['error']}")  # fmt: skip
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    # lazy: `vbi --help` must not import matplotlib, pandas or the engine
    """``vbi study plot``."""
    from studies.sweep_plot import plot_normalized, plot_study
    from studies.sweep_table import load_table, read_manifest

    m = read_manifest(args.dir)
    table = load_table(args.dir)
    if not (table.status == "done").any():
        raise ValueError(f"{args.dir}: no case is done yet: nothing to plot")
    figures = Path(args.dir) / "figures"
    if str(m["name"]).startswith("seed004_steps"):
        # seed 004's figures per component: its zip of steps and output rates (every step
        # logged) leaves no curve to draw against the first key
        from studies.seed004_steps import plot_folder

        paths = plot_folder(args.dir)
    else:
        paths = plot_study(table, m["keys"], m["summary"], figures)
    if getattr(args, "normalized", False):
        paths.append(plot_normalized(table, m["keys"], m["summary"], figures / "normalized.png"))
    for path in paths:
        print(f"  wrote {path}")
    return 0
