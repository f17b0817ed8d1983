"""Prediction on passages the fit did not see: the updated model of one loop applied to another
dataset's passages, with only their per-passage nuisance parameters fitted.

:func:`predict` takes a :class:`vbi.loop.driver.LoopReport` (the loop on dataset A) and a
dataset B (its own declared ``scenario.toml``, usually the same model). On B's passages it
evaluates

- the declared model, each passage registered in time (:mod:`vbi.loop.registration`);
- the updated model: A's accepted effects in order, their shared parameters at A's fitted
  values, held; their per-passage parameters (an axle-load factor, a wheel's phase) fitted on
  B's passages from their start (``fit`` with only those entries free); every passage
  registered again after each effect.

Nothing shared is fitted on B, so B's error is a prediction. Both errors are reported per
passage and channel (:func:`vbi.loop.residual.error_table`, the loop's error form).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vbi.loop.dataset import Dataset, load_dataset
from vbi.loop.driver import LoopReport, _register
from vbi.loop.effects import expand, layout
from vbi.loop.fit import Evaluation, Objective, fit
from vbi.loop.passages import Job, PassageSimulator
from vbi.loop.report import _plain
from vbi.loop.residual import error_table
from vbi.overrides import apply_overrides
from vbi.scenario import load_scenario

__all__ = ["Prediction", "predict"]


@dataclass
class Prediction:
    """Errors of the declared and the updated model on another dataset's passages.

    Attributes
    ----------
    dataset : Dataset
        The dataset predicted (B).
    source : str
        Name of the dataset the effects were fitted on (A).
    form : str
        ``"time"`` or ``"spectral"``.
    declared, updated : dict
        ``{passage or "all": {channel or "all": error}}``.
    time_shift_declared, time_shift_updated : dict
        Registered shift of each passage [s] with each model.
    nuisance : list of dict
        Per effect: ``{"effect", "shared", "per_passage"}``, the values used on B.
    simulations : int
    """

    dataset: Dataset
    source: str
    form: str
    declared: dict[str, dict[str, float]]
    updated: dict[str, dict[str, float]]
    time_shift_declared: dict[str, float]
    time_shift_updated: dict[str, float]
    nuisance: list[dict[str, Any]] = field(default_factory=list)
    simulations: int = 0
    declared_eval: Evaluation | None = None
    updated_eval: Evaluation | None = None

    def findings(self) -> dict[str, Any]:
        """The ``prediction.json`` document."""
        return {
            "dataset": self.dataset.name,
            "fitted_on": self.source,
            "form": self.form,
            "error_declared": self.declared,
            "error_updated": self.updated,
            "time_shift_declared_s": self.time_shift_declared,
            "time_shift_updated_s": self.time_shift_updated,
            "nuisance": self.nuisance,
            "simulations": self.simulations,
        }

    def write(self, out_dir: str | Path) -> dict[str, Path]:
        """Write ``prediction.json`` and ``prediction.md`` into ``out_dir``."""
        out = Path(out_dir)
        files = {"prediction": out / "prediction.json", "prediction_report": out / "prediction.md"}
        files["prediction"].write_text(json.dumps(_plain(self.findings()), indent=2) + "\n")
        files["prediction_report"].write_text(self.markdown())
        return files

    def markdown(self) -> str:
        """The text of ``prediction.md``."""
        out = [
            f"# Prediction: {self.dataset.name} with the model updated on {self.source}",
            "",
            "Only per-passage nuisance parameters (arrival time; per-passage effect "
            "parameters) are fitted on these passages; shared parameters are those fitted on "
            f"{self.source}. Error form: {self.form}.",
            "",
            "| passage | channel | declared | updated |",
            "|---|---|---|---|",
        ]
        for p, row in self.declared.items():
            for ch, e in row.items():
                out.append(f"| {p} | {ch} | {e:.4g} | {self.updated[p][ch]:.4g} |")
        for n in self.nuisance:
            out.append("")
            out.append(f"- `{n['effect']}`: shared {n['shared']}, per passage {n['per_passage']}")
        return "\n".join(out) + "\n"


def _table(ev: Evaluation, form: str) -> dict[str, dict[str, float]]:
    t = error_table(ev.residuals, form)
    return {str(p): {str(c): float(t.loc[p, c]) for c in t.columns} for p in t.index}


def predict(
    report: LoopReport,
    other: str | Path | Dataset,
    *,
    workers: int | None = None,
    log: Callable[[str], None] | None = None,
) -> Prediction:
    """Apply ``report``'s accepted effects to the passages of ``other`` (module docstring).

    Parameters
    ----------
    report : LoopReport
        From :func:`vbi.loop.driver.run_loop` on dataset A.
    other : path or Dataset
        Dataset B (its channels must include A's effect targets, e.g. a sensor's channel).
    workers : int, optional
        Worker processes (default: the machine's cores).
    log : callable, optional
        Receives progress lines.
    """
    say = log or (lambda _m: None)
    ds = other if isinstance(other, Dataset) else load_dataset(other)
    # the numerics set on A's declared scenario (vbi loop --set) hold for B's too
    scenario = apply_overrides(load_scenario(ds.scenario), report.scenario_overrides)
    form = report.form
    sim = PassageSimulator(scenario, ds, workers=workers or os.cpu_count() or 1)
    sim.check()
    obj = Objective(sim, form)
    passages = list(range(len(ds.passages)))
    names = [p.name for p in ds.passages]
    try:
        declared = _register(obj, obj.evaluate(None, None, passages), passages, say)
        shift_declared = dict(zip(names, obj.shift_s, strict=True))
        current = declared
        nuisance = []
        n = len(passages)
        for e in report.effects:
            c = e.candidate
            ent = layout(c, n)
            x0 = np.array([e.parameters[p.name] if own is None else p.start for p, own in ent])
            free = np.array([own is not None for _, own in ent])
            x = fit(obj, c, passages, x0=x0, free=free).x if free.any() else x0
            values = expand(c, x, n)
            sim.accept([c.overrides(values[p], sim.scenario_for(Job(p))) for p in passages])
            current = _register(obj, obj.evaluate(None, None, passages), passages, say)
            per = {}
            for i, (p, own) in enumerate(ent):
                if own is not None:
                    per.setdefault(p.name, {})[names[own]] = float(x[i])
            shared = {p.name: float(x[i]) for i, (p, own) in enumerate(ent) if own is None}
            nuisance.append({"effect": c.label, "shared": shared, "per_passage": per})
            say(f"predict {ds.name}: {c.label} shared {shared}, per passage {per}")
        pred = Prediction(
            dataset=ds,
            source=report.dataset.name,
            form=form,
            declared=_table(declared, form),
            updated=_table(current, form),
            time_shift_declared=shift_declared,
            time_shift_updated=dict(zip(names, obj.shift_s, strict=True)),
            nuisance=nuisance,
            simulations=sim.simulations,
            declared_eval=declared,
            updated_eval=current,
        )
        say(
            f"predict {ds.name}: e_all declared {pred.declared['all']['all']:.4g}, updated "
            f"{pred.updated['all']['all']:.4g}"
        )
        return pred
    finally:
        sim.close()
