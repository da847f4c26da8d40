"""``sesac compare``: one training run per (method, seed) of a mission, on a local pool or on Ray.

Runs go to ``OUT/<mission>/<method>/seed<k>/`` (see :mod:`sesac.experiments.layout`). A run
whose ``summary.json`` exists is finished and skipped; any other run is started in its folder,
where the training library resumes from a checkpoint if it finds one. So rerunning the same
command after an interruption finishes the grid.

Local mode is a process pool (``spawn``: no JAX state is forked), one process per core, each
limited to one thread; one process per run keeps JSBSim and JAX single-threaded, which on a
small CPU beats fewer processes with more threads. Ray mode sends each run to a Ray task
that asks for one CPU; on a cluster, OUT must be a folder every node sees (a shared file system).
Ctrl-C stops the grid in both modes with a checkpoint of every running run (docs/DESIGN.md).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sesac.checks import check_out_dir
from sesac.config import MISSIONS, AgentConfig, EnvConfig
from sesac.experiments.layout import (
    GridError,
    MissionGrid,
    check_run_identity,
    grid_lock,
    read_grid_file,
    run_dir,
    write_grid_file,
)
from sesac.options import check_old_names, parse_with_tyro
from sesac.presets import ALL_METHODS, METHODS, get_preset
from sesac.run_folder import is_finished
from sesac.train_config import TrainConfig
from sesac.threads import THREAD_ENV


@dataclass(frozen=True)
class CompareArgs:
    """Run the paper's comparison: every method x every seed on one mission."""

    mission: str = "pam"
    """Mission: pam (precision approach, Table 5) or mtcm (moving-target chase, Table 6)."""
    methods: str = ",".join(METHODS)
    """Comma-separated methods, from: ppo, sac, sac-p, sac-pc, sesac (the paper's) and sesac-tuned (ours); all six by default."""
    seeds: str = "0,1,2"
    """Comma-separated integer seeds; one run per method and seed."""
    episodes: int = 3000
    """Episodes per run (the paper: 3000). Fixed for a mission once a grid folder has runs."""
    out: Path = Path("runs/compare")
    """Grid folder; runs go to OUT/<mission>/<method>/seed<k>/."""
    workers: int | None = None
    """Runs at once (default: os.cpu_count()); each worker is pinned to one thread."""
    ray_address: str | None = None
    """None: local process pool; "local": start a local Ray; otherwise a Ray address ("auto", "ray://host:10001")."""
    env: EnvConfig = field(default_factory=EnvConfig)
    """The environment of every run, as ``sesac train --env.*`` takes it: an option changed from its
    default here changes every run's; the others keep each method's."""
    agent: AgentConfig = field(default_factory=AgentConfig)
    """The learners, as ``sesac train --agent.*``: an option changed from its default here changes
    it in every run, ``--agent.sac.*`` in the SAC family's only, ``--agent.ppo.*`` in PPO's only;
    the others keep each method's."""

    def validate(self) -> None:
        """Every check of :func:`parse_grid`, and a writable ``--out``; ``sesac compare`` runs them first."""
        parse_grid(self)
        check_out_dir(self.out)


def parse_compare(argv: list[str], prog: str, description: str) -> CompareArgs:
    """``sesac compare``'s command line: tyro's parse of :class:`CompareArgs`, after the hint for
    an option of the earlier flat layout (``--tau``: ``--agent.sac.tau``)."""
    check_old_names(argv)
    return parse_with_tyro(CompareArgs, argv, prog, description)


@dataclass(frozen=True)
class RunSpec:
    """One run of the grid: what to train and where."""

    mission: str
    method: str
    seed: int
    episodes: int
    run_dir: Path
    changes: tuple[tuple[str, Any], ...] = ()
    """The grid's options that this run takes, as (dotted path, value) pairs (:func:`changes_for`)."""

    @property
    def name(self) -> str:
        """Short label, ``mission/method/seed<k>``."""
        return f"{self.mission}/{self.method}/seed{self.seed}"


@dataclass(frozen=True)
class RunResult:
    """What became of one run: "skipped" (was finished), "done", "failed" (with the error) or
    "interrupted" (Ctrl-C: left with its checkpoint, or not started)."""

    spec: RunSpec
    status: str
    error: str = ""
    wall_s: float = 0.0


