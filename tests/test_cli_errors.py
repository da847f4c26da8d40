"""Every bad input of every command: one line on stderr naming the option, exit code 2, no work.

The commands' work functions are replaced by one that fails the test, so each case also proves
that the input is checked before anything runs (and no training starts: these tests are fast).
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

import pytest

from sesac.cli import COMMANDS, main

# Placeholders in the argument lists, replaced by paths of each test's tmp_path.
FILE, DIR, MISSING, UNWRITABLE = "{file}", "{dir}", "{missing}", "{unwritable}"

CASES = [
    # sesac train: each section's __post_init__, the checks across sections, validate()
    (["train", "--seed", "-1"], "--seed", "-1"),
    (["train", "--seed", "abc"], "--seed", "abc"),
    (["train", "--episodes", "0"], "--episodes", "at least 1"),
    (["train", "--env.agent-hz", "7"], "--env.agent-hz", "divisor of --env.sim-hz 120"),
    (["train", "--env.sim-hz", "0"], "--env.sim-hz", "at least 1"),
    (["train", "--env.aircraft", "nope"], "--env.aircraft", "f16"),
    (["train", "--mission", "moon"], "--mission", "pam, mtcm"),
    (["train", "--method", "ddpg"], "--method", "sesac"),
    (["train", "--agent.sac.update-schedule", "often"], "--agent.sac.update-schedule", "episode"),
    (["train", "--agent.sac.positive-ratio", "2"], "--agent.sac.positive-ratio", "[0, 1]"),
    (["train", "--agent.network.encoder-channels", "-1"], "--agent.network.encoder-channels", "at least 0"),
    (["train", "--agent.sac.batch-size", "0"], "--agent.sac.batch-size", "at least 1"),
    (["train", "--agent.sac.batch-size", "-3"], "--agent.sac.batch-size", "-3"),
    (["train", "--agent.gamma", "1.5"], "--agent.gamma", "[0, 1)"),
    (["train", "--agent.gamma", "1"], "--agent.gamma", "[0, 1)"),
    (["train", "--agent.sac.tau", "2"], "--agent.sac.tau", "(0, 1], got 2.0"),
    (["train", "--agent.sac.tau", "0"], "--agent.sac.tau", "(0, 1]"),
    (["train", "--agent.sac.actor-lr", "-1"], "--agent.sac.actor-lr", "positive"),
    (["train", "--agent.sac.critic-lr", "0"], "--agent.sac.critic-lr", "positive"),
    (["train", "--agent.sac.critic-lr", "-0.001"], "--agent.sac.critic-lr", "positive"),
    (["train", "--agent.success-score", "nan"], "--agent.success-score", "finite"),
    (["train", "--agent.sac.alpha-cool", "0"], "--agent.sac.alpha-cool", "positive"),
    (["train", "--agent.sac.cool-down-threshold", "0"], "--agent.sac.cool-down-threshold", "at least 1"),
    (["train", "--agent.ppo.n-steps", "0"], "--agent.ppo.n-steps", "at least 1"),
    (["train", "--agent.curriculum.pam.window", "2"], "--agent.curriculum.pam.window", "N (5)"),
    (["train", "--agent.curriculum.mtcm.window", "9"], "--agent.curriculum.mtcm.window", "N (10)"),
    (["train", "--agent.sac.learning-starts", "-1"], "--agent.sac.learning-starts", "at least 0"),
    (["train", "--checkpoint-every", "0"], "--checkpoint-every", "at least 1"),
    (["train", "--agent.network.encoder-init", "oldest"], "--agent.network.encoder-init", "newest"),
    (["train", "--agent.network.encoder-init", "newest", "--agent.network.encoder-channels", "0"],
     "--agent.network.encoder-init", "--agent.network.encoder-channels 0"),
    (["train", "--agent.algorithm", "ppo"], "--agent.algorithm", "the method's"),
    (["train", "--fork-from", MISSING], "--fork-from", "not a folder"),
    (["train", "--fork-from", FILE], "--fork-from", "not a folder"),
    (["train", "--fork-from", DIR], "--fork-from", "with a checkpoint"),
    (["train", "--trajectory-every", "-1"], "--trajectory-every", "at least 0"),
    (["train", "--agent.reward-scale", "0"], "--agent.reward-scale", "positive"),
    (["train", "--agent.reward-scale", "inf"], "--agent.reward-scale", "positive"),
    (["train", "--agent.shaping-scale", "-1"], "--agent.shaping-scale", "at least 0"),
    (["train", "--env.max-time-s", "0"], "--env.max-time-s", "positive"),
    (["train", "--method", "sesac", "--env.max-time-s", "30000"], "--env.max-time-s", "buffers"),
    (["train", "--env.angle-encoding", "degrees"], "--env.angle-encoding", "sincos"),
    (["train", "--env.distance-encoding", "log"], "--env.distance-encoding", "symlog"),
    (["train", "--env.pam-overshoot", "behind"], "--env.pam-overshoot", "passed"),
    (["train", "--mission", "mtcm", "--env.pam-overshoot", "passed"], "--env.pam-overshoot", "--mission mtcm"),
    (["train", "--env.mtcm-aspect-angle", "2d"], "--env.mtcm-aspect-angle", "--mission pam"),
    (["train", "--env.no-mtcm-success-ends"], "--env.mtcm-success-ends", "--mission pam"),
    (["train", "--agent.sac.critic-lr-final", "0"], "--agent.sac.critic-lr-final", "a positive number"),
    (["train", "--agent.sac.replay-capacity", "999"], "--agent.sac.replay-capacity", "in [1000, 10000000]"),
    (["train", "--method", "ppo", "--agent.sac.replay-capacity", "200000"], "--agent.sac.replay-capacity", "SAC-family"),
    (["train", "--agent.sac.updates-per-step", "0"], "--agent.sac.updates-per-step", "in [1, 16]"),
    (["train", "--method", "sesac", "--agent.ppo.normalize-reward"], "--agent.ppo.normalize-reward", "--method ppo"),
    (["train", "--method", "ppo", "--agent.sac.updates-per-step", "2"], "--agent.sac.updates-per-step", "SAC-family"),
    (["train", "--method", "ppo", "--agent.sac.critic-lr-final", "1e-4"], "--agent.sac.critic-lr-final", "SAC-family"),
    (["train", "--env.mtcm-cone-reward", "streak"], "--env.mtcm-cone-reward", "--mission pam"),
    (["train", "--mission", "mtcm", "--env.mtcm-cone-reward", "streak", "--env.no-mtcm-success-ends"],
     "--env.mtcm-cone-reward", "--env.no-mtcm-success-ends"),
    (["train", "--mission", "mtcm", "--env.mtcm-cone-reward", "never"], "--env.mtcm-cone-reward", "streak"),
    (["train", "--tau", "1e-3"], "--tau", "did you mean --agent.sac.tau?"),
    (["train", "--no-mtcm-success-ends"], "--no-mtcm-success-ends", "did you mean --env.no-mtcm-success-ends?"),
    (["train", "--no-such-option", "1"], "--no-such-option", "unrecognized"),
    (["train", "--out", FILE], "--out", "is a file"),
    (["train", "--out", f"{FILE}/run"], "--out", "is a file"),
    (["train", "--out", f"{UNWRITABLE}/run"], "--out", "writable"),
    # sesac fly
    (["fly", "--episodes", "0"], "--episodes", "at least 1"),
    (["fly", "--seed", "-1"], "--seed", "at least 0"),
    (["fly", "--agent-hz", "7"], "--agent-hz", "divisor"),
    (["fly", "--aircraft", "nope"], "--aircraft", "f16"),
    (["fly", "--policy", "smart"], "--policy", "scripted"),
    (["fly", "--mission", "mtcm", "--fly-on", "10"], "--fly-on", "with --suite"),
    (["fly", "--suite", "randomized", "--fly-on", "10"], "--fly-on", "--mission mtcm"),
    (["fly", "--mission", "mtcm", "--suite", "randomized", "--fly-on", "0"], "--fly-on", "positive"),
    (["fly", "--suite", "maneuvers"], "--suite", "--mission mtcm"),
    (["train", "--mission", "pam", "--env.starts", "maneuvers"], "--env.starts", "--mission pam"),
    (["fly", "--out", FILE], "--out", "is a file"),
    (["fly", "--out", UNWRITABLE], "--out", "writable"),
    # sesac evaluate
    (["evaluate", DIR, "--episodes", "0"], "--episodes", "at least 1"),
    (["evaluate", DIR, "--seed", "-1"], "--seed", "at least 0"),
    (["evaluate", DIR, "--action-noise", "-0.1"], "--action-noise", "at least 0"),
    (["evaluate", DIR, "--action-noise", "1", "--suite", "randomized"], "--action-noise", "with --suite"),
    (["evaluate", DIR, "--fly-on", "10"], "--fly-on", "with --suite"),
    (["evaluate", DIR, "--suite", "randomized", "--fly-on", "-1"], "--fly-on", "positive"),
    (["evaluate", MISSING], "RUN", "does not exist"),
    (["evaluate", FILE], "RUN", "not a folder"),
    (["evaluate", DIR], "RUN", "config.yaml"),
    (["evaluate", DIR, "--suite", "moon"], "--suite", "got 'moon'"),
    (["evaluate", DIR, "--out", ""], "--out", "must be a path, got ''"),
    (["evaluate", DIR, "--out="], "--out", "must be a path, got ''"),
    (["evaluate", ""], "positional", "must be a path, got ''"),
    (["train", "--out", ""], "--out", "must be a path, got ''"),
    (["train", "--out="], "--out", "must be a path, got ''"),
    (["train", "--seeds", "0,1"], "--seeds", "did you mean --seed?"),
    (["train", "--restat"], "--restat", "did you mean --restart?"),
    (["evaluate"], "RUN", "missing"),
    # sesac compare
    (["compare", "--seeds", "-1"], "--seeds", "negative"),
    (["compare", "--seeds", "0,x"], "--seeds", "not an integer"),
    (["compare", "--methods", "sac,ddpg"], "--methods", "ddpg"),
    (["compare", "--methods", "sac,,ppo"], "--methods", "empty name in 'sac,,ppo'"),
    (["compare", "--methods", "sac,ppo,"], "--methods", "empty name"),
    (["compare", "--seeds", "0,,1"], "--seeds", "empty name"),
    (["compare", "--seed", "1"], "--seed", "did you mean --seeds?"),
    (["compare", "--out", ""], "--out", "must be a path"),
    (["fly", "--out", ""], "--out", "must be a path"),
    (["compare", "--mission", "moon"], "--mission", "moon"),
    (["compare", "--episodes", "0"], "--episodes", "at least 1"),
    (["compare", "--workers", "0"], "--workers", "at least 1"),
    (["compare", "--agent.reward-scale", "-1"], "--agent.reward-scale", "positive"),
    (["compare", "--agent.sac.tau", "0"], "--agent.sac.tau", "(0, 1]"),
    (["compare", "--mission", "pam", "--env.no-mtcm-success-ends"], "--env.mtcm-success-ends", "--mission pam"),
    (["compare", "--mission", "mtcm", "--env.pam-overshoot", "passed"], "--env.pam-overshoot", "--mission mtcm"),
    (["compare", "--methods", "sac", "--agent.ppo.n-steps", "0"], "--agent.ppo.n-steps", "at least 1"),
    (["compare", "--tau", "5e-3"], "--tau", "did you mean --agent.sac.tau?"),
    (["compare", "--out", FILE], "--out", "is a file"),
    (["compare", "--out", f"{UNWRITABLE}/grid"], "--out", "writable"),
    # sesac report
    (["report", DIR, "--window", "0"], "--window", "at least 1"),
    (["report", DIR, "--stages", "0"], "--stages", "at least 1"),
    (["report", DIR, "--confidence", "1.5"], "--confidence", "(0, 1)"),
    (["report", DIR, "--resamples", "0"], "--resamples", "at least 1"),
    (["report", DIR, "--seed", "-1"], "--seed", "at least 0"),
    (["report", MISSING], "DIR", "not a folder"),
    (["report", DIR, "--out", FILE], "--out", "is a file"),
    # sesac bench
    (["bench", "env", "--steps", "0"], "--steps", "at least 1"),
    (["bench", "env", "--rounds", "0"], "--rounds", "at least 1"),
    (["bench", "learner", "--seconds", "0"], "--seconds", "positive"),
    (["bench", "env", "--json-out", DIR], "--json-out", "is a folder"),
    (["bench", "env", "--json-out", f"{FILE}/x.json"], "--json-out", "is a file"),
    (["bench", "fast"], "{env,learner,competence}", "env, learner, competence"),
    (["bench", "competence", "--peers", "ppo"], "--peers", "sb3-sac, sbx-sac"),
    (["bench", "competence", "--out", f"{FILE}/competence.json"], "--out", "is a file"),
]


@pytest.fixture
def no_work(monkeypatch):
    """Replace every command's work function by one that fails the test if it is called."""

    def forbidden(args):
        raise AssertionError(f"the command ran with bad input: {args}")

    for module_name, _, func_name, _ in COMMANDS.values():
        monkeypatch.setattr(importlib.import_module(module_name), func_name, forbidden)


