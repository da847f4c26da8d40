"""Start distributions, reset options, wind and rendering of the mission envs."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sesac.envs
from sesac.envs import ChaseStart, Start, StartRanges, start_ranges
from sesac.sim.simulation import FT_TO_M, KT_TO_MPS, WIND_RAMP_S, InitialCondition, Simulation, Weather


@pytest.mark.parametrize("mission", ["pam", "mtcm"])
def test_sampling_is_seeded_and_stays_in_range(mission):
    ranges = start_ranges(mission, "randomized", "moderate")
    nominal = sesac.envs.default_config(mission).nominal_start
    a = [ranges.sample(nominal, np.random.default_rng(s)) for s in range(50)]
    b = [ranges.sample(nominal, np.random.default_rng(s)) for s in range(50)]
    assert a == b and len(set(a)) == 50
    for f in dataclasses.fields(ranges):
        span = getattr(ranges, f.name)
        if span is None or f.name == "target_turns":
            continue
        values = [getattr(s, f.name) for s in a]
        assert span[0] <= min(values) and max(values) <= span[1], f.name
    if mission == "mtcm":
        assert {s.target_turn for s in a} == {"left", "right"}
    # The fixed default draws nothing and gives the nominal start itself.
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    assert StartRanges().sample(nominal, rng) is nominal and rng.bit_generator.state == state


def test_the_default_env_starts_at_the_paper_start_every_episode():
    env = sesac.envs.make("pam")
    for seed in range(3):
        env.reset(seed=seed)
        assert env.unwrapped.start == Start()
    mtcm = sesac.envs.make("mtcm")
    mtcm.reset(seed=0)
    assert mtcm.unwrapped.start == ChaseStart()


def test_options_override_the_sampled_start_for_one_episode():
    env = sesac.envs.make("pam", starts="randomized")
    obs, info = env.reset(seed=4, options={"altitude_ft": 21_000.0, "heading_offset_deg": 10.0})
    start = env.unwrapped.start
    assert start.altitude_ft == 21_000.0 and start.heading_offset_deg == 10.0
    assert 6.5 <= start.target_distance_km <= 9.5  # the rest still drawn
    assert info["agent_enu_m"][2] == pytest.approx(21_000.0 * FT_TO_M, abs=1.0)
    assert np.degrees(info["agent_rpy_rad"][2]) == pytest.approx(10.0, abs=0.01)
    # The target lies north (the bearing) at the drawn distance.
    target = info["target_enu_m"]
    assert target[0] == pytest.approx(0.0, abs=1e-6) and target[1] == pytest.approx(start.target_distance_km * 1000)
    whole = ChaseStart(target_turn="right", target_distance_km=4.5)
    mtcm = sesac.envs.make("mtcm")
    mtcm.reset(seed=0, options={"start": whole})
    assert mtcm.unwrapped.start == whole and mtcm.unwrapped.target.turn == "right"
    mtcm.reset(seed=0)
    assert mtcm.unwrapped.start == ChaseStart()


def test_bad_starts_are_a_clear_error_when_the_config_is_made():
    with pytest.raises(ValueError, match="min > max"):
        sesac.envs.make("pam", starts=StartRanges(altitude_ft=(30_000.0, 20_000.0)))
    with pytest.raises(ValueError, match="altitude floor"):
        sesac.envs.make("pam", starts=StartRanges(altitude_ft=(100.0, 20_000.0)))
    with pytest.raises(ValueError, match="true_airspeed_kts must be positive"):
        sesac.envs.make("pam", starts=StartRanges(true_airspeed_kts=(-5.0, 300.0)))
    with pytest.raises(ValueError, match="MTCM only"):
        sesac.envs.make("pam", starts=StartRanges(target_radius_km=(2.0, 3.0)))
    with pytest.raises(ValueError, match="target_turns"):
        sesac.envs.make("mtcm", starts=StartRanges(target_turns=("up",)))
    with pytest.raises(ValueError, match="turbulence_severity"):
        sesac.envs.make("pam", starts=StartRanges(turbulence_severity=(0, 9)))
    with pytest.raises(ValueError, match="unknown starts"):
        sesac.envs.make("pam", starts="everywhere")
    with pytest.raises(ValueError, match="unknown wind"):
        sesac.envs.make("pam", wind="gale")
    env = sesac.envs.make("pam")
    with pytest.raises(ValueError, match="altitude floor"):
        env.reset(options={"altitude_ft": 200.0})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"altitude": 20_000.0})
    with pytest.raises(TypeError, match="ChaseStart"):
        sesac.envs.make("mtcm").reset(options={"start": Start()})


@pytest.mark.parametrize("mission", ["pam", "mtcm"])
def test_check_env_passes_with_randomized_starts_in_wind(mission):
    check_env(sesac.envs.make(mission, starts="randomized", wind="moderate").unwrapped)


def _flight(env, seed, steps=20, action=(0.0, 0.0, 0.5, 0.0)):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        out.append(env.step(np.array(action, np.float32))[0])
    return np.array(out)


def test_a_varied_start_does_not_depend_on_the_episodes_before_it():
    used = sesac.envs.make("mtcm", starts="randomized", wind="light")
    _flight(used, 11)
    _flight(used, 12)
    fresh = sesac.envs.make("mtcm", starts="randomized", wind="light")
    np.testing.assert_array_equal(_flight(used, 13), _flight(fresh, 13))
    # And the nominal start after varied ones is the nominal start of a new env, bit for bit.
    used.reset(seed=1, options={"start": ChaseStart()})
    nominal = sesac.envs.make("mtcm")
    a = [used.step(np.array((0.1, 0.0, 0.5, 0.0), np.float32))[0] for _ in range(5)]
    nominal.reset(seed=1)
    b = [nominal.step(np.array((0.1, 0.0, 0.5, 0.0), np.float32))[0] for _ in range(5)]
    np.testing.assert_array_equal(a, b)


def _body_to_ned(phi, theta, psi):
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    return np.array([
        [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
        [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
        [-st, sf * ct, cf * ct],
    ])


def test_a_steady_wind_drifts_the_ground_track_from_the_air_track():
    """Ground track minus air track (JSBSim's air-relative body velocity, rotated to north-east)
    is the wind's drift: 20 kt from 270 moves the aircraft east at 10.3 m/s once it has risen."""
    seconds, hz = 20.0, 120
    drift = {}
    for speed in (0.0, 20.0):
        sim = Simulation()
        sim.reset(InitialCondition(), weather=Weather(speed, 270.0), fresh=True)
        fdm = sim.fdm
        start = np.array(sim.state().position_enu_m[:2])
        air = np.zeros(2)
        for _ in range(int(seconds * hz)):
            sim.advance(1)
            uvw = np.array([fdm["velocities/u-aero-fps"], fdm["velocities/v-aero-fps"], fdm["velocities/w-aero-fps"]])
            north, east, _ = _body_to_ned(fdm["attitude/phi-rad"], fdm["attitude/theta-rad"], fdm["attitude/psi-rad"]) @ uvw
            air += np.array([east, north]) * FT_TO_M / hz
        drift[speed] = np.array(sim.state().position_enu_m[:2]) - start - air
    expected = 20.0 * KT_TO_MPS * (seconds - WIND_RAMP_S / 2)
    assert np.abs(drift[0.0]).max() < 5.0
    assert drift[20.0][0] == pytest.approx(expected, rel=0.03)
    assert abs(drift[20.0][1]) < 5.0


def test_turbulence_shakes_the_aircraft_reproducibly():
    def rates(severity, seed):
        env = sesac.envs.make("pam")
        env.reset(seed=seed, options={"turbulence_severity": severity})
        return np.array([env.step(np.array((0.0, 0.0, 0.5, 0.0), np.float32))[0][-1, 7:10] for _ in range(25)])

    calm, rough = rates(0, 0), rates(4, 0)
    assert np.abs(rough).max() > 3 * np.abs(calm).max()
    np.testing.assert_array_equal(rough, rates(4, 0))


def test_render_returns_an_rgb_frame_and_settings_pass_through_gym_make():
    env = gym.make("sesac/PrecisionApproach-v0", altitude_ft=22_000.0, render_mode="rgb_array")
    assert env.unwrapped.config.initial.altitude_ft == 22_000.0
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8 and frame.min() < 128
    plain = sesac.envs.make("pam")
    plain.reset(seed=0)
    assert plain.render() is None
    with pytest.raises(ValueError, match="render_mode"):
        sesac.envs.TargetChaseEnv(render_mode="ansi")
    with pytest.raises(ValueError, match="not both"):
        sesac.envs.PrecisionApproachEnv(sesac.envs.PamConfig(), altitude_ft=20_000.0)


def test_a_start_jsbsim_cannot_trim_is_trimmed_at_the_nearest_airspeed_it_can():
    # Found by training on the randomized starts: JSBSim's trim fails here and 0.1 kt faster.
    hard = {"altitude_ft": 23890.67844900602, "true_airspeed_kts": 320.28661578733534, "heading_offset_deg": -17.522208208162834}
    env = sesac.envs.make("pam")
    obs, info = env.reset(seed=0, options=hard)
    assert env.unwrapped.start.true_airspeed_kts == pytest.approx(hard["true_airspeed_kts"] + 0.1)
    assert np.isfinite(obs).all()
