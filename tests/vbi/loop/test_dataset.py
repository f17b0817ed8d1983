"""Reading and validating measured-data datasets (vbi.loop.dataset, issue 15's contract)."""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vbi.loop.dataset import (
    Channel,
    DatasetError,
    check_against_model,
    load_dataset,
    write_dataset,
)
from vbi.loop.residual import welch_psd

REPO = Path(__file__).resolve().parents[3]
HALF_CAR = REPO / ".." / "shared" / "datasets" / "half_car_clean"

GOOD_TOML = """\
[dataset]
name = "tiny"
scenario = "scenario.toml"

[[passage]]
file = "pass_a.csv"
set = { "vehicle.speed_kmh" = 54.0 }

[[passage]]
file = "pass_b.csv"
set = { vehicle = { speed_kmh = 72.0 } }

[[channel]]
name = "body_az"
model = "vehicle_body_z_acceleration_mps2"
noise_rms = 0.01

[[channel]]
name = "bridge_uz"
model = "bridge_span1_midspan_displacement_m"
"""


def _csv(n: int = 40, fs: float = 100.0, extra: bool = False) -> str:
    t = np.arange(n) / fs
    rows = ["time_s,body_az,bridge_uz" + (",other" if extra else "")]
    for k, tk in enumerate(t):
        row = f"{float(tk)!r},{float(np.sin(2 * np.pi * 3 * tk))!r},{-1e-3 * k / n!r}"
        rows.append(row + (",7" if extra else ""))
    return "\n".join(rows) + "\n"


def make(tmp_path: Path, toml: str = GOOD_TOML, a: str | None = None, b: str | None = None):
    """A dataset folder; a lone surrogate U+DCxx in a text is written as the raw byte 0xxx."""
    root = tmp_path / "ds"
    root.mkdir()
    files = {
        "dataset.toml": toml,
        "scenario.toml": 'name = "declared"\n',
        "pass_a.csv": _csv(extra=True) if a is None else a,
        "pass_b.csv": _csv(50, 200.0) if b is None else b,
    }
    for name, text in files.items():
        (root / name).write_bytes(text.encode("utf-8", errors="surrogateescape"))
    return root


def _lines(text: str) -> list[str]:
    return text.splitlines(keepends=True)


# ------------------------------------------------------------------ good datasets
def test_reads_a_good_dataset(tmp_path):
    ds = load_dataset(make(tmp_path))
    assert ds.name == "tiny"
    assert ds.scenario.name == "scenario.toml" and ds.scenario.is_absolute()
    assert [p.file for p in ds.passages] == ["pass_a.csv", "pass_b.csv"]
    # quoted dotted key and nested inline table both give the `vbi run --set` form
    assert ds.passages[0].overrides == {"vehicle.speed_kmh": 54.0}
    assert ds.passages[1].overrides == {"vehicle.speed_kmh": 72.0}
    assert ds.channels == [
        Channel("body_az", "vehicle_body_z_acceleration_mps2", 0.01),
        Channel("bridge_uz", "bridge_span1_midspan_displacement_m", None),
    ]
    a = ds.passages[0].data
    assert list(a.columns) == ["body_az", "bridge_uz"]  # the extra column is not kept
    assert a.index.name == "time_s" and len(a) == 40
    assert ds.passages[0].sample_rate_hz == pytest.approx(100.0, rel=1e-12)
    assert ds.passages[1].sample_rate_hz == pytest.approx(200.0, rel=1e-12)
    np.testing.assert_allclose(a["body_az"], np.sin(2 * np.pi * 3 * a.index), rtol=0, atol=1e-15)
    assert ds.noise_rms == {"body_az": 0.01, "bridge_uz": 0.0}
    assert ds.passage("pass_b").file == "pass_b.csv"


