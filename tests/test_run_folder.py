"""The run folder: reading config.yaml of every version, its one reader's errors."""

from __future__ import annotations

import pytest
import yaml

from sesac.config import TrainConfig
from sesac.run_folder import ConfigMismatchError, check_config, config_value, load_train_config, read_config, write_config


def test_config_value_searches_sections_and_skips_unset_overrides():
    cfg = {"mission": "pam", "success_score": None, "agent": {"success_score": 490.0, "sac": {"tau": 1e-4}}}
    assert config_value(cfg, "mission") == "pam"
    assert config_value(cfg, "success_score") == 490.0
    assert config_value(cfg, "tau") == 1e-4
    assert config_value(cfg, "nothing") is None


def test_config_yaml_records_no_path_and_one_that_does_still_resumes(tmp_path):
    cfg = TrainConfig(method="sac-p", episodes=3, out=tmp_path / "run")
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    assert "out" not in saved and saved["method"] == "sac-p"
    # As every version before wrote it: the folder's path, here one of another machine.
    (cfg.out / "config.yaml").write_text(yaml.safe_dump({**saved, "out": "/elsewhere/run"}, sort_keys=False))
    assert check_config(cfg.out, cfg) == saved
    assert load_train_config(cfg.out) == cfg  # out is where the folder lies


def test_an_unreadable_config_yaml_is_one_error(tmp_path):
    with pytest.raises(ConfigMismatchError, match="cannot read"):
        read_config(tmp_path)
    (tmp_path / "config.yaml").write_text("- a list\n")
    with pytest.raises(ConfigMismatchError, match="not a configuration"):
        read_config(tmp_path)


def test_a_config_yaml_of_the_earlier_layout_still_resumes(tmp_path):
    cfg = TrainConfig(method="sesac", episodes=3, update_schedule="step", curriculum_window=10, out=tmp_path / "run")
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    assert saved["update_schedule"] == "step" and "updates" not in saved
    # The layout of every version before: the mode named updates, the folder's path, and one
    # flat curriculum section, each field prefixed by its mission.
    flat = {f"{m}_{k}": v for m, section in saved["agent"]["curriculum"].items() for k, v in section.items()}
    assert flat["pam_window"] == flat["mtcm_window"] == 10 and flat["mtcm_hold_steps"] == 5
    top = {("updates" if k == "update_schedule" else k): v for k, v in saved.items()}
    old = {**top, "out": str(cfg.out), "agent": {**saved["agent"], "curriculum": flat}}
    (cfg.out / "config.yaml").write_text(yaml.safe_dump(old, sort_keys=False))
    assert read_config(cfg.out) == saved
    assert check_config(cfg.out, cfg) == saved and load_train_config(cfg.out) == cfg


def test_a_config_yaml_without_the_critic_layer_norm_reads_as_made_without_it(tmp_path):
    cfg = TrainConfig(method="sesac-plus", episodes=3, out=tmp_path / "run")
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    assert saved["critic_layer_norm"] is None and saved["agent"]["network"]["critic_layer_norm"] is False
    old = {k: v for k, v in saved.items() if k != "critic_layer_norm"}
    old["agent"] = {**saved["agent"], "network": {k: v for k, v in saved["agent"]["network"].items() if k != "critic_layer_norm"}}
    (cfg.out / "config.yaml").write_text(yaml.safe_dump(old, sort_keys=False))
    assert check_config(cfg.out, cfg) == saved
    with pytest.raises(ConfigMismatchError, match="critic_layer_norm"):
        check_config(cfg.out, TrainConfig(method="sesac-plus", episodes=3, critic_layer_norm=True, out=cfg.out))


MDP_OPTIONS = dict(angle_encoding="sincos", distance_encoding="symlog", mtcm_aspect_angle="2d", mtcm_success_ends=False, max_time_s=240.0,
                   reward_scale=0.1, shaping_scale=10.0)


def test_a_config_yaml_without_the_mdp_options_reads_as_made_without_them(tmp_path):
    cfg = TrainConfig(mission="mtcm", method="sesac-plus", episodes=3, out=tmp_path / "run")
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    top = ("angle_encoding", "pam_overshoot", "mtcm_aspect_angle", "mtcm_success_ends", "max_time_s", "reward_scale",
           "shaping_scale", "mtcm_cone_reward", "distance_encoding")
    assert [saved[k] for k in top] == ["raw", "aa", "3d", True, None, None, None, "every", "linear"]
    assert (saved["agent"]["reward_scale"], saved["agent"]["shaping_scale"]) == (1.0, 1.0)
    # As every run before the options wrote it.
    old = {k: v for k, v in saved.items() if k not in top}
    old["agent"] = {k: v for k, v in saved["agent"].items() if k not in ("reward_scale", "shaping_scale")}
    (cfg.out / "config.yaml").write_text(yaml.safe_dump(old, sort_keys=False))
    assert read_config(cfg.out) == saved
    assert check_config(cfg.out, cfg) == saved and load_train_config(cfg.out) == cfg
    for name, value in {**MDP_OPTIONS, "mtcm_cone_reward": "streak"}.items():
        with pytest.raises(ConfigMismatchError, match=name):
            check_config(cfg.out, TrainConfig(mission="mtcm", method="sesac-plus", episodes=3, out=cfg.out, **{name: value}))