RunFn = Callable[[RunSpec], object]


@dataclass(frozen=True)
class Grid:
    """A validated grid request."""

    mission: str
    methods: tuple[str, ...]
    seeds: tuple[int, ...]
    episodes: int
    out: Path
    options: tuple[tuple[str, Any], ...] = ()
    """The ``env`` and ``agent`` options that differ from their defaults, as (dotted path, value)
    pairs (:func:`grid_options`)."""

    @property
    def runs(self) -> tuple[RunSpec, ...]:
        """Every run, seed-major: all methods' first seed come first, so a partial grid is balanced."""
        return tuple(
            RunSpec(self.mission, m, s, self.episodes, run_dir(self.out, self.mission, m, s),
                    changes_for(m, self.mission, self.options))
            for s in self.seeds
            for m in self.methods
        )


def _differences(value: Any, default: Any, prefix: str) -> list[tuple[str, Any]]:
    """(dotted path, value) of every field of the section ``value`` that differs from ``default``."""
    out = []
    for f in dataclasses.fields(value):
        mine, theirs = getattr(value, f.name), getattr(default, f.name)
        if dataclasses.is_dataclass(mine):
            out += _differences(mine, theirs, f"{prefix}{f.name}.")
        elif mine != theirs:
            out.append((f"{prefix}{f.name}", mine))
    return out


def grid_options(args: CompareArgs) -> tuple[tuple[str, Any], ...]:
    """The ``env`` and ``agent`` options of ``args`` that differ from their defaults."""
    return tuple(_differences(args.env, EnvConfig(), "env.") + _differences(args.agent, AgentConfig(), "agent."))


def changes_for(method: str, mission: str, options: tuple[tuple[str, Any], ...]) -> tuple[tuple[str, Any], ...]:
    """The grid's ``options`` that a run of ``method`` takes: ``agent.sac.*`` only in the SAC
    family's runs, ``agent.ppo.*`` only in PPO's (each keeps its preset's value of the other's)."""
    algorithm = get_preset(method).setup(mission).agent.algorithm
    other = "agent.ppo." if algorithm == "sac" else "agent.sac."
    return tuple((path, value) for path, value in options if not path.startswith(other))


def _split_list(text: str, what: str) -> list[str]:
    items = [t.strip() for t in text.split(",")]
    if not any(items):
        raise GridError(f"--{what} is empty; give a comma-separated list")
    if not all(items):
        raise GridError(f"--{what} has an empty name in {text!r}; give a comma-separated list without empty items")
    dupes = sorted({t for t in items if items.count(t) > 1})
    if dupes:
        raise GridError(f"--{what} lists {', '.join(dupes)} more than once")
    return items


def parse_grid(args: CompareArgs) -> Grid:
    """Check the request (mission, methods, seeds, episodes, workers) before anything runs."""
    mission = args.mission.strip().lower()
    if mission not in MISSIONS:
        raise GridError(f"--mission: unknown mission {args.mission!r}; expected one of {', '.join(MISSIONS)}")
    valid = ALL_METHODS
    methods = [m.lower() for m in _split_list(args.methods, "methods")]
    unknown = [m for m in methods if m not in valid]
    if unknown:
        raise GridError(f"--methods: unknown method(s) {', '.join(unknown)}; expected some of {', '.join(METHODS)}")
    seeds = []
    for s in _split_list(args.seeds, "seeds"):
        try:
            seeds.append(int(s))
        except ValueError:
            raise GridError(f"--seeds: seed {s!r} is not an integer") from None
        if seeds[-1] < 0:
            raise GridError(f"--seeds: seed {s!r} is negative; seeds must be integers >= 0")
    if args.episodes < 1:
        raise GridError(f"--episodes must be at least 1, got {args.episodes}")
    if args.workers is not None and args.workers < 1:
        raise GridError(f"--workers must be at least 1, got {args.workers}")
    options = grid_options(args)
    for method in methods:  # each run's own checks, with their one-line messages
        try:
            TrainConfig.of(mission, method, dict(changes_for(method, mission, options)), episodes=args.episodes)
        except ValueError as err:
            raise GridError(str(err)) from None
    # Absolute, so that a Ray worker (whose working directory is not ours) writes the same folder.
    return Grid(mission, tuple(methods), tuple(seeds), args.episodes, Path(args.out).absolute(), options)


