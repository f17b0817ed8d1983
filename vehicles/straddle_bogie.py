"""Tyres of a straddle-type monorail bogie on its track beam, for any number of axles.

A straddle bogie sits on top of the beam: its driving tyres run on the running surface (the
beam's top, ``z_c = 0``, normal ``+u_c``), the steering (guide) tyres and the stabilizing
tyres press on the two side faces (``y_c = +-w/2``, normals ``+-n_c`` pointing out of the
beam). These are the surfaces of :class:`~vbi.systems.tyre_set.TyreSet` (``RUNNING`` and
``FACE`` with their normal signs; the suspended monorail's tyres are the same planes seen
from inside a box girder), so the straddle geometry is only a choice of offsets and signs:
:func:`straddle_tyre_set` makes it for one bogie, :func:`stack_tyre_sets` joins the bogies of
a car, :func:`straddle_tyre_laws` gives the laws (linear radial for seed 001 eq 13-15, or the
package's IWTCM; FIALA or linear slip on the driving tyres).

A bogie is a :class:`StraddleBogieLayout`: the axle positions (one for the single-axle bogie of
seed 001, two for the double-axle bogie of seed 000), the steering-tyre positions and height,
the stabilizing-tyre positions and height, radii and preloads. Positions are in the bogie's
body frame (origin at its centre of mass, ``x`` forward, ``y`` left, ``z`` up); heights of the
tyre centres are given relative to that origin.

The stabilizing tyres are marked ``TyreSet.lower_face``: on a track irregularity with lower-face
profiles of their own (``TrackIrregularity.lower_lateral_*``, seed 000 eq 22's ``z_SLe``) they
follow those, else their face's profile.

Tyre names per bogie: ``drive{a}_{left|right}`` (axle ``a`` from the front), ``steer{k}_{side}``
and ``stab{k}_{side}``, prefixed by the bogie's tag.

References
----------
.. [1] Seed 001, sec. 2.1 and Fig. 1 (2 driving, 4 steering, 2 stabilizing tyres per bogie),
   sec. 3.2 (690 mm beam), eqs 13-15 (linear tyre laws).
.. [2] Seed 000, sec. 3 (double-axle bogie of the Chongqing straddle monorail).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bridges.straddle_beam import StraddleBeamSection
from vbi.config import ScenarioError
from vbi.contact.fiala import FialaParameters
from vbi.contact.radial import IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2, RadialLaw
from vbi.systems.tyre_set import FACE, RUNNING, TyreLaws, TyreSet

#: tyre roles, the values of :attr:`StraddleTyres.role`
DRIVE, STEER, STAB = 0, 1, 2
TYRE_MODELS = ("linear", "fiala", "iwtcm")


@dataclass(frozen=True)
class StraddleBogieLayout:
    """Where the tyres of one straddle bogie are (bogie frame, origin at its CoM) [m, N].

    Attributes
    ----------
    axle_x_m : tuple of float
        Longitudinal positions of the driving axles (two tyres each).
    driving_half_track_m : float
        Lateral half distance of the two driving tyres of an axle.
    driving_radius_m : float
        Unloaded driving-tyre radius.
    cg_height_m : float
        Height of the bogie CoM above the running surface at the unloaded design pose.
    steering_x_m : tuple of float
        Longitudinal positions of the steering tyres (a left and a right tyre at each).
    steering_z_m : float
        Height of the steering-tyre centres relative to the CoM.
    steering_radius_m, steering_preload_N, steering_stiffness_N_per_m : float
        Radius, mounting preload and radial stiffness of a steering tyre.
    stabilizing_x_m : tuple of float
        Longitudinal positions of the stabilizing tyres (a left and a right tyre at each).
    stabilizing_z_m : float
        Height of the stabilizing-tyre centres relative to the CoM.
    stabilizing_radius_m, stabilizing_preload_N, stabilizing_stiffness_N_per_m : float
        Radius, mounting preload and radial stiffness of a stabilizing tyre.
    beam_width_m : float
        Width of the track beam (side faces at ``+-beam_width_m / 2``).
    """

    axle_x_m: tuple[float, ...]
    driving_half_track_m: float
    driving_radius_m: float
    cg_height_m: float
    steering_x_m: tuple[float, ...]
    steering_z_m: float
    steering_radius_m: float
    steering_preload_N: float
    steering_stiffness_N_per_m: float
    stabilizing_x_m: tuple[float, ...]
    stabilizing_z_m: float
    stabilizing_radius_m: float
    stabilizing_preload_N: float
    stabilizing_stiffness_N_per_m: float
    beam_width_m: float

    def __post_init__(self) -> None:
        if not self.axle_x_m:
            raise ValueError("StraddleBogieLayout.axle_x_m: give at least one axle")
        for name in ("steering", "stabilizing"):
            z = getattr(self, f"{name}_z_m") + self.cg_height_m
            if z >= 0.0:
                raise ValueError(
                    f"StraddleBogieLayout.{name}_z_m = {getattr(self, f'{name}_z_m')} puts the "
                    f"{name} tyres {z:.3g} m above the running surface: they must press on the "
                    "side faces below it"
                )

    @property
    def n_axles(self) -> int:
        return len(self.axle_x_m)


@dataclass(frozen=True)
class StraddleTyres:
    """The tyres of a car's straddle bogies and the role of each (:data:`DRIVE`, ...)."""

    tyres: TyreSet
    role: np.ndarray

    @property
    def driving(self) -> np.ndarray:
        return np.flatnonzero(self.role == DRIVE)

    @property
    def steering(self) -> np.ndarray:
        return np.flatnonzero(self.role == STEER)

    @property
    def stabilizing(self) -> np.ndarray:
        return np.flatnonzero(self.role == STAB)


