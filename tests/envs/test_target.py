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


# --- the maneuvering target: legs and a change of speed, in closed form -----------------------

from sesac.envs.target import Leg, ManeuveringTarget, SpeedChange  # noqa: E402


def test_a_straight_leg_goes_on_past_its_length():
    t = ManeuveringTarget((100.0, 200.0, 50.0), heading_deg=90.0, speed_mps=100.0, legs=(Leg(1000.0),))
    assert t.position(5.0) == pytest.approx((600.0, 200.0, 50.0))
    assert t.position(20.0) == pytest.approx((2100.0, 200.0, 50.0))  # the last leg has no end
    assert t.velocity(20.0) == pytest.approx((100.0, 0.0, 0.0), abs=1e-9)
    assert t.course_rad(7.0) == pytest.approx(math.pi / 2)


def test_two_quarter_circles_make_an_s():
    # North from the origin: a right quarter of 1 km ends at (1, 1) km heading east, a left one
    # after it at (2, 2) km heading north again.
    quarter = math.pi / 2 * 1000.0
    t = ManeuveringTarget((0.0, 0.0, 0.0), 0.0, 100.0, (Leg(quarter, 1000.0, "right"), Leg(quarter, 1000.0, "left")))
    T = quarter / 100.0
    assert t.leg_starts_m == pytest.approx((0.0, quarter))
    assert t.position(T) == pytest.approx((1000.0, 1000.0, 0.0))
    assert t.course_rad(T) == pytest.approx(math.pi / 2)
    assert t.position(T / 2) == pytest.approx((1000.0 * (1 - math.cos(math.pi / 4)), 1000.0 * math.sin(math.pi / 4), 0.0))
    assert t.position(2 * T) == pytest.approx((2000.0, 2000.0, 0.0))
    assert t.course_rad(2 * T) == pytest.approx(0.0, abs=1e-12)
    assert t.velocity(2 * T) == pytest.approx((0.0, 100.0, 0.0), abs=1e-9)


def test_speed_change_distances_by_hand():
    # 100 m/s, +20 m/s ramped over 4 s from t = 10 s: 1000 m by 10 s, then 1000 + 200 + 20 * 2^2 / 8
    # = 1210 m at 12 s (110 m/s), 1000 + 4 * 110 = 1440 m at the ramp's end, 1440 + 6 * 120 at 20 s.
    ramp = ManeuveringTarget((0.0, 0.0, 0.0), 0.0, 100.0, (Leg(10.0),), SpeedChange(20.0, at_s=10.0, ramp_s=4.0))
    for t_s, s_m, v in ((5.0, 500.0, 100.0), (10.0, 1000.0, 100.0), (12.0, 1210.0, 110.0), (14.0, 1440.0, 120.0),
                        (20.0, 2160.0, 120.0)):
        assert ramp.distance_m(t_s) == pytest.approx(s_m)
        assert ramp.speed(t_s) == pytest.approx(v)
        assert ramp.time_at(s_m) == pytest.approx(t_s)
        assert ramp.position(t_s) == pytest.approx((0.0, s_m, 0.0))  # north along one straight leg
        assert ramp.velocity(t_s) == pytest.approx((0.0, v, 0.0), abs=1e-9)
    # A step down of 30 m/s at 10 s: 1000 + 10 * 70 m at 20 s.
    step = ManeuveringTarget((0.0, 0.0, 0.0), 0.0, 100.0, (Leg(10.0),), SpeedChange(-30.0, at_s=10.0))
    assert step.speed(9.999) == 100.0 and step.speed(10.0) == 70.0
    assert step.distance_m(20.0) == pytest.approx(1700.0)
    assert step.time_at(1700.0) == pytest.approx(20.0)
    # On an arc the point depends on the distance only: after 1210 m on a 1 km circle the course is 1.21 rad.
    arc = ManeuveringTarget((0.0, 0.0, 0.0), 0.0, 100.0, (Leg(1e9, 1000.0, "right"),), SpeedChange(20.0, 10.0, 4.0))
    assert arc.course_rad(12.0) == pytest.approx(1.21)
    assert arc.position(12.0) == pytest.approx((1000.0 * (1 - math.cos(1.21)), 1000.0 * math.sin(1.21), 0.0))


@pytest.mark.parametrize("turn", ["left", "right"])
def test_one_arc_at_constant_speed_is_the_circling_target_to_the_bit(turn):
    circle = CirclingTarget((120.0, 4800.0, 152.4), heading_deg=23.0, speed_mps=128.6, radius_m=2900.0, turn=turn)
    maneuvering = ManeuveringTarget((120.0, 4800.0, 152.4), 23.0, 128.6, (Leg(2 * math.pi * 2900.0, 2900.0, turn),))
    for t_s in [i * 0.2 for i in range(0, 2000, 7)]:  # past the leg's length, a lap is 142 s
        assert maneuvering.position(t_s) == circle.position(t_s)
        assert maneuvering.velocity(t_s) == circle.velocity(t_s)
        assert maneuvering.course_rad(t_s) == circle.course_rad(t_s)


def test_bad_maneuvering_settings():
    with pytest.raises(ValueError, match="length"):
        Leg(0.0)
    with pytest.raises(ValueError, match="radius"):
        Leg(10.0, 0.0)
    with pytest.raises(ValueError, match="turn"):
        Leg(10.0, 100.0, "up")
    with pytest.raises(ValueError, match="at least one leg"):
        ManeuveringTarget((0, 0, 0), 0.0, 100.0, ())
    with pytest.raises(ValueError, match="below 0"):
        ManeuveringTarget((0, 0, 0), 0.0, 100.0, (Leg(10.0),), SpeedChange(-101.0, 10.0))
    with pytest.raises(ValueError, match="ramp_s"):
        SpeedChange(1.0, 10.0, -1.0)
