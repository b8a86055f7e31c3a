"""Required power and energy (issue 4): closed forms of momentum theory, the physical
root of eq. (26) against numpy.roots, continuity across regimes, robustness, the S1000
calibration, energy convergence, battery verdicts and input errors."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import urbanflight as uf
from urbanflight import power

sys.path.insert(0, str(Path(__file__).parent))
from power_fixtures import ConstantVelocity, G, RestToRest

RHO = 1.225
A_S1000 = math.pi * 0.1905**2


def ideal_model():
    return power.PowerModel(figure_of_merit=1.0, motor_efficiency=1.0, drag_source="estimate")


def vh_of(thrust_per_rotor, rho=RHO, area=A_S1000):
    return math.sqrt(thrust_per_rotor / (2 * rho * area))


# ---- closed forms --------------------------------------------------------------


def test_hover_induced_velocity_and_power_per_rotor():
    prof = uf.required_power(ConstantVelocity(duration=5.0), model=ideal_model())
    t = 9.5 * G / 8
    np.testing.assert_allclose(prof.induced_velocity_mps, math.sqrt(t / (2 * RHO * A_S1000)), rtol=1e-12)
    np.testing.assert_allclose(prof.ideal_power_w, 8 * t**1.5 / math.sqrt(2 * RHO * A_S1000), rtol=1e-12)
    np.testing.assert_allclose(prof.thrust_n, 9.5 * G, rtol=1e-12)
    assert np.all(prof.regime == power.REGIME_NORMAL)
    # Constant power: the trapezoid is exact.
    assert prof.energy_wh == pytest.approx(prof.power_w[0] * 5.0 / 3600, rel=1e-12)


def test_worked_case_6p8kg_8_rotors():
    # REFERENCE_DATA: T = 8.338 N (g = 9.81), A = 0.11401 m^2, v_h = 5.4638 m/s.
    area_m2 = A_S1000
    assert area_m2 == pytest.approx(0.11401, abs=1e-5)
    assert power.induced_velocity(8.338, 0.0, 0.0, RHO, A_S1000) == pytest.approx(
        5.4638, abs=5e-4
    )  # quoted to ~4 digits


def test_hover_power_scales_as_thrust_to_the_1p5():
    base = uf.required_power(ConstantVelocity(), uf.vehicles.s1000(6.0), model=ideal_model(), t=[0.0])
    for m in (7.0, 9.5, 11.0):
        p = uf.required_power(ConstantVelocity(), uf.vehicles.s1000(m), model=ideal_model(), t=[0.0])
        assert p.ideal_power_w[0] / base.ideal_power_w[0] == pytest.approx((m / 6.0) ** 1.5, rel=1e-12)


@pytest.mark.parametrize("vc", [0.5, 2.0, 5.0, 10.0])
def test_steady_axial_climb_closed_form(vc):
    prof = uf.required_power(ConstantVelocity((0, 0, vc)), model=ideal_model(), t=[0.0, 1.0])
    t = 9.5 * G / 8
    vh = vh_of(t)
    vi = -vc / 2 + math.sqrt(vc**2 / 4 + vh**2)
    np.testing.assert_allclose(prof.sin_alpha, 1.0)
    np.testing.assert_allclose(prof.induced_velocity_mps, vi, rtol=1e-12)
    np.testing.assert_allclose(prof.ideal_power_w, 8 * t * (vc + vi), rtol=1e-12)


@pytest.mark.parametrize("vd", [-14.0, -20.0, -40.0])
def test_steady_fast_descent_is_windmill_brake_closed_form(vd):
    prof = uf.required_power(ConstantVelocity((0, 0, vd)), model=ideal_model(), t=[0.0])
    t = 9.5 * G / 8
    vh = vh_of(t)
    assert vd <= -2 * vh
    vi = -vd / 2 - math.sqrt(vd**2 / 4 - vh**2)
    assert prof.induced_velocity_mps[0] == pytest.approx(vi, rel=1e-9)
    assert prof.regime[0] == power.REGIME_WINDMILL_BRAKE
    assert prof.ideal_power_w[0] == pytest.approx(8 * t * (vd + vi), rel=1e-9)
    assert prof.ideal_power_w[0] < 0  # the air drives the rotors ...
    assert prof.power_w[0] == 0.0  # ... but the battery is not recharged


def test_slow_descent_is_flagged_vortex_ring():
    prof = uf.required_power(ConstantVelocity((0, 0, -4.0)), t=[0.0])
    assert prof.regime[0] == power.REGIME_VORTEX_RING
    assert prof.regime_names == ["vortex_ring"]
    vh = vh_of(9.5 * G / 8)
    assert prof.induced_velocity_mps[0] > vh  # descending into its own wake


@pytest.mark.parametrize("speed", [2.0, 6.0, 12.0, 16.0])
@pytest.mark.parametrize("drag", [0.0, 0.8])
def test_level_forward_flight_is_a_glauert_fixed_point(speed, drag):
    d = {"drag_accel_mps2": [-drag, 0.0, 0.0]}
    prof = uf.required_power(ConstantVelocity((speed, 0, 0)), disturbance=d, model=ideal_model(), t=[0.0])
    tvec = 9.5 * np.array([drag, 0.0, G])
    T = np.linalg.norm(tvec)
    sa = tvec[0] / T
    assert prof.sin_alpha[0] == pytest.approx(sa, rel=1e-12, abs=1e-15)
    vh = vh_of(T / 8)
    vi = prof.induced_velocity_mps[0]
    rhs = vh**2 / math.hypot(speed * math.sqrt(1 - sa**2), speed * sa + vi)
    assert vi == pytest.approx(rhs, rel=1e-12)
    assert prof.ideal_power_w[0] == pytest.approx(9.5 * drag * speed + T * vi, rel=1e-12)


def test_accelerate_decelerate_move_assembles_eq28_and_energy_converges():
    traj = RestToRest(length_m=80.0, duration=16.0)
    wind = {"wind_mps": [-2.0, 1.0, 0.0], "drag_accel_mps2": [0.3, -0.1, 0.0]}
    prof = uf.required_power(traj, disturbance=wind, model=ideal_model())
    s = traj.sample(prof.time)
    tvec = 9.5 * (s.acceleration + np.array([0, 0, G]) - np.array([0.3, -0.1, 0.0]))
    va = s.velocity - np.array([-2.0, 1.0, 0.0])
    T = np.linalg.norm(tvec, axis=1)
    V = np.linalg.norm(va, axis=1)
    sa = np.einsum("ij,ij->i", tvec, va) / (T * V)
    vi = power.induced_velocity(T / 8, V, sa, RHO, A_S1000)
    np.testing.assert_allclose(prof.thrust_n, T, rtol=1e-12)
    np.testing.assert_allclose(prof.induced_velocity_mps, vi, rtol=1e-12)
    np.testing.assert_allclose(prof.ideal_power_w, np.einsum("ij,ij->i", tvec, va) + T * vi, rtol=1e-10)
    # Energy converges with sampling (trapezoid, at least second order). Beyond ~80 samples
    # the error (< 1e-6 relative) is set by the slope kinks at regime blends, not by h^2.
    e = [
        uf.required_power(traj, disturbance=wind, t=np.linspace(0, 16, n), model=ideal_model()).energy_wh
        for n in (6, 11, 21, 41, 40001)
    ]
    err = [abs(x - e[-1]) for x in e[:-1]]
    assert err[0] > err[1] > err[2] > err[3]
    assert err[1] / err[3] > 16.0  # two halvings of the step
    assert err[3] < 1e-5 * e[-1]


def test_default_sampling_is_dense_over_the_duration():
    prof = uf.required_power(RestToRest(duration=7.3))
    assert prof.time[0] == 0.0
    assert prof.time[-1] == pytest.approx(7.3)
    assert len(prof.time) >= 731
    assert prof.time_to_go_s == pytest.approx(7.3)
    assert prof.peak_power_w == pytest.approx(prof.power_w.max())
    assert prof.current_power_w == prof.power_w[0]
    assert prof.energy_to_go_wh == prof.energy_wh


def test_s1000_preset_hover_within_5_percent_of_calibration_target():
    prof = uf.required_power(ConstantVelocity(), uf.vehicles.s1000(9.5), t=[0.0])
    assert prof.power_w[0] == pytest.approx(1500.0, rel=0.05)
    m = power.PowerModel.s1000()
    assert m.figure_of_merit * m.motor_efficiency == pytest.approx(0.40, abs=0.01)
    m2 = power.PowerModel.s1000(hover_power_target_w=1300.0)
    p2 = uf.required_power(ConstantVelocity(), uf.vehicles.s1000(9.5), t=[0.0], model=m2)
    assert p2.power_w[0] == pytest.approx(1300.0, rel=1e-9)


def test_disturbance_extrapolated_in_forward_time_from_dict_object_or_class():
    d = {"time_s": 3.0, "wind_mps": [1.0, 0.0, 0.0], "wind_rate_mps2": [0.5, 0.0, 0.0]}

    class Est:
        time_s = 3.0
        wind_mps = np.array([1.0, 0.0, 0.0])
        wind_rate_mps2 = np.array([0.5, 0.0, 0.0])

    traj = ConstantVelocity((4.0, 0, 0))
    t = np.array([0.0, 2.0, 4.0])
    for dist in (d, Est(), power.as_disturbance(d)):
        prof = uf.required_power(traj, disturbance=dist, t=t)
        # The plan starts at the estimate's time: w(tau) = w + (tau - t0) w_dot, tau - t0 = t.
        np.testing.assert_allclose(prof.airspeed_mps, np.abs(4.0 - (1.0 + 0.5 * t)), atol=1e-12)
    later = uf.required_power(traj, disturbance=d, t=t, start_time_s=5.0)
    np.testing.assert_allclose(later.airspeed_mps, np.abs(4.0 - (1.0 + 0.5 * (t + 2.0))), atol=1e-12)


# ---- the induced-velocity solver against an independent root finder -----------


def physical_root_numpy(T, V, s, rho, A):
    """Physical root of eq. (26) by numpy.roots and the momentum-theory conditions."""
    c = T / (2 * rho * A)
    roots = np.roots([1.0, 2 * V * s, V * V, 0.0, -c * c])
    real = roots[np.abs(roots.imag) <= 1e-7 * max(1.0, np.abs(roots).max())].real
    pos = np.sort(real[real > 0])
    vz = V * s
    if vz >= 0:
        # Inflow into the disc: the positive root is unique.
        assert len(pos) == 1, (T, V, s, pos)
        return pos[0]
    # Descent: the windmill-brake branch, the smallest positive root, where the momentum
    # balance v_i |U| = c is stable (|U| v_i increasing in v_i).
    vi = pos[0]
    vx2 = V * V * (1 - s * s)
    slope = 2 * vi * (vx2 + (vz + vi) ** 2) + 2 * vi * vi * (vz + vi)
    assert slope > 0
    return vi


def test_solver_agrees_with_numpy_roots_on_10000_momentum_valid_cases():
    rng = np.random.default_rng(7)
    rows = []
    while len(rows) < 10000:
        T = rng.uniform(0.05, 60.0)
        rho = rng.uniform(0.9, 1.3)
        A = rng.uniform(0.005, 0.5)
        V = rng.uniform(0.0, 40.0) if rng.random() < 0.8 else rng.uniform(0.0, 3.0)
        s = rng.uniform(-1.0, 1.0)
        vh = math.sqrt(T / (2 * rho * A))
        mx, mz = V * math.sqrt(1 - s * s) / vh, V * s / vh
        # Momentum-valid: climb/forward (mz >= 0), windmill beyond the blend (mz <= -2.5),
        # or descent with enough edgewise flow (mx >= 1).
        if mz >= 0 or mz <= -2.5 or mx >= 1.0:
            rows.append((T, V, s, rho, A))
    rows = np.array(rows)
    vi, regime = power.induced_velocity(*rows.T, return_regime=True)
    ref = np.array([physical_root_numpy(*r) for r in rows])
    np.testing.assert_allclose(vi, ref, rtol=1e-7)
    assert np.all(regime != power.REGIME_VORTEX_RING)
    # The largest root is not always the physical one (ERRATA 11).
    assert np.sum(rows[:, 1] * rows[:, 2] < 0) > 1000


def test_largest_root_differs_from_physical_in_windmill_brake():
    T, V, s = 10.0, 30.0, -1.0
    c = T / (2 * RHO * A_S1000)
    roots = np.roots([1.0, 2 * V * s, V * V, 0.0, -c * c])
    largest = roots[np.abs(roots.imag) < 1e-9].real.max()
    vi = power.induced_velocity(T, V, s, RHO, A_S1000)
    assert vi < 0.5 * largest
    assert vi == pytest.approx(physical_root_numpy(T, V, s, RHO, A_S1000), rel=1e-9)


@pytest.mark.parametrize("vx_over_vh", [0.0, 0.2, 0.5, 0.7, 0.9, 1.2])
def test_continuous_across_regime_boundaries(vx_over_vh):
    T = 11.6
    vh = vh_of(T)
    for centre, tol in ((0.0, 1e-3), (-2.0, 4e-3), (-2.5, 1e-3)):
        # Dense sweep of V sin(alpha) through the boundary at fixed edgewise speed,
        # step 1e-5 v_h. Tolerance on |delta v_i| / v_h: 1e-3, except 4e-3 at -2 v_h where
        # the windmill root has a square-root branch point (change ~ sqrt(step)).
        vz = vh * np.linspace(centre - 0.05, centre + 0.05, 10001)
        vx = vx_over_vh * vh
        V = np.hypot(vx, vz)
        s = np.divide(vz, V, out=np.zeros_like(vz), where=V > 0)
        vi = power.induced_velocity(T, V, s, RHO, A_S1000)
        assert np.max(np.abs(np.diff(vi))) / vh < tol, (centre, vx_over_vh)


def test_never_nan_or_inf_for_finite_input():
    thrust = np.array([0.0, 5e-324, 1e-300, 1e-8, 1.0, 11.6, 1e6, 1e100, 1e300])
    speed = np.array([0.0, 5e-324, 1e-300, 1e-3, 5.0, 1e3, 1e100, 1e300])
    sins = np.linspace(-1, 1, 41)
    T, V, S = np.meshgrid(thrust, speed, sins, indexing="ij")
    for rho, area in ((RHO, A_S1000), (1e-3, 1e-3), (1e3, 1e3)):
        vi = power.induced_velocity(T, V, S, rho, area)
        assert vi.shape == T.shape
        assert np.all(np.isfinite(vi))
        assert np.all(vi >= 0)
    assert power.induced_velocity(0.0, 10.0, 0.3, RHO, A_S1000) == 0.0


def test_induced_velocity_broadcasts():
    vi = power.induced_velocity(np.array([[5.0], [10.0]]), np.array([0.0, 5.0, 10.0]), 0.0, RHO, A_S1000)
    assert vi.shape == (2, 3)
    assert isinstance(power.induced_velocity(5.0, 0.0, 0.0, RHO, A_S1000), float)


# ---- battery -------------------------------------------------------------------


def test_battery_check_reports_needed_available_margin():
    bat = power.Battery(cells=6, capacity_mah=15000, usable_fraction=0.8, reserve_fraction=0.25)
    assert bat.nominal_energy_wh == pytest.approx(333.0)
    assert bat.available_energy_wh == pytest.approx(333.0 * 0.8 * 0.75)
    prof = uf.required_power(RestToRest(length_m=200.0, duration=60.0))
    v = power.battery_check(prof, bat)
    assert v.energy_needed_wh == pytest.approx(prof.energy_wh)
    assert v.energy_available_wh == pytest.approx(bat.available_energy_wh)
    assert v.margin_wh == pytest.approx(v.energy_available_wh - v.energy_needed_wh)
    assert v.ok
    assert bool(v)
    long = uf.required_power(ConstantVelocity(duration=3600.0))
    assert not power.battery_check(long, bat).ok


def test_hover_endurance_of_the_s1000():
    # 6S x 3.7 V x 15 Ah = 333 Wh over the calibrated 1500 W: 13.3 min with the whole pack
    # (DJI quotes ~15 min; both figures are uncertain, docs/power.md).
    bat = power.Battery(cells=6, capacity_mah=15000, usable_fraction=1.0, reserve_fraction=0.0)
    h = power.hover_endurance(uf.vehicles.s1000(), bat, takeoff_mass_kg=9.5)
    assert h.hover_power_w == pytest.approx(1500.0, rel=1e-9)
    assert h.endurance_min == pytest.approx(13.32, abs=0.01)
    h11 = power.hover_endurance(uf.vehicles.s1000(), bat, takeoff_mass_kg=11.0)
    assert h11.endurance_s < h.endurance_s


# ---- bad input -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((1.0, 1.0, 0.0, 0.0, 0.1), "rho_kgm3"),
        ((1.0, 1.0, 0.0, -1.0, 0.1), "rho_kgm3"),
        ((1.0, 1.0, 0.0, RHO, 0.0), "disc_area_m2"),
        ((1.0, 1.0, 0.0, RHO, -0.1), "disc_area_m2"),
        ((float("nan"), 1.0, 0.0, RHO, 0.1), "thrust_n"),
        ((float("inf"), 1.0, 0.0, RHO, 0.1), "thrust_n"),
        ((-1.0, 1.0, 0.0, RHO, 0.1), "thrust_n"),
        ((1.0, float("inf"), 0.0, RHO, 0.1), "airspeed_mps"),
        ((1.0, -2.0, 0.0, RHO, 0.1), "airspeed_mps"),
        ((1.0, 1.0, 1.5, RHO, 0.1), "sin_alpha"),
    ],
)
def test_induced_velocity_bad_input_names_field(args, field):
    with pytest.raises(uf.InvalidInputError, match=field):
        power.induced_velocity(*args)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"air_density_kgm3": 0.0}, "air_density_kgm3"),
        ({"figure_of_merit": 0.0}, "figure_of_merit"),
        ({"motor_efficiency": -0.5}, "motor_efficiency"),
        ({"motor_efficiency": 1.2}, "motor_efficiency"),
        ({"figure_of_merit": 1.01}, "figure_of_merit"),
        ({"profile_power_w": -1.0}, "profile_power_w"),
    ],
)
def test_power_model_bad_input_names_field(kwargs, field):
    with pytest.raises(uf.InvalidInputError, match=field):
        power.PowerModel(**kwargs)
    m = power.PowerModel.s1000()
    for k, v in kwargs.items():
        setattr(m, k, v)
    with pytest.raises(uf.InvalidInputError, match=field):
        uf.required_power(ConstantVelocity(), model=m)


def test_required_power_bad_vehicle_names_field():
    v = uf.vehicles.s1000()
    v.set_rotors(np.array([[0.5, 0, 0], [-0.5, 0, 0]]), np.array([1, -1]), np.array([0.19]))
    with pytest.raises(uf.InvalidInputError, match="rotor_count"):
        uf.required_power(ConstantVelocity(), v)
    v = uf.vehicles.s1000()
    v.set_rotors(v.rotor_positions_m, v.rotor_spin, np.array([0.0]))
    with pytest.raises(uf.InvalidInputError, match="radius_m"):
        uf.required_power(ConstantVelocity(), v)
    v = uf.vehicles.s1000()
    v.mass_kg = -1.0
    with pytest.raises(uf.InvalidInputError, match="mass_kg"):
        uf.required_power(ConstantVelocity(), v)


def test_required_power_bad_trajectory_names_field():
    with pytest.raises(uf.InvalidInputError, match="duration"):
        uf.required_power(ConstantVelocity(duration=0.0))
    with pytest.raises(uf.InvalidInputError, match="empty"):
        uf.required_power(ConstantVelocity(), t=[])
    with pytest.raises(uf.InvalidInputError, match="trajectory"):
        uf.required_power(None)

    class NanVelocity(ConstantVelocity):
        def sample(self, t):
            s = super().sample(t)
            s.velocity[1, 0] = np.nan
            return s

    with pytest.raises(uf.InvalidInputError, match=r"velocity_mps\[1\]"):
        uf.required_power(NanVelocity(), t=[0.0, 1.0, 2.0])
    with pytest.raises(uf.InvalidInputError, match="time_s"):
        uf.required_power(ConstantVelocity(), t=[0.0, 2.0, 1.0])
    with pytest.raises(uf.InvalidInputError, match="wind_mps"):
        uf.required_power(ConstantVelocity(), disturbance={"wind_mps": [1.0, np.inf, 0]})
    with pytest.raises(uf.InvalidInputError, match="disturbance"):
        uf.required_power(ConstantVelocity(), disturbance={"wind": [1.0, 0, 0]})


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"cells": 0}, "cells"),
        ({"capacity_mah": 0.0}, "capacity_mah"),
        ({"usable_fraction": 1.5}, "usable_fraction"),
        ({"reserve_fraction": 1.0}, "reserve_fraction"),
        ({"state_of_charge": -0.1}, "state_of_charge"),
        ({"cell_voltage_v": 0.0}, "cell_voltage_v"),
    ],
)
def test_battery_bad_input_names_field(kwargs, field):
    with pytest.raises(uf.InvalidInputError, match=field):
        power.Battery(**kwargs)


def test_top_level_exports():
    assert uf.required_power is power.required_power
    for name in ("required_power", "power"):
        assert name in uf.__all__
    assert power.REGIME_NAMES == ("normal", "vortex_ring", "windmill_brake")