def test_sesac_plus2_round_trips_through_config_yaml_with_the_cone_reward_it_flew(tmp_path):
    cfg = TrainConfig(mission="mtcm", method="sesac-plus2", episodes=3, out=tmp_path / "run")
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    assert saved["mtcm_cone_reward"] == "streak" and saved["agent"]["sac"]["critic_lr"] == 3e-4
    assert (saved["agent"]["curriculum"]["pam"]["window"], saved["agent"]["curriculum"]["mtcm"]["window"]) == (10, 20)
    assert load_train_config(cfg.out) == cfg and check_config(cfg.out, cfg) == saved
    # The same command resumes it; the paper's cone reward, asked for, is another run.
    assert check_config(cfg.out, TrainConfig(mission="mtcm", method="sesac-plus2", episodes=3, out=cfg.out)) == saved
    with pytest.raises(ConfigMismatchError, match="mtcm_cone_reward"):
        check_config(cfg.out, TrainConfig(mission="mtcm", method="sesac-plus2", episodes=3, out=cfg.out,
                                          mtcm_cone_reward="every"))


def test_sesac_plus4_round_trips_through_config_yaml_with_its_averaged_actor(tmp_path):
    cfg = TrainConfig(mission="pam", method="sesac-plus4", episodes=3, out=tmp_path / "run")
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    assert saved["method"] == "sesac-plus4" and saved["actor_average"] is None
    assert (saved["agent"]["sac"]["actor_average"], saved["agent"]["sac"]["updates_per_step"]) == (0.1, 2)
    assert load_train_config(cfg.out) == cfg and check_config(cfg.out, cfg) == saved
    # sesac-plus3 with the same average set by flag learns the same, but is another command.
    with pytest.raises(ConfigMismatchError, match="method"):
        check_config(cfg.out, TrainConfig(mission="pam", method="sesac-plus3", actor_average=0.1, episodes=3, out=cfg.out))


def test_sesac_plus5_round_trips_through_config_yaml_with_its_mirror_and_ceiling(tmp_path):
    cfg = TrainConfig(mission="mtcm", method="sesac-plus5", episodes=3, out=tmp_path / "run")
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    assert saved["method"] == "sesac-plus5" and saved["mirror"] is None and saved["q_target_max"] is None
    assert (saved["agent"]["sac"]["mirror"], saved["agent"]["sac"]["q_target_max"]) == (0.5, 1000.0)
    assert saved["mtcm_cone_reward"] == "streak"
    assert load_train_config(cfg.out) == cfg and check_config(cfg.out, cfg) == saved
    # sesac-plus4 with the same two settings by flag learns the same, but is another command.
    with pytest.raises(ConfigMismatchError, match="method"):
        check_config(cfg.out, TrainConfig(mission="mtcm", method="sesac-plus4", mirror=0.5, q_target_max=1000,
                                          episodes=3, out=cfg.out))


def test_sesac_plus6_round_trips_through_config_yaml_with_its_mtcm_settings(tmp_path):
    from sesac.rollout import make_env

    cfg = TrainConfig(mission="mtcm", method="sesac-plus6", episodes=3, out=tmp_path / "run")
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    # What it set on MTCM is recorded as flown, like a command's own values.
    assert (saved["method"], saved["mirror"], saved["q_target_max"], saved["max_time_s"]) == ("sesac-plus6", 0.5, 12000.0, 120.0)
    assert (saved["mtcm_success_ends"], saved["mtcm_cone_reward"]) == (False, "every")
    loaded = load_train_config(cfg.out)
    assert loaded == cfg and check_config(cfg.out, cfg) == saved
    config = make_env(loaded).unwrapped.config  # what `sesac evaluate` flies its policy in
    assert (config.success_ends, config.cone_reward, config.max_time_s) == (False, "every", 120.0)
    # sesac-plus4 with the same settings by flag learns the same, but is another command.
    with pytest.raises(ConfigMismatchError, match="method"):
        check_config(cfg.out, TrainConfig(mission="mtcm", method="sesac-plus4", mirror=0.5, q_target_max=12000,
                                          mtcm_success_ends=False, mtcm_cone_reward="every", max_time_s=120, episodes=3,
                                          out=cfg.out))


def test_the_mdp_options_are_recorded_and_the_run_resumes_with_them(tmp_path):
    from sesac.rollout import make_env

    cfg = TrainConfig(mission="mtcm", method="sesac", episodes=3, out=tmp_path / "run", **MDP_OPTIONS)
    cfg.out.mkdir()
    write_config(cfg.out, cfg)
    loaded = load_train_config(cfg.out)
    assert loaded == cfg and check_config(cfg.out, loaded)
    assert (loaded.agent.reward_scale, loaded.agent.shaping_scale) == (0.1, 10.0)
    env = make_env(loaded)  # what `sesac evaluate` flies the run's policy in
    config = env.unwrapped.config
    assert env.observation_space.shape == (15, 21)
    assert (config.angle_encoding, config.aspect_angle, config.success_ends, config.max_time_s) == ("sincos", "2d", False, 240.0)
    assert config.distance_encoding == "symlog"
    env.close()
    pam = TrainConfig(mission="pam", episodes=3, out=tmp_path / "pam", pam_overshoot="passed", max_time_s=600.0)
    pam.out.mkdir()
    write_config(pam.out, pam)
    env = make_env(load_train_config(pam.out))
    assert (env.unwrapped.config.overshoot, env.unwrapped.config.max_time_s) == ("passed", 600.0)
    env.close()


def test_every_committed_run_compares_equal_to_the_configuration_it_reads_as():
    from pathlib import Path

    results = Path(__file__).parents[1] / "results"
    if not results.is_dir():
        pytest.skip("no results/ folder beside the tests (not a clone of the repository)")
    folders = sorted(p.parent for p in results.rglob("config.yaml"))
    assert len(folders) >= 20
    for run in folders:
        cfg = load_train_config(run)
        assert check_config(run, cfg) == read_config(run), run
