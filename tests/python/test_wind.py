"""Wind fields through the Python API: Dryden spectra against MIL-F-8785C,
urban calibration, grid inputs and errors, sums, shapes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, signal

import urbanflight as uf
from urbanflight import environment, wind


def _mil_psd_temporal(f_hz, sigma, length_m, v_mps, second_order):
    """One-sided temporal PSD [(m/s)^2/Hz] from the spatial MIL PSD: Phi_t(f) = Phi(Omega) 2 pi / V, Omega = 2 pi f / V."""
    om = 2 * np.pi * f_hz / v_mps
    lo = length_m * om
    if second_order:
        phi = sigma**2 * (length_m / np.pi) * (1 + 3 * lo**2) / (1 + lo**2) ** 2
    else:
        phi = sigma**2 * (2 * length_m / np.pi) / (1 + lo**2)
    return phi * 2 * np.pi / v_mps


@pytest.mark.parametrize("second_order", [False, True])
def test_temporal_psd_conversion_integrates_to_sigma_squared(second_order):
    val, _ = integrate.quad(
        lambda f: _mil_psd_temporal(f, 1.3, 40.0, 7.0, second_order), 0, np.inf, limit=500
    )
    assert val == pytest.approx(1.3**2, rel=1e-6)


def test_dryden_welch_psd_within_1db_of_mil_spec():
    v, dt, duration = 50.0, 0.01, 12000.0  # ~110 Welch segments
    d = wind.Dryden(altitude_m=30.0, mean_wind_mps=[v, 0.0, 0.0], seed=3, dt_s=dt)
    t = np.arange(int(duration / dt)) * dt
    rec = d.velocity(t, [0.0, 0.0, 0.0])  # u along east, v north, w up
    fs = 1.0 / dt
    f_lo, f_hi = 10.0 / 327.68, 0.2 * fs / 2  # ~10 / segment length .. 0.2 Nyquist
    edges = np.logspace(np.log10(f_lo), np.log10(f_hi), 13)  # 6 log bins per decade
    worst = 0.0
    for axis in range(3):
        f, pxx = signal.welch(rec[:, axis], fs=fs, nperseg=32768)
        model = _mil_psd_temporal(f, d.sigma_mps[axis], d.length_scale_m[axis], v, axis > 0)
        for a, b in zip(edges[:-1], edges[1:]):
            sel = (f >= a) & (f < b)
            assert sel.sum() >= 1
            err_db = 10 * np.log10(pxx[sel].mean() / model[sel].mean())
            worst = max(worst, abs(err_db))
            assert abs(err_db) < 1.0, (axis, a, b, err_db)
    print(f"worst Dryden PSD error {worst:.2f} dB")


def test_dryden_std_matches_sigma_and_replays_deterministically():
    d = wind.Dryden(
        mean_wind_mps=[20.0, 0.0, 0.0], sigma_mps=[1.0, 2.0, 0.5], length_scale_m=[5.0, 5.0, 5.0], seed=9
    )
    t = np.arange(400000) * 0.001
    a = d.velocity(t, [0, 0, 0])
    np.testing.assert_allclose(a.std(axis=0), [1.0, 2.0, 0.5], rtol=0.05)
    again = d.velocity(t[:1000], [0, 0, 0])  # backward: replays from t = 0
    np.testing.assert_array_equal(again, a[:1000])
    other = wind.Dryden(
        mean_wind_mps=[20.0, 0.0, 0.0], sigma_mps=[1.0, 2.0, 0.5], length_scale_m=[5.0, 5.0, 5.0], seed=9
    )
    np.testing.assert_array_equal(other.velocity(t[:1000], [0, 0, 0]), a[:1000])


def test_dryden_bad_parameter_raises_naming_field():
    with pytest.raises(uf.InvalidInputError, match="dt_s"):
        wind.Dryden(dt_s=-1.0)
    with pytest.raises(uf.InvalidInputError, match="sigma_mps"):
        wind.Dryden(sigma_mps=[1.0, -1.0, 1.0])


def _route():
    wp = np.array(
        [[-200, -120, 20], [120, -120, 20], [120, -40, 25], [-200, -40, 25], [-200, 120, 35], [200, 120, 40]],
        dtype=float,
    )
    pts, s0 = [], 0.0
    ts = []
    for a, b in zip(wp[:-1], wp[1:]):
        n = int(np.linalg.norm(b - a) / 0.25)
        frac = np.arange(n)[:, None] / n
        pts.append(a + (b - a) * frac)
        ts.append((s0 + frac[:, 0] * np.linalg.norm(b - a)) / 10.0)
        s0 += np.linalg.norm(b - a)
    return np.concatenate(ts), np.concatenate(pts)


def test_default_urban_field_along_route_reaches_6mps_and_1p7radps():
    u = wind.Urban()
    t, p = _route()
    assert not u.city.contains(p).any()
    vmax = np.linalg.norm(u.velocity(t, p), axis=1).max()
    omax = np.linalg.norm(u.angular_velocity(t, p), axis=1).max()
    assert 4.5 <= vmax <= 7.5
    assert 1.2 <= omax <= 2.5


def test_urban_city_buildings_and_unknown_parameter():
    u = wind.Urban()
    b = u.city.buildings
    assert b.ndim == 2
    assert b.shape[1] == 5
    assert len(b) > 40
    np.testing.assert_array_equal(environment.default_city().buildings, b)
    assert u.params["reference_speed_mps"] > 0
    with pytest.raises(uf.InvalidInputError, match="no_such_param"):
        wind.Urban(no_such_param=1.0)
    with pytest.raises(uf.InvalidInputError, match="roughness_length_m"):
        wind.Urban(roughness_length_m=-1.0)
    custom = uf.City(np.array([[0.0, 0.0, 10.0, 10.0, 40.0]]))
    assert wind.Urban(city=custom).city.buildings.shape == (1, 5)
    assert uf.City(np.array([[0.0, 0.0, 10.0, 10.0, 40.0]])).contains([0.0, 0.0, 5.0])


def _linear_grid():
    x, y, z = np.linspace(-10, 10, 5), np.linspace(0, 30, 4), np.array([0.0, 5.0, 20.0])
    X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
    return {"x": x, "y": y, "z": z, "u": 0.2 * Y + 1.0, "v": -0.1 * X, "w": 0.05 * X + 0.3 * Z}


def test_grid_reproduces_linear_field_and_curl():
    g = wind.Grid(**_linear_grid())
    p = np.array([[1.0, 2.0, 3.0], [-7.5, 28.0, 19.0]])
    expected = np.column_stack([0.2 * p[:, 1] + 1.0, -0.1 * p[:, 0], 0.05 * p[:, 0] + 0.3 * p[:, 2]])
    np.testing.assert_allclose(g.velocity(0.0, p), expected, atol=1e-12)
    # curl = (dw/dy - dv/dz, du/dz - dw/dx, dv/dx - du/dy) = (0, -0.05, -0.3)
    np.testing.assert_allclose(g.angular_velocity(0.0, p), np.tile([0.0, -0.025, -0.15], (2, 1)), atol=1e-12)


def test_grid_from_npz_and_bad_inputs(tmp_path):
    good = _linear_grid()
    path = tmp_path / "good.npz"
    np.savez(path, **good)
    g = wind.Grid.from_npz(path)
    assert g.shape == (5, 4, 3)
    bad = dict(good)
    del bad["w"]
    np.savez(tmp_path / "missing.npz", **bad)
    with pytest.raises(uf.InvalidInputError, match="w"):
        wind.Grid.from_npz(tmp_path / "missing.npz")
    bad = dict(good, v=good["v"][:, :, :2])
    np.savez(tmp_path / "shape.npz", **bad)
    with pytest.raises(uf.InvalidInputError, match="v: has shape"):
        wind.Grid.from_npz(tmp_path / "shape.npz")
    bad = dict(good, y=good["y"][::-1].copy())
    np.savez(tmp_path / "mono.npz", **bad)
    with pytest.raises(uf.InvalidInputError, match=r"y\[1\].*increasing"):
        wind.Grid.from_npz(tmp_path / "mono.npz")
    (tmp_path / "junk.npz").write_text("not a zip")
    with pytest.raises(uf.InvalidInputError, match="npz"):
        wind.Grid.from_npz(tmp_path / "junk.npz")
    with pytest.raises(FileNotFoundError):
        wind.Grid.from_npz(tmp_path / "absent.npz")
    u = good["u"].copy()
    u[0, 0, 0] = np.nan
    with pytest.raises(uf.InvalidInputError, match="u"):
        wind.Grid(**dict(good, u=u))
    with pytest.raises(uf.InvalidInputError, match="x: has 1 nodes"):
        wind.Grid(**dict(good, x=good["x"][:1], u=good["u"][:1], v=good["v"][:1], w=good["w"][:1]))


def test_sum_adds_fields_and_keeps_them_alive():
    s = wind.Sum(
        wind.Constant([1.0, 2.0, 3.0], [0.0, 0.0, 0.5]), wind.Constant([0.5, 0.0, 0.0]), wind.Urban()
    )
    p = np.array([0.0, -40.0, 25.0])
    expected = np.array([1.5, 2.0, 3.0]) + wind.Urban().velocity(1.0, p)
    np.testing.assert_allclose(s.velocity(1.0, p), expected, atol=1e-12)
    assert len(s.fields) == 3
    with pytest.raises(uf.InvalidInputError, match="fields\\[0\\]"):
        wind.Sum("not a field")


def test_constant_and_shapes():
    c = wind.Constant([1.0, -2.0, 0.5])
    assert c.velocity(0.0, [0.0, 0.0, 0.0]).shape == (3,)
    out = c.velocity(np.arange(4.0), np.zeros((4, 3)))
    assert out.shape == (4, 3)
    np.testing.assert_array_equal(out, np.tile([1.0, -2.0, 0.5], (4, 1)))
    assert wind.Urban().angular_velocity(0.0, np.zeros((7, 3))).shape == (7, 3)


@pytest.mark.parametrize(
    "field",
    [
        wind.Constant([1, 0, 0]),
        wind.Dryden(),
        wind.Urban(),
        wind.Grid(**_linear_grid()),
        wind.Sum(wind.Urban(), wind.Dryden()),
    ],
)
def test_multirotor_accepts_every_field(field):
    m = uf.Multirotor(uf.vehicles.s1000(), wind=field)
    assert m.wind is field
