"""Target motion: a fixed point (PAM) or an aircraft flying a horizontal circle (MTCM)."""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class FixedTarget:
    """A target that does not move."""

    position_enu_m: Vec3

    def position(self, t_s: float) -> Vec3:
        """Position at time ``t_s`` (always the same)."""
        return self.position_enu_m

    def velocity(self, t_s: float) -> None:
        """A fixed target has no velocity (the geometry then uses the PAM definitions)."""
        return None


@dataclass(frozen=True)
class CirclingTarget:
    """A kinematic aircraft on a horizontal circle at constant speed and altitude.

    It starts at ``start_enu_m`` on course ``heading_deg`` (clockwise from north) and turns
    ``turn`` ("left" or "right") on a circle of ``radius_m`` at ``speed_mps``.
    """

    start_enu_m: Vec3
    heading_deg: float
    speed_mps: float
    radius_m: float
    turn: str = "left"

    def __post_init__(self) -> None:
        if self.turn not in ("left", "right"):
            raise ValueError(f"turn must be 'left' or 'right', got {self.turn!r}")
        if not self.radius_m > 0.0:
            raise ValueError(f"target radius must be positive, got {self.radius_m!r}")
        if not self.speed_mps >= 0.0:
            raise ValueError(f"target speed must be non-negative, got {self.speed_mps!r}")

    @property
    def _sign(self) -> float:
        # A right turn increases the course (clockwise from north); a left turn decreases it.
        return 1.0 if self.turn == "right" else -1.0

    def course_rad(self, t_s: float) -> float:
        """Course at time ``t_s``, clockwise from north."""
        return math.radians(self.heading_deg) + self._sign * self.speed_mps * t_s / self.radius_m

    def position(self, t_s: float) -> Vec3:
        """Position at time ``t_s``."""
        c0 = math.radians(self.heading_deg)
        c = self.course_rad(t_s)
        k = self._sign * self.radius_m
        # Integral of speed * (sin c, cos c) dt with dc/dt = sign * speed / radius.
        east = self.start_enu_m[0] + k * (math.cos(c0) - math.cos(c))
        north = self.start_enu_m[1] + k * (math.sin(c) - math.sin(c0))
        return (east, north, self.start_enu_m[2])

    def velocity(self, t_s: float) -> Vec3:
        """Velocity at time ``t_s`` (m/s, ENU)."""
        c = self.course_rad(t_s)
        return (self.speed_mps * math.sin(c), self.speed_mps * math.cos(c), 0.0)
