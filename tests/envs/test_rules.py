"""Every reward, success and failure rule of both missions, on scripted states (no JSBSim)."""

import math

import numpy as np
import pytest

from sesac.envs import MtcmConfig, MtcmCriterion, PamConfig, PamCriterion, PrecisionApproachEnv, TargetChaseEnv
from tests.stubs import StubSimulation, level_state

TARGET = (0.0, 7800.0, 152.4)  # PAM's default target, ENU metres
ZERO = np.zeros(4, dtype=np.float32)


def pam_env(states, config=None, **stub):
    env = PrecisionApproachEnv(config or PamConfig(), simulation=StubSimulation(states, **stub))
    env.reset(seed=0)
    return env


def test_pam_pass_through_sphere_between_steps_counts():
    # From 100 m short of and 47.6 m above the target to 100 m past and 52.4 m below it. Along the
    # segment s = (100*200 + 47.6*100) / (200^2 + 100^2) = 0.4952, the closest point is
    # (0, 7799.04, 150.48): 0.96 m and 1.92 m off, sqrt(4.608) = 2.1466 m away.
    env = pam_env([level_state(0, 7700, 200), level_state(0, 7900, 100)])
    _, reward, terminated, truncated, info = env.step(ZERO)
    d0 = math.hypot(100.0, 47.6) / 1000.0
    assert terminated and not truncated
    assert info["is_success"] and info["failure"] == ""
    assert info["reward/success"] == 500.0
    assert info["reward/failure"] == 0.0
    assert info["reward/distance"] == pytest.approx(d0 - math.sqrt(4.608) / 1000.0, abs=1e-9)
    assert reward == pytest.approx(500.0 + d0 - math.sqrt(4.608) / 1000.0, abs=1e-9)


def test_pam_ground_failure():
    env = pam_env([level_state(0, 0, 1000), level_state(0, 100, 90)])
    _, reward, terminated, _, info = env.step(ZERO)
    d0 = math.hypot(7800.0, 1000 - 152.4) / 1000.0
    d1 = math.hypot(7700.0, 90 - 152.4) / 1000.0
    assert terminated and not info["is_success"] and info["failure"] == "ground"
    assert info["reward/failure"] == -100.0
    assert reward == pytest.approx(-100.0 + d0 - d1)


def test_pam_overshoot_fails_and_a_wider_radius_makes_it_a_success():
    states = [level_state(0, 7000, 1000), level_state(0, 8000, 1000)]
    env = pam_env(states)
    _, _, terminated, _, info = env.step(ZERO)
    assert terminated and info["failure"] == "overshoot" and not info["is_success"]
    # The same flight passes 847.6 m from the target: a 1 km sphere counts it.
    env.set_criterion(PamCriterion(radius_km=1.0))
    assert env.criterion == PamCriterion(1.0)
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(ZERO)
    assert terminated and info["is_success"] and info["reward/success"] == 500.0


def test_pam_time_limit_truncates():
    states = [level_state(0, 100 * k, 7000) for k in range(10)]
    env = pam_env(states, PamConfig(max_time_s=1.0))
    for k in range(5):
        _, _, terminated, truncated, info = env.step(ZERO)
        assert not terminated
        assert truncated == (k == 4)
    assert info["failure"] == "timeout" and not info["is_success"]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(ZERO)


def test_diverged_simulation_is_a_failure_not_an_exception():
    env = pam_env([level_state(0, 0, 7000), level_state(0, 100, 7000)], diverge_at=1)
    obs, reward, terminated, _, info = env.step(ZERO)
    assert terminated and info["diverged"] and info["failure"] == "diverged"
    assert reward == -100.0 and np.all(np.isfinite(obs))


def test_nan_state_is_caught_as_divergence():
    bad = level_state(0, 100, 7000)._replace(u_mps=float("nan"))
    env = pam_env([level_state(0, 0, 7000), bad])
    obs, _, terminated, _, info = env.step(ZERO)
    assert terminated and info["diverged"] and np.all(np.isfinite(obs))


def test_action_is_clipped_and_nan_is_an_error():
    stub = StubSimulation([level_state(0, 100 * k, 7000) for k in range(5)])
    env = PrecisionApproachEnv(PamConfig(), simulation=stub)
    env.reset(seed=0)
    env.step(np.array([2.0, -3.0, 1.5, -0.5], dtype=np.float32))
    assert stub.controls[-1] == (1.0, -1.0, 1.0, -0.5)
    env.step(np.array([0.0, 0.0, -1.0, 0.0]))
    assert stub.controls[-1][2] == 0.0
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([0.0, float("nan"), 0.5, 0.0]))
    with pytest.raises(ValueError, match="4 values"):
        env.step(np.zeros(3))


