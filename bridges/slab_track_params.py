"""Parameters of seed 004's slab track on elastic layers (:mod:`bridges.slab_track`).

One rail side of the CRTS I slab track (seed 004 sec. 2.2 and Table 2), with its mesh and modal
truncation, as a scenario table (``[track.slab]``): Table 2's values with their source, the
values Table 2 does not give marked estimates.

References
----------
.. [1] Seed 004, Table 2.
.. [2] W. Zhai, *Vehicle-Track Coupled Dynamics*, Springer, 2020, ch. 2 (CHN60 rail, CRTS
   slabs, CA mortar).
"""

from __future__ import annotations

from dataclasses import dataclass

from vbi.config import positive, value

__all__ = ["MAX_DOFS", "RAIL_END_MARGIN_M", "SlabTrackParameters"]

#: Largest FE model reduced (dense generalized eigen-solution: about 2 min at this size)
MAX_DOFS = 6000

#: Closest approach [m] of a wheel to the rail's free ends: their influence decays as
#: ``exp(-beta x)``, to 0.3 % for the rail (beta = 1.15 /m) and 7 % for the slab (0.53 /m)
#: at 5 m (seed 004 Table 2)
RAIL_END_MARGIN_M = 5.0

_SRC = "seed 004 Table 2"


@dataclass(frozen=True)
class SlabTrackParameters:
    """One rail side of seed 004's CRTS I slab track (Table 2), with its modal reduction.

    The values Table 2 does not give are marked estimates in their descriptions.
    """

    rail_youngs_modulus_Pa: float = positive(f"rail Young's modulus E_r [Pa] ({_SRC})", 2.1e11)
    rail_second_moment_m4: float = positive(
        f"rail second moment of area I_r [m^4] ({_SRC}: 3217 cm^4, CHN60)", 3.217e-5
    )
    rail_density_kg_per_m3: float = positive(f"rail density [kg/m^3] ({_SRC})", 7800.0)
    rail_area_m2: float = positive(
        "rail cross-section area [m^2] (estimate: CHN60 rail, 77.45 cm^2, 60.4 kg/m; not in "
        "Table 2)",
        7.745e-3,
    )
    fastener_spacing_m: float = positive(f"fastening spacing l [m] ({_SRC})", 0.625)
    fastener_stiffness_N_per_m: float = positive(
        f"stiffness of one fastening k_rs [N/m] ({_SRC}: 30 kN/mm)", 3.0e7
    )
    fastener_damping_Ns_per_m: float = positive(
        f"damping of one fastening c_rs [N s/m] ({_SRC}: 20 kN s/m)", 2.0e4
    )
    slab_youngs_modulus_Pa: float = positive(
        f"track slab Young's modulus E_s [Pa] ({_SRC})", 4.68e10
    )
    slab_second_moment_m4: float = positive(
        f"track slab second moment of area I_s [m^4] ({_SRC}: 337,500 cm^4)", 3.375e-3
    )
    slab_mass_per_length_kg_per_m: float = positive(
        "track slab mass per length under one rail [kg/m] (estimate: half a CRTS I slab, "
        "2.4 m x 0.19 m x 2500 kg/m^3 / 2; not in Table 2)",
        570.0,
    )
    mortar_stiffness_N_per_m2: float = positive(
        "CA-mortar stiffness per metre of track k_sb [N/m per m] (estimate: Table 2's "
        "30 kN/mm read as per fastening bay, 3e7 / 0.625; Table 2 does not say the length)",
        4.8e7,
    )
    mortar_damping_Ns_per_m2: float = positive(
        "CA-mortar damping per metre of track c_sb [N s/m per m] (estimate: Table 2's "
        "20 kN s/m per fastening bay, 2e4 / 0.625)",
        3.2e4,
    )
    embankment_m: float = value(
        "length of track on the embankment before and after the bridge [m] (slab on the "
        "mortar on rigid ground); the rail's whole length 2 embankment_m + bridge length must "
        "be a whole number of fastening bays",
        24.0,
        ge=0.0,
    )
    elements_per_bay: int = positive("beam elements per fastening bay (rail, slab, girder)", 2)
    n_modes: int = positive(
        "coupled rail-slab-girder modes kept (the lowest): the track's modal truncation, a "
        "convergence parameter",
        400,
    )
    source: str = value("where the values come from", "seed 004 Table 2; estimates as marked")
