"""Fitting a candidate effect to the passages: the weighted residual vector, finite-difference
sensitivities (simulations in parallel), the one-step screening and the bounded fit.

The residual vector ``r``:

- time form (known profile): ``r = (m - s) / sqrt(C N_c P_c)`` for every sample of channel
  ``c`` (``N_c`` samples in all passages of the fit, ``P_c = <m^2> - sigma_c^2`` the noise-free
  signal power, ``C`` channels);
- spectral form (unknown profile): ``r = (sqrt(P'_m) - sqrt(P_s)) / sqrt(C var_b)`` for every
  fractional-octave band of every passage, with ``var_b = ((P'_m + P_s) / 2 + P_n) / nu_b``
  the sampling scatter of the square root of a Welch band power of ``nu_b`` degrees of
  freedom (record and model are each one draw of the irregularity): a chi-square-like sum
  whose value for clean data is about the number of bands, so that low bands of few degrees
  of freedom, where one draw of the profile scatters most, weigh least.

- whittle form (unknown profile, :mod:`vbi.loop.whittle`): ``r = r_k / sqrt(C M_c)`` for every
  used periodogram ordinate ``k`` of every passage, ``r_k`` the signed root of its Whittle
  deviance against the expected spectrum of ``K`` profile draws of the model (each parameter
  vector simulates ``K`` jobs per passage, with the same ``K`` seeds), ``M_c`` the ordinates
  of channel ``c`` in the fit: ``|r|^2 = mean_c (e_c^2 + 2 gamma)``.

Before any residual, measured and model alike are low-passed to the compared band
(:mod:`vbi.loop.band`, ``[[channel]] lowpass_hz``), and in the time form each passage's model
is shifted by its registered arrival time (:mod:`vbi.loop.registration`,
:meth:`Objective.register`): the model is compared on the record's samples inside its run, as ``s(t
- tau)``.

In the time form ``|r|^2`` is the pooled squared error of the report plus the noise; in the
spectral form the report's error is computed from the same band powers without the weights.

A parameter's uncertainty is ``sqrt(diag((J^T J)^-1) s^2)`` with ``s^2`` the residual variance
per effective sample: time-series residuals are autocorrelated, so the sample count is divided
by ``1 + 2 sum rho_k`` (the integral time scale of the residual) before it enters ``s^2``.

References
----------
Bates, D.M., Watts, D.G. (1988) Nonlinear Regression Analysis and Its Applications, Wiley,
sec. 2.3 (linear approximation of the parameter covariance). Bayley, G.V., Hammersley, J.M.
(1946) The "effective" number of independent observations in an autocorrelated time series,
J. R. Stat. Soc. Suppl. 8(2), 184-197.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from vbi.loop.band import band_limit, lowpass
from vbi.loop.dataset import Dataset
from vbi.loop.effects import Candidate, expand, layout
from vbi.loop.passages import Job, PassageSimulator
from vbi.loop.registration import Registration, model_on_times, register
from vbi.loop.residual import PassageResidual, passage_residual
from vbi.loop.whittle import CLEAN_DEVIANCE, whittle_residual
from vbi.overrides import apply_overrides
from vbi.scenario import Scenario

FORMS = ("time", "spectral", "whittle")
#: profile draws of the model's expected spectrum in the whittle form
WHITTLE_DRAWS = 3
#: seed step between the ensemble's profile draws (a prime; the calibration uses another)
ENSEMBLE_SEED_STEP = 104729
#: evaluations of the screening's safe step at most (:func:`safe_step`)
SAFE_STEP_EVALUATIONS = 3
#: least share of the linearly predicted decrease a screening step must reach
SAFE_STEP_RATIO = 0.25


@dataclass
class Evaluation:
    """The model of one parameter vector on a set of passages."""

    x: np.ndarray
    vector: np.ndarray
    residuals: list[PassageResidual]
    data: list[pd.DataFrame]


@dataclass
class FitResult:
    """A candidate fitted on some passages.

    Attributes
    ----------
    candidate : Candidate
    passages : list of int
        The passages of the fit.
    x : ndarray
        Fitted vector (:func:`vbi.loop.effects.layout`).
    std : ndarray
        Its standard uncertainty.
    cost_start, cost : float
        ``|r|^2`` at the start (the model without the effect) and at the fit.
    evaluation : Evaluation
        The fitted model's residuals.
    nfev : int
        Residual evaluations of the optimizer.
    jac : ndarray
        ``dr/dx`` at the fit (zero columns for the entries held fixed).
    """

    candidate: Candidate
    passages: list[int]
    x: np.ndarray
    std: np.ndarray
    cost_start: float
    cost: float
    evaluation: Evaluation
    nfev: int
    jac: np.ndarray | None = None


class Objective:
    """Residual vectors of candidates on a dataset (see the module docstring).

    Parameters
    ----------
    simulator : PassageSimulator
    form : {"time", "spectral", "whittle"}
    draws : int
        ``K``, profile draws of the expected spectrum (whittle form).
    """

    def __init__(self, simulator: PassageSimulator, form: str, draws: int = WHITTLE_DRAWS) -> None:
        if form not in FORMS:
            raise ValueError(f"form = {form!r}: allowed {FORMS}")
        self.sim, self.form = simulator, form
        #: simulations per passage of one parameter vector
        self.jobs_per_passage = int(draws) if form == "whittle" else 1
        seed = int(getattr(simulator.scenario.irregularity, "seed", 0) or 0)
        self.seeds = [seed + ENSEMBLE_SEED_STEP * d for d in range(self.jobs_per_passage)]
        ds: Dataset = simulator.dataset
        self.dataset = ds
        self.columns = ds.model_columns
        self.noise = ds.noise_rms
        self.channels = ds.channel_names
        self.cutoffs = ds.lowpass_hz
        #: the records in the compared band
        self.measured = [band_limit(p.data, self.cutoffs) for p in ds.passages]
        #: each passage's registered arrival-time shift [s] (time form; :meth:`register`)
        self.shift_s = [0.0] * len(ds.passages)
        self.registrations: list[Registration | None] = [None] * len(ds.passages)
        self.shift_bound_s = ds.shift_bound_s if form == "time" else 0.0
        # noise-free signal power of each channel, over all passages (fixed weights)
        power = {}
        for c in self.channels:
            x = np.concatenate([m[c].to_numpy(dtype=float) for m in self.measured])
            power[c] = max(float(np.mean(x * x)) - self.noise[c] ** 2, 1e-30)
        self.power = power
        #: the part of ``|r|^2`` that sensor noise alone gives (time form)
        self.noise_floor = (
            float(np.mean([self.noise[c] ** 2 / power[c] for c in self.channels]))
            if form == "time"
            else CLEAN_DEVIANCE
            if form == "whittle"
            else 0.0
        )

    # ------------------------------------------------------------------ evaluation
    def jobs(self, candidate: Candidate | None, x: np.ndarray | None, passages) -> list[Job]:
        """Simulation jobs of ``candidate`` at ``x`` on ``passages``."""
        n = len(self.dataset.passages)
        values = expand(candidate, x, n) if candidate is not None else None
        out = []
        for p in passages:
            ov: dict = {}
            if candidate is not None:
                ov = dict(candidate.overrides(values[p], self.sim.scenario_for(Job(p))))
            items = tuple(sorted(ov.items(), key=lambda kv: kv[0]))
            if self.form != "whittle":
                out.append(Job(p, items))
                continue
            out += [Job(p, (*items, ("irregularity.seed", s))) for s in self.seeds]
        return out

    # ------------------------------------------------------------------ band and shift
    def _band(self, y: np.ndarray, fs: float) -> np.ndarray:
        """Channel columns ``(n, C)`` in the compared band."""
        out = y.copy()
        for j, c in enumerate(self.channels):
            if self.cutoffs[c] is not None:
                out[:, j] = lowpass(y[:, j], fs, float(self.cutoffs[c]))
        return out

    def _model_series(self, p: int, data: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
        ts = data.index.to_numpy(dtype=float)
        ys = data[[self.columns[c] for c in self.channels]].to_numpy(dtype=float)
        keep = np.r_[np.diff(ts) > 0.0, True]  # repeated times: keep the last row
        return ts[keep], ys[keep]

    def _record_times(self, p: int, ts: np.ndarray) -> np.ndarray:
        """The record's times inside the run ``[ts[0], ts[-1]]``."""
        t = self.measured[p].index.to_numpy(dtype=float)
        return t[(t >= ts[0] - 1e-9) & (t <= ts[-1] + 1e-9)]

    def on_record(self, p: int, data: pd.DataFrame, shift_s: float | None = None) -> pd.DataFrame:
        """Passage ``p``'s model as compared: on the record's samples inside its run, shifted
        by ``shift_s`` (default the registered shift) and in the compared band; ``data``
        itself when neither applies."""
        tau = self.shift_s[p] if shift_s is None else float(shift_s)
        if tau == 0.0 and all(f is None for f in self.cutoffs.values()):
            return data
        ts, ys = self._model_series(p, data)
        t = self._record_times(p, ts)
        fs = self.dataset.passages[p].sample_rate_hz
        y = self._band(model_on_times(t, ts, ys, tau), fs)
        cols = [self.columns[c] for c in self.channels]
        frame = pd.DataFrame(y, index=pd.Index(t, name=data.index.name), columns=cols)
        return frame.loc[:, ~frame.columns.duplicated()]

    def register(
        self, data: Sequence[pd.DataFrame], passages: Sequence[int], *, leave_out: str = ""
    ) -> list[Registration]:
        """Fit each passage's shift (:func:`vbi.loop.registration.register`, bound
        :attr:`shift_bound_s`) against the model series ``data``; stored in :attr:`shift_s`
        unless ``leave_out`` names a channel (fitted on the other channels, not stored)."""
        out = []
        for p, d in zip(passages, data, strict=True):
            ts, ys = self._model_series(p, d)
            t = self._record_times(p, ts)
            m = self.measured[p].loc[t, self.channels].to_numpy(dtype=float)
            w = np.array([0.0 if c == leave_out else 1.0 / self.power[c] for c in self.channels])
            fs = self.dataset.passages[p].sample_rate_hz
            reg = register(
                t, m, ts, ys, max_shift_s=self.shift_bound_s, weights=w,
                band=lambda y, fs=fs: self._band(y, fs),
            )  # fmt: skip
            if not leave_out:
                self.shift_s[p] = reg.shift_s
                self.registrations[p] = reg
            out.append(reg)
        return out

    def compare(
        self, p: int, measured: pd.DataFrame, data: pd.DataFrame, shift_s: float | None = None
    ) -> PassageResidual:
        """Residual of a record of passage ``p`` (in the compared band) against model
        ``data`` (:meth:`on_record`)."""
        return passage_residual(
            measured,
            self.on_record(p, data, shift_s),
            self.columns,
            self.noise,
            passage=self.dataset.passages[p].name,
        )

    def residuals(
        self,
        data: Sequence[pd.DataFrame],
        passages,
        measured: Sequence[pd.DataFrame] | None = None,
        bands: Sequence[dict] | None = None,
    ) -> list[PassageResidual]:
        """Residuals of the simulated ``data`` (:attr:`jobs_per_passage` frames per passage,
        in the order of :meth:`jobs`) against the records (in the compared band) or the
        ``measured`` ones; whittle form: ``bands`` (per passage, the used frequencies per
        channel) fixes the ordinates (:func:`vbi.loop.whittle.whittle_terms`)."""
        passages = list(passages)
        records = measured or [self.measured[p] for p in passages]
        if self.form == "whittle":
            k = self.jobs_per_passage
            return [
                whittle_residual(
                    rec,
                    [self.on_record(p, d) for d in data[i * k : (i + 1) * k]],
                    self.columns,
                    self.noise,
                    passage=self.dataset.passages[p].name,
                    frequencies_hz=None if bands is None else bands[i],
                )
                for i, (p, rec) in enumerate(zip(passages, records, strict=True))
            ]
        return [self.compare(p, rec, d) for p, d, rec in zip(passages, data, records, strict=True)]

    def vector(self, residuals: Sequence[PassageResidual]) -> np.ndarray:
        """The weighted residual vector of ``residuals`` (module docstring)."""
        n_ch = len(self.channels)
        parts = []
        if self.form == "time":
            counts = {c: sum(r.channels[c].n_samples for r in residuals) for c in self.channels}
            for r in residuals:
                m = r.aligned.measured
                s = r.aligned.simulated
                for c in self.channels:
                    w = 1.0 / np.sqrt(n_ch * counts[c] * self.power[c])
                    parts.append(w * (m[c].to_numpy(float) - s[c].to_numpy(float)))
        elif self.form == "whittle":
            counts = {
                c: sum(r.channels[c].whittle.n_ordinates for r in residuals) for c in self.channels
            }
            for r in residuals:
                for c in self.channels:
                    w = 1.0 / np.sqrt(n_ch * max(counts[c], 1))
                    parts.append(w * r.channels[c].whittle.residuals)
        else:
            # each band's sqrt-power difference over its sampling scatter: a Welch band power
            # of nu degrees of freedom scatters as P chi2_nu / nu, so sqrt(P) has variance
            # P / (2 nu); measured record and model run are both one draw: P / nu together
            for r in residuals:
                for c in self.channels:
                    cr = r.channels[c]
                    b = cr.bands
                    pm = np.maximum(b["signal_power"].to_numpy(float), 0.0)
                    ps = np.maximum(b["model_power"].to_numpy(float), 0.0)
                    pn = np.maximum(b["noise_power"].to_numpy(float), 0.0)
                    nu = _band_dof(cr, b["n_bins"].to_numpy(float))
                    var = (0.5 * (pm + ps) + pn) / nu
                    w = 1.0 / np.sqrt(np.maximum(var, 1e-300) * n_ch)
                    parts.append(w * (np.sqrt(pm) - np.sqrt(ps)))
        return np.concatenate(parts) if parts else np.zeros(0)

    def block_lengths(self, residuals: Sequence[PassageResidual]) -> list[int]:
        """Entries of each passage in :meth:`vector`."""
        if self.form == "time":
            return [sum(r.channels[c].n_samples for c in self.channels) for r in residuals]
        if self.form == "whittle":
            return [
                sum(r.channels[c].whittle.n_ordinates for c in self.channels) for r in residuals
            ]
        return [sum(len(r.channels[c].bands) for c in self.channels) for r in residuals]

    def evaluate(
        self, candidate: Candidate | None, x: np.ndarray | None, passages: Sequence[int]
    ) -> Evaluation:
        passages = list(passages)
        data = self.sim.run(self.jobs(candidate, x, passages))
        res = self.residuals(data, passages)
        xx = np.zeros(0) if x is None else np.asarray(x, float)
        return Evaluation(xx, self.vector(res), res, list(data))

    def jacobian(
        self, candidate: Candidate, x: np.ndarray, passages: Sequence[int], r0: np.ndarray
    ) -> np.ndarray:
        """Forward-difference sensitivities ``dr/dx``; a per-passage parameter re-simulates
        only its passage; all perturbed runs go to the workers at once."""
        passages = list(passages)
        entries = layout(candidate, len(self.dataset.passages))
        steps, jobs, owners = [], [], []
        for i, (param, own) in enumerate(entries):
            h = 1e-3 * param.scale
            if x[i] + h > param.upper:
                h = -h
            xp = np.array(x, float)
            xp[i] += h
            steps.append(h)
            affected = passages if own is None else [p for p in passages if p == own]
            jobs += self.jobs(candidate, xp, affected)
            owners.append(affected)
        data = self.sim.run(jobs)
        # the unperturbed data, to splice the passages a parameter does not touch
        m = self.jobs_per_passage
        base = self.sim.run(self.jobs(candidate, x, passages))
        jac = np.zeros((r0.size, len(entries)))
        k = 0
        for i, affected in enumerate(owners):
            chunk = data[k : k + m * len(affected)]
            k += m * len(affected)
            if not affected:
                continue
            by_p = {p: chunk[j * m : (j + 1) * m] for j, p in enumerate(affected)}
            merged = [
                d for j, p in enumerate(passages) for d in by_p.get(p, base[j * m : (j + 1) * m])
            ]
            r = self.vector(self.residuals(merged, passages))
            jac[:, i] = (r - r0) / steps[i]
        return jac


