"""Figures of a study: each output against the first swept parameter, one curve per value of
the second (a scatter coloured by it when it takes many values: random and lhs studies).

Axis labels carry the units read from the names (``vehicle.speed_kmh`` -> "vehicle speed
[km/h]", ``bridge_midspan_min_displacement_m`` -> "bridge midspan min displacement [m]"; a name
without a unit suffix is dimensionless, "[-]"). Failed and pending cases are left out.

:func:`plot_normalized` draws every output in one figure, each divided by its largest absolute
value over the study (seed 003 Figure 15: "regarding each maximum dynamic index as the
reference value").
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

#: unit suffixes of the package's names, longest first where one ends another
UNITS: tuple[tuple[str, str], ...] = (
    ("_rad_per_s2", "rad/s²"),
    ("_radps2", "rad/s²"),
    ("_radps", "rad/s"),
    ("_Nm", "N m"),
    ("_Ns_per_m", "N s/m"),
    ("_N_per_m", "N/m"),
    ("_kg_per_m", "kg/m"),
    ("_kg_m2", "kg m²"),
    ("_mps2", "m/s²"),
    ("_mps", "m/s"),
    ("_kmh", "km/h"),
    ("_m4", "m⁴"),
    ("_m2", "m²"),
    ("_Pa", "Pa"),
    ("_kg", "kg"),
    ("_Hz", "Hz"),
    ("_hz", "Hz"),
    ("_rad", "rad"),
    ("_N", "N"),
    ("_s", "s"),
    ("_m", "m"),
)
#: a second parameter with more values than this is shown as colour, not as curves
MAX_CURVES = 8


def label(name: str) -> str:
    """A readable axis label with its unit: ``"vehicle.speed_kmh"`` -> ``"vehicle speed
    [km/h]"``; the statistics suffix of a summary column (``:peak``) is kept."""
    base, _, stat = name.partition(":")
    base = re.sub(r"_lowpass_(\d+)Hz", r" (low-pass \1 Hz)", base)
    unit = "-"
    for suffix, u in UNITS:
        if base.endswith(suffix):
            base, unit = base[: -len(suffix)], u
            break
    text = base.replace(".", " ").replace("_", " ").strip()
    return f"{text}{f' {stat}' if stat else ''} [{unit}]"


def _text(v) -> str:
    return f"{v:g}" if isinstance(v, int | float) and not isinstance(v, bool) else str(v)


def plot_study(
    table: pd.DataFrame, keys: Sequence[str], outputs: Sequence[str], folder: str | Path
) -> list[Path]:
    """One PNG per output in ``folder`` (created): the output against ``keys[0]``, grouped
    by ``keys[1]`` (and further keys) if any. Returns the files written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    done = table[table.status == "done"]
    x, groups = keys[0], list(keys[1:])
    if not pd.api.types.is_numeric_dtype(table[x]) or pd.api.types.is_bool_dtype(table[x]):
        raise ValueError(
            f"cannot plot against {x!r}: its values are not numbers (e.g. {table[x].iloc[0]!r}); "
            "the first swept key of a study to plot must be numeric"
        )
    files = []
    for q in outputs:
        fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
        if groups and len(done) and done[groups[0]].nunique() > MAX_CURVES:
            sc = ax.scatter(done[x], done[q], c=done[groups[0]], cmap="viridis", s=18)
            fig.colorbar(sc, ax=ax, label=label(groups[0]))
        elif groups:
            for value, part in done.groupby(groups, sort=True):
                value = value if isinstance(value, tuple) else (value,)
                name = ", ".join(f"{k} = {_text(v)}" for k, v in zip(groups, value, strict=True))
                part = part.sort_values(x)
                ax.plot(part[x], part[q], "o-", ms=4, label=name)
            ax.legend(fontsize="small")
        else:
            part = done.sort_values(x)
            ax.plot(part[x], part[q], "o-", ms=4)
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(q))
        ax.grid(True, alpha=0.3)
        failed = int((table.status == "failed").sum())
        if failed:
            ax.set_title(f"{failed} failed case(s) not shown", fontsize="small")
        path = folder / f"{re.sub(r'[^A-Za-z0-9_.-]', '_', q)}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path)
    return files


def plot_normalized(
    table: pd.DataFrame, keys: Sequence[str], outputs: Sequence[str], path: str | Path
) -> Path:
    """One PNG: each output over its largest absolute value against ``keys[0]`` (the other
    keys at their first value), as seed 003 Figure 15. Returns the file."""
    done = table[table.status == "done"]
    x = keys[0]
    for k in keys[1:]:
        done = done[done[k] == done[k].iloc[0]]
    done = done.sort_values(x)
    fig, ax = plt.subplots(figsize=(7.0, 4.0 + 0.18 * len(outputs)), layout="constrained")
    colours = plt.get_cmap("tab20").colors
    markers = "os^vD<>ph*X"
    for i, q in enumerate(outputs):
        ref = done[q].abs().max()
        if ref > 0:
            name = label(q).rsplit(" [", 1)[0]  # a ratio: the unit is gone
            ax.plot(done[x], done[q].abs() / ref, marker=markers[i % len(markers)], ms=4,
                    color=colours[i % len(colours)], label=name)  # fmt: skip
    ax.set_xlabel(label(x))
    ax.set_ylabel("normalised response [-]")
    ax.set_title("each output over its largest value in the study", fontsize="small")
    fig.legend(loc="outside lower center", fontsize="x-small", ncol=2)
    ax.grid(True, alpha=0.3)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
