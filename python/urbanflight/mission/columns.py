"""The unit-suffixed names of a mission log's signals in the files (log.csv, log.npz,
flight.mcap): one table, so that every writer and reader agrees (docs/mission.md, "Log columns").

The in-memory log (``MissionResult.log``, the dict the C++ closed loop returns) keeps its keys;
only the files carry the units. A signal not in the table (a later addition) is written as
before, ``key`` or ``key_x/_y/_z`` (``key_0..`` for other widths).
"""

from __future__ import annotations

import numpy as np

__all__ = ["SIGNALS", "column_names", "file_key", "log_columns"]

_XYZ = ("x", "y", "z")

# log key -> (log.npz key, CSV column names: a template with {} for the component or a tuple).
SIGNALS = {
    "time": ("t_s", ("t_s",)),
    "position": ("position_m", "position_{}_m"),
    "reference_position": ("reference_position_m", "reference_position_{}_m"),
    "velocity": ("velocity_mps", "velocity_{}_mps"),
    "euler": ("euler_rad", ("roll_rad", "pitch_rad", "yaw_rad")),
    "euler_command": ("euler_command_rad", ("roll_command_rad", "pitch_command_rad", "yaw_command_rad")),
    "thrust_n": ("thrust_n", ("thrust_n",)),
    "rotor_thrust_n": ("rotor_thrust_n", "rotor{}_thrust_n"),
    "drag_force_true_n": ("drag_force_true_n", "drag_force_true_{}_n"),
    "drag_force_hat_n": ("drag_force_hat_n", "drag_force_hat_{}_n"),
    "drag_torque_true_nm": ("drag_torque_true_nm", "drag_torque_true_{}_nm"),
    "drag_torque_hat_nm": ("drag_torque_hat_nm", "drag_torque_hat_{}_nm"),
    "wind_true": ("wind_true_mps", "wind_true_{}_mps"),
    "wind_hat": ("wind_hat_mps", "wind_hat_{}_mps"),
    "air_angular_velocity_true": ("air_angular_velocity_true_radps", "air_angular_velocity_true_{}_radps"),
    "air_angular_velocity_hat": ("air_angular_velocity_hat_radps", "air_angular_velocity_hat_{}_radps"),
    # k_hat = [k_p k_i k_d] of the altitude loop: 1/s^2, 1/s^3, 1/s (docs/control.md).
    "altitude_gains": ("altitude_gains", ("altitude_kp_ps2", "altitude_ki_ps3", "altitude_kd_ps")),
    "attitude_kp": (
        "attitude_kp_nm_per_rad",
        ("attitude_kp_roll_nm_per_rad", "attitude_kp_pitch_nm_per_rad", "attitude_kp_yaw_nm_per_rad"),
    ),
    "attitude_ki": (
        "attitude_ki_nm_per_rad_s",
        ("attitude_ki_roll_nm_per_rad_s", "attitude_ki_pitch_nm_per_rad_s", "attitude_ki_yaw_nm_per_rad_s"),
    ),
    "attitude_kd": (
        "attitude_kd_nms_per_rad",
        ("attitude_kd_roll_nms_per_rad", "attitude_kd_pitch_nms_per_rad", "attitude_kd_yaw_nms_per_rad"),
    ),
    # One standard deviation of each gain estimate, same units (docs/control.md, "Gain
    # identification"), and the rank-condition flags [altitude, roll, pitch, yaw].
    "altitude_gains_std": (
        "altitude_gains_std",
        ("altitude_kp_std_ps2", "altitude_ki_std_ps3", "altitude_kd_std_ps"),
    ),
    "attitude_kp_std": (
        "attitude_kp_std_nm_per_rad",
        (
            "attitude_kp_std_roll_nm_per_rad",
            "attitude_kp_std_pitch_nm_per_rad",
            "attitude_kp_std_yaw_nm_per_rad",
        ),
    ),
    "attitude_ki_std": (
        "attitude_ki_std_nm_per_rad_s",
        (
            "attitude_ki_std_roll_nm_per_rad_s",
            "attitude_ki_std_pitch_nm_per_rad_s",
            "attitude_ki_std_yaw_nm_per_rad_s",
        ),
    ),
    "attitude_kd_std": (
        "attitude_kd_std_nms_per_rad",
        (
            "attitude_kd_std_roll_nms_per_rad",
            "attitude_kd_std_pitch_nms_per_rad",
            "attitude_kd_std_yaw_nms_per_rad",
        ),
    ),
    "gains_identified": (
        "gains_identified",
        (
            "gains_identified_altitude",
            "gains_identified_roll",
            "gains_identified_pitch",
            "gains_identified_yaw",
        ),
    ),
    "saturated": ("saturated", ("saturated",)),
    "wind_observable": ("wind_observable", "wind_observable_{}"),
    "air_rate_observable": ("air_rate_observable", "air_rate_observable_{}"),
    "power_w": ("power_w", ("power_w",)),
    "energy_wh": ("energy_wh", ("energy_wh",)),
}


def file_key(key: str) -> str:
    """The log.npz key of a log signal."""
    return SIGNALS[key][0] if key in SIGNALS else key


def column_names(key: str, width: int) -> list:
    """The CSV column names of a log signal with ``width`` components (1 for a scalar series)."""
    spec = SIGNALS.get(key)
    if spec is not None:
        names = spec[1]
        if isinstance(names, tuple):
            if len(names) == width:
                return list(names)
        else:
            labels = range(width) if key == "rotor_thrust_n" or width != 3 else _XYZ
            return [names.format(c) for c in labels]
    if width == 1:
        return [key]
    labels = _XYZ if width == 3 else range(width)
    return [f"{key}_{c}" for c in labels]


def log_columns(log: dict) -> tuple:
    """Flat CSV columns (time first, then by log key) and the (N, C) float table of a log."""
    names, cols = [], []
    for key in sorted(log, key=lambda k: (k != "time", k)):
        a = np.asarray(log[key])
        if a.ndim == 1:
            names += column_names(key, 1)
            cols.append(a.astype(float))
        else:
            names += column_names(key, a.shape[1])
            cols += [a[:, i].astype(float) for i in range(a.shape[1])]
    return names, np.column_stack(cols) if cols else np.zeros((0, 0))
