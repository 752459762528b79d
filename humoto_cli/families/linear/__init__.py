"""The linear family: a linear system and its MPC written in YAML alone (``model: {type:
linear}``): the spec in :mod:`.spec`, the system and its zero-order hold in :mod:`.system`,
the MPC and the closed loop in :mod:`.model`, the checks in :mod:`.compile`, the log in
:mod:`.messages`, the scenes in :mod:`.scene`, the time series and ``hmt plot`` in
:mod:`.plot`."""

from __future__ import annotations

from ..base import Family


class LinearFamily(Family):
    name = "linear"
    model_types = ("linear",)
    needs_robot = False

    def spec_models(self) -> dict[str, type]:
        from .spec import LinearMpcSpec, LinearScenarioSpec

        return {"linear-mpc": LinearMpcSpec, "linear-scenario": LinearScenarioSpec}

    def schema_stem(self, kind: str, data: dict) -> str | None:
        """A controller by its ``model.type``; a scenario by its ``duration`` without a
        ``motion`` (Pepper's) or CoM velocity references (walking's)."""
        if kind == "mpc":
            model = data.get("model")
            return "linear-mpc" if isinstance(model, dict) and model.get("type") == "linear" else None
        refs = data.get("references")
        walking = isinstance(refs, dict) and "com_velocity" in refs
        return "linear-scenario" if kind == "scenario" and "duration" in data and "motion" not in data and not walking else None

    def final_line(self, final: dict) -> str:
        return self.module("messages").final_line(final)

    def foxglove_scene(self, state: dict, preview: dict | None, metadata: dict[str, str]):
        return self.module("scene").foxglove_scene(state, preview)

    def foxglove_encoder(self, metadata: dict[str, str]):
        return self.module("foxglove").scene_encoder()

    def viewer_scene(self, server, run, index: int):
        return self.module("scene").LinearRunScene(server, run, index)

    def plane(self, run):
        return self.module("scene").plane(run)

    def status_text(self, state: dict) -> str:
        return self.module("plot").status_text(state)

    def timeseries(self, run):
        return self.module("plot").timeseries(run)


FAMILY = LinearFamily()
