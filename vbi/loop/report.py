"""Writing a loop's findings: ``report.md`` with figures, ``findings.json`` and
``scenario_updated.toml``.

The figures show, per channel, the measured record, the declared model (before) and the model
with the effects added (after): time histories of each passage and their Welch spectra.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tomllib
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import tomli_w  # noqa: E402

from vbi.loop.driver import ERROR_DEFINITION, LoopReport  # noqa: E402


def _units(column: str) -> str:
    for end, unit in (("_mps2", "m/s²"), ("_mps", "m/s"), ("_m", "m"), ("_N", "N")):
        if column.endswith(end):
            return unit
    return "-"


def plot_channels(report: LoopReport, path: Path, *, spectra: bool = False) -> Path:
    """Measured, before and after per channel (rows) and passage (columns)."""
    ds = report.dataset
    chans, passes = ds.channel_names, ds.passages
    fig, axes = plt.subplots(
        len(chans),
        len(passes),
        figsize=(4.2 * len(passes), 2.3 * len(chans)),
        squeeze=False,
        sharex="col" if not spectra else False,
    )
    for j, _p in enumerate(passes):
        rb = report.before[0].residuals[j]
        ra = report.after[0].residuals[j]
        for i, ch in enumerate(chans):
            ax = axes[i, j]
            unit = _units(ds.channel(ch).model)
            if spectra:
                cb, ca = rb.channels[ch], ra.channels[ch]
                f = cb.frequency_hz
                ax.semilogy(f, cb.psd_measured, "k", lw=0.9, label="measured")
                ax.semilogy(f, cb.psd_model, "C0", lw=0.9, label="before")
                ax.semilogy(f, ca.psd_model, "C3--", lw=0.9, label="after")
                ax.set_ylabel(f"{ch}\nPSD [({unit})²/Hz]", fontsize=8)
                if i == len(chans) - 1:
                    ax.set_xlabel("frequency [Hz]")
            else:
                t = rb.aligned.time_s
                ax.plot(t, rb.aligned.measured[ch], "k", lw=0.7, label="measured")
                ax.plot(t, rb.aligned.simulated[ch], "C0", lw=0.9, label="before")
                ax.plot(t, ra.aligned.simulated[ch], "C3--", lw=0.9, label="after")
                ax.set_ylabel(f"{ch} [{unit}]", fontsize=8)
                if i == len(chans) - 1:
                    ax.set_xlabel("time [s]")
            if i == 0:
                ax.set_title(passes[j].name, fontsize=9)
            ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    kind = "spectra" if spectra else "time histories"
    fig.suptitle(f"{ds.name}: measured, declared model (before) and updated model (after), {kind}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _fmt(v: Any) -> str:
    if isinstance(v, dict):
        return ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items())
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _registration_and_holdouts(report: LoopReport) -> list[str]:
    """Sections: the registered shifts, the leave-one-channel-out errors."""
    out: list[str] = []
    if report.time_shift_s:
        out += [
            "",
            "## Time registration",
            "",
            f"Arrival-time shift of the model against each record (|shift| <= "
            f"{report.time_shift_max_s:g} s), fitted first: "
            + ", ".join(f"{p} {v:+.5f} s" for p, v in report.time_shift_s.items())
            + ".",
        ]
    held = report.held_out()
    tables = [("time shift", held["time_shift"])]
    tables += [(f"`{e['effect']}` per-passage parameters", e["channels"]) for e in held["effects"]]
    tables = [(name, t) for name, t in tables if t]
    if tables:
        out += [
            "",
            "## Leave one channel out",
            "",
            "Parameters fitted per passage, fitted on the passage's other channels and scored "
            "on the channel left out (error of that channel).",
        ]
    for name, table in tables:
        out += ["", f"{name}:", "", "| passage | channel | fitted on all | held out |"]
        out.append("|---|---|---|---|")
        for p, row in table.items():
            for ch, v in row.items():
                out.append(f"| {p} | {ch} | {v['fitted_on_all']:.4g} | {v['held_out']:.4g} |")
    return out + _passage_holdout(held["effects"])


def _passage_holdout(effects: list[dict]) -> list[str]:
    """Leave one passage out: each effect's shared parameters fitted without each passage
    (are they stable across passage subsets?) and that passage's error per channel."""
    rows = [(e["effect"], e.get("without_each_passage") or {}) for e in effects]
    rows = [(name, d) for name, d in rows if d]
    if not rows:
        return []
    out = [
        "",
        "## Leave one passage out",
        "",
        "Each effect's shared parameters fitted on the other passages (one Gauss-Newton step "
        "from the fit on all), and the error per channel of the passage left out, which the "
        "fit did not see: without the effect (the model before it) and with it; after a "
        "joint refit (all the effects' shared parameters fitted without the passage) the "
        "declared model's error first.",
    ]
    for name, detail in rows:
        chans = list(next(iter(detail.values()))["error"])
        pars = list(next(iter(detail.values()))["parameters"])
        first = next(iter(next(iter(detail.values()))["error"].values()))
        head = "declared / without / with" if "declared" in first else "without / with"
        out += ["", f"`{name}`:", ""]
        out.append(
            "| passage left out | " + " | ".join(pars + [f"{c} {head}" for c in chans]) + " |"
        )
        out.append("|---" * (1 + len(pars) + len(chans)) + "|")
        for p, d in detail.items():
            cells = [f"{d['parameters'][k]:.4g}" for k in pars]
            cells += [
                " / ".join(
                    f"{d['error'][c][k]:.4g}"
                    for k in ("declared", "without", "with")
                    if k in d["error"][c]
                )
                for c in chans
            ]
            out.append(f"| {p} | " + " | ".join(cells) + " |")
    return out


