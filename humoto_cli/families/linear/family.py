"""The linear family's entry in the registry (heavy imports inside the methods)."""

from __future__ import annotations

from ..base import Family


class LinearFamily(Family):
    name = "linear"
    model_types = ("linear",)
    needs_robot = False

    # -- specs -------------------------------------------------------------------------------
    def spec_models(self) -> dict[str, type]:
        from .spec import LinearMpcSpec, LinearScenarioSpec

        return {"linear-mpc": LinearMpcSpec, "linear-scenario": LinearScenarioSpec}

    def schema_stem(self, kind: str, data: dict) -> str | None:
        """A controller by its ``model.type``; a scenario by its ``duration`` and mapping of
        initial states by name (no other family's scenario has both)."""
        if kind == "mpc":
            model = data.get("model")
            return "linear-mpc" if isinstance(model, dict) and model.get("type") == "linear" else None
        if kind == "scenario" and "duration" in data and "motion" not in data and "com" not in (data.get("initial_state") or {}):
            return "linear-scenario"
        return None

    def compile(self, docs):
        from .compile import compile_scenario

        return compile_scenario(self, docs)

    # -- log ---------------------------------------------------------------------------------
    def channels(self) -> dict[str, type]:
        from .messages import CHANNELS

        return CHANNELS

    def state_message(self, record) -> dict:
        from .messages import state_message

        return state_message(record)

    def preview_message(self, record) -> dict | None:
        from .messages import preview_message

        return preview_message(record)

    def final_line(self, final: dict) -> str:
        from .messages import final_line

        return final_line(final)

    def foxglove_scene(self, state: dict, preview: dict | None, metadata: dict[str, str]):
        from .scene import foxglove_scene

        return foxglove_scene(state, preview)

    # -- seeing the runs ---------------------------------------------------------------------
    def viewer_scene(self, server, run, index: int):
        from .scene import LinearRunScene

        return LinearRunScene(server, run, index)

    def plane(self, run):
        from .scene import plane

        return plane(run)

    def status_text(self, state: dict) -> str:
        from .plots import status_text

        return status_text(state)

    def timeseries(self, run):
        from .plots import timeseries

        return timeseries(run)

    def plot(self, axes, runs: list, colors: tuple[str, ...]) -> None:
        from .plots import plot

        plot(axes, runs, colors)


FAMILY = LinearFamily()
