"""Analytic trajectories with closed-form kinematics, shaped like the planner's
Trajectory (``duration``, ``sample(t)`` -> arrays position, velocity,
acceleration (N, 3), quaternion (N, 4) [w x y z], thrust (N,)). They are test
inputs with known power, not mocks of the planner."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

G = 9.80665


def _samples(p, v, a, mass):
    f = mass * (a + np.array([0.0, 0.0, G]))
    thrust = np.linalg.norm(f, axis=1)
    e3 = f / thrust[:, None]
    # Yaw-free attitude taking body z to e3: rotation about z x e3.
    w = np.sqrt(0.5 * (1.0 + e3[:, 2]))
    q = np.column_stack([w, -e3[:, 1] / (2 * w), e3[:, 0] / (2 * w), np.zeros(len(w))])
    return SimpleNamespace(position=p, velocity=v, acceleration=a, quaternion=q, thrust=thrust)


class ConstantVelocity:
    """Straight line at constant velocity (hover when zero): steady climb, descent,
    level forward flight."""

    def __init__(self, velocity_mps=(0.0, 0.0, 0.0), duration=10.0, mass_kg=9.5):
        self.v = np.asarray(velocity_mps, dtype=float)
        self.duration = float(duration)
        self.mass_kg = mass_kg

    def sample(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        v = np.tile(self.v, (t.size, 1))
        return _samples(t[:, None] * self.v, v, np.zeros_like(v), self.mass_kg)


class RestToRest:
    """Quintic rest-to-rest move of length L along direction d in time T:
    s(u) = L (10 u^3 - 15 u^4 + 6 u^5), u = t / T (accelerate, then decelerate)."""

    def __init__(self, length_m=100.0, duration=20.0, direction=(1.0, 0.0, 0.0), mass_kg=9.5):
        self.length = float(length_m)
        self.duration = float(duration)
        self.d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
        self.mass_kg = mass_kg

    def sample(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        u = t / self.duration
        L, T = self.length, self.duration
        s = L * (10 * u**3 - 15 * u**4 + 6 * u**5)
        sd = L / T * (30 * u**2 - 60 * u**3 + 30 * u**4)
        sdd = L / T**2 * (60 * u - 180 * u**2 + 120 * u**3)
        return _samples(s[:, None] * self.d, sd[:, None] * self.d, sdd[:, None] * self.d, self.mass_kg)
