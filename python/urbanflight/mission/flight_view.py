"""flight.html: the mission in 3-D in the browser (plotly; docs/mission.md, "flight.html").

One self-contained page (plotly.js inlined, nothing fetched when it opens): the buildings near
the route as their extruded footprints (polygons with their holes; building_mesh), the original / inserted / left-out waypoints, the reference in
force coloured by its speed, the flown path coloured by the tracking error, and the vehicle's
body axes (x forward red, y left green, z up blue) animated over the flight with a time slider.

Pure functions of a MissionResult (safe from any thread).
"""

from __future__ import annotations

import numpy as np

from .. import rotation
from .flown import reference_samples

__all__ = ["FRAME_PERIOD_S", "flight_figure", "flight_html"]

# Animation frames: one per FRAME_PERIOD_S of flight (at most MAX_FRAMES).
FRAME_PERIOD_S = 0.5
MAX_FRAMES = 400
_AXIS_LEN_M = 12.0


def _mesh(tris):
    """One Mesh3d's vertices and triangle indices for (T, 3, 3) triangles (building_mesh),
    each vertex shared by the triangles that meet at it."""
    pts, inv = np.unique(np.round(tris.reshape(-1, 3), 9), axis=0, return_inverse=True)
    ijk = inv.reshape(-1, 3)
    return pts[:, 0], pts[:, 1], pts[:, 2], ijk[:, 0], ijk[:, 1], ijk[:, 2]


def _axes_traces(p, r):
    """The three body axes at position p for attitude matrix r, as x/y/z line coordinates."""
    out = []
    for c in range(3):
        e = p + _AXIS_LEN_M * r[:, c]
        out.append({"x": [p[0], e[0]], "y": [p[1], e[1]], "z": [p[2], e[2]]})
    return out