def test_observation_window_oldest_first_filled_at_reset():
    states = [level_state(0, 100 * k, 7000 - 10 * k) for k in range(20)]
    env = PrecisionApproachEnv(PamConfig(), simulation=StubSimulation(states))
    obs0, _ = env.reset(seed=0)
    assert obs0.shape == (15, 18) and obs0.dtype == np.float32
    assert np.all(obs0 == obs0[0])
    obs1, *_ = env.step(ZERO)
    assert np.array_equal(obs1[:-1], obs0[1:])
    assert obs1[-1, 0] == pytest.approx(6.99 / 10.0)  # z: altitude km / 10
    assert obs1[-1, 11] == pytest.approx((7800 - 100) / 10000.0)  # Dy: target minus agent, north km / 10


def test_jsbsim_seed_follows_env_seed():
    stub = StubSimulation([level_state(0, 0, 7000)])
    env = PrecisionApproachEnv(PamConfig(), simulation=stub)
    env.reset(seed=1)
    env.reset(seed=1)
    env.reset(seed=2)
    assert stub.seeds[0] == stub.seeds[1] != stub.seeds[2]


def test_set_criterion_rejects_the_other_mission():
    env = pam_env([level_state(0, 0, 7000)])
    with pytest.raises(TypeError, match="PamCriterion"):
        env.set_criterion(MtcmCriterion())


# --- MTCM ----------------------------------------------------------------------------------------


def chase_states(env, behind_m, steps):
    """States that sit ``behind_m[k]`` metres behind the target on its track, on its course."""
    states = []
    for k in range(steps + 1):
        t = k / env.config.agent_hz
        (e, n, u), (ve, vn, _) = env.target.position(t), env.target.velocity(t)
        speed = math.hypot(ve, vn)
        b = behind_m[min(k, len(behind_m) - 1)]
        states.append(level_state(e - b * ve / speed, n - b * vn / speed, u, math.degrees(math.atan2(ve, vn)), t_s=t))
    return states


def mtcm_env(behind_m, steps, config=None):
    probe = TargetChaseEnv(config or MtcmConfig(), simulation=StubSimulation([level_state(0, 0, 7000)]))
    stub = StubSimulation(chase_states(probe, behind_m, steps))
    env = TargetChaseEnv(config or MtcmConfig(), simulation=stub)
    env.reset(seed=0)
    return env


def test_mtcm_five_steps_in_the_cone_succeed():
    env = mtcm_env([2000.0], 10)
    total = 0.0
    for k in range(5):
        _, reward, terminated, _, info = env.step(ZERO)
        total += reward
        assert info["reward/cone"] == 100.0
        assert info["reward/los"] == pytest.approx(0.6, abs=1e-6)
        assert info["reward/distance"] == pytest.approx(0.0, abs=1e-6)
        assert terminated == (k == 4)
    assert info["is_success"]
    assert total == pytest.approx(503.0, abs=1e-4)


def test_mtcm_leaving_the_cone_resets_the_count():
    # In the cone for 3 steps, out (3 km behind) on the 4th, then in again: success on the 9th step.
    behind = [2000.0, 2000.0, 2000.0, 2000.0, 3000.0] + [2000.0] * 10
    env = mtcm_env(behind, 15)
    for k in range(9):
        _, _, terminated, _, info = env.step(ZERO)
        assert info["reward/cone"] == (0.0 if k == 3 else 100.0)
        assert terminated == (k == 8)
    assert info["is_success"]
    # The distance reward saw the 1 km jump out and back.
    env = mtcm_env(behind, 15)
    rewards = [env.step(ZERO)[4]["reward/distance"] for _ in range(5)]
    assert rewards[3] == pytest.approx(-1.0, abs=1e-6)
    assert rewards[4] == pytest.approx(1.0, abs=1e-6)


def test_mtcm_criterion_change_turns_the_same_flight_into_a_success():
    env = mtcm_env([3000.0], 10)  # 3 km behind: outside the final 2.4 km
    for _ in range(5):
        _, _, terminated, _, info = env.step(ZERO)
    assert not terminated and info["reward/cone"] == 0.0
    env.set_criterion(MtcmCriterion(distance_km=3.5, angle_deg=45.0))
    env.reset(seed=0)
    for _ in range(5):
        _, _, terminated, _, info = env.step(ZERO)
    assert terminated and info["is_success"]


def test_mtcm_overtaking_fails():
    probe = TargetChaseEnv(MtcmConfig(), simulation=StubSimulation([level_state(0, 0, 7000)]))
    ahead = chase_states(probe, [-500.0], 2)  # 500 m ahead of the target on its track: AA = 180°
    env = TargetChaseEnv(MtcmConfig(), simulation=StubSimulation([chase_states(probe, [2000.0], 1)[0]] + ahead[1:]))
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(ZERO)
    assert terminated and info["failure"] == "overshoot"
    assert info["reward/failure"] == -100.0