def test_write_dataset_round_trips(tmp_path):
    t = np.arange(64) / 50.0
    frame = pd.DataFrame({"az": np.cos(t), "uz": 1e-6 * t}, index=pd.Index(t, name="time_s"))
    chans = [Channel("az", "vehicle_body_z_acceleration_mps2", 0.02), Channel("uz", "b", None)]
    scen = tmp_path / "declared.toml"
    scen.write_text('name = "x"\n')
    root = write_dataset(
        tmp_path / "out",
        name="synthetic",
        passages=[("p1.csv", {"vehicle.speed_kmh": 60.0, "irregularity.seed": 3}, frame)],
        channels=chans,
        scenario_source=scen,
        description='quotes " and unicode \u00e9',
    )
    ds = load_dataset(root / "dataset.toml")
    assert ds.channels == chans
    assert ds.description == 'quotes " and unicode \u00e9'
    assert ds.passages[0].overrides == {"vehicle.speed_kmh": 60.0, "irregularity.seed": 3}
    # %.17g round-trips float64 exactly
    np.testing.assert_array_equal(ds.passages[0].data.to_numpy(), frame.to_numpy())
    np.testing.assert_array_equal(ds.passages[0].time_s, t)


@pytest.mark.skipif(not HALF_CAR.is_dir(), reason="shared/datasets/half_car_clean not beside repo")
def test_reads_half_car_clean_as_it_is():
    ds = load_dataset(HALF_CAR)
    assert ds.name == "half_car_on_beam"
    assert [p.name for p in ds.passages] == ["pass_13mps", "pass_16mps"]
    # 13 and 16 m/s written as km/h (x 3.6)
    speeds = [p.overrides["vehicle.speed_kmh"] / 3.6 for p in ds.passages]
    assert speeds == pytest.approx([13.0, 16.0], rel=1e-12)
    # the README's noise: 0.01 m/s^2 on accelerations, 1e-6 m on the displacement
    assert ds.noise_rms == {
        "carbody_front_az_mps2": 0.01,
        "axle_front_az_mps2": 0.01,
        "bridge_midspan_az_mps2": 0.01,
        "bridge_midspan_uz_m": 1e-6,
    }
    for p in ds.passages:
        assert p.sample_rate_hz == pytest.approx(200.0, rel=1e-9)
    durations = {p.file: p.overrides["simulation.duration_s"] for p in ds.passages}
    models = {c.model for c in ds.channels}
    check_against_model(ds, models, durations)  # each record covers its run
    # Physics of the record: quasi-static midspan deflection of the 25 m beam (EI = 2e10 N m^2)
    # under two axle loads P = (20000/2 + 1500) kg g, 10 m apart, placed symmetrically:
    # 2 P a (3 L^2 - 4 a^2) / (48 EI) with a = 7.5 m gives 2.91 mm; measured min 3.10 mm
    # (dynamic amplification ~6 %), reached when the leading axle has rolled 30 + 17.5 m.
    p_axle = (20000 / 2 + 1500) * 9.81
    a, span, ei = 7.5, 25.0, 2e10
    static = 2 * p_axle * a * (3 * span**2 - 4 * a**2) / (48 * ei)
    for p, v in zip(ds.passages, speeds, strict=True):
        uz = p.data["bridge_midspan_uz_m"]
        assert -uz.min() == pytest.approx(static, rel=0.10)
        assert uz.idxmin() == pytest.approx((30.0 + 17.5) / v, abs=0.25)
    # and its spectra: the Welch peak of the midspan acceleration (2-10 Hz) within one bin of
    # the beam's first frequency pi / (2 L^2) sqrt(EI / m) = 4.59 Hz; of the axle acceleration
    # within one bin of the axle hop sqrt((k_contact + k_primary) / m_axle) / 2 pi = 7.80 Hz
    f1 = math.pi / (2 * span**2) * math.sqrt(ei / 6000.0)
    f_hop = math.sqrt((3e6 + 6e5) / 1500.0) / (2 * math.pi)
    for p in ds.passages:
        f, psd = welch_psd(p.data.to_numpy(), p.sample_rate_hz)
        band = (f > 2.0) & (f < 10.0)
        for col, expect in (("bridge_midspan_az_mps2", f1), ("axle_front_az_mps2", f_hop)):
            j = ds.channel_names.index(col)
            assert abs(f[band][np.argmax(psd[band, j])] - expect) <= f[1]


# ------------------------------------------------------------------ bad datasets
def _edit_toml(old: str, new: str) -> str:
    assert old in GOOD_TOML
    return GOOD_TOML.replace(old, new, 1)


def _csv_edit(row: int, col: int, value: str, csv_text: str | None = None) -> str:
    """Replace the cell of data row ``row`` (0 = first data row, file line row + 2)."""
    lines = (csv_text or _csv()).splitlines()
    cells = lines[row + 1].split(",")
    cells[col] = value
    lines[row + 1] = ",".join(cells)
    return "\n".join(lines) + "\n"


