"""The measured-data loop: baseline, diagnosis, fit, decision, greedy repetition.

:func:`run_loop` simulates every passage of a dataset with the declared model, measures the
residual (:mod:`vbi.loop.residual`), reads its signatures (:mod:`vbi.loop.signatures`), ranks
the catalogue's candidates (:mod:`vbi.loop.effects`) by the actual fraction of the residual
one safe Gauss-Newton step of each explains (:func:`vbi.loop.fit.safe_step`; from the best of
its starts: a parameter that sets a natural frequency, a bridge stiffness or mass factor or the
contact's ``k2``, tries several, since one step from its null value cannot see a shifted
resonance), in the signatures' order until :func:`screen_stop` ends the screening, fits the best few
(:mod:`vbi.loop.fit`) and accepts one only when

1. its fit lowers the error of passages it was not fitted on (leave one passage out: the shared
   parameters fitted on the other passages, only the held-out passage's own parameters, such as
   a wheel's phase, fitted on it); an effect with only per-passage parameters (axle-load
   factors), which leaving a passage out cannot test, must lower the error of channels left
   out instead (fitted on the passage's other channels, :mod:`vbi.loop.holdout`);
2. a parameter with a null value is away from it by more than twice its uncertainty;
3. the improvement exceeds what clean data shows by chance: the largest improvement any screened
   candidate makes on clean synthetic passages (the current model plus fresh sensor-noise draws
   and, with an unknown profile, fresh irregularity draws), times a margin, and a floor of
   practical size; with the profile unknown and a band-local excess past its gate
   (:mod:`vbi.loop.band_excess`), a fit that removes the band passes this test on that
   evidence instead (``_band_evidence``).

It then adds the effect to the model and looks for the next one; it stops when none passes or
the error is at the level of clean data. The verdict follows the calibration (issue 21): the
*clean-data level* is the ``clean_quantile`` quantile (95 %) of the same error measure on clean
synthetic passages of the current model (time form: the model plus sensor noise only; whittle
form: fresh profile draws plus noise, against the model's expected spectrum), per dataset and
form. The verdict is ``clean`` (nothing added and ``e_all`` before within the declared model's
clean-data level), ``explained`` (effects added, and ``e_all`` after within the final model's
clean-data level, or above it with no structure left: no line family and no impulsive channel
on a channel whose error is above that level) or ``unexplained`` (anything else: what the
signature stage saw of the remaining residual is listed: lines with their channels and whether
they scale with speed, impulsive channels, channels above the clean level with their worst
band).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import norm

from vbi.loop.band import band_limit, lowpass
from vbi.loop.band_excess import GATE_SHARE, BandGate, band_family, band_gate, window_score
from vbi.loop.character import describe
from vbi.loop.dataset import Dataset, load_dataset
from vbi.loop.effects import Candidate, candidates, expand, layout, vehicle_model
from vbi.loop.fit import (
    Evaluation,
    FitResult,
    Objective,
    effect_vector,
    fit,
    joint_candidate,
    safe_step,
    screen,
)
from vbi.loop.holdout import effect_holdout, shift_holdout
from vbi.loop.passages import Job, PassageSimulator
from vbi.loop.residual import PassageResidual, combined_error
from vbi.loop.signatures import Signatures, compute_signatures
from vbi.loop.whittle import SMOOTH_BINS, level_resolution, residual_slopes, with_level
from vbi.overrides import apply_overrides
from vbi.scenario import Scenario, load_scenario
from vbi.systems.linear_vehicle import LinearVehicleModel


@dataclass
class AcceptedEffect:
    """An effect added to the model, with its fitted values."""

    candidate: Candidate
    parameters: dict[str, Any]
    uncertainty: dict[str, Any]
    improvement: float
    held_out: list[float]
    overrides: list[dict]
    #: leave-one-channel-out of its per-passage parameters (:func:`vbi.loop.holdout.effect_holdout`)
    held_out_channels: dict[str, Any] = field(default_factory=dict)
    #: leave-one-passage-out per held-out passage: the shared parameters fitted without it
    #: (``parameters``) and its error per channel without and with the effect (``error``;
    #: after a joint refit also ``declared``, the declared model's)
    held_out_passages: dict[str, Any] = field(default_factory=dict)
    #: the joint refit of the effects accepted before it together with it (empty for the
    #: first): ``effects`` (each one's ``before``, its value in the greedy sequence, and
    #: ``after``), ``e_all`` before and after
    refit: dict[str, Any] = field(default_factory=dict)
    #: what resolved it beyond chance: ``"gain"`` (its gain past the chance threshold and
    #: ``e_all`` down by ``min_improvement``), or the band-local excess its fit removed
    #: (``_band_evidence``)
    evidence: str = "gain"


@dataclass
class Rejected:
    """A candidate fitted and not added, and why."""

    label: str
    reason: str
    improvement: float


@dataclass
class LoopReport:
    """What :func:`run_loop` found (``findings()`` is the ``findings.json`` contract)."""

    dataset: Dataset
    scenario: Scenario
    form: str
    verdict: str
    effects: list[AcceptedEffect]
    rejected: list[Rejected]
    error_before: dict[str, float]
    error_after: dict[str, float]
    error_before_by_passage: dict[str, dict[str, float]]
    error_after_by_passage: dict[str, dict[str, float]]
    unexplained: list[dict[str, Any]]
    threshold: float
    false_addition_rate: float
    clean_error: float
    simulations: int
    before: list[Evaluation] = field(default_factory=list)
    after: list[Evaluation] = field(default_factory=list)
    log: list[str] = field(default_factory=list)
    updated_overrides: list[dict] = field(default_factory=list)
    #: keys set on the declared scenario for this run (``vbi loop --set``), under the effects
    scenario_overrides: dict[str, Any] = field(default_factory=dict)
    #: registered arrival-time shift of each passage [s] and its bound (0: not registered)
    time_shift_s: dict[str, float] = field(default_factory=dict)
    time_shift_max_s: float = 0.0
    #: the shift's leave-one-channel-out (:func:`vbi.loop.holdout.shift_holdout`)
    shift_held_out: dict[str, Any] = field(default_factory=dict)
    #: unexplained: the residual's character per passage (:func:`vbi.loop.character.describe`)
    character: dict[str, Any] = field(default_factory=dict)

    def held_out(self) -> dict[str, Any]:
        """Both hold-outs: leave-one-passage-out gains of each effect's shared parameters,
        leave-one-channel-out errors of the per-passage ones (shift, effect entries)."""
        names = [p.name for p in self.dataset.passages]
        return {
            "time_shift": self.shift_held_out,
            "effects": [
                {
                    "effect": e.candidate.label,
                    "passages": dict(zip(names, e.held_out, strict=False)),
                    "channels": e.held_out_channels,
                    "without_each_passage": e.held_out_passages,
                }
                for e in self.effects
            ],
        }

    #: the quantile of the clean-data errors that sets the clean-data level
    clean_quantile: float = 0.95
    #: the clean-data level of the declared model (``clean_error`` is the final model's)
    clean_error_before: float = math.nan
    #: whittle form: ``(sd, smallest detectable change)`` of the signal's power level [dB]
    resolution_db: tuple[float, float] | None = None

    def findings(self) -> dict[str, Any]:
        """The ``findings.json`` document."""
        return {
            "verdict": self.verdict,
            "effects": [
                {
                    "effect": e.candidate.effect,
                    "target": e.candidate.target,
                    "parameters": e.parameters,
                    "uncertainty": e.uncertainty,
                    "refit": e.refit,
                    "evidence": e.evidence,
                }
                for e in self.effects
            ],
            "error_before": self.error_before,
            "error_after": self.error_after,
            "unexplained": self.unexplained,
            "rejected": [
                {"candidate": r.label, "reason": r.reason, "improvement": r.improvement}
                for r in self.rejected
            ],
            "form": self.form,
            "error_definition": ERROR_DEFINITION[self.form],
            "threshold": self.threshold,
            "false_addition_rate": self.false_addition_rate,
            "clean_quantile": self.clean_quantile,
            "clean_error_before": self.clean_error_before,
            "clean_error_after": self.clean_error,
            "resolution_db": None
            if self.resolution_db is None
            else {"sd": self.resolution_db[0], "detectable": self.resolution_db[1]},
            "expected_spectrum": EXPECTED_SPECTRUM.get(self.form, ""),
            "simulations": self.simulations,
            "scenario_overrides": self.scenario_overrides,
            "time_shift_s": self.time_shift_s,
            "time_shift_max_s": self.time_shift_max_s,
            "held_out": self.held_out(),
            "character": self.character,
        }


ERROR_DEFINITION = {
    "time": "e^2 = (<(m - s)^2> - sigma^2) / (<m^2> - sigma^2) per channel over all passages "
    "(m measured, s model, sigma the channel's sensor noise); 'all' = sqrt(mean over channels "
    "of e^2)",
    "spectral": "e^2 = sum_b (sqrt(P_m - P_noise) - sqrt(P_s))^2 / sum_b (P_m - P_noise) over "
    "third-octave band powers per channel and all passages; 'all' = sqrt(mean over channels "
    "of e^2)",
    "whittle": "e^2 = mean_k d_k less its mean on clean draws (calibrated), d_k the F(2, nu) "
    "Whittle deviance of u_k = I_k / S_k, the Hann-tapered periodogram of the record over the "
    "model's expected spectrum (every other ordinate where the record is above its noise), per "
    "channel over all passages; about (log of the power ratio)^2; 'all' = sqrt(mean over "
    "channels of e^2)",
}

#: where the model's expected spectrum comes from, per form (the same for every channel)
EXPECTED_SPECTRUM = {
    "whittle": "ensemble: the mean of the model's periodograms over profile draws (fixed "
    f"seeds), smoothed over {2 * SMOOTH_BINS + 1} Fourier frequencies, plus the white noise "
    "spectrum; every channel",
}


def _speeds(ds: Dataset, sim: PassageSimulator) -> dict[str, float]:
    return {p.name: sim.scenario_for(Job(i)).vehicle.speed_mps for i, p in enumerate(ds.passages)}


def _wheel_radius(scenario: Scenario) -> float:
    r = scenario.vehicle.parameters.get("wheel_radius_m")
    if r is None:
        model = vehicle_model(scenario)
        r = getattr(model, "wheel_radius_m", None)
    return float(r) if r is not None else 0.46


def _pooled_sq(residuals: list[PassageResidual], form: str) -> dict[str, float]:
    """Unclipped pooled ``e_c^2`` per channel (the duration-weighted sums of
    :func:`vbi.loop.residual.error_table`)."""
    out = {}
    for c in residuals[0].channels:
        parts = [(r.channels[c].duration_s, *r.channels[c]._parts(form)) for r in residuals]
        num = sum(t * a for t, a, _ in parts)
        den = sum(t * b for t, _, b in parts)
        out[c] = num / den if den > 0 else math.nan
    return out


def _errors(
    residuals: list[PassageResidual], form: str, offsets: dict[str, float] | None = None
) -> dict[str, float]:
    """The report's errors; in the whittle form, with ``offsets`` (the clean records' mean
    ``e_c^2`` per channel, calibrated) taken off each channel's ``e_c^2``: a channel whose
    response is mostly deterministic (a bridge under its moving load) has ordinates that
    scatter less than exponential ones, and would otherwise pull ``e_all`` down."""
    if form != "whittle" or not offsets:
        return {k: float(v) for k, v in combined_error(residuals, form).items()}
    e2 = {c: v - offsets.get(c, 0.0) for c, v in _pooled_sq(residuals, form).items()}
    out = {c: math.sqrt(max(v, 0.0)) if math.isfinite(v) else math.nan for c, v in e2.items()}
    finite = [v for v in e2.values() if math.isfinite(v)]
    out["all"] = math.sqrt(max(float(np.mean(finite)), 0.0)) if finite else math.nan
    return out


#: clean profile draws of the calibration in the profile-unknown forms
CLEAN_PROFILE_DRAWS = 8


class _Calibration:
    """Chance improvements on clean synthetic passages (module docstring, test 3)."""

    def __init__(self, obj: Objective, base: Evaluation, rng: np.random.Generator, draws: int):
        self.obj, self.base, self.rng, self.draws = obj, base, rng, draws
        self.residual_sets: list[list[PassageResidual]] = []
        self.vectors = self._clean_vectors()

    def _clean_vectors(self) -> list[np.ndarray]:
        """Residual vectors of clean synthetic passages against the current model."""
        obj, ds = self.obj, self.obj.dataset
        out = []
        if obj.form == "time":
            # the model plus sensor noise: the residual is the noise, weighted as r
            for _ in range(self.draws):
                parts = []
                for r in self.base.residuals:
                    n_ch = len(obj.channels)
                    counts = {c: sum(x.channels[c].n_samples for x in self.base.residuals)
                              for c in obj.channels}  # fmt: skip
                    for c in obj.channels:
                        n = r.channels[c].n_samples
                        w = 1.0 / math.sqrt(n_ch * counts[c] * obj.power[c])
                        parts.append(w * obj.noise[c] * _in_band(self.rng.standard_normal(n),
                                                                 obj.cutoffs[c], r))  # fmt: skip
                out.append(np.concatenate(parts))
            return out
        # unknown profile: fresh irregularity draws of the current model (other seeds than the
        # whittle form's ensemble), with noise, against the current model
        sim = obj.sim
        k = max(2, min(self.draws, CLEAN_PROFILE_DRAWS))
        passages = list(range(len(ds.passages)))
        bands = [
            {c: cr.whittle.frequency_hz for c, cr in r.channels.items() if cr.whittle is not None}
            for r in self.base.residuals
        ]
        for d in range(k):
            seed = int(sim.scenario.irregularity.seed) + 7919 * (d + 1)
            jobs = [Job(i, (("irregularity.seed", seed),)) for i in passages]
            data = sim.run(jobs)
            frames = []
            for p, dd in zip(ds.passages, data, strict=True):
                t = p.data.index.to_numpy(float)
                fake = {}
                for c in obj.channels:
                    col = obj.columns[c]
                    y = np.interp(t, dd.index.to_numpy(float), dd[col].to_numpy(float))
                    fake[c] = y + obj.noise[c] * self.rng.standard_normal(t.size)
                frames.append(band_limit(pd.DataFrame(fake, index=p.data.index), obj.cutoffs))
            # on the record's ordinates: the same measure, and its rows match the Jacobians'
            res = obj.residuals(self.base.data, passages, measured=frames, bands=bands)
            out.append(obj.vector(res))
            self.residual_sets.append(res)
        return out

    def chance(
        self, jacobians: list[np.ndarray], at: Sequence[Evaluation | None] | None = None
    ) -> np.ndarray:
        """Per clean draw: the largest improvement ``|P_J r|^2`` over the candidates.

        The time form projects every draw on the record's Jacobian (its rows do not depend on
        the record: the residual is linear in the model). In the whittle form a row is ``g(u_k)
        s_k`` (:func:`vbi.loop.whittle.residual_slopes`), ``g`` at the record's ratio
        ``u_k``: a clean draw is projected on its *own* Jacobian, the rows rescaled by ``g`` at
        the draw's ratio over ``g`` at the record's, both on the spectrum the Jacobian was
        taken at (``at``, one :class:`vbi.loop.fit.Evaluation` per Jacobian; default the
        current model). On the record's rows the projection of a clean draw, whose signed
        roots have a non-zero mean (-0.34 for exponential ordinates), gains about 0.1 of
        ``|r|^2`` whatever the number of ordinates; on its own, ``(sum_k (u_k - 1) s_k)^2``
        over ``sum_k g_k^2 s_k^2`` (``r g = -(u - 1)`` exactly for exponential ordinates, of
        mean zero: the score), which falls as one over the ordinates.
        """
        best = np.zeros(len(self.vectors))
        for j, jac in enumerate(jacobians):
            if jac.size == 0 or not np.any(jac):
                continue
            scales = self._row_scales(None if at is None else at[j])
            q = None if scales else np.linalg.qr(jac)[0]
            for i, v in enumerate(self.vectors):
                if v.size != jac.shape[0]:
                    continue
                if scales:
                    q = np.linalg.qr(scales[i][:, None] * jac)[0]
                proj = q.T @ v
                best[i] = max(best[i], float(proj @ proj))
        return best

    def _row_scales(self, ev: Evaluation | None) -> list[np.ndarray]:
        """Whittle form: per clean draw, ``g(I_draw / S) / g(I_record / S)`` on the rows of
        :meth:`vbi.loop.fit.Objective.vector`, ``S`` the expected spectrum of ``ev`` (``[]``
        in the other forms)."""
        if self.obj.form != "whittle" or not self.residual_sets:
            return []
        ev = ev or self.base
        terms = [r.channels[c].whittle for r in ev.residuals for c in self.obj.channels]
        rec = np.concatenate([t.slopes for t in terms])
        out = []
        for res in self.residual_sets:
            draw = np.concatenate(
                [
                    residual_slopes(d.periodogram, t.expected, t.dof)
                    for d, t in zip(
                        (r.channels[c].whittle for r in res for c in self.obj.channels),
                        terms,
                        strict=True,
                    )
                ]
            )
            out.append(draw / np.where(rec < 0.0, rec, -1.0))
        return out

    def offsets(self) -> dict[str, float] | None:
        """Whittle form: the clean draws' mean unclipped ``e_c^2`` per channel."""
        if self.obj.form != "whittle" or not self.residual_sets:
            return None
        sets = [_pooled_sq(res, "whittle") for res in self.residual_sets]
        return {c: float(np.nanmean([s[c] for s in sets])) for c in sets[0]}

    def clean_errors(self) -> np.ndarray:
        """``e_all^2`` (the report's error) of each clean draw against the current model."""
        if self.obj.form != "time":
            off = self.offsets()
            return np.array(
                [_errors(res, self.obj.form, off)["all"] ** 2 for res in self.residual_sets]
            )
        return np.array([float(v @ v) for v in self.vectors]) - self._noise_floor()

    def _noise_floor(self) -> float:
        if self.obj.form != "time":
            return 0.0
        return float(
            np.mean([self.obj.noise[c] ** 2 / self.obj.power[c] for c in self.obj.channels])
        )


