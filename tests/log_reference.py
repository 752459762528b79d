"""The log as hmt wrote it before issue 13's cheap logging (commit f80651a), kept verbatim
(the functions issue 13 left as they were, ``with_step`` and the linear preview, imported)
for the tests (``test_log_encoding.py``) and ``benchmarks/bench_log.py`` to compare the
present encoders with: the message dicts of every family, ``json.dumps``, the Foxglove
scenes built with the protobuf classes (the families' ``foxglove_scene``, unchanged) and the
``mcap`` library's writer."""

from __future__ import annotations

import json
from pathlib import Path

from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

from humoto_cli import __version__
from humoto_cli.draw import foxglove
from humoto_cli.families.linear.system import split
from humoto_cli.families.linear.messages import preview_message as linear_preview
from humoto_cli.log.messages import RunStatus, channel_schemas, with_step


# -- humoto_cli/log/messages.py --------------------------------------------------------------
def floats(a) -> list[float]:
    return [float(v) for v in a]


_l = floats


# -- humoto_cli/families/walking/messages.py --------------------------------------------------
def walking_state(r) -> dict:
    c, h = r.state.cstate, r.state.com_height
    msg = {
        "t": r.t, "step": r.step,
        "com": {"position": [float(c[0]), float(c[3]), h], "velocity": [float(c[1]), float(c[4]), 0.0],
                "acceleration": [float(c[2]), float(c[5]), 0.0]},
        "cop": _l(r.cop),
        "feet": {side: {"position": _l(f.position), "yaw": float(f.yaw)} for side, f in r.feet().items()},
        "support": {"phase": r.support.phase.value,
                    "frame": {"position": _l(r.support.position), "yaw": float(r.support.yaw)},
                    "cop_lower": _l(r.support.lower), "cop_upper": _l(r.support.upper)},
    }
    if r.wrench is not None:
        msg["wrench"] = {"force": _l(r.wrench[:3]), "torque": _l(r.wrench[3:])}
        pred = r.wrench_prediction()
        if pred is not None:
            msg["wrench"]["predicted"] = {"force": pred[:, :3].tolist(), "torque": pred[:, 3:].tolist()}
    if r.swing is not None:
        side, sw = r.swing
        msg["swing"] = {"foot": side, "position": _l(sw.position), "velocity": _l(sw.velocity),
                        "acceleration": _l(sw.acceleration), "jerk": _l(sw.jerk)}
    return with_step(msg, r)


def walking_preview(r) -> dict:
    plan = r.plan()
    p = r.preview
    return {"t": r.t, "step": r.step, "intervals": [iv.T for iv in p.intervals],
            "phases": [p.interval_state(k).type.value for k in range(len(p.intervals))],
            "cop": plan["cop"].tolist(), "com": plan["com"].tolist(), "footsteps": plan["footsteps"].tolist()}


# -- humoto_cli/families/pepper/messages.py ---------------------------------------------------
def pepper_state(r) -> dict:
    b, d = r.state.base, r.state.body
    return with_step({
        "t": r.t, "step": r.step,
        "base": {"position": _l(b[:, 0]), "velocity": _l(b[:, 1]), "acceleration": _l(b[:, 2]),
                 "yaw": float(r.state.yaw), "angular_velocity": float(r.angular_velocity)},
        "body": {"position": _l(d[:, 0]) + [r.body_height], "velocity": _l(d[:, 1]), "acceleration": _l(d[:, 2])},
        "cop": _l(r.cop),
        "wheels": {"velocity": _l(r.wheels), "saturated": [bool(s) for s in r.wheels_saturated]},
    }, r)


def pepper_preview(r) -> dict:
    plan = r.plan()
    return {"t": r.t, "step": r.step, "T": r.horizon.T, "yaw": _l(r.horizon.thetas),
            "base": plan["base_position"].tolist(), "body": plan["body_position"].tolist(), "cop": plan["cop"].tolist()}


# -- humoto_cli/families/linear/messages.py ---------------------------------------------------
def linear_state(r) -> dict:
    system = r.plant.system
    return with_step({"t": r.t, "step": r.step, "states": split(r.x, system.states), "controls": split(r.u, system.controls),
                        "outputs": split(system.output(r.x, r.u), system.outputs)}, r)



BUILDERS = {"walking": (walking_state, walking_preview), "pepper": (pepper_state, pepper_preview),
            "linear": (linear_state, linear_preview)}


def messages(scenario, record, preview: bool = True) -> list[tuple[str, bytes]]:
    """The (topic, data) of one step's messages as the sink wrote them, in its order (the
    state after the last step: ``preview=False``)."""
    state_message, preview_message = BUILDERS[scenario.family.name]
    p = preview_message(record) if preview and scenario.preview else None
    msg = state_message(record)
    tf, scene = scenario.family.foxglove_scene(msg, p, scenario.metadata)
    out = [("/hmt/state", json.dumps(msg, separators=(",", ":")).encode()), ("/tf", tf.SerializeToString()),
           ("/scene", scene.SerializeToString())]
    if p is not None:
        out.append(("/hmt/preview", json.dumps(p, separators=(",", ":")).encode()))
    return out


class ReferenceLog:
    """The original ``McapLog`` and ``McapSink`` in one: ``step`` and ``finish`` as a sink."""

    def __init__(self, scenario, path: str | Path) -> None:
        self.scenario = scenario
        channels = channel_schemas({**scenario.family.channels(), "/hmt/run": RunStatus})
        protobuf_channels, version = foxglove.CHANNELS, __version__
        metadata = {"scenario": scenario.name, "family": scenario.family.name, "method": scenario.solver.method,
                    "backend": scenario.solver.backend, **scenario.metadata}
        attachments = {name: file.read_bytes() for name, file in scenario.files.items()}
        self._file = open(path, "wb")
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library=f"hmt {version}")
        self._channels = {}
        for topic, schema in channels.items():
            sid = self._writer.register_schema(schema.get("title", topic), SchemaEncoding.JSONSchema, json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, MessageEncoding.JSON, sid)
        for topic, message_type in protobuf_channels.items():
            sid = register_schema(self._writer, message_type)
            self._channels[topic] = self._writer.register_channel(topic, MessageEncoding.Protobuf, sid)
        self._writer.add_metadata("hmt", {"version": version, **metadata})
        for name, data in attachments.items():
            self._writer.add_attachment(create_time=0, log_time=0, name=name, media_type="application/yaml", data=data)
        self.count, self.t, self.steps = 0, 0.0, 0

    def write(self, topic: str, t: float, data: bytes) -> None:
        ns = int(round(t * 1e9))
        self._writer.add_message(self._channels[topic], log_time=ns, publish_time=ns, sequence=self.count, data=data)
        self.count += 1

    def step(self, record, preview: bool = True) -> None:
        for topic, data in messages(self.scenario, record, preview):
            self.write(topic, record.t, data)
        self.t = record.t
        self.steps += preview

    def finish(self, last, outcome) -> None:
        if last is not None:
            self.step(last, preview=False)
        self.write("/hmt/run", self.t, json.dumps({"t": self.t, "step": self.steps, "status": outcome.status.value,
                                                     "outcome": outcome.outcome, "message": outcome.message}, separators=(",", ":")).encode())
        self._writer.finish()
        self._file.close()