def _band_dof(cr, n_bins: np.ndarray) -> np.ndarray:
    """Degrees of freedom of Welch band powers: ``2 K n_bins / 1.5`` with ``K`` the
    half-overlapping Hann segments of the record (adjacent bins of a Hann window are
    correlated over about 1.5 bins). Welch (1967); Bendat and Piersol, Random Data, 4th ed.,
    sec. 8.5."""
    nf = max(cr.frequency_hz.size, 2)
    nperseg = 2 * (nf - 1)
    k = max(1.0, 2.0 * cr.n_samples / nperseg - 1.0)
    return np.maximum(2.0 * k * n_bins / 1.5, 1.0)


def start_vector(candidate: Candidate, n_passages: int) -> np.ndarray:
    return np.array([p.start for p, _ in layout(candidate, n_passages)], float)


def bounds(candidate: Candidate, n_passages: int) -> tuple[np.ndarray, np.ndarray]:
    ent = layout(candidate, n_passages)
    return np.array([p.lower for p, _ in ent]), np.array([p.upper for p, _ in ent])


def best_start(
    obj: Objective, candidate: Candidate, passages: Sequence[int]
) -> tuple[np.ndarray, Evaluation]:
    """The candidate's start, or the one of its parameters' further ``starts`` (each tried
    with the others at their start; all runs at once on the workers) of least ``|r|^2``."""
    n = len(obj.dataset.passages)
    passages = list(passages)
    x0 = start_vector(candidate, n)
    trials = [x0]
    for i, (p, _) in enumerate(layout(candidate, n)):
        for v in p.starts:
            x = x0.copy()
            x[i] = v
            trials.append(x)
    if len(trials) == 1:
        return x0, obj.evaluate(candidate, x0, passages)
    jobs = [j for x in trials for j in obj.jobs(candidate, x, passages)]
    data = obj.sim.run(jobs)
    k = len(passages) * obj.jobs_per_passage
    best = None
    for t, x in enumerate(trials):
        chunk = list(data[t * k : (t + 1) * k])
        res = obj.residuals(chunk, passages)
        ev = Evaluation(x, obj.vector(res), res, chunk)
        if best is None or float(ev.vector @ ev.vector) < float(best[1].vector @ best[1].vector):
            best = (x, ev)
    return best