def _in_band(noise: np.ndarray, cutoff: float | None, r: PassageResidual) -> np.ndarray:
    """Unit white noise through the channel's low-pass, rescaled to unit variance (the noise
    level is measured in the compared band)."""
    if cutoff is None:
        return noise
    y = lowpass(noise, r.aligned.sample_rate_hz, cutoff)
    return y / max(float(np.std(y)), 1e-300)


def _register(obj: Objective, ev: Evaluation, passages: list[int], note) -> Evaluation:
    """Fit every passage's arrival-time shift first (no simulation) and re-evaluate."""
    if obj.shift_bound_s <= 0.0:
        return ev
    regs = obj.register(ev.data, passages)
    note(
        f"time registration (|shift| <= {obj.shift_bound_s:g} s): "
        + ", ".join(
            f"{obj.dataset.passages[p].name} {g.shift_s:+.5f} s"
            + (" (at bound)" if g.at_bound else "")
            for p, g in zip(passages, regs, strict=True)
        )
    )
    return obj.evaluate(None, None, passages)


def check_loop_settings(
    *,
    workers: int | None = None,
    max_effects: int = 2,
    max_candidates: int = 3,
    calibration_draws: int = 200,
    margin: float = 3.0,
) -> None:
    """Refuse a loop setting outside its range, naming it (before any simulation).

    Raises
    ------
    ValueError
        ``workers`` (``--workers``) not a positive integer, ``max_effects``
        (``--max-effects``) negative, ``max_candidates`` below 1, ``calibration_draws``
        below 2 (a quantile needs draws), or ``margin`` not positive.
    """
    # (name, value, least allowed, integer); None: the default (workers: the cores)
    checks = (
        ("workers (--workers)", workers, 1, True),
        ("max_effects (--max-effects)", max_effects, 0, True),
        ("max_candidates", max_candidates, 1, True),
        ("calibration_draws", calibration_draws, 2, True),
        ("margin", margin, 0, False),
    )
    for name, value, least, integer in checks:
        if value is None:
            continue
        kind = int | np.integer if integer else int | float | np.number
        ok = isinstance(value, kind) and not isinstance(value, bool)
        if not ok or (value < least if integer else not value > least):
            allowed = f"an integer >= {least}" if integer else f"a number > {least}"
            raise ValueError(f"{name} = {value!r}: allowed {allowed}")


