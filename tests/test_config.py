"""Settings: the paper's defaults, the five presets, the train command's parsing."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import tyro

from sesac.config import METHODS, AgentConfig, SACConfig, TrainConfig, preset, preset_mdp


def test_paper_defaults():
    a = AgentConfig()
    assert a.gamma == 0.99 and a.success_score == 490.0
    assert a.network.hidden_sizes == (128, 64, 32, 32) and a.network.encoder_channels == 1
    s = a.sac
    assert (s.actor_lr, s.critic_lr, s.batch_size, s.tau) == (1e-4, 1e-3, 128, 1e-4)
    assert (s.replay_capacity, s.positive_capacity, s.positive_ratio) == (100_000, 100_000, 0.75)
    assert (s.cool_down_threshold, s.alpha_cool, s.cool_down_mode) == (50, 0.01, "cumulative")
    c = a.curriculum
    assert (c.pam.initial_radius_km, c.pam.final_radius_km, c.pam.step_km, c.pam.n_required) == (2.0, 0.1, 0.1, 5)
    assert (c.mtcm.initial_distance_km, c.mtcm.final_distance_km, c.mtcm.n_required) == (3.5, 2.4, 10)
    assert (c.mtcm.initial_angle_deg, c.mtcm.final_angle_deg, c.mtcm.angle_step_deg) == (45.0, 12.0, 3.0)


def test_presets_are_one_config_with_parts_switched_on():
    flags = {m: (p.algorithm, p.positive_buffer, p.cool_down_alpha, p.stepwise_curriculum) for m in METHODS for p in [preset(m)]}
    assert flags == {
        "ppo": ("ppo", False, False, False),
        "sac": ("sac", False, False, False),
        "sac-p": ("sac", True, False, False),
        "sac-pc": ("sac", True, True, False),
        "sesac": ("sac", True, True, True),
        "sesac-plus": ("sac", True, True, True),
        "sesac-plus2": ("sac", True, True, True),
        "sesac-plus3": ("sac", True, True, True),
        "sesac-plus4": ("sac", True, True, True),
        "sesac-plus5": ("sac", True, True, True),
        "sesac-plus6": ("sac", True, True, True),
    }
    assert all(isinstance(preset(m), AgentConfig) for m in METHODS)
    # Ours differs from SeSAC in exactly the two settings DESIGN.md justifies.
    plus, sesac = preset("sesac-plus"), preset("sesac")
    assert (plus.sac.tau, plus.sac.relabel, sesac.sac.tau, sesac.sac.relabel) == (5e-3, True, 1e-4, False)
    assert dataclasses.replace(plus, sac=dataclasses.replace(plus.sac, tau=1e-4, relabel=False)) == sesac
    # sesac-plus2 is sesac-plus with a slower critic and a level-up on N of the last 2N episodes ...
    plus2 = preset("sesac-plus2")
    assert (plus2.sac.critic_lr, plus2.curriculum.pam.window, plus2.curriculum.mtcm.window) == (3e-4, 10, 20)
    assert (plus.curriculum.pam.window, plus.curriculum.mtcm.window) == (None, None)
    cur = plus.curriculum
    assert dataclasses.replace(plus2, sac=dataclasses.replace(plus2.sac, critic_lr=1e-3), curriculum=cur) == plus
    # ... and, on MTCM only, the streak cone reward, where the command leaves it unset.
    streak = ("sesac-plus2", "sesac-plus3", "sesac-plus4", "sesac-plus5")
    assert all(preset_mdp(m, "mtcm") == {"mtcm_cone_reward": "streak"} for m in streak)
    assert all(preset_mdp(m, mission) == {"mtcm_cone_reward": "every"}
               for m in METHODS for mission in ("pam", "mtcm")
               if not ((m in streak or m == "sesac-plus6") and mission == "mtcm"))
    # sesac-plus3 is sesac-plus2 with the whole-run replay and two gradient steps per step: the
    # settings of the results/screen-utd runs, made with flags.
    plus3 = preset("sesac-plus3")
    assert (plus3.sac.replay_capacity, plus3.sac.updates_per_step) == (600_000, 2)
    assert dataclasses.replace(plus3, sac=dataclasses.replace(plus3.sac, replay_capacity=100_000, updates_per_step=1)) == plus2
    for mission in ("pam", "mtcm"):
        flags = TrainConfig(mission=mission, method="sesac-plus2", replay_capacity=600_000, updates_per_step=2)
        ours = TrainConfig(mission=mission, method="sesac-plus3")
        assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    # sesac-plus4 is sesac-plus3 with the averaged actor (W = 0.1) as the final policy: the
    # settings of the results/screen-average runs, made with a flag.
    plus4 = preset("sesac-plus4")
    assert (plus4.sac.actor_average, plus3.sac.actor_average) == (0.1, None)
    assert dataclasses.replace(plus4, sac=dataclasses.replace(plus4.sac, actor_average=None)) == plus3
    for mission in ("pam", "mtcm"):
        flags = TrainConfig(mission=mission, method="sesac-plus3", actor_average=0.1)
        ours = TrainConfig(mission=mission, method="sesac-plus4")
        assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    # sesac-plus5 is sesac-plus4 with mirrored batches and a ceiling on the Bellman target: the
    # settings of the results/screen-qmax and results/confirm-qmax runs, made with flags.
    plus5 = preset("sesac-plus5")
    assert (plus5.sac.mirror, plus5.sac.q_target_max, plus4.sac.mirror, plus4.sac.q_target_max) == (0.5, 1000.0, 0.0, None)
    assert dataclasses.replace(plus5, sac=dataclasses.replace(plus5.sac, mirror=0.0, q_target_max=None)) == plus4
    for mission in ("pam", "mtcm"):
        flags = TrainConfig(mission=mission, method="sesac-plus4", mirror=0.5, q_target_max=1000)
        ours = TrainConfig(mission=mission, method="sesac-plus5")
        assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    # sesac-plus6 is sesac-plus4 on PAM, and on MTCM the settings of the results/screen-conehold
    # runs, made with flags on sesac-plus4.
    assert preset("sesac-plus6") == plus4
    flags, ours = TrainConfig(mission="pam", method="sesac-plus4"), TrainConfig(mission="pam", method="sesac-plus6")
    assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    flags = TrainConfig(mission="mtcm", method="sesac-plus4", mirror=0.5, q_target_max=12000, mtcm_success_ends=False,
                        mtcm_cone_reward="every", max_time_s=120)
    ours = TrainConfig(mission="mtcm", method="sesac-plus6")
    assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    assert (ours.agent.sac.mirror, ours.agent.sac.q_target_max, ours.env_settings["success_ends"]) == (0.5, 12000.0, False)


def test_a_method_chooses_its_mdp_reading_where_the_command_leaves_it_unset():
    assert TrainConfig(mission="mtcm", method="sesac-plus2").mtcm_cone_reward == "streak"
    assert TrainConfig(mission="mtcm", method="sesac-plus2", mtcm_cone_reward="every").mtcm_cone_reward == "every"
    assert TrainConfig(mission="mtcm", method="sesac-plus").mtcm_cone_reward == "every"
    assert TrainConfig(mission="pam", method="sesac-plus2").mtcm_cone_reward == "every"  # PAM has no cone
    cfg = tyro.cli(TrainConfig, args=["--mission", "mtcm", "--method", "sesac-plus2"])
    assert cfg.env_settings["cone_reward"] == "streak"
    assert dataclasses.replace(cfg, seed=3).mtcm_cone_reward == "streak"


def test_sesac_plus6_sets_its_mtcm_settings_where_the_command_leaves_them_unset():
    cfg = tyro.cli(TrainConfig, args=["--mission", "mtcm", "--method", "sesac-plus6"])
    assert (cfg.mtcm_success_ends, cfg.mtcm_cone_reward, cfg.max_time_s, cfg.mirror, cfg.q_target_max) == (
        False, "every", 120.0, 0.5, 12000.0)
    given = tyro.cli(TrainConfig, args=["--mission", "mtcm", "--method", "sesac-plus6", "--max-time-s", "180",
                                        "--mirror", "0", "--q-target-max", "1000"])
    assert (given.max_time_s, given.agent.sac.mirror, given.agent.sac.q_target_max) == (180.0, 0.0, 1000.0)
    assert dataclasses.replace(cfg, seed=3).env_settings == cfg.env_settings
    # A streak needs a success that ends the episode: the conflict is named, not flown.
    with pytest.raises(ValueError, match="--mtcm-cone-reward"):
        TrainConfig(mission="mtcm", method="sesac-plus6", mtcm_cone_reward="streak")
    # On PAM it sets nothing: sesac-plus4's learner, the mission's own limit.
    pam = TrainConfig(mission="pam", method="sesac-plus6")
    assert (pam.mtcm_success_ends, pam.max_time_s, pam.mirror, pam.q_target_max) == (True, None, None, None)


def test_unknown_preset_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown method 'sac-x'.*sesac"):
        preset("sac-x")


def test_configs_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        SACConfig().tau = 0.1  # type: ignore[misc]


def test_field_docstrings_reach_the_help(capsys):
    with pytest.raises(SystemExit):
        tyro.cli(TrainConfig, args=["--help"])
    text = " ".join(capsys.readouterr().out.split())
    for phrase in ("Method preset", "Override: share of a batch from the positive buffer", "Run folder"):
        assert phrase in text


def test_train_command_parses_with_overrides():
    cfg = tyro.cli(
        TrainConfig,
        args=["--mission", "mtcm", "--method", "sac-p", "--episodes", "3", "--seed", "2", "--out", "x", "--positive-ratio", "0.5",
              "--update-schedule", "step"],
    )
    assert (cfg.mission, cfg.method, cfg.episodes, cfg.seed, cfg.out, cfg.update_schedule) == ("mtcm", "sac-p", 3, 2, Path("x"), "step")
    assert cfg.agent.sac.positive_ratio == 0.5 and cfg.agent.positive_buffer
    assert TrainConfig(method="sac").agent.sac.positive_ratio == 0.75
    replay = TrainConfig(method="sesac-plus2", replay_capacity=600_000).agent.sac
    assert (replay.replay_capacity, replay.positive_capacity) == (600_000, 100_000)
    assert TrainConfig(method="sesac-plus2", updates_per_step=2).agent.sac.updates_per_step == 2
    assert TrainConfig(method="sesac-plus2").agent.sac.updates_per_step == 1


def test_train_config_validation():
    with pytest.raises(ValueError, match="episodes"):
        TrainConfig(episodes=0)


def test_positive_min_size_and_alpha_max_are_checked_options():
    assert TrainConfig(method="sesac-plus4").agent.sac.positive_min_size is None
    assert TrainConfig(method="sesac-plus4").agent.sac.alpha_max is None
    cfg = tyro.cli(TrainConfig, args=["--method", "sesac-plus4", "--positive-min-size", "2000", "--alpha-max", "1"])
    assert cfg.agent.sac.positive_min_size == 2000 and cfg.agent.sac.alpha_max == 1.0
    with pytest.raises(ValueError, match="--positive-min-size must be at least 1"):
        TrainConfig(method="sesac", positive_min_size=0)
    with pytest.raises(ValueError, match="--positive-min-size.*positive buffer"):
        TrainConfig(method="sac", positive_min_size=2000)
    with pytest.raises(ValueError, match="--positive-min-size must be at most the positive buffer's 100000 slots"):
        TrainConfig(method="sesac", positive_min_size=100_001)
    with pytest.raises(ValueError, match="--alpha-max must be a positive number"):
        TrainConfig(method="sesac", alpha_max=0.0)
    with pytest.raises(ValueError, match="--alpha-max.*SAC-family"):
        TrainConfig(method="ppo", alpha_max=1.0)


def test_q_target_max_is_a_checked_option_of_the_sac_family():
    assert TrainConfig(method="sesac-plus4").agent.sac.q_target_max is None
    cfg = tyro.cli(TrainConfig, args=["--method", "sesac-plus4", "--q-target-max", "1000"])
    assert cfg.agent.sac.q_target_max == 1000.0
    with pytest.raises(ValueError, match="--q-target-max must be a finite number"):
        TrainConfig(method="sesac", q_target_max=float("inf"))
    with pytest.raises(ValueError, match="--q-target-max.*SAC-family"):
        TrainConfig(method="ppo", q_target_max=1000.0)


def test_encoder_init_reaches_the_network_and_needs_an_encoder():
    assert TrainConfig(method="sesac-plus4").agent.network.encoder_init == "mean"
    cfg = tyro.cli(TrainConfig, args=["--method", "sesac-plus4", "--encoder-init", "newest"])
    assert cfg.agent.network.encoder_init == "newest" and cfg.agent.network.encoder_channels == 1
    assert TrainConfig(method="ppo", encoder_init="newest").agent.network.encoder_init == "newest"
    with pytest.raises(ValueError, match="--encoder-init must be mean with --encoder-channels 0"):
        TrainConfig(method="sesac", encoder_init="newest", encoder_channels=0)
    assert TrainConfig(method="sesac", encoder_init="mean", encoder_channels=0).agent.network.encoder_channels == 0


def test_mirror_is_a_probability_of_the_sac_family():
    assert TrainConfig(method="sesac-plus4").agent.sac.mirror == 0.0
    assert tyro.cli(TrainConfig, args=["--method", "sesac-plus4", "--mirror", "0.5"]).agent.sac.mirror == 0.5
    with pytest.raises(ValueError, match=r"--mirror must be in \[0, 1\]"):
        TrainConfig(method="sesac-plus4", mirror=1.5)
    with pytest.raises(ValueError, match="--mirror.*SAC-family"):
        TrainConfig(method="ppo", mirror=0.5)


def test_curriculum_window_override():
    cfg = tyro.cli(TrainConfig, args=["--method", "sesac", "--curriculum-window", "10"])
    assert (cfg.agent.curriculum.pam.window, cfg.agent.curriculum.mtcm.window) == (10, 10)
    assert TrainConfig(method="sesac").agent.curriculum.pam.window is None  # the paper: N in a row
    with pytest.raises(ValueError, match=r"at least the curriculum's N \(10\)"):
        TrainConfig(mission="mtcm", method="sesac", curriculum_window=9)


def test_mdp_options_reach_the_agent_and_the_env():
    cfg = tyro.cli(TrainConfig, args=["--mission", "mtcm", "--reward-scale", "0.1", "--shaping-scale", "10",
                                      "--angle-encoding", "sincos", "--distance-encoding", "symlog",
                                      "--mtcm-aspect-angle", "2d",
                                      "--no-mtcm-success-ends", "--max-time-s", "300"])
    assert (cfg.agent.reward_scale, cfg.agent.shaping_scale) == (0.1, 10.0)
    assert cfg.env_settings == dict(agent_hz=5, sim_hz=120, aircraft="f16", starts="nominal", wind="none",
                                    angle_encoding="sincos", distance_encoding="symlog", aspect_angle="2d",
                                    success_ends=False, cone_reward="every",
                                    max_time_s=300.0)
    streak = tyro.cli(TrainConfig, args=["--mission", "mtcm", "--mtcm-cone-reward", "streak"])
    assert streak.env_settings["cone_reward"] == "streak"
    pam = tyro.cli(TrainConfig, args=["--mission", "pam", "--pam-overshoot", "passed", "--method", "ppo",
                                      "--reward-scale", "2"])
    assert pam.env_settings["overshoot"] == "passed" and "max_time_s" not in pam.env_settings
    assert pam.agent.reward_scale == 2.0 and pam.agent.shaping_scale == 1.0  # PPO's learner too
    # The defaults: the paper's rewards, our readings, the missions' time limits.
    default = TrainConfig()
    assert (default.agent.reward_scale, default.agent.shaping_scale) == (1.0, 1.0)
    assert default.env_settings == dict(agent_hz=5, sim_hz=120, aircraft="f16", starts="nominal", wind="none",
                                        angle_encoding="raw", distance_encoding="linear", overshoot="aa")


def test_a_long_time_limit_must_fit_the_buffers():
    assert TrainConfig(max_time_s=19_999.8).max_time_s == 19_999.8  # 99,999 steps + 1 slot = 1e5
    with pytest.raises(ValueError, match="--max-time-s must be at most 19999.8 s at 5 Hz"):
        TrainConfig(max_time_s=20_000.0)
    assert TrainConfig(method="ppo", max_time_s=20_000.0).max_time_s == 20_000.0  # PPO keeps no buffer
