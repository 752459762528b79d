"""Reading a run's MCAP log for the viewer and the plots: the ``/hmt/state`` messages
(validated by their family's pydantic model, found through the registry by the schema's
title) and the raw ``/hmt/preview`` of each step.  World frame, metres, seconds, radians."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..families import Family, families, family
from ..log.reader import UnreadableLog, read_log


class LogError(ValueError):
    """A file that is not a run log of hmt."""


@dataclass
class Run:
    name: str
    family: str  # the registry's name of the family that wrote it
    t: np.ndarray  # (K,)
    states: list[dict]
    previews: list[bytes | None]  # the raw /hmt/preview message of each step, decoded on demand
    status: str = "optimal"
    metadata: dict = field(default_factory=dict)
    #: how the run ended (``/hmt/run``: completed, fell, diverged, infeasible or
    #: solver_failed) and when (s; ``None`` when the log does not say)
    outcome: str = "completed"
    outcome_t: float | None = None

    @property
    def ending(self) -> str:
        """How the run ended in words: ``completed``, ``fell at t = 1.23 s``, and the last
        solve's status when it was not ``optimal``."""
        text = self.outcome if self.outcome_t is None or self.outcome == "completed" else f"{self.outcome} at t = {self.outcome_t:.2f} s"
        return text if self.status == "optimal" else f"{text}, solver {self.status}"

    def preview(self, k: int) -> dict | None:
        """The plan of step ``k`` (None when the run logged no preview)."""
        raw = self.previews[k]
        return None if raw is None else json.loads(raw)

    @property
    def steps(self) -> int:
        return len(self.states)

    @property
    def owner(self) -> Family:
        """The family that wrote the run (it draws it)."""
        return family(self.family)

    def solve_time(self) -> np.ndarray:
        """Seconds per step (0 for the last state, which nothing was solved for)."""
        return np.array([s["solver"]["time_s"] if "solver" in s else 0.0 for s in self.states])

    def index_at(self, t: float) -> int:
        """The last step at or before ``t``."""
        return int(np.clip(np.searchsorted(self.t, t + 1e-9, side="right") - 1, 0, self.steps - 1))


def load_run(path: str | Path) -> Run:
    """The run logged in ``path`` (raises :class:`LogError` for anything else)."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            log = read_log(f)
            schemas = log.schema_names()
            state_schema = schemas.get("/hmt/state")
            owner = next((f for f in families() if f.channels()["/hmt/state"].model_config.get("title") == state_schema), None)
            if owner is None:
                raise LogError(f"{path}: not an hmt run log (no /hmt/state channel)")
            family, models = owner.name, owner.channels()
            metadata = log.metadata
            states, previews, ended = [], {}, {"status": "optimal"}
            state_model = models["/hmt/state"]
            for channel, message in log.messages(["/hmt/state", "/hmt/preview", "/hmt/run"]):
                if channel.topic == "/hmt/state":
                    states.append(state_model.model_validate_json(message.data).model_dump(exclude_none=True))
                elif channel.topic == "/hmt/preview":
                    previews[round(message.log_time)] = message.data  # one per step, at the step's time
                else:
                    ended = json.loads(message.data)
    except FileNotFoundError:
        raise LogError(f"{path}: no such file") from None
    except LogError:
        raise
    except UnreadableLog as exc:
        raise LogError(f"{path}: cannot read the log: {exc}") from None
    except Exception as exc:  # a truncated or foreign file
        raise LogError(f"{path}: cannot read the log ({exc})") from None
    if not states:
        raise LogError(f"{path}: the log has no control steps")
    return Run(metadata.get("hmt", {}).get("scenario", path.stem), family, np.array([s["t"] for s in states]), states,
               [previews.get(round(s["t"] * 1e9)) for s in states], ended["status"], metadata,
               ended.get("outcome", "completed"), ended.get("t") if "outcome" in ended else None)
