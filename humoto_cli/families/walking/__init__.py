"""The walking family: WPG v.04 (the CoP controls a point mass, variable footsteps; manual
Part II ch. 2) and WPG v.03 (the CoM jerk with an external wrench; ch. 3), controllers with
``model.type: point_mass``."""

from __future__ import annotations

import numpy as np

from ..base import Family


class Walking(Family):
    name = "walking"
    model_types = ("point_mass",)
    schema_prefix = ""  # the first family: its kinds are robot, mpc, scenario, its channels hmt-state ...

    def spec_models(self) -> dict[str, type]:
        from .spec import MpcSpec, RobotSpec, ScenarioSpec

        return {"robot": RobotSpec, "mpc": MpcSpec, "scenario": ScenarioSpec}

    def schema_stem(self, kind: str, data: dict) -> str | None:
        """A robot with feet, a controller of the point-mass model, a scenario with CoM
        velocity references (walking's kinds have the plain stems)."""
        model = data.get("model")
        mine = ("feet" in data if kind == "robot" else
                isinstance(model, dict) and model.get("type") == "point_mass" if kind == "mpc" else
                isinstance(data.get("references"), dict) and "com_velocity" in data["references"] if kind == "scenario"
                else False)
        return kind if mine else None

    def final_line(self, final: dict) -> str:
        c = final["com"]["position"]
        return f"final CoM [{c[0]:.6f}, {c[1]:.6f}, {c[2]:.6f}] m; phase {final['support']['phase']}"

    def foxglove_scene(self, state: dict, preview: dict | None, metadata: dict[str, str]):
        import json

        from .foxglove import walking_scene

        return walking_scene(state, preview, tuple(json.loads(metadata["foot_size"])))

    def foxglove_encoder(self, metadata: dict[str, str]):
        import json

        from .foxglove import scene_encoder

        return scene_encoder(tuple(json.loads(metadata["foot_size"])))

    def trajectory(self, record) -> np.ndarray:
        c = record.state.cstate
        return np.array([c[0], c[3]])

    def viewer_scene(self, server, run, index: int):
        from .viewer import WalkingScene

        return WalkingScene(server, run, index)

    def status_text(self, state: dict) -> str:
        return state["support"]["phase"]

    def timeseries(self, run) -> dict[str, dict[str, np.ndarray]]:
        from .viewer import com, cop

        c, z = com(run), cop(run)
        return {f"com and CoP {name} (m)": {f"com {name}": c[:, a], f"CoP {name}": z[:, a]} for a, name in ((0, "x"), (1, "y"))}


FAMILY = Walking()
