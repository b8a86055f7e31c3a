"""docs/montecarlo_results.md against fresh runs (as tests/python/test_results.py does for
docs/results.md): the campaign's failing runs and its first passed runs, each replayed alone
(`run_one(replay(seed, i))`, the same record the campaign wrote), must give the status and the
failed criteria the file lists, and the rotor-failure matrix flown again must give the file's
table. A change that moves any of them fails here until scripts/montecarlo_results.py is rerun.
docs/montecarlo.md itself quotes no campaign numbers (checked below)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

from urbanflight import montecarlo as mc

ROOT = Path(__file__).resolve().parents[2]


def _mod():
    spec = importlib.util.spec_from_file_location("uf_mc_results", ROOT / "scripts" / "montecarlo_results.py")
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def _text(*parts):
    return ROOT.joinpath(*parts).read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def data():
    return _mod().read_data(_text("docs", "montecarlo_results.md"))


def test_counts_add_up(data):
    assert data["passed"] + data["failed"] + data["crashed"] == data["runs"]
    assert len(data["failing"]) == data["failed"] + data["crashed"]
    assert data["checked_passed"], "no passed run to replay"


def test_listed_runs_replay_to_the_listed_outcome(data):
    seed = data["seed"]
    cases = [(f["index"], f["status"], f["failed"]) for f in data["failing"]]
    cases += [(i, "passed", []) for i in data["checked_passed"]]
    for index, status, failed in cases:
        rec = mc.run_one(mc.replay(seed, index))
        got = [k for k, ok in rec["criteria"].items() if not ok]
        assert (rec["status"], got) == (status, failed), (
            f"run {index}: file says {status} {failed}, a fresh run gives {rec['status']} {got}: "
            "rerun scripts/montecarlo_results.py"
        )


def test_rotor_failure_matrix_matches_a_fresh_run():
    text = _text("docs", "montecarlo_results.md")
    table = mc.rotor_failure_table(mc.rotor_failure_matrix(workers=1))
    assert table in text, "the rotor-failure table is stale: rerun scripts/montecarlo_results.py"


def test_montecarlo_md_quotes_no_campaign_numbers():
    text = _text("docs", "montecarlo.md")
    # Pass and failure counts of a campaign belong in the generated file.
    for pattern in (r"\b\d+ passed\b", r"\b\d+ failed\b", r"\b\d+ / \d+ ok\b", r"\b\d+ crashed\b"):
        assert not re.search(pattern, text), f"docs/montecarlo.md quotes a campaign count ({pattern})"
    assert "montecarlo_results.md" in text