def _character(report: LoopReport) -> list[str]:
    """Where the residual sits, and the combinations beam bending forbids."""
    out: list[str] = []
    for p, ch in report.character.items():
        out += ["", f"{p}: where the residual sits (0.25 s window of largest residual energy)", ""]
        for c, w in ch["where"].items():
            axles = w.get("axles_on_bridge_m")
            out.append(
                f"- {c}: t = {w['worst_time_s']:.3f} s (RMS {w['worst_rms']:.3g}), residual "
                f"peak {w['residual_peak_hz']:.3g} Hz"
                + (f", axles on the bridge at {axles} m" if axles is not None else "")
                + (
                    f", {100 * w['fraction_off_bridge']:.1f} % of the residual energy with no "
                    "axle on the bridge"
                    if "fraction_off_bridge" in w
                    else ""
                )
            )
        for b in ch.get("bending", []):
            m, s = b["measured"], b["model"]
            out.append(
                f"- beam bending forbids (no axle between {b['gauges_m'][0]:g} and "
                f"{b['gauges_m'][2]:g} m, {m['linear_samples']} samples): the channels "
                f"{', '.join(b['channels'])} off their straight line by RMS "
                f"{m['linear_rms']:.3g} measured, {s['linear_rms']:.3g} model (noise "
                f"{b.get('noise_rms', float('nan')):.3g}; middle gauge RMS "
                f"{m['linear_ref_rms']:.3g})"
            )
            if "weighing_ratio" in b:
                out.append(
                    f"- the gauges {', '.join(b['channels'])} weigh the train at "
                    f"{b['weighing_ratio']:.3g} times the model's axle loads (the combination's "
                    "time integral over the passage: for any beam, supports, load spread or "
                    "deck dynamics it is (x2 - x1)(x3 - x2)/2 (-z/EI) sum P / v)"
                )
            if "unloaded_rms" in m:
                out.append(
                    f"- independent simply supported spans forbid strain with no axle on the "
                    f"span ({m['unloaded_samples']} samples): RMS {m['unloaded_rms']:.3g} "
                    f"measured, {s['unloaded_rms']:.3g} model"
                )
    return out


