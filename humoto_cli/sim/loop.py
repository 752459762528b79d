"""The closed loop shared by the simulations: step until the run is over, a step limit or a
failed solve.  Python's cyclic garbage collector is paused meanwhile, as real-time loops do
(a full collection costs tens of milliseconds; the loop's objects are freed by reference
counting)."""

from __future__ import annotations

import gc
from typing import Callable, TypeVar

from ..core.hierarchy import Status

R = TypeVar("R")


def run_steps(step: Callable[[], R | None], max_steps: int | None = None,
              on_step: Callable[[R], None] | None = None) -> tuple[list[R], Status]:
    """Call ``step`` (a record with a ``solution``, or ``None`` when the run is over) until
    the end, ``max_steps`` records or a record whose solve is not optimal; its status."""
    records: list[R] = []
    collecting = gc.isenabled()
    gc.collect()
    gc.disable()
    try:
        while max_steps is None or len(records) < max_steps:
            rec = step()
            if rec is None:
                break
            records.append(rec)
            if on_step is not None:
                on_step(rec)
            if rec.solution.status is not Status.OPTIMAL:
                return records, rec.solution.status
        return records, Status.OPTIMAL
    finally:
        if collecting:
            gc.enable()