def run_loop(
    dataset: str | Path | Dataset,
    *,
    workers: int | None = None,
    max_effects: int = 2,
    max_candidates: int = 3,
    calibration_draws: int = 200,
    margin: float = 3.0,
    min_improvement: float = 0.02,
    seed: int = 0,
    clean_quantile: float = 0.95,
    form: str | None = None,
    log: Callable[[str], None] | None = None,
    scenario_overrides: dict[str, Any] | None = None,
    joint_refit: bool = True,
) -> LoopReport:
    """Run the measured-data loop on ``dataset`` (a folder or a loaded :class:`Dataset`).

    Parameters
    ----------
    dataset : path or Dataset
        The dataset folder (``dataset.toml``; :func:`vbi.loop.dataset.load_dataset`).
    workers : int, optional
        Worker processes for the simulations (default: the machine's cores).
    max_effects : int
        Effects added at most (greedy).
    max_candidates : int
        Candidates fitted per round (the best screened ones).
    calibration_draws : int
        Clean synthetic draws for the chance threshold.
    margin : float
        Threshold = margin x the largest chance improvement of the clean draws.
    min_improvement : float
        Floor of practical size on the fall of ``e_all`` (absolute).
    seed : int
        Seed of the synthetic noise draws.
    clean_quantile : float
        Quantile of the clean-data errors that sets the clean-data level of the verdict.
    form : {"time", "whittle", "spectral"}, optional
        The comparison (default ``"time"`` with the track profile known, ``"whittle"`` with
        only its PSD declared; ``"spectral"``, third-octave band powers, on request).
    log : callable, optional
        Receives one line per step (progress).
    scenario_overrides : dict, optional
        Dotted keys set on the declared scenario before anything runs (``vbi loop --set``:
        e.g. the integrator or the number of modes of a read-only dataset's scenario); they
        are part of the declared model and of ``scenario_updated.toml``.
    joint_refit : bool
        From the second effect on, fit each candidate together with the effects accepted
        before it (all their parameters from their current values, within their bounds;
        :func:`vbi.loop.fit.joint_candidate`) and judge it by that joint fit: effects that
        interact (a continuity and a load spread both lower the peak moment) bias each other
        when each is fitted with the earlier ones held. ``False``: the greedy sequence alone.
    """
    check_loop_settings(
        workers=workers,
        max_effects=max_effects,
        max_candidates=max_candidates,
        calibration_draws=calibration_draws,
        margin=margin,
    )
    say = log or (lambda _msg: None)
    ds = dataset if isinstance(dataset, Dataset) else load_dataset(dataset)
    overrides = dict(scenario_overrides or {})
    scenario = apply_overrides(load_scenario(ds.scenario), overrides)
    unknown = scenario.irregularity.kind == "psd"
    form = form or ("whittle" if unknown else "time")
    if form not in ERROR_DEFINITION or (form == "time") == unknown:
        allowed = "'whittle' or 'spectral'" if unknown else "'time'"
        raise ValueError(
            f"form = {form!r}: allowed {allowed} (the track profile is "
            f"{'unknown' if unknown else 'known'})"
        )
    if not 0.5 <= clean_quantile < 1.0:
        raise ValueError(f"clean_quantile = {clean_quantile!r}: allowed 0.5 <= q < 1")
    n_workers = workers or os.cpu_count() or 1
    sim = PassageSimulator(scenario, ds, workers=n_workers)
    sim.check()  # every passage can run, before the first simulation
    obj = Objective(sim, form)
    rng = np.random.default_rng(seed)
    passages = list(range(len(ds.passages)))
    lines: list[str] = []
    declared = [dict(a) for a in sim.accepted]  # the declared model's (no effect)

    def note(msg: str) -> None:
        lines.append(msg)
        say(msg)

    try:
        base = _register(obj, obj.evaluate(None, None, passages), passages, note)
        before = [base]
        error_before = _errors(base.residuals, form)
        by_passage_before = {r.passage: _errors([r], form) for r in base.residuals}
        note(f"baseline ({form} form): e_all = {error_before['all']:.4g}")
        accepted: list[AcceptedEffect] = []
        rejected: list[Rejected] = []
        current = base
        threshold, false_rate, clean_err = 0.0, 0.0, 0.0
        offsets: dict[str, float] | None = None
        clean_before = math.nan
        radius = _wheel_radius(scenario)
        resolution, gate, level_chance = None, 0.0, 0.0
        band: BandGate | None = None
        for round_ in range(max_effects + 1):
            cal = _Calibration(obj, current, rng, calibration_draws)
            clean_e2 = cal.clean_errors()
            clean_err = float(np.sqrt(max(np.quantile(clean_e2, clean_quantile), 0.0)))
            offsets = cal.offsets()
            if form == "whittle":  # |r|^2 of clean records (deterministic channels: below 2 gamma)
                obj.noise_floor = float(np.mean([float(v @ v) for v in cal.vectors]))
            if round_ == 0:
                clean_before = clean_err
                if offsets is not None:
                    error_before = _errors(base.residuals, form, offsets)
                    by_passage_before = {
                        r.passage: _errors([r], form, offsets) for r in base.residuals
                    }
            if round_ == 0 and form == "whittle":
                # the gates a level change must pass: its e_all^2 past the clean draws'
                # quantile (their mean is 0: the offsets), and its gain past the chance
                # threshold, here the level direction's own (margin x its largest chance gain)
                gate = float(np.quantile(clean_e2, clean_quantile))
                level_chance = margin * float(np.max(cal.chance([level_direction(obj, base)])))
                resolution = _stated_resolution(obj, base, gate, level_chance, note)
            e_now = _errors(current.residuals, form, offsets)["all"]
            note(
                f"clean-data level ({100 * clean_quantile:g} % of {clean_e2.size} clean draws): "
                f"{clean_err:.4g}; e_all = {e_now:.4g}"
            )
            band = _band(obj, current, cal, clean_quantile)
            if band is not None:
                note(f"band-local excess: {band.describe()}")
            if round_ == max_effects:
                break
            if e_now <= clean_err and not (band and band.significant):
                note(f"e_all = {e_now:.4g} is at the level of clean data ({clean_err:.3g})")
                break
            if e_now <= clean_err:
                note(
                    f"e_all = {e_now:.4g} is within the level of clean data ({clean_err:.3g}), "
                    f"but a band is not: {band.describe()}: screening"
                )
            sig = compute_signatures(current.residuals, _speeds(ds, sim), radius, form=form)
            if band is not None and band.significant:  # its window: evidence of a mode
                sig = replace(sig, families=[*sig.families, band_family(band, _speeds(ds, sim))])
            cands = candidates(sim.scenario_for(Job(0)), ds, sig, known_profile=(form == "time"))
            done = {a.candidate.label for a in accepted}
            cands = [c for c in cands if c.label not in done]
            r_null = current.vector
            base = float(r_null @ r_null) - obj.noise_floor
            pending, screened, fitted, found = list(cands), [], 0, None
            chance = np.zeros(len(cal.vectors))
            while found is None:
                while pending:  # in the signatures' order, up to a clear winner
                    c = pending.pop(0)
                    try:
                        frac, x1, jac, ev0 = screen(obj, c, passages, r_null)
                    except Exception as exc:  # noqa: BLE001 - a candidate that cannot run is dropped
                        rejected.append(Rejected(c.label, f"could not be simulated: {exc}", 0.0))
                        continue
                    screened.append((frac * (1.0 + 0.05 * c.prior), frac, c, x1, jac, False))
                    own = cal.chance([jac], [ev0])
                    note(
                        f"  screen {c.label}: explains {frac:.3f} of the residual, "
                        f"{frac * base:.3g} of |r|^2 (its clean draws' largest gain "
                        f"{float(np.max(own)) if own.size else 0.0:.3g}; "
                        f"{sim.simulations} simulations)"
                    )
                    chance = np.maximum(chance, own)  # over the screened so far
                    why = screen_stop(
                        frac, base, c.prior, margin * float(np.max(chance)) if chance.size else 0.0
                    )
                    if why:
                        note(f"  stop screening: {why}")
                        break
                if not screened:
                    break
                threshold = margin * float(np.max(chance)) if chance.size else 0.0
                if round_ == 0 and form == "whittle" and threshold > level_chance:
                    # the screened candidates set a higher threshold: the claim follows it
                    resolution = _stated_resolution(obj, current, gate, threshold, note)
                banded = bool(band and band.significant)
                if base <= threshold and not banded:
                    # a fit's gain is what it removes of the residual above its noise floor:
                    # none can beat a threshold the whole of it does not (a band-local
                    # excess is judged on its band: _band_evidence)
                    note(
                        f"  the residual above its noise floor ({base:.3g} of |r|^2) is within "
                        f"the chance threshold {threshold:.3g}: no candidate can pass"
                    )
                    break
                screened.sort(key=lambda s: -s[0])
                for k, (_score, _frac, c, x1, _, done_) in enumerate(screened):
                    if done_ or fitted >= max_candidates:
                        continue
                    screened[k] = (*screened[k][:5], True)
                    fitted += 1
                    result = _try(
                        obj, c, passages, x1, current, threshold, min_improvement, form, offsets,
                        accepted=accepted if joint_refit else (), declared=declared,
                        band=_band_evidence(obj, cal, band, clean_quantile) if banded else None,
                    )  # fmt: skip
                    if isinstance(result, Rejected):
                        rejected.append(result)
                        note(f"  reject {c.label}: {result.reason}")
                        continue
                    found = result
                    break
                if found is None and (not pending or fitted >= max_candidates):
                    break
            if not screened:
                break
            # false additions: clean draws whose best chance improvement beats the threshold
            false_rate = float(np.mean(chance > threshold)) if chance.size else 0.0
            if found is None:
                note("no candidate passes: stop")
                break
            if found.refit:  # its overrides hold every effect's, on the declared model
                sim.accepted = [dict(a) for a in declared]
                for eff, entry in zip(accepted, found.refit["effects"], strict=False):
                    eff.parameters, eff.uncertainty = entry["after"], entry["uncertainty"]
                note(
                    f"  joint refit: e_all {found.refit['e_all']['before']:.4g} (greedy) -> "
                    f"{found.refit['e_all']['after']:.4g}; "
                    + "; ".join(
                        f"{e['effect']} {e['before']} -> {e['after']}"
                        for e in found.refit["effects"]
                    )
                )
            accepted.append(found)
            sim.accept(found.overrides)
            current = _register(obj, obj.evaluate(None, None, passages), passages, note)
            note(
                f"accept {found.candidate.label} {found.parameters}: e_all = "
                f"{_errors(current.residuals, form, offsets)['all']:.4g}"
                + ("" if found.evidence == "gain" else f" ({found.evidence})")
            )
        error_after = _errors(current.residuals, form, offsets)
        by_passage_after = {r.passage: _errors([r], form, offsets) for r in current.residuals}
        remaining = _remaining(
            current.residuals, _speeds(ds, sim), radius, form, clean_err, offsets
        )
        structured = structure_left(remaining, error_after, clean_err)
        banded = bool(band and band.significant)  # of the final model's last calibration
        if banded:
            remaining.append(band.as_remaining())
        verdict = decide_verdict(
            bool(accepted), error_before["all"], error_after["all"], clean_before, clean_err,
            structured, banded,
        )  # fmt: skip
        unexplained = [] if verdict != "unexplained" else remaining
        note(
            f"verdict: {verdict} (e_all {error_before['all']:.4g} -> {error_after['all']:.4g}; "
            f"clean-data level {clean_before:.4g} -> {clean_err:.4g}; {sim.simulations} "
            "simulations)"
        )
        character = {}
        if verdict == "unexplained" and form == "time":
            for p, r in zip(passages, current.residuals, strict=True):
                sc_p = sim.scenario_for(Job(p))
                character[r.passage] = describe(
                    r, sc_p, vehicle_model(sc_p), ds.model_columns, obj.shift_s[p], obj.noise
                )
        return LoopReport(
            dataset=ds,
            scenario=scenario,
            form=form,
            verdict=verdict,
            effects=accepted,
            rejected=rejected,
            error_before=error_before,
            error_after=error_after,
            error_before_by_passage=by_passage_before,
            error_after_by_passage=by_passage_after,
            unexplained=unexplained,
            threshold=threshold,
            false_addition_rate=false_rate,
            clean_error=clean_err,
            simulations=sim.simulations,
            before=before,
            after=[current],
            log=lines,
            updated_overrides=list(sim.accepted),
            scenario_overrides=overrides,
            time_shift_s={ds.passages[p].name: obj.shift_s[p] for p in passages},
            time_shift_max_s=obj.shift_bound_s,
            shift_held_out=shift_holdout(obj, current, passages),
            character=character,
            clean_quantile=clean_quantile,
            clean_error_before=clean_before,
            resolution_db=resolution,
        )
    finally:
        sim.close()


