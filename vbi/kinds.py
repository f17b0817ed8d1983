"""The registry of vehicle kinds: the one place a kind is registered.

The scenario schema (:mod:`vbi.scenario`), the Diagram assembly (:mod:`vbi.diagram`),
``vbi keys`` and the CLI read this registry instead of listing kinds. A new kind is a
:class:`~vbi.systems.vehicle_kind.VehicleKind` in its own module under ``vehicles/`` plus one
line in ``_BUILT_IN`` (or, from outside the package, a call of :func:`register`).
"""

from __future__ import annotations

from vbi.config import ScenarioError
from vbi.systems.vehicle_kind import VehicleKind
from vehicles import (
    bogie3d_kind,
    linear_kinds,
    straddle_seed000_kind,
    straddle_seed000_vertical_kind,
    straddle_seed001_kind,
    suspended_monorail_kind,
)

_BUILT_IN: tuple[VehicleKind, ...] = (
    *linear_kinds.KINDS,
    bogie3d_kind.KIND,
    suspended_monorail_kind.KIND,
    straddle_seed000_kind.KIND,
    straddle_seed000_vertical_kind.KIND,
    straddle_seed001_kind.KIND,
)

_REGISTRY: dict[str, VehicleKind] = {k.name: k for k in _BUILT_IN}


def register(kind: VehicleKind, *, replace: bool = False) -> VehicleKind:
    """Add ``kind`` to the registry (``replace=True`` to redefine a name); returns it."""
    if kind.name in _REGISTRY and not replace:
        raise ValueError(f"vehicle kind {kind.name!r} is already registered")
    _REGISTRY[kind.name] = kind
    return kind


def unregister(name: str) -> None:
    """Remove a kind added with :func:`register` (built-in kinds stay)."""
    if any(k.name == name for k in _BUILT_IN):
        raise ValueError(f"vehicle kind {name!r} is built in and cannot be removed")
    _REGISTRY.pop(name, None)


def kind_names() -> tuple[str, ...]:
    """Every registered ``vehicle.kind``, in registration order."""
    return tuple(_REGISTRY)


def get_kind(name: str) -> VehicleKind:
    """The registered kind ``name``.

    Raises
    ------
    ScenarioError
        No kind of that name; the message lists the registered ones.
    """
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ScenarioError(
            f"vehicle.kind = {name!r} is not allowed: use one of "
            + ", ".join(repr(k) for k in _REGISTRY)
        ) from None


def multibody_kinds() -> tuple[str, ...]:
    """The registered kinds that are MultibodyPlant vehicles."""
    return tuple(k.name for k in _REGISTRY.values() if k.multibody)
