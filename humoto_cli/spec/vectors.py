"""The finite numbers and fixed-size vectors of the MPC specs (SI units): shared by the
controller and scenario specs (:mod:`.mpc`) and the disturbances (:mod:`.disturbances`)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

Finite = Annotated[float, Field(allow_inf_nan=False)]
Vec2 = Annotated[list[Finite], Field(min_length=2, max_length=2)]
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
