"""Reward terms, success and failure tests of the missions, as pure functions (SPEC §5)."""

from __future__ import annotations

import math

import numpy as np

from sesac.envs.criteria import MtcmCriterion, PamCriterion
from sesac.sim.geometry import wrap_angle

PAM_SUCCESS_REWARD = 500.0
MTCM_CONE_REWARD = 100.0
FAILURE_REWARD = -100.0

SHAPING_TERMS = ("distance", "los")
"""The per-step shaping terms (the paper's "timestep rewards"); the others (PAM's ``success``,
MTCM's ``cone`` or, in its hold mode, ``hold``, ``failure``) are the mission's own rewards. A learner's
:class:`~sesac.agents.reward_scale.RewardScale` may weight the two groups apart."""

LOS_WEIGHT = 0.3
LOS_SIGMA_RAD = math.radians(3.0)
OVERSHOOT_AA_RAD = math.radians(90.0)


def distance_reward(previous_distance_km: float, distance_km: float) -> float:
    """D_{t−1} − D_t in km: positive when the agent closes on the target."""
    return previous_distance_km - distance_km


def los_reward(los_pitch_rad: float, pitch_rad: float, los_heading_rad: float, heading_rad: float) -> float:
    """The paper's Eq. (6): 0.3·exp(−½((P−θ)/3°)²) + 0.3·exp(−½((H−ψ)/3°)²), differences wrapped."""
    dp = wrap_angle(los_pitch_rad - pitch_rad) / LOS_SIGMA_RAD
    dh = wrap_angle(los_heading_rad - heading_rad) / LOS_SIGMA_RAD
    return LOS_WEIGHT * math.exp(-0.5 * dp * dp) + LOS_WEIGHT * math.exp(-0.5 * dh * dh)


def failure_reason(altitude_km: float, aa_rad: float, floor_km: float, overshot: bool | None = None) -> str:
    """"ground" below the altitude floor, "overshoot" when AA > 90° (or, where ``overshot`` is
    given, when it is True: another reading of the overshoot), else ""."""
    if altitude_km < floor_km:
        return "ground"
    if (aa_rad > OVERSHOOT_AA_RAD) if overshot is None else overshot:
        return "overshoot"
    return ""


PAM_OVERSHOOTS = ("aa", "passed")
"""Readings of PAM's failure "AA > 90°" (the paper: "overtaking the target"): "aa", the agent's
velocity points away from the target (our AA of a fixed target, the default); "passed", the agent
has flown past the target (:func:`passed_target`)."""


def passed_target(along_track_km: float) -> bool:
    """PAM's "passed" overshoot: the agent lies beyond the vertical plane through the target that is
    square to the approach (the horizontal line from the start to the target), that is, its
    along-track distance to the target (target minus agent, along that line) is negative.

    It is AA > 90° with AA measured at the target, from a tail that points back along the
    approach to the line from the target to the agent."""
    return along_track_km < 0.0


def pam_success(closest_distance_km: float, criterion: PamCriterion) -> bool:
    """PAM succeeds when the closest approach of the step is inside the sphere of the radius."""
    return closest_distance_km < criterion.radius_km


def in_chase_cone(distance_km: float, aa_rad: float, hca_rad: float, criterion: MtcmCriterion) -> bool:
    """MTCM's per-step test: D < d, AA < a and HCA < a."""
    limit = math.radians(criterion.angle_deg)
    return distance_km < criterion.distance_km and aa_rad < limit and hca_rad < limit


def cone_step_reward(distance_km: float, cone_min_km: float = 0.0) -> float:
    """What a step in MTCM's cone pays: +100, or with a lower bound ``cone_min_km`` on D (an
    option, not the paper: against the pass through the target) nothing at D < cone_min_km."""
    return MTCM_CONE_REWARD if distance_km >= cone_min_km else 0.0


PAM_RELABEL_FIELDS = ("previous_distance_km", "distance_km", "closest_km", "fails")
"""What a PAM step records so that its success can be judged again under another radius
(``info["relabel"]``, in this order): the distance before and after the step, the closest
approach along it (infinite for a diverged step), and 1.0 when the step fails (ground,
overshoot as the environment's ``overshoot`` reads it, or divergence) unless it is a success."""


