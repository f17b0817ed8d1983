"""The test lists that ``.ci/run`` reads name tests that exist.

``tests/numerics.txt`` (run again under a second BLAS kernel) and ``tests/loop_verified.txt``
(the loop's slow tests CI runs within its budget) are plain text: a renamed test or a typo
would make pytest fail with "not found" only in CI, after the default suite, or silently drop a
test from a stage. Each entry must name a file, a function defined in it and, for a
parametrized case, a parameter written in it; each loop entry carries a positive time bound.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _entries(name: str) -> list[str]:
    lines = (ROOT / "tests" / name).read_text(encoding="utf-8").splitlines()
    return [ln.strip() for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]


def _check_node(node: str) -> None:
    path, _, rest = node.partition("::")
    file = ROOT / path
    assert file.is_file(), f"{node}: no file {path}"
    if not rest:
        return
    func, _, param = rest.partition("[")
    source = file.read_text(encoding="utf-8")
    assert re.search(rf"^def {re.escape(func)}\(", source, re.M), f"{node}: no test {func}"
    if param:
        assert param.rstrip("]") in source, f"{node}: no parameter {param.rstrip(']')}"


@pytest.mark.parametrize("node", _entries("numerics.txt"))
def test_numerics_list_names_existing_tests(node):
    _check_node(node)


def test_loop_verified_list_names_existing_tests_with_time_bounds():
    entries = _entries("loop_verified.txt")
    assert entries
    for line in entries:
        bound, node = line.split(maxsplit=1)
        assert float(bound) > 0, line
        assert node.startswith("tests/vbi/loop/"), line
        _check_node(node)
