"""``vbi study run | status | plot`` (issue 12 part 3), and a study killed by SIGKILL.

The figures' numbers are checked through the table they are drawn from; here the commands'
exit codes, their one-line errors (no traceback), the files they write, and that a study
killed in the middle of a case and restarted keeps every finished case file untouched (the
same inode and bytes: not computed again) and ends with the uninterrupted table.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from studies.sweep_plot import label
from studies.sweep_store import cases_dir
from vbi.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_run_status_plot(tmp_path, write_study, capsys):
    path = write_study(tmp_path)
    out = tmp_path / "out"
    assert main(["study", "run", str(path), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "4/4 cases (4 done, 0 failed, 0 reused)" in captured.err
    assert "results.parquet" in captured.out
    assert len(pd.read_parquet(out / "results.parquet")) == 4
    assert main(["study", "status", str(out)]) == 0
    assert "4 done, 0 failed, 0 pending" in capsys.readouterr().out
    assert main(["study", "plot", str(out), "--normalized"]) == 0
    pngs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert pngs == [
        "bridge_midspan_max_abs_acceleration_mps2.png",
        "bridge_midspan_min_displacement_m.png",
        "normalized.png",
    ]
    # a rerun reuses every case
    assert main(["study", "run", str(path), "--out", str(out)]) == 0
    assert "(0 done, 0 failed, 4 reused)" in capsys.readouterr().err


def test_failed_cases_exit_1_and_are_listed(tmp_path, write_study, capsys):
    path = write_study(tmp_path, '"vehicle.start_m" = [0.0, 30.0]')
    out = tmp_path / "out"
    assert main(["study", "run", str(path), "--out", str(out), "--quiet"]) == 1
    assert "1 of 2 cases failed" in capsys.readouterr().err
    assert main(["study", "status", str(out)]) == 0
    text = capsys.readouterr().out
    assert "1 done, 1 failed, 0 pending" in text
    assert "case 1 (vehicle.start_m = 30): ScenarioError: vehicle.start_m = 30 m" in text


@pytest.mark.parametrize(
    ("argv", "code", "message"),
    [
        (["study", "run", "missing.toml"], 2, "study file 'missing.toml': does not exist"),
        (["study", "status", "no_such_dir"], 1, "is not a study folder"),
        (["study", "run", "STUDY", "--workers", "0"], 2, "--workers 0: must be an integer >= 1"),
        (["study", "run", "STUDY", "--out", "HERE"], 2, "holds other files and is not a study"),
    ],
)
def test_bad_input_is_one_line(tmp_path, write_study, capsys, argv, code, message):
    subs = {"STUDY": str(write_study(tmp_path)), "HERE": str(tmp_path)}  # tmp_path: a file in it
    argv = [subs.get(a, a) for a in argv]
    assert main(argv) == code
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_axis_labels_carry_units():
    assert label("vehicle.speed_kmh") == "vehicle speed [km/h]"
    assert label("bridge_midspan_min_displacement_m") == "bridge midspan min displacement [m]"
    assert label("bridge.damping_ratio") == "bridge damping ratio [-]"
    assert (
        label("bridge_midspan_max_abs_acceleration_lowpass_20Hz_mps2")
        == "bridge midspan max abs acceleration (low-pass 20 Hz) [m/s²]"
    )
    assert label("vehicle.parameters.stiffness_N_per_m") == "vehicle parameters stiffness [N/m]"


def _files(folder: Path) -> dict[str, tuple[int, bytes]]:
    return {p.name: (p.stat().st_ino, p.read_bytes()) for p in folder.glob("*.json")}


@pytest.mark.slow  # two starts of the command (Drake imported twice): about 20 s
@pytest.mark.parametrize("workers", ["1", "2"])
def test_sigkill_in_the_middle_and_restart(tmp_path, write_study, workers):
    # six cases of 1 s simulated (about 0.4 s of wall time each), run by the real command
    path = write_study(tmp_path, '"vehicle.speed_kmh" = [20.0, 25.0, 30.0, 35.0, 40.0, 45.0]',
                       duration=1.0)  # fmt: skip
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "vbi.cli", "study", "run", str(path), "--out", str(out), "--quiet"]
    cmd += ["--workers", workers]  # 2: the pool's workers die with the killed command
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.monotonic() + 60
    while len(list(cases_dir(out).glob("*.json"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # the command and its workers: no clean-up of any kind
    proc.wait()
    finished = _files(cases_dir(out))
    assert 2 <= len(finished) < 6, "the kill came too late to test a resume"
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    after = _files(cases_dir(out))
    assert len(after) == 6
    for name, stamp in finished.items():
        assert after[name] == stamp  # the same file: not computed again
    table = pd.read_parquet(out / "results.parquet")
    assert (table.status == "done").all() and len(table) == 6
    # the uninterrupted run gives the same numbers
    fresh = tmp_path / "fresh"
    assert main(["study", "run", str(path), "--out", str(fresh), "--quiet"]) == 0
    ref = pd.read_parquet(fresh / "results.parquet")
    cols = [c for c in ref.columns if c != "wall_time_s"]
    pd.testing.assert_frame_equal(table[cols], ref[cols])
