"""``MovingLoads``: constant vertical forces travelling at constant speed (no vehicle dynamics)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem


class MovingLoads(LeafSystem):
    """Point loads ``P_i`` [N, downward positive] at ``s_i(t) = s0 - a_i + v t`` (direction 1)
    or ``s_i(t) = s_end - (s0 - a_i + v t)`` (direction -1: entering at the far end
    ``s_end`` and travelling towards s = 0, the axles behind the first at larger s).

    Parameters
    ----------
    loads_N : array_like
        Downward load of each contact [N].
    offsets_m : array_like
        Distance of each load behind the leading reference point [m] (>= 0).
    speed_mps : float
        Travel speed [m/s].
    start_m : float
        Arc length of the reference point at t = 0 [m]; direction -1: its distance travelled
        from the far end (the point is at ``far_end_m - start_m``).
    direction : int
        1 towards increasing s, -1 towards s = 0.
    far_end_m : float
        Arc length of the far end [m] (the bridge length), where direction -1 starts counting.

    Notes
    -----
    Output ports: ``contact_points`` (2 nc), ``s`` [m] then ``ds/dt`` [m/s] (``direction``
    times the speed; time only); ``deck_forces`` (nc), the vertical force on the deck [N,
    upward positive] = ``-P``.
    """

    def __init__(
        self,
        loads_N: np.ndarray,
        offsets_m: np.ndarray,
        speed_mps: float,
        start_m: float = 0.0,
        *,
        direction: int = 1,
        far_end_m: float = 0.0,
    ) -> None:
        LeafSystem.__init__(self)
        if direction not in (1, -1):
            raise ValueError(f"direction = {direction!r}: allowed 1 or -1")
        self.direction, self.far_end = int(direction), float(far_end_m)
        self.loads = np.asarray(loads_N, dtype=float)
        self.offsets = np.asarray(offsets_m, dtype=float)
        self.speed = float(speed_mps)
        self.start = float(start_m)
        nc = self.n_contacts = self.loads.size
        self.contact_points_port = self.DeclareVectorOutputPort(
            "contact_points", 2 * nc, self._calc_contact_points, {self.time_ticket()}
        )
        self.deck_forces_port = self.DeclareVectorOutputPort(
            "deck_forces", nc, self._calc_deck_forces, {self.nothing_ticket()}
        )

    def points(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Arc lengths ``s`` [m] and rates ``ds/dt`` [m/s] of the contacts at ``times`` [s]
        (m,): two arrays (m, nc) (the ``contact_points`` output, for many times at once)."""
        s = self.start - self.offsets + self.speed * np.asarray(times, dtype=float)[:, None]
        if self.direction == -1:
            s = self.far_end - s
        return s, np.full(s.shape, self.direction * self.speed)

    def _calc_contact_points(self, context, output) -> None:
        s, rate = self.points(np.array([context.get_time()]))
        output.SetFromVector(np.concatenate([s[0], rate[0]]))

    def _calc_deck_forces(self, context, output) -> None:
        output.SetFromVector(-self.loads)

    def state_names(self) -> list[str]:
        return []
