"""The tyre fields shared by every rubber-tyred bogie: driving tyres on the running surface
(radial law, FIALA slip) and preloaded guide tyres on the side faces.

:class:`TyreParameters` is the base of :class:`vehicles.bogie3d.BogieParameters` and of
:class:`vehicles.suspended_monorail_params.SMSParameters`, so a tyre field is stated once; a
vehicle family overrides only the defaults that differ (with their source).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from vbi.contact.fiala import FialaParameters
from vbi.contact.radial import IWTCM_C_NS_PER_M

EST = "estimate: "


def driving_tyre_fiala(
    p: object, source: str, *, rolling_resistance_m: float = 0.0
) -> FialaParameters:
    """FIALA parameters of a vehicle's driving tyres from its parameter set ``p``, which
    names them alike in every rubber-tyred vehicle (:class:`TyreParameters` and the straddle
    cars' parameter sets): ``longitudinal_slip_stiffness_N``, ``cornering_stiffness_N_per_rad``
    [N/rad], ``friction_static``, ``friction_sliding``, ``toroidal_radius_m`` and
    ``driving_radius_m`` [m]; ``rolling_resistance_m`` [m] the rolling-resistance arm."""
    return FialaParameters(
        cx=p.longitudinal_slip_stiffness_N,
        cy=p.cornering_stiffness_N_per_rad,
        mu0=p.friction_static,
        mu1=p.friction_sliding,
        Rt=p.toroidal_radius_m,
        unloaded_radius=p.driving_radius_m,
        Crr=rolling_resistance_m,
        source=source,
    )


def param(default: float, doc: str, source: str, **limits: float):
    """A parameter field with its documentation, allowed range (default ``> 0``) and source."""
    limits = limits or {"gt": 0.0}
    return dataclasses.field(default=default, metadata={"doc": doc, "source": source, **limits})


@dataclass(frozen=True)
class TyreParameters:
    """Driving and guide tyres of one bogie (SI units; a source per field). Lengths in the
    bogie's frame (origin at its centre of mass) or above the running surface."""

    driving_half_wheelbase_m: float = param(
        0.75, "Lt: half the distance between the driving wheelsets", EST + "layout"
    )
    driving_half_track_m: float = param(
        0.30,
        "half the lateral distance of the driving tyres of a wheelset",
        "seed 003 sec. 5.2: lateral distance 0.6 m recommended",
    )
    driving_radius_m: float = param(0.40, "unloaded driving-tyre radius", EST + "layout")
    driving_radial_stiffness_N_per_m: float = param(
        5.0e6,
        "constant radial stiffness of the 'linear' and 'fiala' tyre models",
        "seed 003 sec. 4, Table 4: 3, 5 and 7 MN/m compared with the IWTCM",
    )
    driving_radial_damping_Ns_per_m: float = param(
        IWTCM_C_NS_PER_M, "radial damping of the driving tyres", "seed 003 sec. 2.3: 12.4 kN s/m"
    )
    longitudinal_slip_stiffness_N: float = param(
        1.5e5, "FIALA cx", EST + "~7 x static load, truck-tyre order"
    )
    cornering_stiffness_N_per_rad: float = param(
        1.3e5, "FIALA cy", EST + "~6 / rad x static load, truck-tyre order"
    )
    friction_static: float = param(0.7, "FIALA mu0", EST + "rubber on steel/concrete")
    friction_sliding: float = param(0.6, "FIALA mu1", EST + "rubber on steel/concrete")
    toroidal_radius_m: float = param(
        0.10, "FIALA Rt (aligning moment; trail 2 Rt / 3)", EST + "half the section width"
    )
    rolling_resistance_m: float = param(
        0.0,
        "rolling-resistance lever arm Crr (drag Crr Fz / Re)",
        "neglected as in seed 003 eq 29 (estimate f_r R ~ 4 mm if wanted)",
        ge=0.0,
    )
    guide_half_wheelbase_m: float = param(
        1.0, "Lg: half the distance between the front and rear guide tyres", EST + "layout"
    )
    guide_radius_m: float = param(0.20, "unloaded guide-tyre radius", EST + "layout")
    guide_height_m: float = param(
        0.35, "height of the guide-tyre centres above the running surface", EST + "layout"
    )
    guide_face_half_width_m: float = param(
        0.60, "lateral offset of the guide faces from the track centreline", EST + "layout"
    )
    guide_stiffness_N_per_m: float = param(
        1.5e6, "guide-tyre radial stiffness", EST + "straddle monorail guide tyres ~1-2 MN/m"
    )
    guide_damping_Ns_per_m: float = param(5.0e3, "guide-tyre radial damping", EST + "order")
    guide_preload_N: float = param(
        5.0e3, "guide-tyre mounting preload", EST + "above the curve's lateral force per tyre"
    )

    @classmethod
    def source(cls, name: str) -> str:
        """Where the value of field ``name`` comes from (``"estimate: ..."`` if estimated)."""
        fields = {f.name: f for f in dataclasses.fields(cls)}
        return fields[name].metadata.get("source", "")

    @property
    def guide_preload_deflection_m(self) -> float:
        """Guide-tyre deflection at the mounted position [m]."""
        return self.guide_preload_N / self.guide_stiffness_N_per_m
