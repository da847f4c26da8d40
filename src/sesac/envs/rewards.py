"""Reward terms, success and failure tests of the missions, as pure functions (SPEC §5)."""

from __future__ import annotations

import math

from sesac.envs.criteria import MtcmCriterion, PamCriterion
from sesac.sim.geometry import wrap_angle

PAM_SUCCESS_REWARD = 500.0
MTCM_CONE_REWARD = 100.0
FAILURE_REWARD = -100.0
SUCCESS_THRESHOLD = 490.0
"""R_s: the score at and above which the algorithms count an episode as a success (both missions)."""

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


def failure_reason(altitude_km: float, aa_rad: float, floor_km: float) -> str:
    """"ground" below the altitude floor, "overshoot" when AA > 90°, else ""."""
    if altitude_km < floor_km:
        return "ground"
    if aa_rad > OVERSHOOT_AA_RAD:
        return "overshoot"
    return ""


def pam_success(closest_distance_km: float, criterion: PamCriterion) -> bool:
    """PAM succeeds when the closest approach of the step is inside the sphere of the radius."""
    return closest_distance_km < criterion.radius_km


def in_chase_cone(distance_km: float, aa_rad: float, hca_rad: float, criterion: MtcmCriterion) -> bool:
    """MTCM's per-step test: D < d, AA < a and HCA < a."""
    limit = math.radians(criterion.angle_deg)
    return distance_km < criterion.distance_km and aa_rad < limit and hca_rad < limit
