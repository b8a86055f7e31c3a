"""Replay of the kept fuzz corpora of the Python parsers (tests/fuzz/corpus/<harness>/,
crash reproducers included) through the same harness functions atheris fuzzes
(tests/fuzz/python/fuzz_<harness>.py; docs/fuzzing.md). Needs no atheris: each
input must raise urbanflight.InvalidInputError or give a valid, finite result."""

from __future__ import annotations

import importlib
import sys
import warnings
from pathlib import Path

import pytest

FUZZ = Path(__file__).resolve().parents[1] / "fuzz"
sys.path.insert(0, str(FUZZ / "python"))

HARNESSES = ["waypoints", "geojson", "scenario"]


@pytest.mark.parametrize("name", HARNESSES)
def test_corpus_replays_cleanly(name):
    harness = importlib.import_module(f"fuzz_{name}")
    corpus = FUZZ / "corpus" / name
    files = sorted(corpus.iterdir())
    assert len(files) >= 3, f"{corpus}: the kept corpus is missing"
    failures = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # pymap3d on far-away inputs
        for f in files:
            try:
                harness.one_input(f.read_bytes())
            except Exception as exc:  # noqa: BLE001 - any leak out of a parser is the failure
                failures.append(f"{f.name}: {type(exc).__name__}: {str(exc)[:200]}")
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("name", HARNESSES)
def test_seeds_reach_a_valid_parse(name):
    """Raw seeds are valid documents: the harness's output checks run on them (one_input
    returns True for a checked result, False for an InvalidInputError)."""
    harness = importlib.import_module(f"fuzz_{name}")
    corpus = FUZZ / "corpus" / name
    seeds = [f for f in sorted(corpus.iterdir()) if f.name.startswith("seed-") and "structured" not in f.name]
    assert seeds
    for f in seeds:
        assert harness.one_input(f.read_bytes()) is True, f.name
