"""The grid folder's layout: grid.json, run discovery and the identity of a run's config."""

from __future__ import annotations

import json

import pytest
import yaml

from sesac.experiments.layout import (
    GridError,
    MissionGrid,
    check_run_identity,
    same_as_method,
    discover_runs,
    read_grid_file,
    run_dir,
    write_grid_file,
)


def test_grid_file_round_trip_and_version(tmp_path):
    assert read_grid_file(tmp_path) == {}
    grids = {"mtcm": MissionGrid(7, ("sesac",), (0,)), "pam": MissionGrid(12, ("sac", "ppo"), (0, 1))}
    write_grid_file(tmp_path, grids)
    assert read_grid_file(tmp_path) == grids
    data = json.loads((tmp_path / "grid.json").read_text())
    assert list(data["missions"]) == ["pam", "mtcm"]
    data["version"] = 99
    (tmp_path / "grid.json").write_text(json.dumps(data))
    with pytest.raises(GridError, match="version 99"):
        read_grid_file(tmp_path)
    (tmp_path / "grid.json").write_text("{not json")
    with pytest.raises(GridError, match="not valid JSON"):
        read_grid_file(tmp_path)


def test_discover_runs_ignores_other_folders(tmp_path):
    for method, seed in (("sac", 0), ("sac", 2), ("sesac", 1)):
        run_dir(tmp_path, "pam", method, seed).mkdir(parents=True)
    (tmp_path / "pam" / "sac" / "notes").mkdir()
    (tmp_path / "pam" / "scripted").mkdir()
    (tmp_path / "other").mkdir()
    assert discover_runs(tmp_path) == {"pam": {"sac": (0, 2), "sesac": (1,)}}


def test_check_run_identity(tmp_path):
    check_run_identity(tmp_path, "pam", "sac", 0, 10)  # no config.yaml: nothing to check
    (tmp_path / "config.yaml").write_text(
        yaml.safe_dump({"mission": "pam", "method": "sac", "seed": 0, "episodes": 10})
    )
    check_run_identity(tmp_path, "pam", "sac", 0, 10)
    check_run_identity(tmp_path, "pam", "sac", 0, None)
    with pytest.raises(GridError, match="seed=0"):
        check_run_identity(tmp_path, "pam", "sac", 1, 10)
    with pytest.raises(GridError, match="episodes=10"):
        check_run_identity(tmp_path, "pam", "sac", 0, 3000)


def test_a_run_made_with_flags_reads_as_the_preset_made_of_them(tmp_path):
    from sesac.run_folder import write_config
    from sesac.train_config import TrainConfig

    def made(name, mission, method, **changes):
        cfg = TrainConfig.of(mission, method, changes, seed=2, episodes=30, out=tmp_path / name)
        cfg.out.mkdir()
        write_config(cfg.out, cfg)
        return cfg.out

    # results/screen-conehold's command: sesac-plus4 and five MTCM settings, which sesac-plus6 is.
    conehold = {"agent.sac.mirror": 0.5, "agent.sac.q_target_max": 12000, "env.mtcm_success_ends": False,
                "env.mtcm_cone_reward": "every", "env.max_time_s": 120}
    flags = made("flags", "mtcm", "sesac-plus4", **conehold)
    assert same_as_method(flags, "sesac-plus6") and not same_as_method(flags, "sesac-plus5")
    assert same_as_method(flags, "sesac-tuned")
    check_run_identity(flags, "mtcm", "sesac-plus6", 2, 30, equivalent=True)
    with pytest.raises(GridError, match="method='sesac-plus4'"):  # sesac compare resumes runs: names must match
        check_run_identity(flags, "mtcm", "sesac-plus6", 2, 30)
    # sesac-plus4 as it is flies MTCM otherwise; on PAM sesac-plus6 is sesac-plus4.
    plain = made("plain", "mtcm", "sesac-plus4")
    with pytest.raises(GridError, match="method='sesac-plus4'"):
        check_run_identity(plain, "mtcm", "sesac-plus6", 2, 30, equivalent=True)
    assert same_as_method(made("pam", "pam", "sesac-plus4", **{"agent.sac.tau": 5e-3}), "sesac-plus6")
    # One setting apart is another configuration.
    assert not same_as_method(made("apart", "mtcm", "sesac-plus4", **{**conehold, "agent.sac.q_target_max": 1000}),
                              "sesac-plus6")
