"""MTCM's target motions by name, and the distribution the ``maneuvers`` starts draw them from.

A :class:`~sesac.envs.starts.ChaseStart` names its target's motion in ``target_motion``; the
motion's path is built from the start's circle (``target_radius_km``, ``target_turn``) and its leg
fields. R is ``target_radius_km``, "turn" is ``target_turn``, "the other way" its opposite:

=========  ==========================================================================  ==============================
motion     path                                                                        reads
=========  ==========================================================================  ==============================
circle     the circle of R turning turn, forever (the paper's target)                  --
s-turns    arcs of R, turning turn and the other way by turns: the first one half of    ``target_leg_turn_deg``
           ``target_leg_turn_deg``, then the whole of it each, so the mean course
           stays the initial one
legs       a straight leg ``target_leg_s`` long (in seconds at the initial speed),       ``target_leg_s``,
           then an arc of R turning ``target_leg_turn_deg`` turn, over and over          ``target_leg_turn_deg``
reversal   ``target_leg_s`` (at the initial speed) on the circle of R turning turn,      ``target_leg_s``
           then on one turning the other way, forever
=========  ==========================================================================  ==============================

Any motion may change speed: by ``target_speed_change_kts`` from ``target_speed_change_at_s``
on, over ``target_speed_change_ramp_s`` seconds (0: a step). Legs are lengths of path, so a
speed change moves the time a leg ends, not its shape. The circle at constant speed is
:class:`~sesac.envs.target.CirclingTarget` itself, so a start with the default motion flies the
target it always did.

:class:`~sesac.envs.starts.MotionRanges` is the distribution of the ``maneuvers`` starts
(:func:`sesac.envs.start_ranges`): the randomized starts plus a motion, drawn from a generator of
its own, so that every other field is drawn exactly as the randomized starts draw it.
"""

from __future__ import annotations

import math

import numpy as np

from sesac.envs.starts import MOTIONS, ChaseStart, MotionRanges
from sesac.envs.target import CirclingTarget, Leg, ManeuveringTarget, SpeedChange, Vec3
from sesac.sim.simulation import KT_TO_MPS

__all__ = ["MOTIONS", "MOTION_ENTROPY", "MotionRanges", "motion_generator", "motion_legs", "speed_change", "target_of"]

MOTION_ENTROPY = 0x3A_7E_57
"""Root of the motion generators' seeds (:func:`motion_generator`), apart from the suites'."""


def _other(turn: str) -> str:
    return "right" if turn == "left" else "left"


def motion_legs(start: ChaseStart, horizon_m: float) -> tuple[Leg, ...]:
    """The legs of the start's motion, enough of them to cover ``horizon_m`` of path (the last
    one goes on past its length)."""
    radius_m = start.target_radius_km * 1000.0
    turn = start.target_turn
    leg_m = start.target_leg_s * start.target_speed_kts * KT_TO_MPS
    arc_m = math.radians(start.target_leg_turn_deg) * radius_m
    motion = start.target_motion
    if motion == "circle":
        return (Leg(2.0 * math.pi * radius_m, radius_m, turn),)
    if motion == "reversal":
        return (Leg(leg_m, radius_m, turn), Leg(2.0 * math.pi * radius_m, radius_m, _other(turn)))
    if motion == "s-turns":
        legs, total = [Leg(arc_m / 2.0, radius_m, turn)], arc_m / 2.0
        while total < horizon_m:
            turn = _other(turn)
            legs.append(Leg(arc_m, radius_m, turn))
            total += arc_m
        return tuple(legs)
    if motion == "legs":
        legs, total = [], 0.0
        while total < horizon_m:
            legs += [Leg(leg_m), Leg(arc_m, radius_m, turn)]
            total += leg_m + arc_m
        return tuple(legs)
    raise ValueError(f"unknown target motion {motion!r}; choose one of {', '.join(MOTIONS)}")


def speed_change(start: ChaseStart) -> SpeedChange | None:
    """The start's change of speed, or None when it changes nothing."""
    if start.target_speed_change_kts == 0.0:
        return None
    return SpeedChange(start.target_speed_change_kts * KT_TO_MPS, start.target_speed_change_at_s,
                       start.target_speed_change_ramp_s)


def target_of(start: ChaseStart, start_enu_m: Vec3, heading_deg: float, horizon_s: float) -> CirclingTarget | ManeuveringTarget:
    """The target a start describes, beginning at ``start_enu_m`` on course ``heading_deg``; its
    path is laid out for ``horizon_s`` seconds (the episode's time limit) and goes on after."""
    speed_mps = start.target_speed_kts * KT_TO_MPS
    change = speed_change(start)
    if start.target_motion == "circle" and change is None:
        return CirclingTarget(start_enu_m=start_enu_m, heading_deg=heading_deg, speed_mps=speed_mps,
                              radius_m=start.target_radius_km * 1000.0, turn=start.target_turn)
    fastest_mps = max(speed_mps, speed_mps + (change.delta_mps if change else 0.0))
    legs = motion_legs(start, fastest_mps * horizon_s)
    return ManeuveringTarget(start_enu_m, heading_deg, speed_mps, legs, change)


def motion_generator(seed: int | None) -> np.random.Generator:
    """The generator a reset with ``seed`` draws its start's motion from: apart from the env's
    own, so that the rest of the start is drawn as without a motion (fresh entropy for None)."""
    if seed is None:
        return np.random.default_rng()
    return np.random.default_rng(np.random.SeedSequence([MOTION_ENTROPY, int(seed)]))
