"""The paper's two missions as values: :data:`PAM` (precision approach) and :data:`MTCM`
(moving-target chase), with what the code selects by mission.

A config stores the mission as its name (``"pam"``, ``"mtcm"``: ``config.yaml``, ``--mission``);
code that receives the name looks its :class:`Mission` up once, with :func:`mission`, and asks
the value from there on instead of comparing strings. The classes a mission selects in higher
layers (its environment, config and criterion) are mapped from the value where they live
(:mod:`sesac.envs`), so that this module imports nothing of the package: the viewers below the
environments use it too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple


class Figures(NamedTuple):
    """The paper's figure numbers of one mission."""

    scores: int
    """score per episode of every method"""
    curriculum: int
    """SeSAC's score and curriculum"""
    trajectories: int
    """SeSAC's trajectories during training"""


@dataclass(frozen=True)
class Mission:
    """One mission of the paper: its name, how it reads, and what it selects."""

    name: str
    """the name a config and the command line store ("pam", "mtcm"); also the name of its
    schedule in :class:`~sesac.config.CurriculumConfig` and of its folder in a grid"""
    chase: bool
    """whether the target moves (MTCM): the criterion is a distance and an AA/HCA cone held for
    some steps, the scripted pilot aims behind the target and matches its speed, and a success may
    leave the episode running (``success_ends=False``, flying on); PAM's target is a fixed point
    and its success ends the approach"""
    title: str
    """the mission in words, as the report's headings write it"""
    env_id: str
    """its registered Gymnasium id"""
    table: int
    """the number of its results table in the paper"""
    figures: Figures
    """the numbers of its figures in the paper"""

    @property
    def fixed_target(self) -> bool:
        """Whether the target is a fixed point (PAM): drawn as a marker, not as a moving aircraft."""
        return not self.chase

    @property
    def can_fly_on(self) -> bool:
        """Whether an episode may go on after its success (MTCM's ``success_ends=False`` and
        ``--fly-on``); PAM's success always ends the approach."""
        return self.chase

    @property
    def schedule_field(self) -> str:
        """The attribute of :class:`~sesac.config.CurriculumConfig` that holds its schedule."""
        return self.name

    @property
    def table_stem(self) -> str:
        """The file name, without suffix, of its table in a report (``table5_pam``)."""
        return f"table{self.table}_{self.name}"

    def figure_file(self, kind: str, seed: int | None = None) -> str:
        """The file name of its figure ``kind`` (a field of :class:`Figures`) in a report, e.g.
        ``fig_scores_pam.png``, or ``fig_trajectories_mtcm_seed0.png`` with ``seed``."""
        if kind not in Figures._fields:
            raise ValueError(f"unknown figure {kind!r}; choose one of {', '.join(Figures._fields)}")
        return f"fig_{kind}_{self.name}" + ("" if seed is None else f"_seed{seed}") + ".png"

    def __str__(self) -> str:
        return self.name


PAM = Mission(
    name="pam",
    chase=False,
    title="PAM (precision approach)",
    env_id="sesac/PrecisionApproach-v0",
    table=5,
    figures=Figures(scores=8, curriculum=9, trajectories=10),
)
"""The precision approach (the paper's §4.1.1, Table 5, Figures 8-10)."""

MTCM = Mission(
    name="mtcm",
    chase=True,
    title="MTCM (moving-target chase)",
    env_id="sesac/TargetChase-v0",
    table=6,
    figures=Figures(scores=11, curriculum=12, trajectories=13),
)
"""The moving-target chase (the paper's §4.1.2, Table 6, Figures 11-13)."""

MISSIONS: dict[str, Mission] = {m.name: m for m in (PAM, MTCM)}
"""Every mission by name, in the paper's order."""


def mission(name: str | Mission) -> Mission:
    """The mission called ``name`` (a :class:`Mission` is returned as it is).

    Raises a ValueError naming the choices for an unknown name.
    """
    if isinstance(name, Mission):
        return name
    try:
        return MISSIONS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown mission {name!r}; choose one of {', '.join(MISSIONS)}") from None
