"""The mission summary's gain estimates: the baseline autopilot's gains as identified at the
end of the flight, with their confidence (docs/control.md, "Gain identification")."""

from __future__ import annotations

import numpy as np

__all__ = ["gain_summary"]

_GAINS = ("altitude_gains", "attitude_kp", "attitude_ki", "attitude_kd")


def gain_summary(log) -> dict:
    """Final gain estimates and one standard deviation of each (lists in the log's units:
    altitude [k_p 1/s^2, k_i 1/s^3, k_d 1/s], attitude roll/pitch/yaw N m/rad, N m/(rad s),
    N m s/rad) and ``gains_identified`` [altitude, roll, pitch, yaw]: whether the recorded
    data met the identification's rank condition. An empty log gives no entries."""
    if len(log["time"]) == 0:
        return {}
    out = {}
    for key in _GAINS:
        out[key] = [float(x) for x in np.asarray(log[key])[-1]]
        out[key + "_std"] = [float(x) for x in np.asarray(log[key + "_std"])[-1]]
    out["gains_identified"] = [bool(x) for x in np.asarray(log["gains_identified"])[-1]]
    return out