def prepare_grid(grid: Grid) -> None:
    """Check ``grid.json`` and the existing run folders against the request, then record it.

    A different episode count for a mission already in the folder is an error (its runs would
    not be comparable); more methods or seeds extend the recorded grid.
    """
    with grid_lock(grid.out):
        grids = read_grid_file(grid.out)
        old = grids.get(grid.mission)
        if old is not None and old.episodes != grid.episodes:
            raise GridError(
                f"{grid.out} holds a {grid.mission} grid of {old.episodes} episodes per run; "
                f"--episodes {grid.episodes} would mix run lengths. Use --episodes {old.episodes} or another --out"
            )
        for spec in grid.runs:
            check_run_identity(spec.run_dir, spec.mission, spec.method, spec.seed, spec.episodes)
        methods = tuple(old.methods) if old else ()
        methods += tuple(m for m in grid.methods if m not in methods)
        seeds = tuple(sorted(set(old.seeds if old else ()) | set(grid.seeds)))
        grids[grid.mission] = MissionGrid(grid.episodes, methods, seeds)
        write_grid_file(grid.out, grids)


def train_run(spec: RunSpec) -> None:
    """Train one run with the training library (imported here, after the worker set its threads)."""
    from sesac.training import train

    cfg = TrainConfig.of(spec.mission, spec.method, dict(spec.changes), episodes=spec.episodes, seed=spec.seed,
                         out=spec.run_dir, progress=False)
    # A worker is a command line's run: Ctrl-C (the terminal's, or Ray's cancel) or SIGTERM checkpoints it.
    train(cfg, handle_interrupt=True)


# Set in a pool worker by its initializer: the pool's shared "stop" event. Once Ctrl-C has reached
# the grid, a worker must not start the runs that the pool had already handed it.
_STOP = None
NOT_STARTED = "not started: the grid was interrupted"


def execute(run_fn: RunFn, spec: RunSpec) -> RunResult:
    """Run one spec and report the outcome; an exception becomes a "failed" result, not a crash."""
    if _STOP is not None and _STOP.is_set():
        return RunResult(spec, "interrupted", NOT_STARTED)
    start = time.monotonic()
    try:
        spec.run_dir.mkdir(parents=True, exist_ok=True)
        run_fn(spec)
    except Exception:  # noqa: BLE001  (one bad run must not stop the others)
        return RunResult(spec, "failed", traceback.format_exc(), time.monotonic() - start)
    if not is_finished(spec.run_dir):
        # Training returns unfinished only when Ctrl-C stopped it (it has written its checkpoint).
        if _STOP is not None:
            _STOP.set()
        return RunResult(spec, "interrupted", "stopped by Ctrl-C; resumes from its checkpoint", time.monotonic() - start)
    return RunResult(spec, "done", "", time.monotonic() - start)


