"""The registered environments over real JSBSim: API checks, determinism, initial condition, bad input."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sesac.envs
from sesac.envs import ENV_IDS, MtcmCriterion, PamCriterion

MISSIONS = sorted(ENV_IDS)


OPTIONS = {
    "pam": dict(angle_encoding="sincos", distance_encoding="symlog", overshoot="passed", max_time_s=300.0),
    "mtcm": dict(angle_encoding="sincos", distance_encoding="symlog", aspect_angle="2d", success_ends=False,
                 max_time_s=240.0),
}
"""Every MDP option of each mission away from its default (docs/DESIGN.md, "MDP options")."""


@pytest.mark.parametrize("env_id", sorted(ENV_IDS.values()))
def test_check_env(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("mission", MISSIONS)
def test_check_env_with_the_mdp_options(mission):
    env = gym.make(ENV_IDS[mission], **OPTIONS[mission])
    assert env.observation_space.shape == (15, 21)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("options", [False, True], ids=["defaults", "options"])
@pytest.mark.parametrize("mission", MISSIONS)
def test_same_seed_same_actions_same_observations(mission, options):
    settings = OPTIONS[mission] if options else {}
    actions = np.random.default_rng(3).uniform([-1, -1, 0, -1], [1, 1, 1, 1], size=(60, 4)).astype(np.float32)

    def rollout(env):
        obs, _ = env.reset(seed=7)
        out, rest = [obs], []
        for a in actions:
            obs, reward, terminated, truncated, info = env.step(a)
            assert env.observation_space.contains(obs)
            out.append(obs)
            rest.append((reward, terminated, truncated, {k: v for k, v in info.items() if not isinstance(v, np.ndarray)},
                         info["agent_enu_m"].tolist()))
            if terminated or truncated:
                break
        return np.stack(out), rest

    a_env, b_env = sesac.envs.make(mission, **settings), sesac.envs.make(mission, **settings)
    first, first_rest = rollout(a_env)
    for again in (rollout(b_env), rollout(a_env)):  # another instance; the same one reset again
        assert np.array_equal(first, again[0])
        assert first_rest == again[1]


def test_initial_condition_pam():
    env = sesac.envs.make("pam")
    _, info = env.reset(seed=0)
    sim = env.unwrapped.sim
    assert sim["position/h-sl-ft"] == pytest.approx(25_000, abs=1)
    assert sim["velocities/vt-fps"] * 3600 / 6076.12 == pytest.approx(300, abs=1)
    assert sim["velocities/mach"] == pytest.approx(0.5, abs=0.02)
    assert abs(sim["attitude/phi-deg"]) < 1
    assert info["distance_km"] == pytest.approx(10.8, abs=0.01)
    # Trimmed: ten seconds with the trim controls hold the altitude (without a trim it would dive).
    for _ in range(50):
        _, _, terminated, _, _ = env.step(np.array([0.0, 0.0, sim["fcs/throttle-cmd-norm"], 0.0], dtype=np.float32))
        assert not terminated
    assert sim["position/h-sl-ft"] == pytest.approx(25_000, abs=300)


def test_initial_condition_mtcm():
    env = sesac.envs.make("mtcm")
    _, info = env.reset(seed=0)
    assert info["aa_deg"] == pytest.approx(56.2, abs=0.5)
    assert math.hypot(*info["target_enu_m"][:2]) == pytest.approx(5000, abs=1)


@pytest.mark.parametrize("mission", MISSIONS)
def test_scripted_pilot_succeeds_at_the_final_criterion(mission):
    from sesac.pilots import PursuitPilot
    from sesac.rollout import rollout

    env = sesac.envs.make(mission)
    assert env.unwrapped.criterion == sesac.envs.final_criterion(mission)
    pilot = PursuitPilot(mission)
    record = rollout(env, pilot.act, seed=0)
    assert record.is_success, record.failure
    assert record.score >= 490.0


@pytest.mark.parametrize("mission", MISSIONS)
def test_scripted_pilot_flies_the_sincos_observation_as_the_raw_one(mission):
    from sesac.pilots import PursuitPilot
    from sesac.rollout import rollout

    raw = rollout(sesac.envs.make(mission), PursuitPilot(mission).act, seed=0, record=True)
    enc = rollout(sesac.envs.make(mission, angle_encoding="sincos"), PursuitPilot(mission, angle_encoding="sincos").act,
                  seed=0, record=True)
    assert enc.is_success and enc.steps == raw.steps
    # The decoded angles differ from the raw float32 ones in their last bits only.
    assert enc.score == pytest.approx(raw.score, abs=1e-3)
    log = rollout(sesac.envs.make(mission, distance_encoding="symlog"),
                  PursuitPilot(mission, distance_encoding="symlog").act, seed=0, record=True)
    assert log.is_success and log.steps == raw.steps and log.score == pytest.approx(raw.score, abs=1e-3)


def test_mtcm_goes_on_after_its_success_when_told_to():
    from sesac.pilots import PursuitPilot
    from sesac.rollout import rollout

    ends = rollout(sesac.envs.make("mtcm"), PursuitPilot("mtcm").act, seed=0, record=True)
    goes_on = rollout(sesac.envs.make("mtcm", success_ends=False), PursuitPilot("mtcm").act, seed=0, record=True)
    assert ends.is_success and goes_on.is_success
    # The same flight to the success, then on to the time limit or a failure, cone steps still paying.
    assert goes_on.steps > ends.steps and goes_on.reward_terms["cone"] >= ends.reward_terms["cone"]
    assert goes_on.truncated or goes_on.failure in ("ground", "overshoot")


def test_criterion_can_be_set_and_read_back_through_the_wrappers():
    env = sesac.envs.make("pam")
    env.unwrapped.set_criterion(PamCriterion(2.0))
    assert env.unwrapped.criterion.radius_km == 2.0
    mtcm = sesac.envs.make("mtcm")
    mtcm.unwrapped.set_criterion(MtcmCriterion(3.5, 45.0))
    assert mtcm.unwrapped.criterion == MtcmCriterion(3.5, 45.0, 5)


def test_criterion_passes_through_reset_options_and_stays_in_force():
    env = sesac.envs.make("pam")
    env.reset(seed=0, options={"criterion": PamCriterion(1.5)})
    assert env.unwrapped.criterion == PamCriterion(1.5)
    env.reset(seed=1)
    assert env.unwrapped.criterion == PamCriterion(1.5)
    with pytest.raises(TypeError, match="PamCriterion"):
        env.reset(options={"criterion": MtcmCriterion()})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"radius_km": 1.0})


def test_bad_settings_name_the_setting():
    with pytest.raises(ValueError, match="aircraft"):
        sesac.envs.make("pam", aircraft="no-such-plane")
    with pytest.raises(ValueError, match="mission"):
        sesac.envs.make("landing")
    with pytest.raises(ValueError, match="agent_hz"):
        sesac.envs.make("pam", agent_hz=7)
    with pytest.raises(ValueError, match="radius_km"):
        sesac.envs.make("pam", criterion=PamCriterion(-1.0))
    with pytest.raises(ValueError, match="unknown pam setting"):
        sesac.envs.make("pam", radius=1.0)


def test_other_rates_and_aircraft():
    env = sesac.envs.make("pam", agent_hz=10, sim_hz=60)
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["sim_time_s"] == pytest.approx(0.1)
    assert env.unwrapped.sim.fdm["simulation/sim-time-sec"] == pytest.approx(0.1, abs=1e-9)


@pytest.mark.parametrize("mission", MISSIONS)
def test_first_reset_gives_the_same_bits_as_later_ones(mission):
    # Exact resume of training needs a new env's first episode to equal a used env's.
    actions = np.random.default_rng(5).uniform([-1, -1, 0, -1], [1, 1, 1, 1], size=(30, 4)).astype(np.float32)

    def flight(env):
        env.reset(seed=11)
        rewards = []
        for a in actions:
            _, reward, terminated, truncated, info = env.step(a)
            rewards.append((reward, *info["agent_enu_m"].tolist()))
            if terminated or truncated:
                break
        return rewards

    used = sesac.envs.make(mission)
    flight(used)
    flight(used)
    assert flight(sesac.envs.make(mission)) == flight(used)
