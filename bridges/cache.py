"""On-disk cache of computed results (modal models, reduced models) keyed by their inputs.

A result is stored as two files in the cache directory: ``<name>-<key>.npz`` with its arrays
and ``<name>-<key>.json`` with the metadata (the key, the function, the code version, the
creation time and the structure of the result: nested dataclasses, dicts, lists, tuples and
scalars, with arrays referenced by name). The key is the SHA-256 hash of every input:

* arrays by dtype, shape and bytes (C order); scipy sparse matrices by format, shape and their
  canonical CSR arrays;
* dataclasses by their class and fields, mappings by sorted keys, sets sorted, sequences in
  order; other objects by their class and ``vars()`` (e.g. an ``FEModel``);
* plus the function's module, name and source code, :data:`CODE_VERSION`, the installed
  package version and a user ``code_version`` string.

Loading reads only ``.npz`` arrays (``allow_pickle=False``) and rebuilds dataclasses of the
``bridges``/``vbi``/``vehicles``/``studies`` packages; a file that is missing, truncated,
unreadable or does not match its key is recomputed and rewritten. Writes are atomic
(temporary file then rename), so concurrent processes never read half a file.

The default directory is ``$VBI_CACHE_DIR`` or ``~/.cache/vbi``.

References
----------
.. [1] NIST FIPS 180-4, *Secure Hash Standard*, 2015 (SHA-256).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib
import importlib.metadata
import inspect
import json
import logging
import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import scipy.sparse as sp

from vbi.atomic_file import atomic_open

__all__ = [
    "CODE_VERSION",
    "default_cache_dir",
    "hash_inputs",
    "cached",
    "cache_result",
    "save_result",
    "load_result",
]

#: Version of the cache format and of the numerical code it stores; bump to invalidate.
CODE_VERSION = "bridges-cache-1"
_ALLOWED_MODULES = ("bridges", "vbi", "vehicles", "studies")
_log = logging.getLogger(__name__)
R = TypeVar("R")


def default_cache_dir() -> Path:
    """``$VBI_CACHE_DIR`` if set, else ``~/.cache/vbi``."""
    env = os.environ.get("VBI_CACHE_DIR")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "vbi"


def _package_version() -> str:
    try:
        return importlib.metadata.version("vbi")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - not installed
        return "unknown"


# -- hashing --------------------------------------------------------------------------------
def _update(h: Any, obj: Any, depth: int = 0) -> None:
    """Feed a canonical, type-tagged encoding of ``obj`` into the hash ``h``."""
    if depth > 50:
        raise ValueError("input nesting too deep to hash (cycle?)")

    def tag(t: str) -> None:
        h.update(f"<{t}>".encode())

    if obj is None or isinstance(obj, bool | int | float | complex | str | np.generic):
        tag(type(obj).__name__)
        h.update(repr(obj.item() if isinstance(obj, np.generic) else obj).encode())
    elif isinstance(obj, bytes | bytearray):
        tag("bytes")
        h.update(len(obj).to_bytes(8, "little"))
        h.update(bytes(obj))
    elif isinstance(obj, np.ndarray):
        if obj.dtype == object:
            tag("objarray")
            _update(h, obj.shape, depth + 1)
            for item in obj.ravel():
                _update(h, item, depth + 1)
        else:
            tag("ndarray")
            h.update(f"{obj.dtype.str}{obj.shape}".encode())
            h.update(np.ascontiguousarray(obj).tobytes())
    elif sp.issparse(obj):
        m = sp.csr_matrix(obj, copy=True)
        m.sum_duplicates()
        m.sort_indices()
        tag("sparse")
        for part in (np.array(m.shape), m.data, m.indices, m.indptr):
            _update(h, part, depth + 1)
    elif isinstance(obj, Path):
        tag("path")
        h.update(str(obj).encode())
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        tag(f"dataclass {type(obj).__module__}.{type(obj).__qualname__}")
        for f in dataclasses.fields(obj):
            h.update(f.name.encode())
            _update(h, getattr(obj, f.name), depth + 1)
    elif isinstance(obj, Mapping):
        tag("mapping")
        items = sorted(obj.items(), key=lambda kv: repr(kv[0]))
        for k, v in items:
            _update(h, k, depth + 1)
            _update(h, v, depth + 1)
    elif isinstance(obj, set | frozenset):
        tag("set")
        for digest in sorted(hash_inputs(x) for x in obj):
            h.update(digest.encode())
    elif isinstance(obj, list | tuple):
        tag(type(obj).__name__)
        h.update(len(obj).to_bytes(8, "little"))
        for x in obj:
            _update(h, x, depth + 1)
    elif callable(obj) and hasattr(obj, "__qualname__"):
        tag("callable")
        h.update(f"{getattr(obj, '__module__', '')}.{obj.__qualname__}".encode())
        try:
            h.update(inspect.getsource(obj).encode())
        except (OSError, TypeError):
            pass
    elif hasattr(obj, "__dict__"):
        tag(f"object {type(obj).__module__}.{type(obj).__qualname__}")
        _update(h, dict(vars(obj)), depth + 1)
    else:
        raise TypeError(f"cannot hash an input of type {type(obj).__name__}")


def hash_inputs(*objs: Any) -> str:
    """SHA-256 hex digest of the canonical encoding of ``objs`` (see the module notes)."""
    h = hashlib.sha256()
    for obj in objs:
        _update(h, obj)
    return h.hexdigest()


def _code_identity(func: Callable[..., Any], code_version: str) -> dict[str, str]:
    """Module, name and source hash of ``func`` (of its class for a callable instance)."""
    obj = func if hasattr(func, "__qualname__") else type(func)
    try:
        source = inspect.getsource(obj)
    except (OSError, TypeError):
        source = ""
    return {
        "function": f"{getattr(obj, '__module__', '')}.{obj.__qualname__}",
        "source_sha256": hashlib.sha256(source.encode()).hexdigest(),
        "cache_format": CODE_VERSION,
        "package_version": _package_version(),
        "code_version": code_version,
    }


# -- serialization --------------------------------------------------------------------------
def _encode(obj: Any, arrays: dict[str, np.ndarray]) -> Any:
    """JSON-able schema of ``obj``; arrays go to ``arrays`` under generated names."""
    if obj is None or isinstance(obj, bool | str):
        return obj
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, int | float | np.integer | np.floating):
        value = obj.item() if isinstance(obj, np.generic) else obj
        if isinstance(value, float) and not np.isfinite(value):
            return {"__float__": repr(value)}
        return value
    if isinstance(obj, np.ndarray):
        if obj.dtype == object:
            raise TypeError("cannot store object arrays")
        key = f"a{len(arrays)}"
        arrays[key] = obj
        return {"__array__": key}
    if sp.issparse(obj):
        m = sp.csr_matrix(obj)
        return {
            "__csr__": [_encode(x, arrays) for x in (m.data, m.indices, m.indptr)],
            "shape": list(m.shape),
        }
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        cls = type(obj)
        return {
            "__dataclass__": f"{cls.__module__}:{cls.__qualname__}",
            "fields": {
                f.name: _encode(getattr(obj, f.name), arrays)
                for f in dataclasses.fields(obj)
                if f.init
            },
        }
    if isinstance(obj, Mapping):
        if not all(isinstance(k, str) for k in obj):
            return {"__items__": [[_encode(k, arrays), _encode(v, arrays)] for k, v in obj.items()]}
        return {"__dict__": {k: _encode(v, arrays) for k, v in obj.items()}}
    if isinstance(obj, tuple):
        return {"__tuple__": [_encode(x, arrays) for x in obj]}
    if isinstance(obj, list):
        return [_encode(x, arrays) for x in obj]
    raise TypeError(f"cannot store a result of type {type(obj).__name__}")


def _decode(node: Any, arrays: Mapping[str, np.ndarray]) -> Any:
    if isinstance(node, list):
        return [_decode(x, arrays) for x in node]
    if not isinstance(node, dict):
        return node
    if "__array__" in node:
        return np.asarray(arrays[node["__array__"]])
    if "__float__" in node:
        return float(node["__float__"])
    if "__csr__" in node:
        data, indices, indptr = (_decode(x, arrays) for x in node["__csr__"])
        return sp.csr_matrix((data, indices, indptr), shape=tuple(node["shape"]))
    if "__tuple__" in node:
        return tuple(_decode(x, arrays) for x in node["__tuple__"])
    if "__dict__" in node:
        return {k: _decode(v, arrays) for k, v in node["__dict__"].items()}
    if "__items__" in node:
        return {_decode(k, arrays): _decode(v, arrays) for k, v in node["__items__"]}
    if "__dataclass__" in node:
        module, _, qualname = node["__dataclass__"].partition(":")
        if module.split(".")[0] not in _ALLOWED_MODULES:
            raise ValueError(f"refusing to rebuild class {node['__dataclass__']} from cache")
        cls: Any = importlib.import_module(module)
        for part in qualname.split("."):
            cls = getattr(cls, part)
        if not dataclasses.is_dataclass(cls):
            raise ValueError(f"{node['__dataclass__']} is not a dataclass")
        return cls(**{k: _decode(v, arrays) for k, v in node["fields"].items()})
    raise ValueError(f"unknown cache node {sorted(node)}")


def save_result(path_stem: Path, result: Any, metadata: Mapping[str, Any]) -> None:
    """Write ``result`` as ``<stem>.npz`` (arrays) and ``<stem>.json`` (schema + metadata)."""
    arrays: dict[str, np.ndarray] = {}
    schema = _encode(result, arrays)
    path_stem.parent.mkdir(parents=True, exist_ok=True)
    npz = path_stem.with_suffix(".npz")
    with atomic_open(npz, "wb") as fh:
        np.savez(fh, **arrays)
    meta = {**metadata, "schema": schema, "arrays": sorted(arrays)}
    with atomic_open(path_stem.with_suffix(".json"), "w") as fh:
        json.dump(meta, fh, indent=1)


def load_result(path_stem: Path, *, key: str | None = None) -> Any:
    """Read a result written by :func:`save_result`.

    Raises
    ------
    OSError, ValueError, KeyError
        If a file is missing or unreadable, or its key differs from ``key``.
    """
    with open(path_stem.with_suffix(".json")) as fh:
        meta = json.load(fh)
    if key is not None and meta.get("key") != key:
        raise ValueError(f"cache entry {path_stem} has key {meta.get('key')}, expected {key}")
    with np.load(path_stem.with_suffix(".npz"), allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    missing = set(meta["arrays"]) - set(arrays)
    if missing:
        raise KeyError(f"cache entry {path_stem} lacks arrays {sorted(missing)}")
    return _decode(meta["schema"], arrays)


# -- public entry points ---------------------------------------------------------------------
def cached(
    func: Callable[..., R],
    *,
    key_inputs: Mapping[str, Any],
    cache_dir: str | Path | None = None,
    code_version: str = "",
    name: str | None = None,
) -> R:
    """``func(**key_inputs)``, loaded from the cache when the same inputs were computed before.

    Parameters
    ----------
    func : callable
        Pure function of its keyword arguments (a function, or an instance whose class defines
        ``__call__``; only its name and source enter the key, not its state: pass every input
        through ``key_inputs``). The result must be made of dataclasses, dicts, lists, tuples,
        arrays, sparse matrices and scalars.
    key_inputs : mapping
        Every input of ``func`` (all of them enter the key).
    cache_dir : str or Path, optional
        Directory (default :func:`default_cache_dir`).
    code_version : str
        Extra version string in the key (bump it when code ``func`` calls changes).
    name : str, optional
        File name prefix (default the function name).

    Returns
    -------
    The result (computed, or loaded: a second call with equal inputs reads two small files).
    """
    directory = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    identity = _code_identity(func, code_version)
    key = hash_inputs(identity, dict(key_inputs))
    stem = directory / f"{name or getattr(func, '__name__', 'result')}-{key[:32]}"
    if stem.with_suffix(".json").exists():
        try:
            t0 = time.perf_counter()
            result = load_result(stem, key=key)
            _log.debug("cache hit %s (%.3f s)", stem, time.perf_counter() - t0)
            return result
        except Exception as err:  # corrupt or incompatible entry: recompute
            _log.warning("cache entry %s unreadable (%s); recomputing", stem, err)
    t0 = time.perf_counter()
    result = func(**key_inputs)
    elapsed = time.perf_counter() - t0
    meta = {
        "key": key,
        **identity,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "compute_seconds": elapsed,
        "inputs": sorted(key_inputs),
    }
    try:
        save_result(stem, result, meta)
    except (OSError, TypeError) as err:
        _log.warning("could not write cache entry %s (%s)", stem, err)
    return result


def cache_result(
    *, cache_dir: str | Path | None = None, code_version: str = ""
) -> Callable[[Callable[..., R]], Callable[..., R]]:
    """Decorator form of :func:`cached`: every call argument (bound to the signature, defaults
    applied) enters the key.

    Examples
    --------
    >>> @cache_result(code_version="1")
    ... def bridge_modes(n_modes: int = 20): ...
    """

    def decorate(func: Callable[..., R]) -> Callable[..., R]:
        signature = inspect.signature(func)

        kinds = {p.kind for p in signature.parameters.values()}
        if kinds & {inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.POSITIONAL_ONLY}:
            raise TypeError("cache_result needs functions whose arguments can be keywords")

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> R:
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            inputs: dict[str, Any] = {}
            for pname, value in bound.arguments.items():
                if signature.parameters[pname].kind is inspect.Parameter.VAR_KEYWORD:
                    inputs.update(value)
                else:
                    inputs[pname] = value
            return cached(
                func,
                key_inputs=inputs,
                cache_dir=cache_dir,
                code_version=code_version,
            )

        return wrapper

    return decorate
