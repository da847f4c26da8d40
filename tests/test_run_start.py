"""A run's start and end in its folder (:mod:`sesac.run_folder`): what :func:`open_run` finds,
what :func:`restore_run` and :func:`commit_start` do with it, the checkpoint and the end.

On hand-made folders and stand-ins for the learner and the curriculum: no training."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

import sesac.run_folder as run_folder
from sesac.run_folder import (
    CSV_COLUMNS, CheckpointError, ConfigMismatchError, Restored, RunFolderError, RunStart, commit_start, finalize,
    open_run, restore_run, write_run_checkpoint,
)
from sesac.train_config import TrainConfig


def cfg_of(out: Path, episodes: int = 4, **changes) -> TrainConfig:
    """A SAC-P run of PAM in ``out``; ``changes`` at dotted paths (``{"agent.sac.tau": 1e-3}``)."""
    return TrainConfig.of("pam", "sac-p", changes, episodes=episodes, seed=0, out=out, progress=False)


class Learner:
    """A stand-in for a learner: a checkpoint of known arrays, its restores recorded, a policy."""

    def __init__(self, fails: Exception | None = None, average: bool = False) -> None:
        self.fails, self.restored = fails, []
        self.actor_params = {"w": np.arange(3, dtype=np.float32)}
        self.average_actor_params = {"w": np.full(3, 0.5, np.float32)} if average else None

    def checkpoint(self):
        return {"learner.msgpack": np.arange(5, dtype=np.uint8)}, {"env_steps": 7}

    def restore(self, arrays, meta) -> None:
        if self.fails is not None:
            raise self.fails
        self.restored.append((sorted(arrays), meta))


class Curriculum:
    """A stand-in for the curriculum: its state a level."""

    def __init__(self, level: int = 0) -> None:
        self.level = level

    def state_dict(self):
        return {"level": self.level}

    def load_state_dict(self, state) -> None:
        self.level = state["level"]


def _row(ep: int) -> dict:
    return {c: 0 for c in CSV_COLUMNS} | {"episode": ep, "score": -90.0 + ep, "failure": ""}


def _run(cfg: TrainConfig, *, episodes_logged: int, checkpoint_at: int | None, finished: bool = False) -> Path:
    """A run folder of ``cfg`` as training leaves it: config.yaml, ``episodes_logged`` rows of
    episodes.csv, a checkpoint of ``checkpoint_at`` episodes, summary.json if ``finished``."""
    run_dir = Path(cfg.out)
    run_dir.mkdir(parents=True)
    run_folder.write_config(run_dir, cfg)
    run_folder.start_episodes(run_dir)
    log = run_folder.EpisodeLog(run_dir)
    for ep in range(episodes_logged):
        log.append(_row(ep))
    log.close()
    if checkpoint_at is not None:
        write_run_checkpoint(run_dir, Learner(), Curriculum(1), episode=checkpoint_at, wall_time_s=12.5,
                             recent_success=[0, 1][:checkpoint_at])
    if finished:
        run_folder.write_summary(run_dir, {"finished": True, "episodes": episodes_logged})
    return run_dir


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# ---- open_run: what the folder holds ---------------------------------------------------------------
def test_an_empty_folder_is_a_fresh_run_and_nothing_is_written(tmp_path):
    start = open_run(cfg_of(tmp_path / "run"))
    assert (start.kind, start.resumes, start.note, start.summary) == ("fresh", False, None, None)
    assert start.arrays == {} and start.meta == {} and not (tmp_path / "run").exists()


def test_a_finished_run_is_finished_with_its_summary(tmp_path):
    run_dir = _run(cfg_of(tmp_path / "run", episodes=3), episodes_logged=3, checkpoint_at=3, finished=True)
    before = _files(run_dir)
    start = open_run(cfg_of(run_dir, episodes=3))
    assert start.kind == "finished" and start.summary == {"finished": True, "episodes": 3}
    assert _files(run_dir) == before


def test_a_checkpoint_is_resumed_with_its_arrays_meta_and_a_note(tmp_path):
    run_dir = _run(cfg_of(tmp_path / "run"), episodes_logged=3, checkpoint_at=2)
    before = _files(run_dir)
    start = open_run(cfg_of(run_dir))
    assert start.kind == "resume" and start.resumes and start.source is None
    assert list(start.arrays) == ["learner.msgpack"] and start.arrays["learner.msgpack"].tolist() == [0, 1, 2, 3, 4]
    assert start.meta == {"episode": 2, "wall_time_s": 12.5, "curriculum": {"level": 1}, "learner": {"env_steps": 7},
                          "recent_success": [0, 1]}
    assert start.note.startswith(f"resuming {run_dir} at episode 2 of 4 (checkpoint of 20"), start.note
    assert _files(run_dir) == before  # open_run reads; the cut is commit_start's


def test_more_episodes_reopen_a_finished_run_at_its_checkpoint(tmp_path):
    run_dir = _run(cfg_of(tmp_path / "run", episodes=3), episodes_logged=3, checkpoint_at=3, finished=True)
    (run_dir / run_folder.POLICY_FILE).write_bytes(b"final")
    start = open_run(cfg_of(run_dir, episodes=5))
    assert start.kind == "resume" and start.meta["episode"] == 3
    assert not (run_dir / run_folder.SUMMARY_FILE).exists() and not (run_dir / run_folder.POLICY_FILE).exists()
    assert yaml.safe_load((run_dir / "config.yaml").read_text())["episodes"] == 5


def test_another_configuration_is_refused_before_anything_is_read(tmp_path):
    run_dir = _run(cfg_of(tmp_path / "run"), episodes_logged=3, checkpoint_at=2)
    before = _files(run_dir)
    with pytest.raises(ConfigMismatchError, match=r"agent.sac.tau: 0.0001 in config.yaml, 0.001 now"):
        open_run(cfg_of(run_dir, **{"agent.sac.tau": 1e-3}))
    assert _files(run_dir) == before


def test_a_fork_reads_its_source_s_checkpoint_and_writes_nothing(tmp_path):
    source = _run(cfg_of(tmp_path / "source"), episodes_logged=3, checkpoint_at=2)
    before = _files(source)
    cfg = replace(cfg_of(tmp_path / "fork", episodes=6, **{"agent.sac.tau": 1e-3}), fork_from=source)
    start = open_run(cfg)
    assert start.kind == "fork" and start.resumes and start.source == source and start.note is None
    assert start.meta["episode"] == 2 and start.arrays["learner.msgpack"].tolist() == [0, 1, 2, 3, 4]
    assert not (tmp_path / "fork").exists() and _files(source) == before


def test_a_run_start_is_one_of_the_kinds():
    with pytest.raises(ValueError, match="kind must be one of finished, fresh, resume, fork"):
        RunStart("resumed", Path("run"))


# ---- restore_run ----------------------------------------------------------------------------------
def test_a_fresh_run_restores_nothing_and_starts_at_zero(tmp_path):
    learner, curriculum = Learner(), Curriculum(0)
    assert restore_run(open_run(cfg_of(tmp_path / "run")), learner, curriculum) == Restored(0, 0.0, [])
    assert learner.restored == [] and curriculum.level == 0


def test_a_resumed_run_restores_learner_and_curriculum_and_goes_on_from_the_checkpoint(tmp_path):
    run_dir = _run(cfg_of(tmp_path / "run"), episodes_logged=3, checkpoint_at=2)
    learner, curriculum = Learner(), Curriculum(0)
    assert restore_run(open_run(cfg_of(run_dir)), learner, curriculum) == Restored(2, 12.5, [0, 1])
    assert learner.restored == [(["learner.msgpack"], {"env_steps": 7})] and curriculum.level == 1


def test_a_checkpoint_that_does_not_fit_is_one_error_naming_it(tmp_path):
    run_dir = _run(cfg_of(tmp_path / "run"), episodes_logged=3, checkpoint_at=2)
    start = open_run(cfg_of(run_dir))
    with pytest.raises(CheckpointError) as e:
        restore_run(start, Learner(fails=ValueError("shapes (4,) and (5,)")), Curriculum())
    assert str(e.value) == (
        f"checkpoint {run_dir / 'checkpoints' / 'latest.npz'} does not fit this run (ValueError: shapes (4,) and "
        "(5,)). Nothing was deleted; move the file away to restart the run from its beginning, or use another --out."
    )
    damaged = RunStart("resume", run_dir, start.arrays, {k: v for k, v in start.meta.items() if k != "wall_time_s"})
    with pytest.raises(CheckpointError, match=r"does not fit this run \(KeyError: 'wall_time_s'\)"):
        restore_run(damaged, Learner(), Curriculum())


def test_a_fork_s_checkpoint_that_does_not_fit_is_one_error_naming_the_source(tmp_path):
    source = _run(cfg_of(tmp_path / "source"), episodes_logged=3, checkpoint_at=2)
    cfg = replace(cfg_of(tmp_path / "fork", episodes=6), fork_from=source)
    with pytest.raises(CheckpointError) as e:
        restore_run(open_run(cfg), Learner(fails=KeyError("critic")), Curriculum())
    assert str(e.value) == (
        f"the checkpoint of {source} does not fit this command's settings (KeyError: 'critic'); a fork may change "
        "how the learner trains, not the shapes of its networks and buffers. Nothing was written."
    )
    assert not (tmp_path / "fork").exists()


# ---- commit_start ---------------------------------------------------------------------------------
def test_a_fresh_start_writes_config_and_header(tmp_path):
    cfg = cfg_of(tmp_path / "run")
    assert commit_start(open_run(cfg), cfg) is None
    assert (cfg.out / "episodes.csv").read_text().splitlines() == [",".join(CSV_COLUMNS)]
    assert yaml.safe_load((cfg.out / "config.yaml").read_text()) == run_folder.config_dict(cfg)
    assert (cfg.out / "trajectories").is_dir() and sorted(_files(cfg.out)) == ["config.yaml", "episodes.csv"]


def test_a_fresh_start_among_a_run_s_files_is_refused_and_changes_nothing(tmp_path):
    cfg = cfg_of(tmp_path / "run")
    cfg.out.mkdir()
    (cfg.out / "episodes.csv").write_text("episode\n0\n")
    start = open_run(cfg)
    assert start.kind == "fresh"
    with pytest.raises(RunFolderError, match="holds a run's files .* but no checkpoints/latest.npz"):
        commit_start(start, cfg)
    assert _files(cfg.out) == {"episodes.csv": b"episode\n0\n"}


def test_a_resumed_start_cuts_episodes_at_the_checkpoint(tmp_path):
    run_dir = _run(cfg_of(tmp_path / "run"), episodes_logged=3, checkpoint_at=2)
    before = _files(run_dir)
    assert commit_start(open_run(cfg_of(run_dir)), cfg_of(run_dir)) is None
    after = _files(run_dir)
    assert [line.split(",")[0] for line in after["episodes.csv"].decode().splitlines()] == ["episode", "0", "1"]
    assert {k: v for k, v in after.items() if k != "episodes.csv"} == {k: v for k, v in before.items()
                                                                      if k != "episodes.csv"}


def test_a_fork_start_writes_the_fork_and_says_what_changed(tmp_path):
    source = _run(cfg_of(tmp_path / "source"), episodes_logged=3, checkpoint_at=2)
    (source / "trajectories").mkdir()
    for ep in (0, 2):
        (source / "trajectories" / f"ep{ep:05d}.npz").write_bytes(b"trajectory")
    cfg = replace(cfg_of(tmp_path / "fork", episodes=6, **{"agent.sac.tau": 1e-3}), fork_from=source)
    start = open_run(cfg)
    note = commit_start(start, cfg)
    assert note == f"forked {source} at episode 2 into {cfg.out}; changed: agent.sac.tau 0.0001 -> 0.001"
    assert json.loads((cfg.out / "fork.json").read_text()) == {
        "from": str(source), "episode": 2, "changed": {"agent.sac.tau": [0.0001, 0.001]}}
    assert run_folder.load_train_config(cfg.out) == cfg
    assert len((cfg.out / "episodes.csv").read_text().splitlines()) == 1 + 2
    assert sorted(p.name for p in (cfg.out / "trajectories").iterdir()) == ["ep00000.npz"]
    assert run_folder.checkpoint_episode(cfg.out) == 2  # so that the fork now resumes its own checkpoint
    assert open_run(cfg).kind == "resume"


def test_a_finished_run_has_nothing_to_start(tmp_path):
    with pytest.raises(ValueError, match="a finished run has nothing to start"):
        commit_start(RunStart("finished", tmp_path, summary={}), cfg_of(tmp_path))


# ---- the checkpoint and the end -------------------------------------------------------------------
def test_a_run_checkpoint_holds_the_learner_the_curriculum_and_where_the_run_stands(tmp_path):
    write_run_checkpoint(tmp_path, Learner(), Curriculum(3), episode=9, wall_time_s=1.5, recent_success=(1, 0, 1))
    arrays, meta = run_folder.load_checkpoint(tmp_path / "checkpoints" / "latest.npz")
    assert list(meta) == ["episode", "wall_time_s", "curriculum", "learner", "recent_success"]
    assert meta == {"episode": 9, "wall_time_s": 1.5, "curriculum": {"level": 3}, "learner": {"env_steps": 7},
                    "recent_success": [1, 0, 1]}
    assert arrays["learner.msgpack"].tolist() == [0, 1, 2, 3, 4]


@pytest.mark.parametrize("average", [False, True])
def test_finalize_writes_the_final_policy_then_the_summary(tmp_path, average):
    from sesac.agents import serialization

    learner = Learner(average=average)
    finalize(tmp_path, learner, {"finished": True, "episodes": 4})
    final = learner.average_actor_params if average else learner.actor_params
    assert (tmp_path / "policy.msgpack").read_bytes() == serialization.to_bytes(final)
    assert (tmp_path / "policy_last.msgpack").exists() == average
    if average:
        assert (tmp_path / "policy_last.msgpack").read_bytes() == serialization.to_bytes(learner.actor_params)
    assert run_folder.is_finished(tmp_path) and run_folder.read_summary(tmp_path) == {"finished": True, "episodes": 4}
