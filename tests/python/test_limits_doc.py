"""docs/limits.md, API section: every row's number is the one the code enforces. Each row
is checked by behaviour (the call just beyond the limit raises InvalidInputError, the call
at the limit, where cheap, succeeds) and, where the code exports it, by the constant."""

from __future__ import annotations

import pathlib
import re

import numpy as np
import pytest

import urbanflight as uf
import urbanflight.montecarlo
from urbanflight import control, wind

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "limits.md"


def _api_rows():
    text = DOC.read_text()
    api = text.split("## API", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in api.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 3 and not set(cells[0]) <= set("-") and cells[0] != "Input":
            rows[cells[0]] = cells[1]
    return rows


C = wind.Constant([1.0, 0.0, 0.0])
S1000 = uf.vehicles.s1000


def _nest(depth):
    f = C
    for _ in range(depth):
        f = wind.Sum(f)
    return f


class _Long:
    def __init__(self, duration):
        self.duration = duration

    def sample(self, t):
        z = np.zeros((len(t), 3))
        return {"position": z, "velocity": z, "acceleration": z}


def _rotation_off(eps):
    r = np.eye(3)
    r[0, 0] += eps
    return uf.rotation.euler_from_rotation(r)


# row -> (text the limit cell must contain, call beyond the limit, call at the limit or None)
CHECKS = {
    "`wind.Sum(*fields)` fields per sum": ("8", lambda _: wind.Sum(*[C] * 9), lambda _: wind.Sum(*[C] * 8)),
    "`wind.Sum` nesting depth (a sum of plain fields has depth 1)": (
        str(wind.SUM_MAX_DEPTH),
        lambda _: _nest(wind.SUM_MAX_DEPTH + 1),
        lambda _: _nest(wind.SUM_MAX_DEPTH),
    ),
    "`wind.Sum` plain fields reached in a tree of sums (repeats counted)": (
        str(wind.SUM_MAX_LEAVES),
        lambda _: wind.Sum(wind.Sum(*[wind.Sum(*[C] * 8)] * 8), C),
        lambda _: wind.Sum(*[wind.Sum(*[C] * 8)] * 8),
    ),
    "`wind.Dryden(seed=...)`": (
        "[0, 2**64 - 1]",
        lambda _: wind.Dryden(seed=2**64),
        lambda _: wind.Dryden(seed=2**64 - 1),
    ),
    "`Trajectory.sample(t)` sample times per call": (
        "4000000",
        lambda _: uf.plan([[0, 0, 1], [1, 0, 1]]).sample(np.zeros(4_000_001)),
        None,
    ),
    "`plan()` waypoints": (
        "1 000 000",
        lambda _: uf.plan(np.c_[np.arange(1_000_001.0) * 5, np.zeros(1_000_001), np.full(1_000_001, 10.0)]),
        None,
    ),
    "`track(dt_s=...)`": (
        f"(0, {control.MAX_DT_S}] s",
        lambda _: uf.track(_Long(1.0), dt_s=control.MAX_DT_S * 1.01),
        None,
    ),
    "`track` trajectory duration": ("3600 s", lambda _: uf.track(_Long(3600.5), dt_s=0.05), None),
    "`track(seed=...)`": ("[0, 2**31 - 1]", lambda _: uf.track(_Long(1.0), seed=2**31), None),
    "`track(failed_rotor=...)`": ("[0, 11]", lambda _: uf.track(_Long(1.0), failed_rotor=12), None),
    "`Multirotor(dt_s=...)`": (
        "[1e-06, 0.05] s",
        lambda _: uf.Multirotor(S1000(), dt_s=0.9e-6),
        lambda _: uf.Multirotor(S1000(), dt_s=1e-6),
    ),
    "`Multirotor.step(steps=...)`": (
        "[1, 100000000]",
        lambda _: uf.Multirotor(S1000()).step(np.zeros(8), 0),
        None,
    ),
    "`Multirotor.reset(rotor_thrust_n=...)` entries": (
        "12",
        lambda _: uf.Multirotor(S1000()).reset([0, 0, 0], rotor_thrust_n=np.ones(13)),
        None,
    ),
    "`VehicleParams` rotor count (validated)": ("[3, 12]", None, None),
    "`VehicleParams.set_rotors` spin": (
        "+1 or -1",
        lambda _: S1000().set_rotors(np.eye(3), [1, 1, 0], 0.1),
        None,
    ),
    "`power.Battery(cells=...)`": (
        "[1, 100]",
        lambda _: uf.power.Battery(cells=101),
        lambda _: uf.power.Battery(cells=100),
    ),
    "`mission.ClosedLoop(capacity_s=...)`": (
        "(0, 7200] s",
        lambda _: uf._core.mission.ClosedLoop(S1000(), capacity_s=7200.5),
        None,
    ),
    "`rotation.euler_from_rotation(R)`": (
        "1e-06",
        lambda _: _rotation_off(1e-5),
        lambda _: _rotation_off(1e-7),
    ),
}


def test_every_api_row_is_checked():
    assert set(_api_rows()) == set(CHECKS)


@pytest.mark.parametrize("row", sorted(CHECKS))
def test_api_row_matches_the_code(row, tmp_path):
    text, beyond, at = CHECKS[row]
    cell = _api_rows()[row]
    assert text in cell, f"{row}: doc says {cell!r}, code {text!r}"
    if beyond is not None:
        with pytest.raises(uf.InvalidInputError):
            beyond(tmp_path)
    if at is not None:
        at(tmp_path)


def test_rotor_count_bound_by_validate():
    v = S1000()
    v.set_rotors(np.array([[0.3, 0, 0], [0, 0.3, 0]]), [1, -1], 0.1)
    with pytest.raises(uf.InvalidInputError, match=re.escape("[3, 12]")):
        v.validate()
