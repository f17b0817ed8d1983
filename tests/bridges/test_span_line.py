"""The line of spans on elastic supports (bridges.span_line) against closed forms.

References
----------
Blevins, R. D. (1979). Formulas for Natural Frequency and Mode Shape, table 8-1: beam
frequencies omega = (beta L)^2 / L^2 sqrt(EI / m) with beta L = n pi (pinned-pinned), 4.730041
(clamped-clamped), 3.926602 (clamped-pinned: the symmetric modes of two equal continuous spans).
Gere and Goodno, Mechanics of Materials, app. G: mid-span deflection P L^3 / (48 EI) of a
simply supported beam; on springs k at both ends the rigid-body sag P / (2 k) adds.
Three-moment equation (Clapeyron; Timoshenko and Young, Theory of Structures, 1965, sec. 9.1)
for two equal continuous spans under P at a in span 1: M_B = -P a (L^2 - a^2) / (4 L^2).
"""

import math

import numpy as np
import pytest

from bridges.span_line import SpanLine, fixity_stiffness, span_line_modal_model

L, EI, M = 20.0, 1.0e9, 1.0e4


def _line(**kw) -> SpanLine:
    kw.setdefault("spans_m", [L, L])
    kw.setdefault("elements_per_span", 40)
    return SpanLine.build(flexural_rigidity_Nm2=EI, mass_per_length_kg_per_m=M, **kw)


def _freq(beta_l: float, length: float = L) -> float:
    return (beta_l / length) ** 2 * math.sqrt(EI / M) / (2 * math.pi)


def test_fixity_zero_gives_the_simply_supported_spans():
    model = span_line_modal_model(_line(), n_modes=6)
    ref = np.repeat([_freq(n * math.pi) for n in (1, 2, 3)], 2)  # two equal spans
    err = np.max(np.abs(model.frequencies_hz / ref - 1))
    print(f"hinged two-span line: frequency error {err:.2e}")
    # measured 2.1e-6 (40 elements per span; Hermite elements converge as h^4); 3x
    assert err < 7e-6


def test_fixity_one_gives_the_fixed_fixed_beam():
    line = _line(spans_m=[L], support_rotational_Nm_per_rad=[fixity_stiffness(1.0, EI, L)])
    model = span_line_modal_model(line, n_modes=2)
    ref = np.array([_freq(4.730040744862704), _freq(7.853204624095838)])
    err = np.max(np.abs(model.frequencies_hz / ref - 1))
    print(f"clamped span: frequency error {err:.2e}")
    # measured 1.0e-6; 3x
    assert err < 3e-6


def test_fixity_mapping_is_monforton_wu():
    # f = 1 / (1 + 3 EI / (k L)): the stiffness of f = 0.5 is 3 EI / L, 0 is free, 1 rigid
    assert fixity_stiffness(0.5, EI, L) == pytest.approx(3 * EI / L, rel=1e-15)
    assert fixity_stiffness(0.0, EI, L) == 0.0
    assert math.isinf(fixity_stiffness(1.0, EI, L))
    with pytest.raises(ValueError, match="fixity"):
        fixity_stiffness(1.2, EI, L)


def test_continuity_one_gives_the_continuous_two_span_beam():
    line = _line(continuity_Nm_per_rad=[math.inf])
    model = span_line_modal_model(line, n_modes=4)
    # antisymmetric modes: a simply supported span; symmetric ones: clamped-pinned spans
    ref = np.array([_freq(math.pi), _freq(3.926602312047919), _freq(2 * math.pi), _freq(7.068583)])
    err = np.max(np.abs(model.frequencies_hz / ref - 1))
    print(f"continuous two-span beam: frequency error {err:.2e}")
    # measured 6.1e-7 (the 4th closed form is given to 7 digits); 3x
    assert err < 2e-6


def test_vertical_support_spring_against_closed_form_deflection():
    k = 2.0e7
    line = _line(spans_m=[L], support_vertical_N_per_m=[k])
    model = span_line_modal_model(line, n_modes=3)
    g = model.static_influence.lines(np.array([L / 2]), "displacement")
    w = g.evaluate(np.array([L / 2]))[0][0, 0]  # per unit upward force
    ref = L**3 / (48 * EI) + 1.0 / (2 * k)
    print(f"spring supports: {w:.6e} against {ref:.6e}")
    # nodal values of Euler-Bernoulli elements are exact: round-off of the sparse solve
    # (measured 8.0e-12, the condition of K); about 5x
    assert w == pytest.approx(ref, rel=4e-11)


@pytest.mark.parametrize("a", [L / 2, 0.25 * L])
def test_continuous_beam_moment_against_three_moment_equation(a):
    line = _line(continuity_Nm_per_rad=[math.inf])
    model = span_line_modal_model(line, n_modes=4)
    x = np.array([a, L])  # under the load, over the interior support
    kappa = model.static_influence.lines(x, "curvature").evaluate(np.array([a]))[0][0]
    m_b = -a * (L**2 - a**2) / (4 * L**2)  # per unit downward load (hogging negative)
    m_a = a * (L - a) / L + m_b * a / L  # simply supported moment + the support moment's share
    # a unit upward force: moments of the opposite sign; EI w'' = M
    got = EI * kappa
    print(f"a = {a}: moments {got} against {[-m_a, -m_b]}")
    # load on a node: the element curvatures are exact, round-off of the sparse solve remains
    # (measured 3.4e-12 relative at most); about 10x
    assert got == pytest.approx([-m_a, -m_b], rel=4e-11)


def test_mode_curvatures_converge_at_second_order():
    # modes of one span: exact curvature -k^2 sin(k x) (shapes scaled to a unit largest
    # deflection, the sign fixed at each mode's first crest x = L / (2 n)); at the nodes of
    # the coarser mesh
    x = np.linspace(0.0, L, 21)
    n = np.arange(1, 4)
    k = n * math.pi / L
    errs = []
    for ne in (40, 80):
        model = span_line_modal_model(_line(spans_m=[L], elements_per_span=ne), n_modes=3)
        sign = np.sign(model.vertical.evaluate(L / (2 * n))[0].diagonal())
        exact = -(k**2) * np.sin(np.outer(x, k)) * sign
        errs.append(np.max(np.abs(model.vertical.curvature(x) - exact)) / np.max(np.abs(exact)))
    order = math.log2(errs[0] / errs[1])
    print(f"curvature errors {errs}, order {order:.2f}")
    # measured 4.6e-3 and 1.15e-3 (mode 3), order 2.00 (coarser meshes are pre-asymptotic:
    # 2.5e-2 at 20 elements, mode 3 at the span end, where the curvature is extrapolated)
    assert 1.8 < order < 2.2
    assert errs[1] < 3.5e-3


def test_bad_inputs_are_named():
    with pytest.raises(ValueError, match="support_vertical_N_per_m has 2 entries"):
        _line(spans_m=[L, L], support_vertical_N_per_m=[1e7, 1e7])
    with pytest.raises(ValueError, match="elements_per_span"):
        _line(elements_per_span=1)
    with pytest.raises(ValueError, match="n_modes = 500"):
        _line().modes(500)
