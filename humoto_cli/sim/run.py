"""Running a scenario end to end: the closed loop with its sinks (the MCAP log, the summary,
a user's callback).

Timing per step (seconds, wall clock): ``step`` = forming (preview, condensing, tasks) +
solving + advancing the state; ``solve`` = the backend calls alone.  The summary keeps one
float of each per step (8 bytes) for the medians, the count of steps whose solve warned and
the first few distinct warnings, nothing else.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..core.hierarchy import Status
from ..families.base import Record, Scenario
from ..outputs import partial_path
from .loop import Callback, Outcome, Sink, run


@dataclass
class RunResult:
    status: Status
    steps: int
    final: dict | None
    step_s: array = field(default_factory=lambda: array("d"))
    solve_s: array = field(default_factory=lambda: array("d"))
    message: str = ""
    output: Path | None = None
    outcome: Outcome | None = None
    warned_steps: int = 0  # steps whose solve carried warnings (weight ratios, a time limit overrun ...)
    warnings: list[str] = field(default_factory=list)  # the first distinct ones (at most MAX_WARNINGS)

    def summary(self, name: str) -> dict:
        """The ``--json`` output: the solver's ``status`` of the last solve, the ``outcome``
        (:mod:`.monitor`), the time ``outcome_t`` (s) and control step ``outcome_step`` it
        happened at, the ``metrics``, the last state, timings."""
        med = lambda v: float(np.median(v)) if len(v) else 0.0  # noqa: E731
        o = self.outcome
        return {"status": self.status.value, "outcome": o.outcome, "outcome_t": o.t, "outcome_step": o.step,
                "metrics": {**o.metrics, "steps": self.steps, "step_median_s": med(self.step_s)},
                "scenario": name, "steps": self.steps, "final": self.final,
                "timing": {"step_median_s": med(self.step_s), "step_max_s": max(self.step_s, default=0.0),
                           "solve_median_s": med(self.solve_s)},
                "warnings": {"steps": self.warned_steps, "first": self.warnings},
                "message": self.message, "output": None if self.output is None else str(self.output)}


#: distinct solver warnings a summary keeps
MAX_WARNINGS = 5


class Summary:
    """The sink of the run's summary: counts, timings, warnings, the last state message (of
    the state after the last step, or of the last step when the run stopped there), the outcome."""

    def __init__(self, scenario: Scenario) -> None:
        self.family = scenario.family
        self.result = RunResult(Status.OPTIMAL, 0, None)
        self._last: Record | None = None

    def step(self, record: Record) -> None:
        r = self.result
        r.steps += 1
        r.step_s.append(record.step_s)
        r.solve_s.append(record.solution.backend_time_s)
        if record.solution.warnings:
            r.warned_steps += 1
            for w in record.solution.warnings:
                if w not in r.warnings and len(r.warnings) < MAX_WARNINGS:
                    r.warnings.append(w)
        self._last = record

    def finish(self, last: Record | None, outcome: Outcome) -> None:
        self.result.status, self.result.message, self.result.outcome = outcome.status, outcome.message, outcome
        last = last if last is not None else self._last
        self.result.final = None if last is None else self.family.state_message(last)
        self._last = None


#: steps whose messages the MCAP log encodes and writes together: a step takes its messages'
#: parts (the record does not outlive it; :meth:`~humoto_cli.families.base.Family.message_parts`:
#: the messages themselves for a family that does not say what their parts are; walking, Pepper
#: and linear do, and the control steps between then run with their caches less disturbed,
#: ~0.7-1.4 ms less per walk_forward run), and the batch makes and encodes them (JSON, the Foxglove
#: scene) while the encoders' code is in the caches, which a control step between them evicts
#: (inside the loop: ~30 % less time per step than one step at a time;
#: ``benchmarks/bench_log.py``).  A batch's first message still finds them cold (~34 µs more):
#: 64 steps pay that once where 32 paid it twice (~0.6 µs less per walk_forward step inside the
#: loop), and hold ~0.2 MB of parts (a pending step keeps its solve's fields, not the solution:
#: :func:`humoto_cli.log.messages.solve_parts`).  The writer holds a chunk of 128 kiB before it
#: writes anyway.
BATCH = 64


class McapSink:
    """The MCAP log: ``/hmt/state`` (and ``/hmt/preview``) per step from the family's message
    builders, the Foxglove channels ``/tf`` and ``/scene``, the state after the last step,
    and ``/hmt/run``.  Written to a temporary name and renamed when complete; the messages of
    :data:`BATCH` steps are encoded together."""

    def __init__(self, scenario: Scenario, output: str | Path) -> None:
        from ..draw import foxglove
        from ..log.mcap_log import McapLog, json_bytes
        from ..log.messages import RunStatus, channel_schemas

        self.family, self.preview = scenario.family, scenario.preview
        self.metadata = scenario.metadata
        channels = channel_schemas({**self.family.channels(), "/hmt/run": RunStatus})
        self.log = McapLog(output, channels,
                           metadata={"scenario": scenario.name, "family": self.family.name, "method": scenario.solver.method,
                                     "backend": scenario.solver.backend, **scenario.metadata},
                           attachments={name: path.read_bytes() for name, path in scenario.files.items()},
                           protobuf_channels=foxglove.CHANNELS)
        self.scene = self.family.foxglove_encoder(self.metadata)
        self._json = json_bytes
        # a step's messages taken as parts (or whole), made into messages with the batch
        self._state_parts, self._state_from, self._preview_parts, self._preview_from = self.family.message_parts()
        self._pending: list[tuple] = []  # (t, state, preview or None) not yet written, as their parts
        self.path: Path | None = None
        self.t = 0.0
        self.steps = 0

    def step(self, record: Record) -> None:
        self._pending.append((record.t, self._state_parts(record), self._preview_parts(record) if self.preview else None))
        self.t = record.t
        self.steps += 1
        if len(self._pending) >= BATCH:
            self._write_pending()

    def _write_pending(self) -> None:
        """Every pending step's messages in the order they are written: the state first (a
        log cut after any message of a step holds its state), its Foxglove scene, the preview."""
        write, json_bytes, scene = self.log.write_all, self._json, self.scene.encode
        state_from, preview_from = self._state_from, self._preview_from
        for t, state, preview in self._pending:
            state, preview = state_from(state), None if preview is None else preview_from(preview)
            tf, update = scene(state, preview)
            messages = [("/hmt/state", json_bytes(state)), ("/tf", tf), ("/scene", update)]
            if preview is not None:
                messages.append(("/hmt/preview", json_bytes(preview)))
            write(t, messages)
        self._pending.clear()

    def finish(self, last: Record | None, outcome: Outcome) -> None:
        if last is not None:
            self._pending.append((last.t, self._state_parts(last), None))
            self.t = last.t
        self._write_pending()
        self.log.write("/hmt/run", self.t, {"t": self.t, "step": self.steps, "status": outcome.status.value,
                                            "outcome": outcome.outcome, "message": outcome.message})
        self.path = self.log.close()

    def abort(self) -> None:
        self.log.abort()


def simulate(scenario: Scenario, output: str | Path | None = None, on_step: Callable[[Record], None] | None = None,
             max_steps: int | None = None) -> RunResult:
    """Run the compiled ``scenario``; with ``output`` write the MCAP log (complete even when a
    solve fails: the failure is its last ``/hmt/run`` message).  Interrupting leaves no file
    behind."""
    summary = Summary(scenario)
    sinks: list[Sink] = [summary]
    log = None
    try:
        if output is not None:
            log = McapSink(scenario, output)
            sinks.append(log)
        if on_step is not None:
            sinks.append(Callback(on_step))
        run(scenario, sinks, max_steps)
    except BaseException:  # (an error or a signal, also while the log opens: its partial file removed)
        if log is not None:
            log.abort()
        elif output is not None:
            partial_path(Path(output)).unlink(missing_ok=True)
        raise
    result = summary.result
    result.output = None if log is None else log.path
    return result