def markdown(report: LoopReport, figures: dict[str, str]) -> str:
    """The text of ``report.md``."""
    ds = report.dataset
    out = [
        f"# Measured-data loop: {ds.name}",
        "",
        f"Verdict: **{report.verdict}**. {len(ds.passages)} passage(s), channels "
        + ", ".join(ds.channel_names)
        + f"; {report.form} comparison "
        + ("(the track profile is known)" if report.form == "time" else "(profile unknown)")
        + f"; {report.simulations} simulations.",
        "",
        f"Error: {ERROR_DEFINITION[report.form]}.",
        "",
        "## Error before and after",
        "",
        "| passage | channel | before | after |",
        "|---|---|---|---|",
    ]
    for p, before in report.error_before_by_passage.items():
        after = report.error_after_by_passage.get(p, {})
        for ch, e in before.items():
            out.append(f"| {p} | {ch} | {e:.4g} | {after.get(ch, float('nan')):.4g} |")
    for ch, e in report.error_before.items():
        out.append(f"| all | {ch} | {e:.4g} | {report.error_after.get(ch, float('nan')):.4g} |")
    out += _registration_and_holdouts(report)
    out += ["", "## Effects added", ""]
    if not report.effects:
        out.append("None.")
    for e in report.effects:
        unc = e.uncertainty
        pars = "; ".join(
            f"{k} = {_fmt(v)}" + (f" ± {_fmt(unc[k])}" if k in unc else "")
            for k, v in e.parameters.items()
        )
        out.append(f"- `{e.candidate.effect}` on `{e.candidate.target or 'model'}`: {pars}")
        if e.candidate.why:
            out.append(f"  - signature: {e.candidate.why}")
        if e.held_out:
            out.append(
                "  - leave-one-passage-out gains of |r|²: "
                + ", ".join(f"{g:.3g}" for g in e.held_out)
            )
        if e.refit:
            out.append(
                f"  - fitted together with the effects before it (joint refit): e_all "
                f"{e.refit['e_all']['before']:.4g} (each effect fitted with the earlier ones "
                f"held) -> {e.refit['e_all']['after']:.4g}; "
                + "; ".join(
                    f"`{r['effect']}` {_fmt(r['before'])} -> {_fmt(r['after'])}"
                    for r in e.refit["effects"]
                )
            )
    out += ["", "## Candidates rejected", ""]
    if not report.rejected:
        out.append("None.")
    for r in report.rejected:
        out.append(f"- `{r.label}`: {r.reason}")
    out += [
        "",
        "## Chance level",
        "",
        f"The largest improvement of |r|² that a screened candidate makes on clean synthetic "
        f"passages (the model plus fresh noise draws), times the margin: {report.threshold:.3g}; "
        f"measured false-addition rate on those draws: {report.false_addition_rate:.3g}; "
        f"error of clean data ({100 * report.clean_quantile:g} %): "
        f"{report.clean_error_before:.3g} (declared model), {report.clean_error:.3g} (final).",
    ]
    if report.resolution_db is not None:
        out.append(
            f"Power level resolved to {report.resolution_db[0]:.3g} dB (sd, Fisher information "
            f"of the periodogram ordinates); smallest change the acceptance can claim "
            f"{report.resolution_db[1]:.3g} dB."
        )
    if report.unexplained:
        out += ["", "## Unexplained", ""]
        for u in report.unexplained:
            out.append("- " + ", ".join(f"{k}: {_fmt(v)}" for k, v in u.items()))
        out += _character(report)
    out += ["", "## Figures", ""]
    for title, f in figures.items():
        out.append(f"![{title}]({f})")
    out += ["", "## Log", "", "```", *report.log, "```", ""]
    return "\n".join(out)


def updated_scenario_toml(report: LoopReport, out_dir: str | Path | None = None) -> str:
    """The declared scenario file with the accepted effects' keys (per-passage parameters at
    the first passage's values; all of them listed in a comment). Files the scenario refers
    to are given relative to ``out_dir`` (where the file is written)."""
    src = Path(report.dataset.scenario)
    doc = tomllib.loads(src.read_text(encoding="utf-8"))
    if out_dir is not None:
        for table, key in (("irregularity", "file"), ("irregularity", "file_right"),
                           ("bridge", "table")):  # fmt: skip
            value = doc.get(table, {}).get(key)
            if value:
                target = (src.parent / value).resolve()
                doc[table][key] = os.path.relpath(target, Path(out_dir).resolve())
    shared = report.updated_overrides[0] if report.updated_overrides else {}
    # the keys set for the run (vbi loop --set), then the effects'
    for key, value in {**report.scenario_overrides, **shared}.items():
        table, _, sub = key.partition(".")
        if not sub:
            doc[table] = value
            continue
        doc.setdefault(table, {})
        head, _, rest = sub.partition(".")
        if rest:
            doc[table].setdefault(head, {})[rest] = value
        else:
            doc[table][head] = value
    lines = [f"# {src.name} with the effects the measured-data loop added ({report.verdict})"]
    for e in report.effects:
        lines.append(f"# {e.candidate.label}: {json.dumps(e.parameters)}")
    return "\n".join(lines) + "\n" + tomli_w.dumps(_plain(doc))


def _plain(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items() if v is not None}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if dataclasses.is_dataclass(x):
        return _plain(dataclasses.asdict(x))
    return x


def write_report(report: LoopReport, out_dir: str | Path) -> dict[str, Path]:
    """Write ``report.md``, the figures, ``findings.json`` and ``scenario_updated.toml``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures = {
        "time histories": plot_channels(report, out / "time_histories.png").name,
        "spectra": plot_channels(report, out / "spectra.png", spectra=True).name,
    }
    files = {
        "findings": out / "findings.json",
        "report": out / "report.md",
        "scenario_updated": out / "scenario_updated.toml",
    }
    files["findings"].write_text(json.dumps(report.findings(), indent=2) + "\n")
    files["report"].write_text(markdown(report, figures))
    files["scenario_updated"].write_text(updated_scenario_toml(report, out))
    files.update({k: out / v for k, v in figures.items()})
    return files
