"""Held-out evaluation suites: fixed, seeded lists of starts that every policy is flown from.

A suite is a mission's start distribution drawn once, with its own seeds (a ``SeedSequence`` on
``SUITE_ENTROPY``, which training's episode seeds never use), so the same list of starts comes
back on every call and every policy, learned or scripted, meets the same ones.

- ``nominal``: the paper's fixed start (only JSBSim's seed varies);
- ``randomized``: :func:`sesac.envs.start_ranges` ``(mission, "randomized")`` in calm air;
- ``wind``: the randomized starts in ``moderate`` wind and turbulence.

:func:`fly_suite` flies one (``sesac evaluate --suite`` a policy through it, ``sesac fly --suite``
the scripted pilot), :func:`summarize_suite` gives the success rate with its 95 % Wilson
interval, the failure breakdown and the mean time to success, and :func:`plot_suite_map` draws
the outcome over heading offset and distance.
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

import numpy as np

from sesac.rollout import Act, rollout

SUITES = ("nominal", "randomized", "wind")
"""Names of the evaluation suites."""
SUITE_ENTROPY = 0x5E5AC_E7A1
"""Root of the suites' seeds; training draws its seeds from (run seed, episode) instead."""
_SUITE_DISTRIBUTIONS = {"nominal": ("nominal", "none"), "randomized": ("randomized", "none"), "wind": ("randomized", "moderate")}


@dataclass(frozen=True)
class SuiteEpisode:
    """One episode of a suite: the reset seed and the start."""

    index: int
    seed: int
    start: Any


def suite_episodes(mission: str, suite: str, episodes: int) -> list[SuiteEpisode]:
    """The first ``episodes`` episodes of a suite; the same list on every call."""
    import sesac.envs

    if suite not in SUITES:
        raise ValueError(f"unknown suite {suite!r}; choose one of {', '.join(SUITES)}")
    if episodes < 1:
        raise ValueError(f"a suite needs at least 1 episode, got {episodes!r}")
    starts, wind = _SUITE_DISTRIBUTIONS[suite]
    config = sesac.envs.default_config(mission, starts=starts, wind=wind)
    nominal = config.nominal_start
    out = []
    for i in range(episodes):
        rng = np.random.default_rng(np.random.SeedSequence([SUITE_ENTROPY, SUITES.index(suite), i]))
        seed = int(rng.integers(0, 2**31 - 1))
        out.append(SuiteEpisode(i, seed, config.starts.sample(nominal, rng)))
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


def fly_suite(env, act: Act, episodes: list[SuiteEpisode], criterion, *,
              to_env: Callable[[np.ndarray], np.ndarray] | None = None,
              on_reset: Callable[[], None] | None = None) -> list[SuiteOutcome]:
    """Fly ``act(obs, info) -> action`` through the suite's starts under ``criterion``.

    ``to_env`` maps the action onto the env's box (see :func:`sesac.rollout.rollout`);
    ``on_reset`` runs before each episode (a pilot that keeps state forgets it there).
    """
    outcomes = []
    for ep in episodes:
        if on_reset is not None:
            on_reset()
        flown = rollout(env, act, seed=ep.seed, options={"start": ep.start, "criterion": criterion}, to_env=to_env)
        outcomes.append(SuiteOutcome(ep, flown.is_success, flown.failure, flown.score, flown.steps,
                                     float(flown.info["sim_time_s"])))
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


def summarize_suite(outcomes: list[SuiteOutcome]) -> dict[str, Any]:
    """Success rate with its 95 % Wilson interval, failure counts, mean time to success [s]."""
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
    }


def write_suite(outcomes: list[SuiteOutcome], summary: dict[str, Any], out_dir: Path, title: str) -> dict[str, str]:
    """Write ``suite.csv`` (one row per episode: its start and outcome), ``results.json`` and the map."""
    out_dir.mkdir(parents=True, exist_ok=True)
    start_names = [f.name for f in dataclasses.fields(outcomes[0].episode.start)]
    with open(out_dir / "suite.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["index", "seed", *start_names, "is_success", "failure", "score", "steps", "time_s"])
        for o in outcomes:
            start = [getattr(o.episode.start, name) for name in start_names]
            w.writerow([o.episode.index, o.episode.seed, *start, int(o.is_success), o.failure, o.score, o.steps, o.time_s])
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


def suite_dir(base: Path, suite: str) -> Path:
    """Where a suite's files go under an evaluation folder: ``base/suite-<name>``."""
    return Path(base) / f"suite-{suite}"


def print_suite(summary: dict[str, Any], label: str) -> None:
    """One line of a suite's outcome, then its files."""
    low, high = summary["success_rate_ci95"]
    t = summary["mean_time_to_success_s"]
    failures = ", ".join(f"{k} {v}" for k, v in summary["failures"].items()) or "none"
    print(f"{label}, {summary['suite']} suite: {summary['successes']}/{summary['episodes']} successes "
          f"({summary['success_rate']:.1%}, 95% CI {low:.1%}-{high:.1%}); failures: {failures}; "
          f"mean time to success {'-' if t is None else f'{t:.1f} s'}")
    for name, path in summary["files"].items():
        print(f"  {name}: {path}")
