"""Slab track on elastic layers over simply supported girders, reduced to its own modes.

Seed 004's CRTS I slab track (sec. 2.2, Figure 3; one rail side, as the paper computes): the
rail an Euler-Bernoulli beam on discrete fastenings (spring-dampers ``k_rs``, ``c_rs`` at the
spacing ``l``), the track slab a beam on the CA-mortar layer (distributed ``k_sb``, ``c_sb`` per
metre), the mortar on the box girder(s) on the bridge and on rigid ground on an embankment of
a stated length each side (``embankment_m``), so that the wheels enter on track, not off a
step (parameters: :class:`~bridges.slab_track_params.SlabTrackParameters`). The girders are
simply supported Euler-Bernoulli spans with the Rayleigh damping
``C_b = alpha M_b + beta K_b`` of seed 004 eq 32.

Formulation (why this one). The rail, slab and girders are assembled as one planar FE model
(two-node Hermite beam elements, consistent mass, the ``w, theta`` block of
:func:`bridges.fe.beam3d.beam3d_local_matrices`; the mortar as the consistent Winkler matrix
``int k N^T N dx`` between slab and girder elements; the pads as two-node springs between the
rail and slab nodes at each fastening) and reduced by its own lowest ``n_modes`` undamped modes
``K phi = omega^2 M phi``. The alternative, rail modes of a pinned beam with the pads as
discrete springs coupled to separate slab and girder modes, needs the pad forces as coupling
terms between three modal sets in every derivative (an ``n_pads``-long sum per evaluation) and
converges slowly in the rail modes near the pads; the coupled modes put the whole linear track
and bridge into the diagonal modal equations of :class:`~bridges.modal_model.ModalModel`, which
the package's coupled systems, its exponential integrator (the modes exactly) and the static
equilibrium already take. What is given up: the pad and mortar damping is not proportional;
each mode keeps the diagonal of ``Phi^T C Phi`` (``zeta_n = c_nn / (2 omega_n m_n)``), the
usual modal approximation, and the coupling terms ``c_nm`` are dropped.

The modal model's contract: :attr:`ModalModel.contact_shapes` are the rail's shapes (the
running surface: the wheels see and load the rail), :attr:`ModalModel.vertical` the girders'
(the bridge sensors ``span{k}_midspan`` read the girder); the sensors ``rail_span{k}_midspan``
and ``slab_span{k}_midspan`` read the rail and the slab above each mid-span
(:attr:`ModalModel.sensor_layers`), and :attr:`SlabTrackModes.layers` hold the rail, slab and
girder shapes for any other output. Shapes are tabulated on the nodes with the
nodal rotations as slopes, so their cubic Hermite interpolation is the elements' shape
functions (as :mod:`bridges.span_line`).

Mesh: nodes at every fastening (the rail runs from ``-embankment_m`` to ``L + embankment_m``
over a whole number of fastening bays, a fastening at each end), ``elements_per_bay`` elements
per bay, and the girder supports added as nodes (a subdivision node closer than a quarter of
an element to a support is moved onto it). For a static point load at a node the Hermite
element is exact (cubic deflection between loads), so the static discrete-support solution
has no mesh error at the nodes.

References
----------
.. [1] Seed 004 (Zhang et al., integration time step of the vehicle-track-bridge model), sec.
   2.2, eqs 11-32 and Table 2.
.. [2] M. Hetenyi, *Beams on Elastic Foundation*, University of Michigan Press, 1946 (the
   Winkler beam, ``beta = (k / (4 EI))^(1/4)``).
.. [3] W. Zhai, *Vehicle-Track Coupled Dynamics*, Springer, 2020, ch. 2 (slab track parameters:
   CHN60 rail, CRTS slabs, CA mortar).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from bridges.cache import cached
from bridges.modal_model import (
    ModalModel,
    TabulatedModeShapes,
    rayleigh_coefficients,
)
from bridges.slab_track_params import MAX_DOFS, RAIL_END_MARGIN_M, SlabTrackParameters
from vbi.config import ScenarioError

__all__ = [
    "MAX_DOFS",
    "RAIL_END_MARGIN_M",
    "SlabTrack",
    "SlabTrackModes",
    "SlabTrackParameters",
    "slab_track_modes",
]

#: Half-distance [m] of the two grid points tabulating an interior support (the girder slope's
#: kink there), as :data:`bridges.span_line.EPS_M`
EPS_M = 1e-7


def _hermite_beam(h: np.ndarray, ei: float, m: float) -> tuple[np.ndarray, np.ndarray]:
    """Euler-Bernoulli element stiffness and consistent mass (ne, 4, 4), DOFs ``(w1, theta1,
    w2, theta2)`` (Przemieniecki 1968, ch. 5 and 11)."""
    h = np.asarray(h, dtype=float)[:, None, None]
    k = np.array([[12, 6, -12, 6], [6, 4, -6, 2], [-12, -6, 12, -6], [6, 2, -6, 4]], float)
    mm = np.array([[156, 22, 54, -13], [22, 4, 13, -3], [54, 13, 156, -22], [-13, -3, -22, 4]])
    # powers of h per entry: stiffness EI/h^3 * [1, h, h^2]; mass m h / 420 * [1, h, h^2]
    p = np.array([[0, 1, 0, 1], [1, 2, 1, 2], [0, 1, 0, 1], [1, 2, 1, 2]])
    return ei * k * h ** (p - 3), m * mm * h ** (p + 1) / 420.0


def _check_params(p: SlabTrackParameters, spans_m: tuple[float, ...]) -> int:
    """Number of fastening bays; raises :class:`ScenarioError` naming the key."""
    length = sum(spans_m) + 2.0 * p.embankment_m
    bays = length / p.fastener_spacing_m
    n = round(bays)
    if n < 2 or abs(bays - n) > 1e-9 * max(1.0, bays):
        k = max(n, 2)
        near = sorted({(j * p.fastener_spacing_m - sum(spans_m)) / 2.0 for j in (k, k + 1)})
        near = [e for e in near if e >= 0]
        raise ScenarioError(
            f"track.slab.fastener_spacing_m = {p.fastener_spacing_m} does not divide the rail: "
            f"2 x track.slab.embankment_m ({p.embankment_m}) + the bridge ({sum(spans_m):g} m) "
            f"= {length:g} m is {bays:.4g} bays; allowed a whole number of bays (e.g. "
            f"embankment_m = {', '.join(f'{e:g}' for e in near)})"
        )
    return n


@dataclass(frozen=True)
class SlabTrack:
    """The assembled FE model of the track and girders (module docstring).

    Attributes
    ----------
    params : SlabTrackParameters
        The track.
    spans_m : tuple of float
        Girder span lengths [m] from ``s = 0``.
    node_s_m : ndarray, (n_nodes,)
        Node stations of the rail and slab [m].
    rail_dofs, slab_dofs : ndarray of int, (n_nodes, 2)
        ``(w, theta)`` DOF of the rail and slab at every node.
    girder_nodes : list of ndarray of int
        Per span, the nodes (indices into ``node_s_m``) of its girder.
    girder_dofs : list of ndarray of int, (n_span_nodes, 2)
        Per span, its girder's ``(w, theta)`` DOFs (``-1``: held, the supports' ``w``).
    pad_nodes : ndarray of int
        The nodes with a fastening.
    stiffness, mass, damping : scipy.sparse.csc_matrix
        ``K``, ``M``, ``C`` on the free DOFs.
    girder_mass, girder_stiffness : scipy.sparse.csc_matrix
        The girders' own ``M_b`` and ``K_b`` (their Rayleigh damping is in ``damping``).
    """

    params: SlabTrackParameters
    spans_m: tuple[float, ...]
    node_s_m: np.ndarray
    rail_dofs: np.ndarray
    slab_dofs: np.ndarray
    girder_nodes: list
    girder_dofs: list
    pad_nodes: np.ndarray
    stiffness: sp.csc_matrix
    mass: sp.csc_matrix
    damping: sp.csc_matrix

    @classmethod
    def build(
        cls,
        params: SlabTrackParameters,
        *,
        spans_m: tuple[float, ...] | list[float],
        girder_flexural_rigidity_Nm2: float,
        girder_mass_per_length_kg_per_m: float,
        girder_rayleigh: tuple[float, float] = (0.0, 0.0),
    ) -> SlabTrack:
        """Mesh and assemble.

        Parameters
        ----------
        params : SlabTrackParameters
            The track.
        spans_m : sequence of float
            Simply supported girder spans [m] from ``s = 0`` (empty: track on the embankment
            only, from ``-embankment_m`` to ``embankment_m``).
        girder_flexural_rigidity_Nm2, girder_mass_per_length_kg_per_m : float
            ``E_b I_b`` [N m^2] and ``m_b`` [kg/m] of the girders.
        girder_rayleigh : (float, float)
            Rayleigh coefficients ``(alpha [1/s], beta [s])`` of the girders (seed 004 eq 32).

        Raises
        ------
        ScenarioError
            The fastening spacing does not divide the rail, or the mesh exceeds
            :data:`MAX_DOFS` (both name the keys).
        """
        p, spans = params, tuple(float(x) for x in spans_m)
        n_bays = _check_params(p, spans)
        ne = int(p.elements_per_bay)
        h0 = p.fastener_spacing_m / ne
        start = -p.embankment_m
        base = start + h0 * np.arange(n_bays * ne + 1)
        is_pad = np.zeros(base.size, dtype=bool)
        is_pad[::ne] = True
        supports = np.concatenate([[0.0], np.cumsum(spans)]) if spans else np.zeros(0)
        nodes = list(base)
        pads = list(is_pad)
        for x in supports:
            i = int(np.argmin(np.abs(base - x)))
            if abs(base[i] - x) <= 1e-9 * max(1.0, abs(x)):
                continue  # already a node
            if abs(base[i] - x) < 0.25 * h0 and not is_pad[i]:
                nodes[i] = x  # move the subdivision node onto the support
            else:
                nodes.append(x)
                pads.append(False)
        order = np.argsort(nodes)
        node_s = np.asarray(nodes)[order]
        pad_nodes = np.flatnonzero(np.asarray(pads)[order])
        nn = node_s.size
        n_girder_nodes = [
            int(np.sum((node_s >= a - 1e-9) & (node_s <= b + 1e-9)))
            for a, b in zip(supports[:-1], supports[1:], strict=False)
        ]
        n_dofs = 4 * nn + 2 * sum(n_girder_nodes) - 2 * len(spans)
        if n_dofs > MAX_DOFS:
            raise ScenarioError(
                f"track.slab.embankment_m = {p.embankment_m} with track.slab.elements_per_bay "
                f"= {ne} and the bridge ({sum(spans):g} m) gives {n_dofs} FE DOFs: longer "
                f"than the mesh allows (at most {MAX_DOFS}); shorten the embankment or use "
                "fewer elements per bay"
            )
        rail = np.arange(2 * nn).reshape(nn, 2)
        slab = 2 * nn + np.arange(2 * nn).reshape(nn, 2)
        nxt = 4 * nn
        g_nodes, g_dofs = [], []
        for a, b in zip(supports[:-1], supports[1:], strict=False):
            idx = np.flatnonzero((node_s >= a - 1e-9) & (node_s <= b + 1e-9))
            d = np.full((idx.size, 2), -1, dtype=int)
            free = [(i, j) for i in range(idx.size) for j in (0, 1)]
            free = [(i, j) for i, j in free if not (j == 0 and i in (0, idx.size - 1))]
            for i, j in free:
                d[i, j] = nxt
                nxt += 1
            g_nodes.append(idx)
            g_dofs.append(d)
        nd = nxt
        trip: dict[str, list] = {"k": [], "m": [], "c": []}

        def add(name: str, dofs: np.ndarray, blocks: np.ndarray) -> None:
            rows = np.repeat(dofs, dofs.shape[1], axis=1).ravel()
            cols = np.tile(dofs, (1, dofs.shape[1])).ravel()
            vals = blocks.ravel()
            keep = (rows >= 0) & (cols >= 0)
            trip[name].append((vals[keep], rows[keep], cols[keep]))

        def element_dofs(d: np.ndarray) -> np.ndarray:
            return np.hstack([d[:-1], d[1:]])

        h = np.diff(node_s)
        m_rail = p.rail_density_kg_per_m3 * p.rail_area_m2
        kr, mr = _hermite_beam(h, p.rail_youngs_modulus_Pa * p.rail_second_moment_m4, m_rail)
        add("k", element_dofs(rail), kr)
        add("m", element_dofs(rail), mr)
        ks, ms = _hermite_beam(h, p.slab_youngs_modulus_Pa * p.slab_second_moment_m4, 1.0)
        add("k", element_dofs(slab), ks)
        add("m", element_dofs(slab), p.slab_mass_per_length_kg_per_m * ms)
        # fastenings: springs between rail and slab w at the pad nodes
        pair = np.stack([rail[pad_nodes, 0], slab[pad_nodes, 0]], axis=1)
        unit = np.array([[1.0, -1.0], [-1.0, 1.0]])
        add("k", pair, p.fastener_stiffness_N_per_m * np.broadcast_to(unit, (pad_nodes.size, 2, 2)))
        add("c", pair, p.fastener_damping_Ns_per_m * np.broadcast_to(unit, (pad_nodes.size, 2, 2)))
        # mortar: the consistent Winkler matrix (the unit-mass beam mass) between the slab and
        # the girder element below it, or rigid ground (the girder DOFs held)
        winkler = ms  # int N^T N dx per element (m = 1)
        below = -np.ones((nn - 1, 4), dtype=int)
        for idx, d in zip(g_nodes, g_dofs, strict=True):
            below[idx[:-1]] = element_dofs(d)
        sd = element_dofs(slab)
        both = np.hstack([sd, below])
        coupling = np.block([[winkler, -winkler], [-winkler, winkler]])
        add("k", both, p.mortar_stiffness_N_per_m2 * coupling)
        add("c", both, p.mortar_damping_Ns_per_m2 * coupling)
        # girders, with their Rayleigh damping
        alpha, beta = girder_rayleigh
        for idx, d in zip(g_nodes, g_dofs, strict=True):
            kg, mg = _hermite_beam(
                np.diff(node_s[idx]), girder_flexural_rigidity_Nm2, girder_mass_per_length_kg_per_m
            )
            add("k", element_dofs(d), kg)
            add("m", element_dofs(d), mg)
            add("c", element_dofs(d), alpha * mg + beta * kg)

        def matrix(name: str) -> sp.csc_matrix:
            if not trip[name]:
                return sp.csc_matrix((nd, nd))
            v, r, c = (np.concatenate(x) for x in zip(*trip[name], strict=True))
            return sp.coo_matrix((v, (r, c)), shape=(nd, nd)).tocsc()

        return cls(
            p, spans, node_s, rail, slab, g_nodes, g_dofs, pad_nodes,
            matrix("k"), matrix("m"), matrix("c"),
        )  # fmt: skip

    @property
    def n_dofs(self) -> int:
        """Free DOFs of the FE model."""
        return int(self.stiffness.shape[0])

    def layer_dofs(self, layer: str) -> np.ndarray:
        """``(w, theta)`` DOFs (n_nodes, 2) of ``"rail"`` or ``"slab"``."""
        if layer == "rail":
            return self.rail_dofs
        if layer == "slab":
            return self.slab_dofs
        raise ValueError(f"layer = {layer!r}: use 'rail' or 'slab'")

    def load_vector(self, s_m: float, force_N: float = 1.0, layer: str = "rail") -> np.ndarray:
        """Consistent nodal load (n_dofs,) of an upward point force at ``s_m`` on the rail."""
        d = self.layer_dofs(layer)
        s = self.node_s_m
        e = int(np.clip(np.searchsorted(s, s_m, side="right") - 1, 0, s.size - 2))
        hh = s[e + 1] - s[e]
        t = (s_m - s[e]) / hh
        n = np.array([2 * t**3 - 3 * t**2 + 1, hh * (t**3 - 2 * t**2 + t), -2 * t**3 + 3 * t**2,
                      hh * (t**3 - t**2)])  # fmt: skip
        f = np.zeros(self.n_dofs)
        np.add.at(f, np.concatenate([d[e], d[e + 1]]), force_N * n)
        return f

    def tabulate(self, fields: np.ndarray, layer: str) -> TabulatedModeShapes:
        """Fields (n_dofs, n_cols) as rail or slab shapes on the nodes."""
        d = self.layer_dofs(layer)
        return TabulatedModeShapes(self.node_s_m, fields[d[:, 0]], fields[d[:, 1]], taper_m=1.0)

    def tabulate_girders(self, fields: np.ndarray) -> TabulatedModeShapes:
        """Fields (n_dofs, n_cols) as the girders' shapes (zero off the bridge; an interior
        support tabulated ``EPS_M`` either side with each span's rotation)."""
        s_out, v_out, d_out = [], [], []
        n_spans = len(self.spans_m)
        padded = np.vstack([fields, np.zeros((1, fields.shape[1]))])  # row -1: held DOF = 0
        for k, (idx, dof) in enumerate(zip(self.girder_nodes, self.girder_dofs, strict=True)):
            s_k = self.node_s_m[idx].copy()
            w, th = padded[dof[:, 0]], padded[dof[:, 1]]
            if k > 0:
                s_k[0] += EPS_M
            if k < n_spans - 1:
                s_k[-1] -= EPS_M
            s_out.append(s_k)
            v_out.append(w)
            d_out.append(th)
        if not s_out:
            return TabulatedModeShapes(
                np.array([0.0, 1.0]), np.zeros((2, fields.shape[1])),
                np.zeros((2, fields.shape[1])), taper_m=1e-9,
            )  # fmt: skip
        return TabulatedModeShapes(
            np.concatenate(s_out), np.concatenate(v_out), np.concatenate(d_out), taper_m=1e-9
        )


