"""Prior data (``--agent.sac.prior-episodes K``, :mod:`sesac.prior_data`) on the real PAM environment:
the scripted pilot's flights stored as the learner's own, counted once, never flown again.

The runs take no gradient step (their learning start lies beyond their steps), so they are short:
what is checked is what the buffers hold and what the run counts."""

from __future__ import annotations

import json

import numpy as np
import pytest

import sesac.prior_data as prior_data
import sesac.training as training
from sesac.agents.buffers import gather_transitions
from sesac.agents.networks import from_env_action, to_env_action
from sesac.agents.reward_scale import RewardScale
from sesac.curriculum import run_schedule
from sesac.envs.base import ACTION_HIGH, ACTION_LOW
from sesac.rollout import make_env
from sesac.run_folder import ConfigMismatchError, load_checkpoint, read_episodes
from sesac.train_config import TrainConfig
from sesac.training import train

NO_LEARNING = 10_000
"""A learning start beyond every run's steps here: no gradient step, no compile of the update."""


def cfg_of(out, prior: int = 2, episodes: int = 2, **kw) -> TrainConfig:
    return TrainConfig.of("pam", "sesac-tuned", {"agent.sac.prior_episodes": prior,
                                                 "agent.sac.learning_starts": NO_LEARNING},
                          episodes=episodes, seed=3, out=out, checkpoint_every=1, progress=False, **kw)


# ---- the action map ---------------------------------------------------------------------------------
def test_from_env_action_inverts_to_env_action():
    rng = np.random.default_rng(0)
    unit = rng.uniform(-1.0, 1.0, (1000, 4)).astype(np.float32)
    env = rng.uniform(ACTION_LOW, ACTION_HIGH, (1000, 4)).astype(np.float32)
    for u, a in zip(unit, env):
        np.testing.assert_allclose(from_env_action(to_env_action(u, ACTION_LOW, ACTION_HIGH), ACTION_LOW, ACTION_HIGH),
                                   u, atol=1e-6)
        np.testing.assert_allclose(to_env_action(from_env_action(a, ACTION_LOW, ACTION_HIGH), ACTION_LOW, ACTION_HIGH),
                                   a, atol=1e-6)
    # The box's corners and centre exactly: throttle 0 is the unit box's -1, throttle 1 its +1.
    np.testing.assert_array_equal(from_env_action(ACTION_LOW, ACTION_LOW, ACTION_HIGH), -np.ones(4, np.float32))
    np.testing.assert_array_equal(from_env_action(ACTION_HIGH, ACTION_LOW, ACTION_HIGH), np.ones(4, np.float32))
    np.testing.assert_array_equal(from_env_action([0.0, 0.0, 0.5, 0.0], ACTION_LOW, ACTION_HIGH), np.zeros(4, np.float32))
    out = from_env_action([2.0, -3.0, 1.5, 0.0], ACTION_LOW, ACTION_HIGH)
    assert out.dtype == np.float32 and out.tolist() == [1.0, -1.0, 1.0, 0.0]  # clipped to the unit box


# ---- the flights in the buffers ---------------------------------------------------------------------
class _Recording:
    """The real scripted pilot, with every observation, info and action it saw and gave."""

    def __init__(self, pilot) -> None:
        self.pilot, self.flights = pilot, []

    def reset(self) -> None:
        self.pilot.reset()
        self.flights.append({"obs": [], "info": [], "action": []})

    def act(self, obs, info):
        action = self.pilot.act(obs, info)
        flight = self.flights[-1]
        flight["obs"].append(np.array(obs))
        flight["info"].append(info)
        flight["action"].append(np.array(action))
        return action


