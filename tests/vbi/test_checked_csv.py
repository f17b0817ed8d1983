"""The one checked CSV reader (vbi.checked_csv): places as FILE:LINE:COLUMN on any line ending."""

import numpy as np
import pytest

from vbi.checked_csv import read_csv, suggest


def test_a_cell_is_located_by_line_and_character_column(tmp_path):
    # a byte-order mark, CRLF endings and a quoted comma before the bad cell: line 3, and
    # column 12 where '"x"' starts (after the 11 characters '0.1,"a, b",')
    path = tmp_path / "r.csv"
    path.write_bytes('\ufefftime_s,tag,v\r\n0.0,"a, b",1\r\n0.1,"a, b","x"\r\n'.encode())
    table = read_csv(path, ["time_s", "v"])
    assert table.header == ["time_s", "tag", "v"]
    with pytest.raises(ValueError, match=r"r.csv:3:12: v = 'x' is not a finite number"):
        table.numbers(["v"])
    t = table.numbers(["time_s"])["time_s"]
    np.testing.assert_array_equal(t, [0.0, 0.1])


def test_suggest_names_the_closest_options():
    assert suggest("elevaton_m", ["distance_m", "elevation_m"]) == " (did you mean 'elevation_m'?)"
    assert suggest("zzz", ["distance_m"]) == ""
    two = suggest("a_mps", ["b", "a_mps2", "a_mps3"], n=2)
    assert two.startswith(" (did you mean ") and {"'a_mps2'", "'a_mps3'"} <= set(
        two[15:-2].split(", ")
    )
