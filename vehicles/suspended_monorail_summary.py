"""Seed 003 sec. 5.2's two vehicle quantities of the suspended monorail train, from the logged
table (the ``sms_train`` kind's summary).

* **Car-body lateral displacement** (``car_body_max_abs_lateral_displacement_m``): the car
  body's swing on its suspension. Per car, the horizontal offset of the car-body CoM (its
  six-joint chain's ``x``, ``y``: world frame, the chain ends at the CoM) from the mid point
  of its two bogie centres, along the horizontal normal of the chord between them (left of
  the rear-to-front direction positive); the peak of its absolute value over the run and the
  cars [m]. Relative to the bogies, so the chord's sagitta on a curve and the bogies' own
  lateral play in the box beam are not in it: at rest it is zero; in steady curving it is
  the pendulum swing of the bolster on its air springs and of the four-link hangers.
* **Left/right driving-tyre load imbalance** (``driving_tyre_max_load_imbalance``): per bogie,
  ``|F_L - F_R| / (F_L + F_R)`` with ``F_L`` (``F_R``) the sum of the radial forces of its
  left (right) driving tyres (front and rear wheel pair) at one instant; the maximum over the
  run and the bogies (dimensionless). ``driving_tyre_max_load_imbalance_N`` is the largest
  ``|F_L - F_R|`` itself [N].

References
----------
.. [1] Seed 003, sec. 5.2, Tables 5-7 and Figure 15 ("car-body lateral displacement", "the
   unbalanced loading of left and right driving tires").
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

_CAR = re.compile(r"^vehicle_(car\d+)_body_x_m$")
_DRIVE = re.compile(r"^tyre_(car\d+_(?:front|rear))_drive_(?:front|rear)_(left|right)_Fz_N$")


def lateral_swing_m(data: pd.DataFrame, car: str) -> np.ndarray:
    """Car-body CoM offset from the chord mid point of its bogies, per sample [m].

    Parameters
    ----------
    data : pandas.DataFrame
        Logged table with ``vehicle_<car>_{body,front_bogie,rear_bogie}_{x,y}_m``.
    car : str
        ``"car1"``, ``"car2"``...

    Returns
    -------
    numpy.ndarray
        Offset along the chord's horizontal left normal (positive left of rear-to-front) [m].
    """

    def xy(body: str) -> np.ndarray:
        return data[[f"vehicle_{car}_{body}_x_m", f"vehicle_{car}_{body}_y_m"]].to_numpy()

    body, front, rear = xy("body"), xy("front_bogie"), xy("rear_bogie")
    chord = front - rear
    chord /= np.linalg.norm(chord, axis=1, keepdims=True)
    normal = np.column_stack((-chord[:, 1], chord[:, 0]))
    return np.einsum("ij,ij->i", body - 0.5 * (front + rear), normal)


def driving_load_imbalance(data: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Left minus right driving-tyre radial force and their sum, per sample and bogie [N].

    Returns
    -------
    difference, total : numpy.ndarray
        ``(n_samples, n_bogies)`` arrays of ``F_L - F_R`` and ``F_L + F_R`` (bogies in the
        order of their first tyre column).
    """
    groups: dict[str, dict[str, list[str]]] = {}
    for c in data.columns:
        m = _DRIVE.match(c)
        if m:
            groups.setdefault(m[1], {"left": [], "right": []})[m[2]].append(c)
    left = np.column_stack([data[g["left"]].to_numpy().sum(axis=1) for g in groups.values()])
    right = np.column_stack([data[g["right"]].to_numpy().sum(axis=1) for g in groups.values()])
    return left - right, left + right


def train_summary(data: pd.DataFrame, prepared: object = None) -> dict[str, float]:
    """The two quantities of the module docstring (keys absent when their columns are)."""
    out: dict[str, float] = {}
    cars = [m[1] for c in data.columns if (m := _CAR.match(c))]
    if cars and len(data):
        swing = np.column_stack([lateral_swing_m(data, car) for car in cars])
        out["car_body_max_abs_lateral_displacement_m"] = float(np.max(np.abs(swing)))
    if any(_DRIVE.match(c) for c in data.columns) and len(data):
        diff, total = driving_load_imbalance(data)
        ratio = np.abs(diff) / np.where(total > 0.0, total, np.inf)  # both lifted off: 0
        out["driving_tyre_max_load_imbalance"] = float(np.max(ratio))
        out["driving_tyre_max_load_imbalance_N"] = float(np.max(np.abs(diff)))
    return out
