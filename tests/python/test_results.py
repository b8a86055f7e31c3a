"""docs/results.md and the README's results sentence against a fresh run.

The oracle is the simulation itself, run now: scripts/results.py flies the default mission
(adaptive, baseline, the paper's raw limits, seeds 0-4) and renders the documents; the test
fails when the committed files differ, i.e. when a change moved a number the docs quote
without `scripts/results.sh` being rerun. It also checks that the README keeps no copy of the
numbers outside the generated block.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# docs/mission.md, "The RMS bound": the baseline PID alone against the adaptive loop, seed 0.
BASELINE_RMS_RATIO = 3.0


def _load_results_module():
    spec = importlib.util.spec_from_file_location("uf_results", ROOT / "scripts" / "results.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def fresh():
    mod = _load_results_module()
    return mod, mod.collect()


def _read(*parts):
    return ROOT.joinpath(*parts).read_text(encoding="utf-8")


def test_results_md_matches_a_fresh_run(fresh):
    mod, runs = fresh
    committed = mod.strip_wall(_read("docs", "results.md"))
    assert committed == mod.strip_wall(mod.render_results(runs)), (
        "docs/results.md is stale: run scripts/results.sh"
    )


def test_readme_block_matches_a_fresh_run(fresh):
    mod, runs = fresh
    readme = _read("README.md")
    assert readme == mod.readme_with_block(readme, mod.render_readme_block(runs)), (
        "README.md's results block is stale: run scripts/results.sh"
    )


def test_fresh_run_is_the_documented_mission(fresh):
    # Independent of the rendering: the seed-0 run reaches the goal and the adaptive controller
    # tracks better than the baseline alone (the claim the README makes in words).
    _, runs = fresh
    a, b = runs["adaptive"], runs["baseline"]
    assert a["reached_goal"]
    assert b["reached_goal"]
    assert a["rms_position_error_m"] < b["rms_position_error_m"]
    assert runs["seeds"][0] == a
    # docs/mission.md, "The RMS bound": the adaptive loop keeps the 0.5 m safety bound, and the
    # baseline alone tracks at least BASELINE_RMS_RATIO times less closely on the same seed.
    assert a["rms_position_error_m"] < 0.5
    assert b["rms_position_error_m"] >= BASELINE_RMS_RATIO * a["rms_position_error_m"]
    # docs/mission.md, "Planning margins": at the paper's raw limits the mission is shorter and
    # tracks less closely than with the margins.
    p = runs["paper_limits"]
    assert p["mission_time_s"] < a["mission_time_s"]
    assert p["rms_position_error_m"] > a["rms_position_error_m"]


def test_readme_quotes_mission_numbers_only_in_the_generated_block(fresh):
    mod, runs = fresh
    readme = _read("README.md")
    outside = readme[: readme.find(mod.BEGIN)] + readme[readme.find(mod.END) :]
    a, b = runs["adaptive"], runs["baseline"]
    for key in ("mission_time_s", "rms_position_error_m", "max_tilt_deg"):
        for r in (a, b):
            for digits in (1, 2, 3):
                text = f"{r[key]:.{digits}f}"
                if float(text) >= 1.0 or digits >= 2:  # "0.1" alone is too common to mean anything
                    assert not re.search(rf"(?<![\d.]){re.escape(text)}(?![\d])", outside), (
                        f"README quotes {key} = {text} outside the generated block"
                    )
