"""The benchmarks' timed sink (``benchmarks/closed_loop.py``'s ``Timings``) keeps of each step
exactly what a sink that keeps the records would read from them: its time, the backend's time
and iterations inside it and whether it was certified, and nothing of the record itself."""

import sys
from pathlib import Path

from humoto_cli.core.hierarchy import Status
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import Collect, run

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from closed_loop import Timings  # noqa: E402


def test_the_timed_sink_keeps_each_steps_times_and_certification_of_the_same_run():
    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", ["duration=2"])
    timings, keep = Timings(), Collect()
    run(s, [timings, keep])  # (one run, both sinks: the same records)
    records = keep.records
    assert len(records) > 10 and len(timings.step_s) == len(records)
    assert timings.step_s == [r.step_s for r in records]
    assert timings.backend_s == [r.solution.backend_time_s for r in records]
    assert timings.iterations == [r.solution.iterations for r in records]
    assert timings.certified == [r.solution.status is Status.OPTIMAL for r in records]
    assert all(timings.certified)
    assert not any(hasattr(timings, name) for name in ("records", "last"))  # (it keeps no record)
