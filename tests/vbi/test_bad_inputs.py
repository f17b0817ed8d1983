"""A corpus of bad inputs (issue 10): TOML, scenario keys, combinations, profile files, modal
tables, ``--set``, ``--out``, datasets and study files. Each one exits non-zero with one line on
standard error that names the offending key or file, produced before any simulation step: the
Simulator's ``AdvanceTo``, ``simulate``, ``run`` and the Diagram build fail the test if called.

The combinations are refused by the rules of :mod:`vbi.validation`; where a message states a
limit computed from them, the comment gives the arithmetic. The cases of ``test_cli.py`` and
``test_scenario.py`` are not repeated here.
"""

from __future__ import annotations

import io
import json
import math
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

import studies.convergence
import vbi.diagram
import vbi.simulate
from vbi.cli import main

ROOT = Path(__file__).resolve().parents[2]


# --- scenario texts ---------------------------------------------------------------------------


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, int | float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


#: a sprung mass (the VBI-2D vehicle) on a simply supported 25 m span at 90 km/h: 25 m/s
SPRUNG = {
    "name": "bad",
    "simulation": {"integrator": "radau3", "time_step_s": 1e-3, "output_rate_hz": 1000.0},
    "bridge": {"spans_m": [25.0], "n_modes": 10},
    "vehicle": {
        "kind": "sprung_mass",
        "speed_kmh": 90.0,
        "start_m": 0.0,
        "parameters": {"mass_kg": 5750.0, "stiffness_N_per_m": 1.595e6},
    },
}


def toml(changes: dict | None = None, base: dict = SPRUNG) -> str:
    """A scenario text: ``base`` with ``changes`` (dotted keys ``table.key``; ``None`` removes)."""
    data = json.loads(json.dumps(base))
    for key, v in (changes or {}).items():
        node = data
        *path, last = key.split(".")
        for p in path:
            node = node.setdefault(p, {})
        if v is None:
            node.pop(last, None)
        else:
            node[last] = v
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for table, body in data.items():
        if isinstance(body, dict):
            lines.append(f"[{table}]")
            lines += [f"{k} = {_toml_value(v)}" for k, v in body.items()]
    return "\n".join(lines) + "\n"


def profile(start: float = -5.0, end: float = 30.0, step: float = 0.5) -> str:
    """A flat measured profile CSV over ``[start, end]`` [m]."""
    s = np.arange(start, end + step / 2, step)
    return "distance_m,elevation_m\n" + "".join(f"{x:g},0\n" for x in s)


def measured(**changes) -> str:
    return toml({"irregularity.kind": "measured", "irregularity.file": "p.csv", **changes})


def npz(**arrays) -> bytes:
    """A modal table file: a 25 m beam's first modes sampled on 51 stations, with ``arrays``
    replacing (or, for ``None``, removing) entries."""
    s = np.linspace(0.0, 25.0, 51)
    n = np.arange(1, 4)
    table = {
        "frequencies_hz": 4.09 * n**2,
        "modal_masses_kg": np.full(3, 18358.0 * 25 / 2),
        "s_m": s,
        "vertical": np.sin(np.outer(s, n) * np.pi / 25.0),
    }
    table.update(arrays)
    buf = io.BytesIO()
    np.savez(buf, **{k: v for k, v in table.items() if v is not None})
    return buf.getvalue()


TABLE = toml({"bridge": {"kind": "modal_table", "table": "t.npz", "n_modes": 3}})


