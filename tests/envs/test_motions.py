"""The target's named motions, the ``maneuvers`` starts and what they leave unchanged."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sesac.envs
from sesac.envs import ChaseStart, start_ranges
from sesac.envs.motions import MOTIONS, MotionRanges, motion_generator, target_of
from sesac.envs.target import CirclingTarget, ManeuveringTarget
from sesac.sim.simulation import KT_TO_MPS
from sesac.suites import suite_episodes

SPEED_KTS = 250.0
V0 = SPEED_KTS * KT_TO_MPS
MOTION_FIELDS = ("target_motion", "target_leg_s", "target_leg_turn_deg", "target_speed_change_kts",
                 "target_speed_change_at_s", "target_speed_change_ramp_s")


def _target(**fields) -> CirclingTarget | ManeuveringTarget:
    """North from the origin, on 1 km circles at 250 kt."""
    start = ChaseStart(target_speed_kts=SPEED_KTS, target_radius_km=1.0, **fields)
    return target_of(start, (0.0, 0.0, 0.0), heading_deg=0.0, horizon_s=600.0)


def _at(target, distance_m: float) -> tuple[float, float, float]:
    """(east, north, course) when the target has flown ``distance_m``."""
    t_s = target.time_at(distance_m)
    return (*target.position(t_s)[:2], target.course_rad(t_s))


def test_a_reversal_turns_half_a_circle_each_way():
    # Half a 1 km circle to the right ends 2 km east heading south; the left turn after it passes
    # (3, -1) km heading east and closes its own half circle 4 km east heading north.
    half_s = math.pi * 1000.0 / V0
    t = _target(target_motion="reversal", target_turn="right", target_leg_s=half_s)
    assert _at(t, math.pi * 500.0) == pytest.approx((1000.0, 1000.0, math.pi / 2))
    assert _at(t, math.pi * 1000.0) == pytest.approx((2000.0, 0.0, math.pi))
    assert _at(t, math.pi * 1500.0) == pytest.approx((3000.0, -1000.0, math.pi / 2))
    assert _at(t, math.pi * 2000.0) == pytest.approx((4000.0, 0.0, 0.0), abs=1e-6)
    assert t.position(2 * half_s)[:2] == pytest.approx((4000.0, 0.0), abs=1e-6)


def test_s_turns_keep_the_initial_course_on_average():
    # 180 deg S-turns starting left: a quarter to (-1, 1) km heading west, then half circles right
    # and left, crossing x = -1 km at 3 and 5 km north, heading east, then west.
    t = _target(target_motion="s-turns", target_turn="left", target_leg_turn_deg=180.0)
    quarter, half = math.pi * 500.0, math.pi * 1000.0
    assert _at(t, quarter) == pytest.approx((-1000.0, 1000.0, -math.pi / 2))
    assert _at(t, quarter + half) == pytest.approx((-1000.0, 3000.0, math.pi / 2))  # -90 + 180: east
    assert _at(t, quarter + 2 * half) == pytest.approx((-1000.0, 5000.0, -math.pi / 2))
    assert len(t.legs) * half >= V0 * 600.0  # laid out for the horizon


def test_straight_legs_and_quarter_turns_fly_a_rounded_square_back_to_the_start():
    leg_s = 1000.0 / V0  # 1 km legs
    t = _target(target_motion="legs", target_turn="right", target_leg_s=leg_s, target_leg_turn_deg=90.0)
    assert isinstance(t, ManeuveringTarget) and t.legs[0].radius_m is None and t.legs[1].radius_m == 1000.0
    side = 1000.0 + math.pi / 2 * 1000.0
    corners = [(0.0, 1000.0, 0.0), (1000.0, 2000.0, math.pi / 2), (2000.0, 2000.0, math.pi / 2),
               (3000.0, 1000.0, math.pi), (3000.0, 0.0, math.pi), (2000.0, -1000.0, 1.5 * math.pi)]
    for i, expected in enumerate(corners):
        assert _at(t, [1000.0, side][i % 2] + side * (i // 2)) == pytest.approx(expected, abs=1e-6)
    assert _at(t, 4 * side) == pytest.approx((0.0, 0.0, 2 * math.pi), abs=1e-6)


def test_the_circle_motion_is_todays_circling_target():
    start = ChaseStart(target_speed_kts=240.0, target_radius_km=2.7, target_turn="right")
    t = target_of(start, (10.0, 5000.0, 152.4), 12.0, horizon_s=180.0)
    assert t == CirclingTarget((10.0, 5000.0, 152.4), 12.0, 240.0 * KT_TO_MPS, 2700.0, "right")
    # With a speed change it is a maneuvering target on the same circle.
    changed = target_of(dataclasses.replace(start, target_speed_change_kts=-30.0), (10.0, 5000.0, 152.4), 12.0, 180.0)
    assert isinstance(changed, ManeuveringTarget) and changed.legs[0].radius_m == 2700.0
    assert changed.position(59.0) == pytest.approx(t.position(59.0))
    assert math.hypot(*changed.velocity(61.0)) == pytest.approx(210.0 * KT_TO_MPS)


@pytest.mark.parametrize("ramp_s", [0.0, 25.0])
@pytest.mark.parametrize("motion", MOTIONS)
def test_position_and_heading_are_continuous_at_every_leg_boundary(motion, ramp_s):
    t = _target(target_motion=motion, target_turn="right", target_leg_s=20.0, target_leg_turn_deg=135.0,
                target_speed_change_kts=40.0, target_speed_change_at_s=30.0, target_speed_change_ramp_s=ramp_s)
    boundaries = t.leg_starts_m[1:] if isinstance(t, ManeuveringTarget) else ()
    assert len(boundaries) >= {"circle": 0, "reversal": 1}.get(motion, 3)
    eps = 1e-6
    for s_m in boundaries:
        t_s = t.time_at(s_m)
        assert t.distance_m(t_s) == pytest.approx(s_m, rel=1e-12)
        before, after = np.array(t.position(t_s - eps)), np.array(t.position(t_s + eps))
        assert np.linalg.norm(after - before) == pytest.approx(2 * eps * t.speed(t_s), rel=1e-3, abs=1e-9)
        turn = math.remainder(t.course_rad(t_s + eps) - t.course_rad(t_s - eps), 2 * math.pi)
        assert abs(turn) <= 2 * eps * t.speed(t_s) / 1000.0 + 1e-12  # at most the 1 km arc's turn over 2 eps
        assert np.array(t.velocity(t_s + eps)) == pytest.approx(np.array(t.velocity(t_s - eps)), abs=1e-3)


def test_the_maneuvers_distribution_draws_every_motion_and_sets_only_the_fields_it_reads():
    ranges = MotionRanges()
    nominal = ChaseStart()
    rng = np.random.default_rng(3)
    draws = [ranges.sample(nominal, rng) for _ in range(400)]
    assert {s.target_motion for s in draws} == set(MOTIONS)
    changed = [s for s in draws if s.target_speed_change_kts != 0.0]
    assert 150 < len(changed) < 250  # half of them
    assert {s.target_speed_change_ramp_s for s in changed} == {0.0, 10.0}
    for s in draws:
        uses_leg = s.target_motion in ("legs", "reversal")
        uses_turn = s.target_motion in ("s-turns", "legs")
        assert (20.0 <= s.target_leg_s <= 60.0) if uses_leg else s.target_leg_s == nominal.target_leg_s
        assert (90.0 <= s.target_leg_turn_deg <= 180.0) if uses_turn else s.target_leg_turn_deg == nominal.target_leg_turn_deg
        assert -40.0 <= s.target_speed_change_kts <= 40.0 and 0.0 <= s.target_speed_change_at_s <= 90.0
    # Every draw takes the same numbers whatever its motion: the stream after 400 draws is fixed.
    again = np.random.default_rng(3)
    for _ in range(400):
        again.integers(4), again.uniform(), again.uniform(), again.random(), again.uniform(), again.uniform(), again.integers(2)
    assert rng.bit_generator.state == again.bit_generator.state


# Written down from main (dff1971) before the motions existed: the randomized starts these seeds gave.
RANDOMIZED_RNG7 = dict(altitude_ft=26250.95466604667, true_airspeed_kts=331.77710407756604,
                       heading_offset_deg=11.027427609807742, target_distance_km=4.450414379981184,
                       target_speed_kts=242.00665139644903, target_radius_km=3.373553445396262, target_turn="right",
                       target_course_offset_deg=19.273705102965977)
RANDOMIZED_ENV_SEED5 = [
    dict(altitude_ft=28079.407897364938, true_airspeed_kts=301.22604488337134, heading_offset_deg=-8.567944796474336,
         target_distance_km=4.107861404763312, target_speed_kts=245.33475523142073, target_radius_km=2.9084732054199987,
         target_turn="right", target_course_offset_deg=-27.28348836585329),
    dict(altitude_ft=29991.761150650716, true_airspeed_kts=312.189528927039, heading_offset_deg=-10.619591933207042,
         target_distance_km=4.8698951044502845, target_speed_kts=268.9674477303702, target_radius_km=3.3976776081085487,
         target_turn="left", target_course_offset_deg=20.653862256524455),
]
RANDOMIZED_SUITE = [
    (182022467, dict(altitude_ft=25682.569875518195, true_airspeed_kts=263.5560301526809,
                     heading_offset_deg=-2.0810962485992803, target_distance_km=5.98808820635075,
                     target_speed_kts=255.39819558857465, target_radius_km=3.2565714429787147, target_turn="right",
                     target_course_offset_deg=18.718213006385795)),
    (1658189368, dict(altitude_ft=29607.4584780768, true_airspeed_kts=312.82597759749,
                      heading_offset_deg=13.894593721206974, target_distance_km=5.217660090868401,
                      target_speed_kts=233.49114412605388, target_radius_km=3.2383754419893416, target_turn="left",
                      target_course_offset_deg=26.620934026630948)),
]


def _without_motion(start: ChaseStart) -> ChaseStart:
    return dataclasses.replace(start, **{name: getattr(ChaseStart(), name) for name in MOTION_FIELDS})


def test_the_maneuvers_starts_draw_the_randomized_starts_unchanged():
    nominal = sesac.envs.default_config("mtcm").nominal_start
    start = start_ranges("mtcm", "maneuvers").sample(nominal, np.random.default_rng(7), np.random.default_rng(0))
    assert _without_motion(start) == ChaseStart(**RANDOMIZED_RNG7)
    assert start_ranges("mtcm", "randomized").sample(nominal, np.random.default_rng(7)) == ChaseStart(**RANDOMIZED_RNG7)
    with pytest.raises(TypeError, match="motion_rng"):
        start_ranges("mtcm", "maneuvers").sample(nominal, np.random.default_rng(7))
    with pytest.raises(ValueError, match="MTCM only"):
        start_ranges("pam", "maneuvers")
    with pytest.raises(ValueError, match="MTCM only"):
        sesac.envs.default_config("pam", starts=dataclasses.replace(start_ranges("pam", "randomized"),
                                                                    target_motions=MotionRanges()))


def test_the_env_draws_the_motion_apart_from_the_start():
    for starts in ("randomized", "maneuvers"):
        env = sesac.envs.make("mtcm", starts=starts)
        flown = []
        for i, expected in enumerate(RANDOMIZED_ENV_SEED5):
            env.reset(seed=5 if i == 0 else None)
            flown.append(env.unwrapped.start)
            assert _without_motion(env.unwrapped.start) == ChaseStart(**expected), starts
        motions = [s.target_motion for s in flown]
        assert motions == (["circle"] * 2 if starts == "randomized" else ["legs", "s-turns"])
        env.close()
    # The motion's generator follows the reset seed.
    a, b = motion_generator(5), motion_generator(5)
    assert a.random() == b.random() and motion_generator(6).random() != motion_generator(5).random()


def test_the_maneuvers_suite_is_the_randomized_suite_with_a_motion():
    maneuvers, randomized = suite_episodes("mtcm", "maneuvers", 40), suite_episodes("mtcm", "randomized", 40)
    for (seed, fields), m in zip(RANDOMIZED_SUITE, maneuvers):
        assert m.seed == seed and _without_motion(m.start) == ChaseStart(**fields)
    for m, r in zip(maneuvers, randomized):
        assert (m.index, m.seed, _without_motion(m.start)) == (r.index, r.seed, r.start)
    assert {e.start.target_motion for e in maneuvers} == set(MOTIONS)
    assert maneuvers == suite_episodes("mtcm", "maneuvers", 40)
    with pytest.raises(ValueError, match="MTCM only"):
        suite_episodes("pam", "maneuvers", 3)


def test_check_env_on_mtcm_with_maneuvering_targets():
    env = gym.make("sesac/TargetChase-v0", starts="maneuvers")
    check_env(env.unwrapped, skip_render_check=True)
    # A whole start through the reset options flies its motion: the info's target is on its path.
    start = ChaseStart(target_motion="reversal", target_leg_s=10.0, target_speed_change_kts=30.0,
                       target_speed_change_at_s=0.5)
    _, info = env.reset(seed=1, options={"start": start})
    target = env.unwrapped.target
    assert isinstance(target, ManeuveringTarget) and env.unwrapped.start == start
    for _ in range(15):
        _, _, terminated, truncated, info = env.step(np.array([0.0, 0.0, 0.5, 0.0], dtype=np.float32))
        assert not (terminated or truncated)
    assert info["target_enu_m"] == pytest.approx(target.position(3.0))
    assert math.hypot(*target.velocity(3.0)) == pytest.approx(280.0 * KT_TO_MPS)
    env.close()


def test_bad_motion_fields_name_the_field():
    for fields, match in ((dict(target_motion="loop"), "target_motion"), (dict(target_leg_s=0.0), "target_leg_s"),
                          (dict(target_leg_turn_deg=-5.0), "target_leg_turn_deg"),
                          (dict(target_speed_change_kts=-300.0), "below 0"),
                          (dict(target_speed_change_ramp_s=-1.0), "target_speed_change_ramp_s"),
                          (dict(target_speed_change_at_s=math.nan), "target_speed_change_at_s"),
                          (dict(target_motion="legs", target_speed_kts=0.0), "target_speed_kts > 0")):
        with pytest.raises(ValueError, match=match):
            ChaseStart(**fields)
    with pytest.raises(ValueError, match="motions.motions"):
        MotionRanges(motions=("circle", "loop"))
    with pytest.raises(ValueError, match="speed_change_chance"):
        MotionRanges(speed_change_chance=1.5)
    with pytest.raises(ValueError, match="below 0"):  # the range's slow end takes a 230 kt target below 0
        sesac.envs.default_config("mtcm", starts=dataclasses.replace(
            start_ranges("mtcm", "randomized"), target_motions=MotionRanges(speed_change_kts=(-250.0, 0.0))))
