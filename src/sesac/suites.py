"""Held-out evaluation suites: fixed, seeded lists of starts that every policy is flown from.

A suite is a mission's start distribution drawn once, with its own seeds (a ``SeedSequence`` on
``SUITE_ENTROPY``, which training's episode seeds never use), so the same list of starts comes
back on every call and every policy, learned or scripted, meets the same ones.

- ``nominal``: the paper's fixed start (only JSBSim's seed varies);
- ``randomized``: :func:`sesac.envs.start_ranges` ``(mission, "randomized")`` in calm air;
- ``wind``: the randomized starts in ``moderate`` wind and turbulence;
- ``maneuvers`` (MTCM): the randomized suite's starts, episode for episode (the same reset seeds,
  the same aircraft, target and air), each with a target motion drawn on its own seeds
  (:class:`sesac.envs.motions.MotionRanges`: S-turns, straight legs, a reversal or the circle, half
  of them with a change of speed). Training never draws it (``--env.starts maneuvers`` draws
  motions from generators of its own), and flown beside ``randomized`` it is a paired comparison:
  what changes from one episode to its pair is the target's motion alone.

:func:`fly_suite` flies one (``sesac evaluate --suite`` a policy through it, ``sesac fly --suite``
the scripted pilot), :func:`summarize_suite` gives the success rate with its 95 % Wilson
interval, the failure breakdown and the mean time to success, and :func:`plot_suite_map` draws
the outcome over heading offset and distance.

*Flying on* (``--fly-on S``, MTCM): the mission's success, 5 steps in the chase cone, ends the
episode, so a policy that dives through the cone and strikes the ground a second later counts as
flying the chase. With ``fly_on_s`` the success ends nothing (:func:`fly_on_settings`), the episode
goes on for S more seconds (:class:`FlyOn`), and each success records how long the aircraft flew
on after it without failing: the *survived* successes are those that reach the S seconds.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from sesac.missions import Mission
from sesac.missions import mission as _mission
from sesac.rollout import Act, rollout

SUITES = ("nominal", "randomized", "wind", "maneuvers")
"""Names of the evaluation suites."""
SUITE_ENTROPY = 0x5E5AC_E7A1
"""Root of the suites' seeds; training draws its seeds from (run seed, episode) instead."""
_SUITE_DISTRIBUTIONS = {"nominal": ("nominal", "none"), "randomized": ("randomized", "none"), "wind": ("randomized", "moderate"),
                        "maneuvers": ("maneuvers", "none")}
_PAIRED_WITH = {"maneuvers": "randomized"}
"""A suite that flies another's starts, episode for episode, with a motion added."""


@dataclass(frozen=True)
class SuiteEpisode:
    """One episode of a suite: the reset seed and the start."""

    index: int
    seed: int
    start: Any


def suite_episodes(mission: str | Mission, suite: str, episodes: int,
                   target_altitude_ft: float | None = None) -> list[SuiteEpisode]:
    """The first ``episodes`` episodes of a suite; the same list on every call. ``target_altitude_ft``
    puts the target at that altitude in every start (a hold run's ``--env.mtcm-hold-target-altitude-ft``;
    None: the mission's 500 ft), every draw the same."""
    import sesac.envs

    if suite not in SUITES:
        raise ValueError(f"unknown suite {suite!r}; choose one of {', '.join(SUITES)}")
    if episodes < 1:
        raise ValueError(f"a suite needs at least 1 episode, got {episodes!r}")
    starts, wind = _SUITE_DISTRIBUTIONS[suite]
    altitude = {} if target_altitude_ft is None else {"target_altitude_ft": float(target_altitude_ft)}
    config = sesac.envs.default_config(mission, starts=starts, wind=wind, **altitude)
    nominal = config.nominal_start
    seeds_of = _PAIRED_WITH.get(suite, suite)
    out = []
    for i in range(episodes):
        rng = np.random.default_rng(np.random.SeedSequence([SUITE_ENTROPY, SUITES.index(seeds_of), i]))
        # The motion's own generator: the paired suite's numbers come out of rng unchanged.
        motion_rng = np.random.default_rng(np.random.SeedSequence([SUITE_ENTROPY, SUITES.index(suite), i]))
        seed = int(rng.integers(0, 2**31 - 1))
        out.append(SuiteEpisode(i, seed, config.starts.sample(nominal, rng, motion_rng)))
    return out


