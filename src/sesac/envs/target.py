"""Target motion: a fixed point (PAM), an aircraft flying a horizontal circle (MTCM), or one
flying a path of straight and constant-radius legs with a change of speed (MTCM's maneuvers,
:mod:`sesac.envs.motions`).

Every position is a closed-form function of time, not a sum of steps: a target flies the same
track whatever the agent's rate, and a long episode gathers no integration drift.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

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


@dataclass(frozen=True)
class Leg:
    """One leg of a :class:`ManeuveringTarget`'s path: straight (``radius_m`` None) or an arc of
    ``radius_m`` turning ``turn``, ``length_m`` long along the path (the last leg goes on past it)."""

    length_m: float
    radius_m: float | None = None
    turn: str = "left"

    def __post_init__(self) -> None:
        if not self.length_m > 0.0:
            raise ValueError(f"a leg's length must be positive, got {self.length_m!r}")
        if self.radius_m is not None and not (self.radius_m > 0.0 and math.isfinite(self.radius_m)):
            raise ValueError(f"a leg's radius must be positive and finite, got {self.radius_m!r}")
        if self.turn not in ("left", "right"):
            raise ValueError(f"turn must be 'left' or 'right', got {self.turn!r}")

    @property
    def sign(self) -> float:
        """+1 for a right turn (the course grows, clockwise from north), -1 for a left one."""
        return 1.0 if self.turn == "right" else -1.0

    def course_rad(self, c0: float, s_m: float) -> float:
        """The course ``s_m`` into the leg, which begins on course ``c0``."""
        if self.radius_m is None:
            return c0
        return c0 + self.sign * s_m / self.radius_m

    def point(self, p0: tuple[float, float], c0: float, s_m: float) -> tuple[float, float]:
        """The (east, north) point ``s_m`` into the leg, which begins at ``p0`` on course ``c0``."""
        if self.radius_m is None:
            return (p0[0] + s_m * math.sin(c0), p0[1] + s_m * math.cos(c0))
        c = self.course_rad(c0, s_m)
        k = self.sign * self.radius_m
        # As CirclingTarget.position, term for term (the circle motion is the circle, bit for bit).
        return (p0[0] + k * (math.cos(c0) - math.cos(c)), p0[1] + k * (math.sin(c) - math.sin(c0)))


@dataclass(frozen=True)
class SpeedChange:
    """The target's speed changes by ``delta_mps``, from ``at_s`` on, linearly over ``ramp_s``
    seconds (0: a step)."""

    delta_mps: float
    at_s: float
    ramp_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("delta_mps", "at_s", "ramp_s"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"speed change {name} must be finite, got {getattr(self, name)!r}")
        if not (self.at_s >= 0.0 and self.ramp_s >= 0.0):
            raise ValueError(f"a speed change needs at_s >= 0 and ramp_s >= 0, got {self.at_s!r} and {self.ramp_s!r}")


@dataclass(frozen=True)
class ManeuveringTarget:
    """A kinematic aircraft at constant altitude flying ``legs`` one after another, with at most
    one change of speed.

    It starts at ``start_enu_m`` on course ``heading_deg`` (clockwise from north) at ``speed_mps``.
    The path is geometric (legs have lengths, not durations), and the speed a function of time:
    the distance flown by time t is closed form (piecewise quadratic), and so is the point on the
    path at that distance. The last leg goes on forever. One arc leg at constant speed is
    :class:`CirclingTarget`, to the bit.
    """

    start_enu_m: Vec3
    heading_deg: float
    speed_mps: float
    legs: tuple[Leg, ...]
    speed_change: SpeedChange | None = None
    _leg_starts: tuple[tuple[float, tuple[float, float], float], ...] = field(init=False, repr=False, compare=False)
    _starts_m: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.legs:
            raise ValueError("a maneuvering target needs at least one leg")
        if not self.speed_mps >= 0.0:
            raise ValueError(f"target speed must be non-negative, got {self.speed_mps!r}")
        if not self.final_speed_mps >= 0.0:
            raise ValueError(f"the speed change takes the target's speed below 0: {self.final_speed_mps!r} m/s")
        # Where each leg begins: (distance along the path, (east, north), course), from the leg before's end.
        s_m, point, course = 0.0, (self.start_enu_m[0], self.start_enu_m[1]), math.radians(self.heading_deg)
        starts = []
        for leg in self.legs:
            starts.append((s_m, point, course))
            point, course = leg.point(point, course, leg.length_m), leg.course_rad(course, leg.length_m)
            s_m += leg.length_m
        object.__setattr__(self, "_leg_starts", tuple(starts))
        object.__setattr__(self, "_starts_m", tuple(s for s, _, _ in starts))

    @property
    def final_speed_mps(self) -> float:
        """The speed after the change (the initial speed without one)."""
        return self.speed_mps + (self.speed_change.delta_mps if self.speed_change else 0.0)

    @property
    def leg_starts_m(self) -> tuple[float, ...]:
        """The distance along the path at which each leg begins (0 for the first)."""
        return self._starts_m

    def speed(self, t_s: float) -> float:
        """Speed at time ``t_s`` [m/s]."""
        change = self.speed_change
        if change is None or t_s < change.at_s:
            return self.speed_mps
        if t_s >= change.at_s + change.ramp_s:
            return self.final_speed_mps
        return self.speed_mps + change.delta_mps * (t_s - change.at_s) / change.ramp_s

    def distance_m(self, t_s: float) -> float:
        """Distance flown along the path by time ``t_s``: the integral of :meth:`speed`."""
        change = self.speed_change
        s = self.speed_mps * t_s
        if change is None or t_s <= change.at_s:
            return s
        tau = t_s - change.at_s
        if tau < change.ramp_s:
            return s + change.delta_mps * tau * tau / (2.0 * change.ramp_s)
        return s + change.delta_mps * (tau - change.ramp_s / 2.0)

    def time_at(self, distance_m: float) -> float:
        """When the target has flown ``distance_m`` along the path (inf if it never does)."""
        if distance_m <= 0.0:
            return 0.0
        v0, change = self.speed_mps, self.speed_change
        before = math.inf if change is None else v0 * change.at_s
        if distance_m <= before or change is None:
            return distance_m / v0 if v0 > 0.0 else math.inf
        rest = distance_m - before
        ramped = v0 * change.ramp_s + change.delta_mps * change.ramp_s / 2.0
        if rest < ramped:
            # v0 tau + a tau^2 / 2 = rest, a = delta / ramp, in the form that does not cancel.
            a = change.delta_mps / change.ramp_s
            return change.at_s + 2.0 * rest / (v0 + math.sqrt(v0 * v0 + 2.0 * a * rest))
        v1 = self.final_speed_mps
        return change.at_s + change.ramp_s + (rest - ramped) / v1 if v1 > 0.0 else math.inf

    def _on_path(self, t_s: float) -> tuple[Leg, tuple[float, float], float, float]:
        s_m = self.distance_m(t_s)
        i = max(0, bisect.bisect_right(self._starts_m, s_m) - 1)
        s0, p0, c0 = self._leg_starts[i]
        return self.legs[i], p0, c0, s_m - s0

    def course_rad(self, t_s: float) -> float:
        """Course at time ``t_s``, clockwise from north."""
        leg, _, c0, s = self._on_path(t_s)
        return leg.course_rad(c0, s)

    def position(self, t_s: float) -> Vec3:
        """Position at time ``t_s``."""
        leg, p0, c0, s = self._on_path(t_s)
        east, north = leg.point(p0, c0, s)
        return (east, north, self.start_enu_m[2])

    def velocity(self, t_s: float) -> Vec3:
        """Velocity at time ``t_s`` (m/s, ENU)."""
        c, v = self.course_rad(t_s), self.speed(t_s)
        return (v * math.sin(c), v * math.cos(c), 0.0)
