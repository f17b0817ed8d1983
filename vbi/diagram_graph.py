"""The graph of a Drake Diagram (its systems and the port connections between them), listed
and drawn with matplotlib.

Drake's own drawing (``Diagram.GetGraphvizString`` with
``pydrake.systems.drawing.plot_system_graphviz``) needs the Graphviz ``dot`` program, which a
pip install does not bring; this module needs only matplotlib. The systems are placed on one
row in the Diagram's order and each connection is an arc from the output port to the input
port: arcs above the row run left to right, arcs below run right to left (the feedback of a
coupled vehicle-bridge Diagram), each labelled ``output -> input``.
"""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt  # the caller's backend (inline in a notebook)
from matplotlib.patches import FancyArrowPatch

__all__ = ["Connection", "diagram_connections", "plot_diagram"]

#: systems left out of the drawing by default: the loggers the assembly adds to every output
LOGGERS = ("VectorLogSink",)


@dataclass(frozen=True)
class Connection:
    """One wire of a Diagram: ``source.output -> target.input`` (system names)."""

    source: str
    output: str
    target: str
    input: str


def _shown(name: str, hide: tuple[str, ...]) -> bool:
    return not any(h in name for h in hide)


def diagram_connections(diagram, *, hide: tuple[str, ...] = LOGGERS) -> list[Connection]:
    """The connections between the subsystems of ``diagram``.

    Parameters
    ----------
    diagram : pydrake.systems.framework.Diagram
    hide : tuple of str
        Systems whose name contains one of these are left out, with their wires.

    Returns
    -------
    list of Connection
        In the order of the Diagram's systems (targets), then input ports.
    """
    order = {s.get_name(): k for k, s in enumerate(diagram.GetSystems())}
    out = []
    for (target, i_in), (source, i_out) in diagram.connection_map().items():
        if not (_shown(source.get_name(), hide) and _shown(target.get_name(), hide)):
            continue
        out.append(
            Connection(
                source.get_name(),
                source.get_output_port(i_out).get_name(),
                target.get_name(),
                target.get_input_port(i_in).get_name(),
            )
        )
    return sorted(out, key=lambda c: (order[c.target], c.input, order[c.source], c.output))


def plot_diagram(diagram, ax=None, *, hide: tuple[str, ...] = LOGGERS):
    """Draw the systems of ``diagram`` and the wires between them.

    Parameters
    ----------
    diagram : pydrake.systems.framework.Diagram
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if ``None``.
    hide : tuple of str
        Systems left out (by default the loggers).

    Returns
    -------
    matplotlib.axes.Axes
        With one box per system shown and one arrow per connection (``ax.patches``).
    """
    names = [s.get_name() for s in diagram.GetSystems() if _shown(s.get_name(), hide)]
    wires = diagram_connections(diagram, hide=hide)
    if ax is None:
        _, ax = plt.subplots(figsize=(max(6.0, 3.2 * len(names)), 4.5))
    x = {n: 3.0 * k for k, n in enumerate(names)}
    for n in names:
        ax.text(
            x[n], 0.0, n, ha="center", va="center", fontsize=10,
            bbox=dict(boxstyle="round,pad=0.5", fc="#e8eef7", ec="#34495e"),
        )  # fmt: skip
    seen: dict[tuple[str, str], int] = {}
    for w in wires:
        pair = (w.source, w.target)
        k = seen.get(pair, 0)
        seen[pair] = k + 1
        x0, x1 = x[w.source], x[w.target]
        forward = x1 > x0
        y0 = 0.25 if forward else -0.25
        if w.source == w.target:  # a system feeding itself: a loop above its box
            x0, x1, rad = x0 - 0.4, x0 + 0.4, -1.5 - 0.3 * k
        else:
            rad = -(0.35 + 0.18 * k)  # counter-clockwise bend: above left to right
        ax.add_patch(
            FancyArrowPatch(
                (x0, y0), (x1, y0), connectionstyle=f"arc3,rad={rad}",
                arrowstyle="-|>", mutation_scale=12, lw=1.0, color="#2c3e50",
            )
        )  # fmt: skip
        height = -rad * abs(x1 - x0) / 2 if w.source != w.target else 0.7 + 0.25 * k
        ym = y0 + (height if forward or w.source == w.target else -height)
        ax.text(
            (x0 + x1) / 2, ym, f"{w.output} \u2192 {w.input}", ha="center",
            va="bottom" if ym > 0 else "top", fontsize=7, color="#2c3e50",
            bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.85),
        )  # fmt: skip
    span = max(x.values(), default=0.0)
    ax.set_xlim(-1.6, span + 1.6)
    ax.set_ylim(-0.6 - 0.6 * span / 3, 0.6 + 0.6 * span / 3)
    ax.set_axis_off()
    ax.set_title(diagram.get_name() or "Diagram")
    return ax
