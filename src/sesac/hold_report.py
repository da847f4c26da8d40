"""How a set of chases in MTCM's hold mode went: held share, failures, closest approach, trail range.

The mission's success says only whether a chase held. This module says how: from each episode's
per-step range and hold time (``info["range_km"]``, ``info["hold_s"]``), its closest approach
(``info["closest_km"]``) and its end, :func:`hold_chase` makes a :class:`HoldChase`, and
:func:`hold_report` sums a list of them up:

- ``held``: the chases that held the hold time with no collision; with a fly-on
  (``sesac.suites.FlyOn``) a collision after the success spoils the chase as well, so a chase that
  wins the hold by flying through the target is not counted; the share has its Wilson 95 % interval;
- ``failures``: how many episodes ended in each failure (ground, overshoot, timeout, collision,
  ...; with a fly-on also those that failed after the success);
- ``closest_km``: the closest approach of each episode: min, 5 %, median, 95 %;
- ``trail_km``: over the held chases, the range during the hold (the hold-time steps in a row that
  won it): the mean of the chases' means, the std of those means across chases, and the mean of
  each chase's std within its hold (how steadily it trailed).

Pure functions of plain numbers, so they are tested on hand-made chases; ``sesac evaluate`` and
``sesac fly`` glue them to their flights (:class:`HoldRecorder`) in the hold mode only.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sesac.suites import wilson_interval

COLUMNS = ("held", "closest_km", "trail_mean_km", "trail_std_km", "hold_start_s", "hold_end_s")
"""The columns :func:`row` adds to a hold-mode suite.csv."""


@dataclass(frozen=True)
class HoldChase:
    """One chase in the hold mode, as :func:`hold_report` reads it."""

    held: bool
    """the hold time was held with no collision (over a fly-on too)"""
    failure: str
    """the failure that ended the episode ("" for none)"""
    closest_km: float
    """the closest approach of the episode [km]"""
    trail_range_km: tuple[float, ...] = ()
    """the range at each step of the hold that won it [km] (empty if not held)"""
    hold_t_s: tuple[float, float] | None = None
    """the simulated times the hold began and ended [s] (None if it never held)"""


def hold_chase(t_s, range_km, hold_s, *, goal_s: float, closest_km: float, is_success: bool, failure: str) -> HoldChase:
    """The :class:`HoldChase` of one episode from its per-step series.

    ``t_s``, ``range_km``, ``hold_s``: each step's simulated time, range and seconds held in a row
    (``info["hold_s"]``); ``goal_s``: the hold time of the success; ``closest_km``, ``is_success``,
    ``failure``: the episode's (the last step's ``info``, :class:`sesac.rollout.Episode`). The hold
    is the run of steps whose hold time first reaches ``goal_s``: the ``goal_s`` seconds up to it.
    """
    t, r, h = (np.asarray(x, dtype=float) for x in (t_s, range_km, hold_s))
    if not (len(t) == len(r) == len(h)):
        raise ValueError(f"t_s, range_km and hold_s must have one value a step, got {len(t)}, {len(r)} and {len(h)}")
    reached = np.flatnonzero(h >= goal_s - 1e-9)
    window, span = (), None
    if reached.size:
        end = int(reached[0])
        # hold_s counts the steps held; the step before the first of them holds 0 s.
        first = int(np.flatnonzero(h[: end + 1] <= 1e-9)[-1]) + 1 if np.any(h[: end + 1] <= 1e-9) else 0
        window = tuple(float(x) for x in r[first: end + 1])
        span = (float(t[end]) - goal_s, float(t[end]))  # goal_s seconds of hold steps up to the success
    held = bool(is_success and reached.size and failure != "collision")
    return HoldChase(held, failure, float(closest_km), window if held else (), span)


@dataclass
class HoldRecorder:
    """Collect what :func:`hold_chase` and the chase plot need while episodes fly: ``reset()``
    before each episode, ``step(info)`` after each step, then :meth:`chase` and :meth:`series` of
    each episode."""

    goal_s: float
    _traces: list[dict[str, list[float]]] = field(default_factory=list)

    KEYS = ("sim_time_s", "range_km", "hold_s", "closest_km", "aa_deg", "hca_deg")
    """The ``info`` entries recorded at each step."""

    def reset(self) -> None:
        """Start the next episode's trace."""
        self._traces.append({k: [] for k in self.KEYS})

    def step(self, info: dict[str, Any]) -> None:
        """Record one step's :data:`KEYS`."""
        for k, values in self._traces[-1].items():
            values.append(float(info[k]))

    def __len__(self) -> int:
        return len(self._traces)

    def chase(self, index: int, is_success: bool, failure: str) -> HoldChase:
        """The :class:`HoldChase` of episode ``index`` that ended with ``is_success`` and ``failure``."""
        x = self._traces[index]
        return hold_chase(x["sim_time_s"], x["range_km"], x["hold_s"], goal_s=self.goal_s,
                          closest_km=x["closest_km"][-1] if x["closest_km"] else math.inf, is_success=is_success,
                          failure=failure)

    def series(self, index: int) -> dict[str, np.ndarray]:
        """Episode ``index``'s per-step :data:`KEYS` as arrays."""
        return {k: np.asarray(v, dtype=float) for k, v in self._traces[index].items()}