@contextlib.contextmanager
def _thread_env() -> Iterator[None]:
    """Set THREAD_ENV in this process while the pool spawns its children (they inherit it)."""
    saved = {k: os.environ.get(k) for k in THREAD_ENV}
    os.environ.update(THREAD_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _init_worker(counter, cpus: tuple[int, ...], stop=None) -> None:
    """Pool initializer: one thread per library, one core per worker where cores suffice, and the
    shared stop event."""
    global _STOP
    _STOP = stop
    os.environ.update(THREAD_ENV)
    with counter.get_lock():
        index = counter.value
        counter.value += 1
    if cpus and hasattr(os, "sched_setaffinity"):
        with contextlib.suppress(OSError):
            os.sched_setaffinity(0, {cpus[index % len(cpus)]})


def _available_cpus() -> tuple[int, ...]:
    if hasattr(os, "sched_getaffinity"):
        return tuple(sorted(os.sched_getaffinity(0)))
    return tuple(range(os.cpu_count() or 1))


def _run_here(pending: list[RunSpec], run_fn: RunFn, log: Callable[[str], None]) -> list[RunResult]:
    """The runs one after another in this process; Ctrl-C stops after the interrupted one."""
    results = []
    for spec in pending:
        log(f"running {spec.name}")
        results.append(execute(run_fn, spec))
        log(_describe(results[-1]))
        if results[-1].status == "interrupted":  # Ctrl-C: stop here, not start the next run
            break
    return results


@contextlib.contextmanager
def _as_a_worker(log: Callable[[str], None]) -> Iterator[None]:
    """Run here as a pool worker runs: THREAD_ENV set and pinned to one core; both restored after.

    A single worker's runs (``--workers 1``, or the last run left of a grid) run in this process.
    They compute exactly as a worker's only if JAX starts under the same settings: XLA reads its
    flags and sizes its thread pool once, when it starts, from the affinity mask it finds
    (docs/DESIGN.md). `sesac compare` imports JAX only inside a run, so that holds for it.
    """
    if "jax" in sys.modules:
        log("note: JAX was imported before the grid started and keeps its thread settings; "
            "runs in this process may differ in the last bits from a pool worker's")
    saved = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    with _thread_env():
        if saved:
            with contextlib.suppress(OSError):
                os.sched_setaffinity(0, {min(saved)})  # the core a pool's first worker gets
        try:
            yield
        finally:
            if saved:
                with contextlib.suppress(OSError):
                    os.sched_setaffinity(0, saved)


def _run_local(pending: list[RunSpec], run_fn: RunFn, workers: int, log: Callable[[str], None]) -> list[RunResult]:
    if workers == 1:
        with _as_a_worker(log):
            return _run_here(pending, run_fn, log)
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    counter = ctx.Value("i", 0)
    stop = ctx.Event()
    cpus = _available_cpus()
    # Pin only when every worker gets its own core; otherwise let the OS balance them.
    pin = cpus if workers <= len(cpus) else ()
    results: list[RunResult] = []
    with (
        _thread_env(),
        ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker, initargs=(counter, pin, stop)) as pool,
    ):
        futures = {pool.submit(execute, run_fn, spec): spec for spec in pending}
        log(f"{len(pending)} run(s) on {workers} local worker(s)")
        try:
            for fut in as_completed(futures):
                try:
                    result = fut.result()
                except BrokenProcessPool as err:
                    result = RunResult(futures[fut], "failed", f"the worker process died: {err}")
                results.append(result)
                log(_describe(result))
        except KeyboardInterrupt:
            # Ctrl-C reaches the workers too (one process group) and training checkpoints; without
            # cancelling, leaving the `with` would start every queued run before returning. The
            # pool has already handed a worker one more run than it runs; the stop event keeps
            # that one from starting.
            stop.set()
            pool.shutdown(wait=True, cancel_futures=True)
            raise
    return results


def start_jax_as_on_one_core() -> None:
    """Start JAX's CPU backend as in a process pinned to one core, then free its threads again.

    XLA:CPU sizes its thread pool once, from the affinity mask it finds when it starts, and a
    run's last bits depend on that size (docs/DESIGN.md). A Ray worker cannot be pinned for good
    (Ray does not say which core is its), so it is pinned only while JAX starts; then every thread
    of the process gets the worker's full mask back. Nothing happens if JAX has already started.
    """
    if "jax" in sys.modules or not hasattr(os, "sched_setaffinity"):
        return
    saved = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(saved)})
    try:
        import jax

        jax.devices()
    finally:
        for tid in os.listdir("/proc/self/task"):
            with contextlib.suppress(OSError):  # a thread may have ended meanwhile
                os.sched_setaffinity(int(tid), saved)


def _execute_in_ray(run_fn: RunFn, spec: RunSpec) -> RunResult:
    """A Ray task: one run, computed as a pool worker computes it (see start_jax_as_on_one_core)."""
    start_jax_as_on_one_core()
    return execute(run_fn, spec)


def _run_ray(
    pending: list[RunSpec], run_fn: RunFn, address: str, workers: int, log: Callable[[str], None]
) -> list[RunResult]:
    try:
        import ray
    except ImportError:
        raise GridError("--ray-address needs Ray, which is not installed: pip install 'sesac[ray]'") from None
    started = not ray.is_initialized()
    if started:
        if address == "local":
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(_execute_in_ray).options(runtime_env={"env_vars": dict(THREAD_ENV)})
        refs = {task.remote(run_fn, spec): spec for spec in pending}
        log(f"{len(pending)} run(s) on Ray ({address})")
        results: list[RunResult] = []
        remaining = list(refs)
        try:
            while remaining:
                ready, remaining = ray.wait(remaining, num_returns=1)
                results.append(_ray_result(ray, ready[0], refs[ready[0]]))
                log(_describe(results[-1]))
        except KeyboardInterrupt:
            # Ray workers are not in the terminal's process group: Ctrl-C reaches only this driver.
            # ray.cancel drops the queued runs and sends SIGINT to the running ones, whose training
            # then finishes its episode, writes a checkpoint and returns. Wait for that: leaving
            # now would shut Ray down and kill them before the checkpoint is written.
            for ref in remaining:
                ray.cancel(ref)
            log("interrupted: waiting for the running runs to write their checkpoints (Ctrl-C again to abort)")
            for ref in remaining:  # ray.get waits until the task has ended
                log(_describe(_ray_result(ray, ref, refs[ref])))
            raise
        return results
    finally:
        if started:
            ray.shutdown()


