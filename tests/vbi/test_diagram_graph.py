"""The Diagram graph (vbi.diagram_graph) lists and draws the wires the assembly makes.

Reference: vbi/diagram.py and vehicles/linear_kinds.py wire a linear vehicle built as three
systems (``composed_systems``) with six connections: vehicle -> contact (contact points, wheel
kinematics), contact -> vehicle (wheel forces), vehicle -> bridge (contact points),
contact -> bridge (deck forces), bridge -> contact (deck kinematics).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from vbi.diagram import build_coupled_model  # noqa: E402
from vbi.diagram_graph import Connection, diagram_connections, plot_diagram  # noqa: E402
from vbi.scenario import load_scenario  # noqa: E402
from vehicles.linear_kinds import composed_systems  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def test_connections_and_drawing_of_the_composed_linear_vehicle():
    sc = load_scenario(EXAMPLES / "sprung_mass.toml").replace(**{"bridge.n_modes": 4})
    with composed_systems():
        model = build_coupled_model(sc)
    wires = diagram_connections(model.diagram)
    expected = {
        Connection("vehicle", "contact_points", "contact", "contact_points"),
        Connection("vehicle", "wheel_kinematics", "contact", "wheel_kinematics"),
        Connection("contact", "wheel_forces", "vehicle", "wheel_forces"),
        Connection("vehicle", "contact_points", "bridge", "contact_points"),
        Connection("contact", "deck_forces", "bridge", "deck_forces"),
        Connection("bridge", "deck_kinematics", "contact", "deck_kinematics"),
    }
    assert set(wires) == expected and len(wires) == 6  # the loggers are hidden
    # with the loggers: one more wire per logged port
    everything = diagram_connections(model.diagram, hide=())
    assert len(everything) == 6 + len(model.logged)
    ax = plot_diagram(model.diagram)
    assert len(ax.patches) == 6  # one arrow per wire
    assert sorted(t.get_text() for t in ax.texts if "\u2192" not in t.get_text()) == [
        "bridge",
        "contact",
        "vehicle",
    ]
