"""Metrics of one run's episode log: the figures of Tables 5 and 6, and intervals over seeds.

One set of names serves every reader: ``summary.json`` (:func:`summarize`), ``sesac report``
(:func:`split_metrics`) and the tests. The functions are pure: they take a ``pandas.DataFrame``
with the columns of ``episodes.csv`` (docs/INTERFACES.md), as :func:`check_episodes` returns it.
Episode indices are the log's, 0-based; the report adds 1 to print the paper's 1-based
"episode number".

First convergent episode (the paper's Eq. 7, read as SPEC section 7 says): the first episode t
with a full window of 51 scores (t >= 50) such that ``sum_{i=0}^{50} (R_{t-i} - R_s) > -R_s / 2``,
i.e. the window's mean score is above ``R_s - R_s/102`` (about 485.2 for R_s = 490). The paper's
inequality as printed (``< R_s/2``) holds for every failing run, hence the reading.

SeSAC's split:

- "entire": every episode; successes are mission successes (``is_success``) under the criterion
  in force in each episode.
- "final goal": episodes from the first one with ``final_goal == 1`` on; successes are
  ``is_success`` of the episodes flown under the final criterion. Its first convergent episode
  is the first t at or after that episode whose window (which may reach back into the
  curriculum's earlier levels, as the paper's 627 -> 660 for MTCM implies) passes the test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from sesac.config import SUCCESS_SCORE

CONVERGENCE_WINDOW = 51
"""Episodes in the convergence window of Eq. (7): i = 0..50."""
DEFAULT_RESAMPLES = 10_000
"""Resamples of the percentile bootstrap."""

SPLIT_ENTIRE = "entire"
SPLIT_FINAL = "final goal"
SPLITS = (SPLIT_ENTIRE, SPLIT_FINAL)

REQUIRED_COLUMNS = ("episode", "score", "is_success", "score_success", "final_goal")
"""Columns this module needs from ``episodes.csv``."""


def check_episodes(df: pd.DataFrame, *, source: str = "episode log") -> pd.DataFrame:
    """Validate an episode log (columns, contiguous 0-based episodes) and return it sorted."""
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"{source}: missing column(s) {', '.join(missing)} (see docs/INTERFACES.md)")
    df = df.drop_duplicates("episode", keep="last").sort_values("episode").reset_index(drop=True)
    episodes = df["episode"].to_numpy()
    if len(episodes) and not np.array_equal(episodes, np.arange(len(episodes))):
        raise ValueError(f"{source}: episodes are not 0..{len(episodes) - 1} without gaps")
    return df


def first_convergent_episode(
    scores: np.ndarray | pd.Series | list[float],
    *,
    success_score: float = SUCCESS_SCORE,
    window: int = CONVERGENCE_WINDOW,
    start: int = 0,
) -> int | None:
    """The first 0-based episode t >= max(start, window - 1) that passes Eq. (7); None if none.

    The test: ``sum(scores[t - window + 1 : t + 1] - success_score) > -success_score / 2``.
    """
    s = np.asarray(scores, dtype=float)
    if window < 1:
        raise ValueError(f"window must be at least 1, got {window}")
    if len(s) < window:
        return None
    # sums[j] is the window ending at episode j + window - 1; convolve avoids cumsum round-off.
    sums = np.convolve(s - success_score, np.ones(window), mode="valid")
    ends = np.arange(window - 1, len(s))
    passing = np.flatnonzero((sums > -success_score / 2.0) & (ends >= start))
    return int(ends[passing[0]]) if passing.size else None


def first_final_goal_episode(df: pd.DataFrame) -> int | None:
    """The first 0-based episode flown under the final goal, or None if it never was."""
    hits = np.flatnonzero(df["final_goal"].to_numpy().astype(int) == 1)
    return int(df["episode"].iloc[hits[0]]) if hits.size else None


@dataclass(frozen=True)
class SplitMetrics:
    """Table 5/6 figures of one run over one split ("entire" or "final goal").

    Episode indices (``first_episode``, ``first_convergent_episode``) are 0-based; None where
    there is none (a "final goal" split of a run that never reached it, a run that never
    converged). The scores are NaN for an empty split.
    """

    split: str
    episodes: int
    first_episode: int | None
    min_score: float
    max_score: float
    mean_score: float
    successes: int
    """Mission successes (``is_success``)."""
    score_successes: int
    """Episodes with score >= R_s (the algorithms' test)."""
    success_disagreements: int
    """Episodes where the two success tests differ."""
    first_convergent_episode: int | None

    @property
    def success_rate(self) -> float:
        """Mission successes per episode of the split (NaN for an empty split)."""
        return self.successes / self.episodes if self.episodes else math.nan


def split_metrics(
    df: pd.DataFrame,
    split: str = SPLIT_ENTIRE,
    *,
    success_score: float = SUCCESS_SCORE,
    window: int = CONVERGENCE_WINDOW,
) -> SplitMetrics:
    """Metrics of one run's episode log (checked by :func:`check_episodes`) over ``split``."""
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r}; expected one of {SPLITS}")
    scores_all = df["score"].to_numpy(dtype=float)
    if split == SPLIT_ENTIRE:
        start = 0 if len(df) else None
        part = df
        successes = int(part["is_success"].astype(int).sum())
    else:
        start = first_final_goal_episode(df)
        part = df.iloc[start:] if start is not None else df.iloc[0:0]
        # The curriculum never moves back, but count only episodes flown under the final
        # criterion in case a log says otherwise.
        successes = int((part["is_success"].astype(int) & part["final_goal"].astype(int)).sum())
    scores = part["score"].to_numpy(dtype=float)
    empty = len(scores) == 0
    converged = (
        first_convergent_episode(scores_all, success_score=success_score, window=window, start=start)
        if start is not None
        else None
    )
    return SplitMetrics(
        split=split,
        episodes=len(scores),
        first_episode=start,
        min_score=math.nan if empty else float(scores.min()),
        max_score=math.nan if empty else float(scores.max()),
        mean_score=math.nan if empty else float(scores.mean()),
        successes=successes,
        score_successes=int(part["score_success"].astype(int).sum()),
        success_disagreements=int((part["is_success"].astype(int) != part["score_success"].astype(int)).sum()),
        first_convergent_episode=converged,
    )