def _ray_result(ray, ref, spec: RunSpec) -> RunResult:
    """The outcome of one Ray task, once it has ended (``ray.get`` waits for it)."""
    try:
        return ray.get(ref)
    except ray.exceptions.TaskCancelledError:  # cancelled by Ctrl-C before it started
        return RunResult(spec, "interrupted", NOT_STARTED)
    except Exception as err:  # noqa: BLE001  (a dead Ray worker or node: report it, keep the others)
        return RunResult(spec, "failed", f"Ray task failed: {err}")


def _describe(result: RunResult) -> str:
    if result.status == "failed":
        first = result.error.strip().splitlines()[-1] if result.error.strip() else "unknown error"
        return f"failed  {result.spec.name}: {first}"
    return f"{result.status:<7} {result.spec.name} ({result.wall_s:.0f} s)"


def run_grid(
    grid: Grid,
    *,
    workers: int | None = None,
    ray_address: str | None = None,
    run_fn: RunFn = train_run,
    log: Callable[[str], None] = print,
) -> list[RunResult]:
    """Run every unfinished run of ``grid``; finished ones come back as "skipped".

    ``run_fn(spec)`` trains one run into ``spec.run_dir`` and must write ``summary.json`` last;
    it must be picklable by reference (a module-level function) for the process pool and Ray.
    """
    prepare_grid(grid)
    runs = grid.runs
    skipped = [RunResult(s, "skipped") for s in runs if is_finished(s.run_dir)]
    for r in skipped:
        log(f"skipped {r.spec.name} (finished)")
    pending = [s for s in runs if not is_finished(s.run_dir)]
    if not pending:
        return skipped
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(pending)))
    if ray_address is None:
        done = _run_local(pending, run_fn, n_workers, log)
    else:
        done = _run_ray(pending, run_fn, ray_address, workers or os.cpu_count() or 1, log)
    order = {s: i for i, s in enumerate(runs)}
    return sorted(skipped + done, key=lambda r: order[r.spec])


def compare_cli(args: CompareArgs, *, run_fn: RunFn = train_run) -> int:
    """Entry point of ``sesac compare``: 0 when every run is finished, 1 if one failed, 2 on bad input.

    ``run_fn`` is the function that trains one run; the product uses :func:`train_run` (tests
    inject a fast stand-in).
    """
    if threading.current_thread() is threading.main_thread():
        # A shell without job control starts background jobs with SIGINT ignored, and Python
        # keeps it so; then `kill -INT` could not stop a Ray grid, whose workers hear only us.
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        grid = parse_grid(args)
        results = run_grid(grid, workers=args.workers, ray_address=args.ray_address, run_fn=run_fn)
        interrupted = any(r.status == "interrupted" for r in results)
    except GridError as err:
        print(f"sesac compare: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C in the driver itself
        interrupted = True
    if interrupted:
        print("sesac compare: interrupted; rerun the same command to resume the grid", file=sys.stderr)
        return 130
    failed = [r for r in results if r.status == "failed"]
    for r in failed:
        print(f"\n--- {r.spec.name} failed ---\n{r.error}", file=sys.stderr)
    n_done = sum(r.status == "done" for r in results)
    n_skip = sum(r.status == "skipped" for r in results)
    print(f"{grid.mission}: {n_done} run(s) done, {n_skip} already finished, {len(failed)} failed; grid in {grid.out}")
    if failed:
        print("rerun the same command to retry the failed runs (finished ones are skipped)", file=sys.stderr)
        return 1
    print(f"tables and figures: sesac report {grid.out}")
    return 0
