"""Success criteria of the two missions: the values a curriculum tightens between episodes.

A criterion is a small frozen dataclass. An environment holds one (``env.unwrapped.criterion``)
and accepts a new one at any time (``env.unwrapped.set_criterion(c)``); it takes effect from the
next step, so a curriculum sets it between episodes.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PamCriterion:
    """Precision approach: success when the 3D distance to the target is below ``radius_km``."""

    radius_km: float = 0.1

    def __post_init__(self) -> None:
        if not self.radius_km > 0.0:
            raise ValueError(f"radius_km must be positive, got {self.radius_km!r}")


@dataclass(frozen=True)
class MtcmCriterion:
    """Target chase: a step counts when D < ``distance_km`` and AA, HCA < ``angle_deg``.

    The mission succeeds after ``hold_steps`` such steps in a row. ``min_distance_km`` is the
    near edge of the hold mode's range band (``MtcmConfig.hold_s``): there a step counts only
    with ``min_distance_km`` <= D < ``distance_km`` as well. The paper's cone has no near edge
    (0.0, the default), and the paper's mode accepts no other value.
    """

    distance_km: float = 2.4
    angle_deg: float = 12.0
    hold_steps: int = 5
    min_distance_km: float = 0.0

    def __post_init__(self) -> None:
        if not self.distance_km > 0.0:
            raise ValueError(f"distance_km must be positive, got {self.distance_km!r}")
        if not 0.0 < self.angle_deg <= 180.0:
            raise ValueError(f"angle_deg must be in (0, 180], got {self.angle_deg!r}")
        if self.hold_steps < 1:
            raise ValueError(f"hold_steps must be at least 1, got {self.hold_steps!r}")
        if not 0.0 <= self.min_distance_km < self.distance_km:
            raise ValueError(f"min_distance_km must be in [0, distance_km={self.distance_km!r}), got {self.min_distance_km!r}")


Criterion = PamCriterion | MtcmCriterion