BAD = {
    "toml_syntax": (
        dict(toml=_edit_toml('file = "pass_b.csv"', 'file = "pass_b.csv'), a=None),
        ["dataset.toml", "not valid TOML", "line 10"],
    ),
    "unknown_top_key": (
        dict(toml=GOOD_TOML + "\n[chanel]\nname = 1\n"),
        ["dataset.toml: line 22", "unknown key 'chanel'", "did you mean 'channel'"],
    ),
    "unknown_channel_key": (
        dict(toml=_edit_toml("noise_rms = 0.01", "nosie_rms = 0.01")),
        ["dataset.toml: line 16", "'nosie_rms'", "[[channel]] #1", "did you mean 'noise_rms'"],
    ),
    "unknown_passage_key": (
        dict(toml=_edit_toml('file = "pass_a.csv"', 'file = "pass_a.csv"\nspeed = 3')),
        ["dataset.toml: line 7", "'speed'", "[[passage]] #1", "allowed: file, set"],
    ),
    "missing_scenario": (
        dict(toml=_edit_toml('scenario = "scenario.toml"', 'scenario = "model.toml"')),
        ["dataset.toml: line 3", "scenario = 'model.toml'", "does not exist"],
    ),
    "missing_passage_file": (
        dict(toml=_edit_toml('file = "pass_b.csv"', 'file = "pass_c.csv"')),
        ["dataset.toml: line 10", "[[passage]] #2", "'pass_c.csv'", "does not exist"],
    ),
    "missing_channel_column": (
        dict(b=_csv(50, 200.0).replace("bridge_uz", "bridge_u", 1)),
        ["pass_b.csv:1:", "no column 'bridge_uz'", "did you mean 'bridge_u'"],
    ),
    "nan_value": (
        dict(a=_csv_edit(5, 1, "nan")),
        ["pass_a.csv:7:6:", "body_az = 'nan' is not a finite number"],
    ),
    "inf_value": (
        dict(b=_csv_edit(30, 2, "inf", _csv(50, 200.0))),
        ["pass_b.csv:32:25:", "bridge_uz = 'inf'"],
    ),
    "empty_cell": (
        dict(a=_csv_edit(12, 2, "")),
        ["pass_a.csv:14:25:", "bridge_uz = ''", "an empty cell"],
    ),
    "text_value": (
        dict(a=_csv_edit(3, 1, "0.1.2")),
        ["pass_a.csv:5:6:", "body_az = '0.1.2'"],
    ),
    "time_repeated": (
        dict(a=_csv_edit(20, 0, "0.19")),
        ["pass_a.csv:22:1:", "time_s = 0.19 s after 0.19 s on line 21", "strictly"],
    ),
    "time_nan": (
        dict(a=_csv_edit(0, 0, "NaN")),
        ["pass_a.csv:2:1:", "time_s = 'NaN'"],
    ),
    "too_few_samples": (
        dict(a=_csv(5)),
        ["pass_a.csv", "5 data rows", "at least 16"],
    ),
    "duplicate_channel": (
        dict(toml=GOOD_TOML + '\n[[channel]]\nname = "body_az"\nmodel = "vehicle_x"\n'),
        ["dataset.toml: line 23", "[[channel]] #3", "'body_az'", "repeats [[channel]] #1"],
    ),
    "toml_not_utf8": (
        dict(toml=_edit_toml('name = "tiny"', 'name = "ti\udcffny"')),
        ["dataset.toml:2:11:", "byte 0xff is not UTF-8"],
    ),
    "csv_not_utf8": (
        dict(b=_csv(50, 200.0).replace("\n0.05,", "\n0.05\udce9,", 1)),
        ["pass_b.csv:12:5:", "byte 0xe9 is not UTF-8"],
    ),
    "first_column_not_time": (
        dict(a=_csv().replace("time_s,", "t,", 1)),
        ["pass_a.csv:1:1:", "first column is 't'", "expected 'time_s'"],
    ),
    "negative_noise": (
        dict(toml=_edit_toml("noise_rms = 0.01", "noise_rms = -0.01")),
        ["dataset.toml: line 16", "noise_rms = -0.01", ">= 0"],
    ),
    "no_dataset_name": (
        dict(toml=_edit_toml('name = "tiny"\n', "")),
        ["dataset.toml: line 1", "[dataset] has no 'name'"],
    ),
    "no_channel": (
        dict(toml=GOOD_TOML.split("[[channel]]")[0]),
        ["dataset.toml", "no [[channel]] table"],
    ),
    "override_not_dotted": (
        dict(toml=_edit_toml('{ "vehicle.speed_kmh" = 54.0 }', "{ speed_kmh = 54.0 }")),
        ["dataset.toml: line 7", "set key 'speed_kmh'", "TABLE.KEY"],
    ),
    "duplicate_passage_file": (
        dict(toml=_edit_toml('file = "pass_b.csv"', 'file = "./pass_a.csv"')),
        ["dataset.toml: line 10", "[[passage]] #2", "repeats [[passage]] #1"],
    ),
    "duplicate_csv_header": (
        dict(a=_csv().replace("time_s,body_az,bridge_uz", "time_s,body_az,body_az", 1)),
        ["pass_a.csv:1:16:", "'body_az' appears twice"],
    ),
    "ragged_row": (
        dict(a=_csv_edit(8, 2, "0.0,5")),
        ["pass_a.csv:10:29:", "4 fields where the header has 3", "not a valid CSV table"],
    ),
    "blank_line": (
        dict(a=_csv().replace("\n0.1,", "\n\n0.1,", 1)),
        ["pass_a.csv:12:1:", "line 12 is empty"],
    ),
    "channel_named_time": (
        dict(toml=_edit_toml('name = "bridge_uz"', 'name = "time_s"')),
        ["dataset.toml: line 19", "'time_s' is the time column"],
    ),
    "model_not_string": (
        dict(toml=_edit_toml('model = "bridge_span1_midspan_displacement_m"', "model = 3")),
        ["dataset.toml: line 20", "[[channel]] #2 model = 3", "non-empty string"],
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_dataset_names_file_and_place(tmp_path, case):
    kwargs, words = BAD[case]
    root = make(tmp_path, **{k: v for k, v in kwargs.items() if v is not None})
    with pytest.raises(DatasetError) as err:
        load_dataset(root)
    msg = str(err.value)
    for w in words:
        assert w in msg, f"{w!r} not in {msg!r}"


def test_missing_folder_and_missing_dataset_toml(tmp_path):
    with pytest.raises(DatasetError, match="nowhere: dataset folder does not exist"):
        load_dataset(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DatasetError, match=r"empty/dataset.toml: file does not exist"):
        load_dataset(tmp_path / "empty")


def test_check_against_model_unknown_column_and_short_passage(tmp_path):
    ds = load_dataset(make(tmp_path))
    cols = {"vehicle_body_z_acceleration_mps2", "bridge_span1_midspan_displacement_mm"}
    with pytest.raises(DatasetError) as err:
        check_against_model(ds, cols, {"pass_a.csv": 0.39, "pass_b.csv": 0.245})
    for w in (
        "dataset.toml: line 20",
        "[[channel]] #2 ('bridge_uz')",
        "model = 'bridge_span1_midspan_displacement_m' is not a column",
        "did you mean 'bridge_span1_midspan_displacement_mm'",
    ):
        assert w in str(err.value)
    cols = {"vehicle_body_z_acceleration_mps2", "bridge_span1_midspan_displacement_m"}
    # pass_a: 40 samples at 100 Hz end at 0.39 s; a 0.39 s run is covered, a 0.5 s run is not
    check_against_model(ds, cols, {"pass_a.csv": 0.39, "pass_b.csv": 0.245})
    with pytest.raises(DatasetError) as err:
        check_against_model(ds, cols, {"pass_a.csv": 0.5, "pass_b.csv": 0.245})
    for w in ("pass_a.csv", "ends at t = 0.39 s (line 41)", "until t = 0.5 s", "shorter"):
        assert w in str(err.value)
    with pytest.raises(DatasetError, match="pass_a.csv: line 2: the record starts at t = 0 s"):
        check_against_model(ds, cols, {"pass_a.csv": 0.3, "pass_b.csv": 0.1}, run_start_s=-0.5)
    with pytest.raises(ValueError, match="no entry for passage 'pass_b.csv'"):
        check_against_model(ds, cols, {"pass_a.csv": 0.3})