# --- the cases --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """``argv`` (``{d}``: the test's folder), the files to write there, the expected message
    fragment; ``tool`` is ``vbi`` or the convergence study."""

    argv: tuple[str, ...]
    message: str
    files: dict = field(default_factory=dict)
    tool: str = "vbi"


def _one_passage_dataset(channel_extra: str = "") -> dict:
    """A loop dataset of one quiet passage on the default scenario (``channel_extra``: more
    lines of its ``[[channel]]``)."""
    return {
        "ds/dataset.toml": '[dataset]\nname = "bad"\nscenario = "scenario.toml"\n'
        '[[channel]]\nname = "uz"\nmodel = "bridge_span1_midspan_displacement_m"\n'
        + channel_extra
        + '[[passage]]\nfile = "p0.csv"\n',
        "ds/scenario.toml": toml(),
        "ds/p0.csv": "time_s,uz\n" + "".join(f"{k / 100},0\n" for k in range(20)),
    }


def run_case(*, scenario: str, message: str, extra=(), files=None, command="run") -> Case:
    return Case((command, "{d}/s.toml", *extra), message, {"s.toml": scenario, **(files or {})})


CASES: dict[str, Case] = {
    # --- TOML and the file itself --------------------------------------------------------
    "toml_duplicate_key": run_case(
        scenario="[vehicle]\nspeed_kmh = 60.0\nspeed_kmh = 70.0\n", message="s.toml: not valid TOML"
    ),
    "toml_unterminated_string": run_case(
        scenario='name = "half\n', message="s.toml: not valid TOML"
    ),
    "toml_binary_file": run_case(
        scenario=b"\x89PNG\r\n\x1a\n\x00\x00", message="s.toml:1:1: byte 0x89 is not UTF-8"
    ),
    "toml_latin1_value": run_case(
        scenario=b'[vehicle]\nkind = "sprung_mass"\n\nspeed_kmh = 90.0\nname = "Fr\xe9chet"\n',
        message="s.toml:5:11: byte 0xe9 is not UTF-8",
        command="validate",
    ),
    "toml_unknown_top_table": run_case(
        scenario="[vehicel]\nkind = 'sprung_mass'\n", message="vehicel: unknown top-level key"
    ),
    "toml_table_as_value": run_case(
        scenario="vehicle = 3\n", message="vehicle = 3: must be a table"
    ),
    "toml_name_not_string": run_case(scenario="name = 5\n", message="name = 5: must be a string"),
    "toml_validate_folder": Case(
        ("validate", "{d}/folder"), "folder' is a folder", {"folder/": ""}
    ),
    # --- single keys ---------------------------------------------------------------------
    "key_speed_text": run_case(
        scenario=toml({"vehicle.speed_kmh": "fast"}), message="vehicle.speed_kmh = 'fast'"
    ),
    "key_step_nan": run_case(
        scenario=toml({"simulation.time_step_s": math.nan}),
        message="simulation.time_step_s = nan: must be finite",
    ),
    "key_duration_inf": run_case(
        scenario=toml({"simulation.duration_s": math.inf}),
        message="simulation.duration_s = inf: must be finite",
    ),
    "key_bridge_kind": run_case(
        scenario=toml({"bridge.kind": "cable_stayed"}),
        message="bridge.kind = 'cable_stayed' is not allowed",
    ),
    "key_spans_empty": run_case(
        scenario=toml({"bridge.spans_m": []}), message="bridge.spans_m = []: must have at least one"
    ),
    "key_damping_ratio": run_case(
        scenario=toml({"bridge.damping_ratio": 1.5}), message="bridge.damping_ratio = 1.5 is out"
    ),
    "key_rayleigh_one_frequency": run_case(
        scenario=toml({"bridge.rayleigh_frequencies_hz": [2.0]}),
        message="bridge.rayleigh_frequencies_hz and bridge.rayleigh_damping_ratios must both",
    ),
    "key_library_name": run_case(
        scenario=toml({"bridge.kind": "library", "bridge.name": "golden_gate"}),
        message="bridge.name = 'golden_gate' is not a library bridge",
    ),
    "key_table_required": run_case(
        scenario=toml({"bridge.kind": "modal_table"}), message="bridge.table is required"
    ),
    "key_contact_law": run_case(
        scenario=toml({"contact.law": "magnetic"}), message="contact.law = 'magnetic' is not"
    ),
    "key_seed_negative": run_case(
        scenario=toml({"irregularity.kind": "psd", "irregularity.seed": -1}),
        message="irregularity.seed = -1 is out of range",
    ),
    "key_sensor_negative": run_case(
        scenario=toml({"bridge.sensors_m": {"left": -1.0}}),
        message="bridge.sensors_m.left = -1.0 is out of range",
    ),
    "key_parameter_typo": run_case(
        scenario=toml({"vehicle.parameters": {"mas_kg": 5750.0}}),
        message="vehicle.parameters.mas_kg: unknown key",
    ),
    "key_moving_force_parameters": run_case(
        scenario=toml({"vehicle.kind": "moving_force", "vehicle.loads_N": [1e5]}),
        message="vehicle.parameters do not apply to vehicle.kind = 'moving_force'",
    ),
    "key_moving_force_no_loads": run_case(
        scenario=toml({"vehicle.kind": "moving_force", "vehicle.parameters": None}),
        message="vehicle.loads_N is required",
    ),
    "key_moving_force_offsets": run_case(
        scenario=toml(
            {
                "vehicle.kind": "moving_force",
                "vehicle.parameters": None,
                "vehicle.loads_N": [1e5, 1e5],
                "vehicle.offsets_m": [0.0, 5.0, 10.0],
            }
        ),
        message="vehicle.offsets_m has 3 entries but vehicle.loads_N has 2",
    ),
    "key_measured_no_file": run_case(
        scenario=toml({"irregularity.kind": "measured"}), message="irregularity.file is required"
    ),
    "key_lateral_psd_measured": run_case(
        scenario=measured(**{"irregularity.lateral_psd": "german_low_interference_alignment"}),
        message="irregularity.lateral_psd = 'german_low_interference_alignment' applies to",
        files={"p.csv": profile()},
    ),
    "key_wavelengths_reversed": run_case(
        scenario=toml(
            {
                "irregularity.kind": "psd",
                "irregularity.wavelength_min_m": 20.0,
                "irregularity.wavelength_max_m": 10.0,
            }
        ),
        message="irregularity.wavelength_min_m = 20.0 must be smaller than",
    ),
    # keys of a kind the chosen vehicle does not read (vbi.scenario._check_kind_keys)
    "kind_tyre_model_on_2d": run_case(
        scenario=toml({"contact.tyre_model": "fiala"}),
        message="contact.tyre_model = 'fiala' does not apply to vehicle.kind = 'sprung_mass'",
    ),
    "kind_track_on_2d": run_case(
        scenario=toml({"track.segments": [{"type": "straight", "length_m": 100.0}]}),
        message="track.segments = [{'type': 'straight', 'length_m': 100.0}] does not apply to "
        "vehicle.kind = 'sprung_mass'",
    ),
    "kind_irregularity_on_moving_force": run_case(
        scenario=toml(
            {
                "vehicle.kind": "moving_force",
                "vehicle.parameters": None,
                "vehicle.loads_N": [1e5],
                "irregularity.kind": "psd",
            }
        ),
        message="the [irregularity] table does not apply to vehicle.kind = 'moving_force'",
    ),
    "kind_wheel_flat_unknown_wheel": run_case(
        scenario=toml(
            {"contact.wheel_flats": [{"wheel": "axle9", "depth_m": 1e-3, "length_m": 0.05}]}
        ),
        message="contact.wheel_flats[0].wheel = 'axle9' is not a contact of this vehicle",
    ),
    # --- matrix vehicles and contact laws -------------------------------------------------
    "linear_parameters_missing": run_case(
        scenario=toml({"vehicle.kind": "linear", "vehicle.parameters": {}}),
        message="vehicle.parameters.mass is required",
    ),
    # --- combinations (vbi.validation) ----------------------------------------------------
    "combo_step_longer_than_duration": run_case(
        # 0.2 s / 10 steps: time_step_s <= 0.02 s
        scenario=toml(
            {
                "simulation.time_step_s": 0.5,
                "simulation.duration_s": 0.2,
                "simulation.output_rate_hz": 1.0,
            }
        ),
        message="simulation.time_step_s = 0.5 s is too long for the run's 0.2 s "
        "(simulation.duration_s): 1 step(s), at least 10 are needed, so time_step_s <= 0.02 s",
    ),
    "combo_few_steps_default_duration": run_case(
        # default duration: the 25 m span at 25 m/s, 1 s; 10 steps: time_step_s <= 0.1 s
        scenario=toml({"simulation.time_step_s": 0.25, "simulation.output_rate_hz": 4.0}),
        message="simulation.time_step_s = 0.25 s is too long for the run's 1 s (the default "
        "duration: until the last contact leaves the bridge): 4 step(s), at least 10 are "
        "needed, so time_step_s <= 0.1 s",
    ),
    "combo_one_sample": run_case(
        # 1 Hz over the 1 s run: samples at 0 and 1 s; 10 samples need (10 - 1) / 1 s = 9 Hz
        scenario=toml({"simulation.output_rate_hz": 1.0}),
        message="simulation.output_rate_hz = 1 Hz logs 2 sample(s) over the run's 1 s (the "
        "default duration: until the last contact leaves the bridge): at least 10 are needed, "
        "so output_rate_hz >= 9 Hz",
    ),
    "combo_rate_above_step": run_case(
        scenario=toml({"simulation.output_rate_hz": 5000.0}),
        message="simulation.output_rate_hz = 5000 is faster than the fixed step",
    ),
    "combo_crosses_bridge_in_one_step": run_case(
        # 3600 km/h = 1000 m/s for 0.05 s: 50 m, the whole 25 m bridge; 10 steps per span:
        # time_step_s <= 25 / (10 x 1000) = 0.0025 s
        scenario=toml(
            {
                "vehicle.speed_kmh": 3600.0,
                "simulation.time_step_s": 0.05,
                "simulation.duration_s": 1.0,
                "simulation.output_rate_hz": 20.0,
            }
        ),
        message="crosses the whole bridge (25 m) in one step; at least 10 steps per span are "
        "needed, so time_step_s <= 0.0025 s",
    ),
    "combo_short_span": run_case(
        # 90 km/h = 25 m/s for 0.01 s: 0.25 m per step, the 2 m span in 8 steps; 10 steps:
        # time_step_s <= 2 / (10 x 25) = 0.008 s
        scenario=toml(
            {
                "bridge.spans_m": [25.0, 2.0],
                "simulation.time_step_s": 0.01,
                "simulation.output_rate_hz": 100.0,
            }
        ),
        message="crosses the shortest span (2 m, bridge.spans_m) in 8 step(s); at least 10 "
        "steps per span are needed, so time_step_s <= 0.008 s",
    ),
    "combo_axle_spacing": run_case(
        # axles 0.5 m apart at 25 m/s: V / d = 50 Hz; two steps per period: dt <= 0.01 s
        scenario=toml(
            {
                "vehicle.kind": "moving_force",
                "vehicle.parameters": None,
                "vehicle.loads_N": [1e5, 1e5],
                "vehicle.offsets_m": [0.0, 0.5],
                "simulation.time_step_s": 0.02,
                "simulation.output_rate_hz": 50.0,
            }
        ),
        message="more than half the shortest contact spacing 0.5 m (vehicle.offsets_m): the "
        "axle-passing frequency V / d = 50 Hz needs two steps per period, so time_step_s <= "
        "0.01 s",
    ),
    "combo_bogie_wheelbase": run_case(
        # bogie axles 2 x 0.05 m apart at 25 m/s: dt <= 0.1 / (2 x 25) = 0.002 s
        scenario=toml(
            {
                "vehicle.kind": "bogie_4dof",
                "vehicle.parameters": {"half_wheelbase_m": 0.05},
                "simulation.time_step_s": 0.005,
                "simulation.output_rate_hz": 200.0,
            }
        ),
        message="more than half the shortest contact spacing 0.1 m (the contact offsets of the "
        "vehicle)",
    ),
    "combo_start_past_the_end": run_case(
        scenario=toml({"vehicle.start_m": 1000.0}),
        message="vehicle.start_m = 1000 m puts the whole vehicle",
    ),
    "combo_start_past_the_end_explicit": run_case(
        scenario=toml({"vehicle.start_m": 30.0, "simulation.duration_s": 1.0}),
        message="vehicle.start_m = 30 m puts the whole vehicle (its last contact 0 m behind "
        "start_m) past the bridge end at 25 m at t = 0",
    ),
    "combo_default_duration_too_long": run_case(
        # (25 m + 1e5 m) / 25 m/s = 4001 s > 3600 s
        scenario=toml({"vehicle.start_m": -1e5}),
        message="vehicle.start_m = -100000 m at vehicle.speed_kmh = 90 gives a default "
        "duration (until the last contact leaves the bridge) of 4001 s, more than the limit of "
        "3600 s",
    ),
    "combo_too_many_steps": run_case(
        # 2000 s / 1e-5 s = 2e8 steps > 1e8
        scenario=toml(
            {
                "simulation.time_step_s": 1e-5,
                "simulation.duration_s": 2000.0,
                "vehicle.start_m": -1e4,
            }
        ),
        message="simulation.time_step_s = 1e-05 s makes 2e+08 steps",
    ),
    "combo_sensor_off_the_bridge": run_case(
        scenario=toml({"bridge.sensors_m": {"far": 1000.0}}),
        message="bridge.sensors_m.far = 1000 m is off the bridge: allowed 0 to 25 m",
    ),
    "combo_sensor_off_a_library_line": run_case(
        # seed003_single_25: one 25 m span and a 0.1 m joint gap: 25.1 m of line
        scenario=toml(
            {
                "bridge.kind": "library",
                "bridge.name": "seed003_single_25",
                "bridge.sensors_m": {"beyond": 26.0},
            }
        ),
        message="bridge.sensors_m.beyond = 26 m is off the bridge: allowed 0 to 25.1 m",
    ),
    "combo_loose_accuracy": run_case(
        scenario=toml({"simulation.fixed_step": False, "simulation.accuracy": 0.99}),
        message="simulation.accuracy = 0.99 is too loose for an error-controlled run",
    ),
    "combo_hertz_without_constant": run_case(
        scenario=toml({"contact.law": "hertz"}),
        message="contact.hertz_G_m_per_N23 is required for contact.law = 'hertz'",
    ),
    # --- sizes ----------------------------------------------------------------------------
    "size_a_million_modes": run_case(
        # mode n of a simply supported span: f_n = n^2 f_1, f_1 = 4.09 Hz (Fryba 1999 eq 1.13)
        scenario=toml({"bridge.n_modes": 10**6}),
        message="bridge.n_modes = 1000000 is above the limit of 100000 modes (the highest is "
        "near 4.09e+12 Hz)",
        command="validate",
    ),
    "size_implicit_jacobian": run_case(
        # 2 x 1 + 2 x 20000 = 40002 states: 40002^2 x 8 bytes = 11.9 GiB
        scenario=toml({"bridge.n_modes": 20000}),
        message="the dense Jacobian of simulation.integrator = 'radau3' (40002 states squared x "
        "8 bytes) 11.9 GiB",
    ),
    "size_log": run_case(
        # 1e8 Hz over 1 s: 1e8 + 1 samples x 12 columns x 8 bytes = 8.94 GiB
        scenario=toml({"simulation.fixed_step": False, "simulation.output_rate_hz": 1e8}),
        message="the logged table would take 8.94 GiB (1e+08 samples x 12 columns x 8 bytes)",
    ),
    "size_profile": run_case(
        # the profile of the run, -1 to 26 m at 1e-7 m: 2.7e8 samples x 32 bytes = 8.05 GiB
        scenario=toml({"irregularity.kind": "psd", "irregularity.spacing_m": 1e-7}),
        message="the irregularity at irregularity.spacing_m = 1e-07 m (2.7e+08 samples) 8.05 GiB",
    ),
    # --- PSD profiles ---------------------------------------------------------------------
    "psd_nyquist": run_case(
        scenario=toml(
            {
                "irregularity.kind": "psd",
                "irregularity.wavelength_min_m": 0.05,
                "irregularity.spacing_m": 0.05,
            }
        ),
        message="irregularity.wavelength_min_m = 0.05 m is shorter than twice "
        "irregularity.spacing_m = 0.05 m (Nyquist",
    ),
    "psd_band_longer_than_the_run": run_case(
        # the run's profile: -1 to 26 m, 27 m; it holds wavelengths up to 13.5 m
        scenario=toml(
            {
                "irregularity.kind": "psd",
                "irregularity.wavelength_min_m": 20.0,
                "irregularity.wavelength_max_m": 80.0,
            }
        ),
        message="irregularity.wavelength_min_m = 20 m is not below the longest wavelength the "
        "run's profile of 27 m holds (13.5 m",
    ),
    # --- measured profile files (the run needs -1 to 26 m: 1 m behind the sprung mass at
    # t = 0, 25 m travelled in the default 1 s, 1 m ahead) -------------------------------
    "profile_missing": run_case(scenario=measured(), message="irregularity.file = 'p.csv': file"),
    "profile_folder": run_case(
        scenario=measured(), files={"p.csv/": ""}, message="p.csv is a folder, not a profile"
    ),
    "profile_not_utf8": run_case(
        scenario=measured(),
        files={"p.csv": b"distance_m,elevation_m\n0,0\n1,\xb5m\n"},
        message="irregularity.file = 'p.csv': {d}/p.csv:3:3: byte 0xb5 is not UTF-8",
    ),
    "profile_empty": run_case(
        scenario=measured(),
        files={"p.csv": ""},
        message="p.csv: the file is empty; expected a header line",
    ),
    "profile_columns": run_case(
        scenario=measured(),
        files={"p.csv": "s,z\n0,0\n30,0\n"},
        message="p.csv:1: no column 'distance_m' (a profile CSV has the columns distance_m, "
        "elevation_m); the file has the columns s, z",
    ),
    "profile_nan": run_case(
        scenario=measured(),
        files={"p.csv": "distance_m,elevation_m\n-5,0\n10,nan\n30,0\n"},
        message="p.csv:3:4: elevation_m = 'nan' is not a finite number",
    ),
    "profile_text": run_case(
        scenario=measured(),
        files={"p.csv": "distance_m,elevation_m\n-5,0\n10,0\nabc,0\n30,0\n"},
        message="p.csv:4:1: distance_m = 'abc' is not a finite number",
    ),
    "profile_empty_cell": run_case(
        scenario=measured(),
        files={"p.csv": "distance_m,elevation_m\n-5,0\n10,\n30,0\n"},
        message="p.csv:3:4: elevation_m = '' is not a finite number (an empty cell",
    ),
    "profile_unsorted": run_case(
        scenario=measured(),
        files={"p.csv": "distance_m,elevation_m\n-5,0\n20,0\n10,0\n30,0\n"},
        message="p.csv:4:1: distance_m = 10 after 20 on line 3: the distance must strictly",
    ),
    "profile_repeated_distance": run_case(
        scenario=measured(),
        files={"p.csv": "distance_m,elevation_m\n-5,0\n10,0\n10,1e-3\n30,0\n"},
        message="p.csv:4:1: distance_m = 10 after 10 on line 3",
    ),
    "profile_one_row": run_case(
        scenario=measured(),
        files={"p.csv": "distance_m,elevation_m\n0,0\n"},
        message="p.csv: 1 data row(s); a profile needs 2 or more",
    ),
    "profile_ragged": run_case(
        scenario=measured(),
        files={"p.csv": "distance_m,elevation_m\n-5,0\n10,0,7\n30,0\n"},
        message="p.csv:3:6: 3 fields where the header has 2: not a valid CSV table",
    ),
    "profile_too_short": run_case(
        scenario=measured(),
        files={"p.csv": profile(0.0, 10.0)},
        message="irregularity.file = 'p.csv': {d}/p.csv covers 0 to 10 m, but the run needs -1 "
        "to 26 m",
    ),
    "profile_starts_late": run_case(
        scenario=measured(),
        files={"p.csv": profile(5.0, 40.0)},
        message="covers 5 to 40 m, but the run needs -1 to 26 m",
    ),
    "profile_right_missing": run_case(
        scenario=measured(**{"irregularity.file_right": "right.csv"}),
        files={"p.csv": profile()},
        message="irregularity.file_right = 'right.csv': file",
    ),
    "profile_right_short": run_case(
        scenario=measured(**{"irregularity.file_right": "right.csv"}),
        files={"p.csv": profile(), "right.csv": profile(-5.0, 20.0)},
        message="irregularity.file_right = 'right.csv': {d}/right.csv covers -5 to 20 m, but the "
        "run needs -1 to 26 m",
    ),
    # --- modal tables ---------------------------------------------------------------------
    "table_missing": run_case(scenario=TABLE, message="bridge.table = 't.npz': file"),
    "table_text": run_case(
        scenario=TABLE,
        files={"t.npz": "frequencies_hz = 4.09\n"},
        message="t.npz is not a modal table (.npz): not a zip archive",
    ),
    "table_lacks_arrays": run_case(
        scenario=TABLE,
        files={"t.npz": npz(s_m=None, vertical=None)},
        message="t.npz lacks the array(s) s_m, vertical",
    ),
    "table_negative_frequency": run_case(
        scenario=TABLE,
        files={"t.npz": npz(frequencies_hz=np.array([4.09, -16.4, 36.8]))},
        message="t.npz: frequencies_hz must hold finite values > 0",
    ),
    "table_unsorted_stations": run_case(
        scenario=TABLE,
        files={"t.npz": npz(s_m=np.linspace(25.0, 0.0, 51))},
        message="t.npz: s_m must be 2 or more finite, strictly increasing stations",
    ),
    "table_shape": run_case(
        scenario=TABLE,
        files={"t.npz": npz(vertical=np.zeros((50, 3)))},
        message="t.npz: vertical must be finite with shape (len(s_m), modes) = (51, 3); got "
        "(50, 3)",
    ),
    # --- --set ----------------------------------------------------------------------------
    "set_step_zero": Case(
        ("run", "sprung_mass", "--set", "simulation.time_step_s=0"),
        "simulation.time_step_s = 0 is out of range: allowed > 0",
    ),
    "set_spans_not_list": Case(
        ("run", "sprung_mass", "--set", "bridge.spans_m=25"), "bridge.spans_m = 25: must be a list"
    ),
    "set_kind_unknown": Case(
        ("run", "sprung_mass", "--set", "vehicle.kind=tram"), "vehicle.kind = 'tram' is not"
    ),
    "set_parameters_not_table": Case(
        ("run", "sprung_mass", "--set", "vehicle.parameters=5"),
        "vehicle.parameters = 5: must be a table",
    ),
    "set_negative_duration": Case(
        ("run", "sprung_mass", "--set", "simulation.duration_s=-1"),
        "simulation.duration_s = -1 is out of range",
    ),
    "set_sensor_off_the_bridge": Case(
        ("run", "moving_force", "--set", "bridge.sensors_m.far=100"),
        "bridge.sensors_m.far = 100 m is off the bridge: allowed 0 to 25 m",
    ),
    "set_tyre_model_on_2d": Case(
        ("run", "sprung_mass", "--set", "contact.tyre_model=fiala"),
        "contact.tyre_model = 'fiala' does not apply to vehicle.kind = 'sprung_mass'",
    ),
    "set_measured_without_file": Case(
        ("run", "sprung_mass", "--set", "irregularity.kind=measured"),
        "irregularity.file is required",
    ),
    "set_start_far_back": Case(
        # (25 + 1e6) m / 25 m/s = 40001 s of simulated time
        ("validate", "{d}/s.toml"),
        "default duration (until the last contact leaves the bridge) of 4e+04 s",
        {"s.toml": toml({"vehicle.start_m": -1e6})},
    ),
    # --- --out and other options ----------------------------------------------------------
    "out_is_a_file": Case(
        ("run", "moving_force", "--out", "{d}/taken"),
        "taken' is an existing file, not a folder",
        {"taken": "a file"},
    ),
    "progress_every_negative": Case(
        ("run", "moving_force", "--progress-every", "-1"),
        "--progress-every -1.0: must be >= 0 seconds",
    ),
    # --- the measured-data loop: every passage checked before the first simulation --------
    "loop_passage_past_the_bridge": Case(
        ("loop", "{d}/ds"),
        "passage p1.csv: vehicle.start_m = 1000 m puts the whole vehicle",
        {
            "ds/dataset.toml": '[dataset]\nname = "bad"\nscenario = "scenario.toml"\n'
            '[[channel]]\nname = "uz"\nmodel = "bridge_span1_midspan_displacement_m"\n'
            '[[passage]]\nfile = "p0.csv"\n'
            '[[passage]]\nfile = "p1.csv"\nset = { vehicle = { start_m = 1000.0 } }\n',
            "ds/scenario.toml": toml(),
            "ds/p0.csv": "time_s,uz\n" + "".join(f"{k / 100},0\n" for k in range(20)),
            "ds/p1.csv": "time_s,uz\n" + "".join(f"{k / 100},0\n" for k in range(20)),
        },
    ),
    "loop_set_unknown_key": Case(
        ("loop", "{d}/ds", "--set", "bridge.n_mode=18"),
        "--set bridge.n_mode: unknown key bridge.n_mode",
        _one_passage_dataset(),
    ),
    "loop_time_shift_longer_than_the_record": Case(
        ("loop", "{d}/ds", "--time-shift-max", "5"),
        "time_shift_max_s = 5.0 s is not shorter than the record p0.csv",
        _one_passage_dataset(),
    ),
    "loop_gain_tolerance_not_below_one": Case(
        ("loop", "{d}/ds"),
        "gain_tolerance = 1.5: must be a number > 0 and < 1",
        _one_passage_dataset("gain_tolerance = 1.5\n"),
    ),
    "loop_max_effects_negative": Case(
        ("loop", "{d}/ds", "--max-effects", "-1"),
        "max_effects (--max-effects) = -1: allowed an integer >= 0",
        _one_passage_dataset(),
    ),
    "loop_workers_zero": Case(
        ("loop", "{d}/ds", "--workers", "0"),
        "workers (--workers) = 0: allowed an integer >= 1",
        _one_passage_dataset(),
    ),
    # --- the convergence study (python -m studies.convergence) ----------------------------
    "study_missing_scenario": Case(("modes", "{d}/nope.toml"), "scenario file", tool="study"),
    "study_values_not_numbers": Case(
        ("modes", "{d}/s.toml", "--values", "5,ten"),
        "--values '5,ten': expected comma-separated mode counts",
        {"s.toml": toml()},
        tool="study",
    ),
    "study_steps_not_numbers": Case(
        ("steps", "{d}/s.toml", "--values", "2e-3,1 ms"),
        "--values '2e-3,1 ms': expected comma-separated time steps",
        {"s.toml": toml()},
        tool="study",
    ),
    "study_zero_modes": Case(
        ("modes", "{d}/s.toml", "--values", "0,5"),
        "bridge.n_modes = 0 is out of range",
        {"s.toml": toml()},
        tool="study",
    ),
    "study_out_is_a_folder": Case(
        ("modes", "{d}/s.toml", "--values", "5", "--out", "{d}/rows"),
        "rows: is a folder; give the path of a CSV file",
        {"s.toml": toml(), "rows/": ""},
        tool="study",
    ),
    "study_out_not_a_study_csv": Case(
        ("modes", "{d}/s.toml", "--values", "5", "--out", "{d}/rows.csv"),
        "rows.csv: not a study CSV of this version",
        {"s.toml": toml(), "rows.csv": "a,b\n1,2\n"},
        tool="study",
    ),
    "study_negative_duration": Case(
        ("modes", "{d}/s.toml", "--values", "5", "--duration", "-1"),
        "simulation.duration_s = -1.0 is out of range",
        {"s.toml": toml()},
        tool="study",
    ),
    "study_duration_too_short": Case(
        # 5 ms at 1 ms: 5 steps, the last case checked before the first one runs
        ("modes", "{d}/s.toml", "--values", "5,10", "--duration", "0.005"),
        "n_modes = 5: simulation.time_step_s = 0.001 s is too long for the run's 0.005 s",
        {"s.toml": toml()},
        tool="study",
    ),
    "study_step_too_long": Case(
        ("steps", "{d}/s.toml", "--values", "1e-3,0.5"),
        "simulation.output_rate_hz = 1000 is faster than the fixed step",
        {"s.toml": toml()},
        tool="study",
    ),
    "study_not_utf8": Case(
        ("modes", "{d}/s.toml"),
        "s.toml:1:7: byte 0xff is not UTF-8",
        {"s.toml": b'name "\xff"\n'},
        tool="study",
    ),
}


def _linear(**changes) -> str:
    params = {
        "mass": [[1000.0, 0.0], [0.0, 200.0]],
        "damping": [[1e3, -1e3], [-1e3, 1e3]],
        "stiffness": [[1e5, -1e5], [-1e5, 1e5]],
        "dof_names": ["body_z", "axle_z"],
        "vertical_dofs": [1.0, 1.0],
        "contact_map": [[0.0, 1.0]],
        "contact_offsets_m": [0.0],
        "contact_names": ["wheel"],
    }
    extra = {k: v for k, v in changes.items() if "." in k}
    params.update({k: v for k, v in changes.items() if "." not in k})
    return toml(
        {
            "vehicle.kind": "linear",
            "vehicle.parameters": params,
            "contact.stiffness_N_per_m": 1e6,
            **extra,
        }
    )


CASES.update(
    {
        "linear_ragged_rows": run_case(
            scenario=_linear(mass=[[1000.0, 0.0], [200.0]]),
            message="vehicle.parameters (linear): ",
        ),
        "linear_mass_shape": run_case(
            scenario=_linear(stiffness=[[1e5]]),
            message="vehicle.stiffness has shape (1, 1), expected (2, 2)",
        ),
        "linear_mass_not_positive": run_case(
            scenario=_linear(mass=[[1000.0, 0.0], [0.0, -200.0]]),
            message="vehicle.mass must be positive definite",
        ),
        "linear_negative_stiffness": run_case(
            # eigenvalues of [[1e5, 2e5], [2e5, 1e5]]: 3e5 and -1e5
            scenario=_linear(stiffness=[[1e5, 2e5], [2e5, 1e5]]),
            message="vehicle.parameters.stiffness: the matrix has the negative eigenvalue -1e+05",
        ),
        "linear_vertical_dofs_length": run_case(
            scenario=_linear(vertical_dofs=[1.0, 1.0, 0.0]),
            message="vehicle.parameters.vertical_dofs has 3 entries; the vehicle has 2 DOFs",
        ),
        "linear_contact_ahead": run_case(
            scenario=_linear(contact_offsets_m=[-2.0]),
            message="vehicle.parameters.contact_offsets_m = [-2.0]: the distances behind",
        ),
        "linear_contact_twice": run_case(
            scenario=_linear(
                contact_map=[[0.0, 1.0], [0.0, 1.0]],
                contact_offsets_m=[0.0, 3.0],
                contact_names=["wheel", "wheel"],
            ),
            message="vehicle.parameters.contact_names: 'wheel' is given twice",
        ),
        "linear_without_contact_stiffness": run_case(
            scenario=_linear(**{"contact.stiffness_N_per_m": None}).replace(
                "[contact]\n", "[contact]\nno_tension = true\n"
            ),
            message="contact.stiffness_N_per_m is required for contact.law = 'linear'",
        ),
    }
)
CASES["linear_polynomial_without_stiffness"] = run_case(
    scenario=_linear(**{"contact.stiffness_N_per_m": None, "contact.law": "polynomial"}),
    message="contact.stiffness_N_per_m is required for contact.law = 'polynomial'",
)
CASES["linear_mass_not_symmetric"] = run_case(
    scenario=_linear(mass=[[1000.0, 10.0], [0.0, 200.0]]),
    message="vehicle.parameters (linear): vehicle.mass must be symmetric",
)


# --- running a case ---------------------------------------------------------------------------


@pytest.fixture
def no_step(monkeypatch):
    """Fail on any simulation step, model build or run: a bad input must come before all."""
    calls: list[str] = []

    def forbidden(name):
        def record(*args, **kwargs):
            calls.append(name)
            raise AssertionError(f"{name} called before the bad input was refused")

        return record

    monkeypatch.setattr(Simulator, "AdvanceTo", forbidden("Simulator.AdvanceTo"))
    monkeypatch.setattr(vbi.simulate, "simulate", forbidden("simulate"))
    monkeypatch.setattr(vbi.simulate, "run", forbidden("run"))
    monkeypatch.setattr(vbi.diagram, "build_coupled_model", forbidden("build_coupled_model"))
    return calls


def _write(folder: Path, files: dict) -> None:
    for name, content in files.items():
        path = folder / name
        if name.endswith("/"):
            path.mkdir(parents=True, exist_ok=True)
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


def _argv(case: Case, folder: Path) -> list[str]:
    argv = [a.replace("{d}", str(folder)) for a in case.argv]
    if case.tool == "vbi" and argv[0] in ("run", "loop") and "--out" not in argv:
        argv += ["--out", str(folder / "out")]
    return argv


def test_the_corpus_holds_sixty_bad_inputs():
    assert len(CASES) >= 60
    assert all(c.message for c in CASES.values())


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_input_is_refused_by_name_before_any_step(name, tmp_path, capfd, no_step):
    # capfd: standard error read at the file descriptor, as a terminal gets it (also what a
    # compiled library would write there), not only Python's sys.stderr
    case = CASES[name]
    _write(tmp_path, case.files)
    argv = _argv(case, tmp_path)
    entry = main if case.tool == "vbi" else studies.convergence.main
    code = entry(argv)
    captured = capfd.readouterr()
    err = captured.err.strip()
    assert code == 2, err or captured.out
    assert case.message.replace("{d}", str(tmp_path)) in err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and "internal error" not in err
    assert no_step == []
    assert not (tmp_path / "out").exists()


#: cases also run as the real command, a Python started for each (2-3 s: it imports pydrake):
#: the study command's entry point (``python -m studies.convergence``); the ``vbi`` command's
#: is run so by ``test_cli.py::test_bad_scenario_exits_nonzero_without_traceback``. Every case
#: above shows its one line at the file descriptor (capfd), in-process.
SUBPROCESS_STUDY = ["study_values_not_numbers"]


@pytest.mark.parametrize("name", SUBPROCESS_STUDY)
def test_bad_input_gives_no_traceback_from_the_command(name, tmp_path):
    case = CASES[name]
    _write(tmp_path, case.files)
    module = "vbi.cli" if case.tool == "vbi" else "studies.convergence"
    proc = subprocess.run(
        [sys.executable, "-m", module, *_argv(case, tmp_path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert case.message.replace("{d}", str(tmp_path)) in proc.stderr