def hold_report(chases: list[HoldChase], goal_s: float) -> dict[str, Any]:
    """The summary of ``chases`` (the module docstring); JSON-ready."""
    n = len(chases)
    if n == 0:
        raise ValueError("a hold report needs at least one chase")
    k = sum(c.held for c in chases)
    low, high = wilson_interval(k, n)
    closest = np.array([c.closest_km for c in chases], dtype=float)
    held = [np.asarray(c.trail_range_km, dtype=float) for c in chases if c.held and c.trail_range_km]
    means = np.array([x.mean() for x in held])
    trail = None if not held else {
        "mean": float(means.mean()),
        "std_across_chases": float(means.std()),
        "mean_std_within_hold": float(np.mean([x.std() for x in held])),
        "chases": len(held),
    }
    return {
        "hold_s": goal_s,
        "episodes": n,
        "held": int(k),
        "held_rate": k / n,
        "held_rate_ci95": [low, high],
        "failures": dict(sorted(Counter(c.failure for c in chases if c.failure).items())),
        "closest_km": {"min": float(closest.min()), "p5": float(np.percentile(closest, 5)),
                       "median": float(np.median(closest)), "p95": float(np.percentile(closest, 95))},
        "trail_km": trail,
    }


def hold_lines(report: dict[str, Any]) -> list[str]:
    """The printed lines of a :func:`hold_report`."""
    low, high = report["held_rate_ci95"]
    failures = ", ".join(f"{k} {v}" for k, v in report["failures"].items()) or "none"
    c = report["closest_km"]
    lines = [f"  held {report['hold_s']:g} s with no collision: {report['held']}/{report['episodes']} "
             f"({report['held_rate']:.1%}, 95% CI {low:.1%}-{high:.1%}); failures: {failures}",
             f"  closest approach [km]: min {c['min']:.3f}, 5% {c['p5']:.3f}, median {c['median']:.3f}, 95% {c['p95']:.3f}"]
    t = report["trail_km"]
    if t is not None:
        lines.append(f"  trail range over the {t['chases']} holds [km]: mean {t['mean']:.3f}, std across chases "
                     f"{t['std_across_chases']:.3f}, mean std within a hold {t['mean_std_within_hold']:.3f}")
    return lines


def row(chase: HoldChase) -> list[Any]:
    """The :data:`COLUMNS` of one chase in suite.csv ("" where it did not hold)."""
    x = np.asarray(chase.trail_range_km, dtype=float)
    start, end = chase.hold_t_s if chase.hold_t_s is not None else ("", "")
    return [int(chase.held), chase.closest_km, float(x.mean()) if x.size else "", float(x.std()) if x.size else "",
            start, end]


def suite_hold(recorder: HoldRecorder, outcomes) -> tuple[dict[str, Any], dict[str, list]]:
    """(report, suite.csv's extra columns) of a suite flown with ``recorder`` (``sesac.suites.SuiteOutcome`` each)."""
    chases = [recorder.chase(i, o.is_success, o.failure) for i, o in enumerate(outcomes)]
    rows = [row(c) for c in chases]
    return hold_report(chases, recorder.goal_s), {name: [r[j] for r in rows] for j, name in enumerate(COLUMNS)}


def hold_pictures(recorder: HoldRecorder, index: int, chase: HoldChase, traj, config, out_dir, title: str):
    """Mark the hold on ``traj`` (a :class:`sesac.viz.trajectory.Trajectory`, for trajectory.png and
    the ACMI file written after) and write ``out_dir/chase.png`` of episode ``index``; its path.
    ``config``: the environment's :class:`~sesac.envs.config.MtcmConfig` (band, cone, collision)."""
    from pathlib import Path

    from sesac.viz.chase import plot_chase

    if traj is not None:
        traj.hold_t_s = chase.hold_t_s if chase.held else None
    criterion = config.hold_criterion
    outcome = "held" if chase.held else (chase.failure or "not held")
    return plot_chase(recorder.series(index), Path(out_dir) / "chase.png",
                      band_km=(criterion.min_distance_km, criterion.distance_km), angle_deg=criterion.angle_deg,
                      goal_s=recorder.goal_s, collision_km=config.hold_collision_km,
                      hold_t_s=chase.hold_t_s if chase.held else None, title=f"{title}: {outcome}")
