"""Every bundled example's summary, recorded or compared bit for bit.

Record the summaries of a version of the package (``vbi run`` writes the same ``summary.json``)::

    python benchmarks/example_summaries.py record DIR

then, after a change, compare the new run of every example with them, value by value and bit for
bit (a float is equal or it is reported with both values and their difference)::

    python benchmarks/example_summaries.py compare DIR [EXAMPLE ...]

``DIR/<example>/summary.json`` is the file ``vbi run <example> --out DIR/<example>`` writes;
``compare`` exits with 1 if any summary value, key or warning differs.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from vbi.cli import EXAMPLES_DIR, main
from vbi.scenario import load_scenario
from vbi.simulate import simulate


def _examples(names: list[str]) -> list[Path]:
    paths = sorted(EXAMPLES_DIR.glob("*.toml"))
    return [p for p in paths if not names or p.stem in names]


def record(out: Path, names: list[str]) -> None:
    """``vbi run`` every example into ``out/<example>`` (no figures)."""
    for p in _examples(names):
        t = time.perf_counter()
        argv = ["run", str(p), "--out", str(out / p.stem), "--no-figures", "--quiet"]
        code = main([*argv, "--overwrite"])
        print(f"{p.stem}: exit {code} in {time.perf_counter() - t:.1f} s")


def compare(base: Path, names: list[str]) -> int:
    """The number of examples whose summary differs from ``base/<example>/summary.json``."""
    bad = 0
    for p in _examples(names):
        t = time.perf_counter()
        old = json.loads((base / p.stem / "summary.json").read_text())
        result = simulate(scenario=load_scenario(p))
        new = json.loads(json.dumps(result.summary))  # the floats as summary.json holds them
        lines = [f"  key only before: {k}" for k in sorted(set(old["summary"]) - set(new))]
        lines += [f"  key only now: {k}" for k in sorted(set(new) - set(old["summary"]))]
        for k in sorted(set(new) & set(old["summary"])):
            a, b = old["summary"][k], new[k]
            if a != b and not (a != a and b != b):  # NaN equals NaN here
                lines.append(f"  {k}: {a!r} -> {b!r} ({b - a:+.3g})")
        if not lines and list(old["summary"]) != list(new):
            lines.append("  the same keys and values in another order")
        if old["warnings"] != list(result.warnings):
            lines.append(f"  warnings: {old['warnings']} -> {result.warnings}")
        dt = time.perf_counter() - t
        verdict = "identical" if not lines else "DIFFERS"
        print(f"{p.stem}: {verdict} ({len(new)} values, {dt:.1f} s)")
        print("\n".join(lines[:20]))
        bad += bool(lines)
    return bad


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("action", choices=("record", "compare"))
    ap.add_argument("dir", type=Path)
    ap.add_argument("examples", nargs="*", help="example names (default: all)")
    a = ap.parse_args()
    if a.action == "record":
        record(a.dir, a.examples)
        sys.exit(0)
    sys.exit(1 if compare(a.dir, a.examples) else 0)
