"""Our equivalent-circuit battery against NASA ProgPy's BatteryCircuit on the same load
(issue 15). The load: the default mission's predicted electrical power (S1000, 6S
15 Ah), then its last (hover) power held until the end of discharge. ProgPy's model is
one 2.2 Ah cell with its own parameters (Daigle and Kulkarni's circuit), so the pack
load is scaled to one cell at the same C-rate: p_cell = P / cells * (Q_progpy / Q_pack),
and our cell gets the same capacity with its resistances scaled by Q_pack / Q_progpy and
the cut-off at ProgPy's VEOD. Two comparisons:
  * each model with its own parameters (ProgPy's default cell is a low-rate cell);
  * the same parameters in both (ProgPy's open-circuit curve sampled into our table,
    our R0, R1, C1 in ProgPy's Rs, Rcp, Ccp): what remains is the model structure.
Reported: time to the end of discharge of each (ratio = ProgPy / ours), the RMS and
largest voltage difference over the mission, the wall time of each model.

    .venv/bin/python benchmarks/bench_battery_progpy.py      (needs progpy: pip install progpy)
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import log, row

CMD = ".venv/bin/python benchmarks/bench_battery_progpy.py"


def mission_load():
    from urbanflight import mission

    res = mission.run_mission(mission.default_scenario())
    return np.asarray(res.power["time"]), np.asarray(res.power["power_w"])


def compare(m, ours, t, p_cell, t_mission, dt, hold_s):
    """Both models on the per-cell power p_cell(t): EOD times, voltage differences, walls."""
    from urbanflight import power

    # ProgPy: current input i = p / v from its last output voltage (constant-power load).
    state = {"v": m.parameters["V0"]}

    def load(tt, x=None):
        if x is not None:
            state["v"] = float(m.output(x)["v"])
        p = float(np.interp(tt, t, p_cell))
        return m.InputContainer({"i": p / max(state["v"], 1e-3)})

    w0 = time.perf_counter()
    sim = m.simulate_to_threshold(load, dt=dt, save_freq=dt, events="EOD", horizon=hold_s)
    wall_pp = time.perf_counter() - w0
    t_pp = np.asarray(sim.times)
    v_pp = np.array([float(o["v"]) for o in sim.outputs])
    w0 = time.perf_counter()
    d = power.discharge(t, p_cell, ours, max_step_s=dt)
    wall_ours = time.perf_counter() - w0
    k = t_pp <= min(t_mission, t_pp[-1])
    dv = np.interp(t_pp[k], t, d.voltage_v) - v_pp[k]
    return {
        "eod_pp": float(t_pp[-1]),
        "eod_ours": d.cutoff_time_s if d.cutoff_reached else float("nan"),
        "rms": float(np.sqrt(np.mean(dv**2))),
        "worst": float(np.max(np.abs(dv))),
        "wall_pp": wall_pp,
        "wall_ours": wall_ours,
    }


def main():
    try:
        from progpy.models import BatteryCircuit
    except ImportError as exc:
        print(json.dumps({"name": "battery.eod_vs_progpy", "skipped": f"progpy not installed: {exc}"}))
        return 0
    from urbanflight import power

    t_m, p_m = mission_load()
    pack = power.Battery()
    m = BatteryCircuit()
    q_cell_ah = m.parameters["qMax"] / 3600.0
    scale = q_cell_ah / (pack.capacity_mah / 1000.0) / pack.cells
    dt = 1.0
    hold_s = 4 * 3600.0
    t = np.concatenate([t_m, t_m[-1] + np.arange(dt, hold_s, dt)])
    p_cell = np.concatenate([p_m, np.full(len(t) - len(t_m), p_m[-1])]) * scale

    ours = power.Battery(
        cells=1,
        capacity_mah=q_cell_ah * 1000.0,
        internal_resistance_ohm=pack.internal_resistance_ohm / scale / pack.cells,
        rc_resistance_ohm=pack.rc_resistance_ohm / scale / pack.cells,
        rc_capacitance_f=pack.rc_capacitance_f * scale * pack.cells,
        cutoff_voltage_v=m.parameters["VEOD"],
    )
    default = compare(m, ours, t, p_cell, t_m[-1], dt, hold_s)
    # Same parameters: ProgPy's OCV in our table, our resistances in ProgPy.
    same = BatteryCircuit()
    soc = np.linspace(0.05, 1.0, 20)  # ProgPy's OCV is 0 at an empty cell: clamp below 5 %
    ocv = [
        float(
            same.output(
                same.StateContainer(
                    {"tb": same.parameters["Ta"], "qb": x * same.parameters["qMax"], "qcp": 0.0, "qcs": 0.0}
                )
            )["v"]
        )
        for x in soc
    ]
    same.parameters["Rs"] = ours.internal_resistance_ohm
    same.parameters["Rcp0"] = ours.rc_resistance_ohm
    same.parameters["Rcp1"] = 0.0
    same.parameters["Ccp"] = ours.rc_capacitance_f
    ours_same = power.Battery(
        cells=1,
        capacity_mah=q_cell_ah * 1000.0,
        ocv_soc=soc,
        ocv_v=ocv,
        internal_resistance_ohm=ours.internal_resistance_ohm,
        rc_resistance_ohm=ours.rc_resistance_ohm,
        rc_capacitance_f=ours.rc_capacitance_f,
        cutoff_voltage_v=same.parameters["VEOD"],
    )
    matched = compare(same, ours_same, t, p_cell, t_m[-1], dt, hold_s)
    for tag, c in (("own parameters", default), ("same parameters", matched)):
        log(
            f"{tag}: mission {t_m[-1]:.1f} s, cell load scale {scale:.4f}; EOD ours {c['eod_ours']:.0f} s, "
            f"ProgPy {c['eod_pp']:.0f} s; voltage over the mission: RMS diff {c['rms'] * 1000:.0f} mV, "
            f"max {c['worst'] * 1000:.0f} mV; wall ours {c['wall_ours'] * 1e3:.1f} ms, ProgPy {c['wall_pp'] * 1e3:.0f} ms"
        )
    for name, tag, c in (
        ("battery.eod_vs_progpy_own_parameters", "each model with its own parameters", default),
        ("battery.eod_vs_progpy_same_parameters", "both with ProgPy's OCV and our resistances", matched),
    ):
        row(
            name,
            c["eod_ours"] * 1e9,
            note=(
                f"{tag}; default mission's predicted power then its hover power held, per cell at equal C-rate; "
                f"value: our time to cut-off ({m.parameters['VEOD']:g} V); voltage over the {t_m[-1]:.0f} s "
                f"mission: RMS difference {c['rms'] * 1000:.0f} mV, largest {c['worst'] * 1000:.0f} mV; "
                f"ratio = ProgPy / ours"
            ),
            peer="ProgPy 1.9 BatteryCircuit EOD",
            peer_ns=c["eod_pp"] * 1e9,
            ratio=c["eod_pp"] / c["eod_ours"],
            command=CMD,
        )
    row(
        "battery.discharge_wall_vs_progpy",
        matched["wall_ours"] * 1e9,
        note=f"{len(t)} samples of 1 s (same parameters) to the end of discharge; ratio = ProgPy / ours",
        peer="ProgPy 1.9 simulate_to_threshold",
        peer_ns=matched["wall_pp"] * 1e9,
        ratio=matched["wall_pp"] / matched["wall_ours"],
        command=CMD,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
