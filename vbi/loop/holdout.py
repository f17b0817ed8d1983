"""Leave-one-channel-out: the honest hold-out of the parameters fitted per passage.

Leaving a passage out tests only the parameters shared by all passages (a passage's own
parameters must be fitted on it; ``vbi.loop.driver._held_out``). A parameter fitted per
passage, its arrival-time shift (:mod:`vbi.loop.registration`) or an effect's per-passage
value (an axle-load factor, a wheel's phase), is tested by leaving a channel out instead: it is
fitted on the passage's other channels and the left-out channel is scored with it.

- :func:`shift_holdout`: the shift registered on the other channels (no simulation);
- :func:`effect_holdout`: the effect's per-passage entries one Gauss-Newton step from the
  fit on all channels using the other channels' rows of its Jacobian (the one-step
  leave-out approximation, exact for parameters that enter linearly), the shift registered
  on the other channels, then the left-out channel simulated and scored (one simulation per
  passage and channel).

Each returns ``{passage: {channel: {"fitted_on_all": e, "held_out": e, ...}}}`` with ``e`` the
channel's error in the loop's form (:mod:`vbi.loop.residual`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from vbi.loop.effects import Candidate, layout
from vbi.loop.fit import Evaluation, FitResult, Objective

__all__ = ["effect_holdout", "shift_holdout"]


def _error(obj: Objective, p: int, data: pd.DataFrame, channel: str, shift_s: float) -> float:
    res = obj.compare(p, obj.measured[p], data, shift_s=shift_s)
    return float(res.channels[channel].error(obj.form))


def shift_holdout(
    obj: Objective, ev: Evaluation, passages: Sequence[int]
) -> dict[str, dict[str, dict[str, float]]]:
    """Each channel scored with the shift registered on the passage's other channels.

    Parameters
    ----------
    obj : Objective
        Its registered shifts (:meth:`Objective.register`) are the ones "fitted on all".
    ev : Evaluation
        The model evaluated on ``passages`` (its ``data`` are shifted, not re-simulated).
    passages : sequence of int

    Returns
    -------
    dict
        ``{passage: {channel: {"fitted_on_all", "held_out", "shift_s"}}}`` (``shift_s`` the
        shift fitted without the channel [s]); empty with one channel or no registration.
    """
    if len(obj.channels) < 2 or obj.shift_bound_s <= 0.0:
        return {}
    out: dict[str, dict[str, dict[str, float]]] = {}
    for p, data, res in zip(passages, ev.data, ev.residuals, strict=True):
        row = {}
        for ch in obj.channels:
            tau = obj.register([data], [p], leave_out=ch)[0].shift_s
            row[ch] = {
                "fitted_on_all": float(res.channels[ch].error(obj.form)),
                "held_out": _error(obj, p, data, ch, tau),
                "shift_s": tau,
            }
        out[obj.dataset.passages[p].name] = row
    return out


def _channel_rows(obj: Objective, ev: Evaluation, passages: Sequence[int]) -> dict:
    """``{(passage, channel): indices in the residual vector}`` (:meth:`Objective.vector`)."""
    out, start = {}, 0
    for p, r in zip(passages, ev.residuals, strict=True):
        for c in obj.channels:
            n = r.channels[c].n_samples if obj.form == "time" else len(r.channels[c].bands)
            out[(p, c)] = np.arange(start, start + n)
            start += n
    return out


def effect_holdout(
    obj: Objective, candidate: Candidate, passages: Sequence[int], full: FitResult
) -> dict[str, dict[str, dict[str, Any]]]:
    """Each channel scored with the candidate's per-passage entries (and the shift) fitted on
    the passage's other channels (module docstring).

    Returns
    -------
    dict
        ``{passage: {channel: {"fitted_on_all", "held_out", "parameters"}}}``; empty when the
        candidate has no per-passage parameter, one channel, or no Jacobian.
    """
    passages = list(passages)
    n = len(obj.dataset.passages)
    ent = layout(candidate, n)
    if len(obj.channels) < 2 or full.jac is None or all(own is None for _, own in ent):
        return {}
    rows = _channel_rows(obj, full.evaluation, passages)
    r, jac = full.evaluation.vector, full.jac
    lo, hi = np.array([p.lower for p, _ in ent]), np.array([p.upper for p, _ in ent])
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for k, p in enumerate(passages):
        own = np.array([o == p for _, o in ent])
        row: dict[str, dict[str, Any]] = {}
        for ch in obj.channels:
            train = np.concatenate([rows[(p, c)] for c in obj.channels if c != ch])
            x = full.x.copy()
            if own.any():
                step, *_ = np.linalg.lstsq(jac[np.ix_(train, own)], -r[train], rcond=None)
                x[own] = np.clip(x[own] + step, lo[own], hi[own])
            data = obj.sim.run(obj.jobs(candidate, x, [p]))[0]
            tau = obj.register([data], [p], leave_out=ch)[0].shift_s
            names = [f"{q.name}" for q, o in ent if o == p]
            row[ch] = {
                "fitted_on_all": float(full.evaluation.residuals[k].channels[ch].error(obj.form)),
                "held_out": _error(obj, p, data, ch, tau),
                "parameters": dict(zip(names, map(float, x[own]), strict=True)),
            }
        out[obj.dataset.passages[p].name] = row
    return out
