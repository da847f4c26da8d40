"""The grid runner: validation, skip finished runs, resume unfinished ones, local pool, Ray."""

from __future__ import annotations

import importlib.util
import json
import multiprocessing
import os
import signal
import subprocess
import sys

import pandas as pd
import pytest
import tyro
import yaml

from sesac.config import AgentConfig, EnvConfig, NetworkConfig, SACConfig
from sesac.experiments.grid import CompareArgs, GridError, compare_cli, parse_compare, parse_grid, run_grid
from sesac.experiments.layout import read_grid_file, run_dir
from sesac.threads import THREAD_ENV
from sesac.train_config import TrainConfig
from tests.experiments import exp_fakes
from tests.experiments.exp_fakes import failing_run, fake_run, forbidden_run, interrupted_run


def _args(tmp_path, **kw) -> CompareArgs:
    base = {"mission": "pam", "methods": "sac,sesac", "seeds": "0,1", "episodes": 12, "out": tmp_path / "grid"}
    return CompareArgs(**{**base, **kw})


def _quiet(_msg: str) -> None:
    pass


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"mission": "moon"}, "unknown mission"),
        ({"methods": "sac,ddpg"}, "unknown method"),
        ({"methods": " , "}, "empty"),
        ({"seeds": ""}, "empty"),
        ({"seeds": "0,x"}, "not an integer"),
        ({"seeds": "0,0"}, "more than once"),
        ({"seeds": "-1"}, "negative"),
        ({"episodes": 0}, "at least 1"),
        ({"workers": 0}, "at least 1"),
    ],
)
def test_bad_requests_fail_before_anything_runs(tmp_path, capsys, kw, match):
    args = _args(tmp_path, **kw)
    with pytest.raises(GridError, match=match):
        parse_grid(args)
    assert compare_cli(args, run_fn=forbidden_run) == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "grid").exists()


def test_parse_grid_normalises_and_orders(tmp_path):
    grid = parse_grid(_args(tmp_path, mission="PAM", methods="SeSAC, sac-pc ,ppo", seeds="2,0"))
    assert (grid.mission, grid.methods, grid.seeds) == ("pam", ("sesac", "sac-pc", "ppo"), (2, 0))
    # Seed-major: every method's first seed before any second seed.
    assert [(r.method, r.seed) for r in grid.runs][:3] == [("sesac", 2), ("sac-pc", 2), ("ppo", 2)]
    assert grid.runs[0].run_dir == tmp_path / "grid" / "pam" / "sesac" / "seed2"


def test_every_run_of_a_grid_trains_on_its_start_distribution(tmp_path, monkeypatch):
    import sesac.training
    from sesac.experiments.grid import train_run

    args = parse_compare(["--methods", "ppo,sesac", "--seeds", "0", "--episodes", "4", "--out", str(tmp_path),
                          "--env.starts", "randomized", "--env.wind", "light", "--agent.sac.tau", "5e-3"],
                         "sesac compare", "")
    seen = []
    monkeypatch.setattr(sesac.training, "train", lambda cfg, **kw: seen.append(cfg))
    for spec in parse_grid(args).runs:
        train_run(spec)
    assert [(c.method, c.env.starts, c.env.wind, c.agent.sac.tau) for c in seen] == [
        ("ppo", "randomized", "light", 1e-4), ("sesac", "randomized", "light", 5e-3)]
    # Each run is its method's preset and the grid's options, nothing else.
    assert seen[1] == TrainConfig.of("pam", "sesac", {"env.starts": "randomized", "env.wind": "light",
                                                      "agent.sac.tau": 5e-3}, episodes=4, seed=0,
                                     out=seen[1].out, progress=False)


def test_the_default_grid_is_the_papers_five_and_ours(tmp_path):
    grid = parse_grid(_args(tmp_path, methods=CompareArgs().methods))
    assert grid.methods == ("ppo", "sac", "sac-p", "sac-pc", "sesac", "sesac-tuned")
    # Legacy names still make (and resume) the runs made with them.
    assert parse_grid(_args(tmp_path, methods="sesac-plus4,sesac-plus6")).methods == ("sesac-plus4", "sesac-plus6")


def test_compare_args_parse_with_tyro(tmp_path):
    args = tyro.cli(
        CompareArgs,
        args=["--mission", "mtcm", "--methods", "sac,sesac", "--seeds", "3", "--episodes", "5", "--out", str(tmp_path)],
    )
    assert (args.mission, args.methods, args.seeds, args.episodes, args.out) == ("mtcm", "sac,sesac", "3", 5, tmp_path)
    assert args.workers is None and args.ray_address is None


