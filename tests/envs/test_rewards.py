"""Reward terms and the success and failure tests as pure functions, on hand-computed values."""

import math

import pytest

from sesac.envs.criteria import MtcmCriterion, PamCriterion
from sesac.envs.rewards import distance_reward, failure_reason, in_chase_cone, los_reward, pam_success

DEG = math.pi / 180.0


def test_distance_reward():
    assert distance_reward(10.8, 10.5) == pytest.approx(0.3)
    assert distance_reward(2.0, 2.25) == pytest.approx(-0.25)


def test_los_reward_on_target_and_off():
    assert los_reward(0.1, 0.1, 1.0, 1.0) == pytest.approx(0.6)
    # 3° off in pitch (one sigma): 0.3 e^-0.5 + 0.3.
    assert los_reward(3 * DEG, 0.0, 0.0, 0.0) == pytest.approx(0.3 * math.exp(-0.5) + 0.3)
    # Heading difference across ±180°: 179° vs -179° is 2°, not 358°.
    assert los_reward(0.0, 0.0, 179 * DEG, -179 * DEG) == pytest.approx(0.3 + 0.3 * math.exp(-0.5 * (2 / 3) ** 2))


def test_failure_reason():
    assert failure_reason(0.09, 0.0, 0.1) == "ground"
    assert failure_reason(0.5, 91 * DEG, 0.1) == "overshoot"
    assert failure_reason(0.5, 89 * DEG, 0.1) == ""


def test_pam_success_uses_radius():
    assert pam_success(0.099, PamCriterion(0.1))
    assert not pam_success(0.1, PamCriterion(0.1))
    assert pam_success(1.9, PamCriterion(2.0))


def test_chase_cone_needs_all_three():
    c = MtcmCriterion(2.4, 12.0)
    assert in_chase_cone(2.3, 11 * DEG, 11 * DEG, c)
    assert not in_chase_cone(2.5, 11 * DEG, 11 * DEG, c)
    assert not in_chase_cone(2.3, 13 * DEG, 11 * DEG, c)
    assert not in_chase_cone(2.3, 11 * DEG, 13 * DEG, c)
    assert in_chase_cone(3.4, 44 * DEG, 44 * DEG, MtcmCriterion(3.5, 45.0))


@pytest.mark.parametrize("bad", [0.0, -0.1, float("nan")])
def test_bad_radius(bad):
    with pytest.raises(ValueError, match="radius_km"):
        PamCriterion(bad)


def test_bad_mtcm_criterion():
    with pytest.raises(ValueError, match="distance_km"):
        MtcmCriterion(distance_km=0.0)
    with pytest.raises(ValueError, match="angle_deg"):
        MtcmCriterion(angle_deg=0.0)
    with pytest.raises(ValueError, match="hold_steps"):
        MtcmCriterion(hold_steps=0)