def safe_step(
    residual: Callable[[np.ndarray], np.ndarray],
    x0: np.ndarray,
    r0: np.ndarray,
    jac: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    max_evaluations: int = SAFE_STEP_EVALUATIONS,
    ratio: float = SAFE_STEP_RATIO,
) -> tuple[np.ndarray, np.ndarray, int]:
    """A Gauss-Newton step inside the bounds that never raises the actual ``|r|^2``.

    The step ``d = clip(x0 + dx, lower, upper) - x0`` of the linearized problem
    (``dx = argmin |r0 + J dx|``) is tried at ``t = 1``; it is taken at the first ``t`` whose
    actual decrease ``|r0|^2 - |r(x0 + t d)|^2`` is at least ``ratio`` of the decrease
    ``|r0|^2 - |r0 + t J d|^2`` the linear model predicts (the trust-region ratio test,
    Nocedal and Wright 2006, sec. 4.1); otherwise ``t`` shrinks to the minimum of the
    quadratic through ``f(0)``, its slope ``2 r0^T J d`` and ``f(t)`` (kept within
    ``[0.1 t, 0.5 t]``; sec. 3.5). A residual far from linear in ``x`` (the Whittle deviance
    of a level or a resonance far from its optimum, issue 21) makes the plain step overshoot;
    this one stays on the actual descent. The box is convex, so every trial is inside it.

    Parameters
    ----------
    residual : callable
        ``residual(x) -> r`` (one model evaluation).
    x0, r0, jac : numpy.ndarray
        The start, its residual and ``dr/dx`` there.
    lower, upper : numpy.ndarray
        Bounds of ``x``.
    max_evaluations : int
        Evaluations of ``residual`` at most.
    ratio : float
        Least share of the predicted decrease the actual one must reach.

    Returns
    -------
    x, r : numpy.ndarray
        The evaluated point of least ``|r|^2`` below ``|r0|^2`` (``x0, r0`` if none).
    evaluations : int
        Calls of ``residual``.
    """
    x0 = np.asarray(x0, float)
    dx, *_ = np.linalg.lstsq(jac, -r0, rcond=None)
    d = np.clip(x0 + dx, lower, upper) - x0
    f0 = float(r0 @ r0)
    jd = jac @ d
    slope = 2.0 * float(r0 @ jd)
    best_x, best_r, best_f = x0, r0, f0
    if not np.any(d) or slope >= 0.0:
        return best_x, best_r, 0
    t, used = 1.0, 0
    while used < max_evaluations:
        x = x0 + t * d
        r = residual(x)
        used += 1
        f = float(r @ r)
        if f < best_f:
            best_x, best_r, best_f = x, r, f
        lin = r0 + t * jd
        predicted = f0 - float(lin @ lin)
        if f0 - f >= ratio * predicted:
            break
        curvature = (f - f0 - slope * t) / (t * t)
        t_min = -slope / (2.0 * curvature) if curvature > 0.0 else 0.1 * t
        t = float(np.clip(t_min, 0.1 * t, 0.5 * t))
    return best_x, best_r, used


