"""The pure parts a scenario's tables describe: the bridge's modal model, the track
irregularity and the alignment. The Diagram assembly (:mod:`vbi.diagram`) wires them to the
vehicle; studies and the measured-data loop use them on their own.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bridges.library import get_bridge, is_straddle
from bridges.modal_model import (
    ModalModel,
    load_modal_table,
    rayleigh_coefficients,
    rayleigh_damping_ratios,
    simply_supported_beam,
)
from bridges.reduction import reduce_line
from bridges.slab_track import slab_track_modes
from bridges.span_line import (
    SpanLine,
    default_elements_per_span,
    fixity_stiffness,
    span_line_modal_model,
)
from bridges.straddle_beam import straddle_modal_model
from vbi.config import ScenarioError
from vbi.scenario import BridgeConfig, IrregularityConfig, Scenario, TrackConfig, track_parameters
from vbi.track import irregularity as irr
from vbi.track.geometry import Alignment, Straight
from vbi.track.segment_tables import alignment_from_tables


def build_modal_model(
    cfg: BridgeConfig, base_dir: str | Path = ".", track: TrackConfig | None = None
) -> ModalModel:
    """The bridge's :class:`ModalModel` from its scenario table (stiffness and mass factors and
    damping applied: Rayleigh damping follows the scaled frequencies); with ``track.kind =
    'slab_on_elastic_layers'`` the modes of the track on the bridge's girders
    (:func:`bridges.slab_track.slab_track_modes`, the girders' damping ``bridge.damping_ratio``)."""
    if track is not None and track.kind == "slab_on_elastic_layers":
        model = slab_track_modes(
            track_parameters(track),
            spans_m=cfg.spans_m,
            girder_flexural_rigidity_Nm2=cfg.youngs_modulus_Pa * cfg.second_moment_m4,
            girder_mass_per_length_kg_per_m=cfg.mass_per_length_kg_per_m,
            girder_damping_ratio=cfg.damping_ratio,
        ).modal
        return model.with_sensors(cfg.sensors_m) if cfg.sensors_m else model
    if cfg.kind == "simply_supported":
        model = simply_supported_beam(
            spans_m=cfg.spans_m,
            youngs_modulus_Pa=cfg.youngs_modulus_Pa,
            second_moment_m4=cfg.second_moment_m4,
            mass_per_length_kg_per_m=cfg.mass_per_length_kg_per_m,
            n_modes=cfg.n_modes,
            damping_ratio=cfg.damping_ratio,
        )
    elif cfg.kind == "span_line":
        model = span_line_modal_model(
            build_span_line(cfg), n_modes=cfg.n_modes, damping_ratio=cfg.damping_ratio
        )
    elif cfg.kind == "library" and is_straddle(cfg.name):
        # straddle track beam: analytic modes of its simply supported concrete spans
        model = straddle_modal_model(
            get_bridge(cfg.name), n_modes=cfg.n_modes, damping_ratio=cfg.damping_ratio or 0.02
        )
    elif cfg.kind == "library":
        # reduced (CMS) or full FE modes of a library line, cached on disk by their inputs;
        # Rayleigh damping below replaces the modal ratio when given
        model = reduce_line(
            cfg.name,
            n_modes=cfg.n_modes,
            method=cfg.method,
            substructure_modes=cfg.substructure_modes,
            damping=cfg.damping_ratio or None,
            kind=cfg.model,
            mesh_size_m=cfg.mesh_size_m,
            static_influence=cfg.static_correction,
        )
    else:
        model = load_modal_table(Path(base_dir) / cfg.table).truncated(cfg.n_modes)
        if cfg.damping_ratio > 0:
            model = model.with_damping(np.full(model.n_modes, cfg.damping_ratio))
    model = model.scaled(stiffness_factor=cfg.stiffness_factor, mass_factor=cfg.mass_factor)
    if cfg.rayleigh_frequencies_hz:
        (f1, f2), (z1, z2) = cfg.rayleigh_frequencies_hz, cfg.rayleigh_damping_ratios
        alpha, beta = rayleigh_coefficients(f1, z1, f2, z2)
        model = model.with_damping(rayleigh_damping_ratios(model.omegas, alpha, beta))
    if cfg.sensors_m:
        model = model.with_sensors(cfg.sensors_m)
    if cfg.strain_fibre_m or cfg.static_correction:
        try:
            model = model.with_strain_output(
                cfg.strain_fibre_m, static_correction=cfg.static_correction
            )
        except ValueError as exc:
            key = "bridge.strain_fibre_m" if cfg.strain_fibre_m else "bridge.static_correction"
            raise ScenarioError(f"{key}: {exc}") from None
    return model


def build_span_line(cfg: BridgeConfig) -> SpanLine:
    """The :class:`~bridges.span_line.SpanLine` of a ``bridge.kind = 'span_line'`` table:
    fixity factors turned into stiffnesses (:func:`~bridges.span_line.fixity_stiffness`)."""
    spans, ei = list(cfg.spans_m), cfg.youngs_modulus_Pa * cfg.second_moment_m4
    n = len(spans)

    def each(values: tuple[float, ...], count: int) -> list[float]:
        return list(values) * count if len(values) == 1 else list(values)

    rotational = each(cfg.support_rotational_stiffness_Nm_per_rad, n + 1) or None
    if cfg.support_fixity:
        # the span at an end support, the mean of the two at an interior one
        at = [spans[0]] + [0.5 * (spans[k] + spans[k + 1]) for k in range(n - 1)] + [spans[-1]]
        rotational = [
            fixity_stiffness(f, ei, length)
            for f, length in zip(each(cfg.support_fixity, n + 1), at, strict=True)
        ]
    continuity = each(cfg.continuity_stiffness_Nm_per_rad, n - 1) or None
    if cfg.continuity_fixity:
        continuity = [
            fixity_stiffness(f, ei, 0.5 * (spans[k] + spans[k + 1]))
            for k, f in enumerate(each(cfg.continuity_fixity, n - 1))
        ]
    return SpanLine.build(
        spans_m=spans,
        flexural_rigidity_Nm2=ei,
        mass_per_length_kg_per_m=cfg.mass_per_length_kg_per_m,
        elements_per_span=cfg.elements_per_span or default_elements_per_span(cfg.n_modes, n),
        support_vertical_N_per_m=cfg.support_vertical_stiffness_N_per_m or None,
        support_rotational_Nm_per_rad=rotational,
        continuity_Nm_per_rad=continuity,
    )


def build_irregularity(
    cfg: IrregularityConfig, base_dir: str | Path, start_m: float, end_m: float
) -> irr.TrackIrregularity | None:
    """Track irregularity covering ``[start_m, end_m]``, or ``None`` for a smooth track; every
    profile multiplied by ``cfg.scale``."""
    if cfg.kind == "none":
        return None
    if cfg.kind == "measured":
        left = _scaled(irr.load_profile_csv(Path(base_dir) / cfg.file), cfg.scale)
        right = (
            _scaled(irr.load_profile_csv(Path(base_dir) / cfg.file_right), cfg.scale)
            if cfg.file_right
            else left
        )
        return irr.TrackIrregularity(vertical_left=left, vertical_right=right)
    length = end_m - start_m
    kwargs = dict(
        length_m=length,
        spacing_m=cfg.spacing_m,
        wavelength_min_m=cfg.wavelength_min_m,
        wavelength_max_m=min(cfg.wavelength_max_m, length / 2),
        start_m=start_m,
    )

    def pair(psd: str, seed: int, same: bool):
        left = _scaled(irr.generate_profile(psd, seed=seed, **kwargs), cfg.scale)
        right = (
            left
            if same
            else _scaled(irr.generate_profile(psd, seed=seed + 1_000_003, **kwargs), cfg.scale)
        )
        return left, right

    left, right = pair(cfg.psd, cfg.seed, cfg.same_left_right)
    lat_left = lat_right = low_left = low_right = None
    if cfg.lateral_psd:
        lat_same = cfg.same_left_right
        if cfg.lateral_same_left_right is not None:
            lat_same = cfg.lateral_same_left_right
        lat_seed = cfg.seed + 2_000_029 if cfg.lateral_seed is None else cfg.lateral_seed
        lat_left, lat_right = pair(cfg.lateral_psd, lat_seed, lat_same)
        if cfg.stabilizing_psd:
            low_left, low_right = pair(cfg.stabilizing_psd, lat_seed + 3_000_017, lat_same)
    return irr.TrackIrregularity(
        vertical_left=left,
        vertical_right=right,
        lateral_left=lat_left,
        lateral_right=lat_right,
        lower_lateral_left=low_left,
        lower_lateral_right=low_right,
    )


def _scaled(profile: irr.Profile, scale: float) -> irr.Profile:
    """``profile`` with its elevations multiplied by ``scale`` (itself for 1)."""
    if scale == 1.0:
        return profile
    return irr.Profile(
        profile.s0_m,
        profile.ds_m,
        scale * profile.elevation_m,
        name=profile.name,
        source=f"{profile.source} x {scale:g}",
    )


def build_alignment(scenario: Scenario) -> Alignment:
    """The 3D alignment a vehicle runs on: ``[track] segments``, else a library bridge's own
    line, else a straight track 100 m longer than the bridge at each end."""
    track = scenario.track
    if track.segments:
        return alignment_from_tables(
            track.segments,
            start_heading_rad=track.start_heading_rad,
            design_speed_kmh=track.design_speed_kmh,
        )
    if scenario.bridge.kind == "library":
        return get_bridge(scenario.bridge.name).alignment()
    length = sum(scenario.bridge.spans_m) + 200.0
    return Alignment([Straight(length)], start_xyz_m=(-100.0, 0.0, 0.0))
