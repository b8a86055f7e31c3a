"""flight.mcap: a mission run for Foxglove and PlotJuggler (docs/mission.md, "flight.mcap").

Foxglove's protobuf schemas (``foxglove-schemas-protobuf``) for the 3-D panel, JSON messages
with a JSON schema for the plots, one message per topic per log sample (``mission.log_rate_hz``,
100 Hz by default), log time = the mission clock (t = 0 at 1970-01-01, nanoseconds):

    /vehicle/pose      foxglove.PoseInFrame    flown position and attitude (frame "world", ENU)
    /reference/pose    foxglove.PoseInFrame    the reference in force, its attitude from the plan
    /tf                foxglove.FrameTransform world -> body (FLU)
    /scene             foxglove.SceneUpdate    at t = 0: buildings (cubes), waypoints (original
                                               green, inserted P-/P+ orange, left out red)
    /planned_path      foxglove.SceneUpdate    each plan's path (line strip), at its start time
    /wind, /drag, /thrust, /rotors, /power, /gains, /tracking   JSON, see TOPICS

Writing is a pure function of the MissionResult (safe from any thread on distinct files).
"""
from __future__ import annotations

import json
import math

import numpy as np

__all__ = ["write_mcap", "TOPICS", "JSON_TOPICS", "PROTOBUF_TOPICS"]

PROTOBUF_TOPICS = {
    "/vehicle/pose": "foxglove.PoseInFrame",
    "/reference/pose": "foxglove.PoseInFrame",
    "/tf": "foxglove.FrameTransform",
    "/scene": "foxglove.SceneUpdate",
    "/planned_path": "foxglove.SceneUpdate",
}
# topic -> (schema name, {field: unit description}) of the JSON messages at every log sample.
JSON_TOPICS = {
    "/wind": ("urbanflight.Wind", "truth_mps, estimate_mps (ENU x/y/z); air angular velocity truth/estimate_radps"),
    "/drag": ("urbanflight.Drag", "force_true_n, force_hat_n (ENU), torque_true_nm, torque_hat_nm (FLU)"),
    "/thrust": ("urbanflight.Thrust", "total_n, rotor_min_n, rotor_max_n"),
    "/rotors": ("urbanflight.Rotors", "thrust_n: r0..r{n-1} (allocated rotor thrusts)"),
    "/power": ("urbanflight.Power", "flown_w, predicted_w, flown_energy_wh, predicted_energy_wh"),
    "/gains": ("urbanflight.Gains", "altitude_kp_ps2/ki_ps3/kd_ps, attitude_kp/ki/kd (roll/pitch/yaw)"),
    "/tracking": ("urbanflight.Tracking", "position_error_m, speed_mps, roll/pitch/yaw and command [rad], saturated"),
}
TOPICS = {**PROTOBUF_TOPICS, **{k: v[0] for k, v in JSON_TOPICS.items()}}

_XYZ = ("x", "y", "z")
_RPY = ("roll", "pitch", "yaw")


def _file_descriptor_set(descriptor) -> bytes:
    """The FileDescriptorSet of a message type and its dependencies (the protobuf MCAP schema)."""
    from google.protobuf import descriptor_pb2

    fds = descriptor_pb2.FileDescriptorSet()
    seen = set()

    def add(fd):
        if fd.name in seen:
            return
        seen.add(fd.name)
        for dep in fd.dependencies:
            add(dep)
        proto = descriptor_pb2.FileDescriptorProto()
        fd.CopyToProto(proto)
        fds.file.append(proto)

    add(descriptor.file)
    return fds.SerializeToString()


def _json_schema(title, example: dict) -> dict:
    def schema_of(v):
        if isinstance(v, dict):
            return {"type": "object", "properties": {k: schema_of(x) for k, x in v.items()}}
        if isinstance(v, bool):
            return {"type": "boolean"}
        return {"type": "number"}

    out = schema_of(example)
    out["title"] = title
    return out


