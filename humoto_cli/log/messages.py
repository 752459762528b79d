"""The message models every family's log shares (design.md "Simulation output"): the
solve of a step and how the run ended; and small helpers to build message dicts.  The pydantic
models give the JSON Schemas (in the file and in ``schemas/``); they are made when first asked
for (a module attribute, :data:`MODELS`), a run's messages being plain dicts."""

from __future__ import annotations

from functools import cache
from typing import Callable, Optional

import numpy as np

Vec2 = list[float]
Vec3 = list[float]



def lazy_models(module: str, names: tuple[str, ...], make: Callable[[], dict]) -> Callable[[str], object]:
    """The ``__getattr__`` (PEP 562) of a messages module whose pydantic models (the
    attributes ``names``) are made by ``make()`` when first asked for: a run builds its
    messages as dicts, only the log's and the ``schema`` command's JSON Schemas need the models
    (~10-40 ms to make, which a run without a log would pay for its last state message)."""
    made = cache(make)

    def __getattr__(name: str):
        if name in names:
            return made()[name]
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__


#: the models, made when first asked for (``humoto_cli.log.messages.SolverInfo``)
MODELS = ("Message", "SolverInfo", "RunStatus", "DisturbanceInfo", "OptionalSolver", "StepMessage", "StateMessage")


def _models() -> dict[str, type]:
    """The pydantic models of the messages every family's log shares."""
    from pydantic import BaseModel, ConfigDict, Field

    class Message(BaseModel):
        model_config = ConfigDict(extra="forbid")

    class SolverInfo(Message):
        status: str = Field(description="optimal (solved and certified, see the README's tolerances), uncertified, infeasible, "
                            "max_iterations, time_limit or failed")
        time_s: float = Field(description="the whole solve")
        backend_time_s: float = Field(description="the backend calls alone")
        iterations: int
        objectives: list[float] = Field(description="per level: sum of weight * ||violation||²")
        certified: bool = Field(description="every level's answer has a KKT certificate (status optimal)")
        uncertified_reason: Optional[str] = Field(None, description="why not, when not certified")
        widening: float = Field(0.0, description="relative widening of higher levels' rows a backend needed (0: none)")
        warnings: list[str] = Field([], description="e.g. weight ratios beyond double precision, a time limit overrun")

    class RunStatus(Message):
        model_config = ConfigDict(title="hmt.Run", extra="forbid")
        t: float
        step: int
        status: str = Field(description="the status of the last solve: optimal, or the status of the failed solve")
        outcome: str = Field(description="completed, fell, diverged, infeasible or solver_failed (humoto_cli.sim.monitor)")
        message: str = ""

    class DisturbanceInfo(Message):
        """What disturbed the simulated robot at a step (humoto_cli.families.disturbances)."""

        push: Optional[Vec2] = Field(None, description="the velocity change applied at t (m/s, world)")
        force: Optional[Vec2] = Field(None, description="the mean external force over [t, t + T_s] (N, world)")
        noise: Optional[dict[str, Vec2]] = Field(None, description="the noise added to each measured component (SI)")
        delay: Optional[int] = Field(None, description="the plan applied this many control periods late")

    #: the ``solver`` field of a state message: absent on the last message (the state after the
    #: last control step, which nothing was solved for)
    OptionalSolver = Optional[SolverInfo]

    class StepMessage(Message):
        """What every family's ``/hmt/state`` and ``/hmt/preview`` message starts with."""

        t: float = Field(description="s")
        step: int

    class StateMessage(StepMessage):
        """What every family's ``/hmt/state`` message has besides its model's state: the solve of
        the step (absent on the last message, the state after the last step) and what disturbed
        the robot then."""

        solver: OptionalSolver = Field(None, description="the solve of this step; absent on the last message, the state after the last step")
        disturbance: Optional[DisturbanceInfo] = Field(None, description="what disturbed the robot at this step (a scenario's disturbances)")

    return {name: value for name, value in locals().items() if name in MODELS}


__getattr__ = lazy_models(__name__, MODELS, _models)


_F8 = np.dtype(np.float64)


def floats(a) -> list[float]:
    """A vector as a list of Python floats (``tolist`` for a float64 array: the same floats,
    without one ``float()`` call each)."""
    if type(a) is np.ndarray and a.dtype is _F8 and a.ndim == 1:
        return a.tolist()
    return list(map(float, a))


def solver_info(sol) -> dict:
    """The ``solver`` part of a state message."""
    return _solver_part(*_solve_fields(sol))


def _solve_fields(sol) -> tuple:
    """What the ``solver`` part of a solution's state message is made of (its objectives
    computed, :attr:`Solution.objectives`), without the solution: not its hierarchy's rows."""
    return (sol.status, sol.time_s, sol.backend_time_s, sol.iterations, sol.objectives, sol.certified, sol.widening,
            sol.warnings, sol.uncertified_reason)


def _solver_part(status, time_s, backend_time_s, iterations, objectives, certified, widening, warnings, reason) -> dict:
    """:func:`solver_info` of :func:`_solve_fields` (the status's ``_value_``: its value,
    without the Python-level ``Enum.value`` property a step would pay ~1 µs for)."""
    info = {"status": status._value_, "time_s": time_s, "backend_time_s": backend_time_s, "iterations": int(iterations),
            "objectives": floats(objectives), "certified": certified, "widening": float(widening), "warnings": list(warnings)}
    if not certified:
        info["uncertified_reason"] = reason
    return info


def with_step(msg: dict, record) -> dict:
    """``msg`` with the ``solver`` part of the record's solution (none for the last state)
    and what disturbed the robot at the record's step (if anything)."""
    return with_solve(msg, *solve_parts(record))


def solve_parts(record) -> tuple:
    """What the ``solver`` part of a record's state message and its disturbance are made of,
    taken at the step: the fields of the record's solution (none for the last state;
    :func:`_solve_fields`), its objectives computed (:attr:`Solution.objectives`: from its
    hierarchy's rows while the step's arrays are in the caches), and what disturbed the robot
    then.  The solution is not kept (its hierarchy's rows: ~55 kB a step on Pepper, for the
    steps the log's batch holds, ``humoto_cli.sim.run.BATCH``); a later step changes none of
    its fields, and the ``solver`` part is made of them with the message (:func:`with_solve`,
    in the log's batch)."""
    solution = record.solution
    return None if solution is None else _solve_fields(solution), record.disturbance


def with_solve(msg: dict, solve: tuple | None, disturbance: dict | None) -> dict:
    """:func:`with_step` given the parts :func:`solve_parts` took."""
    if solve is not None:
        msg["solver"] = _solver_part(*solve)
    if disturbance is not None:
        msg["disturbance"] = disturbance
    return msg


def channel_schemas(channels: dict) -> dict[str, dict]:
    """Topic -> the JSON Schema of its model, generated once per model in a process (pydantic
    takes milliseconds per model): the dicts are shared, not to be changed."""
    return {topic: _schema(model) for topic, model in channels.items()}


@cache
def _schema(model: type) -> dict:
    return model.model_json_schema()
