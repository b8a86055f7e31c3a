"""flight.mcap beyond `urbanflight fly` (docs/mission.md, "flight.mcap"): a `track()` run
(`track(..., mcap=path)`, `write_tracking_mcap`) and the runs of `urbanflight montecarlo
--record`, read back with the MCAP project's reader: the same topics and schemas as a mission,
message counts and rates over the whole flight, and the values against the in-memory result
(the TrackingResult's arrays; the campaign record's summary and a replay of the run)."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from scipy.spatial.transform import Rotation

import urbanflight as uf
from urbanflight import mission
from urbanflight import montecarlo as mc
from urbanflight._core import InvalidInputError
from urbanflight.cli import main
from urbanflight.mission.mcap_log import JSON_TOPICS, PROTOBUF_TOPICS, TRACK_RATE_HZ, write_tracking_mcap


def _read(path):

    with Path(path).open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        msgs = {}
        for _, channel, message, decoded in reader.iter_decoded_messages(
            topics=["/vehicle/pose", "/reference/pose", "/scene", "/planned_path", "/tf"]
        ):
            msgs.setdefault(channel.topic, []).append((message.log_time, decoded))
        fh.seek(0)
        for _, channel, message in make_reader(fh).iter_messages(topics=list(JSON_TOPICS)):
            msgs.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    return summary, msgs


def _check_schemas_and_counts(summary, n):
    """Every topic of a mission's flight.mcap with its schema; n messages on each per-sample topic."""
    channels = {c.topic: c for c in summary.channels.values()}
    assert set(channels) == set(PROTOBUF_TOPICS) | set(JSON_TOPICS)
    for topic, name in PROTOBUF_TOPICS.items():
        ch = channels[topic]
        assert ch.message_encoding == "protobuf"
        assert summary.schemas[ch.schema_id].name == name
    for topic, (name, _) in JSON_TOPICS.items():
        ch = channels[topic]
        assert ch.message_encoding == "json"
        assert json.loads(summary.schemas[ch.schema_id].data)["title"] == name
    counts = {t: summary.statistics.channel_message_counts[c.id] for t, c in channels.items()}
    for topic in ("/vehicle/pose", "/reference/pose", "/tf", *JSON_TOPICS):
        assert counts[topic] == n, topic
    return counts


def _rate_over_the_flight(msgs, topic, t_end_s):
    """The smallest message rate over any 1 s window of [0, t_end] (so: the whole flight)."""
    t = np.array([k for k, _ in msgs[topic]]) / 1e9
    assert t[0] == 0.0
    assert t[-1] == pytest.approx(t_end_s, abs=1e-9)
    starts = np.arange(0.0, max(t_end_s - 1.0, 0.0) + 1e-9, 0.25)
    return min(np.count_nonzero((t >= a) & (t < a + 1.0)) for a in starts)


# ---------------------------------------------------------------- track()


@pytest.fixture(scope="module")
def tracked(tmp_path_factory):
    wp = np.array([[-190.0, -125.0, 25.0], [-120.0, -120.0, 25.0], [-120.0, -80.0, 28.0]])
    traj = uf.plan(wp)
    wind = uf.wind.Urban()
    path = tmp_path_factory.mktemp("track") / "flight.mcap"
    res = uf.track(traj, wind=wind, mcap=path)
    return traj, wind, res, path, wp


def test_track_mcap_topics_counts_and_rate(tracked):
    traj, _, res, path, _ = tracked
    summary, msgs = _read(path)
    # 1 kHz log kept at TRACK_RATE_HZ: every 10th sample, and the last.
    n_all = len(res.time)
    step = int(round(1.0 / (TRACK_RATE_HZ * (res.time[1] - res.time[0]))))
    n = len(range(0, n_all, step)) + (0 if (n_all - 1) % step == 0 else 1)
    counts = _check_schemas_and_counts(summary, n)
    assert counts["/scene"] == 1
    assert counts["/planned_path"] == 1
    t_end = float(res.time[-1])
    assert t_end >= traj.duration - (res.time[1] - res.time[0])  # the whole trajectory was flown
    assert summary.statistics.message_end_time == int(round(t_end * 1e9))
    for topic in ("/vehicle/pose", "/power", "/rotors"):
        assert _rate_over_the_flight(msgs, topic, t_end) >= 50