def _band(obj: Objective, ev: Evaluation, cal: _Calibration, quantile: float) -> BandGate | None:
    """Whittle form: :func:`vbi.loop.band_excess.band_gate` of ``ev`` against the
    calibration's clean draws (None in the other forms)."""
    if obj.form != "whittle" or not cal.residual_sets:
        return None
    return band_gate(ev.residuals, cal.residual_sets, obj.channels, quantile)


def _band_evidence(
    obj: Objective, cal: _Calibration, gate: BandGate, quantile: float
) -> Callable[[Evaluation], tuple[bool, str]]:
    """The test of a fit against the significant band-local excess ``gate`` of the current
    model: the fitted model ``ev`` resolves it when its own band gate (against the same clean
    draws) passes no band, and the gate's window, now one fixed window (no scan: its score is
    N(0, 1) on clean ordinates), scores within the gate's per-channel level, two-sided (3.02
    for four channels at the 95 % quantile). The second condition matters: a global level
    change makes the gate pass no band in a third of the records of ``test_band_excess.py``
    and leaves the window. Returns whether the fit resolves the band, and the evidence for
    the report (or why not, for the rejection). On the independent half car's bending the
    fit's path went from z = +1.39 at 9.52 Hz to +2.7 at 9.31 Hz, its gain flat (0.0158 to
    0.0177 of |r|^2): the clean draws' largest scan score, 2.65, cut that path.

    The band gate has taken the look over every window and channel into account (its Gumbel
    law of the clean draws' maxima, :func:`vbi.loop.band_excess.band_gate`), so removing the
    band is evidence a global gain cannot give: a few ordinates of one channel hardly move
    ``|r|^2`` or ``e_all``, while a candidate's chance gain grows with its parameters over all
    of them (the independent half car's bending with the profile unknown: 8 ordinates at z =
    +4.26, a gain of 0.009 of |r|^2, within the body mode's own chance of about 0.009 on a
    clean record)."""
    e = gate.excess
    # one fixed window now, no scan: its score is N(0, 1) on clean ordinates, and the gate's
    # per-channel level (two-sided) bounds it
    limit = float(norm.isf(0.5 * GATE_SHARE * (1.0 - quantile) / max(gate.n_channels, 1)))

    def resolves(ev: Evaluation) -> tuple[bool, str]:
        after = _band(obj, ev, cal, quantile)
        z = window_score(ev.residuals, e.channel, e.low_hz, e.high_hz)
        what = (
            f"{e.channel} {e.low_hz:.3g}-{e.high_hz:.3g} Hz, z {e.z:+.3g} -> {z:+.3g} (clean "
            f"draws' largest |z| {gate.clean_max:.3g})"
        )
        if after is not None and after.significant:
            return False, f"{what}; after the fit a band passes the gate: {after.describe()}"
        if not math.isfinite(z) or abs(z) > limit:
            return False, f"{what}: the window still passes {limit:.3g}, the gate's level"
        return True, (
            f"band-local excess removed: {what}; P = {gate.probability:.2g} x "
            f"{gate.n_channels} channels before, no band past the gate after"
        )

    return resolves


