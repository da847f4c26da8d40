"""``sesac bench competence``: env steps and wall time to competence, off-the-shelf peers beside ours.

Competence is the protocol's (docs/PROTOCOL.md, :mod:`sesac.competence`): the first episode *k*
such that each of the last 100 episodes was flown under the mission's final criterion and at
least 90 of them succeeded (``info["is_success"]`` at the episode's end).

The peers train on the registered env as it comes (``sesac/PrecisionApproach-v0`` or
``sesac/TargetChase-v0``), whose default criterion is the final one (PAM: 0.1 km; MTCM: the
paper's cone), so every one of their episodes is flown under it. Each sees the flattened window
and a symmetric action box (``FlattenObservation``, ``RescaleAction`` to [-1, 1]^4, as
examples/sb3_sac.py does) and keeps its library's defaults:

========== =====================================
peer       algorithm
========== =====================================
sb3-sac    Stable-Baselines3 ``SAC``
sbx-sac    sbx ``SAC`` (JAX)
sbx-crossq sbx ``CrossQ``
sbx-tqc    sbx ``TQC``
random     uniform random actions (no learning; a floor, and the harness's test peer)
========== =====================================

Each (peer, seed) runs in its own single-threaded subprocess (:data:`sesac.threads.THREAD_ENV`,
``torch.set_num_threads(1)``), so a crash ends that run only. :class:`CompetenceStop` follows its
episodes with a :class:`~sesac.competence.CompetenceTracker` and a callback ends ``learn`` after
the episode that makes it competent, or at the cap of env steps.

Ours is not retrained: ``--ours [LABEL=]RUN_DIR,...`` reads each run folder's episodes.csv (competence by
:func:`~sesac.competence.competent_episode` on ``is_success`` and ``final_goal``; env steps and
wall time from ``env_steps`` and ``wall_time_s`` at that episode).

The JSON (its path must contain ``competence``) holds every run, and one record per invocation of
the command: the date, the machine, the versions and the bare env's speed that day (random actions
on the same env), so runs of different days can be compared. Rerunning the same command skips the
(peer, seed) runs already finished in it; a crashed or timed-out run is tried again. A markdown
table is written beside it (same name, ``.md``).
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from sesac import provenance
from sesac.checks import check_out_file, require
from sesac.competence import CompetenceRule, CompetenceTracker, competent_episode
from sesac.threads import THREAD_ENV

PEERS: dict[str, tuple[str, str] | None] = {
    "sb3-sac": ("stable_baselines3", "SAC"),
    "sbx-sac": ("sbx", "SAC"),
    "sbx-crossq": ("sbx", "CrossQ"),
    "sbx-tqc": ("sbx", "TQC"),
    "random": None,
}
"""Peer name -> (module, algorithm class), each built as ``cls("MlpPolicy", env, seed=seed)``;
None: random actions."""

DEFAULT_PEERS = "sb3-sac,sbx-sac,sbx-crossq,sbx-tqc"
FINISHED = ("competent", "not competent by the cap")
"""Statuses of a finished run (resume skips it); "crashed" and "timed out" runs are tried again."""
VERSIONED = ("jax", "torch", "stable-baselines3", "sbx-rl", "jsbsim", "gymnasium", "numpy")
"""Distributions whose versions each invocation records."""


# ---- the competence stop ------------------------------------------------------------------------
class CompetenceStop(gym.Wrapper):
    """Follow a run's episodes; :attr:`stop` turns True after the episode that makes it competent,
    or once ``max_env_steps`` env steps are done.

    Every episode counts as flown under the final criterion (``final_goal``: the peers train on
    the env's default criterion, which is the final one). The clock starts at the first reset.
    """

    def __init__(self, env: gym.Env, max_env_steps: int, rule: CompetenceRule = CompetenceRule(),
                 final_goal: bool = True, clock: Callable[[], float] = time.perf_counter) -> None:
        super().__init__(env)
        if max_env_steps < 1:
            raise ValueError(f"max_env_steps must be at least 1, got {max_env_steps}")
        self.max_env_steps = max_env_steps
        self.tracker = CompetenceTracker(rule)
        self.final_goal = final_goal
        self._clock = clock
        self._t0: float | None = None
        self.env_steps = 0
        self.successes: list[int] = []
        """``is_success`` of each finished episode."""
        self.competent_env_steps: int | None = None
        self.competent_wall_s: float | None = None

    def reset(self, **kwargs):
        """Reset the env; the first one starts the clock."""
        if self._t0 is None:
            self._t0 = self._clock()
        return self.env.reset(**kwargs)

    def step(self, action):
        """Step the env; at an episode's end, give its ``is_success`` to the tracker."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.env_steps += 1
        if terminated or truncated:
            success = bool(info.get("is_success", False))
            self.successes.append(int(success))
            if self.tracker.update(success, self.final_goal) and self.competent_env_steps is None:
                self.competent_env_steps = self.env_steps
                self.competent_wall_s = self.wall_s
        return obs, reward, terminated, truncated, info

    @property
    def wall_s(self) -> float:
        """Seconds since the first reset."""
        return 0.0 if self._t0 is None else self._clock() - self._t0

    @property
    def competent(self) -> bool:
        """Whether an episode so far made the run competent."""
        return self.tracker.episode is not None

    @property
    def stop(self) -> bool:
        """Competent, or the cap of env steps reached."""
        return self.competent or self.env_steps >= self.max_env_steps

    def result(self) -> dict[str, Any]:
        """The run's figures: to competence (or None), and totals; final-window success is the
        share of successes in the last ``window`` episodes (fewer if the run had fewer)."""
        window = self.successes[-self.tracker.rule.window:]
        wall = self.wall_s
        return {
            "status": FINISHED[0] if self.competent else FINISHED[1],
            "competent_episode": self.tracker.episode,
            "env_steps_to_competence": self.competent_env_steps,
            "wall_time_to_competence_s": self.competent_wall_s,
            "episodes": len(self.successes),
            "successes": int(sum(self.successes)),
            "final_window_success": float(np.mean(window)) if window else None,
            "env_steps": self.env_steps,
            "wall_time_s": wall,
            "env_steps_per_s": self.env_steps / wall if wall > 0 else None,
        }


def stop_callback(stopper: CompetenceStop):
    """A Stable-Baselines3 callback (sbx uses SB3's) that ends ``learn`` once ``stopper.stop``."""
    from stable_baselines3.common.callbacks import BaseCallback

    class _Stop(BaseCallback):
        def _on_step(self) -> bool:
            return not stopper.stop

    return _Stop()


# ---- one run (in a subprocess) ------------------------------------------------------------------
def make_env(mission: str, max_env_steps: int) -> tuple[gym.Env, CompetenceStop]:
    """The registered env at its default (final) criterion, followed by :class:`CompetenceStop`,
    flattened and with actions in [-1, 1]^4."""
    import sesac.envs

    env = gym.make(sesac.envs.ENV_IDS[mission])
    final = sesac.envs.final_criterion(mission)
    if env.unwrapped.criterion != final:  # the peers' episodes count only if this holds
        raise RuntimeError(f"{sesac.envs.ENV_IDS[mission]} starts at {env.unwrapped.criterion}, not the final {final}")
    stopper = CompetenceStop(env, max_env_steps)
    flat = gym.wrappers.FlattenObservation(stopper)
    ones = np.ones(flat.action_space.shape, np.float32)
    return gym.wrappers.RescaleAction(flat, min_action=-ones, max_action=ones), stopper


def run_peer(peer: str, seed: int, mission: str, max_env_steps: int) -> dict[str, Any]:
    """Train one peer with its library's defaults until competent or the cap; its figures."""
    t_setup = time.perf_counter()
    env, stopper = make_env(mission, max_env_steps)
    spec = PEERS[peer]
    if spec is None:
        env.action_space.seed(seed)
        env.reset(seed=seed)
        setup_s = time.perf_counter() - t_setup
        while not stopper.stop:
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
    else:
        import importlib

        import torch

        torch.set_num_threads(1)
        algo = getattr(importlib.import_module(spec[0]), spec[1])
        model = algo("MlpPolicy", env, seed=seed, verbose=0)
        setup_s = time.perf_counter() - t_setup
        model.learn(total_timesteps=max_env_steps, callback=stop_callback(stopper), progress_bar=False)
    env.close()
    return {"setup_s": setup_s, **stopper.result()}


def _worker(spec_json: str) -> int:
    spec = json.loads(spec_json)
    result = run_peer(spec["peer"], spec["seed"], spec["mission"], spec["max_env_steps"])
    Path(spec["result"]).write_text(json.dumps(result))
    return 0


def run_in_subprocess(peer: str, seed: int, mission: str, max_env_steps: int,
                      timeout_s: float | None = None) -> dict[str, Any]:
    """:func:`run_peer` in a fresh single-threaded Python; a crash or a timeout gives a status."""
    env = {**os.environ, **THREAD_ENV}
    with tempfile.TemporaryDirectory(prefix="sesac-competence-") as tmp:
        out = Path(tmp) / "result.json"
        spec = {"peer": peer, "seed": seed, "mission": mission, "max_env_steps": max_env_steps, "result": str(out)}
        start = time.perf_counter()
        try:
            proc = subprocess.run([sys.executable, "-m", "sesac.bench_competence", json.dumps(spec)], env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired as e:
            tail = e.output or ""
            tail = tail.decode(errors="replace") if isinstance(tail, bytes) else tail
            return {"status": "timed out", "timeout_s": timeout_s, "process_s": time.perf_counter() - start,
                    "output_tail": tail[-2000:]}
        if proc.returncode != 0 or not out.is_file():
            return {"status": "crashed", "returncode": proc.returncode, "process_s": time.perf_counter() - start,
                    "output_tail": proc.stdout[-2000:]}
        return {**json.loads(out.read_text()), "process_s": time.perf_counter() - start}


# ---- ours, from run folders ---------------------------------------------------------------------
def _run_dirs(path: Path) -> list[Path]:
    """A run folder, or a folder of run folders (``sesac-plus6/seed0``, ...)."""
    if (path / "episodes.csv").is_file():
        return [path]
    found = sorted(p.parent for p in path.glob("*/episodes.csv"))
    if not found:
        raise ValueError(f"--ours must name run folders with an episodes.csv, got {str(path)!r}")
    return found


def _ours_items(text: str | None) -> list[tuple[str | None, Path]]:
    """``--ours``: ``DIR`` or ``LABEL=DIR``, comma-separated."""
    items = []
    for item in _split(text or ""):
        label, _, folder = item.rpartition("=")
        items.append((label or None, Path(folder)))
    return items


def read_ours(run_dir: Path, mission: str, max_env_steps: int, rule: CompetenceRule = CompetenceRule(),
              label: str | None = None) -> dict[str, Any]:
    """One of our runs as a benchmark entry, from its episodes.csv and config.yaml; named
    ``ours:<label>``, by default ``ours:<method of its config.yaml>``.

    Competence past the cap counts as "not competent by the cap", as it would for a peer; a log
    that ends before the cap without competence says so ("not competent in its log").
    """
    import pandas as pd
    import yaml

    run_dir = Path(run_dir)
    config = yaml.safe_load((run_dir / "config.yaml").read_text()) if (run_dir / "config.yaml").is_file() else {}
    if config.get("mission", mission) != mission:
        raise ValueError(f"--ours {str(run_dir)!r} is a {config['mission']} run, not {mission}")
    df = pd.read_csv(run_dir / "episodes.csv")
    missing = [c for c in ("is_success", "final_goal", "env_steps", "wall_time_s") if c not in df.columns]
    if missing:
        raise ValueError(f"--ours {str(run_dir)!r}: episodes.csv lacks {', '.join(missing)}")
    success = df["is_success"].astype(int).to_numpy()
    final_goal = df["final_goal"].astype(int).to_numpy()
    env_steps = df["env_steps"].astype(int).to_numpy()
    wall = df["wall_time_s"].astype(float).to_numpy()
    k = competent_episode(success, final_goal, rule)
    if k is not None and env_steps[k] > max_env_steps:
        k = None
    if k is not None:
        status, last = FINISHED[0], k
    else:
        within = np.flatnonzero(env_steps <= max_env_steps)
        last = int(within[-1]) if within.size else -1
        status = FINISHED[1] if env_steps[-1] >= max_env_steps else "not competent in its log"
    window = (success * final_goal)[max(0, last + 1 - rule.window): last + 1]
    method = label or config.get("method", config.get("preset", "?"))
    return {
        "peer": f"ours:{method}",
        "seed": int(config.get("seed", -1)),
        "source": str(run_dir),
        "status": status,
        "competent_episode": k,
        "env_steps_to_competence": int(env_steps[k]) if k is not None else None,
        "wall_time_to_competence_s": float(wall[k]) if k is not None else None,
        "episodes": last + 1,
        "successes": int(success[: last + 1].sum()),
        "final_window_success": float(window.mean()) if window.size else None,
        "env_steps": int(env_steps[last]) if last >= 0 else 0,
        "wall_time_s": float(wall[last]) if last >= 0 else 0.0,
        "env_steps_per_s": float(env_steps[-1] / wall[-1]) if wall[-1] > 0 else None,
    }


# ---- the day's record ---------------------------------------------------------------------------
def machine() -> dict[str, Any]:
    """CPU model (/proc/cpuinfo) and vector flags, cores, platform (sesac.provenance)."""
    return provenance.machine()


def versions() -> dict[str, str | None]:
    """Python and the installed versions of :data:`VERSIONED` (None where not installed)."""
    return provenance.versions(VERSIONED)


def bare_env_speed(mission: str, steps: int = 2000, seed: int = 0) -> dict[str, Any]:
    """Env steps/s of uniform random actions on the registered env (resets included)."""
    import sesac.envs

    env = gym.make(sesac.envs.ENV_IDS[mission])
    env.action_space.seed(seed)
    env.reset(seed=seed)
    episodes = 0
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            episodes += 1
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return {"steps": steps, "episodes": episodes, "seconds": elapsed, "env_steps_per_s": steps / elapsed}


# ---- the JSON and the table ---------------------------------------------------------------------
def load_results(path: Path) -> dict[str, Any] | None:
    """The benchmark JSON at ``path``, or None if there is none yet."""
    path = Path(path)
    return json.loads(path.read_text()) if path.is_file() else None


def new_results(mission: str, max_env_steps: int, rule: CompetenceRule = CompetenceRule()) -> dict[str, Any]:
    """An empty benchmark record."""
    import sesac.envs

    return {
        "benchmark": "competence",
        "mission": mission,
        "env_id": sesac.envs.ENV_IDS[mission],
        "criterion": dataclasses.asdict(sesac.envs.final_criterion(mission)),
        "max_env_steps": max_env_steps,
        "rule": {"window": rule.window, "threshold": rule.threshold, "needed": rule.needed},
        "invocations": [],
        "runs": [],
    }


def check_compatible(results: dict[str, Any], mission: str, max_env_steps: int) -> None:
    """A resumed JSON must be of the same mission and cap (else its runs would not compare)."""
    for key, value, option in (("mission", mission, "--mission"), ("max_env_steps", max_env_steps, "--max-env-steps")):
        if results.get(key) != value:
            raise ValueError(f"{option} must be {results.get(key)!r} to resume this JSON (its runs used it), got {value!r}")


def finished(results: dict[str, Any]) -> set[tuple[str, int]]:
    """(peer, seed) of the finished runs."""
    return {(r["peer"], r["seed"]) for r in results["runs"] if r["status"] in FINISHED}


def put_run(results: dict[str, Any], run: dict[str, Any]) -> None:
    """Add a run, replacing an earlier entry of the same (peer, seed, source)."""
    key = (run["peer"], run["seed"], run.get("source"))
    results["runs"] = [r for r in results["runs"] if (r["peer"], r["seed"], r.get("source")) != key] + [run]


def write_results(path: Path, results: dict[str, Any]) -> Path:
    """Write the JSON (atomically) and the markdown beside it; the markdown's path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(results, indent=2) + "\n")
    os.replace(tmp, path)
    md = path.with_suffix(".md")
    md.write_text(markdown(results))
    return md


def _num(x: float | int | None, fmt: str = ",.0f") -> str:
    return "—" if x is None else format(x, fmt)


def markdown(results: dict[str, Any]) -> str:
    """The runs as a markdown table, a per-peer summary, and the days' records."""
    rule = results["rule"]
    lines = [
        f"# Competence benchmark: {results['mission']} ({results['env_id']})",
        "",
        f"Competence: the first episode k such that each of the last {rule['window']} episodes was flown under "
        f"the final criterion ({results['criterion']}) and at least {rule['needed']} succeeded. "
        f"Cap: {results['max_env_steps']:,} env steps. Peers train with their libraries' defaults; "
        "ours is read from its run folders.",
        "",
        "| peer | seed | status | env steps to competence | wall time to competence (s) | episodes "
        "| final-window success | env steps | env steps/s | day |",
        "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in sorted(results["runs"], key=lambda r: (r["peer"], r["seed"], r.get("source") or "")):
        day = "its log" if r.get("source") else r.get("invocation")
        lines.append(
            f"| {r['peer']} | {r['seed']} | {r['status']} | {_num(r.get('env_steps_to_competence'))} "
            f"| {_num(r.get('wall_time_to_competence_s'), ',.1f')} | {_num(r.get('episodes'))} "
            f"| {_num(r.get('final_window_success'), '.2f')} | {_num(r.get('env_steps'))} "
            f"| {_num(r.get('env_steps_per_s'), ',.1f')} | {'—' if day is None else day} |"
        )
    lines += ["", "| peer | runs | competent | median env steps to competence (competent runs) |", "| --- | ---: | ---: | ---: |"]
    for peer in sorted({r["peer"] for r in results["runs"]}):
        runs = [r for r in results["runs"] if r["peer"] == peer]
        steps = [r["env_steps_to_competence"] for r in runs if r["status"] == FINISHED[0]]
        lines.append(f"| {peer} | {len(runs)} | {len(steps)} | {_num(statistics.median(steps)) if steps else '—'} |")
    lines += ["", "Days (the `day` column): the bare env's speed is random actions on the same env, that day.", "",
              "| day | date (UTC) | CPU | cores | bare env steps/s | python | jax | torch | stable-baselines3 | sbx-rl |",
              "| ---: | --- | --- | ---: | ---: | --- | --- | --- | --- | --- |"]
    for i, inv in enumerate(results["invocations"]):
        v, m = inv["versions"], inv["machine"]
        lines.append(
            f"| {i} | {inv['date']} | {m['cpu_model']} | {m['cores']} | {_num(inv['bare_env']['env_steps_per_s'], ',.1f')} "
            f"| {v['python']} | {v.get('jax')} | {v.get('torch')} | {v.get('stable-baselines3')} | {v.get('sbx-rl')} |"
        )
    return "\n".join(lines) + "\n"


# ---- the command --------------------------------------------------------------------------------
def _split(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _seeds(text: str) -> list[int] | None:
    try:
        return [int(t) for t in _split(text)]
    except ValueError:
        return None


@dataclass(frozen=True)
class CompetenceArgs:
    """Options of ``sesac bench competence`` (the mission is ``--mission``)."""

    peers: str = DEFAULT_PEERS
    """Peers to train, comma-separated, of sb3-sac, sbx-sac, sbx-crossq, sbx-tqc, random; '' for none."""
    seeds: str = "0,1"
    """Seeds of each peer, comma-separated."""
    max_env_steps: int = 300_000
    """The cap: env steps a run may take to become competent."""
    out: Path | None = None
    """The JSON to write or resume (its path must contain 'competence'); default results/bench-competence/<mission>-competence.json."""
    ours: str | None = None
    """Our run folders to read, comma-separated, each DIR or LABEL=DIR (named ours:LABEL; default: its config's method); a folder of seed folders counts as each of them."""
    bare_env_steps: int = 2000
    """Steps of random actions that time the bare env once per invocation."""
    run_timeout_s: float | None = None
    """Wall-clock limit of one peer run's subprocess (none by default: the cap ends a run)."""

    def __post_init__(self) -> None:
        """Range checks (sesac.checks)."""
        unknown = [p for p in _split(self.peers) if p not in PEERS]
        require(not unknown, "--peers", self.peers, f"a comma-separated list of {', '.join(PEERS)}")
        seeds = _seeds(self.seeds)
        require(bool(seeds) and all(s >= 0 for s in seeds), "--seeds", self.seeds, "a comma-separated list of seeds >= 0")
        require(self.max_env_steps >= 1, "--max-env-steps", self.max_env_steps, "at least 1")
        require(self.bare_env_steps >= 1, "--bare-env-steps", self.bare_env_steps, "at least 1")
        require(self.run_timeout_s is None or self.run_timeout_s > 0, "--run-timeout-s", self.run_timeout_s, "positive")
        require(self.out is None or "competence" in str(self.out), "--out", str(self.out), "a path containing 'competence'")

    def out_path(self, mission: str) -> Path:
        """The JSON's path."""
        return Path(self.out) if self.out is not None else Path("results/bench-competence") / f"{mission}-competence.json"

    def validate(self, mission: str) -> None:
        """The output can be written, a JSON to resume is of this mission and cap, --ours exists."""
        path = self.out_path(mission)
        check_out_file(path, "--out")
        existing = load_results(path)
        if existing is not None:
            check_compatible(existing, mission, self.max_env_steps)
        for _, folder in _ours_items(self.ours):
            _run_dirs(folder)


def competence_cli(args: CompetenceArgs, mission: str,
                   runner: Callable[..., dict[str, Any]] = run_in_subprocess) -> dict[str, Any]:
    """Run the benchmark: read ours, train each missing (peer, seed), write after each run."""
    path = args.out_path(mission)
    results = load_results(path) or new_results(mission, args.max_env_steps)
    check_compatible(results, mission, args.max_env_steps)
    invocation = len(results["invocations"])
    print(f"bare env: {args.bare_env_steps} random steps on {results['env_id']} ...", file=sys.stderr)
    results["invocations"].append({
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": machine(),
        "versions": versions(),
        "bare_env": bare_env_speed(mission, args.bare_env_steps),
        "command": sys.argv[1:],
    })
    for label, folder in _ours_items(args.ours):
        for run_dir in _run_dirs(folder):
            put_run(results, {**read_ours(run_dir, mission, args.max_env_steps, label=label), "invocation": invocation})
    write_results(path, results)
    done = finished(results)
    for peer in _split(args.peers):
        for seed in _seeds(args.seeds) or []:
            if (peer, seed) in done:
                print(f"{peer} seed {seed}: finished already, skipped", file=sys.stderr)
                continue
            print(f"{peer} seed {seed}: training (cap {args.max_env_steps:,} env steps) ...", file=sys.stderr)
            run = runner(peer, seed, mission, args.max_env_steps, timeout_s=args.run_timeout_s)
            put_run(results, {"peer": peer, "seed": seed, **run, "invocation": invocation})
            md = write_results(path, results)
            rate = run.get("env_steps_per_s")
            print(f"{peer} seed {seed}: {run['status']}, {run.get('env_steps', 0):,} env steps, "
                  f"{'—' if rate is None else f'{rate:,.1f}'} env steps/s", file=sys.stderr)
    md = write_results(path, results)
    print(md.read_text())
    print(f"wrote {path} and {md}", file=sys.stderr)
    return results


if __name__ == "__main__":
    sys.exit(_worker(sys.argv[1]))
