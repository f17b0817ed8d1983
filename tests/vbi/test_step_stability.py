"""The explicit integrators' growth factor per step (vbi.integrators.step_amplification) is
Drake's one-step map, and a fixed-step run that would be unstable for a bridge mode is refused
before it starts (vbi.validation.check_runnable).

Reference: the one-step map of a linear system is a matrix; one step from each unit initial
state gives its columns exactly, so Drake's own integrator measures it (no tableau assumed).
The stability boundaries cited in the test are those of Hairer & Wanner, *Solving ODEs II*,
sec. IV.2 (RK3 on the imaginary axis: |w h| <= sqrt(3); RK4: 2 sqrt(2)) and of the
Stormer-Verlet/symplectic Euler map (w h <= 2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import LeafSystem

from vbi.config import ScenarioError
from vbi.integrators import step_amplification
from vbi.scenario import load_scenario
from vbi.validation import check_runnable

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"
EXPLICIT = (
    "explicit_euler",
    "runge_kutta2",
    "runge_kutta3",
    "bogacki_shampine3",
    "runge_kutta5",
    "semi_explicit_euler",
)


class Oscillator(LeafSystem):
    """x'' + 2 zeta w x' + w^2 x = 0 with a position and a velocity state (as the modal bridge
    declares its modal coordinates: semi-explicit Euler needs that split)."""

    def __init__(self, omega: float, zeta: float):
        super().__init__()
        self._w, self._z = omega, zeta
        self.DeclareContinuousState(1, 1, 0)

    def DoCalcTimeDerivatives(self, context, derivatives):
        x, v = context.get_continuous_state_vector().CopyToVector()
        derivatives.get_mutable_vector().SetFromVector(
            [v, -(self._w**2) * x - 2.0 * self._z * self._w * v]
        )


def drake_growth(integrator: str, omega: float, zeta: float, h: float) -> float:
    """Spectral radius of Drake's one fixed step on x'' + 2 zeta w x' + w^2 x = 0."""
    system = Oscillator(omega, zeta)
    columns = []
    for x0 in np.eye(2):
        sim = Simulator(system)
        ctx = sim.get_mutable_context()
        ctx.SetContinuousState(x0)
        integ = ResetIntegratorFromFlags(sim, integrator, h)
        integ.set_fixed_step_mode(True)
        sim.Initialize()
        sim.AdvanceTo(h)
        columns.append(ctx.get_continuous_state_vector().CopyToVector())
    return float(np.abs(np.linalg.eigvals(np.column_stack(columns))).max())


@pytest.mark.parametrize("integrator", EXPLICIT)
@pytest.mark.parametrize("omega_h, zeta", [(0.5, 0.0), (1.7, 0.02), (2.2, 0.05), (3.1, 0.0)])
def test_growth_factor_is_drakes_one_step_map(integrator, omega_h, zeta):
    h = 1e-3
    omega = omega_h / h
    ours = float(step_amplification(integrator, np.array([omega]), np.array([zeta]), h)[0])
    # a few ulps of rounding in Drake's stages
    assert ours == pytest.approx(drake_growth(integrator, omega, zeta, h), rel=1e-9)


def test_stability_boundaries():
    """RK3 is stable for an undamped mode up to w h = sqrt(3), semi-explicit Euler up to 2."""
    rk3 = step_amplification("runge_kutta3", np.sqrt(3.0) * np.array([0.999, 1.001]), 0.0, 1.0)
    assert rk3[0] <= 1.0 < rk3[1]
    se = step_amplification("semi_explicit_euler", np.array([1.999, 2.001]), 0.0, 1.0)
    assert se[0] == pytest.approx(1.0, abs=1e-12) and se[1] > 1.0
    assert step_amplification("radau3", np.array([1e6]), 0.0, 1.0) is None


def test_unstable_bridge_mode_is_refused_before_the_run():
    """The sprung mass with 20 modes and RK3 at 1 ms: mode 18 (1326 Hz, w h = 8.3) would grow
    without bound (the run diverged at t = 0.007 s before this check); the error names it."""
    sc = load_scenario(EXAMPLES / "sprung_mass.toml").replace(
        **{
            "bridge.n_modes": 20,
            "simulation.integrator": "runge_kutta3",
            "simulation.fixed_step": True,
            "simulation.time_step_s": 1e-3,
        }
    )
    with pytest.raises(ScenarioError) as err:
        check_runnable(sc)
    msg = str(err.value)
    assert "runge_kutta3" in msg and "simulation.time_step_s" in msg and "bridge mode" in msg
    # the same run with the modes RK3 can carry at 1 ms (w h <= sqrt(3): f <= 276 Hz)
    ok = sc.replace(**{"bridge.n_modes": 8})
    check_runnable(ok)