def test_skips_finished_and_resumes_unfinished(tmp_path):
    grid = parse_grid(_args(tmp_path))
    # A finished run: must not be touched.
    fake_run(grid.runs[0])
    finished_csv = (grid.runs[0].run_dir / "episodes.csv").read_text()
    # An interrupted run: 5 of 12 episodes, no summary.json.
    partial = grid.runs[1].run_dir
    partial.mkdir(parents=True)
    exp_fakes.episode_log(exp_fakes.synthetic_scores("sesac", 0, 5)).to_csv(partial / "episodes.csv", index=False)

    results = run_grid(grid, workers=1, run_fn=fake_run, log=_quiet)

    status = {(r.spec.method, r.spec.seed): r.status for r in results}
    assert status == {("sac", 0): "skipped", ("sesac", 0): "done", ("sac", 1): "done", ("sesac", 1): "done"}
    assert (grid.runs[0].run_dir / "calls.txt").read_text() == "call\n"  # only the setup call
    assert (grid.runs[0].run_dir / "episodes.csv").read_text() == finished_csv
    # The interrupted run went on in its own folder, from episode 5.
    log = pd.read_csv(partial / "episodes.csv")
    assert log["episode"].tolist() == list(range(12))
    assert (partial / "summary.json").is_file()
    # A second pass skips everything.
    again = run_grid(grid, workers=1, run_fn=forbidden_run, log=_quiet)
    assert {r.status for r in again} == {"skipped"}


def test_grid_json_records_the_grid_and_refuses_other_episode_counts(tmp_path):
    assert compare_cli(_args(tmp_path, seeds="0", workers=1), run_fn=fake_run) == 0
    grids = read_grid_file(tmp_path / "grid")
    assert grids["pam"].episodes == 12 and grids["pam"].methods == ("sac", "sesac") and grids["pam"].seeds == (0,)
    # More seeds extend it; another mission gets its own entry.
    assert compare_cli(_args(tmp_path, seeds="1", methods="sac", workers=1), run_fn=fake_run) == 0
    assert compare_cli(_args(tmp_path, mission="mtcm", episodes=7, seeds="0", workers=1), run_fn=fake_run) == 0
    grids = read_grid_file(tmp_path / "grid")
    assert grids["pam"].seeds == (0, 1) and grids["mtcm"].episodes == 7
    # A different episode count for pam is refused before anything runs.
    with pytest.raises(GridError, match="12 episodes"):
        run_grid(parse_grid(_args(tmp_path, episodes=30)), run_fn=forbidden_run, log=_quiet)


def test_two_drivers_on_one_folder_keep_every_entry_of_grid_json(tmp_path):
    # Two `sesac compare` started at once on one --out once raced on grid.json's temporary file
    # (the loser died with FileNotFoundError) and could drop each other's seeds.
    ctx = multiprocessing.get_context("spawn")
    start = ctx.Event()
    out = str(tmp_path / "grid")
    seeds = [list(range(0, 80, 2)), list(range(1, 80, 2))]
    procs = [ctx.Process(target=exp_fakes.record_seeds, args=(out, s, start)) for s in seeds]
    for p in procs:
        p.start()
    start.set()
    for p in procs:
        p.join(timeout=120)
    assert [p.exitcode for p in procs] == [0, 0]
    assert read_grid_file(tmp_path / "grid")["pam"].seeds == tuple(range(80))
    assert sorted(f.name for f in (tmp_path / "grid").iterdir()) == ["grid.json", "grid.json.lock"]


def test_foreign_grid_json_and_run_folders_are_refused(tmp_path):
    out = tmp_path / "grid"
    out.mkdir()
    (out / "grid.json").write_text(json.dumps({"something": "else"}))
    with pytest.raises(GridError, match="not written by"):
        run_grid(parse_grid(_args(tmp_path)), run_fn=forbidden_run, log=_quiet)
    (out / "grid.json").unlink()
    d = run_dir(out, "pam", "sac", 0)
    d.mkdir(parents=True)
    (d / "config.yaml").write_text(yaml.safe_dump({"train": {"mission": "pam", "method": "ppo", "seed": 0}}))
    with pytest.raises(GridError, match="method='ppo'"):
        run_grid(parse_grid(_args(tmp_path)), run_fn=forbidden_run, log=_quiet)


