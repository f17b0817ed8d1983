"""The one atomic writer (vbi.atomic_file): a file is replaced whole or not at all."""

import pytest

from vbi.atomic_file import atomic_open, atomic_write_bytes


def test_a_failed_write_leaves_the_previous_file_and_no_temporary(tmp_path):
    path = tmp_path / "sub" / "table.csv"
    atomic_write_bytes(path, b"a,b\n1,2\n")
    with pytest.raises(RuntimeError), atomic_open(path, "w") as fh:
        fh.write("half a row")
        raise RuntimeError("killed")
    assert path.read_bytes() == b"a,b\n1,2\n"
    assert sorted(p.name for p in path.parent.iterdir()) == ["table.csv"]
    with atomic_open(path, "w", newline="") as fh:
        fh.write("x\r\n")
        assert path.read_bytes() == b"a,b\n1,2\n"  # the old content until the block ends
    assert path.read_bytes() == b"x\r\n"
