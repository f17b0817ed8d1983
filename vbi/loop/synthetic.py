"""Synthetic datasets in the loop's format, made with the package's own model: the declared
scenario plus the effects that the records hold and the declared scenario lacks, plus sensor
noise. The tests of the loop and its benchmark are built on them; the loop is given only the
declared part.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import tomli_w

from vbi.loop.dataset import Channel, write_dataset
from vbi.overrides import apply_overrides
from vbi.scenario import scenario_from_dict
from vbi.simulate import simulate
from vbi.track.irregularity import generate_profile


def make_dataset(
    root: str | Path,
    *,
    scenario: Mapping[str, Any],
    passages: Sequence[Mapping[str, Any]],
    channels: Sequence[tuple[str, str, float]],
    truth: Mapping[str, Any] | None = None,
    truth_per_passage: Sequence[Mapping[str, Any]] | None = None,
    sample_rate_hz: float | None = None,
    seed: int = 0,
    name: str = "synthetic",
    files: Mapping[str, str] | None = None,
    hidden: Sequence[str] = (),
    time_shift_max_s: float | None = None,
) -> Path:
    """Simulate ``passages`` of the declared ``scenario`` with the ``truth`` effects, add
    Gaussian noise, and write the dataset folder ``root``.

    Parameters
    ----------
    root : path
        Folder to write (created).
    scenario : mapping
        The declared scenario as a TOML document (dict); written to ``scenario.toml``.
    passages : sequence of mapping
        Each passage's overrides (``{"vehicle.speed_kmh": 54.0, ...}``).
    channels : sequence of (name, model column, noise_rms)
        The recorded channels.
    truth : mapping, optional
        Scenario overrides that the records hold and the declaration lacks (an effect).
    truth_per_passage : sequence of mapping, optional
        Per-passage truth overrides (a wheel's phase...).
    sample_rate_hz : float, optional
        Rate of the records (default the model's logging rate).
    seed : int
        Seed of the noise.
    name : str
        ``[dataset] name``.
    files : mapping, optional
        Extra files to write beside the scenario: ``{file name: text}`` (a profile CSV).
    hidden : sequence of str
        Of those, the files only the truth uses: removed once the records are made.
    time_shift_max_s : float, optional
        ``[dataset] time_shift_max_s`` (records whose arrival time the loop registers).

    Returns
    -------
    pathlib.Path
        The folder.
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    for fname, text in (files or {}).items():
        (root / fname).write_text(text, encoding="utf-8")
    (root / "scenario.toml").write_text(tomli_w.dumps(dict(scenario)), encoding="utf-8")
    declared = scenario_from_dict(dict(scenario), base_dir=root)
    rng = np.random.default_rng(seed)
    written = []
    for i, ov in enumerate(passages):
        extra = {**(truth or {}), **((truth_per_passage or [{}] * len(passages))[i])}
        sc = apply_overrides(declared, {**dict(ov), **extra})
        data = simulate(scenario=sc).data
        t = data.index.to_numpy(float)
        if sample_rate_hz is not None:
            t_rec = np.arange(0.0, t[-1] + 1e-12, 1.0 / sample_rate_hz)
        else:
            t_rec = t
        frame = {}
        for ch, col, noise in channels:
            y = np.interp(t_rec, t, data[col].to_numpy(float))
            frame[ch] = y + noise * rng.standard_normal(t_rec.size)
        written.append((f"pass_{i + 1}.csv", dict(ov), pd.DataFrame(frame, index=pd.Index(t_rec))))
    for fname in hidden:
        (root / fname).unlink(missing_ok=True)
    write_dataset(
        root,
        name=name,
        passages=written,
        channels=[Channel(ch, col, noise) for ch, col, noise in channels],
        time_shift_max_s=time_shift_max_s,
    )
    return root


def profile_csv(
    psd: str, *, start_m: float, end_m: float, seed: int, spacing_m: float = 0.05, **kw: Any
) -> str:
    """A measured-profile CSV (``distance_m,elevation_m``) drawn from a catalogue PSD."""
    prof = generate_profile(
        psd, length_m=end_m - start_m, spacing_m=spacing_m, seed=seed, start_m=start_m, **kw
    )
    s, z = np.asarray(prof.distance_m), np.asarray(prof.elevation_m)
    lines = ["distance_m,elevation_m"] + [f"{a:.6f},{b:.9e}" for a, b in zip(s, z, strict=True)]
    return "\n".join(lines) + "\n"


def half_car_scenario(*, profile: str = "profile.csv", n_modes: int = 6) -> dict[str, Any]:
    """A declared model for synthetic loop datasets: the two-axle half car of
    ``../shared/datasets/half_car_clean`` (body bounce and pitch, two axles, suspension at
    +-5 m, 3 MN/m contacts) on a simply supported 25 m beam (``n_modes`` modes, 2 % damping),
    RK3 at 1 ms logged at 200 Hz, a measured profile, starting 12 m before the bridge."""
    return {
        "name": "half_car_synthetic",
        "simulation": {
            "integrator": "runge_kutta3",
            "fixed_step": True,
            "time_step_s": 1e-3,
            "output_rate_hz": 200.0,
        },
        "bridge": {
            "kind": "simply_supported",
            "spans_m": [25.0],
            "youngs_modulus_Pa": 2e10,
            "second_moment_m4": 1.0,
            "mass_per_length_kg_per_m": 6000.0,
            "n_modes": n_modes,
            "damping_ratio": 0.02,
        },
        "vehicle": {
            "kind": "linear",
            "speed_kmh": 54.0,
            "start_m": -12.0,
            "parameters": {
                "mass": [[20000, 0, 0, 0], [0, 400000, 0, 0], [0, 0, 1500, 0], [0, 0, 0, 1500]],
                "damping": [
                    [40000, 0, -20000, -20000],
                    [0, 1000000, -100000, 100000],
                    [-20000, -100000, 20000, 0],
                    [-20000, 100000, 0, 20000],
                ],
                "stiffness": [
                    [1200000, 0, -600000, -600000],
                    [0, 30000000, -3000000, 3000000],
                    [-600000, -3000000, 600000, 0],
                    [-600000, 3000000, 0, 600000],
                ],
                "dof_names": ["body_z", "body_pitch", "axle_front_z", "axle_rear_z"],
                "vertical_dofs": [1, 0, 1, 1],
                "contact_map": [[0, 0, 1, 0], [0, 0, 0, 1]],
                "contact_offsets_m": [0.0, 10.0],
                "contact_names": ["front", "rear"],
                "wheel_radius_m": 0.5,
                "sensors": {"body_centre": [1.0, 0.0, 0.0, 0.0]},
            },
        },
        "contact": {"law": "linear", "stiffness_N_per_m": 3e6, "damping_Ns_per_m": 12000.0},
        "irregularity": {"kind": "measured", "file": profile},
    }


#: the channels of the synthetic half-car datasets: (name, model column, noise_rms)
HALF_CAR_CHANNELS = (
    ("body_az", "vehicle_sensor_body_centre_acceleration_mps2", 0.01),
    ("axle_az", "vehicle_axle_front_z_acceleration_mps2", 0.01),
    ("bridge_az", "bridge_span1_midspan_acceleration_mps2", 0.01),
    ("bridge_uz", "bridge_span1_midspan_displacement_m", 1e-6),
)
#: three passages at 40, 50 and 60 km/h
HALF_CAR_PASSAGES = tuple({"vehicle.speed_kmh": v} for v in (40.0, 50.0, 60.0))


def half_car_dataset(
    root: str | Path,
    *,
    truth: Mapping[str, Any] | None = None,
    seed: int = 0,
    profile_seed: int = 3,
    passages: Sequence[Mapping[str, Any]] = HALF_CAR_PASSAGES,
    true_profile: str | None = None,
    unknown_profile: bool = False,
) -> Path:
    """A synthetic half-car dataset (:func:`half_car_scenario`) with the ``truth`` effects,
    noise of seed ``seed`` and a measured FRA class 5 profile (seed ``profile_seed``);
    ``true_profile`` (CSV text) replaces the profile the records were made on while the
    declared one stays. With ``unknown_profile`` the declared scenario knows only the PSD
    (``irregularity.kind = "psd"``, seed 1) and the records are made on another draw of it
    (seed ``profile_seed``): only spectra compare."""
    files = {
        "profile.csv": profile_csv(
            "fra_class_5",
            start_m=-80.0,
            end_m=60.0,
            seed=profile_seed,
            wavelength_min_m=1.0,
            wavelength_max_m=40.0,
        )
    }
    extra = dict(truth or {})
    scenario = half_car_scenario()
    if unknown_profile:  # longer records: spectra of one draw scatter less
        scenario["vehicle"]["start_m"] = -50.0
        scenario["irregularity"] = {
            "kind": "psd",
            "psd": "fra_class_5",
            "seed": 1,
            "wavelength_min_m": 1.0,
            "wavelength_max_m": 40.0,
        }
        extra["irregularity.seed"] = 1000 + profile_seed
    if true_profile is not None:
        files["profile_true.csv"] = true_profile
        extra["irregularity.file"] = "profile_true.csv"
    return make_dataset(
        root,
        scenario=scenario,
        passages=passages,
        channels=HALF_CAR_CHANNELS,
        truth=extra,
        seed=seed,
        name=Path(root).name,
        files=files,
        hidden=("profile_true.csv",) if true_profile is not None else (),
    )


def sms_scenario(
    *,
    profile: str = "profile_left.csv",
    profile_right: str = "profile_right.csv",
    n_modes: int = 4,
    tyre_model: str = "iwtcm",
    tyre_stiffness_N_per_m: float | None = None,
) -> dict[str, Any]:
    """A declared model for synthetic loop datasets on the suspended monorail train: the two
    normally loaded cars of seed 003 (``sms_train``, massless four-link hangers: RK3 stable at
    a fixed 4 ms, logged at 250 Hz, README "3D vehicles") in steady motion from 8 m before a
    simply supported 30 m steel box girder (``n_modes`` vertical modes, 2 % damping; E I = 2.5e10
    N m^2, 4 t/m: first mode 3.1 Hz), measured left and right running-surface profiles, the
    ``tyre_model`` tyres (``tyre_stiffness_N_per_m`` for 'linear' and 'fiala'). A passage is
    about 58 m of travel."""
    contact: dict[str, Any] = {"tyre_model": tyre_model}
    if tyre_stiffness_N_per_m is not None:
        contact["tyre_radial_stiffness_N_per_m"] = float(tyre_stiffness_N_per_m)
    return {
        "name": "sms_synthetic",
        "simulation": {
            "integrator": "runge_kutta3",
            "fixed_step": True,
            "time_step_s": 4e-3,
            "output_rate_hz": 250.0,
            "steady_start": True,
        },
        "bridge": {
            "kind": "simply_supported",
            "spans_m": [30.0],
            "youngs_modulus_Pa": 2.1e11,
            "second_moment_m4": 0.12,
            "mass_per_length_kg_per_m": 4000.0,
            "n_modes": n_modes,
            "damping_ratio": 0.02,
        },
        "vehicle": {
            "kind": "sms_train",
            "speed_kmh": 40.0,
            "start_m": -8.0,
            "parameters": {"n_cars": 2, "load": "normal", "hangers": "massless"},
        },
        "contact": contact,
        "irregularity": {"kind": "measured", "file": profile, "file_right": profile_right},
    }


#: the channels of the synthetic SMS datasets: (name, model column, noise_rms), the noise about
#: 5 % of each channel's RMS on the clean passage at 40 km/h (the displacement's 0.3 %)
SMS_CHANNELS = (
    ("body_front_az", "vehicle_car1_floor_front_vertical_acceleration_mps2", 2e-3),
    ("body_front_ay", "vehicle_car1_floor_front_lateral_acceleration_mps2", 5e-4),
    ("body2_rear_az", "vehicle_car2_floor_rear_vertical_acceleration_mps2", 2e-3),
    ("bogie_az", "vehicle_car1_front_bogie_z_acceleration_mps2", 5e-3),
    ("bogie_roll", "vehicle_car1_front_bogie_roll_acceleration_rad_per_s2", 8e-3),
    ("bogie_pitch", "vehicle_car1_front_bogie_pitch_acceleration_rad_per_s2", 8e-3),
    ("bridge_uz", "bridge_span1_midspan_displacement_m", 1e-5),
    ("bridge_az", "bridge_span1_midspan_acceleration_mps2", 1e-3),
)
#: two passages at 36 and 50 km/h
SMS_PASSAGES = tuple({"vehicle.speed_kmh": v} for v in (36.0, 50.0))


def sms_dataset(
    root: str | Path,
    *,
    truth: Mapping[str, Any] | None = None,
    truth_per_passage: Sequence[Mapping[str, Any]] | None = None,
    seed: int = 0,
    profile_seed: int = 3,
    passages: Sequence[Mapping[str, Any]] = SMS_PASSAGES,
    **declared: Any,
) -> Path:
    """A synthetic suspended-monorail dataset (:func:`sms_scenario` with the ``declared``
    keywords) with the ``truth`` effects, noise of seed ``seed`` and measured German
    low-interference profiles (independent left and right draws of seeds ``profile_seed`` and
    ``profile_seed + 1``, wavelengths 1 to 40 m)."""
    kw = {"start_m": -60.0, "end_m": 80.0, "spacing_m": 0.1}
    kw |= {"wavelength_min_m": 1.0, "wavelength_max_m": 40.0}
    files = {
        "profile_left.csv": profile_csv("german_low_interference", seed=profile_seed, **kw),
        "profile_right.csv": profile_csv("german_low_interference", seed=profile_seed + 1, **kw),
    }
    return make_dataset(
        root,
        scenario=sms_scenario(**declared),
        passages=passages,
        channels=SMS_CHANNELS,
        truth=dict(truth or {}),
        truth_per_passage=truth_per_passage,
        seed=seed,
        name=Path(root).name,
        files=files,
    )


#: channels of :func:`shifted_moving_force_dataset`: displacements at the quarter points and
#: mid-span with noise 2e-5 m (2 % of the 1 mm peaks)
MOVING_FORCE_CHANNELS = (
    ("ua", "bridge_a_displacement_m", 2e-5),
    ("ub", "bridge_b_displacement_m", 2e-5),
    ("uc", "bridge_c_displacement_m", 2e-5),
)


def moving_force_scenario(
    *, sensors_gain: Mapping[str, float] | None = None, rate_hz: float = 1024.0
) -> dict[str, Any]:
    """A declared model of field-like datasets: four moving axle forces (two bogies 15 m
    apart, 100 and 150 kN axles) at 72 km/h from 10 m before a 20 m simply supported steel
    beam (I = 0.05 m^4, 8000 kg/m, 8 modes, 2 % damping), sensors at the quarter points and
    mid-span, Radau IIA at ``1 / rate_hz`` logged at ``rate_hz`` for 3 s; optional
    ``[sensors] gain``."""
    sc: dict[str, Any] = {
        "name": "moving_force_synthetic",
        "simulation": {
            "integrator": "radau3",
            "fixed_step": True,
            "time_step_s": 1.0 / rate_hz,
            "output_rate_hz": rate_hz,
            "duration_s": 3.0,
        },
        "bridge": {
            "kind": "simply_supported",
            "spans_m": [20.0],
            "youngs_modulus_Pa": 2.1e11,
            "second_moment_m4": 0.05,
            "mass_per_length_kg_per_m": 8000.0,
            "n_modes": 8,
            "damping_ratio": 0.02,
            "sensors_m": {"a": 5.0, "b": 10.0, "c": 15.0},
        },
        "vehicle": {
            "kind": "moving_force",
            "speed_kmh": 72.0,
            "start_m": -10.0,
            "loads_N": [1.0e5, 1.0e5, 1.5e5, 1.5e5],
            "offsets_m": [0.0, 2.5, 15.0, 17.5],
        },
        "irregularity": {"kind": "none"},
    }
    if sensors_gain:
        sc["sensors"] = {"gain": dict(sensors_gain)}
    return sc


def strain_line_scenario() -> dict[str, Any]:
    """A declared model of strain-gauge datasets: :func:`moving_force_scenario` at 512 Hz on
    three independent simply supported 6 m spans of a plate girder (I = 8e-4 m^4, 300 kg/m,
    12 modes, static correction), 50 and 70 kN axles, gauges 0.3 m below the neutral axis at
    7, 9 and 11 m (the middle span; :data:`STRAIN_CHANNELS`, noise 1e-6)."""
    sc = moving_force_scenario(rate_hz=512.0)
    sc["bridge"].update(
        {
            "spans_m": [6.0, 6.0, 6.0],
            "second_moment_m4": 8e-4,
            "mass_per_length_kg_per_m": 300.0,
            "n_modes": 12,
            "sensors_m": {"a": 7.0, "b": 9.0, "c": 11.0},
            "strain_fibre_m": {"a": -0.3, "b": -0.3, "c": -0.3},
            "static_correction": True,
        }
    )
    sc["vehicle"]["loads_N"] = [5e4, 5e4, 7e4, 7e4]
    return sc


#: channels of :func:`strain_line_scenario`: bottom-fibre strain at three gauges, noise 1e-6
STRAIN_CHANNELS = (
    ("ea", "bridge_a_strain", 1e-6),
    ("eb", "bridge_b_strain", 1e-6),
    ("ec", "bridge_c_strain", 1e-6),
)


def shifted_moving_force_dataset(
    root: str | Path,
    shifts_s: Sequence[float],
    *,
    speeds_kmh: Sequence[float] = (72.0, 72.0),
    seed: int = 0,
    truth: Mapping[str, Any] | None = None,
    scenario: Mapping[str, Any] | None = None,
    per_passage: Sequence[Mapping[str, Any]] | None = None,
    channels: Sequence[tuple[str, str, float]] = MOVING_FORCE_CHANNELS,
) -> Path:
    """A dataset of :func:`moving_force_scenario` whose records are cut by hand: in passage
    ``i`` the train arrives ``shifts_s[i]`` [s] later than the declared model says (simulated
    from ``start_m - v shift``, declared at ``start_m``), with the ``truth`` effects,
    ``per_passage`` truth overrides and the ``channels`` (default
    :data:`MOVING_FORCE_CHANNELS`); ``[dataset] time_shift_max_s = 0.5``."""
    declared = dict(scenario or moving_force_scenario())
    start = float(declared["vehicle"]["start_m"])
    passages = [{"vehicle.speed_kmh": float(v)} for v in speeds_kmh]
    per = [
        {"vehicle.start_m": start - v / 3.6 * s, **extra}
        for v, s, extra in zip(
            speeds_kmh, shifts_s, per_passage or [{}] * len(passages), strict=True
        )
    ]
    return make_dataset(
        root,
        scenario=declared,
        passages=passages,
        channels=channels,
        truth=truth,
        truth_per_passage=per,
        seed=seed,
        time_shift_max_s=0.5,
    )