def test_track_mcap_values_are_the_run(tracked):
    traj, wind, res, path, wp = tracked
    _, msgs = _read(path)
    t_ns = [k for k, _ in msgs["/vehicle/pose"]]
    # (MCAP stamps are whole nanoseconds: a logged time is matched within one.)
    idx = np.searchsorted(res.time, np.array(t_ns) / 1e9 - 1e-9)
    np.testing.assert_allclose(res.time[idx], np.array(t_ns) / 1e9, atol=1e-9)
    for j in (0, len(idx) // 2, len(idx) - 1):
        m, k = msgs["/vehicle/pose"][j][1], idx[j]
        np.testing.assert_allclose([m.pose.position.x, m.pose.position.y, m.pose.position.z], res.position[k])
        q = m.pose.orientation
        r_log = Rotation.from_euler("ZYX", res.euler[k][::-1])  # scipy's ZYX of the logged angles
        assert (Rotation.from_quat([q.x, q.y, q.z, q.w]) * r_log.inv()).magnitude() < 1e-9
        ref = msgs["/reference/pose"][j][1].pose
        np.testing.assert_allclose(
            [ref.position.x, ref.position.y, ref.position.z], res.reference_position[k]
        )
        # the reference attitude is the plan's at that time
        qp = traj.sample(min(res.time[k], traj.duration)).quaternion[0]
        o = ref.orientation
        assert (
            Rotation.from_quat([o.x, o.y, o.z, o.w]) * Rotation.from_quat([*qp[1:], qp[0]]).inv()
        ).magnitude() < 1e-9
        rotors = msgs["/rotors"][j][1]["thrust_n"]
        np.testing.assert_allclose([rotors[f"r{i}"] for i in range(len(rotors))], res.rotor_thrust_n[k])
        thrust = msgs["/thrust"][j][1]
        assert thrust["total_n"] == pytest.approx(res.thrust_n[k])
        assert thrust["rotor_min_n"] == pytest.approx(res.rotor_thrust_n[k].min())
        wind_msg = msgs["/wind"][j][1]
        np.testing.assert_allclose([wind_msg["truth_mps"][a] for a in "xyz"], res.wind_true[k])
        err = msgs["/tracking"][j][1]["position_error_m"]
        assert err == pytest.approx(np.linalg.norm(res.position[k] - res.reference_position[k]))
    # Predicted power: the power model along the trajectory in still air, at the message times.
    t_msg = np.array(t_ns) / 1e9
    pred = uf.power.required_power(traj, disturbance=None, t=np.clip(t_msg, 0.0, traj.duration)).power_w
    np.testing.assert_allclose([m["predicted_w"] for _, m in msgs["/power"]], pred, rtol=1e-9)
    # At rest at t = 0 the prediction is the model's calibration point: 1500 W hover at 9.5 kg
    # (PowerModel.s1000, docs/power.md).
    assert msgs["/power"][0][1]["predicted_w"] == pytest.approx(1500.0, rel=1e-9)
    assert all(np.isfinite(m["flown_w"]) and m["flown_w"] > 0 for _, m in msgs["/power"])
    # The path is the trajectory; the scene: the Urban wind's city and the plan's waypoints.
    line = msgs["/planned_path"][0][1].entities[0].lines[0]
    p0, p1 = traj.sample(np.array([0.0, traj.duration])).position
    assert [line.points[0].x, line.points[0].y, line.points[0].z] == pytest.approx(list(p0))
    assert [line.points[-1].x, line.points[-1].y, line.points[-1].z] == pytest.approx(list(p1))
    ents = {e.id: e for e in msgs["/scene"][0][1].entities}
    assert len(ents["buildings"].cubes) + len(ents["buildings"].triangles) == len(wind.city)
    np.testing.assert_allclose(
        [
            [p.pose.position.x, p.pose.position.y, p.pose.position.z]
            for p in ents["waypoints/original"].spheres
        ],
        wp,
    )
    assert len(ents["waypoints/skipped"].spheres) == 1  # the corner the turn cut
    ins = [w for w in traj.waypoints if w["kind"] in ("turn_entry", "turn_exit")]
    assert len(ents["waypoints/inserted"].spheres) == len(ins) >= 2


def test_track_mcap_bad_input(tracked, tmp_path):
    traj, _, res, _, _ = tracked
    with pytest.raises(InvalidInputError, match="mcap"):
        uf.track(traj, mcap=5)
    with pytest.raises(InvalidInputError, match="rate_hz"):
        write_tracking_mcap(res, tmp_path / "x.mcap", trajectory=traj, rate_hz=0.0)
    with pytest.raises(InvalidInputError, match="trajectory"):
        write_tracking_mcap(res, tmp_path / "x.mcap", trajectory=None)
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------- montecarlo --record


def _short_scenario():
    s = mission.default_scenario()
    s.route.waypoints_m = [[-190.0, -125.0, 25.0], [-120.0, -120.0, 25.0], [-120.0, -80.0, 28.0]]
    s.mission.duration_limit_s = 12.0
    return s.validate()


def test_montecarlo_record_writes_each_runs_mcap(tmp_path):

    p = tmp_path / "s.toml"
    p.write_text(mission.scenario_to_toml(_short_scenario()))
    out = tmp_path / "mc"
    assert (
        main(
            [
                "montecarlo",
                str(p),
                "--runs",
                "2",
                "--workers",
                "1",
                "--out",
                str(out),
                "--seed",
                "3",
                "--record",
                "--quiet",
                "--no-figures",
            ]
        )
        == 0
    )
    s = mission.load_scenario(p)
    for i in range(2):
        rec = json.loads((out / "runs" / f"run_{i:05d}.json").read_text())
        assert "mcap" not in rec
        assert rec["status"] != "crashed"
        summary, msgs = _read(out / "runs" / f"run_{i:05d}.mcap")
        t_end = rec["summary"]["mission_time_s"]
        n = len(msgs["/vehicle/pose"])
        _check_schemas_and_counts(summary, n)
        assert n == pytest.approx(t_end * s.mission.log_rate_hz + 1, abs=1)
        assert summary.statistics.message_end_time == int(round(t_end * 1e9))
        assert _rate_over_the_flight(msgs, "/vehicle/pose", t_end) >= 50
        # The values: the record's own summary, and the run replayed alone in memory.
        z = [m.pose.position.z for _, m in msgs["/vehicle/pose"]]
        assert min(z) == pytest.approx(rec["summary"]["min_altitude_m"], abs=1e-12)
        again = mc.run_one(mc.replay(3, i, scenario=s))
        assert again["summary"]["mission_time_s"] == t_end
    # Without --record: no .mcap.
    out2 = tmp_path / "mc2"
    assert (
        main(
            [
                "montecarlo",
                str(p),
                "--runs",
                "1",
                "--workers",
                "1",
                "--out",
                str(out2),
                "--quiet",
                "--no-figures",
            ]
        )
        == 0
    )
    assert not list((out2 / "runs").glob("*.mcap"))
    with pytest.raises(InvalidInputError, match="record"):
        mc.run_campaign(s, runs=1, workers=1, out_dir=tmp_path / "mc3", record="yes")


def test_run_one_record_is_the_flight_in_memory(monkeypatch):
    """run_one(record=True)'s bytes against the MissionResult run_one flew (captured)."""

    flown = []
    real = mission.run_mission

    def capture(*a, **k):
        flown.append(real(*a, **k))
        return flown[-1]

    s = _short_scenario()
    spec = mc.replay(4, 0, scenario=s)  # (flies the nominal mission once for the fault window)
    monkeypatch.setattr(mission, "run_mission", capture)
    rec = mc.run_one(spec, record=True)
    assert len(flown) == 1
    assert rec["status"] != "crashed"
    log = flown[0].log
    assert rec["mcap"][:8] == b"\x89MCAP0\r\n"
    reader = make_reader(io.BytesIO(rec["mcap"]), decoder_factories=[DecoderFactory()])
    poses = [(m.log_time, d) for _, _, m, d in reader.iter_decoded_messages(topics=["/vehicle/pose"])]
    assert len(poses) == len(log["time"])
    np.testing.assert_array_equal([t for t, _ in poses], np.round(log["time"] * 1e9).astype(np.int64))
    np.testing.assert_allclose(
        [[d.pose.position.x, d.pose.position.y, d.pose.position.z] for _, d in poses], log["position"]
    )
    thrust = [
        json.loads(m.data)["total_n"]
        for _, _, m in make_reader(io.BytesIO(rec["mcap"])).iter_messages(topics=["/thrust"])
    ]
    np.testing.assert_allclose(thrust, log["thrust_n"])
