"""flight.mcap: a run for Foxglove and PlotJuggler (docs/mission.md, "flight.mcap").

``write_mcap(mission_result, fh)`` writes a mission (``urbanflight fly``, ``urbanflight
montecarlo --record``); ``write_tracking_mcap(tracking_result, path, trajectory)`` writes a
``urbanflight.track`` run (also ``track(..., mcap=path)``) with the same topics and schemas.
Foxglove's protobuf schemas (``foxglove-schemas-protobuf``) for the 3-D panel, JSON messages
with a JSON schema for the plots, one message per topic per log sample (``mission.log_rate_hz``,
100 Hz by default; a track run at ``rate_hz``), log time = the run's clock (t = 0 at
1970-01-01, nanoseconds):

    /vehicle/pose      foxglove.PoseInFrame    flown position and attitude (frame "world", ENU)
    /reference/pose    foxglove.PoseInFrame    the reference in force, its attitude from the plan
    /tf                foxglove.FrameTransform world -> body (FLU)
    /scene             foxglove.SceneUpdate    at t = 0: buildings (boxes as cubes, polygon
                                               footprints as extruded triangle lists with their
                                               holes), waypoints (original green, inserted P-/P+
                                               orange, left out red)
    /planned_path      foxglove.SceneUpdate    each plan's path (line strip), at its start time
    /wind, /drag, /thrust, /rotors, /power, /gains, /tracking   JSON, see TOPICS

Writing is a pure function of the result (safe from any thread on distinct files).
"""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np

from .. import power, rotation, vehicles
from .._atomic import atomic_write
from .._core import InvalidInputError
from .flown import flown_power, reference_samples

__all__ = [
    "JSON_TOPICS",
    "PROTOBUF_TOPICS",
    "TOPICS",
    "TRACK_RATE_HZ",
    "write_mcap",
    "write_tracking_mcap",
]

