"""A line of spans on elastic supports: planar Euler-Bernoulli beam elements reduced to modes.

The deck is a straight beam of spans ``L_1 ... L_n`` laid end to end from ``s = 0`` (one
``EI`` and one mass per length), each span meshed with two-node Hermite beam elements (the
``w, theta`` bending block of :func:`bridges.fe.beam3d.beam3d_local_matrices`, shear
deformation and rotary inertia off). Per support ``j = 0 ... n``:

* a vertical spring ``k_v`` [N/m] to ground (default rigid: the deflection held at zero),
* a rotational spring ``k_r`` [N m/rad] to ground on each span end there (0 pinned, ``inf``
  clamped),

and across each interior support a rotational continuity spring ``k_c`` [N m/rad] between the
end rotations of the two spans (0 a hinge: the spans are simply supported; ``inf`` a
continuous beam). Springs given as fixity factors ``f`` in [0, 1] use the fixity factor of
Monforton and Wu [1], ``f = 1 / (1 + 3 EI / (k L))``, that is ``k = 3 EI f / (L (1 - f))``
(:func:`fixity_stiffness`): 0 free, 1 rigid; ``L`` the span at an end support and the mean of
the two spans at an interior one (the scenario's fixity keys,
:func:`vbi.scenario_parts.build_span_line`). The all-zero line (rigid vertical supports, no
rotational springs) is the line of independent simply supported spans.

Reduction: the lowest ``n_modes`` modes of ``K phi = omega^2 M phi`` (consistent mass), scaled
to a unit largest deflection, with modal masses ``phi^T M phi``. Their shapes are tabulated on
the nodes (:class:`~bridges.modal_model.TabulatedModeShapes`: values ``w``, slopes the nodal
rotations, so the cubic Hermite interpolation *is* the elements' shape functions); where the
two spans at a support keep their own rotations (no rigid continuity) the support is tabulated
twice, ``EPS_M`` either side, with each span's rotation. Curvatures at the nodes: the mean of
the two adjacent elements' end curvatures inside a span, the linear extrapolation of the last
two element-midpoint curvatures at a span end (both second order in the element length ``h``;
the element's own end value is first order). Mesh: :func:`default_elements_per_span`, at
least 8 elements per half wave of the highest mode (curvature error about ``(k h)^2 / 12``,
1.3 % of the highest mode, far less for the lower ones).

Static influence lines (:class:`SpanLineInfluence`, for the static correction): by Maxwell's
reciprocity the influence line of a sensor quantity ``Y = c^T u`` (deflection: the element's
shape-function row ``N(x)``; curvature: its second derivative ``B(x)``, the mean of the two
elements at a node) is ``Y(s) = N(s) K^-1 c``: one sparse solve per sensor, then the Hermite
interpolation of the solution. It is the FE solution for a point load at ``s`` (consistent
loads), exact at the nodes for an Euler-Bernoulli beam; between nodes of the sensor's own
element(s) it is the element interpolation (error of order ``h`` times the influence line's
kink there).

References
----------
.. [1] G. R. Monforton, T. S. Wu, "Matrix analysis of semi-rigidly connected frames", J.
   Struct. Div. ASCE 89(ST6), 1963, 13-42 (fixity factor ``r = 1 / (1 + 3 EI / (R L))``).
.. [2] J. S. Przemieniecki, *Theory of Matrix Structural Analysis*, McGraw-Hill, 1968, ch. 5
   and 11 (beam stiffness and consistent mass).
.. [3] R. D. Blevins, *Formulas for Natural Frequency and Mode Shape*, Van Nostrand, 1979,
   table 8-1 (beam frequencies: pinned-pinned ``n pi``, clamped-clamped ``beta L = 4.7300``,
   clamped-pinned ``3.9266``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from bridges.cache import cached
from bridges.fe.beam3d import beam3d_local_matrices
from bridges.modal_model import ModalModel, TabulatedModeShapes

__all__ = [
    "EPS_M",
    "SpanLine",
    "SpanLineInfluence",
    "default_elements_per_span",
    "fixity_stiffness",
    "span_line_modal_model",
]

#: Half-distance [m] of the two grid points tabulating a support whose spans keep their own
#: rotations (the slope's kink there)
EPS_M = 1e-7

# the local bending block (v1, rz1, v2, rz2) of the 3D element, rz = dv/dx
_BEND = np.array([1, 5, 7, 11])


def fixity_stiffness(fixity: float, flexural_rigidity_Nm2: float, length_m: float) -> float:
    """Rotational stiffness ``k = 3 EI f / (L (1 - f))`` [N m/rad] of a fixity factor ``f`` in
    [0, 1] (Monforton and Wu 1963; ``inf`` for ``f = 1``)."""
    if not 0.0 <= fixity <= 1.0:
        raise ValueError(f"fixity = {fixity!r} is out of range: allowed 0 <= f <= 1")
    if fixity == 1.0:
        return math.inf
    return 3.0 * flexural_rigidity_Nm2 * fixity / (length_m * (1.0 - fixity))


def default_elements_per_span(n_modes: int, n_spans: int) -> int:
    """``max(40, 8 (ceil(n_modes / n_spans) + 2))``: 8 or more elements per half wave of the
    highest mode a span carries (with two modes to spare)."""
    return max(40, 8 * (math.ceil(n_modes / n_spans) + 2))


def _hermite_rows(t: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shape-function rows ``N`` and their second derivatives ``B`` [1/m^2] at local ``t`` in
    [0, 1] of elements of length ``h``, for the DOFs ``(w1, theta1, w2, theta2)``."""
    t2, t3 = t * t, t * t * t
    n = np.stack([2 * t3 - 3 * t2 + 1, h * (t3 - 2 * t2 + t), -2 * t3 + 3 * t2, h * (t3 - t2)], -1)
    b = np.stack([(12 * t - 6) / h**2, (6 * t - 4) / h, (6 - 12 * t) / h**2, (6 * t - 2) / h], -1)
    return n, b