def test_the_pilots_flights_are_stored_slot_by_slot_as_the_learners_own(tmp_path, monkeypatch):
    cfg = cfg_of(tmp_path / "run")
    pilots, options = [], []
    real_pilot, real_rollout = prior_data.make_pilot, prior_data.rollout
    monkeypatch.setattr(prior_data, "make_pilot", lambda *a, **k: pilots.append(_Recording(real_pilot(*a, **k))) or pilots[-1])
    monkeypatch.setattr(prior_data, "rollout", lambda env, act, **k: options.append(k["options"]) or real_rollout(env, act, **k))
    env = make_env(cfg)
    learner, curriculum = training._build(cfg, env)
    final = curriculum.schedule.levels[curriculum.schedule.final_level]
    assert curriculum.criterion != final  # level 0 is in force; the pilot flies the final goal
    figures = prior_data.fly_prior(env, learner, cfg, final)
    env.close()

    assert options == [{"criterion": final}] * 2
    (pilot,) = pilots
    steps = [len(f["action"]) for f in pilot.flights]
    assert len(steps) == 2 and min(steps) > 10
    assert figures["prior_episodes"] == 2 and figures["prior_env_steps"] == sum(steps) == learner.env_steps
    assert figures["prior_successes"] == 2  # the pilot reaches the final goal from both starts
    assert figures["prior_wall_time_s"] > 0.0
    assert len(learner.replay) == sum(steps) and learner.replay.n_episodes == 2
    assert len(learner.positive) == sum(steps)  # both successes, as the learner's go, into the positive buffer
    assert learner.n_updates == 0 and learner.cool_down.n_successes == 0  # no learning, no cool-down count

    to_learner = RewardScale(learner.cfg.reward_scale, learner.cfg.shaping_scale)
    for buffer in (learner.replay, learner.positive):
        for flight, slots in zip(pilot.flights, buffer.episodes_transition_slots()):
            assert len(slots) == len(flight["action"])
            arrays = buffer.arrays()
            got = gather_transitions(arrays, slots, buffer.window)
            # The stored action of each slot is the pilot's, in the learner's unit box.
            want = np.stack([from_env_action(a, ACTION_LOW, ACTION_HIGH) for a in flight["action"]])
            np.testing.assert_array_equal(arrays.actions[slots], want)
            # The windows are the observations the pilot flew on (the next one, the following one).
            np.testing.assert_array_equal(got.obs, np.stack(flight["obs"]))
            np.testing.assert_array_equal(got.next_obs[:-1], np.stack(flight["obs"][1:]))
            # Each step's relabel record and reward came with the info after it (the next act's).
            after = flight["info"][1:]
            np.testing.assert_array_equal(arrays.relabel[slots[:-1]], np.stack([i["relabel"] for i in after]).astype(np.float32))
            rewards = [to_learner.of_step(sum(v for k, v in i.items() if k.startswith("reward/")), i) for i in after]
            np.testing.assert_allclose(arrays.rewards[slots[:-1]], rewards, rtol=1e-5, atol=1e-4)
            assert arrays.terminations[slots[-1]] and not arrays.terminations[slots[:-1]].any()