@pytest.fixture
def paths(tmp_path) -> dict[str, str]:
    """The placeholders' paths: a regular file, an empty folder, nothing, an unwritable folder."""
    (tmp_path / "file.txt").write_text("a file\n")
    (tmp_path / "folder").mkdir()
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:  # root writes anyway: then a folder of /proc, where nobody can make a file
        (locked / "probe").touch()
        (locked / "probe").unlink()
        locked = Path("/proc")
    except OSError:
        pass
    return {FILE: str(tmp_path / "file.txt"), DIR: str(tmp_path / "folder"), MISSING: str(tmp_path / "nowhere"),
            UNWRITABLE: str(locked)}


def _fill(argv: list[str], paths: dict[str, str]) -> list[str]:
    out = []
    for a in argv:
        for key, value in paths.items():
            a = a.replace(key, value)
        out.append(a)
    return out


def _one_error_line(capsys, command: str) -> str:
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"sesac {command}: error: "), lines[0]
    return lines[0]


@pytest.mark.parametrize(("argv", "option", "says"), CASES, ids=[" ".join(c[0]) for c in CASES])
def test_bad_input_is_one_line_and_exit_code_2(argv, option, says, no_work, paths, capsys):
    if UNWRITABLE in " ".join(argv) and paths[UNWRITABLE] == "/proc" and not os.path.isdir("/proc"):
        pytest.skip("no unwritable folder to test with")
    assert main(_fill(argv, paths)) == 2
    line = _one_error_line(capsys, argv[0])
    assert option in line and says in line, line


