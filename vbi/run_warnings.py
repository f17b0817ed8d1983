"""Warnings of a finished run: what a user should see although the run completed.

A run can finish with numbers that no bridge or vehicle could give: wheels that leave the
track most of the time (a profile of +-1 m lifts them 94 % of the time) or a bridge that
bends by metres (a Young's modulus of 1 Pa). :func:`run_warnings` names each such quantity in
one line; :func:`vbi.simulate.simulate` puts them in :attr:`vbi.results.Result.warnings`,
``summary.json`` records them and ``vbi run`` prints them. The limits:

- :data:`LIFT_OFF_SHARE`: a contact out of contact (its ``*_in_contact`` column 0) for more
  than this share of the logged samples;
- :data:`DEFLECTION_FRACTION`: a bridge sensor's largest displacement above this fraction of
  the shortest span. The modal bridge is a small-deflection model (linear beam theory), and
  span / 100 is ten times the span / 1000 a railway bridge is typically designed for under
  traffic (EN 1990 Annex A2, A2.4.4.3: span / 600 for passenger comfort at the highest
  speeds): beyond it the input, not the bridge, is the likelier cause.
"""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

__all__ = ["DEFLECTION_FRACTION", "LIFT_OFF_SHARE", "run_warnings"]

#: largest share of the run a contact may spend lifted off without a warning
LIFT_OFF_SHARE = 0.05
#: largest bridge displacement, as a fraction of the shortest span, without a warning
DEFLECTION_FRACTION = 0.01


def run_warnings(data: pd.DataFrame, spans_m: Sequence[float]) -> list[str]:
    """One line per quantity of the run ``data`` beyond its limit (module docstring).

    Parameters
    ----------
    data : pandas.DataFrame
        A run's logged table (:attr:`vbi.results.Result.data`).
    spans_m : sequence of float
        The bridge's span lengths [m].

    Returns
    -------
    list of str
        The warnings, each naming the column, its value and the limit; empty for a run
        within them.
    """
    out = []
    status = [c for c in data.columns if c.endswith("_in_contact")]
    if status:
        share = (data[status] < 0.5).mean()  # the samples out of contact (status 0 or 1)
        worst = str(share.idxmax())
        if share[worst] > LIFT_OFF_SHARE:
            many = int((share > LIFT_OFF_SHARE).sum())
            out.append(
                f"{worst}: the contact is lifted off for {share[worst]:.1%} of the run, more "
                f"than {LIFT_OFF_SHARE:.0%} (contacts beyond it: {many} of {len(status)}): "
                "check the irregularity (its level, irregularity.scale) and the vehicle's loads"
            )
    disp = [c for c in data.columns if c.startswith("bridge_") and c.endswith("_displacement_m")]
    if disp and len(spans_m):
        peak = data[disp].abs().max()
        worst = str(peak.idxmax())
        shortest = float(min(spans_m))
        limit = DEFLECTION_FRACTION * shortest
        if peak[worst] > limit:
            out.append(
                f"{worst}: the bridge deflects by {peak[worst]:.4g} m, more than "
                f"{DEFLECTION_FRACTION:g} of the shortest span ({shortest:g} m: {limit:.4g} m), "
                "beyond a small-deflection model: check the bridge's stiffness "
                "(bridge.youngs_modulus_Pa, second_moment_m4, stiffness_factor) and mass"
            )
    return out
