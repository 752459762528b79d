"""The support rectangle of the scenes (:func:`humoto_cli.draw.geometry.rectangle`): the
corners of ``lower <= local <= upper`` in a frame at ``center``, ``yaw`` (closed form), and
the very doubles the logs carried before it was made from flat arrays (``center + local @ R``
of nested ones: what ``/scene`` held, bit for bit)."""

from __future__ import annotations

import math

import numpy as np

from humoto_cli.draw import foxglove as fg
from humoto_cli.draw.geometry import rectangle


def _cases(n: int):
    rng = np.random.default_rng(21)
    for _ in range(n):
        lower, upper = -rng.uniform(0.0, 0.2, 2), rng.uniform(0.0, 0.2, 2)
        yield list(rng.uniform(-5.0, 5.0, 2)), float(rng.uniform(-4.0, 4.0)), list(lower), list(upper)


def test_the_corners_are_the_frame_s_box():
    for center, yaw, lower, upper in _cases(200):
        c, s = math.cos(yaw), math.sin(yaw)
        local = [(lower[0], lower[1]), (upper[0], lower[1]), (upper[0], upper[1]), (lower[0], upper[1])]
        expected = [(center[0] + c * x - s * y, center[1] + s * x + c * y) for x, y in local]  # R(yaw) local
        assert np.allclose(rectangle(center, yaw, lower, upper), expected, rtol=0.0, atol=1e-14)


def test_the_corners_are_the_doubles_of_before():
    for center, yaw, lower, upper in _cases(2000):
        c, s = math.cos(yaw), math.sin(yaw)
        local = np.array([(lower[0], lower[1]), (upper[0], lower[1]), (upper[0], upper[1]), (lower[0], upper[1])])
        before = np.asarray(center)[:2] + local @ np.array([[c, s], [-s, c]])
        assert rectangle(center, yaw, lower, upper).tobytes() == before.tobytes()
        assert rectangle(np.array(center + [0.3]), yaw, np.array(lower), np.array(upper)).tobytes() == before.tobytes()
        assert fg.rectangle(center, yaw, lower, upper) == [(float(x), float(y), 0.001) for x, y in before]


def _bits(values) -> bytes:
    return np.array(values, dtype=float).tobytes()


def test_the_flat_corners_are_the_scene_s_doubles():
    """:func:`fg.rectangle_xy` (numpy-free at yaw 0) against :func:`fg.rectangle`, bit for bit:
    random frames, yaw 0 with zeros of either sign in the centre and the bounds, unbounded sides."""
    cases = list(_cases(500)) + [(c, 0.0, lo, hi) for c, _, lo, hi in _cases(500)]
    zeros = (0.0, -0.0, 0.25, -0.125)
    cases += [([x, y], 0.0, [l0, -0.05], [u0, 0.0]) for x in zeros for y in zeros for l0 in zeros for u0 in zeros]
    cases += [([0.5, 0.0], 0.0, [-math.inf, -0.1], [0.1, 0.1]), ([0.0, 0.0], 0.0, [-0.1, -0.1], [math.inf, math.nan])]
    for center, yaw, lower, upper in cases:
        with np.errstate(invalid="ignore"):  # (inf * 0 in the product: NaN, as the scene has it)
            expected = [c for x, y, _ in fg.rectangle(center, yaw, lower, upper) for c in (x, y)]
        assert _bits(fg.rectangle_xy(center, yaw, lower, upper)) == _bits(expected), (center, yaw, lower, upper)
