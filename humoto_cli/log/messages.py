"""The message models every family's log shares (design.md "Simulation output"): the
solve of a step and how the run ended; and small helpers to build message dicts.  The pydantic
models give the JSON Schemas (in the file and in ``schemas/``)."""

from __future__ import annotations

from typing import Optional

from pydantic import BaseModel, ConfigDict, Field

Vec2 = list[float]
Vec3 = list[float]


class Message(BaseModel):
    model_config = ConfigDict(extra="forbid")


class SolverInfo(Message):
    status: str
    time_s: float = Field(description="the whole solve")
    backend_time_s: float = Field(description="the backend calls alone")
    iterations: int
    objectives: list[float] = Field(description="per level: sum of weight * ||violation||²")


class RunStatus(Message):
    model_config = ConfigDict(title="hmt.Run", extra="forbid")
    t: float
    step: int
    status: str = Field(description="optimal (the run completed) or the status of the failed solve")
    message: str = ""


#: the ``solver`` field of a state message: absent on the last message (the state after the
#: last control step, which nothing was solved for)
OptionalSolver = Optional[SolverInfo]


def floats(a) -> list[float]:
    return [float(v) for v in a]


def solver_info(sol) -> dict:
    """The ``solver`` part of a state message."""
    return {"status": sol.status.value, "time_s": sol.time_s, "backend_time_s": sol.backend_time_s,
            "iterations": int(sol.iterations), "objectives": [float(v) for v in sol.objectives]}


def with_solver(msg: dict, solution) -> dict:
    """``msg`` with the ``solver`` part of ``solution`` (none for the last state)."""
    if solution is not None:
        msg["solver"] = solver_info(solution)
    return msg


def channel_schemas(channels: dict) -> dict[str, dict]:
    return {topic: model.model_json_schema() for topic, model in channels.items()}