@dataclass(frozen=True)
class SlabTrackModes:
    """The reduced track: its :class:`ModalModel` and the shapes of each layer.

    Attributes
    ----------
    modal : ModalModel
        Rail shapes as :attr:`ModalModel.contact_shapes`, girder shapes as
        :attr:`ModalModel.vertical`, damping the diagonal of ``Phi^T C Phi``.
    layers : dict[str, TabulatedModeShapes]
        ``"rail"``, ``"slab"`` and ``"girder"`` shapes [m per unit q].
    track : SlabTrack
        The FE model it was reduced from.
    """

    modal: ModalModel
    layers: dict
    track: SlabTrack


def _track_modes(*, track: SlabTrack, n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """The lowest ``n_modes`` circular frequencies [rad/s] and modes (n_dofs, n_modes),
    each scaled to a largest rail, slab or girder deflection of 1."""
    lam, vec = scipy.linalg.eigh(
        track.stiffness.toarray(), track.mass.toarray(), subset_by_index=[0, n_modes - 1]
    )
    w_dofs = np.concatenate(
        [track.rail_dofs[:, 0], track.slab_dofs[:, 0]]
        + [d[:, 0][d[:, 0] >= 0] for d in track.girder_dofs]
    )
    w = vec[w_dofs]
    scale = w[np.argmax(np.abs(w), axis=0), np.arange(n_modes)]
    return np.sqrt(np.maximum(lam, 0.0)), vec / scale


def slab_track_modes(
    params: SlabTrackParameters,
    *,
    spans_m: tuple[float, ...] | list[float],
    girder_flexural_rigidity_Nm2: float,
    girder_mass_per_length_kg_per_m: float,
    girder_damping_ratio: float = 0.0,
    cache: bool = True,
) -> SlabTrackModes:
    """Assemble the track on its girders and reduce it to its lowest ``params.n_modes`` modes.

    Parameters
    ----------
    params : SlabTrackParameters
        The track and its truncation.
    spans_m : sequence of float
        Simply supported spans [m] from ``s = 0`` (empty: embankment only).
    girder_flexural_rigidity_Nm2, girder_mass_per_length_kg_per_m : float
        ``E_b I_b`` [N m^2], ``m_b`` [kg/m].
    girder_damping_ratio : float
        Rayleigh damping of the girders [-]: this ratio at the first and third bending
        frequencies of the first span (seed 004 eq 32).
    cache : bool
        Read / write the eigen-solution in the package's disk cache
        (:func:`bridges.cache.cached`; about 5 s for 2000 DOFs on this machine).

    Raises
    ------
    ScenarioError
        A fastening spacing that does not divide the rail, a mesh over :data:`MAX_DOFS`, or
        more modes than the mesh has (each names the key).
    """
    spans = tuple(float(x) for x in spans_m)
    rayleigh = (0.0, 0.0)
    if spans and girder_damping_ratio > 0:
        # f_n = (n pi / L)^2 sqrt(EI / m) / (2 pi): Fryba 1999 eq 1.13
        f1, f3 = (
            (n * math.pi / spans[0]) ** 2
            * math.sqrt(girder_flexural_rigidity_Nm2 / girder_mass_per_length_kg_per_m)
            / (2 * math.pi)
            for n in (1, 3)
        )
        rayleigh = rayleigh_coefficients(f1, girder_damping_ratio, f3, girder_damping_ratio)
    track = SlabTrack.build(
        params,
        spans_m=spans,
        girder_flexural_rigidity_Nm2=girder_flexural_rigidity_Nm2,
        girder_mass_per_length_kg_per_m=girder_mass_per_length_kg_per_m,
        girder_rayleigh=rayleigh,
    )
    n = int(params.n_modes)
    if n > track.n_dofs:
        raise ScenarioError(
            f"track.slab.n_modes = {n} is out of range: the track's mesh has {track.n_dofs} "
            f"DOFs (allowed 1..{track.n_dofs}; more elements_per_bay for more)"
        )
    if cache:
        omega, phi = cached(
            _track_modes, key_inputs={"track": track, "n_modes": n}, name="slab_track_modes"
        )
    else:
        omega, phi = _track_modes(track=track, n_modes=n)
    masses = np.einsum("im,im->m", phi, track.mass @ phi)
    c_diag = np.einsum("im,im->m", phi, track.damping @ phi)
    zeta = c_diag / (2.0 * omega * masses)
    layers = {
        "rail": track.tabulate(phi, "rail"),
        "slab": track.tabulate(phi, "slab"),
        "girder": track.tabulate_girders(phi),
    }
    starts = np.concatenate([[0.0], np.cumsum(spans)[:-1]]) if spans else np.zeros(0)
    p = params
    modal = ModalModel(
        frequencies_hz=omega / (2.0 * np.pi),
        modal_masses_kg=masses,
        damping_ratios=zeta,
        vertical=layers["girder"],
        contact_shapes=layers["rail"],
        sensors_m={
            f"{layer}span{k + 1}_midspan": float(starts[k] + spans[k] / 2)
            for layer in ("", "rail_", "slab_")
            for k in range(len(spans))
        },
        sensor_layers={
            f"{layer}_span{k + 1}_midspan": layers[layer]
            for layer in ("rail", "slab")
            for k in range(len(spans))
        },
        descriptions=tuple(f"slab track mode {k + 1}" for k in range(n)),
        length_m=float(sum(spans)),
        source=(
            f"slab track ({p.source}) on {list(spans)} m simply supported girders, "
            f"{p.embankment_m:g} m of embankment each side, {track.n_dofs} FE DOFs, "
            f"{n} coupled modes"
        ),
        flexural_rigidity_Nm2=None,
    )
    return SlabTrackModes(modal=modal, layers=layers, track=track)