def write_mcap(result, fh) -> dict:
    """Write the run into the binary file object fh; returns {topic: message count}."""
    from foxglove_schemas_protobuf.Color_pb2 import Color
    from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
    from foxglove_schemas_protobuf.Point3_pb2 import Point3
    from foxglove_schemas_protobuf.Pose_pb2 import Pose
    from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
    from google.protobuf.timestamp_pb2 import Timestamp
    from mcap.writer import CompressionType, Writer

    from .. import rotation
    from .figures import _flown_points, _skipped_points
    from .flown import flown_power, reference_samples

    log = result.log
    t = np.asarray(log["time"], dtype=float)
    ns = np.round(t * 1e9).astype(np.int64)
    pos = np.asarray(log["position"], dtype=float)
    quat = np.array([np.asarray(rotation.quaternion_from_euler(e), dtype=float) for e in log["euler"]])
    ref = reference_samples(result)
    fl = flown_power(result)

    writer = Writer(fh, compression=CompressionType.ZSTD)
    writer.start(profile="", library="urbanflight")
    channels, counts = {}, {}
    schema_ids = {}
    msg_types = {"foxglove.PoseInFrame": PoseInFrame, "foxglove.FrameTransform": FrameTransform,
                 "foxglove.SceneUpdate": SceneUpdate}
    for topic, name in PROTOBUF_TOPICS.items():
        if name not in schema_ids:
            schema_ids[name] = writer.register_schema(name=name, encoding="protobuf",
                                                      data=_file_descriptor_set(msg_types[name].DESCRIPTOR))
        channels[topic] = writer.register_channel(topic=topic, message_encoding="protobuf",
                                                  schema_id=schema_ids[name])
        counts[topic] = 0

    def stamp(k_ns):
        ts = Timestamp()
        ts.seconds, ts.nanos = int(k_ns // 1_000_000_000), int(k_ns % 1_000_000_000)
        return ts

    def put(topic, k_ns, data: bytes):
        writer.add_message(channel_id=channels[topic], log_time=int(k_ns), publish_time=int(k_ns), data=data,
                           sequence=counts[topic])
        counts[topic] += 1

    def pose(p, q):
        return Pose(position=Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                    orientation=Quaternion(w=float(q[0]), x=float(q[1]), y=float(q[2]), z=float(q[3])))

    def color(r, g, b, a=1.0):
        return Color(r=r, g=g, b=b, a=a)

    # The static scene at t = 0: buildings and the three kinds of waypoint.
    t0 = int(ns[0]) if len(ns) else 0
    b = np.asarray(result.city.buildings, dtype=float).reshape(-1, 5)
    ident = [1.0, 0.0, 0.0, 0.0]
    cubes = [CubePrimitive(pose=pose([x, y, 0.5 * h], ident), size=Vector3(x=2 * hx, y=2 * hy, z=h),
                           color=color(0.6, 0.6, 0.65, 0.6)) for x, y, hx, hy, h in b]
    scene = SceneUpdate(entities=[SceneEntity(timestamp=stamp(t0), frame_id="world", id="buildings", cubes=cubes)])

    def spheres(points, rgb, size, ident_name):
        return SceneEntity(timestamp=stamp(t0), frame_id="world", id=ident_name, spheres=[
            SpherePrimitive(pose=pose(p, ident), size=Vector3(x=size, y=size, z=size), color=color(*rgb))
            for p in np.asarray(points, dtype=float).reshape(-1, 3)])

    scene.entities.append(spheres(result.waypoints, (0.1, 0.7, 0.2), 3.0, "waypoints/original"))
    scene.entities.append(spheres(_flown_points(result, ("turn_entry", "turn_exit")), (1.0, 0.55, 0.0), 2.0,
                                  "waypoints/inserted"))
    scene.entities.append(spheres(_skipped_points(result), (0.9, 0.1, 0.1), 3.0, "waypoints/skipped"))
    put("/scene", t0, scene.SerializeToString())

    # Each plan's path, replacing the previous one at its start time.
    for rec in result.plans:
        d = rec.trajectory.duration
        tt = np.linspace(0.0, d, max(2, min(2000, int(math.ceil(d / 0.1)) + 1)))
        p = np.asarray(rec.trajectory.sample(tt).position, dtype=float)
        k_ns = max(t0, int(round(rec.t0_s * 1e9)))
        line = LinePrimitive(type=LinePrimitive.LINE_STRIP, pose=pose([0, 0, 0], ident), thickness=0.6,
                             scale_invariant=False, color=color(0.2, 0.5, 1.0),
                             points=[Point3(x=float(a), y=float(b_), z=float(c)) for a, b_, c in p])
        put("/planned_path", k_ns, SceneUpdate(entities=[SceneEntity(
            timestamp=stamp(k_ns), frame_id="world", id="planned_path", lines=[line])]).SerializeToString())

    # The JSON topics: schema from the first message.
    rt = np.asarray(log["rotor_thrust_n"], dtype=float)
    err = np.linalg.norm(pos - np.asarray(log["reference_position"], dtype=float), axis=1)
    speed = np.linalg.norm(np.asarray(log["velocity"], dtype=float), axis=1)

    # Python lists once (numpy scalars per element cost more than the messages).
    L = {k: np.asarray(log[k]).tolist() for k in (
        "wind_true", "wind_hat", "air_angular_velocity_true", "air_angular_velocity_hat", "drag_force_true_n",
        "drag_force_hat_n", "drag_torque_true_nm", "drag_torque_hat_nm", "thrust_n", "altitude_gains",
        "attitude_kp", "attitude_ki", "attitude_kd", "euler", "euler_command", "saturated")}
    rt_l, rt_min, rt_max = rt.tolist(), rt.min(axis=1).tolist(), rt.max(axis=1).tolist()
    err_l, speed_l = err.tolist(), speed.tolist()
    fl_p, fl_e = fl["power_w"].tolist(), fl["energy_wh"].tolist()
    pr_p, pr_e = np.asarray(result.power["power_w"]).tolist(), np.asarray(result.power["energy_wh"]).tolist()

    def xyz(a, names=_XYZ):
        return dict(zip(names, a))

    def json_messages(k):
        return {
            "/wind": {"truth_mps": xyz(L["wind_true"][k]), "estimate_mps": xyz(L["wind_hat"][k]),
                      "air_angular_velocity_truth_radps": xyz(L["air_angular_velocity_true"][k]),
                      "air_angular_velocity_estimate_radps": xyz(L["air_angular_velocity_hat"][k])},
            "/drag": {"force_true_n": xyz(L["drag_force_true_n"][k]), "force_hat_n": xyz(L["drag_force_hat_n"][k]),
                      "torque_true_nm": xyz(L["drag_torque_true_nm"][k]),
                      "torque_hat_nm": xyz(L["drag_torque_hat_nm"][k])},
            "/thrust": {"total_n": L["thrust_n"][k], "rotor_min_n": rt_min[k], "rotor_max_n": rt_max[k]},
            "/rotors": {"thrust_n": {f"r{i}": x for i, x in enumerate(rt_l[k])}},
            "/power": {"flown_w": fl_p[k], "predicted_w": pr_p[k], "flown_energy_wh": fl_e[k],
                       "predicted_energy_wh": pr_e[k]},
            "/gains": {"altitude": xyz(L["altitude_gains"][k], ("kp_ps2", "ki_ps3", "kd_ps")),
                       "attitude_kp_nm_per_rad": xyz(L["attitude_kp"][k], _RPY),
                       "attitude_ki_nm_per_rad_s": xyz(L["attitude_ki"][k], _RPY),
                       "attitude_kd_nms_per_rad": xyz(L["attitude_kd"][k], _RPY)},
            "/tracking": {"position_error_m": err_l[k], "speed_mps": speed_l[k],
                          "euler_rad": xyz(L["euler"][k], _RPY), "euler_command_rad": xyz(L["euler_command"][k], _RPY),
                          "saturated": bool(L["saturated"][k])},
        }

    if len(t):
        first = json_messages(0)
        for topic, (name, _) in JSON_TOPICS.items():
            sid = writer.register_schema(name=name, encoding="jsonschema",
                                         data=json.dumps(_json_schema(name, first[topic])).encode())
            channels[topic] = writer.register_channel(topic=topic, message_encoding="json", schema_id=sid)
            counts[topic] = 0

    for k in range(len(t)):
        k_ns = int(ns[k])
        ts = stamp(k_ns)
        put("/vehicle/pose", k_ns, PoseInFrame(timestamp=ts, frame_id="world",
                                               pose=pose(pos[k], quat[k])).SerializeToString())
        put("/reference/pose", k_ns, PoseInFrame(timestamp=ts, frame_id="world",
                                                 pose=pose(ref["position_m"][k], ref["quaternion"][k]))
            .SerializeToString())
        q = quat[k]
        put("/tf", k_ns, FrameTransform(timestamp=ts, parent_frame_id="world", child_frame_id="body",
                                        translation=Vector3(x=float(pos[k, 0]), y=float(pos[k, 1]),
                                                            z=float(pos[k, 2])),
                                        rotation=Quaternion(w=float(q[0]), x=float(q[1]), y=float(q[2]),
                                                            z=float(q[3]))).SerializeToString())
        for topic, msg in json_messages(k).items():
            put(topic, k_ns, json.dumps(msg, separators=(",", ":")).encode())
    writer.finish()
    return counts