def test_an_earlier_evaluation_is_refused_before_any_work(tmp_path, no_work, capsys):
    run = tmp_path / "run"
    (run / "eval").mkdir(parents=True)
    from sesac import run_folder
    from sesac.train_config import TrainConfig

    run_folder.write_config(run, TrainConfig.of("pam", "sesac", out=run))
    (run / "policy.msgpack").write_bytes(b"\x81\xa6params\x80")  # msgpack of {"params": {}}
    (run / "eval" / "results.json").write_text("{}")
    assert main(["evaluate", str(run)]) == 2
    line = _one_error_line(capsys, "evaluate")
    assert "earlier evaluation" in line and "--force" in line and "results.json" in line
    assert (run / "eval" / "results.json").read_text() == "{}"
    # Another --out is fine: the work function is reached (and here refuses to run).
    with pytest.raises(AssertionError, match="ran with bad input"):
        main(["evaluate", str(run), "--out", str(tmp_path / "eval2")])
    with pytest.raises(AssertionError, match="ran with bad input"):
        main(["evaluate", str(run), "--force"])


def test_errors_of_the_work_itself_are_not_taken_for_input_errors(monkeypatch, tmp_path):
    import sesac.training

    def fails(cfg):
        raise ValueError("a bug in the work, not in the input")

    monkeypatch.setattr(sesac.training, "train_cli", fails)
    with pytest.raises(ValueError, match="a bug in the work"):
        main(["train", "--out", str(tmp_path / "run")])