def level_direction(obj: Objective, ev: Evaluation, h: float = 1e-4) -> np.ndarray:
    """``d r / d delta`` (a column) of :meth:`vbi.loop.fit.Objective.vector` for a change of
    the model's signal power level by ``delta`` nepers (:func:`vbi.loop.whittle.with_level`,
    central differences, no simulation): the level candidate's direction, on the rows of the
    calibration's clean vectors."""
    up = obj.vector(with_level(ev.residuals, h))
    down = obj.vector(with_level(ev.residuals, -h))
    return ((up - down) / (2.0 * h))[:, None]


def _stated_resolution(
    obj: Objective, ev: Evaluation, gate: float, threshold: float, note: Callable[[str], None]
) -> tuple[float, float]:
    """:func:`vbi.loop.whittle.level_resolution` from the calibration's gates, noted."""
    res = level_resolution(ev.residuals, gate, threshold, len(obj.channels))
    note(
        f"whittle form: power level resolved to {res[0]:.3g} dB (sd); smallest level change "
        f"the loop claims {res[1]:.3g} dB (clean-data gate {gate:.3g} of e_all^2, chance "
        f"threshold {threshold:.3g} of |r|^2)"
    )
    return res


#: the share of the residual a signature-backed candidate must explain to end the screening
SCREEN_MAJORITY = 0.5


