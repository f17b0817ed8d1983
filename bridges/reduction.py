"""From a line model (or a library bridge name) to a cached modal model for the coupled diagram.

:func:`reduce_line` joins the chain of issue 3: build the line (:mod:`bridges.line`), cut it into
substructures (:func:`line_substructures`), synthesize the system modes by component mode
synthesis (:func:`synthesize`: the paper's two-transformation method or Craig-Bampton; or the
full FE eigen-solution as a reference), sample them along the running surface
(:class:`~bridges.running_sampler.RunningSurfaceSampler`), label them
(:func:`bridges.report.classify_modes`) and store the resulting
:class:`~bridges.running_sampler.LineModalModel` on disk (:func:`bridges.cache.cached`).

Substructures and the bearings
    One substructure per span (element group ``span{k}``: girder beams or shells, warping
    elements, ring-frame masses) and one per pier (``pier{k}``: column and cap beams)
    *together with the bearings seated on its cap*. The bearings are massless springs
    between a girder node and a cap node; they go with the pier because the piers are the
    fixed (grounded) side, so every span floats (six rigid-body modes) and every pier
    substructure is restrained by its fixed base. The interface is then the girder side of
    the bearings: the girder nodes carrying them (and, in the frame model, their twist-rate
    nodes).

    This literal partition suits Craig-Bampton: the interface DOFs are kept as physical
    coordinates (fixed in the normal modes, constraint modes for the rest), so it does not
    matter that the pier substructure gives them no mass. It cannot work for the paper's
    method, whose substructure modes are computed with the interface *free*
    (:mod:`bridges.cms`): there the girder nodes of the bearings would be massless DOFs of
    the pier substructure, and every direction a bearing releases (the hinge rotation of a
    pinned bearing, the longitudinal slide of a sliding one, the rotations of a shell node)
    would have neither mass nor stiffness, so the substructure eigenproblem is singular.
    With ``bearing_cells=True`` (the default for ``method="paper"``) each pier substructure
    therefore also takes the girder elements that touch a bearing node (one mesh cell at each
    girder end, ring-frame masses there included): every node of every substructure then
    carries mass, the released directions become zero-frequency modes (kept with the
    rigid-body modes, inertia relief in the residual attachment modes), and the interface
    moves one cell into the girder. The assembled structure is the same either way: the
    union of the substructures is the whole line, element by element.

Damping
    ``damping=(f1_hz, zeta1, f2_hz, zeta2)`` is Rayleigh damping ``C = alpha M + beta K``
    (seed 003 eq. 2; Chopra eq. 11.4.9), hence the modal ratios
    ``alpha / (2 omega) + beta omega / 2`` (the system modes of either CMS method diagonalize
    ``Cz = alpha Mz + beta Kz``); a float is one modal ratio for every mode; ``None`` is
    undamped.

Cache
    The key holds every input: the library name with its :class:`~bridges.line.LineSpec`,
    model kind, mesh size and refinement (or, for a :class:`~bridges.line.BridgeLine`, a hash
    of its nodes, elements, constraints, running lines and sensors), the method, the mode
    counts and the damping, plus a fingerprint of the source of every module of the chain
    (:data:`CHAIN_MODULES`), so editing the FE code invalidates old entries. A hit for a
    library name builds nothing: it reads two small files.

References
----------
.. [1] Seed 003 sec. 2.2.3, eqs 1-19 (substructure modes, constraint and second
   transformation, Rayleigh damping).
.. [2] R. R. Craig, M. C. C. Bampton, "Coupling of substructures for dynamic analyses",
   AIAA J. 6(7), 1968, 1313-1319.
.. [3] A. K. Chopra, *Dynamics of Structures*, 4th ed., Prentice Hall, 2012, sec. 11.4.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib.util
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sp

from bridges.cache import cached, hash_inputs
from bridges.cms import ReducedModel, Substructure, craig_bampton, modal_synthesis
from bridges.eigen import Modes, modal_analysis
from bridges.fe.assembly import assemble
from bridges.library import build_bridge, get_bridge
from bridges.line import BridgeLine
from bridges.modal_model import rayleigh_coefficients, rayleigh_damping_ratios
from bridges.report import classify_modes
from bridges.running_sampler import LineModalModel, RunningSurfaceSampler
from bridges.station_influence import station_influence

__all__ = [
    "METHODS",
    "CHAIN_MODULES",
    "Damping",
    "line_substructures",
    "synthesize",
    "line_modes",
    "damping_ratios",
    "describe_modes",
    "reduce_line",
]

#: Reduction methods: the paper's synthesis (free-interface modes with residual attachment
#: modes, compatibility and second transformation), Craig-Bampton, full FE eigen-solution.
METHODS: tuple[str, ...] = ("paper", "craig_bampton", "full")

#: Modules whose source enters the cache key.
CHAIN_MODULES: tuple[str, ...] = (
    "bridges.line",
    "bridges.library",
    "bridges.girder",
    "bridges.pier",
    "bridges.sections_library",
    "bridges.fe.mesh",
    "bridges.fe.assembly",
    "bridges.fe.beam3d",
    "bridges.fe.shell_mitc4",
    "bridges.fe.spring",
    "bridges.fe.sections",
    "bridges.eigen",
    "bridges.cms",
    "bridges.cms_substructure",
    "bridges.cms_craig_bampton",
    "bridges.cms_result",
    "bridges.modal_model",
    "bridges.report",
    "bridges.running_sampler",
    "bridges.station_influence",
    "bridges.reduction",
    "vbi.track.geometry",
)

#: Rayleigh ``(f1 [Hz], zeta1, f2 [Hz], zeta2)``, one modal ratio [-], or ``None``.
Damping = tuple[float, float, float, float] | float | None


# -- substructures ---------------------------------------------------------------------------
def line_substructures(line: BridgeLine, *, bearing_cells: bool = False) -> list[Substructure]:
    """Cut a line model into span and pier substructures (module notes).

    Parameters
    ----------
    line : BridgeLine
        The line; its element groups must be ``span*``, ``pier*`` and ``bearings``.
    bearing_cells : bool
        Give each pier substructure the girder elements touching its bearings' girder nodes
        (needed by free-interface substructure modes, ``method="paper"``).

    Returns
    -------
    list of Substructure
        ``span1 ... span{n}`` then ``pier1 ... pier{n+1}`` (each pier with its bearings).

    Raises
    ------
    ValueError
        If the model has element groups other than spans, piers and bearings.
    """
    model = line.model
    spans, piers = line.span_names, line.pier_names
    known = {*spans, *piers, "bearings"}
    other = sorted({g.name for g in model.groups} - known)
    if other:
        raise ValueError(f"line model has element groups {other} outside {sorted(known)}")
    parts: dict[str, list[tuple[Any, np.ndarray]]] = {name: [] for name in (*spans, *piers)}
    node_pier = np.full(model.n_nodes, -1)
    for b in line.bearings:
        node_pier[b.girder_node] = b.pier
    for g in model.groups:
        n_el = len(g.connectivity)
        if g.name == "bearings":
            owner = np.array([b.pier for b in g.data["info"]])
            for k, name in enumerate(piers):
                parts[name].append((g, np.flatnonzero(owner == k)))
        elif g.name in piers:
            parts[g.name].append((g, np.arange(n_el)))
        else:
            pier_of = node_pier[g.connectivity].max(axis=1) if bearing_cells else np.full(n_el, -1)
            parts[g.name].append((g, np.flatnonzero(pier_of < 0)))
            for k in np.unique(pier_of[pier_of >= 0]):
                parts[piers[k]].append((g, np.flatnonzero(pier_of == k)))
    fixed_all = model.constrained_dofs
    subs = []
    for name, pieces in parts.items():
        pieces = [(g, idx) for g, idx in pieces if idx.size]
        nodes = np.unique(np.concatenate([g.connectivity[idx].ravel() for g, idx in pieces]))
        dofs = model.dofs_of(nodes)
        K = sp.csr_matrix((model.n_dofs, model.n_dofs))
        M = sp.csr_matrix((model.n_dofs, model.n_dofs))
        for g, idx in pieces:
            K = K + assemble(g.stiffness[idx], g.dofs[idx], model.n_dofs)
            M = M + assemble(g.mass[idx], g.dofs[idx], model.n_dofs)
        K, M = K.tocsr()[dofs][:, dofs], M.tocsr()[dofs][:, dofs]
        subs.append(
            Substructure(
                name=name,
                K=K,
                M=M,
                dofs=dofs,
                fixed_dofs=np.intersect1d(fixed_all, dofs),
                n_global_dofs=model.n_dofs,
                groups=tuple(sorted({g.name for g, _ in pieces})),
            )
        )
    return subs


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise ValueError(f"method = {method!r} must be one of {', '.join(map(repr, METHODS))}")


def synthesize(
    line: BridgeLine,
    *,
    method: str = "paper",
    substructure_modes: int | Mapping[str, int] = 30,
    n_modes: int | None = None,
    bearing_cells: bool | None = None,
) -> ReducedModel:
    """Component mode synthesis of a line.

    Parameters
    ----------
    line : BridgeLine
        The line model.
    method : {"paper", "craig_bampton"}
        :func:`bridges.cms.modal_synthesis` (free-interface modes with residual attachment
        modes, eqs 11-19) or :func:`bridges.cms.craig_bampton`.
    substructure_modes : int or mapping
        Normal modes kept per substructure (rigid-body modes included for ``"paper"``,
        fixed-interface modes for ``"craig_bampton"``), one count or ``{name: n}``.
    n_modes : int, optional
        System modes kept (default all reduced coordinates).
    bearing_cells : bool, optional
        See :func:`line_substructures` (default True for ``"paper"``, False for
        ``"craig_bampton"``).

    Returns
    -------
    ReducedModel
        Mass-normalized system modes on the line's global DOFs.
    """
    _check_method(method)
    if method == "full":
        raise ValueError("synthesize() does component mode synthesis; use line_modes() for 'full'")
    cells = (method == "paper") if bearing_cells is None else bool(bearing_cells)
    subs = line_substructures(line, bearing_cells=cells)
    if method == "paper":
        red = modal_synthesis(subs, substructure_modes, n_system_modes=n_modes)
    else:
        red = craig_bampton(subs, substructure_modes, n_system_modes=n_modes)
    red.info["bearing_cells"] = cells
    return red


def line_modes(
    line: BridgeLine,
    *,
    method: str = "paper",
    n_modes: int = 70,
    substructure_modes: int | Mapping[str, int] = 30,
) -> tuple[Modes, ReducedModel | None]:
    """The lowest system modes of a line by any method.

    Parameters
    ----------
    line : BridgeLine
        The line model.
    method : {"paper", "craig_bampton", "full"}
        Reduction method (``"full"``: sparse eigen-solution of the whole FE model).
    n_modes : int
        Number of modes (clipped to the reduced or free DOF count).
    substructure_modes : int or mapping
        Modes per substructure (CMS only).

    Returns
    -------
    modes : Modes
        Frequencies [Hz] and mass-normalized shapes on the global DOFs.
    reduced : ReducedModel or None
        The synthesis (``None`` for ``"full"``).
    """
    _check_method(method)
    if n_modes < 1:
        raise ValueError(f"n_modes = {n_modes} must be >= 1")
    if method == "full":
        modes = modal_analysis(line.model, min(int(n_modes), line.n_free_dofs))
        return modes, None
    red = synthesize(line, method=method, substructure_modes=substructure_modes, n_modes=n_modes)
    modes = Modes(
        frequencies_hz=red.frequencies_hz,
        eigenvalues=red.eigenvalues,
        shapes=red.shapes,
        free_dofs=line.model.free_dofs,
        n_rigid=int(np.count_nonzero(red.eigenvalues == 0)),
    )
    return modes, red


def damping_ratios(omega: np.ndarray, damping: Damping) -> np.ndarray:
    """Modal damping ratios [-] of circular frequencies ``omega`` [rad/s] (module notes)."""
    w = np.asarray(omega, dtype=float)
    if damping is None:
        return np.zeros_like(w)
    if isinstance(damping, int | float | np.floating):
        if not 0.0 <= float(damping) < 1.0:
            raise ValueError(f"damping ratio {damping} must lie in [0, 1)")
        return np.full_like(w, float(damping))
    values = tuple(float(x) for x in damping)
    if len(values) != 4:
        raise ValueError(f"Rayleigh damping needs (f1_hz, zeta1, f2_hz, zeta2), got {damping}")
    alpha, beta = rayleigh_coefficients(*values)
    out = np.zeros_like(w)
    out[w > 0] = rayleigh_damping_ratios(w[w > 0], alpha, beta)
    return out


def describe_modes(line: BridgeLine, modes: Modes) -> list[str]:
    """One label per mode from :func:`bridges.report.classify_modes`, e.g.
    ``"span2 vertical bending, 1 half-wave"`` or ``"pier3 pier longitudinal"``."""
    table = classify_modes(line.model, modes, line=line)
    out = []
    for row in table.itertuples():
        text = f"{row.group} {row.description}"
        if row.half_waves:
            text += f", {row.half_waves} half-wave" + ("s" if row.half_waves > 1 else "")
        out.append(text)
    return out


# -- the cached chain ------------------------------------------------------------------------
def _compute(
    *,
    line: BridgeLine,
    n_modes: int,
    method: str,
    substructure_modes: int | Mapping[str, int],
    damping: Damping,
    static_influence: bool = False,
) -> LineModalModel:
    """Reduce ``line`` and sample its modes (the uncached work of :func:`reduce_line`)."""
    modes, red = line_modes(
        line, method=method, n_modes=n_modes, substructure_modes=substructure_modes
    )
    zeta = damping_ratios(modes.omega, damping)
    how = (
        f"full FE eigen-solution ({line.n_free_dofs} free DOFs)"
        if red is None
        else f"{method} CMS, {substructure_modes} modes per substructure, "
        f"{red.n_reduced} coordinates"
    )
    source = (
        f"{line.spec.name} ({line.kind} model, mesh {line.mesh_size_m:g} m): {how}; "
        f"{modes.n_modes} modes; damping {damping!r}"
    )
    sampler = RunningSurfaceSampler(line)
    model = sampler.modal_model(
        modes.frequencies_hz,
        modes.shapes,
        damping_ratios=zeta,
        descriptions=describe_modes(line, modes),
        source=source,
    )
    if static_influence:
        # the station flexibility of the full FE model (bridges.station_influence)
        model = dataclasses.replace(model, static_influence=station_influence(line, sampler))
    return model


class _Job:
    """Builds the line (library name) or holds it (given line); all inputs are in the key."""

    def __init__(self, make_line: Callable[[], BridgeLine]) -> None:
        self.make_line = make_line

    def __call__(self, *, line_key: object, **inputs: Any) -> LineModalModel:
        return _compute(line=self.make_line(), **inputs)


@functools.lru_cache(maxsize=1)
def chain_fingerprint() -> str:
    """SHA-256 of the source files of :data:`CHAIN_MODULES` (part of every cache key)."""
    h = hashlib.sha256()
    for name in CHAIN_MODULES:
        spec = importlib.util.find_spec(name)
        h.update(name.encode())
        if spec is not None and spec.origin and Path(spec.origin).is_file():
            h.update(Path(spec.origin).read_bytes())
    return h.hexdigest()


def line_fingerprint(line: BridgeLine) -> str:
    """SHA-256 of what a reduction reads from a line: nodes, element groups (names, kinds,
    connectivity, matrices), constraints, running lines, sensors, bearings and the spec."""
    model = line.model
    groups = [(g.name, g.kind, g.connectivity, g.stiffness, g.mass) for g in model.groups]
    return hash_inputs(
        line.spec,
        line.kind,
        model.nodes,
        groups,
        model.constrained_dofs,
        dict(line.running.lines),
        line.sensors,
        line.bearings,
        line.mesh_size_m,
        line.pier_mesh_size_m,
    )


def reduce_line(
    line_or_name: BridgeLine | str,
    *,
    n_modes: int = 70,
    method: str = "paper",
    substructure_modes: int | Mapping[str, int] = 30,
    damping: Damping = None,
    kind: str | None = None,
    mesh_size_m: float | None = None,
    coarse: bool = False,
    cache: bool = True,
    cache_dir: str | Path | None = None,
    static_influence: bool = False,
) -> LineModalModel:
    """Modal model of a line of spans and piers, reduced by component mode synthesis.

    Parameters
    ----------
    line_or_name : BridgeLine or str
        A built line, or a name from :func:`bridges.library.bridge_names` (built here with
        ``kind``, ``mesh_size_m`` and ``coarse``, only on a cache miss).
    n_modes : int
        System modes kept (clipped to what the method yields).
    method : {"paper", "craig_bampton", "full"}
        The paper's synthesis (default), Craig-Bampton, or the full FE eigen-solution.
    substructure_modes : int or mapping
        Modes per substructure, one count or ``{"span1": n, ..., "pier1": n, ...}`` (CMS).
    damping : tuple of 4 floats, float or None
        Rayleigh ``(f1 [Hz], zeta1 [-], f2 [Hz], zeta2 [-])``, one modal ratio [-], or
        undamped.
    kind : {"frame", "shell"}, optional
        Model kind of a library bridge (default ``"frame"``); for a given line it must match
        ``line.kind`` if given.
    mesh_size_m : float, optional
        Girder mesh size of a library bridge [m] (default :data:`bridges.line.MESH_DEFAULTS`).
    coarse : bool
        Coarse mesh defaults of a library bridge.
    cache : bool
        Load from / store to the disk cache (:mod:`bridges.cache`).
    cache_dir : str or Path, optional
        Cache directory (default ``$VBI_CACHE_DIR`` or ``~/.cache/vbi``).
    static_influence : bool
        Also the static influence lines of the full FE model (its station flexibility,
        :mod:`bridges.station_influence`) for the static correction of sensor outputs.

    Returns
    -------
    LineModalModel
        Frequencies [Hz], unit modal masses [kg], damping ratios, centreline vertical /
        lateral [m] and torsion [rad] shapes, tyre-line shapes, mid-span sensors
        ``span{k}_midspan``, mode descriptions.

    Examples
    --------
    >>> from bridges.reduction import reduce_line
    >>> mm = reduce_line("seed003_mixed_line", n_modes=20, coarse=True)  # doctest: +SKIP
    >>> sorted(mm.sensors_m)  # doctest: +SKIP
    ['span1_midspan', 'span2_midspan', 'span3_midspan']
    """
    _check_method(method)
    if isinstance(substructure_modes, Mapping):
        substructure_modes = {str(k): int(v) for k, v in substructure_modes.items()}
    elif int(substructure_modes) < 1:
        raise ValueError(f"substructure_modes = {substructure_modes} must be >= 1")
    if not int(n_modes) >= 1:
        raise ValueError(f"n_modes = {n_modes} must be >= 1")
    if damping is not None and not isinstance(damping, int | float):
        damping = tuple(float(x) for x in damping)  # type: ignore[assignment]
    damping_ratios(np.ones(1), damping)  # validate before any work
    inputs: dict[str, Any] = {
        "n_modes": int(n_modes),
        "method": method,
        "substructure_modes": substructure_modes
        if isinstance(substructure_modes, Mapping)
        else int(substructure_modes),
        "damping": damping,
    }
    if static_influence:  # only then in the key: other entries stay valid
        inputs["static_influence"] = True
    if isinstance(line_or_name, str):
        model_kind = kind or "frame"
        spec = get_bridge(line_or_name)
        line_key: object = {
            "library": line_or_name,
            "spec": spec,
            "kind": model_kind,
            "mesh_size_m": None if mesh_size_m is None else float(mesh_size_m),
            "coarse": bool(coarse),
        }

        def make_line() -> BridgeLine:
            return build_bridge(
                line_or_name, kind=model_kind, mesh_size_m=mesh_size_m, coarse=coarse
            )
    else:
        line = line_or_name
        if kind is not None and kind != line.kind:
            raise ValueError(f"kind = {kind!r} but the given line is a {line.kind!r} model")
        if mesh_size_m is not None or coarse:
            raise ValueError("mesh_size_m and coarse apply to library names, not to built lines")

        def make_line() -> BridgeLine:
            return line

    if not cache:
        return _compute(line=make_line(), **inputs)
    if not isinstance(line_or_name, str):
        line_key = {"line": line_fingerprint(line_or_name)}
    return cached(
        _Job(make_line),
        key_inputs={"line_key": line_key, **inputs},
        cache_dir=cache_dir,
        code_version=chain_fingerprint(),
        name="reduce_line",
    )
