"""The circling target's kinematics."""

import math

import pytest

from sesac.envs.target import CirclingTarget, FixedTarget


def test_fixed_target():
    t = FixedTarget((1.0, 2.0, 3.0))
    assert t.position(100.0) == (1.0, 2.0, 3.0)
    assert t.velocity(5.0) is None


@pytest.mark.parametrize("turn", ["left", "right"])
def test_circle_geometry(turn):
    radius, speed = 3000.0, 128.6
    t = CirclingTarget((0.0, 5000.0, 152.4), heading_deg=0.0, speed_mps=speed, radius_m=radius, turn=turn)
    assert t.position(0.0) == pytest.approx((0.0, 5000.0, 152.4))
    # A quarter lap later it is one radius to the side and one radius ahead, heading west (left) or east (right).
    quarter = (math.pi / 2) * radius / speed
    east, north, up = t.position(quarter)
    sign = -1.0 if turn == "left" else 1.0
    assert east == pytest.approx(sign * radius)
    assert north == pytest.approx(5000.0 + radius)
    assert up == pytest.approx(152.4)
    ve, vn, vu = t.velocity(quarter)
    assert (ve, vn, vu) == pytest.approx((sign * speed, 0.0, 0.0), abs=1e-9)
    # Constant speed, and the velocity is the derivative of the position.
    h = 1e-3
    for time_s in (0.0, 10.0, 37.0):
        p0, p1 = t.position(time_s - h), t.position(time_s + h)
        numeric = [(b - a) / (2 * h) for a, b in zip(p0, p1)]
        assert numeric == pytest.approx(list(t.velocity(time_s)), abs=1e-4)
        assert math.hypot(*t.velocity(time_s)) == pytest.approx(speed)


def test_bad_target_settings():
    with pytest.raises(ValueError, match="turn"):
        CirclingTarget((0, 0, 0), 0.0, 100.0, 3000.0, turn="up")
    with pytest.raises(ValueError, match="radius"):
        CirclingTarget((0, 0, 0), 0.0, 100.0, 0.0)