def screen_stop(fraction: float, base: float, prior: float, threshold: float) -> str:
    """Why the screening can stop at a candidate (``""``: go on); the candidates come in the
    order of the signatures' evidence (:func:`vbi.loop.effects.candidates`).

    1. *No other candidate can be told apart from it*: what it leaves, ``(1 - f) base``, is
       within the chance threshold. Any candidate's gain is at most ``base`` (the residual
       above its noise floor) plus chance, so none can beat this one by more than the
       threshold the acceptance itself uses: the data cannot prefer it.
    2. *A clear winner of the signatures*: the signature stage saw this candidate's own
       fingerprint (``prior > 0``: lines at its wheel orders, a flat ratio on its channel, a
       ratio common to all channels), its actual gain ``f base`` beats the chance threshold
       (it is no accident of the noise or the profile draw), and it explains the majority of
       the residual (``f > 1/2``: more than all it leaves). Another candidate could still
       explain more only by explaining part of what this one does: a confounded alternative,
       which the acceptance's held-out test exposes if it is the better model (a confound
       fitted in place of the true effect does not carry over to passages at other speeds),
       and the next greedy round screens every remaining candidate on what is left.

    Measured (issue 21, the independent half car, profile unknown): no candidate reached the
    former fixed 0.9 (out-of-round wheel: 0.861 predicted by the plain step), so every
    candidate was screened, 59 minutes; the wheel's lines give its candidates the first place
    and rule 2 ends the screening there.

    Parameters
    ----------
    fraction : float
        The candidate's actual explained share ``f`` (:func:`vbi.loop.fit.screen`).
    base : float
        ``|r_null|^2`` less the noise floor.
    prior : float
        The candidate's signature evidence (:attr:`vbi.loop.effects.Candidate.prior`).
    threshold : float
        The chance threshold on ``|r|^2`` of the candidates screened so far (margin times
        the largest chance gain of the clean draws).
    """
    if base <= 0.0:
        return "nothing above the noise floor"
    if (1.0 - fraction) * base <= threshold:
        return (
            f"what it leaves ({(1.0 - fraction) * base:.3g} of |r|^2) is within the chance "
            f"threshold {threshold:.3g}: no other candidate can be told apart from it"
        )
    if prior > 0.0 and fraction > SCREEN_MAJORITY and fraction * base > threshold:
        return (
            f"signature-backed, explains {fraction:.3f} (> {SCREEN_MAJORITY:g}) and beats the "
            f"chance threshold ({fraction * base:.3g} > {threshold:.3g} of |r|^2)"
        )
    return ""


def structure_left(remaining: list[dict[str, Any]], errors: dict[str, float], level: float) -> bool:
    """Whether the signature stage sees structure the model does not explain: a line family
    or an impulsive channel on a channel whose error is above the clean-data level.

    A line the signature stage finds on a channel already within the clean-data level is not
    a residual the model fails to explain (measured: the catalogue's body-mass case, after the
    fit, an 'ambiguous' 1.73 Hz family on the bridge displacement at e_c = 0.0018 against the
    level 0.0159); broadband excesses are reported but are not structure.

    Parameters
    ----------
    remaining : list of dict
        What ``_remaining`` lists (``kind``, ``channel``: one name or several joined by
        commas).
    errors : dict
        ``e_c`` per channel of the final model.
    level : float
        The final model's clean-data level of ``e_all``.
    """
    for u in remaining:
        if u["kind"] == "broadband":
            continue
        chans = [c for c in str(u["channel"]).split(",") if c]
        if any(errors.get(c, math.inf) > level for c in chans):
            return True
    return False


def decide_verdict(
    accepted: bool,
    error_before: float,
    error_after: float,
    clean_before: float,
    clean_after: float,
    structured: bool,
    band_excess: bool = False,
) -> str:
    """The loop's verdict from its calibration (module docstring).

    Parameters
    ----------
    accepted : bool
        Effects were added.
    error_before, error_after : float
        ``e_all`` of the declared and of the final model.
    clean_before, clean_after : float
        The clean-data levels of the two models (the calibrated quantile, same measure).
    structured : bool
        The signature stage sees structure in the final residual (a line family, an impulsive
        channel).
    band_excess : bool
        The final residual has a band-local level change beyond the clean draws'
        (:func:`vbi.loop.band_excess.band_gate`): structure, whatever ``e_all``.

    Returns
    -------
    str
        ``"clean"`` (nothing added, ``error_before <= clean_before``, no band excess),
        ``"explained"`` (added, no band excess, and ``error_after <= clean_after`` or no
        structure left) or ``"unexplained"``.
    """
    if band_excess:
        return "unexplained"
    if not accepted:
        return "clean" if error_before <= clean_before else "unexplained"
    if error_after <= clean_after or not structured:
        return "explained"
    return "unexplained"


@contextmanager
def _on_declared(sim: PassageSimulator, declared: list[dict]) -> Iterator[None]:
    """The simulator on the declared model (no accepted effect) inside the block: a joint
    candidate's overrides hold every effect's."""
    saved = sim.accepted
    sim.accepted = [dict(a) for a in declared]
    try:
        yield
    finally:
        sim.accepted = saved


