"""The Foxglove templates (humoto_cli.draw.foxglove): one ``struct`` pack per message, the
step's timestamp field in each entity's place, against the messages the protobuf classes
build from the same numbers (the independent truth), for timestamps of every length, values
whose fields protobuf writes in another order than they were handed out, and walking's
scene at two CoM heights (its CoM line's height is in the template)."""

import copy
import math

import pytest
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

from humoto_cli.draw import foxglove as fg
from humoto_cli.families import load_scenario
from humoto_cli.families.walking.foxglove import WalkingSceneEncoder, walking_scene
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import Collect, run

TIMES = [0.0, 1e-9, 0.005, 0.3, 1.0, 7.4, 127.9, 128.0, 2.0**31, 1e6 + 0.5, -0.5, -2.0]


def _same(data: bytes, expected) -> bool:
    decoded = type(expected).FromString(data)
    return decoded == expected and decoded.SerializeToString() == expected.SerializeToString()


@pytest.mark.parametrize("t", TIMES)
def test_a_scene_of_any_timestamp_decodes_to_the_message_of_its_values(t):
    s = fg.Slots()
    entities = [fg.template_entity("a", lines=[fg.line([s.many(3), s.many(3), (s(), s(), 0.25)], fg.PLAN)]),
                fg.template_entity("b", spheres=[SpherePrimitive(pose=fg.pose(s(), s(), s()), size=Vector3(x=0.1, y=0.1, z=0.1),
                                                                 color=fg.color(fg.COM))]),
                fg.template_entity("c", lines=[fg.line([(s(), s(), 0.5)], fg.COP, loop=True)])]
    template = fg.SceneTemplate(entities, s)
    values = [0.0, -0.0, 1.5, 1e-300, -2.5, 3.0, math.pi, -7.0, 0.125, 5e-324, -1e300, 2.0, 9.5]
    expected = SceneUpdate(entities=[
        fg.entity(t, "a", lines=[fg.line([values[0:3], values[3:6], (*values[6:8], 0.25)], fg.PLAN)]),
        fg.entity(t, "b", spheres=[SpherePrimitive(pose=fg.pose(*values[8:11]), size=Vector3(x=0.1, y=0.1, z=0.1), color=fg.color(fg.COM))]),
        fg.entity(t, "c", lines=[fg.line([(*values[11:], 0.5)], fg.COP, loop=True)])])
    assert _same(template.encode(t, values), expected)


@pytest.mark.parametrize("t", TIMES[:6])
def test_values_handed_out_out_of_field_order_land_in_their_fields(t):
    """The orientation's slots handed out before the position's: protobuf writes the
    position first, the template reorders the values."""
    s = fg.Slots()
    qz, qw = s(), s()
    x, y, z = s.many(3)
    template = fg.TransformTemplate(FrameTransform(parent_frame_id="world", child_frame_id="c", translation=Vector3(x=x, y=y, z=z),
                                                   rotation=Quaternion(x=0.0, y=0.0, z=qz, w=qw)), s)
    values = [0.6, 0.8, 1.0, -2.0, 0.0]
    expected = FrameTransform(timestamp=fg.stamp(t), parent_frame_id="world", child_frame_id="c",
                              translation=Vector3(x=1.0, y=-2.0, z=0.0), rotation=Quaternion(x=0.0, y=0.0, z=0.6, w=0.8))
    assert _same(template.encode(t, values), expected)
    s2 = fg.Slots()
    b, a = s2(), s2()
    scene = fg.SceneTemplate([fg.template_entity("p", spheres=[SpherePrimitive(pose=Pose(position=Vector3(x=a, y=1.0, z=2.0),
                                                                                            orientation=Quaternion(w=b)))])], s2)
    assert _same(scene.encode(t, [0.5, 3.0]), SceneUpdate(entities=[fg.entity(t, "p", spheres=[
        SpherePrimitive(pose=Pose(position=Vector3(x=3.0, y=1.0, z=2.0), orientation=Quaternion(w=0.5)))])]))


def test_a_template_refuses_the_wrong_number_of_values():
    s = fg.Slots()
    template = fg.SceneTemplate([fg.template_entity("a", lines=[fg.line([s.many(3)], fg.PLAN)])], s)
    for values in ([1.0, 2.0], [1.0, 2.0, 3.0, 4.0]):
        with pytest.raises(ValueError):
            template.encode(0.5, values)


def test_walking_s_scene_at_two_com_heights_is_the_scene_the_classes_build():
    scenario = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml")
    keep = Collect()
    run(scenario, [keep], max_steps=12)
    fam, foot = scenario.family, (0.2, 0.1)
    encoder = WalkingSceneEncoder(foot)
    for r in keep.records[::3]:
        state, preview = fam.state_message(r), fam.preview_message(r)
        for height in (state["com"]["position"][2], 0.5):
            s = copy.deepcopy(state)
            s["com"]["position"][2] = height
            tf, scene = walking_scene(s, preview, foot)
            data_tf, data_scene = encoder.encode(s, preview)
            assert _same(data_tf, tf) and _same(data_scene, scene)
