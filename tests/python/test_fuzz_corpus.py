"""Replay of the kept fuzz corpora of the Python parsers (tests/fuzz/corpus/<harness>/,
crash reproducers included) through the same harness functions atheris fuzzes
(tests/fuzz/python/fuzz_<harness>.py; docs/fuzzing.md). Needs no atheris: each
input must raise urbanflight.InvalidInputError or give a valid, finite result."""

from __future__ import annotations

import importlib
import os
import sys
import warnings

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
FUZZ = os.path.join(HERE, "..", "fuzz")
sys.path.insert(0, os.path.join(FUZZ, "python"))

HARNESSES = ["waypoints", "geojson", "scenario"]


@pytest.mark.parametrize("name", HARNESSES)
def test_corpus_replays_cleanly(name):
    harness = importlib.import_module(f"fuzz_{name}")
    corpus = os.path.join(FUZZ, "corpus", name)
    files = sorted(os.listdir(corpus))
    assert len(files) >= 3, f"{corpus}: the kept corpus is missing"
    failures = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # pymap3d on far-away inputs
        for f in files:
            with open(os.path.join(corpus, f), "rb") as fh:
                data = fh.read()
            try:
                harness.one_input(data)
            except Exception as exc:  # noqa: BLE001 - any leak out of a parser is the failure
                failures.append(f"{f}: {type(exc).__name__}: {str(exc)[:200]}")
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("name", HARNESSES)
def test_seeds_reach_a_valid_parse(name):
    """Raw seeds are valid documents: the harness's output checks run on them (one_input
    returns True for a checked result, False for an InvalidInputError)."""
    harness = importlib.import_module(f"fuzz_{name}")
    corpus = os.path.join(FUZZ, "corpus", name)
    seeds = [f for f in sorted(os.listdir(corpus)) if f.startswith("seed-") and "structured" not in f]
    assert seeds
    for f in seeds:
        with open(os.path.join(corpus, f), "rb") as fh:
            assert harness.one_input(fh.read()) is True, f