def explained_fraction(r_null: np.ndarray, r: np.ndarray, floor: float) -> float:
    """The actual share ``(|r_null|^2 - |r|^2) / (|r_null|^2 - floor)`` of the residual (above
    the noise floor) that ``r`` removes, within ``[0, 1]`` (0 when nothing is above the floor)."""
    base = float(r_null @ r_null) - floor
    if base <= 0.0:
        return 0.0
    return float(np.clip((float(r_null @ r_null) - float(r @ r)) / base, 0.0, 1.0))


def screen(obj: Objective, candidate: Candidate, passages: Sequence[int], r_null: np.ndarray):
    """One safe Gauss-Newton step (:func:`safe_step`) from the candidate's best start
    (:func:`best_start`): ``(the actual fraction of the residual explained
    (:func:`explained_fraction`, of ``|r_null|^2`` less the noise floor, in [0, 1]), the
    step's vector, J at the start, r at the start)``."""
    n = len(obj.dataset.passages)
    passages = list(passages)
    x0, ev = best_start(obj, candidate, passages)
    jac = obj.jacobian(candidate, x0, passages, ev.vector)
    lo, hi = bounds(candidate, n)
    x1, r1, _ = safe_step(
        lambda x: obj.evaluate(candidate, x, passages).vector, x0, ev.vector, jac, lo, hi
    )
    return explained_fraction(r_null, r1, obj.noise_floor), x1, jac, ev