def test_help_is_not_an_error(no_work, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["train", "--help"])
    assert exit_.value.code == 0 and "--agent.sac.tau" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_:
        main(["train", "--help-all"])
    assert exit_.value.code == 0 and "--agent.sac.q-target-max" in capsys.readouterr().out


def test_an_optional_choice_lists_no_none(no_work, tmp_path, capsys):
    assert main(["evaluate", str(tmp_path), "--suite", "moon"]) == 2
    line = _one_error_line(capsys, "evaluate")
    assert "None" not in line and all(name in line for name in ("nominal", "randomized", "wind")), line
    with pytest.raises(SystemExit):
        main(["evaluate", "--help"])
    shown = capsys.readouterr().out
    assert "--suite {nominal,randomized,wind,maneuvers}" in shown and "{None," not in shown and ",None}" not in shown


def test_train_help_shows_restart(no_work, capsys):
    with pytest.raises(SystemExit):
        main(["train", "--help"])
    assert "--restart" in capsys.readouterr().out


def test_a_reader_that_goes_away_is_no_traceback(tmp_path):
    import subprocess
    import sys

    env = dict(os.environ, PYTHONPATH=str(Path(__file__).parents[1] / "src"))
    for argv in (["train", "--help"], ["--help"]):
        p = subprocess.Popen([sys.executable, "-m", "sesac.cli", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             env=env)
        p.stdout.close()  # as `| head` does, before the command writes
        with p.stderr:
            err = p.stderr.read().decode()
        p.wait(timeout=60)
        assert "Traceback" not in err and "Exception ignored" not in err and "BrokenPipe" not in err, err


def test_ctrl_c_outside_a_command_s_own_handling_is_one_line(monkeypatch, capsys):
    import sesac.fly

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(sesac.fly, "fly", interrupted)
    assert main(["fly", "--episodes", "1"]) == 130
    captured = capsys.readouterr()
    assert captured.err.strip() == "sesac fly: interrupted" and "Traceback" not in captured.err