def test_a_failing_run_does_not_stop_the_others(tmp_path, capsys):
    assert compare_cli(_args(tmp_path, seeds="0", workers=1), run_fn=failing_run) == 1
    err = capsys.readouterr().err
    assert "pam/sac/seed0 failed" in err and "simulated training failure" in err
    assert (tmp_path / "grid" / "pam" / "sesac" / "seed0" / "summary.json").is_file()


def _started(grid) -> list[str]:
    return [s.name for s in grid.runs if (s.run_dir / "calls.txt").is_file()]


def test_ctrl_c_in_a_run_stops_the_grid_without_starting_the_next_runs(tmp_path, capsys):
    # Sequentially: the first run is stopped by Ctrl-C (training returns unfinished); nothing else starts.
    assert compare_cli(_args(tmp_path, workers=1), run_fn=interrupted_run) == 130
    assert "interrupted; rerun the same command" in capsys.readouterr().err
    assert _started(parse_grid(_args(tmp_path))) == ["pam/sac/seed0"]


def test_sigint_stops_a_grid_started_with_sigint_ignored(tmp_path):
    # `sesac compare ... &` from a shell without job control starts with SIGINT ignored; the driver
    # must still stop on `kill -INT` (a Ray grid's workers never see the signal themselves).
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        assert compare_cli(_args(tmp_path, workers=1), run_fn=exp_fakes.self_interrupting_run) == 130
    finally:
        signal.signal(signal.SIGINT, previous)
    assert not (run_dir(tmp_path / "grid", "pam", "sac", 0) / "summary.json").exists()


def test_ctrl_c_in_the_pool_keeps_the_queued_runs_from_starting(tmp_path):
    # Four runs on two workers: the pool hands a worker its next run before the first ends; the
    # stop event set by the interrupted run must keep it (and the rest) from starting.
    grid = parse_grid(_args(tmp_path))
    results = run_grid(grid, workers=2, run_fn=interrupted_run, log=_quiet)
    assert {r.status for r in results} == {"interrupted"}
    assert 1 <= len(_started(grid)) <= 2
    assert sum("not started" in r.error for r in results) == 4 - len(_started(grid))


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="needs CPU affinity (Linux)")
@pytest.mark.parametrize("workers", [1, 2])
def test_every_local_run_has_one_core_and_one_thread(tmp_path, monkeypatch, workers):
    # A single worker's runs go in the driver process; they must get the settings a pool worker
    # gets, or they compute differently in the last bits (a grid's last run once did).
    monkeypatch.delenv("XLA_FLAGS", raising=False)
    before = os.sched_getaffinity(0)
    cpus = sorted(before)
    if workers > len(cpus):
        pytest.skip("needs two cores")
    assert compare_cli(_args(tmp_path, workers=workers), run_fn=exp_fakes.thread_settings_run) == 0
    for method, seed in (("sac", 0), ("sesac", 0), ("sac", 1), ("sesac", 1)):
        got = json.loads((run_dir(tmp_path / "grid", "pam", method, seed) / "threads.json").read_text())
        assert len(got["cpus"]) == 1 and got["cpus"][0] in cpus
        assert got["env"] == {k: THREAD_ENV[k] for k in ("XLA_FLAGS", "OMP_NUM_THREADS")}
        if workers == 1:
            assert got["cpus"] == cpus[:1]
    assert os.sched_getaffinity(0) == before and "XLA_FLAGS" not in os.environ  # restored


_THREADS_AFTER_JAX_STARTS = """
import json, os, sys
mask = os.sched_getaffinity(0)
if sys.argv[1] == "pinned":
    os.sched_setaffinity(0, {min(mask)})
if sys.argv[1] == "ray-task":
    from sesac.experiments.grid import start_jax_as_on_one_core
    start_jax_as_on_one_core()
import time
import jax
jax.devices()
samples = []  # a helper thread may come and go while JAX settles: the pool is what stays
for _ in range(10):
    samples.append([int(t) for t in os.listdir("/proc/self/task")])
    time.sleep(0.05)
tids = min(samples, key=len)
print(json.dumps({"threads": len(tids), "full_mask": all(os.sched_getaffinity(t) == mask for t in tids)}))
"""


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux thread affinity")
def test_a_ray_task_starts_jax_as_a_pinned_process_does(tmp_path):
    # XLA sizes its thread pool from the affinity mask it finds at start, and a run's last bits
    # depend on that size. A Ray task pins itself only while JAX starts.
    if len(os.sched_getaffinity(0)) < 2:
        pytest.skip("needs two cores")
    env = {**os.environ, **THREAD_ENV}

    def threads(mode: str) -> dict:
        out = subprocess.run(
            [sys.executable, "-c", _THREADS_AFTER_JAX_STARTS, mode], env=env, capture_output=True, text=True, check=True
        )
        return json.loads(out.stdout.strip().splitlines()[-1])

    pinned, ray_task, free = threads("pinned"), threads("ray-task"), threads("free")
    assert free["threads"] > pinned["threads"]  # the pool's size does depend on the mask here
    assert ray_task == {"threads": pinned["threads"], "full_mask": True}