def _effective_samples(vector: np.ndarray, n_series: int) -> float:
    """Samples over the integral time scale of the (concatenated) residual."""
    r = vector - vector.mean()
    n = r.size
    if n < 8:
        return float(n)
    var = float(r @ r) / n
    if var <= 0:
        return float(n)
    tau = 1.0
    for k in range(1, min(n // 4, 2000)):
        rho = float(r[:-k] @ r[k:]) / (n * var)
        if rho <= 0.05:
            break
        tau += 2.0 * rho
    return max(n / tau, float(n_series))


def fit(
    obj: Objective,
    candidate: Candidate,
    passages: Sequence[int],
    *,
    x0: np.ndarray | None = None,
    free: np.ndarray | None = None,
    max_nfev: int = 12,
    keep: Callable[[Evaluation], bool] | None = None,
) -> FitResult:
    """Bounded least squares of ``candidate`` on ``passages`` (scipy ``least_squares``, trust
    region reflective, the finite-difference Jacobian of :meth:`Objective.jacobian`).

    ``free`` (boolean per entry) fixes the others at ``x0`` (the held-out test fits only the
    held-out passage's own parameters).

    ``keep`` (a condition on the fitted model) returns, when the optimizer's end does not keep
    it, the point of lowest ``|r|^2`` among those of its path that do (the end when none
    does): the loop's band evidence (``vbi.loop.driver._band_evidence``), whose fit of a
    resonance can drift along a flat valley of the global deviance out of the band it was to
    remove (issue 21: the independent half car's bending, 9.74 to 9.3 Hz, the window's score
    from +0.6 to +3.1). The uncertainty and ``jac`` remain the optimizer's at its end.
    """
    passages = list(passages)
    n = len(obj.dataset.passages)
    ent = layout(candidate, n)
    x_start = start_vector(candidate, n) if x0 is None else np.array(x0, float)
    mask = np.ones(len(ent), bool) if free is None else np.asarray(free, bool)
    # entries of passages outside the fit do not change its residual: hold them
    for i, (_, own) in enumerate(ent):
        if own is not None and own not in passages:
            mask[i] = False
    lo, hi = bounds(candidate, n)
    scale = np.array([p.scale for p, _ in ent])
    r_null = obj.evaluate(None, None, passages).vector  # the model without the candidate
    cache: dict[bytes, Evaluation] = {}

    def full(z: np.ndarray) -> np.ndarray:
        x = x_start.copy()
        x[mask] = z
        return x

    def fun(z: np.ndarray) -> np.ndarray:
        x = full(z)
        key = x.tobytes()
        if key not in cache:
            cache[key] = obj.evaluate(candidate, x, passages)
        return cache[key].vector

    def jac(z: np.ndarray) -> np.ndarray:
        x = full(z)
        return obj.jacobian(candidate, x, passages, fun(z))[:, mask]

    z0 = np.clip(x_start[mask], lo[mask], hi[mask])
    if not mask.any():
        ev = obj.evaluate(candidate, x_start, passages)
        return FitResult(
            candidate, passages, x_start, np.zeros(len(ent)), float(r_null @ r_null),
            float(ev.vector @ ev.vector), ev, 1,
        )  # fmt: skip
    sol = least_squares(
        fun,
        z0,
        jac=jac,
        bounds=(lo[mask], hi[mask]),
        x_scale=scale[mask],
        method="trf",
        max_nfev=max_nfev,
        xtol=1e-6,
        ftol=1e-8,
    )
    x = full(sol.x)
    ev = cache.get(x.tobytes()) or obj.evaluate(candidate, x, passages)
    if keep is not None and not keep(ev):
        # the best point of the path that keeps the condition (a band removed)
        held = [(float(e.vector @ e.vector), k) for k, e in cache.items() if keep(e)]
        if held:
            _, k = min(held)
            x, ev = np.frombuffer(k, dtype=float).copy(), cache[k]
    std = np.zeros(len(ent))
    j = np.asarray(sol.jac)
    jac_full = np.zeros((j.shape[0], len(ent)))
    jac_full[:, mask] = j
    dof = _effective_samples(ev.vector, len(passages)) - int(mask.sum())
    s2 = float(ev.vector @ ev.vector) / max(dof, 1.0) * ev.vector.size
    try:
        cov = np.linalg.pinv(j.T @ j) * s2 / ev.vector.size
        std[mask] = np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        std[mask] = np.inf
    return FitResult(
        candidate,
        passages,
        x,
        std,
        float(r_null @ r_null),
        float(ev.vector @ ev.vector),
        ev,
        int(sol.nfev),
        jac_full,
    )


def joint_candidate(parts: Sequence[Candidate]) -> Candidate:
    """Several effects as one candidate, to fit their parameters together (the joint refit of
    :func:`vbi.loop.driver.run_loop`): the parameters side by side, renamed ``"i:name"`` (``i``
    the effect's place in ``parts``; :func:`vbi.loop.effects.layout` of the joint candidate is
    the effects' layouts one after the other), and the overrides of each effect in order, each
    on the scenario the earlier ones made (an effect that scales what the scenario declares,
    such as a group's load factor, scales what the earlier ones left).

    Parameters
    ----------
    parts : sequence of Candidate
        The effects, in the order they were accepted.

    Returns
    -------
    Candidate
        Effect ``"joint"``, target the parts' labels joined by ``" + "``.
    """
    parts = list(parts)
    params = tuple(
        dataclasses.replace(p, name=f"{i}:{p.name}")
        for i, c in enumerate(parts)
        for p in c.parameters
    )

    def overrides(v: Mapping[str, float], sc: Scenario) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for i, c in enumerate(parts):
            ov = c.overrides({p.name: v[f"{i}:{p.name}"] for p in c.parameters}, sc)
            out.update(ov)
            sc = apply_overrides(sc, ov)
        return out

    return Candidate("joint", " + ".join(c.label for c in parts), params, overrides)


def effect_vector(candidate: Candidate, parameters: Mapping[str, Any], names: Sequence[str]):
    """The fit vector (:func:`vbi.loop.effects.layout`) of ``candidate`` at the values the
    loop reports (``parameters``: a shared parameter's value, a per-passage one's
    ``{passage name: value}``; ``names`` the passages in order)."""
    out = []
    for p, own in layout(candidate, len(names)):
        v = parameters[p.name]
        out.append(float(v if own is None else v[names[own]]))
    return np.array(out, float)
