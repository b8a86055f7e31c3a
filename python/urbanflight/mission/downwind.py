"""The downwind flight of a derated vehicle that cannot hold against the wind
(docs/mission.md "Downwind flight: planned in the air"): a reference that accepts the
drift instead of fighting it.

In a uniform wind w the vehicle's translational dynamics depend on its air velocity
v_a = v - w only (drag, Section III.B), so the air-relative motion is the still-air
problem: the flight is planned in the air and flown on the ground as

    p(t) = p0 + h x(t) + w t,   v(t) = h sigma(t) + w,   a(t) = h sigma'(t),

along the fixed horizontal direction h of the air velocity at the start (the drag
already decelerates the air velocity along it), the air speed sigma(t) brought from
sigma0 = |v_a(0)| down to a cruise air speed sigma_c at a constant deceleration A
with a jerk-limited end, at constant altitude. sigma_c is where the drag at rest in the
air, k sigma_c^2, is ``drag_fraction`` of the derated horizontal authority H (the same
70 % the emergency plans hold); A = k (sigma0^2 + sigma_c^2) / 2 balances the horizontal
force the reference needs at the start (the drag k sigma0^2 less A) against the one at
the end of the deceleration (A less k sigma_c^2), so that both are at most
k (sigma0^2 - sigma_c^2) / 2. The acceleration steps at the start from the old plan's to
-A h: the vehicle, just derated, meets the drag of its cruise air speed and cannot
cancel it; the reference takes that deceleration instead of asking for the thrust it no
longer has. The heading follows the ground velocity (zero side-slip over the ground, as
the planner's plans, so that the landing after it starts with the same yaw), blended in
from the start yaw by a quintic smooth step (yaw rate and yaw acceleration zero at the
start).

``DownwindTrajectory.check`` samples the reference against the derated planning limits
with the drag at its own air velocity (the estimator's body-axis model, level attitude):
thrust, tilt, body rate, yaw rate and acceleration, ground speed. Pure Python over
numpy; the closed loop flies it as a tabulated reference (``ClosedLoop.set_tabulated_reference``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._core import GRAVITY
from ..planning import Samples

__all__ = ["TABLE_DT_S", "DownwindTrajectory", "downwind_trajectory"]

# Tabulation step of the reference the closed loop follows (linear interpolation between).
TABLE_DT_S = 0.005
# Sample step of the limit check.
CHECK_DT_S = 0.01


def _smoothstep(tau):
    """Quintic smooth step and its first two derivatives (zero at both ends)."""
    tau = np.clip(tau, 0.0, 1.0)
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    return s, ds, dds


def _wrap(a):
    return (np.asarray(a) + math.pi) % (2.0 * math.pi) - math.pi


def drag_level(coeff_over_mass, v_air, yaw):
    """The estimator's drag model (Section III.B) at a level attitude with heading `yaw`:
    s = R_z (-(c/m) o v_b |v_b|), v_b = R_z^T v_air, per row (N, 3)."""
    v_air = np.atleast_2d(v_air)
    c, s = np.cos(yaw), np.sin(yaw)
    vb = np.stack(
        [c * v_air[:, 0] + s * v_air[:, 1], -s * v_air[:, 0] + c * v_air[:, 1], v_air[:, 2]], axis=1
    )
    db = -np.asarray(coeff_over_mass, dtype=float) * vb * np.abs(vb)
    return np.stack([c * db[:, 0] - s * db[:, 1], s * db[:, 0] + c * db[:, 1], db[:, 2]], axis=1)


@dataclass
class DownwindTrajectory:
    """The ground reference of a downwind flight (module docstring), on its own clock
    (t = 0 at the start). ``duration`` is where the supervisor leaves it (the downwind
    landing point); sample() also extends beyond it (the cruise goes on).

    Thread safety: immutable after construction; sample() and check() may run
    concurrently.
    """

    p0: np.ndarray  # start position (ENU)
    h: np.ndarray  # unit horizontal direction of the air velocity
    sigma0_mps: float  # air speed at the start (along h)
    sigma_c_mps: float  # cruise air speed
    decel_mps2: float  # A
    jerk_mps3: float  # J of the end of the deceleration
    wind_mps: np.ndarray  # the (horizontal) wind the flight drifts with
    yaw0_rad: float  # start yaw
    yaw_blend_s: float  # blend from the start yaw to the ground-velocity heading
    coeff_over_mass: np.ndarray  # drag model c / m per body axis (1/m)
    drag_z_mps2: float  # vertical drag held (the estimate's: a mass error)
    duration: float = 0.0  # set by the supervisor's choice of landing point

    # ----- the speed profile ------------------------------------------------------
    @property
    def t_ramp_s(self) -> float:
        return self.decel_mps2 / self.jerk_mps3 if self.decel_mps2 > 0.0 else 0.0

    @property
    def t_decel_s(self) -> float:
        """End of the deceleration (the cruise starts)."""
        if self.decel_mps2 <= 0.0:
            return 0.0
        a, j = self.decel_mps2, self.jerk_mps3
        return (self.sigma0_mps - self.sigma_c_mps - a * a / (2.0 * j)) / a + a / j

    def _profile(self, t):
        """(x, sigma, sigma', sigma'') along h at times t (s >= 0)."""
        t = np.asarray(t, dtype=float)
        a, j, s0 = self.decel_mps2, self.jerk_mps3, self.sigma0_mps
        if a <= 0.0:
            return s0 * t, np.full_like(t, s0), np.zeros_like(t), np.zeros_like(t)
        t2 = self.t_ramp_s
        t1 = self.t_decel_s - t2
        s1 = s0 - a * t1
        x1 = s0 * t1 - 0.5 * a * t1 * t1
        x2 = x1 + s1 * t2 - 0.5 * a * t2 * t2 + j * t2**3 / 6.0
        tau1 = np.minimum(t, t1)
        x = s0 * tau1 - 0.5 * a * tau1 * tau1
        sig = s0 - a * tau1
        acc = np.where(t < t1, -a, 0.0)
        jer = np.zeros_like(t)
        r = (t >= t1) & (t < t1 + t2)
        tau = np.clip(t - t1, 0.0, t2)
        x = np.where(t >= t1, x1 + s1 * tau - 0.5 * a * tau * tau + j * tau**3 / 6.0, x)
        sig = np.where(t >= t1, s1 - a * tau + 0.5 * j * tau * tau, sig)
        acc = np.where(r, -a + j * tau, acc)
        jer = np.where(r, j, jer)
        c = t >= t1 + t2
        x = np.where(c, x2 + self.sigma_c_mps * (t - t1 - t2), x)
        sig = np.where(c, self.sigma_c_mps, sig)
        return x, sig, acc, jer

    # ----- samples ------------------------------------------------------------------
    def kinematics(self, t):
        """(t, position, velocity, acceleration, jerk, yaw, yaw rate, yaw acceleration) at t."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        t = np.maximum(t, 0.0)
        x, sig, acc, jer = self._profile(t)
        h, w = self.h, self.wind_mps
        pos = self.p0 + np.outer(x, h) + np.outer(t, w)
        vel = np.outer(sig, h) + w
        a = np.outer(acc, h)
        j = np.outer(jer, h)
        # Heading of the ground velocity, its rate (v x a)_z / |v|^2 and acceleration.
        vx, vy, ax, ay, jx, jy = vel[:, 0], vel[:, 1], a[:, 0], a[:, 1], j[:, 0], j[:, 1]
        n2 = np.maximum(vx * vx + vy * vy, 1e-6)
        psi_g = np.unwrap(np.arctan2(vy, vx))
        num = vx * ay - vy * ax
        dpsi_g = num / n2
        dnum = vx * jy - vy * jx
        ddpsi_g = dnum / n2 - num * 2.0 * (vx * ax + vy * ay) / (n2 * n2)
        d = psi_g - psi_g[0] + _wrap(psi_g[0] - self.yaw0_rad)  # psi_g - yaw0, continuous
        tb = max(self.yaw_blend_s, 1e-6)
        s, ds, dds = _smoothstep(t / tb)
        yaw = self.yaw0_rad + s * d
        yaw_rate = ds / tb * d + s * dpsi_g
        yaw_acc = dds / (tb * tb) * d + 2.0 * ds / tb * dpsi_g + s * ddpsi_g
        return t, pos, vel, a, j, yaw, yaw_rate, yaw_acc

    def force(self, t):
        """(t, specific force f = a + g e_z - s(v - w) the reference needs, yaw, ...) with the
        drag model at the reference's own air velocity and heading (level attitude)."""
        t, pos, vel, a, j, yaw, yaw_rate, yaw_acc = self.kinematics(t)
        v_air = vel - self.wind_mps
        s = drag_level(self.coeff_over_mass, v_air, yaw)
        s[:, 2] = self.drag_z_mps2
        f = a + np.array([0.0, 0.0, GRAVITY]) - s
        return t, pos, vel, a, j, yaw, yaw_rate, yaw_acc, f

    def _attitude(self, f, yaw):
        """world_R_body (N, 3, 3) with body z along f and the heading yaw (ZYX)."""
        zb = f / np.linalg.norm(f, axis=1)[:, None]
        xc = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=1)
        yb = np.cross(zb, xc)
        yb /= np.linalg.norm(yb, axis=1)[:, None]
        xb = np.cross(yb, zb)
        return np.stack([xb, yb, zb], axis=2)

    def sample(self, t) -> Samples:
        """Samples (planning.Samples fields) at a float or an array of times: position to
        jerk, the attitude that gives the needed force f with the heading (euler,
        quaternion), the body rate (central differences of the attitude, 1 ms), the
        mass-normalised thrust |f|; ``segment`` 0."""
        t, pos, vel, a, j, yaw, _, _, f = self.force(t)
        rot = self._attitude(f, yaw)
        hstep = 1e-3
        _, _, _, _, _, yp, _, _, fp = self.force(t + hstep)
        _, _, _, _, _, ym, _, _, fm = self.force(np.maximum(t - hstep, 0.0))
        dt = (t + hstep) - np.maximum(t - hstep, 0.0)
        rdot = (self._attitude(fp, yp) - self._attitude(fm, ym)) / dt[:, None, None]
        wm = np.einsum("nji,njk->nik", rot, rdot)  # R^T R' (skew)
        body_rate = np.stack([wm[:, 2, 1], wm[:, 0, 2], wm[:, 1, 0]], axis=1)
        roll = np.arctan2(rot[:, 2, 1], rot[:, 2, 2])
        pitch = -np.arcsin(np.clip(rot[:, 2, 0], -1.0, 1.0))
        yaw_e = np.arctan2(rot[:, 1, 0], rot[:, 0, 0])
        euler = np.stack([roll, pitch, yaw_e], axis=1)
        quat = _quaternions(rot)
        return Samples(
            time=t,
            position=pos,
            velocity=vel,
            acceleration=a,
            jerk=j,
            euler=euler,
            body_rate=body_rate,
            air_body_rate=body_rate,
            quaternion=quat,
            thrust=np.linalg.norm(f, axis=1),
            segment=np.zeros(len(t), dtype=int),
        )

    # ----- the planner's interface that the mission's consumers read ------------------
    @property
    def segments(self) -> list:
        return [{"kind": "downwind", "t0": 0.0, "t1": float(self.duration)}]

    @property
    def waypoints(self) -> list:
        return []

    @property
    def skipped(self) -> list:
        return []

    def table(self, t_end_s: float, dt_s: float = TABLE_DT_S) -> dict:
        """The reference tabulated on [0, t_end_s] every dt_s (what the closed loop follows)."""
        n = int(math.ceil(t_end_s / dt_s)) + 1
        _, pos, vel, a, j, yaw, yaw_rate, _ = self.kinematics(np.arange(n) * dt_s)
        return {
            "dt_s": dt_s,
            "position": pos,
            "velocity": vel,
            "acceleration": a,
            "jerk": j,
            "yaw": yaw,
            "yaw_rate": yaw_rate,
        }

    def check(self, limits, t_end_s: float, max_speed_mps: float) -> str | None:
        """None when the reference on [0, t_end_s] keeps the limits (PlannerLimits: thrust,
        tilt, body rate, yaw rate and yaw acceleration; ground speed at most max_speed_mps)
        with the drag at its own air velocity, else which limit fails, where and by how much."""
        t = np.arange(0.0, t_end_s + 0.5 * CHECK_DT_S, CHECK_DT_S)
        smp = self.sample(t)
        _, _, vel, _, _, _, yaw_rate, yaw_acc = self.kinematics(t)
        f_norm = smp.thrust
        tilt = np.arccos(np.clip(np.cos(smp.euler[:, 0]) * np.cos(smp.euler[:, 1]), -1.0, 1.0))
        tol = 1.0 + 1e-6
        checks = (
            ("max_thrust_mps2", f_norm, limits.max_thrust_mps2),
            ("max_tilt_rad", tilt, limits.max_tilt_rad),
            ("max_body_rate_radps", np.linalg.norm(smp.body_rate, axis=1), limits.max_body_rate_radps),
            ("max_yaw_rate_radps", np.abs(yaw_rate), limits.max_yaw_rate_radps),
            ("max_yaw_accel_radps2", np.abs(yaw_acc), limits.max_yaw_accel_radps2),
            ("max_speed_mps", np.linalg.norm(vel, axis=1), max_speed_mps),
        )
        for name, values, limit in checks:
            k = int(np.argmax(values))
            if values[k] > limit * tol:
                return f"{name}: the downwind flight needs {values[k]:.3g} > {limit:.3g} at t = {t[k]:.2f} s"
        if float(np.min(f_norm)) < limits.min_thrust_mps2:
            return "min_thrust_mps2: the downwind flight needs less thrust than the minimum"
        return None


