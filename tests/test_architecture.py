"""The package's layers import in one direction only, with no cycle and no lazy import of the
package's own modules (issue 9; ../shared/DESIGN.md sec. 2).

Layers, top to bottom (a module may import its own layer and the ones below)::

    faces       vbi.cli, studies                 command line, sweeps
    loop        vbi.loop                         measured data
    assembly    vbi.scenario, vbi.kinds, ...     scenario -> Diagram -> Result
    systems     vbi.systems, vehicles, ...       Drake LeafSystems, MultibodyPlant builders
    pure        bridges, vbi.contact, ...        no Drake diagrams: FE, CMS, laws, geometry

Every module must be placed in a layer (:data:`LAYERS`), by its own name or by a sub-package
placed whole, so a new module is a decision: an unplaced one fails the suite.
"""

from __future__ import annotations

import ast
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("vbi", "bridges", "vehicles", "studies")

#: (layer, modules), top to bottom. An entry ``"a.b"`` places that one module; ``"a.b.*"``
#: places the package ``a.b`` and every module under it. No entry catches a whole top-level
#: package that holds modules of several layers (``vbi``): each of its modules is listed.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("faces", ("vbi.cli", "studies.*")),
    ("loop", ("vbi.loop.*",)),
    (
        "assembly",
        (
            "vbi.scenario",
            "vbi.kinds",
            "vbi.scenario_parts",
            "vbi.diagram",
            "vbi.simulate",
            "vbi.results",
            "vbi.plots",
            "vbi.provenance",
            "vbi.run_folder",
            "vbi.progress",
            "vbi.overrides",
            "vbi.state_info",
            "vbi.validation",
            # the facts of one run derived once (prepared vehicle, reach, duration, extents)
            "vbi.run_plan",
            "vbi.diagram_graph",
            "vbi.backcalc_scenario",
            # the coupled Diagram linearized about equilibrium, response PSDs (issue 13)
            "vbi.linearize",
            "vbi.spectrum_files",
            # the warnings of a finished run (lift-off, deflection)
            "vbi.run_warnings",
        ),
    ),
    (
        "systems",
        (
            "vbi.systems.*",
            "vbi.motion",
            "vbi.equilibrium",
            "vbi.exponential",
            "vbi.newmark_vbi",
            "vbi.moving_force_route",
            "vbi.sensors_3d",
            "vehicles.*",
            # frequency responses of LinearVehicleModel (numpy; no Diagram)
            "vbi.frequency.*",
        ),
    ),
    (
        "pure",
        (
            "vbi",
            "bridges.*",
            "vbi.contact.*",
            "vbi.track.*",
            "vbi.signals",
            "vbi.config",
            "vbi.integrators",
            # seed 004's accuracy and stability deviations of a time step, eq 36's fit
            "vbi.seed004_indicators",
            # checked reading of the scenario's files (profiles, modal tables)
            "vbi.file_checks",
            # the one checked CSV reader of measured files, "did you mean", UTF-8 locator
            "vbi.checked_csv",
            # the one atomic file writer (study tables, result cache)
            "vbi.atomic_file",
            # the [sensors] gain and delay on a result table (pandas)
            "vbi.sensor_effects",
            # one BLAS thread in each worker of the loop's and the sweep's process pools
            "vbi.worker_threads",
        ),
    ),
)


def _places(entry: str, module: str) -> bool:
    """``entry`` places ``module``: the module itself, or a package with ``.*`` and all below."""
    if entry.endswith(".*"):
        package = entry[:-2]
        return module == package or module.startswith(package + ".")
    return module == entry


def layer_of(module: str, layers=LAYERS) -> int | None:
    """Index of ``module``'s layer (0 = top), by the longest entry placing it; ``None``: none."""
    best, best_len = None, -1
    for i, (_, entries) in enumerate(layers):
        for e in entries:
            if _places(e, module) and len(e) > best_len:
                best, best_len = i, len(e)
    return best


def unplaced_modules(modules, layers=LAYERS) -> list[str]:
    """The modules no entry of ``layers`` places."""
    return sorted(m for m in modules if layer_of(m, layers) is None)


