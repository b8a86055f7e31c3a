"""Python API of the simulation core: presets, Multirotor, attitude conversions, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import urbanflight as uf


@pytest.mark.parametrize("factory", [uf.vehicles.s1000, uf.vehicles.hexacopter, uf.vehicles.quadrotor])
def test_presets_expose_mass_inertia_and_rotor_count(factory):
    v = factory()
    assert v.mass_kg > 0
    j = np.asarray(v.inertia_kgm2)
    assert j.shape == (3, 3)
    assert np.all(np.linalg.eigvalsh(j) > 0)
    assert v.rotor_count == v.rotor_positions_m.shape[0] >= 4
    v.validate()


def test_s1000_is_an_octocopter():
    v = uf.vehicles.s1000()
    assert v.rotor_count == 8
    assert np.allclose(np.linalg.norm(v.rotor_positions_m[:, :2], axis=1), 0.5225)


def test_hover_holds_from_python():
    sim = uf.Multirotor(uf.vehicles.s1000(), dt_s=0.001)
    sim.reset([0.0, 0.0, 20.0])
    sim.step(sim.hover_thrust_n, steps=5000)
    s = sim.state
    assert s.time == pytest.approx(5.0)
    assert np.linalg.norm(s.position - [0, 0, 20]) < 1e-9
    assert s.quaternion.shape == (4,)
    assert s.euler.shape == (3,)
    assert s.body_rate.shape == (3,)
    assert s.rotor_thrust_n.shape == (8,)


def test_free_fall_terminal_speed_from_python():
    v = uf.vehicles.s1000()
    sim = uf.Multirotor(v)
    sim.reset([0, 0, 1000], rotor_thrust_n=np.zeros(8))
    sim.step(np.zeros(8), steps=20000)
    vt = math.sqrt(v.mass_kg * 9.80665 / v.drag_coeff_n_per_mps2[2])
    assert -sim.state.velocity[2] == pytest.approx(vt, rel=0.005)


def test_constant_wind_drift_is_downwind():
    wind = uf.wind.Constant([5.0, 0.0, 0.0])
    sim = uf.Multirotor(uf.vehicles.s1000(), wind=wind)
    sim.reset([0, 0, 30])
    sim.step(sim.hover_thrust_n, steps=2000)
    assert sim.state.position[0] > 0.5
    assert abs(sim.state.position[1]) < 0.05 * sim.state.position[0]


def test_euler_quaternion_round_trip_and_rate_matrix():
    rng = np.random.default_rng(0)
    for _ in range(200):
        e = np.array([rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3)])
        q = uf.rotation.quaternion_from_euler(e)
        assert np.allclose(uf.rotation.euler_from_quaternion(q), e, atol=1e-9)
        r = uf.rotation.rotation_from_euler(e)
        assert np.allclose(uf.rotation.euler_from_rotation(r), e, atol=1e-9)
        h = uf.rotation.euler_rate_matrix(e) @ uf.rotation.euler_rate_matrix_inverse(e)
        assert np.allclose(h, np.eye(3), atol=1e-12)


@pytest.mark.parametrize("dt", [0.0, -1e-3, 5.0, float("nan")])
def test_bad_time_step_raises_naming_dt(dt):
    with pytest.raises(uf.InvalidInputError, match="dt_s"):
        uf.Multirotor(uf.vehicles.s1000(), dt_s=dt)


def test_nan_rotor_command_raises_and_keeps_state():
    sim = uf.Multirotor(uf.vehicles.s1000())
    cmd = np.array(sim.hover_thrust_n)
    cmd[2] = np.nan
    with pytest.raises(uf.InvalidInputError, match=r"rotor_thrust_cmd_n\[2\]"):
        sim.step(cmd)
    assert sim.state.time == 0.0


def test_wrong_command_length_raises():
    sim = uf.Multirotor(uf.vehicles.s1000())
    with pytest.raises(uf.InvalidInputError, match="rotor_thrust_cmd_n"):
        sim.step(np.ones(4))


def test_bad_reset_position_raises():
    sim = uf.Multirotor(uf.vehicles.s1000())
    with pytest.raises(uf.InvalidInputError, match="position"):
        sim.reset([0.0, np.inf, 1.0])
    with pytest.raises(uf.InvalidInputError, match="position"):
        sim.reset([0.0, 1.0])


def test_bad_vehicles_raise_naming_the_field():
    v = uf.vehicles.s1000()
    v.inertia_kgm2 = np.diag([0.3, -0.3, 0.5])
    with pytest.raises(uf.InvalidInputError, match="inertia_kgm2"):
        v.validate()
    with pytest.raises(uf.InvalidInputError, match="inertia_kgm2"):
        uf.Multirotor(v)
    q = uf.vehicles.quadrotor()
    q.set_rotors(q.rotor_positions_m[:2], q.rotor_spin[:2], q.rotor_radius_m[:2])
    with pytest.raises(uf.InvalidInputError, match="rotor_count"):
        q.validate()
    h = uf.vehicles.hexacopter()
    pos = h.rotor_positions_m
    pos[1] = pos[0]
    h.set_rotors(pos, h.rotor_spin, h.rotor_radius_m)
    with pytest.raises(uf.InvalidInputError, match="coincides"):
        h.validate()
    s = uf.vehicles.s1000()
    s.set_rotors(s.rotor_positions_m, np.ones(8, dtype=int), s.rotor_radius_m)
    with pytest.raises(uf.InvalidInputError, match="yaw"):
        s.validate()
    m = uf.vehicles.s1000()
    m.mass_kg = float("nan")
    with pytest.raises(ValueError, match="mass_kg"):
        m.validate()


def test_allocator_reproduces_wrench_and_survives_a_failed_rotor():
    v = uf.vehicles.s1000()
    alloc = uf.ControlAllocator(v)
    r = alloc.step(v.mass_kg * 9.80665, [0.5, -0.2, 0.1])
    assert not r.saturated
    assert np.allclose(r.unallocated, 0.0, atol=1e-9)
    assert alloc.set_rotor_failed(2)
    r = alloc.step(v.mass_kg * 9.80665, [0.0, 0.0, 0.0])
    assert r.rotor_thrust_n[2] == 0.0
    assert np.allclose(r.unallocated, 0.0, atol=1e-9)
    with pytest.raises(uf.InvalidInputError):
        alloc.set_rotor_failed(11)
    with pytest.raises(uf.InvalidInputError, match="finite"):
        alloc.step(float("nan"), [0, 0, 0])