def straddle_tyre_set(
    layout: StraddleBogieLayout, *, carrier: int = 0, prefix: str = "", slip: bool = True
) -> StraddleTyres:
    """The tyres of one bogie on the running surface and the side faces of the beam.

    ``slip=False`` gives the driving tyres no slip forces (radial only: seed 001 eqs 13-15).
    """
    lo = layout
    w = 0.5 * lo.beam_width_m
    names, centre, axis, radius, surface, offset, sign, side, role = ([] for _ in range(9))
    sides = (("left", 1.0), ("right", -1.0))
    for a, x in enumerate(lo.axle_x_m):
        for sname, sl in sides:
            names.append(f"{prefix}drive{a + 1}_{sname}")
            centre.append([x, sl * lo.driving_half_track_m, lo.driving_radius_m - lo.cg_height_m])
            axis.append([0.0, 1.0, 0.0])  # a x (+z) points forward
            radius.append(lo.driving_radius_m)
            surface.append(RUNNING)
            offset.append(0.0)
            sign.append(1.0)
            side.append(0 if sl > 0 else 1)
            role.append(DRIVE)
    groups = (
        ("steer", STEER, lo.steering_x_m, lo.steering_z_m, lo.steering_radius_m,
         lo.steering_preload_N / lo.steering_stiffness_N_per_m),
        ("stab", STAB, lo.stabilizing_x_m, lo.stabilizing_z_m, lo.stabilizing_radius_m,
         lo.stabilizing_preload_N / lo.stabilizing_stiffness_N_per_m),
    )  # fmt: skip
    for tag, r_id, xs, z, r, d0 in groups:
        for k, x in enumerate(xs):
            for sname, sl in sides:
                names.append(f"{prefix}{tag}{k + 1}_{sname}")
                # outer face: the normal from the face to the tyre is +n_c on the left face
                centre.append([x, sl * (w + r - d0), z])
                axis.append([0.0, 0.0, -sl])  # a x N points forward
                radius.append(r)
                surface.append(FACE)
                offset.append(sl * w)
                sign.append(sl)
                side.append(0 if sl > 0 else 1)
                role.append(r_id)
    role = np.asarray(role)
    tyres = TyreSet(
        names=tuple(names),
        carrier=np.full(len(names), carrier),
        centre_m=np.asarray(centre),
        axis=np.asarray(axis),
        radius_m=np.asarray(radius),
        surface=np.asarray(surface),
        offset_m=np.asarray(offset),
        normal_sign=np.asarray(sign),
        side=np.asarray(side),
        slip=(role == DRIVE) & slip,
        lower_face=role == STAB,
    )
    return StraddleTyres(tyres, role)