def _figures(m: SplitMetrics) -> dict[str, Any]:
    def score(x: float) -> float | None:
        return None if math.isnan(x) else x

    return {
        "episodes": m.episodes,
        "min_score": score(m.min_score),
        "max_score": score(m.max_score),
        "mean_score": score(m.mean_score),
        "successes": m.successes,
        "first_convergent_episode": m.first_convergent_episode,
    }


def summarize(df: pd.DataFrame, success_score: float = SUCCESS_SCORE) -> dict[str, Any]:
    """The figures of ``summary.json``: the "entire" split at the top, then ``final_goal``.

    ``successes`` counts mission successes (``is_success``); ``score_successes`` counts
    score >= R_s (the algorithms' test) and ``success_disagreements`` how often the two differ.
    Scores are None where a split is empty.
    """
    entire = split_metrics(df, SPLIT_ENTIRE, success_score=success_score)
    final = split_metrics(df, SPLIT_FINAL, success_score=success_score)
    return {
        **_figures(entire),
        "score_successes": entire.score_successes,
        "success_disagreements": entire.success_disagreements,
        "final_goal_first_episode": final.first_episode,
        "final_goal": _figures(final),
    }


@dataclass(frozen=True)
class Interval:
    """A mean over seeds with its percentile-bootstrap confidence interval.

    With fewer than two values the interval is degenerate (``low == high == mean`` for one
    value, NaN for none): a bootstrap of one number says nothing about the spread.
    """

    mean: float
    low: float
    high: float
    n: int
    confidence: float
    resamples: int

    @property
    def degenerate(self) -> bool:
        """True when the interval carries no information about spread (n < 2)."""
        return self.n < 2


def bootstrap_ci(
    values: np.ndarray | list[float],
    rng: np.random.Generator,
    *,
    confidence: float = 0.95,
    resamples: int = DEFAULT_RESAMPLES,
) -> Interval:
    """Percentile bootstrap interval of the mean of ``values`` (one value per seed).

    Draws ``resamples`` samples of size n with replacement from ``values`` using ``rng``, takes
    each one's mean, and returns the ``(1 - confidence) / 2`` and ``(1 + confidence) / 2``
    quantiles of those means. Values must be finite (leave out seeds where a metric is None).
    """
    x = np.asarray(values, dtype=float).ravel()
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    if resamples < 1:
        raise ValueError(f"resamples must be at least 1, got {resamples}")
    if not np.all(np.isfinite(x)):
        raise ValueError("bootstrap_ci needs finite values; leave out the seeds without one")
    n = len(x)
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0, confidence, resamples)
    mean = float(x.mean())
    if n == 1:
        return Interval(mean, mean, mean, 1, confidence, resamples)
    means = x[rng.integers(0, n, size=(resamples, n))].mean(axis=1)
    alpha = 1.0 - confidence
    low, high = np.quantile(means, [alpha / 2.0, 1.0 - alpha / 2.0])
    # Averaging identical numbers can round by an ulp; keep the interval inside the data's range.
    low, high = max(float(low), float(x.min())), min(float(high), float(x.max()))
    return Interval(mean, low, high, n, confidence, resamples)
