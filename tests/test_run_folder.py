"""The run folder: reading config.yaml of every version, its one reader's errors."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from sesac.options import FLAT_NAMES
from sesac.run_folder import (
    CONFIG_VERSION, ConfigMismatchError, check_config, config_value, load_train_config, read_config, write_config,
)
from sesac.train_config import TrainConfig

RESULTS = Path(__file__).parents[1] / "results"


def _written(cfg: TrainConfig) -> dict:
    cfg.out.mkdir(parents=True)
    write_config(cfg.out, cfg)
    return yaml.safe_load((cfg.out / "config.yaml").read_text())


def _flat(saved: dict) -> dict:
    """``saved`` (version 2) in the flat layout every version before wrote: the run's, the
    environment's settings and the (here unset) overrides at the top, the resolved learner in
    ``agent``, the update schedule and learning start at the top too."""
    flat = {k: v for k, v in saved.items() if k not in ("version", "env", "agent")}
    flat.update({k: v for k, v in saved["env"].items() if k in FLAT_NAMES})  # (a newer setting: none)
    sac = dict(saved["agent"]["sac"])
    flat["update_schedule"], flat["learning_starts"] = sac.pop("update_schedule"), sac.pop("learning_starts")
    flat.update({k: None for k in FLAT_NAMES if k not in flat})
    return flat | {"agent": {**saved["agent"], "sac": sac}}


def test_config_value_searches_sections_and_skips_unset_values():
    cfg = {"mission": "pam", "success_score": None, "agent": {"success_score": 490.0, "sac": {"tau": 1e-4}}}
    assert config_value(cfg, "mission") == "pam"
    assert config_value(cfg, "success_score") == 490.0
    assert config_value(cfg, "tau") == 1e-4
    assert config_value(cfg, "nothing") is None


def test_config_yaml_is_nested_with_a_version_and_no_path(tmp_path):
    cfg = TrainConfig.of("pam", "sac-p", episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    assert list(saved)[:3] == ["version", "mission", "method"] and saved["version"] == CONFIG_VERSION == 2
    assert "out" not in saved and saved["method"] == "sac-p"
    assert saved["env"]["starts"] == "nominal" and saved["agent"]["sac"]["learning_starts"] == 1000
    assert "tau" not in saved and saved["agent"]["sac"]["tau"] == 1e-4  # τ once
    assert load_train_config(cfg.out) == cfg and check_config(cfg.out, cfg) == saved
    # As every version before wrote it: the folder's path, here one of another machine.
    (cfg.out / "config.yaml").write_text(yaml.safe_dump({**_flat(saved), "out": "/elsewhere/run"}, sort_keys=False))
    assert check_config(cfg.out, cfg) == saved
    assert load_train_config(cfg.out) == cfg  # out is where the folder lies


def test_a_config_yaml_of_a_newer_version_is_one_error(tmp_path):
    cfg = TrainConfig.of("pam", "sac", episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    (cfg.out / "config.yaml").write_text(yaml.safe_dump({**saved, "version": 3}, sort_keys=False))
    with pytest.raises(ConfigMismatchError, match="version 3, newer than this sesac reads") as err:
        read_config(cfg.out)
    assert "\n" not in str(err.value)


def test_an_unreadable_config_yaml_is_one_error(tmp_path):
    with pytest.raises(ConfigMismatchError, match="cannot read"):
        read_config(tmp_path)
    (tmp_path / "config.yaml").write_text("- a list\n")
    with pytest.raises(ConfigMismatchError, match="not a configuration"):
        read_config(tmp_path)


def test_a_config_yaml_of_the_earliest_layout_still_resumes(tmp_path):
    changes = {"agent.sac.update_schedule": "step", "agent.curriculum.pam.window": 10, "agent.curriculum.mtcm.window": 10}
    cfg = TrainConfig.of("pam", "sesac", changes, episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    assert saved["agent"]["sac"]["update_schedule"] == "step"
    # The layout of the first versions: the mode named updates, the folder's path, and one
    # flat curriculum section, each field prefixed by its mission.
    flat = _flat(saved)
    curriculum = {f"{m}_{k}": v for m, section in saved["agent"]["curriculum"].items() for k, v in section.items()}
    assert curriculum["pam_window"] == curriculum["mtcm_window"] == 10 and curriculum["mtcm_hold_steps"] == 5
    top = {("updates" if k == "update_schedule" else k): v for k, v in flat.items()}
    old = {**top, "out": str(cfg.out), "curriculum_window": 10, "agent": {**flat["agent"], "curriculum": curriculum}}
    (cfg.out / "config.yaml").write_text(yaml.safe_dump(old, sort_keys=False))
    assert read_config(cfg.out) == saved
    assert check_config(cfg.out, cfg) == saved and load_train_config(cfg.out) == cfg


def test_a_config_yaml_without_the_critic_layer_norm_reads_as_made_without_it(tmp_path):
    cfg = TrainConfig.of("pam", "sesac-plus", episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    flat = _flat(saved)
    assert flat["critic_layer_norm"] is None and saved["agent"]["network"]["critic_layer_norm"] is False
    old = {k: v for k, v in flat.items() if k != "critic_layer_norm"}
    old["agent"] = {**flat["agent"], "network": {k: v for k, v in flat["agent"]["network"].items() if k != "critic_layer_norm"}}
    (cfg.out / "config.yaml").write_text(yaml.safe_dump(old, sort_keys=False))
    assert check_config(cfg.out, cfg) == saved
    with pytest.raises(ConfigMismatchError, match="agent.network.critic_layer_norm"):
        check_config(cfg.out, TrainConfig.of("pam", "sesac-plus", {"agent.network.critic_layer_norm": True}, episodes=3,
                                             out=cfg.out))


MDP_OPTIONS = {"env.angle_encoding": "sincos", "env.distance_encoding": "symlog", "env.mtcm_aspect_angle": "2d",
               "env.mtcm_success_ends": False, "env.max_time_s": 240.0, "agent.reward_scale": 0.1,
               "agent.shaping_scale": 10.0}


def test_a_config_yaml_without_the_mdp_options_reads_as_made_without_them(tmp_path):
    cfg = TrainConfig.of("mtcm", "sesac-plus", episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    flat = _flat(saved)
    top = ("angle_encoding", "pam_overshoot", "mtcm_aspect_angle", "mtcm_success_ends", "max_time_s", "reward_scale",
           "shaping_scale", "mtcm_cone_reward", "distance_encoding")
    assert [flat[k] for k in top] == ["raw", "aa", "3d", True, None, None, None, "every", "linear"]
    assert (saved["agent"]["reward_scale"], saved["agent"]["shaping_scale"]) == (1.0, 1.0)
    # As every run before the options wrote it.
    old = {k: v for k, v in flat.items() if k not in top}
    old["agent"] = {k: v for k, v in flat["agent"].items() if k not in ("reward_scale", "shaping_scale")}
    (cfg.out / "config.yaml").write_text(yaml.safe_dump(old, sort_keys=False))
    assert read_config(cfg.out) == saved
    assert check_config(cfg.out, cfg) == saved and load_train_config(cfg.out) == cfg
    for path, value in {**MDP_OPTIONS, "env.mtcm_cone_reward": "streak"}.items():
        with pytest.raises(ConfigMismatchError, match=path):
            check_config(cfg.out, TrainConfig.of("mtcm", "sesac-plus", {path: value}, episodes=3, out=cfg.out))


def test_sesac_plus2_round_trips_through_config_yaml_with_the_cone_reward_it_flew(tmp_path):
    cfg = TrainConfig.of("mtcm", "sesac-plus2", episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    assert saved["env"]["mtcm_cone_reward"] == "streak" and saved["agent"]["sac"]["critic_lr"] == 3e-4
    assert (saved["agent"]["curriculum"]["pam"]["window"], saved["agent"]["curriculum"]["mtcm"]["window"]) == (10, 20)
    assert load_train_config(cfg.out) == cfg and check_config(cfg.out, cfg) == saved
    # The same command resumes it; the paper's cone reward, asked for, is another run.
    assert check_config(cfg.out, TrainConfig.of("mtcm", "sesac-plus2", episodes=3, out=cfg.out)) == saved
    with pytest.raises(ConfigMismatchError, match="env.mtcm_cone_reward"):
        check_config(cfg.out, TrainConfig.of("mtcm", "sesac-plus2", {"env.mtcm_cone_reward": "every"}, episodes=3,
                                             out=cfg.out))


def test_sesac_plus4_round_trips_through_config_yaml_with_its_averaged_actor(tmp_path):
    cfg = TrainConfig.of("pam", "sesac-plus4", episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    assert saved["method"] == "sesac-plus4"
    assert (saved["agent"]["sac"]["actor_average"], saved["agent"]["sac"]["updates_per_step"]) == (0.1, 2)
    assert load_train_config(cfg.out) == cfg and check_config(cfg.out, cfg) == saved
    # sesac-plus3 with the same average set by option learns the same, but is another command.
    with pytest.raises(ConfigMismatchError, match="method"):
        check_config(cfg.out, TrainConfig.of("pam", "sesac-plus3", {"agent.sac.actor_average": 0.1}, episodes=3,
                                             out=cfg.out))


def test_sesac_plus5_round_trips_through_config_yaml_with_its_mirror_and_ceiling(tmp_path):
    cfg = TrainConfig.of("mtcm", "sesac-plus5", episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    assert saved["method"] == "sesac-plus5"
    assert (saved["agent"]["sac"]["mirror"], saved["agent"]["sac"]["q_target_max"]) == (0.5, 1000.0)
    assert saved["env"]["mtcm_cone_reward"] == "streak"
    assert load_train_config(cfg.out) == cfg and check_config(cfg.out, cfg) == saved
    with pytest.raises(ConfigMismatchError, match="method"):
        check_config(cfg.out, TrainConfig.of("mtcm", "sesac-plus4", {"agent.sac.mirror": 0.5, "agent.sac.q_target_max": 1000},
                                             episodes=3, out=cfg.out))


@pytest.mark.parametrize("method", ["sesac-tuned", "sesac-plus6"])
def test_sesac_tuned_round_trips_through_config_yaml_with_its_mtcm_settings(tmp_path, method):
    from sesac.rollout import make_env

    cfg = TrainConfig.of("mtcm", method, episodes=3, out=tmp_path / "run")
    saved = _written(cfg)
    # What it sets on MTCM is recorded as flown, like a command's own values.
    assert (saved["method"], saved["agent"]["sac"]["mirror"], saved["agent"]["sac"]["q_target_max"]) == (method, 0.5, 12000.0)
    assert (saved["env"]["mtcm_success_ends"], saved["env"]["mtcm_cone_reward"], saved["env"]["max_time_s"]) == (
        False, "every", 120.0)
    loaded = load_train_config(cfg.out)
    assert loaded == cfg and check_config(cfg.out, cfg) == saved
    config = make_env(loaded).unwrapped.config  # what `sesac evaluate` flies its policy in
    assert (config.success_ends, config.cone_reward, config.max_time_s) == (False, "every", 120.0)
    # The other name of the preset resumes it (config.yaml keeps the name it was made with).
    other = "sesac-plus6" if method == "sesac-tuned" else "sesac-tuned"
    assert check_config(cfg.out, TrainConfig.of("mtcm", other, episodes=3, out=cfg.out)) == saved
    # sesac-plus4 with the same settings by option learns the same, but is another command.
    same = {"agent.sac.mirror": 0.5, "agent.sac.q_target_max": 12000, "env.mtcm_success_ends": False,
            "env.mtcm_cone_reward": "every", "env.max_time_s": 120}
    with pytest.raises(ConfigMismatchError, match="method"):
        check_config(cfg.out, TrainConfig.of("mtcm", "sesac-plus4", same, episodes=3, out=cfg.out))


def test_the_mdp_options_are_recorded_and_the_run_resumes_with_them(tmp_path):
    from sesac.rollout import make_env

    cfg = TrainConfig.of("mtcm", "sesac", MDP_OPTIONS, episodes=3, out=tmp_path / "run")
    _written(cfg)
    loaded = load_train_config(cfg.out)
    assert loaded == cfg and check_config(cfg.out, loaded)
    assert (loaded.agent.reward_scale, loaded.agent.shaping_scale) == (0.1, 10.0)
    env = make_env(loaded)  # what `sesac evaluate` flies the run's policy in
    config = env.unwrapped.config
    assert env.observation_space.shape == (15, 21)
    assert (config.angle_encoding, config.aspect_angle, config.success_ends, config.max_time_s) == ("sincos", "2d", False, 240.0)
    assert config.distance_encoding == "symlog"
    env.close()
    pam = TrainConfig.of("pam", "sesac", {"env.pam_overshoot": "passed", "env.max_time_s": 600.0}, episodes=3,
                         out=tmp_path / "pam")
    _written(pam)
    env = make_env(load_train_config(pam.out))
    assert (env.unwrapped.config.overshoot, env.unwrapped.config.max_time_s) == ("passed", 600.0)
    env.close()


def _committed_runs() -> list[Path]:
    if not RESULTS.is_dir():
        pytest.skip("no results/ folder beside the tests (not a clone of the repository)")
    return sorted(p.parent for p in RESULTS.rglob("config.yaml"))


def test_every_committed_config_yaml_loads_and_compares_equal_to_what_it_reads_as():
    folders = _committed_runs()
    assert len(folders) >= 20
    for run in folders:
        cfg = load_train_config(run)
        assert check_config(run, cfg) == read_config(run), run
        # Written again, the same configuration reads back.
        assert read_config(run)["version"] == CONFIG_VERSION


def test_every_grid_run_is_its_preset_and_the_grids_tau_and_its_policy_loads():
    from sesac.evaluation import load_policy
    from sesac.experiments.layout import same_as_method

    grids = {"grid": None, "grid-tau": 5e-3}
    runs = [(g, p) for g in grids for p in sorted((RESULTS / g).glob("*/*/seed*")) if (p / "config.yaml").is_file()]
    if not runs:
        pytest.skip("no committed grid runs")
    assert len(runs) >= 40
    for grid, run in runs:
        mission, method, seed = run.parts[-3], run.parts[-2], int(run.name[4:])
        cfg = load_train_config(run)
        tau = grids[grid]
        changes = {"agent.sac.tau": tau} if tau is not None and cfg.agent.algorithm == "sac" else {}
        made = TrainConfig.of(mission, method, changes, episodes=cfg.episodes, seed=seed, out=run, progress=False)
        # A run made with an earlier preset and options that its folder's method was later made of
        # records that preset's name (grid-tau's sesac-plus6 runs are sesac-plus4 with options).
        assert cfg.method == method or same_as_method(run, method), run
        assert cfg == dataclasses.replace(made, method=cfg.method), run
        features = 18 if cfg.env.angle_encoding == "raw" else 21
        _, params = load_policy(run, (15, features), 4)  # the network its config.yaml describes
        assert params, run
