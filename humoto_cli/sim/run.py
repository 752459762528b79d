"""Running a scenario end to end: simulate, log to MCAP, summarise.

Timing per step (seconds, wall clock): ``step`` = preview + condensing + forming the
hierarchy + solving + advancing the state; ``solve`` = the backend calls alone.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..core.hierarchy import Status
from ..log import foxglove_scene
from ..log.mcap_log import McapLog
from .program import NonFiniteData


@dataclass
class RunResult:
    status: Status
    steps: int
    final: dict | None
    step_s: list[float] = field(default_factory=list)
    solve_s: list[float] = field(default_factory=list)
    message: str = ""
    output: Path | None = None

    def summary(self, name: str) -> dict:
        med = lambda v: statistics.median(v) if v else 0.0  # noqa: E731
        return {"status": self.status.value, "scenario": name, "steps": self.steps, "final": self.final,
                "timing": {"step_median_s": med(self.step_s), "step_max_s": max(self.step_s, default=0.0),
                           "solve_median_s": med(self.solve_s)},
                "message": self.message, "output": None if self.output is None else str(self.output)}


def simulate(s, output: str | Path | None = None, on_step: Callable | None = None) -> RunResult:
    """Run the compiled scenario ``s`` (walking or Pepper: it provides ``simulation()``,
    ``max_steps()``, its log ``messages`` and ``foxglove_scene``); with ``output`` write the
    MCAP log (complete even when a solve fails: the failure is its last ``/hmt/run`` message)
    with the Foxglove channels ``/tf`` and ``/scene`` beside the ``/hmt/*`` ones.  Interrupting
    leaves no file behind."""
    sim = s.simulation()
    messages = s.messages
    result = RunResult(Status.OPTIMAL, 0, None)
    log = None
    if output is not None:
        log = McapLog(output, messages.schemas(),
                      metadata={"scenario": s.name, "family": s.family,
                                "method": s.config.solver.method, "backend": s.config.solver.backend, **s.view_metadata()},
                      attachments={name: path.read_bytes() for name, path in s.files.items()},
                      protobuf_channels=foxglove_scene.CHANNELS)
    try:
        def record(rec) -> None:
            msg = messages.state_message(rec)
            result.steps += 1
            result.final = msg
            result.step_s.append(rec.step_s)
            result.solve_s.append(rec.solution.backend_time_s)
            if log is not None:
                log.write("/hmt/state", rec.t, msg)
                preview = messages.preview_message(rec) if s.spec.output.preview else None
                if preview is not None:
                    log.write("/hmt/preview", rec.t, preview)
                tf, scene = s.foxglove_scene(msg, preview)
                log.write_protobuf("/tf", rec.t, tf)
                log.write_protobuf("/scene", rec.t, scene)
            if on_step is not None:
                on_step(rec)

        try:
            records, status = sim.run(s.max_steps(), on_step=record)
            if status is not Status.OPTIMAL:
                result.message = f"step {records[-1].step} (t = {records[-1].t:g} s): {records[-1].solution.message or status.value}"
        except NonFiniteData as exc:
            status, result.message = Status.FAILED, str(exc)
        result.status = status
        if log is not None:
            log.write("/hmt/run", sim.t_ms / 1000, {"t": sim.t_ms / 1000, "step": result.steps,
                                                     "status": status.value, "message": result.message})
            result.output = log.close()
    except BaseException:
        if log is not None:
            log.abort()
        raise
    return result
