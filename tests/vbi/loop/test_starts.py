"""The screening starts of the loop's frequency-setting parameters (vbi.loop.effects)."""

from __future__ import annotations

import numpy as np
import pytest

from vbi.loop.effects import CONTACT_STARTS, FREQUENCY_STARTS


def test_contact_starts_step_the_tangent_stiffness_as_documented():
    # F = k1 d + k2 d^2 carrying W = k1 d0, with k2 = a k1 / d0: the static deflection solves
    # a (d/d0)^2 + d/d0 - 1 = 0 and the tangent stiffness k1 + 2 k2 d is k1 sqrt(1 + 4 a)
    # (closed form); the starts step sqrt(k_t / k1) by 1.15 each (rho = 1.15^j)
    k1, d0 = 3e6, 0.0376
    a = np.array(CONTACT_STARTS)
    x = (-1.0 + np.sqrt(1.0 + 4.0 * a)) / (2.0 * a)
    d = x * d0
    k2 = a * k1 / d0
    assert k1 * d + k2 * d**2 == pytest.approx(np.full(a.size, k1 * d0), rel=1e-12)
    kt = k1 + 2.0 * k2 * d
    assert kt / k1 == pytest.approx(np.sqrt(1.0 + 4.0 * a), rel=1e-12)
    assert np.sqrt(kt / k1) == pytest.approx(1.15 ** np.arange(1, 6), rel=1e-12)


def test_frequency_starts_step_a_structural_frequency_by_about_ten_percent():
    # f ~ sqrt(k / m): a factor q on the stiffness moves f by sqrt(q); the starts, with the
    # null value 1, step it by sqrt(1.2) = 1.095 (the ratio of neighbouring starts within 2 %)
    q = np.sort(np.array((*FREQUENCY_STARTS, 1.0)))
    ratios = np.sqrt(q[1:] / q[:-1])
    assert ratios == pytest.approx(np.full(ratios.size, np.sqrt(1.2)), rel=0.02)