@dataclass(frozen=True)
class SuiteOutcome:
    """How one suite episode ended."""

    episode: SuiteEpisode
    is_success: bool
    failure: str
    score: float
    steps: int
    time_s: float
    """When the success came (what the suite's time to success averages; with MTCM's
    ``success_ends=False`` or a fly-on the episode goes on after it), else when the episode ended."""
    flown_on_s: float | None = None
    """With a fly-on: the seconds flown after the success before the episode ended (the fly-on's
    S for a survived success); None without a success or without a fly-on."""

    @property
    def survived(self) -> bool:
        """A success that the aircraft flew on from for the whole fly-on without failing."""
        return self.is_success and self.flown_on_s is not None and self.failure == ""


def fly_on_settings(mission: str | Mission, settings: dict[str, Any], fly_on_s: float) -> dict[str, Any]:
    """``settings`` (keywords of :func:`sesac.envs.make`) for flying on ``fly_on_s`` seconds after
    the success: MTCM's success ends nothing (its cone reward then must be ``every``) and the time
    limit grows by ``fly_on_s``, so that a success at the last moment gets its full fly-on."""
    import sesac.envs

    if not _mission(mission).can_fly_on:
        raise ValueError(f"flying on after the success is for MTCM (PAM's success ends the approach), got {str(mission)!r}")
    if not (fly_on_s > 0.0 and math.isfinite(fly_on_s)):
        raise ValueError(f"fly_on_s must be a positive number of seconds, got {fly_on_s!r}")
    limit = settings.get("max_time_s") or sesac.envs.default_config(mission).max_time_s
    return dict(settings) | {"success_ends": False, "cone_reward": "every", "max_time_s": limit + fly_on_s}


class FlyOn(gym.Wrapper):
    """End an episode ``seconds`` after its success (a truncation; ``info["is_success"]`` True,
    ``info["failure"]`` ""), for an env made with :func:`fly_on_settings`, whose success does not
    end the episode and whose time limit is the mission's + ``seconds``. An episode without a
    success by the mission's own limit ends there, a time-out as without the fly-on.
    ``flown_on_s``: seconds flown since the success (None before it)."""

    def __init__(self, env: gym.Env, seconds: float) -> None:
        super().__init__(env)
        config = env.unwrapped.config
        if getattr(config, "success_ends", True):
            raise ValueError("FlyOn needs an env whose success does not end the episode (fly_on_settings)")
        self._steps_after = int(round(seconds * config.agent_hz))
        self._limit_steps = config.max_steps - self._steps_after  # the mission's own time limit
        self._success_step: int | None = None
        self._steps = 0

    @property
    def flown_on_s(self) -> float | None:
        if self._success_step is None:
            return None
        return (self._steps - self._success_step) / self.env.unwrapped.config.agent_hz

    def reset(self, **kwargs):
        self._success_step, self._steps = None, 0
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        if self._success_step is None and self.env.unwrapped.succeeded:
            self._success_step = self._steps
        if not (terminated or truncated):
            if self._success_step is not None and self._steps - self._success_step >= self._steps_after:
                truncated = True
                info["is_success"], info["failure"] = True, ""
            elif self._success_step is None and self._steps >= self._limit_steps:
                truncated = True
                info["is_success"], info["failure"] = False, "timeout"
        return obs, reward, terminated, truncated, info