def upward_imports(graph, layers=LAYERS) -> list[tuple[str, str]]:
    """Edges ``(importer, imported)`` where ``imported`` sits in a higher layer."""
    out = []
    for importer in sorted(graph.modules):
        li = layer_of(importer, layers)
        for imported in sorted(graph.find_modules_directly_imported_by(importer)):
            lj = layer_of(imported, layers)
            if li is not None and lj is not None and lj < li:
                out.append((importer, imported))
    return out


def import_cycles(graph) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles = []
    counter = 0
    for root in sorted(graph.modules):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.find_modules_directly_imported_by(root))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.find_modules_directly_imported_by(w)))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        cycles.append(sorted(comp))
    return cycles


@pytest.fixture(scope="module")
def graph():
    return grimp.build_graph(*PACKAGES, include_external_packages=False)


def test_every_module_has_a_layer(graph):
    unplaced = unplaced_modules(graph.modules)
    assert not unplaced, f"place these modules in a layer of LAYERS: {unplaced}"


def test_no_module_imports_a_layer_above_it(graph):
    bad = upward_imports(graph)
    lines = []
    for importer, imported in bad:
        for d in graph.get_import_details(importer=importer, imported=imported):
            lines.append(f"{importer}:{d['line_number']} imports {imported}")
    assert not bad, "upward imports:\n" + "\n".join(lines)


def test_no_import_cycle(graph):
    assert import_cycles(graph) == []


def _lazy_internal_imports() -> list[str]:
    """Imports of the package's own modules inside functions without a ``# lazy:`` reason."""
    found = []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            text = path.read_text()
            lines = text.splitlines()
            for node in ast.walk(ast.parse(text)):
                if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                    continue
                for sub in ast.walk(node):
                    if isinstance(sub, ast.ImportFrom):
                        names = [sub.module or ""]
                    elif isinstance(sub, ast.Import):
                        names = [a.name for a in sub.names]
                    else:
                        continue
                    if not any(n.split(".")[0] in PACKAGES for n in names):
                        continue
                    # the reason may stand anywhere from the def line to the import
                    if not any("# lazy:" in ln for ln in lines[node.lineno - 1 : sub.lineno]):
                        found.append(f"{path.relative_to(ROOT)}:{sub.lineno}: {names[0]}")
    return found


def test_no_lazy_import_of_the_package_own_modules():
    # a function-level import of our own modules is only allowed with a stated reason
    # ("# lazy: ..." in the function above the import: the command line's start-up time)
    assert _lazy_internal_imports() == []


def test_the_checks_catch_an_upward_import_and_a_cycle():
    # the same checks on a throw-away graph with one deliberate upward import and one cycle
    g = grimp.ImportGraph()
    for m in ("pkg", "pkg.top", "pkg.low", "pkg.a", "pkg.b"):
        g.add_module(m)
    g.add_import(importer="pkg.top", imported="pkg.low")  # downward: allowed
    g.add_import(importer="pkg.low", imported="pkg.top")  # upward: must be reported
    g.add_import(importer="pkg.a", imported="pkg.b")
    g.add_import(importer="pkg.b", imported="pkg.a")
    layers = (("top", ("pkg.top",)), ("low", ("pkg.low", "pkg.a", "pkg.b", "pkg")))
    assert unplaced_modules(g.modules, layers) == []
    assert upward_imports(g, layers) == [("pkg.low", "pkg.top")]
    assert sorted(map(tuple, import_cycles(g))) == [("pkg.a", "pkg.b"), ("pkg.low", "pkg.top")]


def test_an_unplaced_module_is_reported():
    # a new module of vbi that no entry names is reported, whatever layer its siblings sit in;
    # one inside a package placed whole (vbi.systems.*) is placed with it
    modules = ["vbi", "vbi.cli", "vbi.brand_new", "vbi.systems.brand_new", "vbi.loopy"]
    assert unplaced_modules(modules) == ["vbi.brand_new", "vbi.loopy"]
    assert layer_of("vbi.systems.brand_new") == layer_of("vbi.systems")
    # a package's name without ".*" places that module only
    assert unplaced_modules(["pkg", "pkg.sub"], (("low", ("pkg",)),)) == ["pkg.sub"]
