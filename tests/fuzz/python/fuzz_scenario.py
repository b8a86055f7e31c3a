#!/usr/bin/env python3
"""Fuzz harness: TOML mission scenarios through urbanflight.mission.scenario
(load_scenario on the raw bytes as a file, scenario_from_dict on a mutated
default scenario).

Every input must either raise urbanflight.InvalidInputError or give a Scenario
whose numbers are all finite and that survives the round trip through
scenario_to_toml -> tomllib -> scenario_from_dict unchanged. Any other
exception is a bug.

    python tests/fuzz/python/fuzz_scenario.py [libFuzzer flags] CORPUS_DIR...   (needs atheris)
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import tempfile

import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _fuzzgen as fg
from _fuzzgen import check

_tmp = tempfile.mkdtemp(prefix="uf_fuzz_scenario_")
scenario = None
InvalidInputError = None
SEED = None
KEYS = []


def load():
    global scenario, InvalidInputError, SEED, KEYS
    import urbanflight
    from urbanflight.mission import scenario as sc

    scenario, InvalidInputError = sc, urbanflight.InvalidInputError
    SEED = tomllib.loads(sc.scenario_to_toml(sc.default_scenario()))
    SEED["route"]["waypoints_m"] = [[0.0, 0.0, 10.0], [50.0, 0.0, 10.0]]
    SEED["city"]["origin_lla"] = [47.3769, 8.5417, 408.0]
    KEYS = sorted({k for sec in SEED.values() if isinstance(sec, dict) for k in sec} | set(SEED))


def _numbers(obj):
    if isinstance(obj, bool):
        return
    if isinstance(obj, (int, float)):
        yield obj
    elif isinstance(obj, (list, tuple)):
        for x in obj:
            yield from _numbers(x)
    elif dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            yield from _numbers(getattr(obj, f.name))


def one_input(data: bytes) -> bool:
    """False: a clean InvalidInputError; True: a result that passed the checks."""
    if scenario is None:
        load()
    r = fg.Reader(data)
    try:
        if r.byte() & 1:
            path = os.path.join(_tmp, "scenario.toml")
            with open(path, "wb") as fh:
                fh.write(r.rest())
            s = scenario.load_scenario(path)
        else:
            s = scenario.scenario_from_dict(fg.mutate(SEED, r, KEYS), base_dir=_tmp)
    except InvalidInputError:
        return False
    check(isinstance(s, scenario.Scenario), "failed: isinstance(s, scenario.Scenario)")
    bad = [x for x in _numbers(s) if not math.isfinite(x)]
    check(not bad, lambda: f"non-finite numbers {bad} in {s!r}")
    text = scenario.scenario_to_toml(s)
    back = scenario.scenario_from_dict(tomllib.loads(text), base_dir=s.base_dir)
    check(back == s, lambda: f"round trip changed the scenario:\n{s!r}\n{back!r}")

    return True


def main():
    import atheris

    with atheris.instrument_imports(include=["urbanflight", "tomllib", "_fuzzgen"]):
        load()
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