def test_local_process_pool_runs_two_at_once(tmp_path):
    grid = parse_grid(_args(tmp_path, seeds="0"))
    results = run_grid(grid, workers=2, run_fn=fake_run, log=_quiet)
    assert [r.status for r in results] == ["done", "done"]
    for spec in grid.runs:
        assert (spec.run_dir / "summary.json").is_file()
        assert len(pd.read_csv(spec.run_dir / "episodes.csv")) == 12


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray is not installed (pip install 'sesac[ray]')")
# Starting Ray forks this process; when other tests have imported JAX here, JAX's fork hook warns
# (the `sesac compare` driver never imports JAX, so the product does not meet this).
@pytest.mark.filterwarnings(r"ignore:os\.fork\(\) was called:RuntimeWarning")
def test_local_ray_runs_a_two_run_grid(tmp_path):
    import ray
    import ray.cloudpickle

    # The fake lives in the tests folder, which Ray's workers cannot import: send it by value.
    ray.cloudpickle.register_pickle_by_value(exp_fakes)
    try:
        grid = parse_grid(_args(tmp_path, seeds="0"))
        # The grid starts a local Ray with num_cpus=workers=2 and shuts it down at the end.
        results = run_grid(grid, workers=2, ray_address="local", run_fn=fake_run, log=_quiet)
        assert not ray.is_initialized()
        assert [r.status for r in results] == ["done", "done"]
        for spec in grid.runs:
            assert (spec.run_dir / "summary.json").is_file()
            assert len(pd.read_csv(spec.run_dir / "episodes.csv")) == 12
    finally:
        if ray.is_initialized():
            ray.shutdown()
        ray.cloudpickle.unregister_pickle_by_value(exp_fakes)


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray is not installed (pip install 'sesac[ray]')")
@pytest.mark.filterwarnings(r"ignore:os\.fork\(\) was called:RuntimeWarning")
def test_ctrl_c_on_ray_lets_the_running_runs_checkpoint_and_starts_no_other(tmp_path):
    import ray
    import ray.cloudpickle

    ray.cloudpickle.register_pickle_by_value(exp_fakes)
    try:
        grid = parse_grid(_args(tmp_path, methods="sac", seeds="0,1,2"))
        grid.out.mkdir(parents=True)
        (grid.out / exp_fakes.DRIVER_PID_FILE).write_text(str(os.getpid()))
        lines: list[str] = []
        # Two Ray CPUs: seeds 0 and 1 run, seed 2 waits; seed 0 sends the Ctrl-C.
        with pytest.raises(KeyboardInterrupt):
            run_grid(grid, workers=2, ray_address="local", run_fn=exp_fakes.ctrl_c_run, log=lines.append)
        assert not ray.is_initialized()
        seed0, seed1, seed2 = (spec.run_dir for spec in grid.runs)
        # Each running run got one SIGINT (a second would abort training) and wrote its checkpoint
        # before Ray was shut down; the queued run never started.
        for d in (seed0, seed1):
            assert (d / "checkpoint.txt").read_text() == "1 SIGINT\n"
            assert not (d / "summary.json").exists()
        assert not (seed2 / "calls.txt").exists()
        assert sorted(line.split()[1] for line in lines if line.startswith("interrupted ")) == [
            "pam/sac/seed0",
            "pam/sac/seed1",
            "pam/sac/seed2",
        ]
    finally:
        if ray.is_initialized():
            ray.shutdown()
        ray.cloudpickle.unregister_pickle_by_value(exp_fakes)