# ---- a run with prior flights: counted once, resumed, forked ----------------------------------------
@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A K=2 run of 2 episodes, stopped after its first and resumed; a K=0 run beside it; the
    calls of fly_prior and what the runs printed."""
    root = tmp_path_factory.mktemp("prior")
    calls = []
    with pytest.MonkeyPatch.context() as mp:
        real = training.fly_prior
        mp.setattr(training, "fly_prior", lambda *a, **k: calls.append((a[2].out, a[3])) or real(*a, **k))
        first = train(cfg_of(root / "k2"), stop_after=1)
        after_first = len(calls)
        meta_first = load_checkpoint(root / "k2" / "checkpoints" / "latest.npz")[1]
        summary = train(cfg_of(root / "k2"))  # resumes at episode 1
        plain = train(cfg_of(root / "k0", prior=0))
    return dict(root=root, calls=calls, first=first, after_first=after_first, meta_first=meta_first, summary=summary,
                plain=plain)


def test_prior_steps_count_in_the_buffers_and_the_env_steps(runs):
    root, summary = runs["root"], runs["summary"]
    prior = summary["prior_env_steps"]
    assert summary["prior_episodes"] == 2 and summary["prior_successes"] == 2 and prior > 20
    rows = read_episodes(root / "k2")
    steps = rows["steps"].to_numpy()
    assert rows["env_steps"].tolist() == (prior + np.cumsum(steps)).tolist()
    assert rows["replay_size"].tolist() == (prior + np.cumsum(steps)).tolist()
    positive = prior + np.cumsum(steps * rows["score_success"].to_numpy())
    assert rows["positive_size"].tolist() == positive.tolist()
    assert summary["env_steps"] == prior + steps.sum() and summary["updates"] == 0
    assert runs["meta_first"]["prior"] == {k: summary[k] for k in prior_data.SUMMARY_KEYS}
    assert runs["meta_first"]["learner"]["env_steps"] == prior + steps[0]


def test_prior_steps_count_in_the_learning_start_and_take_no_gradient_step(tmp_path, runs):
    # A learning start past the first episode's steps (the K=0 run's, the same seed) but within
    # the prior flight's: every step of the first episode trains once, the prior flight's none.
    cfg = TrainConfig.of("pam", "sesac-tuned", {"agent.sac.prior_episodes": 1, "agent.sac.learning_starts": 100,
                                                "agent.sac.update_schedule": "step",
                                                "agent.sac.updates_per_step": 1, "agent.sac.batch_size": 8},
                         episodes=1, seed=3, out=tmp_path / "run", progress=False)
    summary = train(cfg)
    assert read_episodes(runs["root"] / "k0")["steps"].iloc[0] < 100 < summary["prior_env_steps"]
    assert summary["updates"] == int(read_episodes(cfg.out)["steps"].iloc[0])


def test_a_resumed_run_does_not_fly_them_again(runs):
    root = runs["root"]
    assert runs["first"]["finished"] is False and runs["after_first"] == 1
    assert [out for out, _ in runs["calls"]] == [root / "k2"]  # the resume, and the K=0 run, flew none


def test_the_run_flies_them_under_its_final_goal(runs):
    schedule = run_schedule("pam", cfg_of(runs["root"] / "k2").agent.curriculum)
    (_, criterion), = runs["calls"]
    assert criterion == schedule.levels[schedule.final_level] != schedule.levels[0]
    assert runs["summary"]["finished"] is True


def test_the_prior_flights_change_no_training_episode_and_k0_none_of_the_runs_files(runs):
    root, plain = runs["root"], runs["plain"]
    k2, k0 = read_episodes(root / "k2"), read_episodes(root / "k0")
    flown = ["score", "is_success", "steps", "level", "failure"]
    assert k2[flown].equals(k0[flown])  # seeded apart: the same starts, the same (unlearned) flights
    assert k0["env_steps"].tolist() == k0["replay_size"].tolist() == np.cumsum(k0["steps"]).tolist()
    assert not any(k.startswith("prior") for k in plain)
    assert not any(k.startswith("prior") for k in json.loads((root / "k0" / "summary.json").read_text()))
    assert "prior" not in load_checkpoint(root / "k0" / "checkpoints" / "latest.npz")[1]


def test_a_fork_keeps_the_prior_flights_and_may_not_change_their_number(runs, monkeypatch, capsys):
    root = runs["root"]
    calls = []
    monkeypatch.setattr(training, "fly_prior", lambda *a, **k: calls.append(a) or pytest.fail("a fork flew prior flights"))
    for source, k in (("k2", 0), ("k2", 3), ("k0", 2)):
        with pytest.raises(ConfigMismatchError, match=f"--agent.sac.prior-episodes {k}: its buffers hold the"):
            train(cfg_of(root / f"fork-{source}-{k}", prior=k, episodes=3, fork_from=root / source))
        assert not (root / f"fork-{source}-{k}").exists()
    summary = train(cfg_of(root / "fork", episodes=3, fork_from=root / "k2"))
    assert calls == []
    assert {k: summary[k] for k in prior_data.SUMMARY_KEYS} == {k: runs["summary"][k] for k in prior_data.SUMMARY_KEYS}
    rows = read_episodes(root / "fork")
    assert rows["env_steps"].iloc[2] == rows["env_steps"].iloc[1] + rows["steps"].iloc[2]
    assert rows["replay_size"].iloc[2] == rows["replay_size"].iloc[1] + rows["steps"].iloc[2]


def test_the_option_is_checked_and_sac_only():
    with pytest.raises(ValueError, match="--agent.sac.prior-episodes must be at least 0"):
        TrainConfig.of("pam", "sesac-tuned", {"agent.sac.prior_episodes": -1})
    with pytest.raises(ValueError, match="--agent.sac.prior-episodes must be used with a SAC-family method"):
        TrainConfig.of("pam", "ppo", {"agent.sac.prior_episodes": 2})


def test_the_pilot_reads_the_observation_encodings_the_env_uses(tmp_path):
    cfg = TrainConfig.of("pam", "sesac-tuned", {"agent.sac.prior_episodes": 1, "agent.sac.learning_starts": NO_LEARNING,
                                                "env.angle_encoding": "sincos", "env.distance_encoding": "symlog"},
                         seed=3, out=tmp_path / "run", progress=False)
    env = make_env(cfg)
    learner, curriculum = training._build(cfg, env)
    figures = prior_data.fly_prior(env, learner, cfg, curriculum.schedule.levels[curriculum.schedule.final_level])
    env.close()
    assert figures["prior_successes"] == 1 and len(learner.positive) == figures["prior_env_steps"]
