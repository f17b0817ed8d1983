"""The fit's ``keep`` condition (vbi.loop.fit.fit): the best point of the optimizer's path that
keeps it, when the end does not (the loop's band evidence: a fit that drifts out of the band
it was to remove, issue 21)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vbi.loop.effects import Candidate, Parameter
from vbi.loop.fit import Evaluation, fit

T = np.linspace(0.0, 1.0, 50)


class _Line:
    """``r(x) = x T - 2 T``: least squares at x = 2, cost ``(x - 2)^2 |T|^2``."""

    def __init__(self):
        self.dataset = SimpleNamespace(passages=[SimpleNamespace(name="p0")])
        self.visited: list[float] = []

    def evaluate(self, candidate, x, passages):
        v = 0.0 if candidate is None else float(x[0])
        if candidate is not None:
            self.visited.append(v)
        return Evaluation(np.array([v]), (v - 2.0) * T, [], [])

    def jacobian(self, candidate, x, passages, r0):
        return T[:, None].copy()


def _candidate():
    return Candidate("demo", "", (Parameter("a", -5.0, 5.0, 0.5, null=0.0),), lambda v, sc: {})


def test_keep_returns_the_best_point_of_the_path_that_keeps_the_condition():
    obj = _Line()
    free = fit(obj, _candidate(), [0])
    assert free.x[0] == pytest.approx(2.0, abs=1e-6)
    obj = _Line()
    kept = fit(obj, _candidate(), [0], keep=lambda ev: ev.x[0] <= 1.5)
    inside = [v for v in obj.visited if v <= 1.5]
    assert inside and kept.x[0] == max(inside)  # the cost falls towards 2: the largest kept
    assert kept.cost == pytest.approx((kept.x[0] - 2.0) ** 2 * float(T @ T))
    assert kept.evaluation.x[0] == kept.x[0]
    # nothing on the path keeps it: the end, as without the condition
    obj = _Line()
    none = fit(obj, _candidate(), [0], keep=lambda ev: False)
    assert none.x[0] == pytest.approx(2.0, abs=1e-6)