def stack_tyre_sets(sets: Sequence[StraddleTyres]) -> StraddleTyres:
    """The tyres of several bogies in one :class:`~vbi.systems.tyre_set.TyreSet`, in order."""
    ts = [s.tyres for s in sets]

    def cat(key):
        return np.concatenate([np.asarray(getattr(t, key)) for t in ts])

    tyres = TyreSet(
        names=tuple(n for t in ts for n in t.names),
        **{
            k: cat(k)
            for k in (
                "carrier",
                "centre_m",
                "axis",
                "radius_m",
                "surface",
                "offset_m",
                "normal_sign",
                "side",
                "slip",
                "lower_face",
            )
        },
    )
    return StraddleTyres(tyres, np.concatenate([s.role for s in sets]))


def straddle_tyre_laws(
    tyres: StraddleTyres,
    layout: StraddleBogieLayout,
    *,
    tyre_model: str,
    driving_stiffness_N_per_m: float,
    driving_damping_Ns_per_m: float,
    steering_damping_Ns_per_m: float,
    stabilizing_damping_Ns_per_m: float,
    fiala: FialaParameters,
) -> TyreLaws:
    """Radial laws per role and the slip law of the driving tyres.

    ``tyre_model``: ``"linear"`` (seed 001 eq 13: constant radial stiffness; linear slip
    forces), ``"fiala"`` (constant radial stiffness, FIALA slip) or ``"iwtcm"`` (the radial law
    of seed 003 eq 20, FIALA slip). Steering and stabilizing tyres are linear (eqs 14-15).
    """
    if tyre_model not in TYRE_MODELS:
        raise ValueError(f"contact.tyre_model = {tyre_model!r} is not allowed: use {TYRE_MODELS}")
    if tyre_model == "iwtcm":
        k1, k2 = IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2
    else:
        k1, k2 = float(driving_stiffness_N_per_m), 0.0
    laws = []
    for idx, k, kk, c in (
        (tyres.driving, k1, k2, driving_damping_Ns_per_m),
        (tyres.steering, layout.steering_stiffness_N_per_m, 0.0, steering_damping_Ns_per_m),
        (
            tyres.stabilizing,
            layout.stabilizing_stiffness_N_per_m,
            0.0,
            stabilizing_damping_Ns_per_m,
        ),
    ):
        n = idx.size
        one = np.ones(n)
        laws.append((RadialLaw("polynomial", k * one, kk * one, c * one, np.zeros(n)), idx))
    return TyreLaws(
        radial=tuple(laws), fiala=fiala, slip_model="linear" if tyre_model == "linear" else "fiala"
    )


def check_side_tyres(params, faces: dict[str, float]) -> None:
    """Check a straddle car's side tyres against its track beam (for the parameter classes).

    Parameters
    ----------
    params
        A parameter dataclass with ``beam_width_m``, ``beam_depth_m`` and, for each name of
        ``faces``, ``<name>_radius_m``, ``<name>_preload_N`` and ``<name>_stiffness_N_per_m``.
    faces : dict of str to float
        Tyre set name -> depth of its contact below the beam's top [m].

    Raises
    ------
    ScenarioError
        A tyre set off the beam's side face (:meth:`StraddleBeamSection.check_face_height`),
        or a preload deflection not below the tyre's radius.
    """
    section = StraddleBeamSection(width_m=params.beam_width_m, depth_m=params.beam_depth_m)
    for name, depth in faces.items():
        try:
            section.check_face_height(f"vehicle.parameters ({name} tyres)", depth)
        except ValueError as exc:
            raise ScenarioError(str(exc)) from None
    for name in faces:
        r = getattr(params, f"{name}_radius_m")
        d = getattr(params, f"{name}_preload_N") / getattr(params, f"{name}_stiffness_N_per_m")
        if d >= r:
            raise ScenarioError(
                f"vehicle.parameters.{name}_preload_N: preload deflection {d:.4g} m must be "
                f"below the {name}-tyre radius {r} m"
            )
