"""The Pepper family: the two-point-mass MPC of a wheeled humanoid in its five control
parametrisations (manual Part III), controllers with ``model.type: two_point_mass``."""

from __future__ import annotations

import numpy as np

from ..base import Family


class Pepper(Family):
    name = "pepper"
    model_types = ("two_point_mass",)

    analysis_scenario = "pepper/circle_fast"

    @property
    def variants(self) -> tuple[str, tuple[str, ...], str]:
        from .two_point_mass import VERSIONS

        return "controller.model.version", VERSIONS, "v1_sparse"

    def spec_models(self) -> dict[str, type]:
        from .spec import PepperMpcSpec, PepperScenarioSpec, WheeledRobotSpec

        return {"pepper-robot": WheeledRobotSpec, "pepper-mpc": PepperMpcSpec, "pepper-scenario": PepperScenarioSpec}

    def schema_stem(self, kind: str, data: dict) -> str | None:
        """Pepper's robot has a ``base``, its controller a ``two_point_mass`` model, its
        scenario a ``motion``."""
        model = data.get("model")
        mine = ("base" in data if kind == "robot" else
                isinstance(model, dict) and model.get("type") == "two_point_mass" if kind == "mpc" else
                "motion" in data if kind == "scenario" else False)
        return f"pepper-{kind}" if mine else None

    def final_line(self, final: dict) -> str:
        b = final["base"]
        return f"final base [{b['position'][0]:.6f}, {b['position'][1]:.6f}] m, yaw {b['yaw']:.6f} rad"

    def foxglove_scene(self, state: dict, preview: dict | None, metadata: dict[str, str]):
        from .foxglove import pepper_scene

        return pepper_scene(state, preview, float(metadata["cop_half_side"]))

    def foxglove_encoder(self, metadata: dict[str, str]):
        from .foxglove import scene_encoder

        return scene_encoder(float(metadata["cop_half_side"]))

    def trajectory(self, record) -> np.ndarray:
        """Base and body positions [x, y, x, y] (m)."""
        return np.concatenate([record.state.base[:, 0], record.state.body[:, 0]])

    def viewer_scene(self, server, run, index: int):
        from .viewer import PepperScene

        return PepperScene(server, run, index)

    def status_text(self, state: dict) -> str:
        return f"yaw {state['base']['yaw']:.3f} rad"

    def timeseries(self, run) -> dict[str, dict[str, np.ndarray]]:
        from .viewer import base, cop

        b, z = base(run), cop(run)
        return {f"base and CoP {name} (m)": {f"base {name}": b[:, a], f"CoP {name}": z[:, a]} for a, name in ((0, "x"), (1, "y"))}


FAMILY = Pepper()