def flight_figure(result):
    """The plotly Figure of flight.html."""
    import plotly.graph_objects as go

    from .building_mesh import extruded_triangles, near_footprints
    from .figures import _flown_points, _skipped_points

    log = result.log
    t = np.asarray(log["time"], dtype=float)
    pos = np.asarray(log["position"], dtype=float)
    ref = reference_samples(result)
    ref_pos = ref["position_m"]
    ref_speed = np.linalg.norm(ref["velocity_mps"], axis=1)
    err = np.linalg.norm(pos - np.asarray(log["reference_position"], dtype=float), axis=1)
    w = np.asarray(result.waypoints, dtype=float)
    lo = np.minimum(pos.min(axis=0), w.min(axis=0)) - 30.0
    hi = np.maximum(pos.max(axis=0), w.max(axis=0)) + 30.0

    traces = []
    tris = extruded_triangles(near_footprints(result.city, lo, hi))
    if len(tris):
        xs, ys, zs, ii, jj, kk = _mesh(tris)
        traces.append(
            go.Mesh3d(
                x=xs,
                y=ys,
                z=zs,
                i=ii,
                j=jj,
                k=kk,
                color="rgb(170,170,180)",
                opacity=0.45,
                flatshading=True,
                name="buildings",
                showlegend=True,
                hoverinfo="skip",
            )
        )
    # The coloured lines stay out of the legend (plotly cannot draw a colour array there); a
    # legend-only entry in a representative colour stands for each.
    traces.append(
        go.Scatter3d(
            x=[None],
            y=[None],
            z=[None],
            mode="lines",
            name="planned (reference in force)",
            line={"width": 4, "color": "rgb(33,145,140)"},
            legendgroup="planned",
        )
    )
    traces.append(
        go.Scatter3d(
            x=[None],
            y=[None],
            z=[None],
            mode="lines",
            name="flown",
            line={"width": 6, "color": "rgb(188,55,84)"},
            legendgroup="flown",
        )
    )
    traces.append(
        go.Scatter3d(
            x=ref_pos[:, 0],
            y=ref_pos[:, 1],
            z=ref_pos[:, 2],
            mode="lines",
            name="planned",
            showlegend=False,
            legendgroup="planned",
            hovertemplate="planned<extra></extra>",
            line={
                "width": 4,
                "color": ref_speed,
                "colorscale": "Viridis",
                "colorbar": {"title": "planned speed [m/s]", "x": 1.0, "len": 0.45, "y": 0.75},
            },
        )
    )
    traces.append(
        go.Scatter3d(
            x=pos[:, 0],
            y=pos[:, 1],
            z=pos[:, 2],
            mode="lines",
            name="flown",
            showlegend=False,
            legendgroup="flown",
            customdata=np.column_stack([t, err]),
            hovertemplate="t %{customdata[0]:.2f} s<br>error %{customdata[1]:.3f} m<extra></extra>",
            line={
                "width": 6,
                "color": err,
                "colorscale": "Inferno",
                "colorbar": {"title": "tracking error [m]", "x": 1.0, "len": 0.45, "y": 0.25},
            },
        )
    )
    traces.append(
        go.Scatter3d(
            x=w[:, 0],
            y=w[:, 1],
            z=w[:, 2],
            mode="markers",
            name="original waypoints",
            marker={"size": 5, "color": "green", "line": {"color": "black", "width": 1}},
        )
    )
    ins = _flown_points(result, ("turn_entry", "turn_exit"))
    traces.append(
        go.Scatter3d(
            x=ins[:, 0],
            y=ins[:, 1],
            z=ins[:, 2],
            mode="markers",
            name="inserted P-/P+",
            marker={"size": 3.5, "color": "orange", "symbol": "diamond"},
        )
    )
    sk = _skipped_points(result)
    traces.append(
        go.Scatter3d(
            x=sk[:, 0],
            y=sk[:, 1],
            z=sk[:, 2],
            mode="markers",
            name="left out (cut corners)",
            marker={"size": 5, "color": "red", "symbol": "x"},
        )
    )

    # The animated vehicle: three body axes, the last traces.
    n = len(t)
    step = max(1, int(round(FRAME_PERIOD_S / max(float(np.median(np.diff(t))) if n > 1 else 1.0, 1e-9))))
    idx = list(range(0, n, step))
    if len(idx) > MAX_FRAMES:
        idx = list(np.linspace(0, n - 1, MAX_FRAMES).round().astype(int))
    if idx and idx[-1] != n - 1:
        idx.append(n - 1)
    rots = {k: np.asarray(rotation.rotation_from_euler(log["euler"][k]), dtype=float) for k in idx}
    first = len(traces)
    for c, (col, name) in enumerate(
        (("red", "body x (forward)"), ("green", "body y (left)"), ("blue", "body z (up)"))
    ):
        tr = _axes_traces(pos[idx[0]], rots[idx[0]])[c]
        traces.append(
            go.Scatter3d(
                **tr, mode="lines", name=name, line={"width": 8, "color": col}, legendgroup="vehicle"
            )
        )
    frames, steps = [], []
    for k in idx:
        name = f"{t[k]:.1f}"
        frames.append(
            go.Frame(
                name=name,
                traces=[first, first + 1, first + 2],
                data=[go.Scatter3d(**tr) for tr in _axes_traces(pos[k], rots[k])],
            )
        )
        steps.append(
            {
                "method": "animate",
                "label": name,
                "args": [
                    [name],
                    {
                        "mode": "immediate",
                        "frame": {"duration": 0, "redraw": True},
                        "transition": {"duration": 0},
                    },
                ],
            }
        )
    s = result.summary
    fig = go.Figure(data=traces, frames=frames)
    fig.update_layout(
        title=f"{result.scenario.name}: {s['mission_time_s']:.1f} s, RMS error {s['rms_position_error_m']:.2f} m "
        f"({s['controller']}, {s['replans']} replans)",
        scene={
            "xaxis_title": "east [m]",
            "yaxis_title": "north [m]",
            "zaxis_title": "up [m]",
            "aspectmode": "data",
            "xaxis": {"range": [lo[0], hi[0]]},
            "yaxis": {"range": [lo[1], hi[1]]},
            "zaxis": {"range": [0.0, max(hi[2], 40.0)]},
            "camera": {"eye": {"x": -1.3, "y": -2.1, "z": 1.3}},
        },
        legend={"x": 0.0, "y": 1.0, "bgcolor": "rgba(255,255,255,0.7)"},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        updatemenus=[
            {
                "type": "buttons",
                "x": 0.05,
                "y": 0.05,
                "xanchor": "left",
                "yanchor": "bottom",
                "buttons": [
                    {
                        "label": "Play",
                        "method": "animate",
                        "args": [
                            None,
                            {
                                "frame": {"duration": int(FRAME_PERIOD_S * 1000), "redraw": True},
                                "fromcurrent": True,
                                "transition": {"duration": 0},
                            },
                        ],
                    },
                    {
                        "label": "Pause",
                        "method": "animate",
                        "args": [[None], {"mode": "immediate", "frame": {"duration": 0, "redraw": False}}],
                    },
                ],
            }
        ],
        sliders=[
            {
                "active": 0,
                "x": 0.15,
                "len": 0.8,
                "y": 0.0,
                "currentvalue": {"prefix": "t = ", "suffix": " s"},
                "steps": steps,
            }
        ],
    )
    return fig


def flight_html(result) -> str:
    """flight.html's text: the figure with plotly.js inlined (opens offline)."""
    fig = flight_figure(result)
    return fig.to_html(
        include_plotlyjs=True,
        full_html=True,
        auto_play=False,
        config={"displaylogo": False, "responsive": True},
    )