def test_ray_mode_without_ray_is_a_clear_error(tmp_path, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_ray(name, *a, **kw):
        if name == "ray":
            raise ImportError("No module named 'ray'")
        return real_import(name, *a, **kw)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    grid = parse_grid(_args(tmp_path, seeds="0"))
    with pytest.raises(GridError, match="needs Ray"):
        run_grid(grid, ray_address="local", run_fn=forbidden_run, log=_quiet)


def test_tau_reaches_every_sac_run_and_not_ppo(tmp_path, monkeypatch):
    import sesac.training
    from sesac.experiments import grid as grid_mod

    seen = {}
    monkeypatch.setattr(sesac.training, "train", lambda cfg, **kw: seen.__setitem__(cfg.method, cfg.agent.sac.tau))
    g = parse_grid(_args(tmp_path, methods="ppo,sac-pc,sesac", seeds="0", agent=AgentConfig(sac=SACConfig(tau=5e-3))))
    for spec in g.runs:
        grid_mod.train_run(spec)
    assert seen == {"ppo": 1e-4, "sac-pc": 5e-3, "sesac": 5e-3}
    with pytest.raises(ValueError, match="--agent.sac.tau"):
        parse_grid(_args(tmp_path, agent=AgentConfig(sac=SACConfig(tau=0.0))))


def test_ppo_options_reach_ppo_only_and_both_are_checked(tmp_path, monkeypatch):
    import sesac.training
    from sesac.experiments import grid as grid_mod

    seen = {}
    monkeypatch.setattr(sesac.training, "train", lambda cfg, **kw: seen.__setitem__(cfg.method, cfg))
    args = parse_compare(["--methods", "ppo,sesac-tuned", "--seeds", "0", "--out", str(tmp_path),
                          "--agent.ppo.n-steps", "512", "--agent.sac.replay-capacity", "200000"], "sesac compare", "")
    for spec in parse_grid(args).runs:
        grid_mod.train_run(spec)
    assert (seen["ppo"].agent.ppo.n_steps, seen["ppo"].agent.sac.replay_capacity) == (512, 100_000)
    assert (seen["sesac-tuned"].agent.ppo.n_steps, seen["sesac-tuned"].agent.sac.replay_capacity) == (2048, 200_000)
    assert seen["sesac-tuned"].agent.sac.tau == 5e-3  # what the grid leaves is the method's
    with pytest.raises(GridError, match="--agent.network.critic-layer-norm.*SAC-family"):
        parse_grid(_args(tmp_path, methods="ppo", agent=AgentConfig(network=NetworkConfig(critic_layer_norm=True))))


def test_mdp_options_reach_every_run_ppo_included(tmp_path, monkeypatch):
    import sesac.training
    from sesac.experiments import grid as grid_mod

    seen = {}
    monkeypatch.setattr(sesac.training, "train", lambda cfg, **kw: seen.__setitem__(cfg.method, cfg))
    env = EnvConfig(angle_encoding="sincos", mtcm_aspect_angle="2d", mtcm_success_ends=False, max_time_s=240.0)
    g = parse_grid(_args(tmp_path, mission="mtcm", methods="ppo,sesac", seeds="0", env=env,
                         agent=AgentConfig(reward_scale=0.1, shaping_scale=10.0)))
    for spec in g.runs:
        grid_mod.train_run(spec)
    for method, cfg in seen.items():
        assert cfg.env_settings["angle_encoding"] == "sincos" and cfg.env_settings["aspect_angle"] == "2d", method
        assert cfg.env_settings["success_ends"] is False and cfg.env_settings["max_time_s"] == 240.0, method
        assert (cfg.agent.reward_scale, cfg.agent.shaping_scale) == (0.1, 10.0), method
    # The defaults pass nothing: a grid without options makes the runs it always made.
    assert parse_grid(_args(tmp_path)).options == ()
    with pytest.raises(GridError, match="--env.pam-overshoot"):
        parse_grid(_args(tmp_path, mission="mtcm", env=EnvConfig(pam_overshoot="passed")))
    with pytest.raises(ValueError, match="--agent.shaping-scale"):
        parse_grid(_args(tmp_path, agent=AgentConfig(shaping_scale=-1.0)))


def test_a_grid_worker_handles_ctrl_c_as_the_command_line_does(tmp_path, monkeypatch):
    import sesac.training
    from sesac.experiments import grid as grid_mod

    seen = []
    monkeypatch.setattr(sesac.training, "train", lambda cfg, **kw: seen.append(kw))
    for spec in parse_grid(_args(tmp_path, methods="sac", seeds="0")).runs:
        grid_mod.train_run(spec)
    assert seen == [{"handle_interrupt": True}]  # the library's default leaves SIGINT alone
