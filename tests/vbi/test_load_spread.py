"""Load spreading by the rail and sleepers (issue 20 item 3): the response under the spread
load against the closed-form convolution of the point-load influence line with the kernel.

References
----------
Hetenyi, M. (1946). Beams on Elastic Foundation, ch. 2: the foundation pressure under a point
load on an infinite beam, k(x) = exp(-|x|/L) (cos |x|/L + sin |x|/L) / (2 L), whose Fourier
transform is 1 / (1 + (xi L)^4 / 4) (the beam's equation EI w'''' + k w = P delta).
EN 1991-2:2003 sec. 6.3.6.1: a point force shared 1/4, 1/2, 1/4 by three sleepers.
Influence lines of a simply supported beam (any structural-analysis text, e.g. Hibbeler,
Structural Analysis, ch. 6): moment at x under a unit load at a, a (L - x) / L for a <= x and
x (L - a) / L beyond; deflection from the elastic curve of a point load.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from bridges.modal_model import TabulatedModeShapes, simply_supported_beam
from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.scenario import scenario_from_dict
from vbi.simulate import static_equilibrium
from vbi.track.load_spread import load_spread, sleeper_spread, winkler_kernel, winkler_spread

# the Lerelva stringer panel (../shared/datasets/lerelva_stringer): 4.17 m, gauge s2 at 1.085 m
SPAN, X_S, E, I, MU = 4.17, 1.085, 2.1e11, 8.05e-4, 270.0
EI = E * I


def _winkler_moments(x: float, j: int, length: float) -> float:
    """``int_0^x t^j k(t) dt`` of the Winkler kernel in closed form: ``k(t) = Re[(1 - i)
    exp(c |t| / L)] / (2 L)``, ``c = -1 + i``, and ``int_0^X t^j e^{g t} dt = [e^{g t}
    sum_r (-1)^r j! / (j - r)! t^(j - r) / g^(r + 1)]_0^X`` (repeated integration by parts)."""
    g = complex(-1.0, 1.0) / length
    big = abs(x)

    def antiderivative(t: float) -> complex:
        return np.exp(g * t) * sum(
            (-1) ** r * math.factorial(j) / math.factorial(j - r) * t ** (j - r) / g ** (r + 1)
            for r in range(j + 1)
        )

    value = np.real(complex(1.0, -1.0) * (antiderivative(big) - antiderivative(0.0))) / (2 * length)
    return float(np.sign(x) ** (j + 1) * value) if x != 0 else 0.0


def convolved(pieces, a: float, length: float) -> float:
    """``int p(a + x) k(x) dx`` for a piecewise polynomial ``p`` (``pieces``: (y0, y1,
    Polynomial in y), zero elsewhere), in closed form piece by piece."""
    total = 0.0
    for y0, y1, poly in pieces:
        shifted = poly(Polynomial([a, 1.0]))  # p(a + x) as a polynomial in x
        x0, x1 = y0 - a, y1 - a
        for j, cj in enumerate(shifted.coef):
            m1 = _winkler_moments(x1, j, length)
            m0 = _winkler_moments(x0, j, length)
            total += cj * (m1 - m0)
    return total


def moment_line(x: float):
    """Moment influence line at ``x`` (sagging positive, per unit downward load)."""
    return [
        (0.0, x, Polynomial([0.0, (SPAN - x) / SPAN])),
        (x, SPAN, Polynomial([x, -x / SPAN])),
    ]


def deflection_line(x: float):
    """Deflection influence line at ``x`` [m per N, upward positive] of a downward unit load."""
    s = 1.0 / (6.0 * SPAN * EI)
    a = Polynomial([0.0, 1.0])
    left = -s * (SPAN - x) * a * (2 * SPAN * x - x * x - a * a)  # load at a <= x
    b = SPAN - a
    right = -s * x * b * (SPAN**2 - b * b - x * x)  # load at a >= x
    return [(0.0, x, left), (x, SPAN, right)]


def point_value(pieces, a: np.ndarray) -> np.ndarray:
    out = np.zeros_like(a)
    for y0, y1, poly in pieces:
        inside = (a >= y0) & (a <= y1)
        out[inside] = poly(a[inside])
    return out


def test_winkler_rule_transmits_the_load_and_filters_as_the_closed_form():
    # sum of the weights = the load; cos(xi x) spread = 1 / (1 + (xi L)^4 / 4) (Hetenyi's
    # transform), for the rule's truncation at 5 pi L / 2 and its Gauss-Legendre points
    length = 0.5
    rule = winkler_spread(length)
    assert rule.weights.sum() == pytest.approx(1.0, abs=1e-15)
    assert np.allclose(rule.offsets_m, -rule.offsets_m[::-1])
    xi = np.linspace(0.0, 4.0, 41) / length
    spread = rule.spread(lambda s: np.cos(np.outer(s, xi)))(np.zeros(1))[0]
    exact = 1.0 / (1.0 + (xi * length) ** 4 / 4.0)
    err = np.max(np.abs(spread - exact))
    print(f"Winkler rule: max error of the spread cosine {err:.2e}")
    # measured 1.9e-4 (the truncated tail of the kernel, exp(-5 pi / 2) = 3.9e-4 of its peak);
    # 3x
    assert err < 6e-4
    # the kernel itself integrates to one (Hetenyi): closed-form moments of order 0
    assert 2 * _winkler_moments(1e3, 0, length) == pytest.approx(1.0, abs=1e-14)
    assert winkler_kernel(0.0, length) == pytest.approx(1.0 / (2 * length))


@pytest.mark.parametrize(("kernel", "length"), [("winkler", 0.3), ("winkler", 0.6)])
def test_moment_under_spread_load_against_closed_form_convolution(kernel, length):
    """Static modal moment at the gauge under the spread load (120 modes, shapes from
    ModalModel.contact_vertical) against the closed-form convolution of the moment influence
    line with the Winkler kernel, for load positions from 2 m before the span to 2 m after
    (near the ends the part of the load beyond the span falls on the abutment: the influence
    line is zero there)."""
    model = simply_supported_beam(
        spans_m=[SPAN],
        youngs_modulus_Pa=E,
        second_moment_m4=I,
        mass_per_length_kg_per_m=MU,
        n_modes=120,
    ).with_load_spread(load_spread(kernel, length))
    a = np.linspace(-2.0, SPAN + 2.0, 161)
    k = model.vertical.wavenumber_per_m
    stiffness = model.modal_masses_kg * model.omegas**2
    # unit downward load: q = -phi_c / (m w^2); sagging moment EI w'' at the gauge
    q = -model.contact_vertical.evaluate(a)[0] / stiffness
    moment = EI * (q * (-(k**2) * np.sin(k * X_S))).sum(axis=1)
    ref = np.array([convolved(moment_line(X_S), ai, length) for ai in a])
    err = np.max(np.abs(moment - ref)) / ref.max()
    point = point_value(moment_line(X_S), a)
    print(
        f"{kernel} L = {length}: moment error {err:.2e} of the peak; spread peak / point peak "
        f"{ref.max() / point.max():.4f}"
    )
    # measured 9.7e-7 (L = 0.3) and 8.7e-7 (L = 0.6): the closed-form spread sines converge
    # as n^-3.4 (60 modes 9e-6, 120 modes 8.5e-7; point loads: 3.9e-3 with 120 modes, as 1/n)
    # and their Hermite table (8 points per L) adds ~1e-7; 3x of the larger
    assert err < 3e-6
    # physics: the spread lowers the peak below the point load's
    assert ref.max() < point.max()


def test_sleeper_distribution_equals_three_point_loads():
    # EN 1991-2 6.3.6.1: the spread shapes are 1/4, 1/2, 1/4 of the shapes at -a, 0, a,
    # exactly (same modes, so the same floating-point sums up to the order of addition)
    model = simply_supported_beam(
        spans_m=[SPAN, 3.0],
        youngs_modulus_Pa=E,
        second_moment_m4=I,
        mass_per_length_kg_per_m=MU,
        n_modes=40,
    )
    spread = model.with_load_spread(sleeper_spread(0.41)).contact_vertical
    s = np.linspace(-1.0, SPAN + 4.0, 57)
    phi = model.vertical.evaluate
    expected = 0.25 * phi(s - 0.41)[0] + 0.5 * phi(s)[0] + 0.25 * phi(s + 0.41)[0]
    assert np.max(np.abs(spread.evaluate(s)[0] - expected)) < 1e-15


def _scenario(track: dict, vehicle: dict | None = None, sensors: dict | None = None) -> dict:
    return {
        "simulation": {
            "integrator": "radau3",
            "time_step_s": 1e-3,
            "duration_s": 0.01,
            "output_rate_hz": 1000.0,
        },
        "bridge": {
            "kind": "simply_supported",
            "spans_m": [SPAN],
            "youngs_modulus_Pa": E,
            "second_moment_m4": I,
            "mass_per_length_kg_per_m": MU,
            "n_modes": 60,
            "sensors_m": sensors or {"gauge": X_S},
        },
        "vehicle": vehicle
        or {"kind": "moving_force", "speed_kmh": 10.0, "start_m": 0.0, "loads_N": [1.0]},
        "track": track,
    }


def _static_sensor(data: dict, quantity: str = "displacement", unit: str = "m") -> float:
    """The gauge's ``quantity`` [``unit``] in the Diagram's static equilibrium at t = 0."""
    model = build_coupled_model(scenario_from_dict(data))
    context = model.diagram.CreateDefaultContext()
    static_equilibrium(model, context)
    port = model.logged[f"bridge_{quantity}"]
    value = port.port.Eval(port.port.get_system().GetMyContextFromRoot(context))
    return float(value[port.columns.index(f"bridge_gauge_{quantity}_{unit}")])


@pytest.mark.parametrize("route", ["moving_force", "sprung_mass"])
def test_static_deflection_of_the_coupled_diagram_under_the_spread_load(route):
    """The Diagram's static deflection at the gauge (the bridge loaded through the spread
    shapes: ModalBridge for the moving force, the fused VerticalVbi for a sprung mass) against
    the closed-form convolution of the deflection influence line with the Winkler kernel, for a
    load 0.3 m from the support (part of it falls on the abutment) and at the gauge."""
    length, weight = 0.5, 1.0e5
    for start in (0.3, X_S):
        if route == "moving_force":
            vehicle = {"kind": "moving_force", "speed_kmh": 10.0, "start_m": start,
                       "loads_N": [weight]}  # fmt: skip
        else:  # a sprung mass of the same weight, stiff suspension (its static load is m g)
            params = {"mass_kg": weight / 9.81, "stiffness_N_per_m": 1e8}
            vehicle = {"kind": "sprung_mass", "speed_kmh": 10.0, "start_m": start,
                       "parameters": params}  # fmt: skip
        got = _static_sensor(_scenario({"load_spread_m": length}, vehicle))
        ref = weight * convolved(deflection_line(X_S), start, length)
        point = weight * point_value(deflection_line(X_S), np.array([start]))[0]
        err = abs(got - ref) / abs(ref)
        print(
            f"{route} at {start} m: deflection {got:.6e} m, closed form {ref:.6e} m, "
            f"point load {point:.6e} m, error {err:.2e}"
        )
        # measured 1.5e-8 (at 0.3 m) and 1.0e-7 (at the gauge), both routes: the 60 modes'
        # truncation of the deflection under the spread load; 3x
        assert err < 3e-7
        assert abs(got - point) > 30 * abs(got - ref)  # the spread is seen, not round-off


def test_zero_spread_is_the_point_load_bit_for_bit():
    base = _scenario({})
    zero = _scenario({"load_spread_m": 0.0, "load_spread_kernel": "en1991_sleepers"})
    assert _static_sensor(base) == _static_sensor(zero)


def test_load_spread_refused_where_it_does_not_apply():
    # the 3D (tyre) kinds meet the deck through lateral and torsional shapes too: refused
    with pytest.raises(ScenarioError, match=r"track.load_spread_m = 0.5 does not apply to "):
        scenario_from_dict({"vehicle": {"kind": "bogie_3d"}, "track": {"load_spread_m": 0.5}})
    with pytest.raises(ScenarioError, match=r"track.load_spread_kernel = 'rail' is not allowed"):
        scenario_from_dict(_scenario({"load_spread_m": 0.5, "load_spread_kernel": "rail"}))
    with pytest.raises(ScenarioError, match=r"track.load_spread_m = -0.1 is out of range"):
        scenario_from_dict(_scenario({"load_spread_m": -0.1}))


def test_tabulated_shapes_spread_as_the_closed_form_of_the_same_beam():
    """A modal table of the panel's 20 sine modes (grid 0.01 m: its cubic Hermite interpolant
    is within 1.3e-6 of mode 20) spread piece by piece (winkler_hermite_values) against the
    sines spread in closed form: the static moment at the gauge under the spread load."""
    beam = simply_supported_beam(
        spans_m=[SPAN], youngs_modulus_Pa=E, second_moment_m4=I, mass_per_length_kg_per_m=MU,
        n_modes=20,
    )  # fmt: skip
    grid = np.linspace(0.0, SPAN, 418)
    phi, dphi = beam.vertical.evaluate(grid)
    table = dataclasses.replace(beam, vertical=TabulatedModeShapes(grid, phi, dphi, taper_m=0.01))
    k = beam.vertical.wavenumber_per_m
    curvature = -(k**2) * np.sin(k * X_S) / (beam.modal_masses_kg * beam.omegas**2)
    a = np.linspace(-1.5, SPAN + 1.5, 121)
    length = 0.3
    spread = load_spread("winkler", length)
    moment = {
        name: EI * model.with_load_spread(spread).contact_vertical.evaluate(a)[0] @ curvature
        for name, model in (("sines", beam), ("table", table))
    }
    err = np.max(np.abs(moment["table"] - moment["sines"])) / np.max(np.abs(moment["sines"]))
    print(f"tabulated route against the closed form: {err:.2e} of the peak")
    # measured 3.6e-8 (the table's own interpolation error, the quadrature of the pieces and
    # the spread table of 8 points per L); 3x
    assert err < 1.1e-7


@pytest.mark.parametrize("route", ["moving_force", "sprung_mass"])
def test_static_correction_spreads_its_influence_lines_as_the_modes(route):
    """With the static correction (mode-acceleration method) the moment at the gauge under a
    static spread load is the closed-form convolution of the moment influence line with the
    Winkler kernel for any number of modes (here 6): the correction's influence lines go
    through the same spread (bridges.modal_model.spread_shapes) as the modes' shapes."""
    length, weight, start = 0.5, 1.0e5, 1.3
    if route == "moving_force":
        vehicle = {"kind": "moving_force", "speed_kmh": 10.0, "start_m": start,
                   "loads_N": [weight]}  # fmt: skip
    else:
        params = {"mass_kg": weight / 9.81, "stiffness_N_per_m": 1e8}
        vehicle = {"kind": "sprung_mass", "speed_kmh": 10.0, "start_m": start,
                   "parameters": params}  # fmt: skip
    ref = weight * convolved(moment_line(X_S), start, length)
    errors = {}
    for correction in (True, False):
        data = _scenario({"load_spread_m": length}, vehicle)
        data["bridge"].update(
            n_modes=6, strain_fibre_m={"gauge": -0.32}, static_correction=correction
        )
        errors[correction] = abs(_static_sensor(data, "moment", "Nm") / ref - 1)
    print(f"{route}: moment error with the correction {errors[True]:.1e}, modes alone "
          f"{errors[False]:.1e}")  # fmt: skip
    # measured 1.1e-8 with the correction, both routes (the spread tables of the lines and of
    # the modes); 6 modes alone 3.1e-4; 3x
    assert errors[True] < 3.5e-8
    assert errors[False] > 100 * errors[True]
