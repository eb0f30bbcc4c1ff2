"""The gate path: its shape, continuity, directions and the checks of its fields."""

from __future__ import annotations

import math

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.cycle import Gate, JointPath, drive_limits
from deltarobot.errors import UnreachableError

CENTER = (0.0, 0.0, -0.52)


def test_gate_spans_height_and_width_and_ends_at_pick_and_place():
    g = Gate(CENTER, height=0.025, width=0.305)
    s = np.linspace(0.0, g.length, 4001)
    p = g.evaluate(s)[0]
    np.testing.assert_allclose(p[0], [-0.1525, 0.0, -0.52], atol=1e-12)
    np.testing.assert_allclose(p[-1], [0.1525, 0.0, -0.52], atol=1e-12)
    assert p[:, 2].max() == pytest.approx(-0.52 + 0.025, abs=1e-12)
    assert p[:, 2].min() >= -0.52 - 1e-12
    np.testing.assert_allclose(p[:, 1], 0.0, atol=1e-15)
    # the blends cut the corners, so the path is shorter than the 355 mm polyline
    assert 0.30 < g.length < 0.355


@pytest.mark.parametrize("blend", [None, 0.01, 0.025])
def test_gate_is_twice_continuously_differentiable(blend):
    g = Gate(CENTER, blend=blend)
    pieces = g._pieces()
    for piece in pieces[1:]:
        a = g.evaluate([piece.s0 - 1e-9])
        b = g.evaluate([piece.s0 + 1e-9])
        for x, y in zip(a, b, strict=True):
            np.testing.assert_allclose(x, y, atol=1e-4)
    s = np.linspace(0.0, g.length, 2001)
    p, ps, pss = g.evaluate(s)
    np.testing.assert_allclose(np.gradient(p, s, axis=0)[1:-1], ps[1:-1], atol=1e-3)
    scale = np.abs(pss).max()
    np.testing.assert_allclose(np.gradient(ps, s, axis=0)[2:-2], pss[2:-2], atol=0.05 * scale)
    # the path coordinate is close to the arc length: |p_s| ≈ 1
    assert np.all(np.abs(np.linalg.norm(ps, axis=1) - 1.0) < 0.25)


def test_heading_and_reverse():
    g = Gate(CENTER, heading=math.pi / 2)
    np.testing.assert_allclose(g.start, [0.0, -0.1525, -0.52], atol=1e-12)
    back = g.reversed()
    np.testing.assert_allclose(back.start, g.end, atol=1e-15)
    np.testing.assert_allclose(back.end, g.start, atol=1e-15)
    s = np.linspace(0.0, g.length, 11)
    np.testing.assert_allclose(back.evaluate(s)[0], g.evaluate(s[::-1])[0], atol=1e-9)
    bounds = g.segment_bounds()
    assert bounds[0] == 0.0 and bounds[-1] == pytest.approx(g.length)
    assert np.all(np.diff(bounds) > 0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"height": 0.0}, "Gate.height must be a finite number > 0"),
        ({"width": -0.1}, "Gate.width"),
        ({"blend": 0.03}, r"Gate.blend must be .*0\.025"),
        ({"center": (0.0, math.nan, -0.5)}, r"Gate.center\[1\]"),
        ({"heading": math.inf}, "Gate.heading"),
    ],
)
def test_bad_gate_fields_are_named(kwargs, match):
    args = {"center": CENTER, **kwargs}
    with pytest.raises(ValueError, match=match):
        Gate(**args)


def test_gate_outside_the_usable_workspace_is_refused():
    robot = dr.presets.thesis()
    lim = drive_limits(dr.drive_preset("maxon-re40-precision"))
    with pytest.raises(UnreachableError, match="the gate from"):
        JointPath(robot, Gate((0.0, 0.0, -2.0)), lim)  # out of reach
    with pytest.raises(UnreachableError, match="condition number"):
        JointPath(robot, Gate(CENTER), lim, condition_max=1.2)  # reachable, conditioned worse
