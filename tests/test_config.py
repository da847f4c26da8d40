"""Settings: the paper's defaults, the presets, the sections' checks, the train command's parsing."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from sesac.config import AgentConfig, EnvConfig, SACConfig
from sesac.options import UsageError, parse_train, train_help
from sesac.presets import (
    ALL_METHODS, DEFAULT_METHOD, LEGACY_METHODS, METHODS, PAPER_METHODS, PRESETS, get_preset, preset,
)
from sesac.train_config import TrainConfig


def parse(*argv: str) -> TrainConfig:
    return parse_train(list(argv), "sesac train", "train an agent on a mission")


def test_paper_defaults():
    a = AgentConfig()
    assert a.gamma == 0.99 and a.success_score == 490.0
    assert a.network.hidden_sizes == (128, 64, 32, 32) and a.network.encoder_channels == 1
    s = a.sac
    assert (s.actor_lr, s.critic_lr, s.batch_size, s.tau) == (1e-4, 1e-3, 128, 1e-4)
    assert (s.replay_capacity, s.positive_capacity, s.positive_ratio) == (100_000, 100_000, 0.75)
    assert (s.cool_down_threshold, s.alpha_cool, s.cool_down_mode) == (50, 0.01, "cumulative")
    assert (s.update_schedule, s.learning_starts) == ("episode", 1000)
    c = a.curriculum
    assert (c.pam.initial_radius_km, c.pam.final_radius_km, c.pam.step_km, c.pam.n_required) == (2.0, 0.1, 0.1, 5)
    assert (c.mtcm.initial_distance_km, c.mtcm.final_distance_km, c.mtcm.n_required) == (3.5, 2.4, 10)
    assert (c.mtcm.initial_angle_deg, c.mtcm.final_angle_deg, c.mtcm.angle_step_deg) == (45.0, 12.0, 3.0)


def test_the_methods_offered_and_the_legacy_names():
    assert PAPER_METHODS == ("ppo", "sac", "sac-p", "sac-pc", "sesac")
    assert METHODS == (*PAPER_METHODS, "sesac-tuned") and DEFAULT_METHOD == "sesac-tuned"
    assert LEGACY_METHODS == tuple(f"sesac-plus{n}" for n in ("", 2, 3, 4, 5, 6))
    assert set(PRESETS) == set(ALL_METHODS)
    # Each preset is one complete value per mission; the paper's five fly the paper's environment.
    for name in PAPER_METHODS:
        p = get_preset(name)
        assert p.pam.agent == p.mtcm.agent and p.pam.env == p.mtcm.env == EnvConfig()


def test_presets_are_one_config_with_parts_switched_on():
    flags = {m: (p.algorithm, p.positive_buffer, p.cool_down_alpha, p.stepwise_curriculum) for m in ALL_METHODS
             for p in [preset(m)]}
    ours = ("sac", True, True, True)
    assert flags == {
        "ppo": ("ppo", False, False, False),
        "sac": ("sac", False, False, False),
        "sac-p": ("sac", True, False, False),
        "sac-pc": ("sac", True, True, False),
        "sesac": ours, "sesac-tuned": ours,
        "sesac-plus": ours, "sesac-plus2": ours, "sesac-plus3": ours, "sesac-plus4": ours, "sesac-plus5": ours,
        "sesac-plus6": ours,
    }
    assert all(isinstance(preset(m, mission), AgentConfig) for m in ALL_METHODS for mission in ("pam", "mtcm"))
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
    # ... and, on MTCM only, the streak cone reward: in its mtcm value.
    streak = ("sesac-plus2", "sesac-plus3", "sesac-plus4", "sesac-plus5")
    assert all(get_preset(m).mtcm.env == EnvConfig(mtcm_cone_reward="streak") for m in streak)
    assert all(get_preset(m).setup(mission).env == EnvConfig()
               for m in ALL_METHODS for mission in ("pam", "mtcm")
               if not ((m in streak or m in ("sesac-plus6", "sesac-tuned")) and mission == "mtcm"))
    # sesac-plus3 is sesac-plus2 with the whole-run replay and two gradient steps per step: the
    # settings of the results/screen-utd runs, made with flags.
    plus3 = preset("sesac-plus3")
    assert (plus3.sac.replay_capacity, plus3.sac.updates_per_step) == (600_000, 2)
    assert dataclasses.replace(plus3, sac=dataclasses.replace(plus3.sac, replay_capacity=100_000, updates_per_step=1)) == plus2
    for mission in ("pam", "mtcm"):
        flags = TrainConfig.of(mission, "sesac-plus2", {"agent.sac.replay_capacity": 600_000, "agent.sac.updates_per_step": 2})
        ours = TrainConfig.of(mission, "sesac-plus3")
        assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    # sesac-plus4 is sesac-plus3 with the averaged actor (W = 0.1) as the final policy.
    plus4 = preset("sesac-plus4")
    assert (plus4.sac.actor_average, plus3.sac.actor_average) == (0.1, None)
    assert dataclasses.replace(plus4, sac=dataclasses.replace(plus4.sac, actor_average=None)) == plus3
    for mission in ("pam", "mtcm"):
        flags = TrainConfig.of(mission, "sesac-plus3", {"agent.sac.actor_average": 0.1})
        ours = TrainConfig.of(mission, "sesac-plus4")
        assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    # sesac-plus5 is sesac-plus4 with mirrored batches and a ceiling on the Bellman target.
    plus5 = preset("sesac-plus5")
    assert (plus5.sac.mirror, plus5.sac.q_target_max, plus4.sac.mirror, plus4.sac.q_target_max) == (0.5, 1000.0, 0.0, None)
    assert dataclasses.replace(plus5, sac=dataclasses.replace(plus5.sac, mirror=0.0, q_target_max=None)) == plus4
    for mission in ("pam", "mtcm"):
        flags = TrainConfig.of(mission, "sesac-plus4", {"agent.sac.mirror": 0.5, "agent.sac.q_target_max": 1000})
        ours = TrainConfig.of(mission, "sesac-plus5")
        assert flags.agent == ours.agent and flags.env_settings == ours.env_settings


def test_sesac_tuned_is_sesac_plus6_value_for_value():
    # sesac-plus6 is an alias: the same setups under the old name.
    assert dataclasses.replace(get_preset("sesac-plus6"), name="sesac-tuned") == get_preset("sesac-tuned")
    # PAM: sesac-plus4's learner in the paper's environment.
    tuned = get_preset("sesac-tuned")
    assert tuned.pam.agent == preset("sesac-plus4") and tuned.pam.env == EnvConfig()
    flags, ours = TrainConfig.of("pam", "sesac-plus4"), TrainConfig.of("pam", "sesac-tuned")
    assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    # MTCM: the settings of the results/screen-conehold runs, made with flags on sesac-plus4.
    flags = TrainConfig.of("mtcm", "sesac-plus4", {
        "agent.sac.mirror": 0.5, "agent.sac.q_target_max": 12000, "env.mtcm_success_ends": False,
        "env.mtcm_cone_reward": "every", "env.max_time_s": 120})
    ours = TrainConfig.of("mtcm", "sesac-tuned")
    assert flags.agent == ours.agent and flags.env_settings == ours.env_settings
    assert (ours.agent.sac.mirror, ours.agent.sac.q_target_max, ours.env_settings["success_ends"]) == (0.5, 12000.0, False)


def test_a_method_brings_its_mdp_reading_and_a_command_changes_it():
    assert TrainConfig.of("mtcm", "sesac-plus2").env.mtcm_cone_reward == "streak"
    assert TrainConfig.of("mtcm", "sesac-plus2", {"env.mtcm_cone_reward": "every"}).env.mtcm_cone_reward == "every"
    assert TrainConfig.of("mtcm", "sesac-plus").env.mtcm_cone_reward == "every"
    assert TrainConfig.of("pam", "sesac-plus2").env.mtcm_cone_reward == "every"  # PAM has no cone
    cfg = parse("--mission", "mtcm", "--method", "sesac-plus2")
    assert cfg.env_settings["cone_reward"] == "streak"
    assert dataclasses.replace(cfg, seed=3).env.mtcm_cone_reward == "streak"


def test_sesac_tuned_on_mtcm_and_a_command_that_changes_it():
    cfg = parse("--mission", "mtcm")
    assert cfg.method == "sesac-tuned"
    assert (cfg.env.mtcm_success_ends, cfg.env.mtcm_cone_reward, cfg.env.max_time_s) == (False, "every", 120.0)
    assert (cfg.agent.sac.mirror, cfg.agent.sac.q_target_max) == (0.5, 12000.0)
    given = parse("--mission", "mtcm", "--env.max-time-s", "180", "--agent.sac.mirror", "0",
                  "--agent.sac.q-target-max", "1000", "--env.mtcm-success-ends")
    assert (given.env.max_time_s, given.agent.sac.mirror, given.agent.sac.q_target_max) == (180.0, 0.0, 1000.0)
    assert given.env.mtcm_success_ends is True
    assert dataclasses.replace(cfg, seed=3).env_settings == cfg.env_settings
    # A streak needs a success that ends the episode: the conflict is named, not flown.
    with pytest.raises(UsageError, match="--env.mtcm-cone-reward"):
        parse("--mission", "mtcm", "--env.mtcm-cone-reward", "streak")
    # On PAM: sesac-plus4's learner, the mission's own limit.
    pam = parse("--mission", "pam")
    assert (pam.env.mtcm_success_ends, pam.env.max_time_s, pam.agent.sac.mirror, pam.agent.sac.q_target_max) == (
        True, None, 0.0, None)


def test_unknown_preset_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown method 'sac-x'.*sesac-tuned"):
        preset("sac-x")
    with pytest.raises(UsageError, match="--method must be one of ppo, sac, sac-p, sac-pc, sesac, sesac-tuned, got"):
        parse("--method", "sac-x")


def test_configs_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        SACConfig().tau = 0.1  # type: ignore[misc]


def test_the_short_help_fits_a_terminal_and_names_only_the_methods_offered(capsys):
    for argv in ([], ["--mission", "mtcm"], ["--method", "ppo"]):
        text = train_help(*argv[1:]) if argv else train_help()
        lines = text.splitlines()
        assert len(lines) <= 80 and max(map(len, lines)) <= 80
        assert "sesac-plus" not in text
        assert all(m in text for m in METHODS) and "--help-all" in text
        assert "--agent.sac.tau" in text and "--env.starts" in text
    with pytest.raises(SystemExit) as exit_:
        parse("--help")
    assert exit_.value.code == 0 and capsys.readouterr().out.strip() == train_help().strip()


def test_help_all_is_tyros_page_with_the_methods_values(capsys):
    with pytest.raises(SystemExit) as exit_:
        parse("--mission", "mtcm", "--method", "sesac-tuned", "--help-all")
    text = " ".join(capsys.readouterr().out.split())
    assert exit_.value.code == 0
    for phrase in ("Run folder", "--agent.sac.tau", "--env.max-time-s", "--agent.curriculum.mtcm.window",
                   "Share of each batch from the positive buffer", "(default: 120.0)", "(default: 0.005)"):
        assert phrase in text, phrase


def test_an_old_flat_option_is_one_line_with_its_new_name():
    for old, new in (("--tau", "--agent.sac.tau"), ("--starts", "--env.starts"), ("--ppo-n-steps", "--agent.ppo.n-steps"),
                     ("--learning-starts", "--agent.sac.learning-starts"), ("--gamma", "--agent.gamma"),
                     ("--no-mtcm-success-ends", "--env.no-mtcm-success-ends"),
                     ("--encoder-channels", "--agent.network.encoder-channels"),
                     ("--curriculum-window", "--agent.curriculum.pam.window or --agent.curriculum.mtcm.window")):
        with pytest.raises(UsageError, match=f"did you mean {new}\\?"):
            parse(old, "1")
    with pytest.raises(UsageError, match="--tau=1e-3 is an option|--tau is an option"):
        parse("--tau=1e-3")


def test_train_command_parses_run_and_section_options():
    cfg = parse("--mission", "mtcm", "--method", "sac-p", "--episodes", "3", "--seed", "2", "--out", "x",
                "--agent.sac.positive-ratio", "0.5", "--agent.sac.update-schedule", "step")
    assert (cfg.mission, cfg.method, cfg.episodes, cfg.seed, cfg.out, cfg.agent.sac.update_schedule) == (
        "mtcm", "sac-p", 3, 2, Path("x"), "step")
    assert cfg.agent.sac.positive_ratio == 0.5 and cfg.agent.positive_buffer
    # Without a section option the sections are the method's, exactly.
    plain = parse("--method", "sac", "--episodes", "3")
    assert plain == TrainConfig.of("pam", "sac", episodes=3)
    assert plain.agent.sac.positive_ratio == 0.75
    replay = TrainConfig.of("pam", "sesac-plus2", {"agent.sac.replay_capacity": 600_000}).agent.sac
    assert (replay.replay_capacity, replay.positive_capacity) == (600_000, 100_000)
    assert TrainConfig.of("pam", "sesac-plus2", {"agent.sac.updates_per_step": 2}).agent.sac.updates_per_step == 2
    assert TrainConfig.of("pam", "sesac-plus2").agent.sac.updates_per_step == 1
    with pytest.raises(ValueError, match="no setting 'taux'"):
        TrainConfig.of("pam", "sac", {"agent.sac.taux": 1.0})


def test_train_config_validation():
    with pytest.raises(ValueError, match="episodes"):
        TrainConfig.of(episodes=0)
    with pytest.raises(ValueError, match="--agent.positive-buffer must be False, the method's"):
        TrainConfig.of("pam", "sac", {"agent.positive_buffer": True})
    with pytest.raises(TypeError):
        TrainConfig(mission="pam", method="sac")  # type: ignore[call-arg]  (no sections: use TrainConfig.of)


def test_positive_min_size_and_alpha_max_are_checked_options():
    assert TrainConfig.of("pam", "sesac-plus4").agent.sac.positive_min_size is None
    assert TrainConfig.of("pam", "sesac-plus4").agent.sac.alpha_max is None
    cfg = parse("--method", "sesac-plus4", "--agent.sac.positive-min-size", "2000", "--agent.sac.alpha-max", "1")
    assert cfg.agent.sac.positive_min_size == 2000 and cfg.agent.sac.alpha_max == 1.0
    with pytest.raises(ValueError, match="--agent.sac.positive-min-size must be at least 1"):
        TrainConfig.of("pam", "sesac", {"agent.sac.positive_min_size": 0})
    with pytest.raises(ValueError, match="--agent.sac.positive-min-size.*positive buffer"):
        TrainConfig.of("pam", "sac", {"agent.sac.positive_min_size": 2000})
    with pytest.raises(ValueError, match="--agent.sac.positive-min-size must be at most the positive buffer's 100000 slots"):
        TrainConfig.of("pam", "sesac", {"agent.sac.positive_min_size": 100_001})
    with pytest.raises(ValueError, match="--agent.sac.alpha-max must be a positive number"):
        TrainConfig.of("pam", "sesac", {"agent.sac.alpha_max": 0.0})
    with pytest.raises(ValueError, match="--agent.sac.alpha-max.*SAC-family"):
        TrainConfig.of("pam", "ppo", {"agent.sac.alpha_max": 1.0})


def test_q_target_max_is_a_checked_option_of_the_sac_family():
    assert TrainConfig.of("pam", "sesac-plus4").agent.sac.q_target_max is None
    assert parse("--method", "sesac-plus4", "--agent.sac.q-target-max", "1000").agent.sac.q_target_max == 1000.0
    with pytest.raises(ValueError, match="--agent.sac.q-target-max must be a finite number"):
        TrainConfig.of("pam", "sesac", {"agent.sac.q_target_max": float("inf")})
    with pytest.raises(ValueError, match="--agent.sac.q-target-max.*SAC-family"):
        TrainConfig.of("pam", "ppo", {"agent.sac.q_target_max": 1000.0})


def test_encoder_init_reaches_the_network_and_needs_an_encoder():
    assert TrainConfig.of("pam", "sesac-plus4").agent.network.encoder_init == "mean"
    cfg = parse("--method", "sesac-plus4", "--agent.network.encoder-init", "newest")
    assert cfg.agent.network.encoder_init == "newest" and cfg.agent.network.encoder_channels == 1
    assert TrainConfig.of("pam", "ppo", {"agent.network.encoder_init": "newest"}).agent.network.encoder_init == "newest"
    with pytest.raises(ValueError, match="--agent.network.encoder-init must be mean with --agent.network.encoder-channels 0"):
        TrainConfig.of("pam", "sesac", {"agent.network.encoder_init": "newest", "agent.network.encoder_channels": 0})
    zero = TrainConfig.of("pam", "sesac", {"agent.network.encoder_init": "mean", "agent.network.encoder_channels": 0})
    assert zero.agent.network.encoder_channels == 0


def test_mirror_is_a_probability_of_the_sac_family():
    assert TrainConfig.of("pam", "sesac-plus4").agent.sac.mirror == 0.0
    assert parse("--method", "sesac-plus4", "--agent.sac.mirror", "0.5").agent.sac.mirror == 0.5
    with pytest.raises(ValueError, match=r"--agent.sac.mirror must be in \[0, 1\]"):
        TrainConfig.of("pam", "sesac-plus4", {"agent.sac.mirror": 1.5})
    with pytest.raises(ValueError, match="--agent.sac.mirror.*SAC-family"):
        TrainConfig.of("pam", "ppo", {"agent.sac.mirror": 0.5})


def test_curriculum_windows():
    cfg = parse("--method", "sesac", "--agent.curriculum.pam.window", "10", "--agent.curriculum.mtcm.window", "12")
    assert (cfg.agent.curriculum.pam.window, cfg.agent.curriculum.mtcm.window) == (10, 12)
    assert TrainConfig.of("pam", "sesac").agent.curriculum.pam.window is None  # the paper: N in a row
    with pytest.raises(ValueError, match=r"--agent.curriculum.mtcm.window must be at least the curriculum's N \(10\)"):
        TrainConfig.of("mtcm", "sesac", {"agent.curriculum.mtcm.window": 9})


def test_mdp_options_reach_the_agent_and_the_env():
    cfg = parse("--mission", "mtcm", "--method", "sesac", "--agent.reward-scale", "0.1", "--agent.shaping-scale", "10",
                "--env.angle-encoding", "sincos", "--env.distance-encoding", "symlog", "--env.mtcm-aspect-angle", "2d",
                "--env.no-mtcm-success-ends", "--env.max-time-s", "300")
    assert (cfg.agent.reward_scale, cfg.agent.shaping_scale) == (0.1, 10.0)
    assert cfg.env_settings == dict(agent_hz=5, sim_hz=120, aircraft="f16", starts="nominal", wind="none",
                                    angle_encoding="sincos", distance_encoding="symlog", aspect_angle="2d",
                                    success_ends=False, cone_reward="every",
                                    max_time_s=300.0)
    streak = parse("--mission", "mtcm", "--method", "sesac", "--env.mtcm-cone-reward", "streak")
    assert streak.env_settings["cone_reward"] == "streak"
    pam = parse("--mission", "pam", "--env.pam-overshoot", "passed", "--method", "ppo", "--agent.reward-scale", "2")
    assert pam.env_settings["overshoot"] == "passed" and "max_time_s" not in pam.env_settings
    assert pam.agent.reward_scale == 2.0 and pam.agent.shaping_scale == 1.0  # PPO's learner too
    # The defaults: the paper's rewards, our readings, the missions' time limits.
    default = TrainConfig.of()
    assert (default.agent.reward_scale, default.agent.shaping_scale) == (1.0, 1.0)
    assert default.env_settings == dict(agent_hz=5, sim_hz=120, aircraft="f16", starts="nominal", wind="none",
                                        angle_encoding="raw", distance_encoding="linear", overshoot="aa")


def test_a_long_time_limit_must_fit_the_buffers():
    limit = {"env.max_time_s": 19_999.8}
    assert TrainConfig.of("pam", "sesac", limit).env.max_time_s == 19_999.8  # 99,999 steps + 1 slot = 1e5
    with pytest.raises(ValueError, match="--env.max-time-s must be at most 19999.8 s at 5 Hz"):
        TrainConfig.of("pam", "sesac", {"env.max_time_s": 20_000.0})
    assert TrainConfig.of("pam", "ppo", {"env.max_time_s": 20_000.0}).env.max_time_s == 20_000.0  # PPO keeps no buffer
    # sesac-tuned keeps the whole run (6e5 slots): two hours fit.
    assert TrainConfig.of("pam", "sesac-tuned", {"env.max_time_s": 7200.0}).env.max_time_s == 7200.0


def test_the_spellings_the_readme_uses_parse():
    cfg = parse("--mission", "mtcm", "--method", "sesac", "--env.starts", "randomized", "--env.wind", "light",
                "--env.max-time-s", "150", "--env.no-mtcm-success-ends", "--agent.gamma", "0.98",
                "--agent.sac.tau", "5e-3", "--agent.sac.critic-lr", "3e-4", "--agent.sac.replay-capacity", "600000",
                "--agent.sac.updates-per-step", "2", "--agent.sac.actor-average", "0.1", "--agent.sac.mirror", "0.5",
                "--agent.sac.relabel", "--agent.sac.q-target-max", "12000", "--agent.sac.learning-starts", "500",
                "--agent.network.encoder-channels", "2", "--agent.curriculum.pam.window", "10",
                "--agent.curriculum.mtcm.window", "20")
    sac = cfg.agent.sac
    assert (cfg.env.starts, cfg.env.wind, cfg.env.max_time_s, cfg.env.mtcm_success_ends) == ("randomized", "light", 150.0, False)
    assert (cfg.agent.gamma, sac.tau, sac.critic_lr, sac.replay_capacity, sac.updates_per_step) == (0.98, 5e-3, 3e-4, 600_000, 2)
    assert (sac.actor_average, sac.mirror, sac.relabel, sac.q_target_max, sac.learning_starts) == (0.1, 0.5, True, 12000.0, 500)
    assert cfg.agent.network.encoder_channels == 2
    assert (cfg.agent.curriculum.pam.window, cfg.agent.curriculum.mtcm.window) == (10, 20)
    assert parse("--method", "ppo", "--agent.ppo.n-steps", "256").agent.ppo.n_steps == 256