def fly_suite(env, act: Act, episodes: list[SuiteEpisode], criterion, *,
              to_env: Callable[[np.ndarray], np.ndarray] | None = None,
              on_reset: Callable[[], None] | None = None, fly_on_s: float | None = None,
              on_step: Callable[[dict[str, Any]], None] | None = None) -> list[SuiteOutcome]:
    """Fly ``act(obs, info) -> action`` through the suite's starts under ``criterion``.

    ``to_env`` maps the action onto the env's box (see :func:`sesac.rollout.rollout`);
    ``on_reset`` runs before each episode (a pilot that keeps state forgets it there), ``on_step``
    with each step's ``info`` (``sesac.hold_report.HoldRecorder``).
    ``fly_on_s``: fly on that long after each success (``env`` made with :func:`fly_on_settings`).
    """
    if fly_on_s is not None:
        env = FlyOn(env, fly_on_s)
    outcomes = []
    for ep in episodes:
        if on_reset is not None:
            on_reset()
        success_time: list[float] = []

        def watch(*step) -> None:  # the time of the success, which need not end the episode
            if not success_time and getattr(env.unwrapped, "succeeded", False):
                success_time.append(float(step[-1]["sim_time_s"]))
            if on_step is not None:
                on_step(step[-1])

        flown = rollout(env, act, seed=ep.seed, options={"start": ep.start, "criterion": criterion}, to_env=to_env,
                        on_step=watch)
        time_s = success_time[0] if flown.is_success and success_time else float(flown.info["sim_time_s"])
        flown_on = env.flown_on_s if fly_on_s is not None and flown.is_success else None
        outcomes.append(SuiteOutcome(ep, flown.is_success, flown.failure, flown.score, flown.steps, time_s, flown_on))
    return outcomes


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % at the default ``z``)."""
    if n <= 0:
        raise ValueError(f"n must be positive, got {n!r}")
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, {n}], got {successes!r}")
    p = successes / n
    denominator = 1.0 + z * z / n
    center = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n)) / denominator
    return (max(0.0, center - half), min(1.0, center + half))


def summarize_suite(outcomes: list[SuiteOutcome], fly_on_s: float | None = None) -> dict[str, Any]:
    """Success rate with its 95 % Wilson interval, failure counts, mean time to success [s]; with
    ``fly_on_s``, how many successes the aircraft survived (:func:`_fly_on_summary`)."""
    n = len(outcomes)
    k = sum(o.is_success for o in outcomes)
    low, high = wilson_interval(k, n)
    times = [o.time_s for o in outcomes if o.is_success]
    return {
        "episodes": n,
        "successes": int(k),
        "success_rate": k / n,
        "success_rate_ci95": [low, high],
        "failures": dict(sorted(Counter(o.failure for o in outcomes if not o.is_success).items())),
        "mean_time_to_success_s": float(np.mean(times)) if times else None,
        "mean_score": float(np.mean([o.score for o in outcomes])),
    } | (_fly_on_summary(outcomes, fly_on_s) if fly_on_s is not None else {})


def _fly_on_summary(outcomes: list[SuiteOutcome], fly_on_s: float) -> dict[str, Any]:
    """How the successes ended when flown on: survived (the whole fly-on) or the failure."""
    n = len(outcomes)
    successes = [o for o in outcomes if o.is_success]
    k = sum(o.survived for o in successes)
    low, high = wilson_interval(k, n)
    died = [o.flown_on_s for o in successes if not o.survived]
    return {
        "fly_on_s": fly_on_s,
        "survived": int(k),
        "survived_rate": k / n,
        "survived_rate_ci95": [low, high],
        "after_success": dict(sorted(Counter("survived" if o.survived else o.failure for o in successes).items())),
        "median_s_to_failure_after_success": float(np.median(died)) if died else None,
    }


def write_suite(outcomes: list[SuiteOutcome], summary: dict[str, Any], out_dir: Path, title: str,
                extra: dict[str, list] | None = None) -> dict[str, str]:
    """Write ``suite.csv`` (one row per episode: its start and outcome, then the ``extra`` columns,
    name -> one value per episode), ``results.json`` and the map."""
    extra = extra or {}
    out_dir.mkdir(parents=True, exist_ok=True)
    start_names = [f.name for f in dataclasses.fields(outcomes[0].episode.start)]
    fly_on = "fly_on_s" in summary
    with open(out_dir / "suite.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["index", "seed", *start_names, "is_success", "failure", "score", "steps", "time_s"]
                   + (["flown_on_s", "survived"] if fly_on else []) + list(extra))
        for i, o in enumerate(outcomes):
            start = [getattr(o.episode.start, name) for name in start_names]
            w.writerow([o.episode.index, o.episode.seed, *start, int(o.is_success), o.failure, o.score, o.steps, o.time_s]
                       + (["" if o.flown_on_s is None else o.flown_on_s, int(o.survived)] if fly_on else [])
                       + [values[i] for values in extra.values()])
    files = {"csv": str(out_dir / "suite.csv"), "map": str(plot_suite_map(outcomes, summary, out_dir / "suite_map.png", title)),
             "results": str(out_dir / "results.json")}
    (out_dir / "results.json").write_text(json.dumps(summary | {"files": files}, indent=2) + "\n")
    return files


def plot_suite_map(outcomes: list[SuiteOutcome], summary: dict[str, Any], path: Path, title: str) -> Path:
    """Outcome against heading offset × target distance (left) and altitude × airspeed (right)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4.5))
    FigureCanvasAgg(fig)
    kinds = sorted({"success" if o.is_success else o.failure for o in outcomes}, key=lambda s: (s != "success", s))
    style = {"success": ("o", "tab:green")}
    palette = ["tab:red", "tab:orange", "tab:purple", "tab:brown", "tab:gray"]
    for i, kind in enumerate(k for k in kinds if k != "success"):
        style[kind] = ("x", palette[i % len(palette)])
    for j, (xname, yname, xlabel, ylabel) in enumerate(
        (("heading_offset_deg", "target_distance_km", "heading offset from the target's bearing [deg]", "target distance [km]"),
         ("true_airspeed_kts", "altitude_ft", "true airspeed [kt]", "altitude [ft]"))
    ):
        ax = fig.add_subplot(1, 2, j + 1)
        for kind in kinds:
            pts = [o for o in outcomes if ("success" if o.is_success else o.failure) == kind]
            marker, color = style[kind]
            ax.scatter([getattr(o.episode.start, xname) for o in pts], [getattr(o.episode.start, yname) for o in pts],
                       marker=marker, color=color, label=f"{kind} ({len(pts)})", s=22)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    fig.axes[0].legend(fontsize=8)
    low, high = summary["success_rate_ci95"]
    fig.suptitle(f"{title}: {summary['successes']}/{summary['episodes']} successes "
                 f"({summary['success_rate']:.0%}, 95 % CI {low:.0%}–{high:.0%})", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def suite_dir(base: Path, suite: str, fly_on_s: float | None = None) -> Path:
    """Where a suite's files go under an evaluation folder: ``base/suite-<name>``, or
    ``base/suite-<name>-flyon<S>s`` when flown on."""
    return Path(base) / (f"suite-{suite}" + ("" if fly_on_s is None else f"-flyon{fly_on_s:g}s"))


def print_suite(summary: dict[str, Any], label: str, extra_lines: list[str] = ()) -> None:
    """One line of a suite's outcome, ``extra_lines`` (``sesac.hold_report.hold_lines``), then its files."""
    low, high = summary["success_rate_ci95"]
    t = summary["mean_time_to_success_s"]
    failures = ", ".join(f"{k} {v}" for k, v in summary["failures"].items()) or "none"
    print(f"{label}, {summary['suite']} suite: {summary['successes']}/{summary['episodes']} successes "
          f"({summary['success_rate']:.1%}, 95% CI {low:.1%}-{high:.1%}); failures: {failures}; "
          f"mean time to success {'-' if t is None else f'{t:.1f} s'}")
    if "fly_on_s" in summary:
        low, high = summary["survived_rate_ci95"]
        ended = ", ".join(f"{k} {v}" for k, v in summary["after_success"].items()) or "no success"
        m = summary["median_s_to_failure_after_success"]
        print(f"  flown on {summary['fly_on_s']:g} s after the success: {summary['survived']}/{summary['episodes']} survived "
              f"({summary['survived_rate']:.1%}, 95% CI {low:.1%}-{high:.1%}); the successes ended: {ended}"
              + ("" if m is None else f"; a failure came a median {m:.1f} s after the success"))
    for line in extra_lines:
        print(line)
    for name, path in summary["files"].items():
        print(f"  {name}: {path}")
