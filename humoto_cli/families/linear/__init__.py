"""The linear family: a linear system and its MPC written in YAML alone (``model: {type:
linear}``); see :mod:`.spec` for the spec, :mod:`.model` for the MPC and the closed loop."""

from .family import FAMILY

__all__ = ["FAMILY"]
