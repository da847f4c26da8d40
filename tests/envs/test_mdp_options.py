"""The MDP options (readings the paper leaves open) on hand-made states, with a stub simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sesac.envs import MtcmConfig, PamConfig, PrecisionApproachEnv, TargetChaseEnv
from sesac.envs.observation import FEATURES, SINCOS_FEATURES, decode, features, observation_bounds, symexp_km, symlog_km
from tests.stubs import StubSimulation, level_state

ZERO = np.zeros(4, dtype=np.float32)


# --- angles as sin and cos ---------------------------------------------------------------------


def test_sincos_replaces_the_wrapping_angles_by_their_sine_and_cosine():
    # North of PAM's target (0, 7800, 152.4 m), heading 200 deg, rolled 170 deg right: all three
    # angles near the wrap. H = atan2(-100, -1200) = -175.236 deg.
    state = level_state(100.0, 9000.0, 7000.0, heading_deg=200.0)._replace(roll_rad=math.radians(170.0))
    raw = PrecisionApproachEnv(PamConfig(), simulation=StubSimulation([state]))
    enc = PrecisionApproachEnv(PamConfig(angle_encoding="sincos"), simulation=StubSimulation([state]))
    obs_raw, _ = raw.reset(seed=0)
    obs, _ = enc.reset(seed=0)
    assert obs.shape == (15, 21) == enc.observation_space.shape and enc.observation_space.contains(obs)
    assert obs_raw.shape == (15, 18) == raw.observation_space.shape
    f = dict(zip(SINCOS_FEATURES, obs[-1].tolist()))
    h = math.atan2(-100.0, -1200.0)
    assert math.degrees(h) == pytest.approx(-175.236, abs=1e-3)
    expected = {"sin_phi": math.sin(math.radians(170.0)), "cos_phi": math.cos(math.radians(170.0)),
                "sin_psi": math.sin(math.radians(200.0)), "cos_psi": math.cos(math.radians(200.0)),
                "sin_H": math.sin(h), "cos_H": math.cos(h)}
    for name, value in expected.items():
        assert f[name] == pytest.approx(value, abs=1e-7), name
    # Every other feature is the raw one, in the same order.
    for name, value in zip(FEATURES, obs_raw[-1].tolist()):
        if name not in ("phi", "psi", "H"):
            assert f[name] == value, name
    # Decoded, the angles come back wrapped to (-pi, pi]: 200 deg is -160 deg.
    back = decode(obs[-1], "sincos")
    assert back["psi"] == pytest.approx(math.radians(-160.0), abs=1e-6)
    assert back["H"] == pytest.approx(h, abs=1e-6)
    assert np.allclose([back[k] for k in FEATURES], obs_raw[-1], atol=1e-6)


def test_sincos_has_no_jump_through_due_south():
    # Heading 179 deg then 181 deg: raw psi jumps by almost 2 pi, its sine and cosine by 0.035.
    states = [level_state(0.0, 0.0, 7000.0, heading_deg=179.0), level_state(0.0, -50.0, 7000.0, heading_deg=181.0)]
    raw = PrecisionApproachEnv(PamConfig(), simulation=StubSimulation(states))
    enc = PrecisionApproachEnv(PamConfig(angle_encoding="sincos"), simulation=StubSimulation(states))
    raw.reset(seed=0), enc.reset(seed=0)
    o_raw, o_enc = raw.step(ZERO)[0], enc.step(ZERO)[0]
    i = FEATURES.index("psi")
    assert abs(o_raw[-1, i] - o_raw[-2, i]) == pytest.approx(math.radians(358.0), abs=1e-5)
    j, k = SINCOS_FEATURES.index("sin_psi"), SINCOS_FEATURES.index("cos_psi")
    assert np.abs(o_enc[-1, [j, k]] - o_enc[-2, [j, k]]).max() < 0.036


def test_unknown_angle_encoding_names_the_setting():
    with pytest.raises(ValueError, match="angle_encoding"):
        PamConfig(angle_encoding="degrees")
    with pytest.raises(ValueError, match="angle_encoding"):
        features("degrees")


# --- altitude and distances as a signed log -------------------------------------------------------


def test_symlog_by_hand():
    assert symlog_km(0.1) == pytest.approx(math.log(2.0))
    assert symlog_km(-0.9) == pytest.approx(-math.log(10.0))
    assert symlog_km(0.0) == 0.0
    for x in (-12.3, -0.05, 0.0, 0.152, 7.6):
        assert symexp_km(symlog_km(x)) == pytest.approx(x, abs=1e-12)


def test_symlog_gives_altitude_and_distances_as_a_signed_log_and_leaves_the_rest():
    # 1200 m south and 100 m east of PAM's target (0, 7800, 152.4 m), 500 m up: Dx = -0.1 km,
    # Dy = 1.2 km, Dz = 152.4 - 500 m = -0.3476 km.
    state = level_state(100.0, 6600.0, 500.0, heading_deg=10.0)
    for angles in ("raw", "sincos"):
        lin = PrecisionApproachEnv(PamConfig(angle_encoding=angles), simulation=StubSimulation([state]))
        log = PrecisionApproachEnv(PamConfig(angle_encoding=angles, distance_encoding="symlog"),
                                   simulation=StubSimulation([state]))
        o_lin, o_log = lin.reset(seed=0)[0][-1], log.reset(seed=0)[0][-1]
        assert log.observation_space.contains(log.reset(seed=0)[0])
        names = features(angles)
        f = dict(zip(names, o_log.tolist()))
        d = math.sqrt(0.1**2 + 1.2**2 + 0.3476**2)
        expected = {"z": math.log1p(5.0), "Dx": -math.log1p(1.0), "Dy": math.log1p(12.0),
                    "Dz": -math.log1p(3.476), "D": math.log1p(d / 0.1)}
        for name, value in expected.items():
            assert f[name] == pytest.approx(value, abs=2e-5), name
        for name, a, b in zip(names, o_lin.tolist(), o_log.tolist()):
            if name not in expected:
                assert a == b, name
        back, back_lin = decode(o_log, angles, "symlog"), decode(o_lin, angles)
        assert np.allclose([back[k] for k in FEATURES], [back_lin[k] for k in FEATURES], atol=1e-6)


def test_unknown_distance_encoding_names_the_setting():
    with pytest.raises(ValueError, match="distance_encoding"):
        PamConfig(distance_encoding="log")
    with pytest.raises(ValueError, match="distance_encoding"):
        observation_bounds(15, "raw", "log")


# --- PAM's overshoot: "aa" (the velocity points away) or "passed" (past the target's plane) -------


def _pam(states, **settings):
    env = PrecisionApproachEnv(PamConfig(**settings), simulation=StubSimulation(states))
    env.reset(seed=0)
    return env


def test_pam_passed_fails_when_the_aircraft_crosses_the_targets_plane():
    # 1 km east of the target's line, from 100 m short of its plane (north 7800 m) to 50 m past it:
    # along-track distances +0.1 and -0.05 km. At the first step AA = angle((0, 150, 0),
    # (-1000, 100, -847.6)) = acos(100 / 1314.7) = 85.64 deg: neither reading fails there.
    states = [level_state(1000.0, 7600.0, 1000.0), level_state(1000.0, 7700.0, 1000.0), level_state(1000.0, 7850.0, 1000.0)]
    env = _pam(states, overshoot="passed")
    _, _, terminated, _, info = env.step(ZERO)
    assert not terminated and info["aa_deg"] == pytest.approx(85.64, abs=0.01)
    _, reward, terminated, _, info = env.step(ZERO)
    assert terminated and info["failure"] == "overshoot" and not info["is_success"]
    assert info["reward/failure"] == -100.0 and info["relabel"][3] == 1.0


def test_pam_passed_lets_the_aircraft_turn_away_short_of_the_target():
    # Heading south, 2.9 km short of the plane: the velocity points away, AA = angle((0, -150, 0),
    # (0, 2900, -2847.6)) = acos(-2900 / 4064.4) = 135.52 deg, which today's reading fails and
    # "passed" does not.
    states = [level_state(0.0, 5000.0, 3000.0, heading_deg=180.0), level_state(0.0, 4900.0, 3000.0, heading_deg=180.0)]
    _, _, terminated, _, info = _pam(states).step(ZERO)
    assert terminated and info["failure"] == "overshoot" and info["aa_deg"] == pytest.approx(135.52, abs=0.01)
    _, reward, terminated, _, info = _pam(states, overshoot="passed").step(ZERO)
    assert not terminated and info["reward/failure"] == 0.0 and info["relabel"][3] == 0.0
    assert reward == pytest.approx(math.hypot(2800.0, 2847.6) / 1000 - math.hypot(2900.0, 2847.6) / 1000)


def test_pam_passed_fails_past_the_plane_even_when_flying_back_toward_the_target():
    # 100 m past the plane, 2 km east, heading 225 deg (back toward it): AA < 90 deg, but passed.
    states = [level_state(2000.0, 7700.0, 1000.0, heading_deg=225.0), level_state(1900.0, 7900.0, 1000.0, heading_deg=225.0)]
    _, _, terminated, _, info = _pam(states).step(ZERO)
    assert not terminated and info["aa_deg"] < 90.0
    _, _, terminated, _, info = _pam(states, overshoot="passed").step(ZERO)
    assert terminated and info["failure"] == "overshoot"


def test_pam_passed_follows_the_approach_bearing():
    # The target east of the start (initial heading 90 deg): its plane is east = 7800 m.
    from sesac.sim.simulation import InitialCondition

    east = InitialCondition(heading_deg=90.0)
    short = [level_state(7700.0, 3000.0, 1000.0, 90.0), level_state(7790.0, 3000.0, 1000.0, 90.0)]
    past = [level_state(7700.0, 3000.0, 1000.0, 90.0), level_state(7810.0, 3000.0, 1000.0, 90.0)]
    assert not _pam(short, overshoot="passed", initial=east).step(ZERO)[2]
    _, _, terminated, _, info = _pam(past, overshoot="passed", initial=east).step(ZERO)
    assert terminated and info["failure"] == "overshoot"


def test_pam_passed_still_counts_a_pass_through_the_sphere_as_success():
    # test_rules' pass through the sphere, which crosses the plane on the way: a success.
    _, reward, terminated, _, info = _pam([level_state(0, 7700, 200), level_state(0, 7900, 100)], overshoot="passed").step(ZERO)
    assert terminated and info["is_success"] and info["failure"] == "" and info["reward/success"] == 500.0
    # Judged again under a 1 m sphere, the step fails: the record says it passed the plane.
    assert info["relabel"][3] == 1.0


def test_pam_time_limit_is_a_setting_with_the_passed_reading():
    states = [level_state(0.0, 5000.0 - 100 * k, 3000.0, heading_deg=180.0) for k in range(20)]
    env = _pam(states, overshoot="passed", max_time_s=2.0)
    ends = [env.step(ZERO)[2:4] for _ in range(10)]
    assert ends == [(False, False)] * 9 + [(False, True)]


def test_bad_pam_overshoot_names_the_setting():
    with pytest.raises(ValueError, match="overshoot"):
        PamConfig(overshoot="behind")


# --- MTCM's AA: in 3D (ours) or 2D ---------------------------------------------------------------


def _mtcm(states, **settings):
    env = TargetChaseEnv(MtcmConfig(**settings), simulation=StubSimulation(states))
    obs, info = env.reset(seed=0)
    return env, obs, info


def test_mtcm_aa_in_3d_and_in_2d():
    # At the start the target flies north at (0, 5000, 152.4 m), its tail pointing south.
    # Agent at (0, 0, 7620): 3D AA = atan2(7467.6, 5000) = 56.19 deg; horizontally it sits right
    # behind: 2D AA = 0.
    start = level_state(0.0, 0.0, 7620.0)
    _, obs, info = _mtcm([start])
    assert info["aa_deg"] == pytest.approx(56.19, abs=0.01)
    _, obs2, info2 = _mtcm([start], aspect_angle="2d")
    assert info2["aa_deg"] == 0.0 and obs2[-1, FEATURES.index("AA")] == 0.0
    assert obs[-1, FEATURES.index("AA")] == pytest.approx(math.radians(56.19), abs=1e-4)
    # Agent at (3000, 1000, 3000): the line from the target is (3000, -4000, 2847.6) m.
    # 2D: atan2(3000, 4000) = 36.87 deg; 3D: acos(4000 / 5754.03) = 45.96 deg.
    side = level_state(3000.0, 1000.0, 3000.0)
    assert _mtcm([side])[2]["aa_deg"] == pytest.approx(45.96, abs=0.01)
    assert _mtcm([side], aspect_angle="2d")[2]["aa_deg"] == pytest.approx(36.87, abs=0.01)


def test_mtcm_2d_aa_puts_a_high_chaser_in_the_cone():
    # 1.8 km behind the target on its track and 1.2 km above it, on its course: D = 2.163 km,
    # 3D AA = atan2(1.2, 1.8) = 33.69 deg (outside the final 12 deg), 2D AA = 0 (inside); HCA = 0.
    probe = TargetChaseEnv(MtcmConfig(), simulation=StubSimulation([level_state(0, 0, 7000)]))
    states = []
    for k in range(3):
        t = k / 5
        (e, n, u), (ve, vn, _) = probe.target.position(t), probe.target.velocity(t)
        v = math.hypot(ve, vn)
        states.append(level_state(e - 1800.0 * ve / v, n - 1800.0 * vn / v, u + 1200.0, math.degrees(math.atan2(ve, vn)), t_s=t))
    for aspect, cone in (("3d", 0.0), ("2d", 100.0)):
        env, _, _ = _mtcm(states, aspect_angle=aspect)
        for _ in range(2):
            _, _, _, _, info = env.step(ZERO)
            assert info["reward/cone"] == cone, aspect
            assert info["distance_km"] == pytest.approx(2.163, abs=1e-3)
            assert info["aa_deg"] == pytest.approx(33.69 if aspect == "3d" else 0.0, abs=0.01)
        assert env.hold_count == (2 if cone else 0)


def test_bad_mtcm_aspect_angle_names_the_setting():
    with pytest.raises(ValueError, match="aspect_angle"):
        MtcmConfig(aspect_angle="4d")


# --- MTCM's success: ends the episode (ours) or not ------------------------------------------------


def test_mtcm_episode_goes_on_after_the_cone_when_success_does_not_end_it():
    from tests.envs.test_rules import mtcm_env

    # 2 km behind for 8 steps, then 3 km behind (out of the cone) to the 3 s time limit (15 steps).
    behind = [2000.0] * 9 + [3000.0] * 10
    env = mtcm_env(behind, 20, MtcmConfig(success_ends=False, max_time_s=3.0))
    cones, ends = [], []
    for _ in range(15):
        _, reward, terminated, truncated, info = env.step(ZERO)
        cones.append(info["reward/cone"])
        ends.append((terminated, truncated))
    assert cones == [100.0] * 8 + [0.0] * 7  # cone steps 6, 7, 8 still earn +100
    assert ends == [(False, False)] * 14 + [(False, True)]
    assert info["is_success"] and info["failure"] == ""
    # The same flight with the default: the 5th cone step ends it.
    env = mtcm_env(behind, 20, MtcmConfig(max_time_s=3.0))
    assert [env.step(ZERO)[2] for _ in range(5)] == [False] * 4 + [True]


def test_mtcm_failure_after_the_success_still_ends_the_episode_and_it_stays_a_success():
    from tests.envs.test_rules import chase_states

    # Five cone steps at 200 m, the fifth at 90 m: below the 0.1 km floor, 2 km behind the target.
    probe = TargetChaseEnv(MtcmConfig(), simulation=StubSimulation([level_state(0, 0, 7000)]))
    states = chase_states(probe, [2000.0], 6)
    states = [s._replace(position_enu_m=(*s.position_enu_m[:2], 200.0 if k < 5 else 90.0)) for k, s in enumerate(states)]
    ours = TargetChaseEnv(MtcmConfig(), simulation=StubSimulation(states))
    ours.reset(seed=0)
    goes_on = TargetChaseEnv(MtcmConfig(success_ends=False), simulation=StubSimulation(states))
    goes_on.reset(seed=0)
    for _ in range(4):
        ours.step(ZERO), goes_on.step(ZERO)
    # Ours: the success spares the step its ground failure. Going on: the step fails.
    _, _, terminated, _, info = ours.step(ZERO)
    assert terminated and info["is_success"] and info["failure"] == "" and info["reward/failure"] == 0.0
    _, _, terminated, _, info = goes_on.step(ZERO)
    assert terminated and info["is_success"] and info["failure"] == "ground" and info["reward/failure"] == -100.0
    assert info["reward/cone"] == 100.0 and info["relabel"][5] == 1.0


# --- MTCM's cone reward: every cone step (the paper's) or only a completed streak ------------------


def test_mtcm_streak_cone_reward_takes_back_a_broken_streak():
    from tests.envs.test_rules import mtcm_env

    # 3 cone steps 2 km behind, 2 steps out at 3 km, 5 cone steps again: a success at the 10th step.
    behind = [2000.0] * 4 + [3000.0] * 2 + [2000.0] * 6
    cones = {}
    for rule in ("every", "streak"):
        env = mtcm_env(behind, 12, MtcmConfig(cone_reward=rule))
        cones[rule] = []
        for _ in range(10):
            _, _, terminated, _, info = env.step(ZERO)
            cones[rule].append(info["reward/cone"])
        assert terminated and info["is_success"]
    assert cones["every"] == [100.0] * 3 + [0.0] * 2 + [100.0] * 5
    assert cones["streak"] == [100.0] * 3 + [-300.0, 0.0] + [100.0] * 5
    assert sum(cones["streak"]) == 500.0  # only the completed streak pays


def test_mtcm_streak_cone_reward_relabels_a_broken_streak_from_the_window():
    from sesac.agents.relabel import for_mission
    from sesac.envs.criteria import MtcmCriterion

    relabeler = for_mission("mtcm", 5, cone_reward="streak")
    crit = relabeler.criterion_vector(MtcmCriterion(distance_km=3.5, angle_deg=45.0)).astype(np.float64)
    step = lambda d: [0.0, 0.0, d, np.radians(30.0), np.radians(30.0), 0.0]  # noqa: E731
    # In, in, out, in, in, in, in, out: the third step breaks a streak of 2, the last one of 4.
    records = np.array([step(3.0), step(3.0), step(4.0), step(3.0), step(3.0), step(3.0), step(3.0), step(4.0)])
    history, valid = relabeler.gather(records, np.arange(8), np.arange(8))
    rewards, terminated = relabeler.judge(history, valid, crit)
    assert rewards.tolist() == [100.0, 100.0, -200.0, 100.0, 100.0, 100.0, 100.0, -400.0]
    assert not terminated.any()
    # A streak is taken back only up to the episode's start (valid), not beyond it.
    history, valid = relabeler.gather(records[:3], np.arange(3), np.array([2]))
    assert relabeler.judge(history, valid, crit)[0].tolist() == [-200.0]


def test_mtcm_streak_cone_reward_needs_a_success_that_ends_the_episode():
    with pytest.raises(ValueError, match="cone_reward"):
        MtcmConfig(cone_reward="streak", success_ends=False)
    with pytest.raises(ValueError, match="cone_reward"):
        MtcmConfig(cone_reward="sometimes")