def _try(
    obj: Objective,
    c: Candidate,
    passages: list[int],
    x1: np.ndarray,
    current: Evaluation,
    threshold: float,
    min_improvement: float,
    form: str,
    offsets: dict[str, float] | None = None,
    *,
    accepted: Sequence[AcceptedEffect] = (),
    declared: list[dict] | None = None,
    band: Callable[[Evaluation], tuple[bool, str]] | None = None,
) -> AcceptedEffect | Rejected:
    """Fit ``c`` and apply the three acceptance tests (module docstring); with ``accepted``
    effects, ``c`` is fitted alone (the greedy step, the others held) and then together with
    them (the joint refit, from the greedy values), and judged by the joint fit against the
    current model. ``band`` (a significant band-local excess of the current model, the
    Whittle form): ``_band_evidence``, which :func:`_judge` consults for a gain the
    global tests do not resolve."""
    n = len(obj.dataset.passages)
    try:
        keep = None if band is None else (lambda ev: band(ev)[0])
        res = fit(obj, c, passages, x0=x1, keep=keep)
    except Exception as exc:  # noqa: BLE001 - a failed fit rejects the candidate
        return Rejected(c.label, f"fit failed: {exc}", 0.0)
    if not accepted:
        return _judge(obj, c, c, 0, passages, res, current, threshold, min_improvement, form,
                      offsets, band=band)  # fmt: skip
    names = [p.name for p in obj.dataset.passages]
    joint = joint_candidate([a.candidate for a in accepted] + [c])
    now = np.concatenate([effect_vector(a.candidate, a.parameters, names) for a in accepted])
    # the current model on each passage alone (simulated already): the held-out "without"
    without = {h: obj.evaluate(None, None, [h]) for h in passages}
    with _on_declared(obj.sim, declared or [{} for _ in names]):
        try:
            res_joint = fit(obj, joint, passages, x0=np.r_[now, res.x])
        except Exception as exc:  # noqa: BLE001 - a failed fit rejects the candidate
            return Rejected(c.label, f"joint fit failed: {exc}", 0.0)
        out = _judge(obj, c, joint, now.size, passages, res_joint, current, threshold,
                     min_improvement, form, offsets, without, band=band)  # fmt: skip
    if isinstance(out, AcceptedEffect):
        before = _errors(res.evaluation.residuals, form, offsets)["all"]
        after = _errors(res_joint.evaluation.residuals, form, offsets)["all"]
        k, effects = 0, []
        for a in accepted:
            m = len(layout(a.candidate, n))
            par, unc = _named(obj, a.candidate, res_joint.x[k : k + m], res_joint.std[k : k + m])
            effects.append({"effect": a.candidate.label, "before": a.parameters, "after": par,
                            "uncertainty": unc})  # fmt: skip
            k += m
        greedy, _ = _named(obj, c, res.x, res.std)
        effects.append({"effect": c.label, "before": greedy, "after": out.parameters,
                        "uncertainty": out.uncertainty})  # fmt: skip
        out.refit = {"effects": effects, "e_all": {"before": before, "after": after}}
    return out


def _named(
    obj: Objective, c: Candidate, x: np.ndarray, std: np.ndarray
) -> tuple[dict[str, Any], dict[str, Any]]:
    """``c``'s fit vector as the report's parameters and uncertainties (a per-passage one
    as ``{passage name: value}``)."""
    params: dict[str, Any] = dict(c.fixed)
    unc: dict[str, Any] = {}
    for i, (p, own) in enumerate(layout(c, len(obj.dataset.passages))):
        if own is None:
            params[p.name] = float(x[i])
            unc[p.name] = float(std[i])
        else:
            name = obj.dataset.passages[own].name
            params.setdefault(p.name, {})[name] = float(x[i])
            unc.setdefault(p.name, {})[name] = float(std[i])
    return params, unc


def _judge(
    obj: Objective,
    c: Candidate,
    fitted: Candidate,
    first: int,
    passages: list[int],
    res: FitResult,
    current: Evaluation,
    threshold: float,
    min_improvement: float,
    form: str,
    offsets: dict[str, float] | None,
    without: dict[int, Evaluation] | None = None,
    *,
    band: Callable[[Evaluation], tuple[bool, str]] | None = None,
) -> AcceptedEffect | Rejected:
    """The acceptance tests of ``c`` fitted as ``fitted`` (``c`` itself, or a joint candidate
    whose entries from ``first`` on are ``c``'s, with ``without`` the current model on each
    passage alone), against the ``current`` model.

    With ``band`` (``_band_evidence`` of a significant band-local excess), a gain within
    the chance threshold, or an ``e_all`` that falls by less than ``min_improvement``, is
    still accepted when the fit removes the band: the band gate has already taken the look
    over every window and channel into account, and a change confined to a few ordinates
    cannot move the global measures (the independent half car's bending, profile unknown: 8
    ordinates of one channel, z = +4.26). The parameter and held-out tests apply as always."""
    n = len(obj.dataset.passages)
    e0 = _errors(current.residuals, form, offsets)["all"]
    e1 = _errors(res.evaluation.residuals, form, offsets)["all"]
    joint = fitted is not c
    gain = (float(current.vector @ current.vector) if joint else res.cost_start) - res.cost
    resolved, why = None, ""
    if (gain <= threshold or e0 - e1 < min_improvement) and band is not None and gain > 0.0:
        ok, text = band(res.evaluation)
        resolved, why = (text, "") if ok else (None, f"; the band is not removed: {text}")
    if gain <= threshold and resolved is None:
        return Rejected(
            c.label,
            f"improvement {gain:.3g} of |r|^2 not above the clean-data threshold "
            f"{threshold:.3g}{why}",
            gain,
        )
    if e0 - e1 < min_improvement and resolved is None:
        return Rejected(
            c.label, f"e_all falls by {e0 - e1:.3g} only (< {min_improvement:g}){why}", gain
        )
    ent = layout(c, n)
    xc, sc = res.x[first : first + len(ent)], res.std[first : first + len(ent)]
    nulls = [(i, p) for i, (p, own) in enumerate(ent) if p.null is not None and own is None]
    if not nulls:  # only per-passage parameters (axle loads): one passage away from its null
        nulls = [(i, p) for i, (p, _) in enumerate(ent) if p.null is not None]
    if nulls and not any(abs(xc[i] - p.null) > 2.0 * sc[i] for i, p in nulls):
        names = ", ".join(
            f"{p.name} = {xc[i]:.4g} +- {sc[i]:.2g} (null {p.null:g})" for i, p in nulls
        )
        return Rejected(c.label, f"parameter not away from its null value: {names}", gain)
    held, held_detail = _held_out(obj, fitted, passages, res, form, without=without)
    if held is not None and (sum(held) <= 0.0 or sum(h > 0 for h in held) < len(held) / 2):
        return Rejected(
            c.label,
            "held-out passages do not improve (leave-one-out gains "
            + ", ".join(f"{h:.3g}" for h in held)
            + ")",
            gain,
        )
    held_channels = effect_holdout(obj, fitted, passages, res)
    if held_channels and all(own is not None for _, own in ent):
        # only per-passage parameters (leaving a passage out tests nothing shared): the
        # channels scored with them fitted on the passage's other channels must improve
        now = {r.passage: r for r in current.residuals}
        pairs = [
            (now[p].channels[ch].error_sq(form), v["held_out"] ** 2)
            for p, row in held_channels.items()
            for ch, v in row.items()
        ]
        pairs = [(a, b) for a, b in pairs if math.isfinite(a) and math.isfinite(b)]
        if pairs and sum(a for a, _ in pairs) <= sum(b for _, b in pairs):
            return Rejected(
                c.label,
                "held-out channels do not improve (leave-one-channel-out e^2 "
                + f"{sum(b for _, b in pairs):.3g} against {sum(a for a, _ in pairs):.3g})",
                gain,
            )
    values = expand(fitted, res.x, n)
    base_scenarios = [obj.sim.scenario_for(Job(p)) for p in range(n)]
    overrides = [fitted.overrides(values[p], base_scenarios[p]) for p in range(n)]
    params, unc = _named(obj, c, xc, sc)
    return AcceptedEffect(
        c, params, unc, gain, held or [], overrides, held_channels, held_detail,
        evidence=resolved or "gain",
    )  # fmt: skip