def pam_relabel(record, radius_km, xp=np, scale=1.0, shaping_scale=1.0, failure_reward=FAILURE_REWARD):
    """(reward, terminated) of PAM steps under the radius ``radius_km``, from their records.

    ``record[..., k]`` is field k of :data:`PAM_RELABEL_FIELDS`; ``xp`` is ``numpy`` or
    ``jax.numpy``. The same rule as the
    environment: a success (closest approach inside the sphere) earns +500 and the distance up to
    the closest approach and ends the episode; otherwise the distance reward, and −100 with the
    end of the episode if the step fails. ``scale``, ``shaping_scale`` and ``failure_reward`` (in
    place of −100) give the reward as a learner's :class:`~sesac.agents.reward_scale.RewardScale`
    sees it.
    """
    prev, dist, closest, fails = (record[..., k] for k in range(4))
    success = closest < radius_km
    fail = (fails > 0.5) & ~success
    if scale == 1.0 and shaping_scale == 1.0:
        reward = xp.where(success, prev - closest + PAM_SUCCESS_REWARD, prev - dist + xp.where(fail, failure_reward, 0.0))
    else:
        shaping = xp.where(success, prev - closest, prev - dist)
        other = xp.where(success, PAM_SUCCESS_REWARD, xp.where(fail, failure_reward, 0.0))
        reward = scale * (shaping_scale * shaping + other)
    return reward, success | fail


MTCM_RELABEL_FIELDS = ("distance_reward", "los_reward", "distance_km", "aa_rad", "hca_rad", "fails")
"""What an MTCM step records (``info["relabel"]``, in this order): its distance and line-of-sight
rewards, D, AA (as the environment's ``aspect_angle`` reads it) and HCA after the step (D
infinite for a diverged step), and 1.0 when it fails unless it is a success. The in-cone streak
is rebuilt from the last ``hold_steps`` records."""


def mtcm_relabel(history, valid, distance_km, angle_rad, xp=np, success_ends=True, scale=1.0, shaping_scale=1.0,
                 cone_reward="every", failure_reward=FAILURE_REWARD, cone_min_km=0.0):
    """(reward, terminated) of MTCM steps under the cone (``distance_km``, ``angle_rad``).

    ``history[..., j, k]``: field k of :data:`MTCM_RELABEL_FIELDS` of the step and the
    ``hold_steps − 1`` steps before it, oldest first; ``valid[..., j]`` is False where such a step
    lies before the episode's start. As the environment: +100 for a step in the cone, success
    (the episode's end) once the last ``hold_steps`` steps are all in it, −100 and the end for a
    failing step that is not a success. With ``success_ends=False`` (the environment's option) a
    success ends nothing and spares no failure: only a failing step ends the episode. ``scale``,
    ``shaping_scale`` and ``failure_reward``: as :func:`pam_relabel`'s. ``cone_reward="streak"``
    (the environment's option): a step out of the cone takes back the +100s of the streak it
    breaks, the in-cone steps just before it (fewer than ``hold_steps``, since a full streak ended
    the episode). ``cone_min_km`` (the environment's ``cone_min_km``, with ``"every"`` only): a
    cone step pays only at D >= it; it counts towards the success all the same.
    """
    inside = (history[..., 2] < distance_km) & (history[..., 3] < angle_rad) & (history[..., 4] < angle_rad) & valid
    now = history[..., -1, :]
    if success_ends:
        success = xp.all(inside, axis=-1)
        fail = (now[..., 5] > 0.5) & ~success
    else:
        fail = now[..., 5] > 0.5
    if cone_reward == "streak":
        before = inside[..., :-1][..., ::-1]  # the steps before this one, newest first
        broken = xp.sum(xp.cumprod(before.astype(history.dtype), axis=-1), axis=-1)
        cone = xp.where(inside[..., -1], MTCM_CONE_REWARD, -MTCM_CONE_REWARD * broken)
    elif cone_min_km > 0.0:
        cone = xp.where(inside[..., -1] & (now[..., 2] >= cone_min_km), MTCM_CONE_REWARD, 0.0)
    else:
        cone = xp.where(inside[..., -1], MTCM_CONE_REWARD, 0.0)
    if scale == 1.0 and shaping_scale == 1.0:
        reward = now[..., 0] + now[..., 1] + cone + xp.where(fail, failure_reward, 0.0)
    else:
        reward = scale * (shaping_scale * (now[..., 0] + now[..., 1]) + (cone + xp.where(fail, failure_reward, 0.0)))
    return reward, (success | fail) if success_ends else fail