def _quaternions(rot) -> np.ndarray:
    """(N, 4) w, x, y, z from world_R_body (N, 3, 3) (Shepperd's method, w >= 0)."""
    out = np.zeros((len(rot), 4))
    for n, r in enumerate(rot):
        tr = r[0, 0] + r[1, 1] + r[2, 2]
        if tr > 0.0:
            s = math.sqrt(tr + 1.0) * 2.0
            q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
        else:
            i = int(np.argmax([r[0, 0], r[1, 1], r[2, 2]]))
            j, k = (i + 1) % 3, (i + 2) % 3
            s = math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k]) * 2.0
            q = [0.0, 0.0, 0.0, 0.0]
            q[0] = (r[k, j] - r[j, k]) / s
            q[1 + i] = 0.25 * s
            q[1 + j] = (r[j, i] + r[i, j]) / s
            q[1 + k] = (r[k, i] + r[i, k]) / s
        q = np.asarray(q)
        out[n] = q if q[0] >= 0.0 else -q
    return out


def downwind_trajectory(
    p0,
    v0,
    yaw0_rad: float,
    wind_mps,
    coeff_over_mass,
    drag_z_mps2: float,
    horizontal_authority_mps2: float,
    limits,
    drag_fraction: float = 0.7,
) -> DownwindTrajectory:
    """The downwind reference from position p0, ground velocity v0 and yaw (module
    docstring) in the estimated wind, for a vehicle with the horizontal authority H
    (HoldAuthority.horizontal_available_mps2) under the derated limits. The cruise air speed
    holds drag_fraction x H of drag; the deceleration balances the start against the
    cruise; its end's jerk is a quarter of the body-rate budget times g; the yaw blend lasts
    long enough for the derated yaw rate."""
    p0 = np.asarray(p0, dtype=float).copy()
    w = np.asarray(wind_mps, dtype=float) * np.array([1.0, 1.0, 0.0])
    v_air = np.asarray(v0, dtype=float) * np.array([1.0, 1.0, 0.0]) - w
    sigma0 = float(np.linalg.norm(v_air))
    w_xy = float(np.linalg.norm(w))
    if sigma0 > 1e-6:
        h = v_air / sigma0
    elif w_xy > 1e-9:
        h = -w / w_xy
    else:
        h = np.array([1.0, 0.0, 0.0])
    cm = np.asarray(coeff_over_mass, dtype=float)
    k = float(max(cm[0], cm[1]))  # c / m of the horizontal axes (the larger: the drag aligned with one)
    sigma_c = math.sqrt(max(drag_fraction * horizontal_authority_mps2, 0.0) / k) if k > 0.0 else sigma0
    if sigma0 <= sigma_c:
        sigma_c, decel = sigma0, 0.0
    else:
        decel = 0.5 * k * (sigma0 * sigma0 + sigma_c * sigma_c)
    jerk = 0.25 * limits.max_body_rate_radps * GRAVITY
    if decel > 0.0 and sigma0 - sigma_c < decel * decel / jerk:
        decel = math.sqrt(jerk * (sigma0 - sigma_c))  # too short for a plateau: the ramp alone
    traj = DownwindTrajectory(
        p0=p0,
        h=h,
        sigma0_mps=sigma0,
        sigma_c_mps=sigma_c,
        decel_mps2=decel,
        jerk_mps3=jerk,
        wind_mps=w,
        yaw0_rad=float(yaw0_rad),
        yaw_blend_s=1.0,
        coeff_over_mass=cm,
        drag_z_mps2=float(drag_z_mps2),
    )
    # The yaw blend: long enough for 90 % of the yaw rate and yaw acceleration limits.
    for tb in (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0):
        traj.yaw_blend_s = tb
        t_end = traj.t_decel_s + tb + 1.0
        t = np.arange(0.0, t_end, CHECK_DT_S)
        _, _, _, _, _, _, yr, ya = traj.kinematics(t)
        if (
            np.max(np.abs(yr)) <= 0.9 * limits.max_yaw_rate_radps
            and np.max(np.abs(ya)) <= 0.9 * limits.max_yaw_accel_radps2
        ):
            break
    return traj
