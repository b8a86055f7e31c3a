"""Monte Carlo campaigns over a mission scenario (docs/montecarlo.md).

Each run i of a campaign with seed S draws its dispersions and faults from child i
of ``numpy.random.SeedSequence(S)`` (``SeedSequence(S).spawn(n)[i]``, which is
``SeedSequence(S, spawn_key=(i,))``), so any run can be replayed alone with
``replay(S, i)``. The simulated vehicle is dispersed (mass, inertia, drag) while the
planner, estimator and controller keep the nominal parameters.

    from urbanflight import montecarlo
    summary = montecarlo.run_campaign(runs=100, workers=2, out_dir="out/mc", seed=1)
    spec = montecarlo.replay(1, 17)              # run 17 alone
    record = montecarlo.run_one(spec)

Finished runs are written one JSON file each to ``out_dir/runs/`` as they complete:
an interrupted campaign keeps them and a rerun with the same seed and scenario
skips them. Backends: in-process (workers=1), a local process pool (spawn), or a
Dask distributed scheduler (``scheduler=ADDRESS`` or a ``distributed.Client``).

The package has one module per concern: ``dispersion`` (what varies, the criteria, the
seeded draw of each run), ``campaign`` (flying and persisting a campaign, its summary)
and ``rotor_failure`` (the rotor-failure matrix). Every public name is re-exported here.
"""

from __future__ import annotations

from .campaign import (
    ENERGY_TOLERANCE,
    MAIN_METRICS,
    MAX_RECORD_BYTES,
    MAX_WORKERS,
    SCHEDULER_TIMEOUT_S,
    histograms,
    run_campaign,
    run_one,
    summarize,
)
from .dispersion import (
    CRITERIA,
    MAX_RUNS,
    OUTCOMES,
    SAFE_OUTCOMES,
    Criteria,
    Dispersion,
    RunSpec,
    replay,
    run_outcome,
    sample_run,
)
from .rotor_failure import (
    HEADINGS,
    MATRIX_CENTER_M,
    rotor_failure_case,
    rotor_failure_matrix,
    rotor_failure_table,
)

__all__ = [
    "CRITERIA",
    "ENERGY_TOLERANCE",
    "HEADINGS",
    "MAIN_METRICS",
    "MATRIX_CENTER_M",
    "MAX_RECORD_BYTES",
    "MAX_RUNS",
    "MAX_WORKERS",
    "OUTCOMES",
    "SAFE_OUTCOMES",
    "SCHEDULER_TIMEOUT_S",
    "Criteria",
    "Dispersion",
    "RunSpec",
    "histograms",
    "replay",
    "rotor_failure_case",
    "rotor_failure_matrix",
    "rotor_failure_table",
    "run_campaign",
    "run_one",
    "run_outcome",
    "sample_run",
    "summarize",
]
