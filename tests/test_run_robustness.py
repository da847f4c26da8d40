"""A run folder nothing can corrupt (issue 39): one writer, nothing deleted unasked, every file
read checked, a write cut short or killed leaves a folder that resumes, Ctrl-C left to the caller."""

from __future__ import annotations

import csv
import errno
import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import sesac.run_folder as run_folder
import sesac.training as training
from sesac.cli import main
from sesac.run_folder import CheckpointError, EpisodesError, RunFolderError
from sesac.run_lock import LOCK_FILE, RunLock, RunLockedError, read_lock
from sesac.training import train
from tests.test_training import _CrashAt, cfg_for, rows, toy
from tests.toy_env import ToyReachEnv


def _one_line(capsys, prefix: str = "sesac train: error: ") -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(prefix), err
    return lines[0]


def _files(folder: Path) -> dict[Path, bytes]:
    return {p: p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def _write_lock(folder: Path, pid: int, host: str | None = None) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    holder = {"pid": pid, "host": host or socket.gethostname(), "since": "2026-12-22T01:02:03+00:00", "token": "feed"}
    (folder / LOCK_FILE).write_text(json.dumps(holder))


# ---- 1. one writer per run folder ------------------------------------------------------------------
def test_a_second_writer_is_refused_with_one_line_naming_the_holder(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(training, "make_env", lambda cfg: toy())
    cfg = cfg_for(tmp_path, episodes=2)
    with RunLock(cfg.out) as held:  # another writer of this host, alive (this very process)
        assert training.train_cli(cfg) == 2
        line = _one_line(capsys)
        since = held.holder["since"]
        assert f"PID {os.getpid()} on {socket.gethostname()} since {since}" in line, line
        assert not (cfg.out / "config.yaml").exists()  # nothing was written
        with pytest.raises(RunLockedError, match="is in use"):
            train(cfg, env=toy())
    assert not (cfg.out / LOCK_FILE).exists()
    assert training.train_cli(cfg) == 0  # once it is released, the run goes
    assert not (cfg.out / LOCK_FILE).exists()


def test_a_stale_lock_is_taken_over_with_one_line_and_a_foreign_host_s_is_not(tmp_path, capsys):
    cfg = cfg_for(tmp_path, episodes=2)
    dead = _dead_pid()
    _write_lock(cfg.out, dead)
    assert train(cfg, env=toy())["finished"]
    err = capsys.readouterr().err
    assert f"taking over the stale lock of {cfg.out}" in err and f"PID {dead}" in err
    assert not (cfg.out / LOCK_FILE).exists()
    other = cfg_for(tmp_path, "other", episodes=2)
    _write_lock(other.out, dead, host="elsewhere")
    with pytest.raises(RunLockedError, match=f"PID {dead} on elsewhere since 2026-12-22T01:02:03.*remove"):
        train(other, env=toy())
    (other.out / LOCK_FILE).write_text("{not json")
    with pytest.raises(RunLockedError, match="is not a lock file"):
        train(other, env=toy())


class _RaisesAt(ToyReachEnv):
    def __init__(self, error: BaseException) -> None:
        super().__init__(start_distance=2.5, step_size=0.3, arena=4.0, max_steps=12)
        self.error = error

    def step(self, action):
        raise self.error


@pytest.mark.parametrize("error", [RuntimeError("crash"), KeyboardInterrupt()], ids=["exception", "Ctrl-C"])
def test_the_lock_is_released_on_every_way_out(tmp_path, error):
    cfg = cfg_for(tmp_path, episodes=2)
    with pytest.raises(type(error)):
        train(cfg, env=_RaisesAt(error))
    assert not (cfg.out / LOCK_FILE).exists() and read_lock(cfg.out) is None
    train(cfg, env=toy(), restart=True)  # (the crash left a run without a checkpoint)
    assert not (cfg.out / LOCK_FILE).exists()


def test_a_left_lock_file_does_not_change_what_the_folder_is(tmp_path):
    cfg = cfg_for(tmp_path, episodes=6)
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(cfg, env=_CrashAt(5))  # checkpoint at 4
    _write_lock(cfg.out, _dead_pid())  # as a kill -9 leaves it
    assert run_folder.check_config(cfg.out, cfg)["episodes"] == 6
    assert run_folder.run_files(cfg.out) == ["checkpoints", "config.yaml", "episodes.csv", "tb", "trajectories"]
    assert train(cfg, env=toy())["finished"]
    assert ".lock" in (Path(__file__).parents[1] / ".gitignore").read_text().splitlines()


def test_an_evaluation_into_a_folder_another_writes_is_refused(tmp_path, monkeypatch, capsys):
    import sesac.evaluation as evaluation

    cfg = cfg_for(tmp_path, episodes=2)
    train(cfg, env=toy())
    monkeypatch.setattr(evaluation, "make_env", lambda c: toy())
    with RunLock(tmp_path / "eval-out", "evaluation folder"):
        assert main(["evaluate", str(cfg.out), "--episodes", "1", "--out", str(tmp_path / "eval-out")]) == 2
        line = _one_line(capsys, "sesac evaluate: error: ")
        assert f"PID {os.getpid()}" in line and "evaluation folder" in line
    assert main(["evaluate", str(cfg.out), "--episodes", "1", "--out", str(tmp_path / "eval-out")]) == 0
    assert not (tmp_path / "eval-out" / LOCK_FILE).exists()


# ---- 2. nothing deleted without being asked ---------------------------------------------------------
def _killed_before_its_first_checkpoint(tmp_path):
    cfg = cfg_for(tmp_path, episodes=6)  # checkpoint every 4
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(cfg, env=_CrashAt(2))
    assert not (cfg.out / run_folder.CHECKPOINT_FILE).exists() and len(rows(cfg.out)) == 2
    return cfg


def test_a_run_s_files_without_a_checkpoint_are_refused_and_kept(tmp_path, monkeypatch, capsys):
    cfg = _killed_before_its_first_checkpoint(tmp_path)
    before = _files(cfg.out)
    with pytest.raises(RunFolderError, match="--restart"):
        train(cfg, env=toy())
    monkeypatch.setattr(training, "make_env", lambda c: toy())
    assert training.train_cli(cfg) == 2
    line = _one_line(capsys)
    assert "episodes.csv (2 episodes)" in line and "tb/" in line and "no checkpoints/latest.npz" in line
    assert "--restart" in line and "replaced-" in line
    assert _files(cfg.out) == before  # nothing changed


def test_restart_moves_the_old_files_aside_and_starts_over(tmp_path, monkeypatch, capsys):
    train(cfg_for(tmp_path, "fresh", episodes=6), env=toy())
    cfg = _killed_before_its_first_checkpoint(tmp_path)
    before = {p.relative_to(cfg.out): b for p, b in _files(cfg.out).items()}
    monkeypatch.setattr(training, "make_env", lambda c: toy())
    args = ["train", "--mission", "pam", "--method", "sesac", "--episodes", "6", "--seed", "0", "--out", str(cfg.out),
            "--agent.sac.learning-starts", "30", "--checkpoint-every", "4", "--trajectory-every", "5",
            "--agent.sac.batch-size", "16", "--no-progress"]
    assert main(args) == 2  # without --restart: refused
    capsys.readouterr()
    assert main([*args, "--restart"]) == 0
    assert "restarting" in capsys.readouterr().err
    replaced = [p for p in cfg.out.iterdir() if p.name.startswith("replaced-")]
    assert len(replaced) == 1
    assert {p.relative_to(replaced[0]): b for p, b in _files(replaced[0]).items()} == before  # all of it, intact
    assert rows(cfg.out) == rows(tmp_path / "fresh")  # the new run is a run from the start
    assert "restart" not in (cfg.out / "config.yaml").read_text()


# ---- 3. every file read is checked --------------------------------------------------------------------
def _damage_row(path: Path, line: int, change) -> None:
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    table[line - 1] = change(table[line - 1])
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(table)


@pytest.mark.parametrize(
    ("change", "says"),
    [(lambda r: r[:16], f"16 of {len(run_folder.CSV_COLUMNS)} fields"), (lambda r: r[:3] + ["1.5e"] + r[4:], "score_success is '1.5e'"),
     (lambda r: ["x"] + r[1:], "episode is 'x'")],
    ids=["too few fields", "not a number", "no episode number"],
)
def test_a_malformed_row_is_one_line_and_exit_2_and_changes_nothing(tmp_path, monkeypatch, capsys, change, says):
    cfg = cfg_for(tmp_path, episodes=10)
    with pytest.raises(RuntimeError, match="simulated crash"):
        train(cfg, env=_CrashAt(6))  # checkpoint at 4, 6 rows
    whole = (cfg.out / "episodes.csv").read_bytes()
    _damage_row(cfg.out / "episodes.csv", 3, change)  # episode 1, within the checkpoint
    before = _files(cfg.out)
    monkeypatch.setattr(training, "make_env", lambda c: toy())
    assert training.train_cli(cfg) == 2
    line = _one_line(capsys)
    assert "episodes.csv, line 3: a torn or malformed row" in line and says in line, line
    assert _files(cfg.out) == before
    with pytest.raises(EpisodesError, match="line 3"):
        run_folder.read_episodes(cfg.out)
    (cfg.out / "episodes.csv").write_bytes(whole)
    _damage_row(cfg.out / "episodes.csv", 7, change)  # the last row, with its line break: refused too
    with pytest.raises(EpisodesError, match="line 7"):
        run_folder.truncate_episodes(cfg.out, 4)


def test_only_a_torn_last_row_beyond_the_checkpoint_is_dropped(tmp_path):
    path = tmp_path / "episodes.csv"
    full = ",".join(map(str, range(len(run_folder.CSV_COLUMNS))))

    def log(*rows_: str, end: str = "\n") -> None:
        path.write_text(",".join(run_folder.CSV_COLUMNS) + "\n" + "\n".join(rows_) + end)

    log(*[full.replace("0,", f"{i},", 1) for i in range(3)], full.replace("0,", "3,", 1)[:40], end="")
    run_folder.truncate_episodes(tmp_path, 3)  # the torn row (the 4th) is beyond: dropped
    assert path.read_text().count("\n") == 4
    log(*[full.replace("0,", f"{i},", 1) for i in range(3)], full.replace("0,", "3,", 1)[:-1], end="")
    with pytest.raises(EpisodesError, match="line 5: a torn row among the 4 episodes"):
        run_folder.truncate_episodes(tmp_path, 4)  # every field, a value cut short: no line break
    with pytest.raises(EpisodesError, match="line 5: a torn or malformed row.*no line break"):
        run_folder.read_episodes(path)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A finished toy run (read-only: copy it to damage it)."""
    cfg = cfg_for(tmp_path_factory.mktemp("trained"), episodes=2)
    train(cfg, env=toy())
    return cfg.out


def _copy(src: Path, dst: Path) -> Path:
    import shutil

    shutil.copytree(src, dst)
    return dst


@pytest.mark.parametrize(
    ("damage", "says"),
    [(lambda run: (run / "config.yaml").write_text("mission: [pam\n"), "cannot read"),
     (lambda run: (run / "config.yaml").write_text("mission: pam\nepisodes: 0\n"), "settings this version cannot use"),
     (lambda run: (run / "policy.msgpack").write_bytes(b""), "the file is empty"),
     (lambda run: (run / "policy.msgpack").write_bytes((run / "policy.msgpack").read_bytes()[:100]), "truncated"),
     (lambda run: (run / "policy.msgpack").write_bytes(b"\xc1" * 64), "not a policy file"),
     (lambda run: (run / "policy.msgpack").write_bytes(b"\x81\xa6params\x80"), "does not fit the run's networks")],
    ids=["config.yaml not YAML", "config.yaml of no version", "empty policy", "truncated policy", "corrupt policy",
         "policy of other networks"],
)
def test_evaluate_of_a_damaged_run_is_one_line_and_exit_2(trained, tmp_path, monkeypatch, capsys, damage, says):
    import sesac.evaluation as evaluation

    run = _copy(trained, tmp_path / "run")
    damage(run)
    monkeypatch.setattr(evaluation, "make_env", lambda c: toy())
    assert main(["evaluate", str(run), "--episodes", "1"]) == 2
    line = _one_line(capsys, "sesac evaluate: error: ")
    assert says in line, line
    assert not (run / "eval").exists()


def test_a_checkpoint_that_is_no_npz_gets_no_advice_to_unpickle_it(tmp_path):
    path = tmp_path / "latest.npz"
    for content, says in ((b"not a checkpoint", r"not a checkpoint \(.npz\) file"), (b"", "empty or truncated")):
        path.write_bytes(content)
        with pytest.raises(CheckpointError, match=says) as err:
            run_folder.load_checkpoint(path)
        assert "pickle" not in str(err.value) and "unsafe" not in str(err.value)


# ---- fault injection: a write cut short, a kill during a checkpoint --------------------------------------
@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    cfg = cfg_for(tmp_path_factory.mktemp("full"), episodes=10)
    train(cfg, env=toy())
    return cfg.out


def test_an_episodes_write_that_fails_half_way_leaves_a_folder_that_resumes(tmp_path, monkeypatch, uninterrupted):
    real = run_folder.EpisodeLog.append

    def half_then_full_disk(self, row):
        if row["episode"] == 6:
            self._file.write(",".join(run_folder.format_value(row[c]) for c in run_folder.CSV_COLUMNS)[:37])
            self._file.flush()
            raise OSError(errno.ENOSPC, "No space left on device", "episodes.csv")
        real(self, row)

    monkeypatch.setattr(run_folder.EpisodeLog, "append", half_then_full_disk)
    cfg = cfg_for(tmp_path, episodes=10)
    with pytest.raises(training.RunWriteError, match="No space left"):
        train(cfg, env=toy())
    assert not (cfg.out / "episodes.csv").read_text().endswith("\n")  # a torn last row
    monkeypatch.undo()
    assert train(cfg, env=toy())["finished"]
    assert rows(cfg.out) == rows(uninterrupted)
    assert (cfg.out / "policy.msgpack").read_bytes() == (uninterrupted / "policy.msgpack").read_bytes()


def _episode_of(checkpoint: str | Path) -> int:
    with np.load(checkpoint, allow_pickle=False) as z:
        return json.loads(z["meta.json"].tobytes().decode())["episode"]


def test_a_checkpoint_write_cut_between_temp_file_and_rename_keeps_the_previous_one(tmp_path, monkeypatch,
                                                                                   uninterrupted):
    real = os.replace

    def fails_at_second_checkpoint(src, dst):
        if str(dst).endswith("latest.npz") and _episode_of(src) == 8:
            raise OSError(errno.EIO, "Input/output error", str(dst))
        real(src, dst)

    monkeypatch.setattr(run_folder.os, "replace", fails_at_second_checkpoint)
    cfg = cfg_for(tmp_path, episodes=10)
    with pytest.raises(training.RunWriteError, match="Input/output error"):
        train(cfg, env=toy())
    monkeypatch.undo()
    assert run_folder.checkpoint_episode(cfg.out) == 4  # the previous checkpoint, whole
    assert train(cfg, env=toy())["finished"]
    assert rows(cfg.out) == rows(uninterrupted)


_WRITER = textwrap.dedent("""
    import sys
    from pathlib import Path
    import numpy as np
    from sesac.run_folder import save_checkpoint
    path = Path(sys.argv[1])
    for episode in range(1, 10_000):
        save_checkpoint(path, {"x": np.full(2_000_000, episode, np.float32)}, {"episode": episode})
        if episode == 1:
            print("ready", flush=True)
""")


def test_a_kill_at_random_points_of_checkpoint_writes_leaves_the_previous_one_loadable(tmp_path):
    rng = np.random.default_rng(39)
    env = dict(os.environ, PYTHONPATH=str(Path(run_folder.__file__).parents[1]))
    for i, delay in enumerate(rng.uniform(0.0, 0.6, size=5)):
        path = tmp_path / f"k{i}" / "checkpoints" / "latest.npz"
        p = subprocess.Popen([sys.executable, "-c", _WRITER, str(path)], stdout=subprocess.PIPE, env=env)
        with p.stdout:
            assert p.stdout.readline().strip() == b"ready"
            time.sleep(delay)
            p.send_signal(signal.SIGKILL)
            p.wait()
        arrays, meta = run_folder.load_checkpoint(path)
        assert meta["episode"] >= 1 and np.all(arrays["x"] == meta["episode"]), (delay, meta)


# ---- 5. Ctrl-C belongs to the caller of the library -------------------------------------------------------
class _SeesSigint(ToyReachEnv):
    def __init__(self, interrupt_at: int | None = None, times: int = 1) -> None:
        super().__init__(start_distance=2.5, step_size=0.3, arena=4.0, max_steps=12)
        self.handlers, self.resets, self.interrupt_at, self.times = [], 0, interrupt_at, times

    def reset(self, **kw):
        self.resets += 1
        return super().reset(**kw)

    def step(self, action):
        self.handlers.append(signal.getsignal(signal.SIGINT))
        if self.resets == self.interrupt_at and self._t == 0:
            for _ in range(self.times):
                os.kill(os.getpid(), signal.SIGINT)
        return super().step(action)


def test_the_library_leaves_sigint_to_its_caller_unless_asked(tmp_path):
    before = signal.getsignal(signal.SIGINT)
    env = _SeesSigint()
    train(cfg_for(tmp_path, "plain", episodes=2), env=env)
    assert set(env.handlers) == {before}  # never replaced during the run
    env = _SeesSigint(interrupt_at=2)
    with pytest.raises(KeyboardInterrupt):  # Ctrl-C stops the caller (pytest) at once
        train(cfg_for(tmp_path, "stopped", episodes=4), env=env)
    assert not (tmp_path / "stopped" / LOCK_FILE).exists()
    env = _SeesSigint()
    train(cfg_for(tmp_path, "asked", episodes=2), env=env, handle_interrupt=True)
    assert all(h is not before for h in env.handlers)  # the run's own handler, during the run only
    assert signal.getsignal(signal.SIGINT) is before


def test_a_second_ctrl_c_aborts_with_one_line_and_the_checkpoint_intact(tmp_path, monkeypatch, capsys):
    cfg = cfg_for(tmp_path, episodes=8)
    monkeypatch.setattr(training, "make_env", lambda c: _SeesSigint(interrupt_at=6, times=2))
    assert training.train_cli(cfg) == 130
    err = capsys.readouterr().err
    assert "Traceback" not in err and "sesac train: aborted; the last checkpoint is intact" in err, err
    assert run_folder.checkpoint_episode(cfg.out) == 4 and not (cfg.out / LOCK_FILE).exists()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
