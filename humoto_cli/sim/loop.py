"""The one receding-horizon loop of every model family.

Every control period: the family's model forms the step (condensed model, expressions,
regions, references), the compiled program turns the spec's tasks into the step's hierarchy,
the previous optimal plan shifted by one period (by the layouts the step declares) is the
hot start, the solver solves, the model records the state and the decision and advances the
plant, and every sink receives the record.  The loop keeps only what the next step needs
(the shifted plan and active set): a run of any length uses the same memory.  The run stops
at the end of the plan, after ``max_steps`` steps, at a solve that is not optimal (that step
is still emitted, the state is not advanced), at non-finite data, or when the
:class:`~.monitor.Monitor` finds that the robot fell or diverged (that state is emitted, not
advanced): every run ends with an outcome (:data:`~.monitor.OUTCOMES`).

BLAS runs on one thread inside the loop (a control step's matrices are small: a second
thread only adds synchronisation, and on busy cores it made solves several times slower);
the environment variable ``HMT_BLAS_THREADS`` sets another number, ``HMT_BLAS_THREADS=default``
leaves BLAS as the process found it.
"""

from __future__ import annotations

import gc
import time
from contextlib import nullcontext
from dataclasses import dataclass, field
from functools import cache
from typing import Callable, Iterable, Protocol

from ..core.hierarchy import Status
from ..blas import blas_threads_setting
from ..errors import NonFiniteData
from ..families.base import Record, Scenario
from ..mpc.shift import HotStart
from ..solvers import Solver
from .monitor import Monitor


class Sink(Protocol):
    """Where the steps of a run go (the MCAP log, a summary, a user's callback)."""

    def step(self, record: Record) -> None:
        """One control step (with its solution and hierarchy)."""

    def finish(self, last: Record | None, outcome: Outcome) -> None:
        """The run is over: ``last`` is the state after the last control step (``None`` when
        the run stopped at a step's state: a failed solve, a fall), ``outcome`` how it ended."""


@dataclass
class Callback:
    """A sink that calls ``function(record)`` at every step."""

    function: Callable[[Record], None]

    def step(self, record: Record) -> None:
        self.function(record)

    def finish(self, last: Record | None, outcome: Outcome) -> None:
        pass


@dataclass(frozen=True)
class Outcome:
    """How a run ended: the solver's ``status`` of the last solve, the control ``steps``, the
    ``outcome`` (:data:`~.monitor.OUTCOMES`) at time ``t`` (s) and control step ``step``, and
    the monitor's ``metrics``."""

    status: Status
    steps: int
    message: str = ""
    outcome: str = "completed"
    t: float | None = None
    step: int | None = None
    metrics: dict = field(default_factory=dict)


def _failed(status: Status) -> str:
    return "infeasible" if status is Status.INFEASIBLE else "solver_failed"


def blas_threads():
    """The context of the loop's BLAS threads (:func:`humoto_cli.blas.blas_threads_setting`)
    as a threadpoolctl limit, or no limit for ``default``."""
    threads = blas_threads_setting()
    if threads is None:
        return nullcontext()
    return _threadpools().limit(limits=threads, user_api="blas")


@cache
def _threadpools():
    """The process's BLAS and OpenMP libraries, inspected at the first run (a limit made from
    it leaves no reference cycle behind, a fresh ``threadpool_limits`` does); a BLAS loaded
    after that is not limited."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def run(scenario: Scenario, sinks: Iterable[Sink] = (), max_steps: int | None = None) -> Outcome:
    """Run ``scenario`` in closed loop, every step to every sink (``max_steps``: at most that
    many steps, besides the scenario's own limit)."""
    sinks = list(sinks)
    limits = [m for m in (max_steps, scenario.max_steps) if m is not None]
    limit = min(limits) if limits else None
    settings = scenario.solver
    model = scenario.run_model()
    monitor = Monitor(scenario)
    solver = _solver(settings)
    hot = HotStart(settings.hot_start)
    program = scenario.program
    steps, status, message, end = 0, Status.OPTIMAL, "", None
    gc.freeze()  # what loading made is never collected: collections scan only the loop's objects
    try:
        with blas_threads():
            while limit is None or steps < limit:
                t0 = time.perf_counter()
                step = model.form()
                if step is None:
                    break
                try:
                    hierarchy, layouts = program.hierarchy(step)
                except ValueError as exc:  # a task with non-finite rows
                    raise NonFiniteData(f"step {steps} (t = {model.t:g} s): {exc}") from None
                guess, active = hot.guesses(step, hierarchy, layouts)
                solution = solver.solve(hierarchy, guess=guess, active_set_guess=active,
                                        max_iterations=settings.max_iterations, time_limit=settings.time_limit)
                if solution.status is Status.UNCERTIFIED:
                    solver, solution = _solve_afresh(settings, hierarchy, solution)
                record = model.record(step, solution)
                record.hierarchy = hierarchy
                optimal = solution.status is Status.OPTIMAL
                event = monitor.step(record)
                if optimal and event is None:
                    hot.remember(step, hierarchy, solution)
                    model.advance(record)
                record.step_s = time.perf_counter() - t0
                steps += 1
                for sink in sinks:
                    sink.step(record)
                if not optimal:
                    status = solution.status
                    message = _at(record, solution.message or status.value)
                    end = (_failed(status), record.t, record.step)
                    break
                if event is not None:
                    message = _at(record, event.message)
                    end = (event.outcome, record.t, record.step)
                    break
    except NonFiniteData as exc:
        status, message = Status.FAILED, str(exc)
        end = ("diverged", model.t, steps)
    finally:
        gc.unfreeze()
    last = model.last() if end is None else None
    if last is not None:
        event = monitor.step(last)
        end = ("completed", last.t, last.step) if event is None else (event.outcome, last.t, last.step)
        if event is not None:
            message = _at(last, event.message)
    outcome = Outcome(status, steps, message, *end, monitor.metrics())
    for sink in sinks:
        sink.finish(last, outcome)
    return outcome


def _solver(settings) -> Solver:
    """A new solver of the controller's method, backend and options."""
    return Solver(settings.method, settings.backend, options=settings.options)


def _at(record: Record, text: str) -> str:
    """``text`` said at the record's step and time."""
    return f"step {record.step} (t = {record.t:g} s): {text}"


def _solve_afresh(settings, hierarchy, uncertified):
    """An uncertified answer of a reused solver, solved again by a fresh one: a backend's
    workspace kept from the previous steps (DAQP's working set) can end where the polish finds
    no certificate although a cold solve of the same QPs is certified.  The fresh solver (and
    its workspace) serves the next steps; the retry is said in the answer's warnings."""
    fresh = _solver(settings)
    solution = fresh.solve(hierarchy, max_iterations=settings.max_iterations, time_limit=settings.time_limit)
    if solution.status is Status.OPTIMAL:
        solution.warnings.append(f"solved afresh (without the previous steps' workspace) after: {uncertified.uncertified_reason}")
    return fresh, solution


class Collect:
    """A sink that keeps every record (tests and small studies: memory grows with the run)."""

    def __init__(self) -> None:
        self.records: list[Record] = []

    def step(self, record: Record) -> None:
        self.records.append(record)

    def finish(self, last: Record | None, outcome: Outcome) -> None:
        self.last = last


def collect(scenario: Scenario, max_steps: int | None = None,
            on_step: Callable[[Record], None] | None = None) -> tuple[list[Record], Status]:
    """Every record of a run and how it ended."""
    keep = Collect()
    outcome = run(scenario, [keep] + ([Callback(on_step)] if on_step else []), max_steps)
    return keep.records, outcome.status
