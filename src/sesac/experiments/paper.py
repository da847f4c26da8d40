"""The paper's own results (Hwang et al. 2023, Tables 5 and 6), printed beside ours.

One run of 3000 episodes per method. The paper reports no first convergent episode for PAM
(Table 5 has no such column): :attr:`PaperRow.first_convergent_reported` is False there, which
the report prints as "n/r" and keeps apart from "–" (reported: never converged).
"""

from __future__ import annotations

from dataclasses import dataclass

from sesac.missions import MTCM, PAM, Mission
from sesac.missions import mission as _mission

PAPER_EPISODES = 3000
"""Episodes per run in the paper."""


@dataclass(frozen=True)
class PaperRow:
    """One row of Table 5 or 6.

    Episode numbers are the paper's, 1-based. ``split`` is "entire" for every method and also
    "final goal" for SeSAC.
    """

    method: str
    split: str
    min_score: float
    max_score: float
    mean_score: float
    successes: int
    first_convergent_episode: int | None = None
    first_convergent_reported: bool = False
    final_goal_episode: int | None = None


# Table 5 (PAM). Section 4.2.1: SeSAC's final goal (0.1 km) first in force at episode 842.
PAM_ROWS: tuple[PaperRow, ...] = (
    PaperRow("ppo", "entire", -555.33, -47.91, -68.96, 0),
    PaperRow("sac", "entire", -133.42, 509.82, -9.73, 9),
    PaperRow("sac-p", "entire", -124.53, 510.20, -64.85, 17),
    PaperRow("sac-pc", "entire", -134.33, 511.00, -64.03, 62),
    PaperRow("sesac", "entire", -157.05, 509.85, 274.33, 1781, final_goal_episode=842),
    PaperRow("sesac", "final goal", -157.05, 509.85, 338.31, 1640, final_goal_episode=842),
)

# Table 6 (MTCM). Section 4.2.2: SeSAC reached its final goal (2.4 km, 12 deg) after 627 episodes.
MTCM_ROWS: tuple[PaperRow, ...] = (
    PaperRow("ppo", "entire", -2303.86, 72.70, -359.96, 2, None, True),
    PaperRow("sac", "entire", -665.86, 984.03, -296.78, 22, None, True),
    PaperRow("sac-p", "entire", -728.24, 1829.24, 95.21, 1387, 1602, True),
    PaperRow("sac-pc", "entire", -638.35, 1120.11, 28.62, 1246, 1951, True),
    PaperRow("sesac", "entire", -650.34, 928.17, 404.90, 2584, 660, True, final_goal_episode=627),
    PaperRow("sesac", "final goal", -391.14, 927.32, 505.99, 2308, 660, True, final_goal_episode=627),
)

PAPER_TABLES: dict[Mission, tuple[PaperRow, ...]] = {PAM: PAM_ROWS, MTCM: MTCM_ROWS}
"""Each mission's table in the paper (its number: :attr:`Mission.table <sesac.missions.Mission.table>`)."""


def paper_row(mission: str | Mission, method: str, split: str = "entire") -> PaperRow | None:
    """The paper's row for ``method`` (and ``split``) in ``mission``'s table, or None."""
    for row in PAPER_TABLES[_mission(mission)]:
        if row.method == method and row.split == split:
            return row
    return None
