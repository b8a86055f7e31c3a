"""The user-facing outputs of a mission (docs/mission.md, "Outputs"): flight.mcap read back with
the mcap reader, flight.html in headless Chromium, SVG/PDF figures, unit-suffixed log columns,
power.csv, the PX4 setpoint CSV, the progress bar and the printed summary."""

from __future__ import annotations

import html as html_mod
import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
import pytest
import tqdm
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from mission_fixtures import short_scenario
from scipy.spatial.transform import Rotation

from urbanflight import frames, mission, power
from urbanflight._core import InvalidInputError
from urbanflight.cli import format_summary_value, main
from urbanflight.mission import figures
from urbanflight.mission import scenario as scenario_mod
from urbanflight.mission.columns import SIGNALS, log_columns
from urbanflight.mission.flight_view import flight_figure
from urbanflight.mission.flown import flown_power, reference_samples
from urbanflight.mission.mcap_log import JSON_TOPICS, PROTOBUF_TOPICS
from urbanflight.mission.run import build_vehicle


@pytest.fixture(scope="module")
def run():
    return mission.run_mission(short_scenario())


@pytest.fixture(scope="module")
def written(run, tmp_path_factory):
    out = tmp_path_factory.mktemp("flight")
    paths = mission.write_outputs(run, out, figures=False)
    return out, paths


# ---------------------------------------------------------------- flight.mcap


def _read_mcap(path):

    with Path(path).open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        msgs = {}
        for _schema, channel, message, decoded in reader.iter_decoded_messages(
            topics=["/vehicle/pose", "/scene", "/planned_path", "/tf"]
        ):
            msgs.setdefault(channel.topic, []).append((message.log_time, decoded))
        fh.seek(0)
        reader = make_reader(fh)
        for _schema, channel, message in reader.iter_messages(topics=["/wind", "/power", "/rotors"]):
            msgs.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    return summary, msgs


def test_mcap_schemas_topics_and_counts_over_the_flight(run, written):

    _out, paths = written
    summary, _msgs = _read_mcap(paths["mcap"])
    channels = {c.topic: c for c in summary.channels.values()}
    assert set(channels) == set(PROTOBUF_TOPICS) | set(JSON_TOPICS)
    for topic, name in PROTOBUF_TOPICS.items():
        ch = channels[topic]
        assert ch.message_encoding == "protobuf"
        assert summary.schemas[ch.schema_id].name == name
        assert summary.schemas[ch.schema_id].encoding == "protobuf"
    for topic, (name, _) in JSON_TOPICS.items():
        ch = channels[topic]
        assert ch.message_encoding == "json"
        assert summary.schemas[ch.schema_id].encoding == "jsonschema"
        assert json.loads(summary.schemas[ch.schema_id].data)["title"] == name
    counts = summary.statistics.channel_message_counts
    n = len(run.log["time"])
    by_topic = {channels[t].topic: counts[channels[t].id] for t in channels}
    for topic in ("/vehicle/pose", "/reference/pose", "/tf", *JSON_TOPICS):
        assert by_topic[topic] == n, topic
    assert by_topic["/scene"] == 1
    assert by_topic["/planned_path"] == len(run.plans)
    # The whole flight, at >= 50 Hz.
    t_end_ns = int(round(run.log["time"][-1] * 1e9))
    assert summary.statistics.message_start_time == 0
    assert summary.statistics.message_end_time == t_end_ns
    span_s = t_end_ns / 1e9
    assert span_s > 10.0
    assert (n - 1) / span_s >= 50.0