# --- the chase that holds (MtcmConfig.hold_s; not the paper) -------------------------------------

HOLD_SCORE = 100.0 * 5
"""What a whole hold pays: each hold step earns HOLD_SCORE / hold_steps, so that a success scores
about R_s's 500 at every hold time, as the paper's five +100 cone steps do (a fixed reward per step
would put a 1 s hold at a few points and a 30 s hold far above R_s, and the algorithms' test
score >= R_s, their positive buffer and their curriculum would read nothing of the hold)."""


def in_hold_band(distance_km: float, aa_rad: float, hca_rad: float, criterion: MtcmCriterion) -> bool:
    """The hold mode's per-step test: the cone (AA, HCA < a) and the band min_distance_km <= D < d."""
    limit = math.radians(criterion.angle_deg)
    return criterion.min_distance_km <= distance_km < criterion.distance_km and aa_rad < limit and hca_rad < limit


def hold_step_reward(criterion: MtcmCriterion) -> float:
    """The reward of one hold step under ``criterion``: HOLD_SCORE / hold_steps."""
    return HOLD_SCORE / criterion.hold_steps


def hold_distance_reward(previous_distance_km: float, distance_km: float, far_km: float) -> float:
    """The closing reward of the hold mode: D_{t−1} − D_t with D clipped below at the band's far edge,
    max(D_{t−1}, far) − max(D_t, far), so closing from outside pays up to the far edge, closing inside
    the band pays nothing, and backing out costs what closing in paid (a potential, −max(D, far))."""
    return max(previous_distance_km, far_km) - max(distance_km, far_km)


HOLD_RELABEL_FIELDS = ("previous_distance_km", "distance_km", "los_reward", "aa_rad", "hca_rad", "fails", "collides")
"""What a hold-mode step records (``info["relabel"]``, in this order): D before and after the step
(both D before it for a diverged step, whose AA is then infinite: never in the cone), its
line-of-sight reward, AA and HCA after it, 1.0 when it fails (ground, overshoot, collision,
divergence) unless it is a success, and 1.0 when it collides (never a hold step, never spared).
The hold streak is rebuilt from the last hold_steps records, up to the relabeler's history."""


def hold_relabel(history, valid, far_km, angle_rad, near_km, hold_steps, xp=np, scale=1.0, shaping_scale=1.0,
                 success_ends=True, failure_reward=FAILURE_REWARD):
    """(reward, terminated) of hold-mode steps under the criterion (far_km, angle_rad, near_km,
    hold_steps).

    ``history[..., j, k]``: field k of :data:`HOLD_RELABEL_FIELDS` of the step and the H − 1 steps
    before it, oldest first (H, the relabeler's history, at least ``hold_steps``); ``valid[..., j]``
    False before the episode's start. As the environment: a hold step (in cone and band, no
    collision) earns HOLD_SCORE / hold_steps; success (the episode's end) once the last hold_steps
    steps are all hold steps; −100 and the end for a failing step that is no success; the closing
    reward clipped at far_km. ``scale``, ``shaping_scale`` and ``failure_reward``: as
    :func:`pam_relabel`'s. With
    ``success_ends=False`` (the environment's option) a success ends nothing and spares no failure.
    """
    prev, dist = history[..., 0], history[..., 1]
    inside = ((dist >= near_km) & (dist < far_km) & (history[..., 3] < angle_rad) & (history[..., 4] < angle_rad)
              & (history[..., 6] < 0.5) & valid)
    n = history.shape[-2]
    recent = xp.arange(n) >= n - hold_steps  # the last hold_steps steps
    success = xp.all(inside | ~recent, axis=-1)
    now = history[..., -1, :]
    fail = (now[..., 5] > 0.5) & ~success if success_ends else now[..., 5] > 0.5
    hold = xp.where(inside[..., -1], HOLD_SCORE / hold_steps, 0.0)
    shaping = xp.maximum(prev[..., -1], far_km) - xp.maximum(dist[..., -1], far_km) + now[..., 2]
    failure = xp.where(fail, failure_reward, 0.0)
    if scale == 1.0 and shaping_scale == 1.0:
        reward = shaping + hold + failure  # the environment's order of the terms
    else:
        reward = scale * (shaping_scale * shaping + (hold + failure))
    return reward, (success | fail) if success_ends else fail