PROTOBUF_TOPICS = {
    "/vehicle/pose": "foxglove.PoseInFrame",
    "/reference/pose": "foxglove.PoseInFrame",
    "/tf": "foxglove.FrameTransform",
    "/scene": "foxglove.SceneUpdate",
    "/planned_path": "foxglove.SceneUpdate",
}
# topic -> (schema name, {field: unit description}) of the JSON messages at every log sample.
JSON_TOPICS = {
    "/wind": (
        "urbanflight.Wind",
        "truth_mps, estimate_mps (ENU x/y/z); air angular velocity truth/estimate_radps",
    ),
    "/drag": ("urbanflight.Drag", "force_true_n, force_hat_n (ENU), torque_true_nm, torque_hat_nm (FLU)"),
    "/thrust": ("urbanflight.Thrust", "total_n, rotor_min_n, rotor_max_n"),
    "/rotors": ("urbanflight.Rotors", "thrust_n: r0..r{n-1} (allocated rotor thrusts)"),
    "/power": ("urbanflight.Power", "flown_w, predicted_w, flown_energy_wh, predicted_energy_wh"),
    "/gains": ("urbanflight.Gains", "altitude_kp_ps2/ki_ps3/kd_ps, attitude_kp/ki/kd (roll/pitch/yaw)"),
    "/tracking": (
        "urbanflight.Tracking",
        "position_error_m, speed_mps, roll/pitch/yaw and command [rad], saturated",
    ),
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


# Log samples per second that write_tracking_mcap keeps of a track() run (logged at 1 kHz).
TRACK_RATE_HZ = 100.0


def write_mcap(result, fh) -> dict:
    """Write a MissionResult into the binary file object fh; returns {topic: message count}."""
    from .figures import _flown_points, _skipped_points

    ref = reference_samples(result)
    return _write(
        fh,
        log=result.log,
        ref_position=ref["position_m"],
        ref_quaternion=ref["quaternion"],
        city=result.city,
        original=result.waypoints,
        inserted=_flown_points(result, ("turn_entry", "turn_exit")),
        skipped=_skipped_points(result),
        plans=[(rec.t0_s, rec.trajectory) for rec in result.plans],
        flown=flown_power(result),
        predicted=result.power,
    )


def write_tracking_mcap(
    result, path_or_fh, trajectory=None, vehicle=None, city=None, rate_hz: float = TRACK_RATE_HZ
) -> dict:
    """Write a ``urbanflight.track`` run (a TrackingResult) as flight.mcap, with the topics and
    schemas of a mission; returns {topic: message count}.

    trajectory: the trajectory that was tracked (its path is ``/planned_path``, its attitude
    the ``/reference/pose`` orientation when it samples ``quaternion``, else the commanded
    attitude; its waypoints the ``/scene`` markers when it has them); ``/power``'s predicted
    power is the power model along it in still air (``power.required_power``), the flown power
    the model fed the simulated thrust and airspeed (as for a mission). vehicle: the one flown
    (default the S1000). city: buildings for ``/scene`` (default: the wind's city is not known
    here; pass ``wind.city`` for an UrbanWind). rate_hz: messages per second per topic, at most
    the log's own rate (>= 1); the first and the last sample are always written.
    """

    if (
        isinstance(rate_hz, bool)
        or not isinstance(rate_hz, (int, float))
        or not (math.isfinite(rate_hz) and rate_hz >= 1.0)
    ):
        msg = f"rate_hz = {rate_hz!r:.40}: must be a number >= 1"
        raise InvalidInputError(msg)
    if (
        trajectory is None
        or not hasattr(trajectory, "duration")
        or not callable(getattr(trajectory, "sample", None))
    ):
        msg = f"trajectory: must be the tracked trajectory (.duration, .sample(t)), got {trajectory!r:.60}"
        raise InvalidInputError(msg)
    vehicle = vehicles.s1000() if vehicle is None else vehicle
    t_all = np.asarray(result.time, dtype=float)
    if len(t_all) < 2:
        msg = f"result: a TrackingResult with >= 2 logged samples, got {len(t_all)}"
        raise InvalidInputError(msg)
    dt = float(np.median(np.diff(t_all)))
    step = max(1, int(math.floor(1.0 / (rate_hz * dt) + 1e-6)))
    k = np.arange(0, len(t_all), step)
    if k[-1] != len(t_all) - 1:
        k = np.append(k, len(t_all) - 1)
    names = (
        "time",
        "position",
        "reference_position",
        "velocity",
        "euler",
        "euler_command",
        "thrust_n",
        "rotor_thrust_n",
        "drag_force_true_n",
        "drag_force_hat_n",
        "drag_torque_true_nm",
        "drag_torque_hat_nm",
        "wind_true",
        "wind_hat",
        "air_angular_velocity_true",
        "air_angular_velocity_hat",
        "altitude_gains",
        "attitude_kp",
        "attitude_ki",
        "attitude_kd",
        "saturated",
    )
    log = {n: np.asarray(getattr(result, n))[k] for n in names}
    t = log["time"]
    tc = np.clip(t, 0.0, float(trajectory.duration))
    samples = trajectory.sample(tc)
    q = getattr(samples, "quaternion", None) if not isinstance(samples, dict) else samples.get("quaternion")
    if q is not None:
        ref_q = np.asarray(q, dtype=float).reshape(-1, 4)
    else:
        ref_q = np.asarray(
            rotation.quaternion_from_euler(np.asarray(log["euler_command"], dtype=float).reshape(-1, 3))
        )
    flown = flown_power(SimpleNamespace(log=log), vehicle)
    prof = power.required_power(trajectory, vehicle, disturbance=None, t=tc)
    p_pred = np.asarray(prof.power_w, dtype=float)
    e_pred = np.concatenate([[0.0], np.cumsum(0.5 * (p_pred[1:] + p_pred[:-1]) * np.diff(t))]) / 3600.0
    original = inserted = skipped = np.zeros((0, 3))
    wps = getattr(trajectory, "waypoints", None)
    if wps is not None:
        # The given waypoints: the start and those passed, with the corners a turn cut, in order.
        given = {int(w["source_index"]): w["position"] for w in wps if w["kind"] in ("start", "original")}
        given.update({int(w["source_index"]): w["position"] for w in getattr(trajectory, "skipped", [])})
        original = np.array([given[i] for i in sorted(given)], dtype=float).reshape(-1, 3)
        inserted = np.array(
            [w["position"] for w in wps if w["kind"] in ("turn_entry", "turn_exit")], dtype=float
        ).reshape(-1, 3)
        skipped = np.array(
            [w["position"] for w in getattr(trajectory, "skipped", []) if w["source_index"] > 0], dtype=float
        ).reshape(-1, 3)
    content = {
        "log": log,
        "ref_position": log["reference_position"],
        "ref_quaternion": ref_q,
        "city": city,
        "original": original,
        "inserted": inserted,
        "skipped": skipped,
        "plans": [(0.0, trajectory)],
        "flown": flown,
        "predicted": {"power_w": p_pred, "energy_wh": e_pred},
    }
    if path_or_fh is not None and hasattr(path_or_fh, "write"):
        return _write(path_or_fh, **content)
    with atomic_write(path_or_fh, "wb") as fh:
        return _write(fh, **content)


def _write(
    fh, *, log, ref_position, ref_quaternion, city, original, inserted, skipped, plans, flown, predicted
) -> dict:
    """The writer: log (the mission log's keys), the reference (position, quaternion) at the
    log times, the scene (city or None; original / inserted / skipped (N, 3) points), plans
    [(t0_s, trajectory)], flown and predicted power ({power_w, energy_wh} on the log times)."""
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
    from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
    from google.protobuf.timestamp_pb2 import Timestamp
    from mcap.writer import CompressionType, Writer

    from .building_mesh import extruded_triangles, near_footprints

    t = np.asarray(log["time"], dtype=float)
    ns = np.round(t * 1e9).astype(np.int64)
    pos = np.asarray(log["position"], dtype=float)
    quat = np.asarray(rotation.quaternion_from_euler(np.asarray(log["euler"], dtype=float).reshape(-1, 3)))
    fl = flown

    writer = Writer(fh, compression=CompressionType.ZSTD)
    writer.start(profile="", library="urbanflight")
    channels, counts = {}, {}
    schema_ids = {}
    msg_types = {
        "foxglove.PoseInFrame": PoseInFrame,
        "foxglove.FrameTransform": FrameTransform,
        "foxglove.SceneUpdate": SceneUpdate,
    }
    for topic, name in PROTOBUF_TOPICS.items():
        if name not in schema_ids:
            schema_ids[name] = writer.register_schema(
                name=name, encoding="protobuf", data=_file_descriptor_set(msg_types[name].DESCRIPTOR)
            )
        channels[topic] = writer.register_channel(
            topic=topic, message_encoding="protobuf", schema_id=schema_ids[name]
        )
        counts[topic] = 0

    def stamp(k_ns):
        ts = Timestamp()
        ts.seconds, ts.nanos = int(k_ns // 1_000_000_000), int(k_ns % 1_000_000_000)
        return ts

    def put(topic, k_ns, data: bytes):
        writer.add_message(
            channel_id=channels[topic],
            log_time=int(k_ns),
            publish_time=int(k_ns),
            data=data,
            sequence=counts[topic],
        )
        counts[topic] += 1

    def pose(p, q):
        return Pose(
            position=Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2])),
            orientation=Quaternion(w=float(q[0]), x=float(q[1]), y=float(q[2]), z=float(q[3])),
        )

    def color(r, g, b, a=1.0):
        return Color(r=r, g=g, b=b, a=a)

    # The static scene at t = 0: buildings and the three kinds of waypoint. Boxes are cubes,
    # polygon footprints extruded triangle lists (one per building, holes left open).
    t0 = int(ns[0]) if len(ns) else 0
    ident = [1.0, 0.0, 0.0, 0.0]
    cubes, tri_lists = [], []
    grey = color(0.6, 0.6, 0.65, 0.6)
    for fp in near_footprints(city):
        if fp["is_polygon"]:
            pts = extruded_triangles([fp]).reshape(-1, 3)
            tri_lists.append(
                TriangleListPrimitive(
                    pose=pose([0, 0, 0], ident),
                    color=grey,
                    points=[Point3(x=float(a), y=float(b_), z=float(c)) for a, b_, c in pts],
                )
            )
        else:
            o = np.asarray(fp["outer"], dtype=float)
            (x0, y0), (x1, y1) = o.min(axis=0), o.max(axis=0)
            z0, z1 = float(fp["min_height_m"]), float(fp["height_m"])
            cubes.append(
                CubePrimitive(
                    pose=pose([0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)], ident),
                    size=Vector3(x=float(x1 - x0), y=float(y1 - y0), z=z1 - z0),
                    color=grey,
                )
            )
    scene = SceneUpdate(
        entities=[
            SceneEntity(
                timestamp=stamp(t0), frame_id="world", id="buildings", cubes=cubes, triangles=tri_lists
            )
        ]
    )

    def spheres(points, rgb, size, ident_name):
        return SceneEntity(
            timestamp=stamp(t0),
            frame_id="world",
            id=ident_name,
            spheres=[
                SpherePrimitive(pose=pose(p, ident), size=Vector3(x=size, y=size, z=size), color=color(*rgb))
                for p in np.asarray(points, dtype=float).reshape(-1, 3)
            ],
        )

    scene.entities.append(spheres(original, (0.1, 0.7, 0.2), 3.0, "waypoints/original"))
    scene.entities.append(spheres(inserted, (1.0, 0.55, 0.0), 2.0, "waypoints/inserted"))
    scene.entities.append(spheres(skipped, (0.9, 0.1, 0.1), 3.0, "waypoints/skipped"))
    put("/scene", t0, scene.SerializeToString())

    # Each plan's path, replacing the previous one at its start time.
    for plan_t0_s, traj in plans:
        d = float(traj.duration)
        tt = np.linspace(0.0, d, max(2, min(2000, int(math.ceil(d / 0.1)) + 1)))
        smp = traj.sample(tt)
        p = np.asarray(smp["position"] if isinstance(smp, dict) else smp.position, dtype=float)
        k_ns = max(t0, int(round(plan_t0_s * 1e9)))
        line = LinePrimitive(
            type=LinePrimitive.LINE_STRIP,
            pose=pose([0, 0, 0], ident),
            thickness=0.6,
            scale_invariant=False,
            color=color(0.2, 0.5, 1.0),
            points=[Point3(x=float(a), y=float(b_), z=float(c)) for a, b_, c in p],
        )
        put(
            "/planned_path",
            k_ns,
            SceneUpdate(
                entities=[
                    SceneEntity(timestamp=stamp(k_ns), frame_id="world", id="planned_path", lines=[line])
                ]
            ).SerializeToString(),
        )

    # The JSON topics: schema from the first message.
    rt = np.asarray(log["rotor_thrust_n"], dtype=float)
    err = np.linalg.norm(pos - np.asarray(log["reference_position"], dtype=float), axis=1)
    speed = np.linalg.norm(np.asarray(log["velocity"], dtype=float), axis=1)

    # Python lists once (numpy scalars per element cost more than the messages).
    L = {
        k: np.asarray(log[k]).tolist()
        for k in (
            "wind_true",
            "wind_hat",
            "air_angular_velocity_true",
            "air_angular_velocity_hat",
            "drag_force_true_n",
            "drag_force_hat_n",
            "drag_torque_true_nm",
            "drag_torque_hat_nm",
            "thrust_n",
            "altitude_gains",
            "attitude_kp",
            "attitude_ki",
            "attitude_kd",
            "euler",
            "euler_command",
            "saturated",
        )
    }
    rt_l, rt_min, rt_max = rt.tolist(), rt.min(axis=1).tolist(), rt.max(axis=1).tolist()
    err_l, speed_l = err.tolist(), speed.tolist()
    fl_p, fl_e = fl["power_w"].tolist(), fl["energy_wh"].tolist()
    pr_p, pr_e = np.asarray(predicted["power_w"]).tolist(), np.asarray(predicted["energy_wh"]).tolist()

    def xyz(a, names=_XYZ):
        return dict(zip(names, a))

    def json_messages(k):
        return {
            "/wind": {
                "truth_mps": xyz(L["wind_true"][k]),
                "estimate_mps": xyz(L["wind_hat"][k]),
                "air_angular_velocity_truth_radps": xyz(L["air_angular_velocity_true"][k]),
                "air_angular_velocity_estimate_radps": xyz(L["air_angular_velocity_hat"][k]),
            },
            "/drag": {
                "force_true_n": xyz(L["drag_force_true_n"][k]),
                "force_hat_n": xyz(L["drag_force_hat_n"][k]),
                "torque_true_nm": xyz(L["drag_torque_true_nm"][k]),
                "torque_hat_nm": xyz(L["drag_torque_hat_nm"][k]),
            },
            "/thrust": {"total_n": L["thrust_n"][k], "rotor_min_n": rt_min[k], "rotor_max_n": rt_max[k]},
            "/rotors": {"thrust_n": {f"r{i}": x for i, x in enumerate(rt_l[k])}},
            "/power": {
                "flown_w": fl_p[k],
                "predicted_w": pr_p[k],
                "flown_energy_wh": fl_e[k],
                "predicted_energy_wh": pr_e[k],
            },
            "/gains": {
                "altitude": xyz(L["altitude_gains"][k], ("kp_ps2", "ki_ps3", "kd_ps")),
                "attitude_kp_nm_per_rad": xyz(L["attitude_kp"][k], _RPY),
                "attitude_ki_nm_per_rad_s": xyz(L["attitude_ki"][k], _RPY),
                "attitude_kd_nms_per_rad": xyz(L["attitude_kd"][k], _RPY),
            },
            "/tracking": {
                "position_error_m": err_l[k],
                "speed_mps": speed_l[k],
                "euler_rad": xyz(L["euler"][k], _RPY),
                "euler_command_rad": xyz(L["euler_command"][k], _RPY),
                "saturated": bool(L["saturated"][k]),
            },
        }

    if len(t):
        first = json_messages(0)
        for topic, (name, _) in JSON_TOPICS.items():
            sid = writer.register_schema(
                name=name, encoding="jsonschema", data=json.dumps(_json_schema(name, first[topic])).encode()
            )
            channels[topic] = writer.register_channel(topic=topic, message_encoding="json", schema_id=sid)
            counts[topic] = 0

    for k in range(len(t)):
        k_ns = int(ns[k])
        ts = stamp(k_ns)
        put(
            "/vehicle/pose",
            k_ns,
            PoseInFrame(timestamp=ts, frame_id="world", pose=pose(pos[k], quat[k])).SerializeToString(),
        )
        put(
            "/reference/pose",
            k_ns,
            PoseInFrame(
                timestamp=ts, frame_id="world", pose=pose(ref_position[k], ref_quaternion[k])
            ).SerializeToString(),
        )
        q = quat[k]
        put(
            "/tf",
            k_ns,
            FrameTransform(
                timestamp=ts,
                parent_frame_id="world",
                child_frame_id="body",
                translation=Vector3(x=float(pos[k, 0]), y=float(pos[k, 1]), z=float(pos[k, 2])),
                rotation=Quaternion(w=float(q[0]), x=float(q[1]), y=float(q[2]), z=float(q[3])),
            ).SerializeToString(),
        )
        for topic, msg in json_messages(k).items():
            put(topic, k_ns, json.dumps(msg, separators=(",", ":")).encode())
    writer.finish()
    return counts
