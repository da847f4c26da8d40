"""The training loop on the toy env: determinism, resume, errors, the run folder, evaluation."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import signal
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

import sesac.run_folder as run_folder
import sesac.training as training
from sesac.evaluation import evaluate
from sesac.metrics import first_convergent_episode, summarize
from sesac.options import FLAT_NAMES
from sesac.presets import get_preset
from sesac.run_folder import CSV_COLUMNS, CheckpointError, ConfigMismatchError, read_episodes
from sesac.train_config import TrainConfig
from sesac.training import train
from sesac.viz.trajectory import Trajectory
from tests.toy_env import ToyReachEnv

RUN_FIELDS = {f.name for f in dataclasses.fields(TrainConfig)} - {"env", "agent"}


def toy() -> ToyReachEnv:
    # Starts 2.5 away: the PAM curriculum's first radius (2.0) takes a few good steps.
    return ToyReachEnv(start_distance=2.5, step_size=0.3, arena=4.0, max_steps=12)


def cfg_for(tmp_path, name="run", **kw) -> TrainConfig:
    """A short run of the toy task; a setting of a section is named by its field
    (``tau=...``: ``agent.sac.tau``, as :data:`sesac.options.FLAT_NAMES` places it)."""
    base = dict(mission="pam", method="sesac", episodes=10, seed=0, out=tmp_path / name, checkpoint_every=4,
                trajectory_every=5, progress=False)
    # Each learner's own short settings (the other learner's section is not given: it would do nothing).
    ppo = get_preset(kw.get("method", "sesac")).pam.agent.algorithm == "ppo"
    base.update(dict(ppo_n_steps=40) if ppo else dict(learning_starts=30, batch_size=16))
    base.update(kw)
    run = {k: base.pop(k) for k in list(base) if k in RUN_FIELDS}
    changes = {path: v for k, v in base.items() for path in FLAT_NAMES[k]}
    return TrainConfig.of(run.pop("mission"), run.pop("method"), changes, **run)


def rows(run_dir) -> list[dict]:
    with open(run_dir / "episodes.csv", newline="") as f:
        return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in csv.DictReader(f)]


def test_same_seed_same_episodes(tmp_path):
    train(cfg_for(tmp_path, "a", episodes=6), env=toy())
    train(cfg_for(tmp_path, "b", episodes=6), env=toy())
    train(cfg_for(tmp_path, "c", episodes=6, seed=1), env=toy())
    assert rows(tmp_path / "a") == rows(tmp_path / "b")
    assert [r["score"] for r in rows(tmp_path / "a")] != [r["score"] for r in rows(tmp_path / "c")]


class _CrashAt(ToyReachEnv):
    """The toy env, raising at the reset of episode ``n`` (a crash between checkpoints)."""

    def __init__(self, n: int) -> None:
        super().__init__(start_distance=2.5, step_size=0.3, arena=4.0, max_steps=12)
        self.n, self.resets = n, 0

    def reset(self, **kw):
        if self.resets == self.n:
            raise RuntimeError("simulated crash")
        self.resets += 1
        return super().reset(**kw)


@pytest.mark.parametrize(
    ("method", "update_schedule", "extra"),
    [("sesac", "episode", {}), ("sac", "step", {}), ("ppo", "episode", {}), ("sesac", "episode", {"relabel": True}),
     ("sesac-plus", "episode", {}), ("sesac-plus", "episode", {"reward_scale": 0.1, "shaping_scale": 5.0}),
     ("sesac-plus2", "episode", {}), ("sesac-plus3", "episode", {}), ("sesac-plus4", "episode", {}), ("sesac-plus", "step", {"mirror": 0.5}),
     ("sesac-plus4", "episode", {"positive_min_size": 20, "alpha_max": 0.5}),
     ("sesac-plus4", "episode", {"q_target_max": 1.0}),
     ("sesac-plus4", "episode", {"encoder_init": "newest"}), ("sesac-plus5", "episode", {}), ("sesac-tuned", "episode", {}),
     ("ppo", "episode", {"ppo_normalize_reward": True})],
)
def test_resume_equals_uninterrupted(tmp_path, method, update_schedule, extra):
    full = cfg_for(tmp_path, "full", method=method, update_schedule=update_schedule, **extra)
    train(full, env=toy())
    part = cfg_for(tmp_path, "part", method=method, update_schedule=update_schedule, **extra)
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(part, env=_CrashAt(6))  # checkpoint at 4, episodes.csv has 6 rows
    assert len(rows(tmp_path / "part")) == 6
    summary = train(part, env=toy(), stop_after=3)  # resumes at 4, stops after 7 with a checkpoint
    assert summary["finished"] is False and len(rows(tmp_path / "part")) == 7
    summary = train(part, env=toy())
    assert summary["finished"] is True
    assert rows(tmp_path / "part") == rows(tmp_path / "full")
    averaged = full.agent.algorithm == "sac" and full.agent.sac.actor_average is not None
    assert (tmp_path / "full" / "policy_last.msgpack").exists() == averaged
    for name in ("policy.msgpack", "policy_last.msgpack"):
        if (tmp_path / "full" / name).exists() or (tmp_path / "part" / name).exists():
            assert (tmp_path / "part" / name).read_bytes() == (tmp_path / "full" / name).read_bytes()
    if method != "ppo":
        assert float(rows(tmp_path / "full")[-1]["updates"]) > 0


def test_a_checkpoint_written_deflated_by_an_earlier_version_resumes_the_run(tmp_path):
    full = cfg_for(tmp_path, "full", method="sesac")
    train(full, env=toy())
    part = cfg_for(tmp_path, "part", method="sesac")
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(part, env=_CrashAt(6))  # checkpoint at 4
    ckpt = tmp_path / "part" / run_folder.CHECKPOINT_FILE
    with zipfile.ZipFile(ckpt) as z:  # today's are stored, not deflated
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_STORED}
    arrays, meta = run_folder.load_checkpoint(ckpt)
    np.savez_compressed(ckpt, **arrays, **{"meta.json": np.frombuffer(json.dumps(meta).encode(), np.uint8)})
    with zipfile.ZipFile(ckpt) as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_DEFLATED}
    train(part, env=toy())
    assert rows(tmp_path / "part") == rows(tmp_path / "full")
    assert (tmp_path / "part" / "policy.msgpack").read_bytes() == (tmp_path / "full" / "policy.msgpack").read_bytes()


def test_a_run_logged_before_a_column_was_added_resumes_with_it(tmp_path):
    full = cfg_for(tmp_path, "full", method="sesac", learning_starts=0)
    train(full, env=toy())
    part = cfg_for(tmp_path, "part", method="sesac", learning_starts=0)
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(part, env=_CrashAt(6))  # checkpoint at 4
    path = tmp_path / "part" / "episodes.csv"
    with path.open(newline="") as f:
        old = [r[:CSV_COLUMNS.index("competent")] for r in csv.reader(f)]  # as a run logged before the last columns
    with path.open("w", newline="") as f:
        csv.writer(f).writerows(old)
    train(part, env=toy())
    got, want = rows(tmp_path / "part"), rows(tmp_path / "full")
    added = CSV_COLUMNS[CSV_COLUMNS.index("competent"):]
    assert all(r[c] == "" for r in got[:4] for c in added)  # unknown in the old rows
    assert got[4:] == want[4:] and got[:4] == [dict(r, **{c: "" for c in added}) for r in want[:4]]
    assert all(r["competent"] in ("0", "1") for r in want)


class _InterruptAt(ToyReachEnv):
    """Sends itself SIGINT at the first step of episode ``n``, as Ctrl-C would (or ``signum``)."""

    def __init__(self, n: int, signum: int = signal.SIGINT) -> None:
        super().__init__(start_distance=2.5, step_size=0.3, arena=4.0, max_steps=12)
        self.n, self.resets, self.signum = n, 0, signum

    def reset(self, **kw):
        self.resets += 1
        return super().reset(**kw)

    def step(self, action):
        if self.resets == self.n + 1 and self._t == 0:  # episodes 0 .. n have been reset
            os.kill(os.getpid(), self.signum)
        return super().step(action)


def test_ctrl_c_writes_a_checkpoint_and_the_run_resumes(tmp_path):
    full = cfg_for(tmp_path, "full", episodes=8)
    train(full, env=toy())
    part = cfg_for(tmp_path, "part", episodes=8)
    summary = train(part, env=_InterruptAt(5), handle_interrupt=True)
    assert summary == {"finished": False, "episodes_done": 6, "run_dir": str(part.out)}
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the run's handler is gone
    assert (part.out / "checkpoints" / "latest.npz").exists()
    train(part, env=toy())
    assert rows(part.out) == rows(full.out)


def test_sigterm_writes_a_checkpoint_and_the_run_resumes(tmp_path):
    full = cfg_for(tmp_path, "full", episodes=8)
    train(full, env=toy())
    part = cfg_for(tmp_path, "part", episodes=8)

    def reached_the_caller(signum, frame):  # (SIGTERM's default would end pytest itself)
        raise AssertionError("SIGTERM reached the caller's handler: the run did not handle it")

    caller = signal.signal(signal.SIGTERM, reached_the_caller)
    try:
        summary = train(part, env=_InterruptAt(5, signal.SIGTERM), handle_interrupt=True)
        assert signal.getsignal(signal.SIGTERM) is reached_the_caller  # the run's handlers are gone
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGTERM, caller)
    assert summary == {"finished": False, "episodes_done": 6, "run_dir": str(part.out)}
    assert run_folder.checkpoint_episode(part.out) == 6
    train(part, env=toy())
    assert rows(part.out) == rows(full.out)


def test_differing_config_is_an_error_naming_the_fields(tmp_path):
    train(cfg_for(tmp_path, episodes=2), env=toy())
    with pytest.raises(ConfigMismatchError, match=r"(?s)method: 'sesac' in config.yaml, 'sac' now.*seed: 0"):
        train(cfg_for(tmp_path, episodes=2, method="sac", seed=3), env=toy())
    # progress and out may differ
    assert train(cfg_for(tmp_path, episodes=2, progress=True), env=toy())["finished"]


def test_corrupt_checkpoint_is_a_clear_error_and_nothing_is_deleted(tmp_path):
    cfg = cfg_for(tmp_path, episodes=6)
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(cfg, env=_CrashAt(5))
    ckpt = cfg.out / "checkpoints" / "latest.npz"
    ckpt.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="Nothing was deleted"):
        train(cfg, env=toy())
    assert ckpt.read_bytes() == b"not a checkpoint" and len(rows(cfg.out)) == 5


def test_cli_smoke_writes_every_file(tmp_path, monkeypatch, capsys):
    from sesac.cli import main

    monkeypatch.setattr(training, "make_env", lambda cfg: toy())
    out = tmp_path / "cli"
    args = ["train", "--mission", "pam", "--method", "sesac", "--episodes", "11", "--seed", "0", "--out", str(out),
            "--agent.sac.learning-starts", "20", "--checkpoint-every", "5", "--trajectory-every", "5",
            "--agent.sac.batch-size", "16"]
    assert main(args) == 0
    assert "results in" in capsys.readouterr().out
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["method"] == "sesac" and cfg["agent"]["stepwise_curriculum"] is True and cfg["agent"]["sac"]["batch_size"] == 16
    with open(out / "episodes.csv", newline="") as f:
        table = list(csv.reader(f))
    assert tuple(table[0]) == CSV_COLUMNS and len(table) == 12
    assert [int(r[0]) for r in table[1:]] == list(range(11))
    assert any(p.name.startswith("events.out.tfevents") for p in (out / "tb").iterdir())
    assert (out / "checkpoints" / "latest.npz").exists()
    assert sorted(p.name for p in (out / "trajectories").iterdir()) == ["ep00000.npz", "ep00005.npz", "ep00010.npz"]
    traj = Trajectory.load(out / "trajectories" / "ep00005.npz")
    assert traj.mission == "pam" and traj.agent_enu_m.shape[1] == 3 and traj.episode == 5
    assert np.isfinite(traj.crit_radius_km) and np.isnan(traj.crit_distance_km)
    assert (out / "policy.msgpack").stat().st_size > 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["finished"] and summary["episodes"] == 11
    # Where it ran: runs repeat bit for bit on one machine only (sesac.provenance).
    assert summary["machine"]["cores"] >= 1 and "cpu_vector_flags" in summary["machine"]
    assert summary["versions"]["jax"] and summary["versions"]["numpy"]
    assert main(args) == 0  # a finished run is not run again


def test_episode_rows_follow_the_interface(tmp_path):
    train(cfg_for(tmp_path, episodes=6, method="sac-pc"), env=toy())
    r = rows(tmp_path / "run")
    assert all(x["level"] == "19" and x["final_goal"] == "1" and x["crit_radius_km"] == "0.1" for x in r)
    assert all(x["crit_distance_km"] == "" and x["failure"] in ("", "ground", "timeout") for x in r)
    assert [int(x["env_steps"]) for x in r] == list(np.cumsum([int(x["steps"]) for x in r]))
    # The diagnostics: empty before the first gradient step, then Q, entropy and the positive share.
    trained = [x for x in r if x["loss_critic"] != ""]
    assert trained and all(x["q_mean"] == x["policy_entropy"] == x["positive_share"] == "" for x in r if x not in trained)
    assert all(np.isfinite(float(x["q_mean"])) and np.isfinite(float(x["policy_entropy"])) for x in trained)
    assert all(float(x["positive_share"]) == (0.75 if int(x["positive_size"]) >= 16 else 0.0) for x in trained)
    ppo = cfg_for(tmp_path, "ppo", episodes=6, method="ppo")
    train(ppo, env=toy())
    assert all(x["alpha"] == "" and x["loss_alpha"] == "" and x["q_mean"] == "" for x in rows(ppo.out))


def test_evaluate_writes_plot_and_acmi(tmp_path):
    cfg = cfg_for(tmp_path, episodes=2)
    train(cfg, env=toy())
    result = evaluate(cfg.out, episodes=2, env=toy())
    assert result["episodes"] == 2 and 0.0 <= result["success_rate"] <= 1.0
    assert (cfg.out / "eval" / "trajectory.png").stat().st_size > 0
    assert (cfg.out / "eval" / "results.json").exists()
    if "acmi" in result["files"]:
        assert (cfg.out / "eval" / "episode.acmi").stat().st_size > 0


def test_evaluate_samples_actions_with_a_scaled_std_when_asked(tmp_path):
    cfg = cfg_for(tmp_path, episodes=2)
    train(cfg, env=toy())

    def scores(noise, seed, name):
        return evaluate(cfg.out, episodes=3, seed=seed, env=toy(), out=tmp_path / name, action_noise=noise)["scores"]

    deterministic = scores(0.0, 0, "d0")  # the seed gives the starts: the same three for each
    sampled = scores(1.0, 0, "s0")
    assert scores(1.0, 0, "s0b") == sampled  # the draws are seeded too
    assert all(s != d for s, d in zip(sampled, deterministic))
    assert scores(1e-6, 0, "tiny") == pytest.approx(deterministic, abs=1e-3)
    assert json.loads((tmp_path / "s0" / "results.json").read_text())["action_noise"] == 1.0


def test_first_convergent_episode_reads_eq7_as_documented():
    rs = 490.0
    assert first_convergent_episode(np.full(50, 500.0), success_score=rs) is None  # fewer than 51 episodes
    scores = np.concatenate([np.full(100, -100.0), np.full(100, 500.0)])
    t = first_convergent_episode(scores, success_score=rs)
    # The mean of the 51 scores ending at t must be above R_s - R_s / 102.
    assert scores[t - 50 : t + 1].mean() > rs - rs / 102 and scores[t - 51 : t].mean() <= rs - rs / 102
    assert first_convergent_episode(np.full(300, -50.0), success_score=rs) is None


def test_summary_has_entire_and_final_goal_parts(tmp_path):
    path = tmp_path / "episodes.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for ep, (score, ok, fg) in enumerate([(-100, 0, 0), (500, 1, 0), (500, 1, 1), (-50, 0, 1), (505, 1, 1)]):
            w.writerow([ep, score, ok, int(score >= 490), 10, 0, fg] + [""] * (len(CSV_COLUMNS) - 7))
    s = summarize(read_episodes(path))
    assert (s["episodes"], s["successes"], s["min_score"], s["max_score"]) == (5, 3, -100, 505)
    assert s["final_goal_first_episode"] == 2
    assert (s["final_goal"]["episodes"], s["final_goal"]["successes"]) == (3, 2)


def test_evaluate_command_parses_a_positional_run_dir(tmp_path):
    import tyro

    from sesac.evaluation import EvaluateArgs

    from sesac.cli import main

    args = tyro.cli(EvaluateArgs, args=[str(tmp_path / "nothing"), "--episodes", "3"])
    assert args.run_dir == tmp_path / "nothing" and args.episodes == 3
    assert main(["evaluate", str(tmp_path / "nothing")]) == 2  # no run there: a clear message, not a traceback


def test_trajectories_carry_attitude_when_the_env_gives_it(tmp_path):
    class WithAttitude(ToyReachEnv):
        def _info(self):
            info = super()._info()
            info["agent_rpy_rad"] = (0.1, 0.2, 0.3)
            return info

    cfg = cfg_for(tmp_path, episodes=1)
    train(cfg, env=WithAttitude(start_distance=2.5, step_size=0.3, arena=4.0, max_steps=12))
    traj = Trajectory.load(cfg.out / "trajectories" / "ep00000.npz")
    np.testing.assert_allclose(traj.agent_rpy_deg[0], np.degrees([0.1, 0.2, 0.3]))


def test_checkpoint_of_another_layout_is_a_clear_error(tmp_path):
    cfg = cfg_for(tmp_path, episodes=6)
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(cfg, env=_CrashAt(5))
    ckpt = cfg.out / "checkpoints" / "latest.npz"
    arrays, meta = run_folder.load_checkpoint(ckpt)
    del arrays["replay/frames"]
    run_folder.save_checkpoint(ckpt, arrays, meta)
    with pytest.raises(CheckpointError, match="does not fit this run"):
        train(cfg, env=toy())
    assert len(rows(cfg.out)) == 5  # episodes.csv untouched


@pytest.mark.parametrize("reset", [False, True])
def test_positive_buffer_reset_on_level_up_is_opt_in(tmp_path, monkeypatch, reset):
    seen = []
    original = training.StepwiseCurriculum.on_episode_end

    def spy(self, score):
        changed = original(self, score)
        seen.append(changed)
        return changed

    monkeypatch.setattr(training.StepwiseCurriculum, "on_episode_end", spy)
    cleared = []
    monkeypatch.setattr(training, "_run_episode", _spy_run_episode(training._run_episode, cleared))
    # R_s below any score: every episode is a success, so the level goes up every 5 episodes.
    cfg = cfg_for(tmp_path, episodes=12, success_score=-1e9, positive_reset_on_level_up=reset)
    train(cfg, env=toy())
    assert seen.count(True) == 2
    # With the reset, the positive buffer is empty right after each level-up; without it, never.
    assert any(cleared) == reset


def _spy_run_episode(run_episode, cleared):
    def wrapped(env, learner, curriculum, *args):
        level = curriculum.level
        row = run_episode(env, learner, curriculum, *args)
        if curriculum.level != level:
            cleared.append(len(learner.positive) == 0)
        return row

    return wrapped


def test_more_episodes_extend_a_finished_run(tmp_path, capsys):
    full = cfg_for(tmp_path, "full", episodes=40)
    train(full, env=toy())
    short = cfg_for(tmp_path, "part", episodes=30)
    assert train(short, env=toy())["episodes"] == 30
    capsys.readouterr()
    config_30 = (short.out / "config.yaml").read_text()
    summary = train(cfg_for(tmp_path, "part", episodes=40), env=toy(), stop_after=2)
    # config.yaml keeps its keys and their order: only the episodes line changed.
    assert (short.out / "config.yaml").read_text() == config_30.replace("episodes: 30\n", "episodes: 40\n")
    assert config_30.count("episodes: 30\n") == 1
    assert summary["finished"] is False and not (short.out / "summary.json").exists()
    assert not (short.out / "policy.msgpack").exists()  # the 30-episode policy is not the run's any more
    summary = train(cfg_for(tmp_path, "part", episodes=40), env=toy())
    assert "resuming" in capsys.readouterr().err
    assert summary["finished"] and summary["episodes"] == 40
    assert rows(short.out) == rows(full.out)  # as if it had been asked for 40 from the start
    assert (short.out / "policy.msgpack").read_bytes() == (full.out / "policy.msgpack").read_bytes()
    assert yaml.safe_load((short.out / "config.yaml").read_text())["episodes"] == 40
    assert json.loads((short.out / "summary.json").read_text())["episodes"] == 40
    # Fewer episodes than the run has is still another configuration.
    with pytest.raises(ConfigMismatchError, match="episodes: 40 in config.yaml, 30 now"):
        train(short, env=toy())


def _crashed_run(tmp_path) -> TrainConfig:
    """A run with a checkpoint at episode 4 and 6 rows in episodes.csv."""
    cfg = cfg_for(tmp_path, episodes=10)
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(cfg, env=_CrashAt(6))
    return cfg


@pytest.mark.parametrize(
    ("damage", "error", "match"),
    [
        (lambda out: (out / "config.yaml").unlink(), ConfigMismatchError, "checkpoint but no config.yaml"),
        (lambda out: (out / "config.yaml").write_text("mission: [pam\n"), ConfigMismatchError, "cannot read"),
        (lambda out: (out / "config.yaml").write_text("just text\n"), ConfigMismatchError, "not a configuration"),
        (lambda out: (out / "episodes.csv").unlink(), CheckpointError, "checkpoint but no episodes.csv"),
    ],
    ids=["config.yaml missing", "config.yaml not YAML", "config.yaml not a mapping", "episodes.csv missing"],
)
def test_a_checkpoint_without_its_run_files_is_not_resumed(tmp_path, capsys, damage, error, match):
    cfg = _crashed_run(tmp_path)
    damage(cfg.out)
    before = {p: p.read_bytes() for p in cfg.out.rglob("*") if p.is_file()}
    with pytest.raises(error, match=match):
        train(cfg, env=toy())
    assert {p: p.read_bytes() for p in cfg.out.rglob("*") if p.is_file()} == before  # nothing changed
    assert training.train_cli(cfg) == 2
    assert match in capsys.readouterr().err


def test_resume_says_where_it_starts(tmp_path, capsys):
    cfg = _crashed_run(tmp_path)
    capsys.readouterr()
    train(cfg, env=toy(), stop_after=1)
    err = capsys.readouterr().err
    assert f"resuming {cfg.out} at episode 4 of 10 (checkpoint of 20" in err


@pytest.mark.parametrize("curriculum", [True, False])
def test_progress_bar_is_labelled_and_fits_80_columns(curriculum):
    from rich.console import Console

    progress, task = training._progress(True, 3000, 2999, success_score=490.0, curriculum=curriculum, wall_before=3600.0)
    progress.update(task, score=-106.8, rate=0.37, level=19)
    console = Console(width=80, record=True)
    console.print(progress.get_renderable())
    line = console.export_text()
    assert len(line.splitlines()) == 1 and "…" not in line, line
    assert "2999/3000" in line and "score -106.8" in line and "success(100, ≥490)  37%" in line
    assert ("level 19" in line) == curriculum
    assert "1:00:00" in line  # the elapsed clock goes on from the checkpoint's wall time


def test_evaluate_never_overwrites_an_earlier_evaluation(tmp_path):
    from sesac.evaluation import EvaluationExistsError

    cfg = cfg_for(tmp_path, episodes=2)
    train(cfg, env=toy())
    evaluate(cfg.out, episodes=2, env=toy())
    first = (cfg.out / "eval" / "results.json").read_text()
    with pytest.raises(EvaluationExistsError, match="--force"):
        evaluate(cfg.out, episodes=3, env=toy())
    assert (cfg.out / "eval" / "results.json").read_text() == first
    assert evaluate(cfg.out, episodes=3, env=toy(), force=True)["episodes"] == 3
    assert json.loads((cfg.out / "eval" / "results.json").read_text())["episodes"] == 3
    assert evaluate(cfg.out, episodes=1, env=toy(), out=tmp_path / "other")["episodes"] == 1


def test_non_finite_losses_stop_the_run_cleanly_at_its_last_checkpoint(tmp_path, capsys, monkeypatch):
    import sesac.training as training

    cfg = cfg_for(tmp_path, method="sac", episodes=12, critic_lr=1e12, actor_lr=1e12, checkpoint_every=1)
    monkeypatch.setattr(training, "make_env", lambda c: toy())
    assert training.train_cli(cfg) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "became non-finite" in err[0], err
    _, meta = run_folder.load_checkpoint(tmp_path / "run" / "checkpoints" / "latest.npz")  # intact and readable
    assert f"the last checkpoint ({meta['episode']} episodes) is intact" in err[0], err
    assert meta["episode"] >= 1


def test_a_full_disk_stops_the_run_with_one_line_and_the_checkpoint_intact(tmp_path, capsys, monkeypatch):
    import errno

    import sesac.training as training

    real = run_folder.save_checkpoint
    calls = []

    def full_disk(path, arrays, meta):
        calls.append(meta["episode"])
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        real(path, arrays, meta)

    monkeypatch.setattr(run_folder, "save_checkpoint", full_disk)
    monkeypatch.setattr(training, "make_env", lambda c: toy())
    cfg = cfg_for(tmp_path, method="sac", episodes=10)
    assert training.train_cli(cfg) == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0] and "last checkpoint (4 episodes) is intact" in err[0]
    monkeypatch.setattr(run_folder, "save_checkpoint", real)
    assert training.train_cli(cfg) == 0  # the cause is gone: it resumes and finishes
    assert len(rows(tmp_path / "run")) == 10


class _RecordsResets(ToyReachEnv):
    """The toy env, keeping the reset options of every episode."""

    def __init__(self) -> None:
        super().__init__(start_distance=2.5, step_size=0.3, arena=4.0, max_steps=12)
        self.options = []

    def reset(self, *, seed=None, options=None):
        self.options.append(options)
        return super().reset(seed=seed, options=options)


def test_the_criterion_in_force_reaches_the_env_through_its_reset_options(tmp_path):
    env = _RecordsResets()
    # R_s below any score: every episode is a success, so the level goes up every 5 episodes.
    cfg = cfg_for(tmp_path, episodes=12, success_score=-1e9)
    train(cfg, env=env)
    radii = [o["criterion"].radius_km for o in env.options]
    assert radii == [float(r["crit_radius_km"]) for r in rows(cfg.out)] == [2.0] * 5 + [1.9] * 5 + [1.8] * 2
    evaluated = _RecordsResets()
    evaluate(cfg.out, episodes=2, env=evaluated)
    assert [o["criterion"].radius_km for o in evaluated.options] == [0.1, 0.1]  # the final goal


@pytest.mark.parametrize("method", ["sac-p", "ppo"])
def test_the_learner_trains_on_scaled_rewards_and_the_log_keeps_the_envs(tmp_path, method):
    # No gradient step (learning_starts beyond the run), so both runs act alike and differ only in
    # what the learner stores.
    kw = dict(method=method, episodes=4, **({"ppo_n_steps": 10_000} if method == "ppo" else {"learning_starts": 10_000}))
    train(cfg_for(tmp_path, "paper", **kw), env=toy())
    train(cfg_for(tmp_path, "scaled", reward_scale=0.5, shaping_scale=4.0, **kw), env=toy())
    assert rows(tmp_path / "paper") == rows(tmp_path / "scaled")  # scores, successes, curriculum
    arrays, _ = run_folder.load_checkpoint(tmp_path / "scaled" / run_folder.CHECKPOINT_FILE)
    paper, _ = run_folder.load_checkpoint(tmp_path / "paper" / run_folder.CHECKPOINT_FILE)
    if method == "ppo":
        stored, env_rewards = arrays["rollout/reward"], paper["rollout/reward"]
        assert len(stored) > 0
    else:
        valid = paper["replay/valid"]
        stored, env_rewards = arrays["replay/rewards"][valid], paper["replay/rewards"][valid]
    # The toy env's terms: a distance reward (shaping, |d| < 5) and +500 or -100 at the end;
    # the learner's reward is 0.5 * (4 * d + terminal).
    terminal = np.round(env_rewards, -2)
    assert np.count_nonzero(terminal) >= 1 and np.count_nonzero(terminal == 0) >= 10
    assert np.allclose(stored, 0.5 * (4.0 * (env_rewards - terminal) + terminal), rtol=1e-5, atol=1e-6)


def test_actor_average_is_the_final_policy_and_the_last_actor_is_kept_beside_it(tmp_path):
    plain = cfg_for(tmp_path, "plain", episodes=6)
    train(plain, env=toy())
    assert not (plain.out / "policy_last.msgpack").exists()
    averaged = cfg_for(tmp_path, "averaged", episodes=6, actor_average=0.5)
    train(averaged, env=toy())
    assert rows(averaged.out) == rows(plain.out)  # learning is unchanged
    # The last actor is the plain run's final one; the final policy is the average.
    assert (averaged.out / "policy_last.msgpack").read_bytes() == (plain.out / "policy.msgpack").read_bytes()
    assert (averaged.out / "policy.msgpack").read_bytes() != (plain.out / "policy.msgpack").read_bytes()
    final = evaluate(averaged.out, episodes=2, env=toy())
    last = evaluate(averaged.out, episodes=2, env=toy(), actor="last")
    assert final["actor"] == "final" and last["actor"] == "last"
    assert (averaged.out / "eval" / "results.json").exists() and (averaged.out / "eval" / "last" / "results.json").exists()
    # A run without an average: its last actor is its final policy.
    assert evaluate(plain.out, episodes=2, env=toy(), actor="last")["scores"] == evaluate(
        plain.out, episodes=2, env=toy(), out=tmp_path / "plain-final")["scores"]


def test_actor_checkpoint_flies_the_policy_a_run_would_keep_at_its_latest_checkpoint(tmp_path, monkeypatch):
    from sesac.evaluation import EvaluateArgs

    for name, extra in (("averaged", dict(actor_average=0.5)), ("plain", {})):
        finished = cfg_for(tmp_path, name, episodes=8, **extra)
        train(finished, env=toy())  # the last checkpoint is at episode 8, the end
        want = evaluate(finished.out, episodes=2, env=toy())
        got = evaluate(finished.out, episodes=2, env=toy(), actor="checkpoint")
        assert got["scores"] == want["scores"] and got["checkpoint_episode"] == 8
        assert (finished.out / "eval" / "checkpoint-ep8" / "results.json").exists()
    # A stopped run has no policy.msgpack, and its checkpoint's policy flies.
    stopped = cfg_for(tmp_path, "stopped", episodes=8, actor_average=0.5)
    assert train(stopped, env=toy(), stop_after=4)["finished"] is False
    assert not (stopped.out / "policy.msgpack").exists()
    with pytest.raises(ValueError, match="is the run finished"):
        EvaluateArgs(stopped.out).validate()
    EvaluateArgs(stopped.out, actor="checkpoint").validate()
    assert evaluate(stopped.out, episodes=1, env=toy(), actor="checkpoint")["checkpoint_episode"] == 4
    # The episodes come from the read that gave the policy: a second look at the file (which a
    # still-running run may have rewritten in between) would fail here.
    def second_read(run_dir):
        raise AssertionError("the checkpoint was read twice")
    monkeypatch.setattr("sesac.evaluation.checkpoint_episode", second_read)
    again = evaluate(stopped.out, episodes=1, env=toy(), actor="checkpoint", force=True)
    assert again["checkpoint_episode"] == 4 and (stopped.out / "eval" / "checkpoint-ep4" / "results.json").exists()
    monkeypatch.undo()
    # A corrupt checkpoint is one clear error; a PPO run's checkpoint is not flown.
    (stopped.out / "checkpoints" / "latest.npz").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="cannot read checkpoint"):
        EvaluateArgs(stopped.out, actor="checkpoint", out=tmp_path / "elsewhere").validate()
    ppo = cfg_for(tmp_path, "ppo", method="ppo", episodes=4)
    train(ppo, env=toy())
    with pytest.raises(ValueError, match="--actor must be final or last for a PPO run"):
        EvaluateArgs(ppo.out, actor="checkpoint").validate()


def test_actor_average_is_checked_and_sac_only(tmp_path):
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match="--agent.sac.actor-average"):
            cfg_for(tmp_path, actor_average=bad)
    with pytest.raises(ValueError, match="--agent.sac.actor-average.*SAC-family"):
        cfg_for(tmp_path, method="ppo", actor_average=0.1)


def test_cool_down_counts_is_sac_only(tmp_path):
    assert cfg_for(tmp_path, cool_down_counts="final-goal").agent.sac.cool_down_counts == "final-goal"
    with pytest.raises(ValueError, match="--agent.sac.cool-down-counts.*SAC-family"):
        cfg_for(tmp_path, method="ppo", cool_down_counts="final-goal")


def test_a_fork_with_the_source_settings_flies_on_as_the_source_does(tmp_path):
    train(cfg_for(tmp_path, "full"), env=toy())
    train(cfg_for(tmp_path, "source"), env=toy(), stop_after=4)  # checkpoint at 4
    fork = cfg_for(tmp_path, "fork", fork_from=tmp_path / "source")
    assert train(fork, env=toy())["finished"] is True
    assert rows(tmp_path / "fork") == rows(tmp_path / "full")
    assert (tmp_path / "fork" / "policy.msgpack").read_bytes() == (tmp_path / "full" / "policy.msgpack").read_bytes()
    record = json.loads((tmp_path / "fork" / "fork.json").read_text())
    assert record == {"from": str(tmp_path / "source"), "episode": 4, "changed": {}}
    assert yaml.safe_load((tmp_path / "fork" / "config.yaml").read_text())["fork_from"] == str(tmp_path / "source")
    assert {p.name for p in run_folder.trajectory_files(tmp_path / "fork")} == {
        p.name for p in run_folder.trajectory_files(tmp_path / "full")}
    assert len(rows(tmp_path / "source")) == 4  # the source is left as it was
    assert train(fork, env=toy())["finished"] is True  # the same command finds the fork done


def test_a_fork_trains_under_its_own_settings_from_the_checkpoint_on(tmp_path):
    train(cfg_for(tmp_path, "source"), env=toy(), stop_after=4)
    train(cfg_for(tmp_path, "source"), env=toy())  # finished: its checkpoint is at episode 10
    fork = cfg_for(tmp_path, "fork", episodes=14, critic_lr=1e-2, fork_from=tmp_path / "source")
    train(fork, env=toy(), stop_after=2)  # interrupted: the same command resumes the fork
    train(fork, env=toy())
    got, source = rows(tmp_path / "fork"), rows(tmp_path / "source")
    assert len(got) == 14 and got[:10] == source
    record = json.loads((tmp_path / "fork" / "fork.json").read_text())
    assert record["episode"] == 10
    assert record["changed"] == {"agent.sac.critic_lr": [1e-3, 1e-2]}  # each setting once
    with pytest.raises(ConfigMismatchError, match="fork_from"):
        train(cfg_for(tmp_path, "fork", episodes=14, critic_lr=1e-2), env=toy())


@pytest.mark.parametrize(
    ("source_kw", "fork_kw", "error", "match"),
    [({}, {"mission": "mtcm"}, ConfigMismatchError, "a pam run, into a mtcm run"),
     ({}, {"episodes": 4}, ConfigMismatchError, "already holds 4 episodes"),
     ({}, {"encoder_channels": 5}, CheckpointError, "does not fit this command's settings"),
     ({"checkpoint_every": 100}, {}, CheckpointError, "it has no checkpoints/latest.npz")],
)
def test_a_fork_that_cannot_be_made_is_a_clear_error_and_writes_nothing(tmp_path, source_kw, fork_kw, error, match):
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(cfg_for(tmp_path, "source", **source_kw), env=_CrashAt(6))  # checkpoint at 4 (every 4)
    with pytest.raises(error, match=match):
        train(cfg_for(tmp_path, "fork", fork_from=tmp_path / "source", **fork_kw), env=toy())
    assert not (tmp_path / "fork").exists()


def test_a_run_cannot_fork_from_itself(tmp_path):
    with pytest.raises(ConfigMismatchError, match="the run folder itself"):
        train(cfg_for(tmp_path, "other", fork_from=tmp_path / "other"), env=toy())


# ---- competence (docs/PROTOCOL.md) and --stop-when competent --------------------------------------
def _easy_toy() -> ToyReachEnv:
    # Starts inside the final radius: every episode succeeds at its first step.
    return ToyReachEnv(start_distance=0.02, step_size=0.01, arena=4.0, max_steps=12)


def test_stop_when_competent_ends_the_run_with_a_checked_loadable_policy(tmp_path):
    from sesac.competence import CompetenceRule
    from sesac.evaluation import load_policy

    cfg = cfg_for(tmp_path, method="sac-pc", episodes=200)
    summary = train(cfg, env=_easy_toy(), stop_when="competent", competence=CompetenceRule(window=5, threshold=0.8))
    # Competent at episode 4 (episodes 0-4 all succeed under the fixed final goal); the check passes.
    assert summary["stopped"] == "competent" and summary["finished"] is True
    assert summary["competence"]["episode"] == 4 and summary["episodes"] == 5
    assert summary["policy_check"] == {"episode": 4, "episodes": 10, "successes": 10, "passed": True}
    logged = rows(cfg.out)
    assert [r["competent"] for r in logged] == ["0", "0", "0", "0", "1"]
    assert (cfg.out / "checkpoints" / "latest.npz").is_file()
    actor, params = load_policy(cfg.out, (15, 18), 4)
    assert params is not None


def test_without_stop_when_the_run_goes_on_and_records_its_competence(tmp_path):
    from sesac.competence import CompetenceRule

    cfg = cfg_for(tmp_path, method="sac-pc", episodes=8)
    summary = train(cfg, env=_easy_toy(), competence=CompetenceRule(window=5, threshold=0.8))
    assert "stopped" not in summary and summary["episodes"] == 8
    assert summary["competence"]["episode"] == 4
    assert [r["competent"] for r in rows(cfg.out)] == ["0"] * 4 + ["1"] * 4


def test_competence_resumes_in_the_middle_of_a_window(tmp_path):
    from sesac.competence import CompetenceRule

    rule = CompetenceRule(window=5, threshold=0.8)
    whole = cfg_for(tmp_path, "whole", method="sac-pc", episodes=8)
    train(whole, env=_easy_toy(), competence=rule)
    parts = cfg_for(tmp_path, "parts", method="sac-pc", episodes=8)
    assert train(parts, env=_easy_toy(), competence=rule, stop_after=3)["finished"] is False
    train(parts, env=_easy_toy(), competence=rule)
    assert rows(parts.out) == rows(whole.out)


def test_stop_when_is_checked():
    with pytest.raises(ValueError, match="stop_when"):
        train(cfg_for(Path("/nonexistent")), stop_when="never")


def test_a_failed_policy_check_changes_nothing_the_run_learns(tmp_path, monkeypatch):
    from sesac.competence import CompetenceRule

    rule = CompetenceRule(window=5, threshold=0.8)
    plain = cfg_for(tmp_path, "plain", method="sac-pc", episodes=30)
    train(plain, env=_easy_toy(), competence=rule)
    monkeypatch.setattr(training, "CHECK_SUCCESSES", training.CHECK_EPISODES + 1)  # a check that never passes
    checked = cfg_for(tmp_path, "checked", method="sac-pc", episodes=30)
    summary = train(checked, env=_easy_toy(), competence=rule, stop_when="competent")
    assert "stopped" not in summary and summary["episodes"] == 30  # checked at 4 and 24, never passed
    assert rows(checked.out) == rows(plain.out)
    assert (checked.out / "policy.msgpack").read_bytes() == (plain.out / "policy.msgpack").read_bytes()


def test_a_resumed_progress_bar_shows_where_the_run_stands(tmp_path, monkeypatch):
    shown = []
    real = training._progress

    def spy(*args, **kwargs):
        progress, task = real(*args, **kwargs)
        original = progress.update

        def update(task_id, **fields):
            shown.append(fields)
            return original(task_id, **fields)

        progress.update = update
        return progress, task

    cfg = cfg_for(tmp_path, episodes=8)
    train(cfg, env=toy(), stop_after=4)
    monkeypatch.setattr(training, "_progress", spy)
    train(cfg, env=toy())
    first = shown[0]
    assert "advance" not in first and first["score"] == float(rows(cfg.out)[3]["score"])