def _held_out(
    obj: Objective,
    c: Candidate,
    passages: list[int],
    full: FitResult,
    form: str,
    without: dict[int, Evaluation] | None = None,
) -> tuple[list[float] | None, dict[str, Any]]:
    """Leave-one-passage-out gains of ``|r|^2`` on each held-out passage (``None``: one
    passage, no held-out test), and per held-out passage the shared parameters fitted without
    it and its error per channel (``e_c``) without and with the effect: the error on a passage
    the fit did not see, and whether the fitted values are stable across passage subsets.

    The shared parameters without passage ``h`` are one safe Gauss-Newton step
    (:func:`vbi.loop.fit.safe_step`: it never raises the other passages' actual ``|r|^2``) from
    the fit on all passages using only the other passages' rows of its Jacobian (the one-step
    approximation of the leave-one-out fit, exact for parameters that enter linearly; the plain
    step of a resonance's four parameters, nearly confounded on two passages, overshot: the
    independent half car's body bending, held-out gains -0.121 and -0.374 of |r|^2 against a
    residual of 6e-4); ``h``'s own parameters
    (a phase) then take one step on ``h``'s rows with the shared ones held. The gain is
    simulated: ``|r_h|^2`` of the model without the effect less that with it.

    A joint candidate (the simulator on the declared model, :func:`_try`) is scored against
    ``without``, the current model on each passage, and the declared model's error is kept
    beside (``declared``): all the effects' shared parameters are fitted without ``h``.
    """
    if len(passages) < 2 or full.jac is None:
        return None, {}
    n = len(obj.dataset.passages)
    ent = layout(c, n)
    rows = _rows_by_passage(obj, full.evaluation, passages)
    r = full.evaluation.vector
    jac = full.jac
    lo, hi = np.array([p.lower for p, _ in ent]), np.array([p.upper for p, _ in ent])
    shared = np.array([own is None for _, own in ent])
    gains = []
    detail: dict[str, Any] = {}
    for h in passages:
        train = np.concatenate([rows[p] for p in passages if p != h])
        x = full.x.copy()
        cols = shared & np.any(jac[train] != 0.0, axis=0)
        if cols.any():

            def on_train(z: np.ndarray, cols=cols, train=train) -> np.ndarray:
                xx = full.x.copy()
                xx[cols] = z
                return obj.evaluate(c, xx, passages).vector[train]

            x[cols], _, _ = safe_step(
                on_train, full.x[cols], r[train], jac[np.ix_(train, cols)], lo[cols], hi[cols]
            )
        own = np.array([o == h for _, o in ent])
        if own.any():
            hr = rows[h]
            pred = r[hr] + jac[np.ix_(hr, np.flatnonzero(cols))] @ (x[cols] - full.x[cols])
            step, *_ = np.linalg.lstsq(jac[np.ix_(hr, own)], -pred, rcond=None)
            x[own] = np.clip(x[own] + step, lo[own], hi[own])
        null_ev = obj.evaluate(None, None, [h]) if without is None else without[h]
        with_ev = obj.evaluate(c, x, [h])
        null, with_effect = null_ev.vector, with_ev.vector
        gains.append(float(null @ null - with_effect @ with_effect))
        before, after = null_ev.residuals[0].channels, with_ev.residuals[0].channels
        first = None if without is None else obj.evaluate(None, None, [h]).residuals[0].channels
        detail[obj.dataset.passages[h].name] = {
            "parameters": {p.name: float(x[i]) for i, (p, own) in enumerate(ent) if own is None},
            "error": {
                ch: {
                    "without": before[ch].error(form),
                    "with": after[ch].error(form),
                    **({} if first is None else {"declared": first[ch].error(form)}),
                }
                for ch in before
            },
        }
    return gains, detail


def _rows_by_passage(obj: Objective, ev: Evaluation, passages: list[int]) -> dict[int, np.ndarray]:
    """Indices of each passage's entries in the residual vector (passage by passage)."""
    out, start = {}, 0
    for p, length in zip(passages, obj.block_lengths(ev.residuals), strict=True):
        out[p] = np.arange(start, start + length)
        start += length
    return out


#: least share of a channel's measured power for a band to be named as its worst one
WORST_BAND_SHARE = 0.01


def _remaining(
    residuals: list[PassageResidual],
    speeds: dict[str, float],
    radius: float,
    form: str,
    ok: float,
    offsets: dict[str, float] | None = None,
) -> list[dict[str, Any]]:
    """What the signature stage sees in the residual: its line families (channels, frequency,
    whether they scale with speed), impulsive channels (``kind = "impulsive"``: kurtosis of
    the residual, or of the record over the model's), and each channel whose error exceeds
    ``ok`` with its worst band (``kind = "broadband"``: the largest ``|ratio_db|`` among the
    bands holding at least :data:`WORST_BAND_SHARE` of the record's power)."""
    errors = _errors(residuals, form, offsets)
    sig: Signatures = compute_signatures(residuals, speeds, radius, form=form)
    out: list[dict[str, Any]] = []
    for ch in sig.impulsive_channels:
        imp = [i for i in sig.impulsiveness if i.channel == ch]
        out.append(
            {
                "channel": ch,
                "kind": "impulsive",
                "excess_kurtosis": max(
                    i.kurtosis_residual
                    if form == "time"
                    else i.kurtosis_measured - i.kurtosis_model
                    for i in imp
                ),
                "passages": [i.passage for i in imp if i.impulsive],
                "scales_with_speed": None,
            }
        )
    for fam in sig.families:
        f = float(fam.frequency_hz)
        out.append(
            {
                "channel": ",".join(fam.channels),
                "band_hz": [round(f - fam.tolerance_hz, 3), round(f + fam.tolerance_hz, 3)],
                "frequency_hz": f,
                "scales_with_speed": fam.kind == "wheel_order",
                "kind": fam.kind,
                "passages": list(fam.passages),
            }
        )
    for ch, e in errors.items():
        if ch == "all" or e <= ok:
            continue
        # the worst band among those holding a share of the record: a band at the low-pass
        # edge or in the noise, where the model is near zero, has a large ratio and says nothing
        table = pd.concat(
            [
                t.assign(share=t["measured_power"] / max(float(t["measured_power"].sum()), 1e-300))
                for t in (r.channels[ch].bands for r in residuals)
            ]
        )
        ratio = table["ratio_db"].to_numpy(float)
        finite = np.isfinite(ratio) & (table["share"].to_numpy(float) >= WORST_BAND_SHARE)
        band, db = [], float("nan")
        if finite.any():
            worst = table[finite].iloc[int(np.argmax(np.abs(ratio[finite])))]
            band, db = [float(worst["f_lo_hz"]), float(worst["f_hi_hz"])], float(worst["ratio_db"])
        out.append(
            {
                "channel": ch,
                "error": float(e),
                "band_hz": band,
                "ratio_db": db,
                "scales_with_speed": None,
                "kind": "broadband",
            }
        )
    return out


def updated_scenario(report: LoopReport, passage: int = 0) -> Scenario:
    """The declared scenario with the accepted effects (their per-passage parameters, such
    as a phase, at the values of ``passage``)."""
    if not report.updated_overrides or not report.updated_overrides[passage]:
        return report.scenario
    return apply_overrides(report.scenario, report.updated_overrides[passage])


def is_linear(scenario: Scenario) -> bool:
    """Whether the declared vehicle is a linear (matrix) vehicle."""
    return isinstance(vehicle_model(scenario), LinearVehicleModel)