def test_mcap_messages_carry_the_run(run, written):
    _out, paths = written
    _, msgs = _read_mcap(paths["mcap"])
    log = run.log
    poses = msgs["/vehicle/pose"]
    for k in (0, len(poses) // 2, len(poses) - 1):
        t_ns, m = poses[k]
        assert t_ns == int(round(log["time"][k] * 1e9))
        assert m.frame_id == "world"
        np.testing.assert_allclose(
            [m.pose.position.x, m.pose.position.y, m.pose.position.z], log["position"][k]
        )
        q = m.pose.orientation
        # The attitude against scipy's ZYX Euler (intrinsic yaw, pitch, roll) of the logged angles.
        r_log = Rotation.from_euler("ZYX", log["euler"][k][::-1])
        assert (Rotation.from_quat([q.x, q.y, q.z, q.w]) * r_log.inv()).magnitude() < 1e-9
    tf = msgs["/tf"][3][1]
    assert tf.parent_frame_id == "world"
    assert tf.child_frame_id == "body"
    scene = msgs["/scene"][0][1]
    ents = {e.id: e for e in scene.entities}
    assert len(ents["buildings"].cubes) == len(run.city)
    assert len(ents["waypoints/original"].spheres) == len(run.waypoints)
    b = np.asarray(run.city.buildings).reshape(-1, 5)[0]
    c = ents["buildings"].cubes[0]
    assert (c.size.x, c.size.y, c.size.z) == pytest.approx((2 * b[2], 2 * b[3], b[4]))
    assert next(m.entities[0].lines[0].points[0].x for _, m in msgs["/planned_path"]) == pytest.approx(
        run.plans[0].trajectory.sample(0.0).position[0][0]
    )
    k = len(msgs["/wind"]) // 3
    wind = msgs["/wind"][k][1]
    np.testing.assert_allclose([wind["truth_mps"][a] for a in "xyz"], log["wind_true"][k])
    rotors = msgs["/rotors"][k][1]["thrust_n"]
    np.testing.assert_allclose([rotors[f"r{i}"] for i in range(len(rotors))], log["rotor_thrust_n"][k])
    power = msgs["/power"][k][1]
    assert power["predicted_w"] == pytest.approx(run.power["power_w"][k])


# ---------------------------------------------------------------- flight.html in Chromium

_HOOK = """<script>window.__uf_problems = [];
(function () {
  function rec(level) {
    var orig = console[level];
    console[level] = function () {
      var text = Array.prototype.map.call(arguments, String).join(" ");
      if (level === "error" || level === "warn" || /^(WARN|ERROR)/.test(text)) window.__uf_problems.push(level + ": " + text);
      if (orig) orig.apply(console, arguments);
    };
  }
  ["error", "warn", "trace", "log"].forEach(rec);
  window.addEventListener("error", function (e) { window.__uf_problems.push("uncaught: " + e.message); });
  window.addEventListener("unhandledrejection", function (e) { window.__uf_problems.push("rejection: " + e.reason); });
})();</script>"""
_REPORT = """<script>window.addEventListener("load", function () { setTimeout(function () {
  var p = document.createElement("pre"); p.id = "uf-report";
  p.textContent = JSON.stringify({problems: window.__uf_problems,
                                  plots: document.querySelectorAll(".js-plotly-plot").length,
                                  gl: document.querySelectorAll(".gl-container canvas, canvas").length});
  document.body.appendChild(p); }, 2000); });</script>"""


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def _browser(args, page, tmp_path):
    cmd = [
        _chromium(),
        "--headless",
        "--no-sandbox",
        "--disable-dev-shm-usage",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--enable-logging=stderr",
        "--v=0",
        "--window-size=1280,900",
        "--virtual-time-budget=20000",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        f"--user-data-dir={tmp_path / 'profile'}",
        *args,
        page.as_uri(),
    ]
    return subprocess.run(cmd, check=False, capture_output=True, text=True, timeout=240)


def _report(html_text, tmp_path, name):
    """Load the page with the console hooks in headless Chromium; the hooks' report and stderr."""
    text = html_text.replace("<head>", "<head>" + _HOOK, 1).replace("</body>", _REPORT + "</body>", 1)
    page = tmp_path / name
    page.write_text(text, encoding="utf-8")
    res = _browser(["--dump-dom"], page, tmp_path)
    m = re.search(r'<pre id="uf-report">(.*?)</pre>', res.stdout, re.DOTALL)
    assert m, f"no report in the dumped DOM; stderr:\n{res.stderr[-3000:]}"

    return json.loads(html_mod.unescape(m.group(1))), res.stderr


@pytest.mark.skipif(
    _chromium() is None, reason="needs Debian's chromium (scripts/setup.sh --test installs it)"
)
def test_flight_html_loads_without_console_errors_and_is_not_blank(written, tmp_path):
    _out, paths = written
    text = Path(paths["html"]).read_text(encoding="utf-8")
    # Self-contained: no external script or style (and the browser below has no network).
    assert not re.search(r"<script[^>]*\bsrc=", text)
    assert not re.search(r"<link[^>]*\bhref=", text)
    # The hooks catch a console error (the oracle works) ...
    bad, _ = _report(
        "<html><head></head><body><script>console.error('boom'); undefined_fn();</script></body></html>",
        tmp_path,
        "bad.html",
    )
    assert any("boom" in p for p in bad["problems"])
    assert any("uncaught" in p for p in bad["problems"])
    # ... and the flight page has none, with its plot and WebGL canvases in place.
    rep, stderr = _report(text, tmp_path, "flight_hooked.html")
    assert rep["problems"] == [], rep["problems"]
    assert rep["plots"] == 1, rep
    assert rep["gl"] >= 1, rep
    assert "Uncaught" not in stderr
    # The screenshot is not blank: pixel variance, and more than the background colour.
    shot = tmp_path / "flight.png"
    res = _browser([f"--screenshot={shot}"], open_path(paths["html"]), tmp_path)
    assert shot.exists(), res.stderr[-3000:]

    img = mpimg.imread(shot)[..., :3]
    assert img.std() > 0.05, img.std()
    gray = img.mean(axis=2)
    assert np.mean(gray < 0.9) > 0.03  # buildings, paths, text: not an empty white page


def open_path(p):

    return Path(p)


def test_flight_figure_holds_the_run(run):

    fig = flight_figure(run)
    names = [tr.name for tr in fig.data]
    for name in (
        "buildings",
        "original waypoints",
        "inserted P-/P+",
        "left out (cut corners)",
        "body x (forward)",
    ):
        assert name in names
    flown = next(tr for tr in fig.data if tr.name == "flown" and tr.showlegend is False)
    np.testing.assert_array_equal(np.asarray(flown.x), run.log["position"][:, 0])
    err = np.linalg.norm(run.log["position"] - run.log["reference_position"], axis=1)
    np.testing.assert_allclose(np.asarray(flown.line.color), err)
    mesh = fig.data[0]  # the buildings' extruded footprints (tests/python/test_building_views.py)
    assert mesh.name == "buildings"
    assert len(np.asarray(mesh.i)) >= 10
    # One animation frame per 0.5 s of flight, the last at the end; the body x axis of a frame
    # points along the rotation's first column.
    assert len(fig.frames) >= run.log["time"][-1] / 0.5
    fr = fig.frames[-1]
    assert float(fr.name) == pytest.approx(run.log["time"][-1], abs=0.05)
    x_axis = fr.data[0]
    d = np.array([x_axis.x[1] - x_axis.x[0], x_axis.y[1] - x_axis.y[0], x_axis.z[1] - x_axis.z[0]])
    r = Rotation.from_euler("ZYX", run.log["euler"][-1][::-1]).as_matrix()
    np.testing.assert_allclose(d / np.linalg.norm(d), r[:, 0], atol=1e-9)


# ---------------------------------------------------------------- figures


def test_svg_and_pdf_figures(run, tmp_path):
    for fmt, magic in (("svg", b"<svg"), ("pdf", b"%PDF")):
        fig = figures.total_thrust(run)
        p = figures.save_figure(fig, tmp_path / f"fig11.{fmt}")
        with Path(p).open("rb") as fh:
            head = fh.read(4096)
        assert magic in head, fmt
    fig = figures.trajectory_3d(run)
    p = figures.save_figure(fig, tmp_path / "fig04.png", dpi=200)

    h, w = mpimg.imread(p).shape[:2]
    assert (w, h) == (9 * 200, int(7.5 * 200))
    with pytest.raises(InvalidInputError, match="figure format"):
        figures.save_figure(fig, tmp_path / "x.jpg")
    with pytest.raises(InvalidInputError, match="dpi"):
        figures.save_figure(fig, tmp_path / "x.png", dpi=5)
    assert not any(f.name.startswith("x.") for f in tmp_path.iterdir())

    plt.close("all")


def test_fig4_draws_path_above_buildings_and_every_marker(run):
    fig = figures.trajectory_3d(run)
    ax = fig.axes[0]
    assert ax.computed_zorder is False
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    boxes = [c for c in ax.collections if c.get_label() == "buildings"]
    markers = [c for c in ax.collections if c.get_label() != "buildings"]
    assert boxes
    assert len(markers) >= 2
    assert lines["flown"].get_zorder() > boxes[0].get_zorder()
    assert lines["reference (replanned)"].get_zorder() > lines["flown"].get_zorder()
    assert lines["reference (replanned)"].get_linestyle() not in ("-", "solid")
    assert min(m.get_zorder() for m in markers) > lines["reference (replanned)"].get_zorder()

    plt.close(fig)


# ---------------------------------------------------------------- logs, power.csv, PX4 setpoints

_UNIT = re.compile(r"_(s|m|mps|mps2|rad|radps|n|nm|w|wh|ps|ps2|ps3|nm_per_rad|nm_per_rad_s|nms_per_rad)$")


def test_log_columns_carry_units(run, written):
    out, paths = written
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    flags = {
        "saturated",
        "wind_observable_x",
        "wind_observable_y",
        "wind_observable_z",
        "air_rate_observable_x",
        "air_rate_observable_y",
        "air_rate_observable_z",
        "gains_identified_altitude",
        "gains_identified_roll",
        "gains_identified_pitch",
        "gains_identified_yaw",
    }
    for name in header:
        assert name in flags or _UNIT.search(name), name
    assert header[0] == "t_s"
    assert {"roll_rad", "pitch_rad", "yaw_rad", "rotor0_thrust_n"} <= set(header)
    names, table = log_columns(dict(run.log))
    assert names == [n for n in header if n not in ("power_w", "energy_wh")]
    k = names.index("roll_rad")
    np.testing.assert_array_equal(table[:, k], run.log["euler"][:, 0])
    npz = np.load(paths["npz"])
    assert set(npz.files) == {SIGNALS[k][0] for k in [*list(run.log), "power_w", "energy_wh"]} | {
        "waypoints_m"
    }


def test_power_csv_flown_power_matches_the_hover_oracle(run, written):
    _out, paths = written
    data = np.genfromtxt(paths["power"], delimiter=",", names=True)
    assert data.dtype.names == ("t_s", "power_w", "energy_wh", "flown_power_w", "flown_energy_wh")
    np.testing.assert_allclose(data["power_w"], run.power["power_w"], rtol=1e-8)
    # Energies: the trapezoid of the power column.
    e = (
        np.concatenate(
            [
                [0.0],
                np.cumsum(
                    0.5 * (data["flown_power_w"][1:] + data["flown_power_w"][:-1]) * np.diff(data["t_s"])
                ),
            ]
        )
        / 3600.0
    )
    np.testing.assert_allclose(data["flown_energy_wh"], e, rtol=1e-6, atol=1e-9)
    # Oracle: a level hover at m g in still air draws the power model's hover power.

    v = build_vehicle(run.scenario)
    n = 50
    fake = type(run)(
        **{
            **run.__dict__,
            "log": {
                "time": np.linspace(0.0, 1.0, n),
                "euler": np.zeros((n, 3)),
                "thrust_n": np.full(n, v.mass_kg * 9.80665),
                "velocity": np.zeros((n, 3)),
                "wind_true": np.zeros((n, 3)),
            },
        }
    )
    fl = flown_power(fake, v)
    hover = power.hover_endurance(v, takeoff_mass_kg=v.mass_kg)
    np.testing.assert_allclose(fl["power_w"], hover.hover_power_w, rtol=1e-9)
    # Flying into a headwind at the same thrust: the airspeed is |v - w|.
    fake.log["wind_true"] = np.tile([-4.0, 0.0, 0.0], (n, 1))
    assert flown_power(fake, v)["airspeed_mps"] == pytest.approx(np.full(n, 4.0))
    # Over the run the flown energy is within 25 % of the prediction for the flown references.
    assert data["flown_energy_wh"][-1] == pytest.approx(run.summary["energy_wh"], rel=0.25)


def test_setpoints_ned_are_the_reference_in_ned(run, written):
    _out, paths = written
    sp = np.genfromtxt(paths["setpoints_ned"], delimiter=",", names=True)
    ref = reference_samples(run)
    k = len(sp) // 2
    # Hand check of the frame change: north = ENU y, east = ENU x, down = -ENU z.
    assert sp["x_north_m"][k] == pytest.approx(ref["position_m"][k, 1], abs=1e-6)
    assert sp["y_east_m"][k] == pytest.approx(ref["position_m"][k, 0], abs=1e-6)
    assert sp["z_down_m"][k] == pytest.approx(-ref["position_m"][k, 2], abs=1e-6)
    # The reference position is the one the closed loop logged.
    np.testing.assert_allclose(
        frames.ned_to_enu(np.column_stack([sp["x_north_m"], sp["y_east_m"], sp["z_down_m"]])),
        run.log["reference_position"],
        atol=1e-5,
    )
    # Velocity setpoints are the derivative of the position ones (central differences).
    t = sp["t_s"]
    dn = np.gradient(sp["x_north_m"], t)
    inner = slice(5, -5)
    assert np.median(np.abs(dn[inner] - sp["vx_north_mps"][inner])) < 0.05
    # Yaw: NED heading = pi/2 - ENU yaw, so the yaw speed is the negated ENU rate.
    yaw = np.unwrap(sp["yaw_ned_rad"])
    assert np.median(np.abs(np.gradient(yaw, t)[inner] - sp["yawspeed_ned_radps"][inner])) < 0.05


# ---------------------------------------------------------------- progress bar, printed summary


def test_progress_bar_total_is_the_planned_time_and_completes(monkeypatch):

    bars = []

    class Recorder(tqdm.tqdm):
        def __init__(self, *a, **kw):
            kw["disable"] = False
            kw["file"] = io.StringIO()
            self.totals = [kw["total"]]
            super().__init__(*a, **kw)
            bars.append(self)

        def refresh(self, *a, **kw):
            self.totals.append(self.total)
            return super().refresh(*a, **kw)

    monkeypatch.setattr(tqdm, "tqdm", Recorder)
    # The short scenario stops at its 12 s limit before its plan ends: the total is the limit.
    res = mission.run_mission(short_scenario(), progress=True)
    # The default mission: its total is the planned time (not the 240 s limit), updated at replans.
    full = mission.run_mission(progress=True)
    for r, bar in zip((res, full), bars):
        first = r.plans[0]
        limit = r.scenario.mission.duration_limit_s
        assert bar.totals[0] == pytest.approx(min(first.t0_s + first.trajectory.duration, limit), abs=0.06)
        # It completes: n = total = the time flown, and the last line drawn says 100 %.
        assert bar.n == bar.total == pytest.approx(r.log["time"][-1], abs=0.06)
        assert "100%" in bar.fp.getvalue().replace("\r", "\n").strip().splitlines()[-1]
    assert len(bars) == 2
    assert bars[1].totals[0] < 0.5 * full.scenario.mission.duration_limit_s


def test_printed_summary_is_rounded(tmp_path, capsys):

    assert format_summary_value("mission_time_s", 59.219999999952684) == "59.22"
    assert format_summary_value("rms_position_error_m", 0.10123456) == "0.101"
    assert format_summary_value("max_replan_time_us", 1234.56) == "1235"
    assert format_summary_value("max_tilt_deg", 22.04999) == "22.0"
    assert format_summary_value("replans", 10) == "10"
    assert format_summary_value("reached_goal", True) == "True"
    p = tmp_path / "short.toml"
    p.write_text(mission.scenario_to_toml(short_scenario()))
    out = tmp_path / "out"
    main(["fly", str(p), "--out", str(out), "--no-figures", "--no-mcap", "--no-html"])
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    for key in ("mission_time_s", "rms_position_error_m", "energy_wh"):
        m = re.search(rf"^\s+{key}\s+(\S+)$", printed, re.MULTILINE)
        assert m, printed
        assert len(m.group(1).split(".")[-1]) <= 3
        assert float(m.group(1)) == pytest.approx(summary[key], abs=5e-3)  # JSON: full precision
    assert not (out / "flight.mcap").exists()
    assert (out / "power.csv").exists()


def test_cli_figure_format_and_dpi(tmp_path):

    p = tmp_path / "short.toml"
    s = short_scenario()
    s.mission.duration_limit_s = 5.0
    p.write_text(mission.scenario_to_toml(s))
    assert main(
        [
            "fly",
            str(p),
            "--out",
            str(tmp_path / "o"),
            "--figure-format",
            "svg",
            "--no-mcap",
            "--no-html",
            "--quiet",
        ]
    ) in (0, 3)
    svgs = sorted(f.name for f in (tmp_path / "o").iterdir() if f.suffix == ".svg")
    assert len(svgs) == len(figures.FIGURES)
    assert not any((tmp_path / "o").glob("*.png"))
    assert main(["fly", str(p), "--out", str(tmp_path / "o2"), "--dpi", "3", "--quiet"]) == 2


def test_toml_loads_through_the_tomli_fallback(tmp_path, monkeypatch):
    """Python < 3.11 reads scenarios with tomli (the same API); here tomllib is swapped for it."""
    tomli = pytest.importorskip("tomli")

    monkeypatch.setattr(scenario_mod, "tomllib", tomli)
    p = tmp_path / "s.toml"
    p.write_text(mission.scenario_to_toml(short_scenario()))
    again = mission.load_scenario(p)
    assert mission.scenario_to_toml(again) == mission.scenario_to_toml(short_scenario())
    p.write_text("[mission\n")
    with pytest.raises(InvalidInputError, match="not valid TOML"):
        mission.load_scenario(p)
    monkeypatch.setattr(scenario_mod, "tomllib", None)
    with pytest.raises(InvalidInputError, match="tomli"):
        mission.load_scenario(p)