@dataclass(frozen=True)
class SpanLine:
    """The assembled line: mesh, constraints and matrices (module docstring).

    Attributes
    ----------
    spans_m : tuple of float
        Span lengths [m].
    flexural_rigidity_Nm2, mass_per_length_kg_per_m : float
        ``EI`` [N m^2], ``m`` [kg/m].
    node_s_m : ndarray, (n_nodes,)
        Node stations [m] (supports shared by the spans).
    element_nodes : ndarray of int, (n_el, 2)
        Node of each element end.
    element_dofs : ndarray of int, (n_el, 4)
        Full DOFs ``(w1, theta1, w2, theta2)`` of each element (rotations are per span end).
    element_span : ndarray of int, (n_el,)
        Span of each element.
    transform : scipy.sparse.csr_matrix, (n_full, n_free)
        Full DOFs from the free ones (rigid supports dropped, continuous rotations merged).
    stiffness, mass : scipy.sparse.csc_matrix, (n_free, n_free)
        Reduced stiffness [N/m ...] and consistent mass [kg ...] matrices.
    joined : ndarray of bool, (n_spans - 1,)
        Interior supports whose two span rotations are one DOF (rigid continuity).
    """

    spans_m: tuple[float, ...]
    flexural_rigidity_Nm2: float
    mass_per_length_kg_per_m: float
    node_s_m: np.ndarray
    element_nodes: np.ndarray
    element_dofs: np.ndarray
    element_span: np.ndarray
    transform: sp.csr_matrix
    stiffness: sp.csc_matrix
    mass: sp.csc_matrix
    joined: np.ndarray
    support_nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @classmethod
    def build(
        cls,
        *,
        spans_m: tuple[float, ...] | list[float],
        flexural_rigidity_Nm2: float,
        mass_per_length_kg_per_m: float,
        elements_per_span: int,
        support_vertical_N_per_m: tuple[float, ...] | None = None,
        support_rotational_Nm_per_rad: tuple[float, ...] | None = None,
        continuity_Nm_per_rad: tuple[float, ...] | None = None,
    ) -> SpanLine:
        """Mesh and assemble the line.

        Parameters
        ----------
        spans_m : sequence of float
            Span lengths [m], > 0.
        flexural_rigidity_Nm2, mass_per_length_kg_per_m : float
            ``EI`` [N m^2] and ``m`` [kg/m], > 0.
        elements_per_span : int
            Beam elements per span (>= 2).
        support_vertical_N_per_m : sequence of float, optional
            ``k_v`` per support (n_spans + 1), > 0, ``inf`` rigid; default all rigid.
        support_rotational_Nm_per_rad : sequence of float, optional
            ``k_r`` per support on each span end there, >= 0, ``inf`` clamped; default 0.
        continuity_Nm_per_rad : sequence of float, optional
            ``k_c`` per interior support (n_spans - 1), >= 0, ``inf`` continuous; default 0.

        Raises
        ------
        ValueError
            A value out of range or a list of the wrong length.
        """
        spans = np.asarray(spans_m, dtype=float)
        ns = spans.size
        if ns < 1 or np.any(~(spans > 0)) or not np.all(np.isfinite(spans)):
            raise ValueError(f"spans_m = {list(spans_m)}: finite lengths > 0 [m], at least one")
        ei, m = float(flexural_rigidity_Nm2), float(mass_per_length_kg_per_m)
        if not (ei > 0 and m > 0):
            raise ValueError(f"EI = {ei}, m = {m}: both must be > 0")
        ne = int(elements_per_span)
        if ne < 2:
            raise ValueError(f"elements_per_span = {ne}: must be >= 2")
        kv = _per(support_vertical_N_per_m, ns + 1, math.inf, "support_vertical_N_per_m", 0.0)
        kr = _per(support_rotational_Nm_per_rad, ns + 1, 0.0, "support_rotational_Nm_per_rad")
        kc = _per(continuity_Nm_per_rad, ns - 1, 0.0, "continuity_Nm_per_rad")
        if np.any(kv <= 0):
            raise ValueError(f"support_vertical_N_per_m = {kv.tolist()}: must be > 0")

        starts = np.concatenate([[0.0], np.cumsum(spans)[:-1]])
        n_nodes = ns * ne + 1
        node_s = np.concatenate(
            [starts[k] + spans[k] * np.arange(ne) / ne for k in range(ns)] + [[spans.sum()]]
        )
        support_nodes = np.arange(ns + 1) * ne
        # full DOFs: w of every node, then theta per span and local node (ne + 1 per span)
        th0 = n_nodes
        el_span = np.repeat(np.arange(ns), ne)
        j = np.tile(np.arange(ne), ns)
        n1 = el_span * ne + j
        el_nodes = np.stack([n1, n1 + 1], axis=1)
        th = th0 + el_span * (ne + 1) + j
        el_dofs = np.stack([n1, th, n1 + 1, th + 1], axis=1)
        n_full = th0 + ns * (ne + 1)

        h = spans[el_span] / ne
        k_loc, m_loc = beam3d_local_matrices(
            h, E=ei, G=1.0, rho=1.0, area=m, iy=1.0, iz=1.0, j=1.0, rotary_inertia=False
        )
        ib = np.ix_(_BEND, _BEND)
        ke, me = k_loc[:, ib[0], ib[1]], m_loc[:, ib[0], ib[1]]
        rows = np.repeat(el_dofs, 4, axis=1).ravel()
        cols = np.tile(el_dofs, (1, 4)).ravel()
        k_full = sp.coo_matrix((ke.ravel(), (rows, cols)), shape=(n_full, n_full)).tocsr()
        m_full = sp.coo_matrix((me.ravel(), (rows, cols)), shape=(n_full, n_full)).tocsr()

        # springs (finite ones) and constraints (infinite ones)
        springs = sp.lil_matrix((n_full, n_full))
        fixed: set[int] = set()
        merged: list[tuple[int, int]] = []
        for sj in range(ns + 1):
            w = int(support_nodes[sj])
            if math.isinf(kv[sj]):
                fixed.add(w)
            else:
                springs[w, w] += kv[sj]
            ends = []  # rotation DOFs of the span ends at this support
            if sj > 0:
                ends.append(th0 + (sj - 1) * (ne + 1) + ne)
            if sj < ns:
                ends.append(th0 + sj * (ne + 1))
            for d in ends:
                if math.isinf(kr[sj]):
                    fixed.add(d)
                elif kr[sj] > 0:
                    springs[d, d] += kr[sj]
            if 0 < sj < ns:
                a, b = ends
                c = kc[sj - 1]
                if math.isinf(c):
                    merged.append((a, b))
                elif c > 0:
                    springs[a, a] += c
                    springs[b, b] += c
                    springs[a, b] -= c
                    springs[b, a] -= c
        k_full = (k_full + springs.tocsr()).tocsr()
        # transform: a merged pair maps to one column (the left span's rotation)
        target = np.arange(n_full)
        for a, b in merged:
            target[b] = a
        keep = np.array(
            [d for d in range(n_full) if target[d] == d and target[d] not in fixed], dtype=int
        )
        col_of = -np.ones(n_full, dtype=int)
        col_of[keep] = np.arange(keep.size)
        cols_t = col_of[target]
        ok = (cols_t >= 0) & ~np.isin(np.arange(n_full), list(fixed))
        ok &= ~np.isin(target, list(fixed))
        transform = sp.csr_matrix(
            (np.ones(int(ok.sum())), (np.flatnonzero(ok), cols_t[ok])), shape=(n_full, keep.size)
        )
        k_red = (transform.T @ k_full @ transform).tocsc()
        m_red = (transform.T @ m_full @ transform).tocsc()
        joined = np.array([math.isinf(c) for c in kc], dtype=bool)
        return cls(
            tuple(float(x) for x in spans),
            ei,
            m,
            node_s,
            el_nodes,
            el_dofs,
            el_span,
            transform,
            k_red,
            m_red,
            joined,
            support_nodes,
        )

    @property
    def length_m(self) -> float:
        """Total length [m]."""
        return float(sum(self.spans_m))

    def _element_at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Element, local ``t`` and length of points ``s`` (clipped to the line)."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length_m)
        e = np.clip(
            np.searchsorted(self.node_s_m, s, side="right") - 1, 0, len(self.element_span) - 1
        )
        x1 = self.node_s_m[self.element_nodes[e, 0]]
        h = self.node_s_m[self.element_nodes[e, 1]] - x1
        return e, (s - x1) / h, h

    def operator_rows(self, s: np.ndarray, quantity: str) -> sp.csr_matrix:
        """Rows ``c`` on the full DOFs of the deflection [m] or curvature [1/m^2] at ``s``: the
        element's ``N`` or ``B`` (at a node, the mean of the elements' ``B`` either side)."""
        s = np.asarray(s, dtype=float)
        e, t, h = self._element_at(s)
        n_full = self.transform.shape[0]
        if quantity == "displacement":
            rows, _ = _hermite_rows(t, h)
            return _rows_matrix(self.element_dofs[e], rows, n_full)
        if quantity != "curvature":
            raise ValueError(f"quantity = {quantity!r}: use 'displacement' or 'curvature'")
        _, b = _hermite_rows(t, h)
        # at a node (not the line's start): the mean of the element's B and the previous one's
        at_node = np.isclose(t, 0.0, atol=1e-9) & (e > 0)
        weight = np.where(at_node, 0.5, 1.0)[:, None]
        prev = np.maximum(e - 1, 0)
        hp = self.node_s_m[self.element_nodes[prev, 1]] - self.node_s_m[self.element_nodes[prev, 0]]
        _, bp = _hermite_rows(np.ones(e.size), hp)
        dofs = np.hstack([self.element_dofs[e], self.element_dofs[prev]])
        values = np.hstack([weight * b, np.where(at_node[:, None], 0.5 * bp, 0.0)])
        return _rows_matrix(dofs, values, n_full)

    def modes(self, n_modes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The lowest ``n_modes`` circular frequencies [rad/s], full-DOF shapes (n_full,
        n_modes), each scaled to a largest deflection of 1, and the same on the free DOFs."""
        n_free = self.stiffness.shape[0]
        if not 1 <= n_modes <= n_free // 2:
            raise ValueError(
                f"n_modes = {n_modes} is out of range for this mesh: allowed 1..{n_free // 2} "
                "(use more elements per span)"
            )
        if n_free <= 1200:
            lam, vec = scipy.linalg.eigh(
                self.stiffness.toarray(), self.mass.toarray(), subset_by_index=[0, n_modes - 1]
            )
        else:
            lam, vec = spla.eigsh(self.stiffness, k=n_modes, M=self.mass, sigma=0.0, which="LM")
            order = np.argsort(lam)
            lam, vec = lam[order], vec[:, order]
        full = self.transform @ vec
        n_nodes = self.node_s_m.size
        w = full[:n_nodes]
        scale = w[np.argmax(np.abs(w), axis=0), np.arange(n_modes)]
        return np.sqrt(np.maximum(lam, 0.0)), full / scale, vec / scale

    def tabulate(self, fields: np.ndarray, *, curvatures: bool = False) -> TabulatedModeShapes:
        """Full-DOF fields (n_full, n_cols) as tabulated shapes on the nodes (module
        docstring), with nodal curvatures if asked."""
        n_nodes, ne = self.node_s_m.size, len(self.element_span) // len(self.spans_m)
        w = fields[:n_nodes]
        ns = len(self.spans_m)
        th0 = n_nodes
        s_out, v_out, d_out, c_out = [], [], [], []
        if curvatures:
            e_all = np.arange(len(self.element_span))
            h = self.node_s_m[self.element_nodes[:, 1]] - self.node_s_m[self.element_nodes[:, 0]]
            u = fields[self.element_dofs]  # (n_el, 4, n_cols)
            ends = []
            for t in (0.0, 0.5, 1.0):
                _, b = _hermite_rows(np.full(e_all.size, t), h)
                ends.append(np.einsum("ek,ekc->ec", b, u))
            k0, kmid, k1 = ends
        for k in range(ns):
            nodes = np.arange(k * ne, k * ne + ne + 1)
            th = fields[th0 + k * (ne + 1) : th0 + (k + 1) * (ne + 1)]
            s_k, v_k = self.node_s_m[nodes].copy(), w[nodes].copy()
            if curvatures:
                el = np.arange(k * ne, (k + 1) * ne)
                c_k = np.empty_like(v_k)
                c_k[1:-1] = 0.5 * (k1[el[:-1]] + k0[el[1:]])
                c_k[0] = 1.5 * kmid[el[0]] - 0.5 * kmid[el[1]]
                c_k[-1] = 1.5 * kmid[el[-1]] - 0.5 * kmid[el[-2]]
            # a support whose spans keep their own rotations: tabulated EPS_M either side
            split_start = k > 0 and not self.joined[k - 1]
            split_end = k < ns - 1 and not self.joined[k]
            first = 0 if (k == 0 or split_start) else 1  # joined: the left span has the node
            last = ne + 1
            if split_start:
                s_k[0] += EPS_M
                v_k[0] += EPS_M * th[0]
            if split_end:
                s_k[-1] -= EPS_M
                v_k[-1] -= EPS_M * th[-1]
            s_out.append(s_k[first:last])
            v_out.append(v_k[first:last])
            d_out.append(th[first:last])
            if curvatures:
                if k > 0 and not split_start:
                    # joined support: the mean of both spans' end values
                    c_out[-1][-1] = 0.5 * (c_out[-1][-1] + c_k[0])
                c_out.append(c_k[first:last])
        return TabulatedModeShapes(
            np.concatenate(s_out),
            np.concatenate(v_out),
            np.concatenate(d_out),
            taper_m=1.0,
            curvatures=np.concatenate(c_out) if curvatures else None,
        )


def _per(values, n: int, default: float, key: str, minimum: float = 0.0) -> np.ndarray:
    """``values`` as an array of ``n`` (one value: all; ``None`` or empty: ``default``)."""
    if values is None or len(values) == 0:
        return np.full(n, default)
    arr = np.asarray(values, dtype=float)
    if arr.size == 1:
        arr = np.full(n, arr[0])
    if arr.size != n:
        raise ValueError(f"{key} has {arr.size} entries: give {n} or one for all")
    if np.any(np.isnan(arr)) or np.any(arr < minimum):
        raise ValueError(f"{key} = {arr.tolist()}: must be >= {minimum:g} (inf for rigid)")
    return arr


def _rows_matrix(dofs: np.ndarray, values: np.ndarray, n_full: int) -> sp.csr_matrix:
    """Sparse rows with ``values[i, k]`` at column ``dofs[i, k]``."""
    n = dofs.shape[0]
    return sp.csr_matrix(
        (values.ravel(), (np.repeat(np.arange(n), dofs.shape[1]), dofs.ravel())),
        shape=(n, n_full),
    )


@dataclass(frozen=True)
class SpanLineInfluence:
    """Static influence lines of a :class:`SpanLine` (module docstring), per unit upward
    force: deflection [m/N] and curvature [1/(N m^2)]; ``stiffness_factor`` divides them."""

    line: SpanLine
    stiffness_factor: float = 1.0

    def _solver(self):
        lu = self.__dict__.get("_lu")
        if lu is None:
            lu = spla.splu(self.line.stiffness.tocsc())
            object.__setattr__(self, "_lu", lu)
        return lu

    def lines(self, sensors_m: np.ndarray, quantity: str) -> TabulatedModeShapes:
        """Influence lines of ``quantity`` at ``sensors_m`` [m] as shapes of the load position
        (one column per sensor)."""
        line = self.line
        c = line.operator_rows(np.asarray(sensors_m, dtype=float), quantity)  # (ns, n_full)
        rhs = (line.transform.T @ c.T).toarray()
        z = line.transform @ self._solver().solve(rhs) / self.stiffness_factor
        return line.tabulate(np.asarray(z))

    def scaled(self, stiffness_factor: float) -> SpanLineInfluence:
        """The lines of the line with its stiffness multiplied by ``stiffness_factor``."""
        return SpanLineInfluence(self.line, self.stiffness_factor * stiffness_factor)


def _line_modes(*, line: SpanLine, n_modes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`SpanLine.modes` as a pure function of its inputs (for the disk cache)."""
    return line.modes(n_modes)


def span_line_modal_model(
    line: SpanLine, *, n_modes: int, damping_ratio: float = 0.0, cache: bool = True
) -> ModalModel:
    """The lowest ``n_modes`` modes of ``line`` as a :class:`ModalModel` with curvatures,
    ``EI`` and the static influence lines (module docstring).

    Sensors ``span{k}_midspan`` at the middle of every span (as the other bridge kinds).
    ``cache``: the eigen-solution is read from / written to the package's disk cache
    (:func:`bridges.cache.cached`, keyed by the line's matrices; about 8 s for 120 modes of
    six spans at 176 elements each on this machine, 0.1 s from the cache).
    """
    if cache:
        omega, full, free = cached(
            _line_modes, key_inputs={"line": line, "n_modes": n_modes}, name="span_line_modes"
        )
    else:
        omega, full, free = line.modes(n_modes)
    masses = np.einsum("im,im->m", free, line.mass @ free)
    shapes = line.tabulate(full, curvatures=True)
    starts = np.concatenate([[0.0], np.cumsum(line.spans_m)[:-1]])
    return ModalModel(
        frequencies_hz=omega / (2.0 * np.pi),
        modal_masses_kg=masses,
        damping_ratios=np.full(n_modes, float(damping_ratio)),
        vertical=shapes,
        sensors_m={
            f"span{k + 1}_midspan": float(starts[k] + line.spans_m[k] / 2)
            for k in range(len(line.spans_m))
        },
        descriptions=tuple(f"span line vertical mode {k + 1}" for k in range(n_modes)),
        length_m=line.length_m,
        source=(
            f"span line {list(line.spans_m)} m on elastic supports, EI = "
            f"{line.flexural_rigidity_Nm2:.6g} N m^2, m = {line.mass_per_length_kg_per_m:.6g} "
            f"kg/m, {len(line.element_span)} Euler-Bernoulli elements"
        ),
        flexural_rigidity_Nm2=line.flexural_rigidity_Nm2,
        static_influence=SpanLineInfluence(line),
    )
