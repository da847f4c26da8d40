"""The moving-target chasing mission (MTCM): get and stay behind an aircraft circling at 500 ft."""

from __future__ import annotations

import math

from sesac.envs.base import FlightEnv
from sesac.envs.config import MtcmConfig
from sesac.missions import MTCM
from sesac.envs.rewards import MTCM_CONE_REWARD, distance_reward, in_chase_cone, los_reward
from sesac.envs.target import CirclingTarget
from sesac.sim.geometry import RelativeGeometry
from sesac.envs.starts import ChaseStart
from sesac.sim.simulation import FT_TO_M, KT_TO_MPS, AircraftState


class TargetChaseEnv(FlightEnv):
    """Chase a target aircraft flying a horizontal circle until the agent holds the cone behind it.

    ## Target
    A kinematic aircraft at 500 ft MSL, starting 5.0 km ahead of the agent (horizontal) on the
    agent's heading, flying a 3 km circle at 250 kt, turning left (all settings of
    :class:`sesac.envs.config.MtcmConfig`).

    ## Observation
    As PAM (15 × 18 frames, or 15 × 21 with ``angle_encoding="sincos"``); AA is the angle between
    the target's tail direction and the line from the target to the agent (0 straight behind),
    HCA the angle between the agent's heading and the target's course. AA is a 3D angle;
    ``aspect_angle="2d"`` (a reading, not the default) takes it between the horizontal
    projections, in the observation, the cone and the overshoot.

    ## Action
    As PAM.

    ## Rewards (``info["reward/<term>"]``)
    - ``distance``: D_{t−1} − D_t in km, every step.
    - ``los``: 0.3·exp(−½((P−θ)/3°)²) + 0.3·exp(−½((H−ψ)/3°)²), every step.
    - ``cone``: +100 on every step with D < d, AA < a and HCA < a (the criterion's d and a).
    - ``failure``: −100 below 0.1 km altitude, when AA > 90° (the agent has overtaken the target),
      or when the simulation diverges.

    ``info["relabel"]`` holds what judging the step under another cone needs
    (:data:`sesac.envs.rewards.MTCM_RELABEL_FIELDS`; :func:`sesac.envs.rewards.mtcm_relabel`).

    ## Episode end
    Terminated on success (``hold_steps`` = 5 cone steps in a row) or failure; truncated at
    ``max_time_s`` (180 s: 900 steps at 5 Hz; a setting). With ``success_ends=False`` (a reading
    of the paper's scores above 500, not the default) the success does not end the episode: it
    goes on, every cone step earning +100, to the time limit or a failure, and
    ``info["is_success"]`` says whether the success came at some step (``info["failure"]`` is then
    the failure that ended it, or "" at the time limit).

    ## Version history
    - v0: first version.
    """

    reward_terms = ("distance", "los", "cone", "failure")
    mission = MTCM.name

    config_class = MtcmConfig

    def __init__(self, config: MtcmConfig | None = None, simulation=None, render_mode: str | None = None, **settings) -> None:
        self._hold = 0
        super().__init__(config, simulation, render_mode, **settings)
        self._success_ends = self.config.success_ends
        self._horizontal_aa = self.config.aspect_angle == "2d"
        self._streak_cone = self.config.cone_reward == "streak"

    def _make_target(self, start: ChaseStart) -> CirclingTarget:
        bearing_deg = self.config.initial.heading_deg
        bearing = math.radians(bearing_deg)
        d = start.target_distance_km * 1000.0
        return CirclingTarget(
            start_enu_m=(d * math.sin(bearing), d * math.cos(bearing), start.target_altitude_ft * FT_TO_M),
            heading_deg=bearing_deg + start.heading_offset_deg + start.target_course_offset_deg,
            speed_mps=start.target_speed_kts * KT_TO_MPS,
            radius_m=start.target_radius_km * 1000.0,
            turn=start.target_turn,
        )

    def _relabel_record(self, previous: RelativeGeometry, geometry: RelativeGeometry, terms: dict[str, float],
                        fails: bool, diverged: bool):
        """The step's :data:`~sesac.envs.rewards.MTCM_RELABEL_FIELDS` (a diverged step is never in the cone)."""
        distance = math.inf if diverged else geometry.distance_km
        return (terms["distance"], terms["los"], distance, geometry.aa_rad, geometry.hca_rad, float(fails))

    def _mission_reset(self) -> None:
        self._hold = 0

    def _mission_step(
        self, previous: RelativeGeometry, geometry: RelativeGeometry, previous_pos: tuple, state: AircraftState
    ) -> tuple[dict[str, float], bool, str]:
        inside = in_chase_cone(geometry.distance_km, geometry.aa_rad, geometry.hca_rad, self._criterion)
        broken = self._hold
        self._hold = self._hold + 1 if inside else 0
        if inside:
            cone = MTCM_CONE_REWARD
        else:  # "streak": a broken streak gives its cone rewards back
            cone = -MTCM_CONE_REWARD * broken if self._streak_cone else 0.0
        terms = {
            "distance": distance_reward(previous.distance_km, geometry.distance_km),
            "los": los_reward(geometry.los_pitch_rad, state.pitch_rad, geometry.los_heading_rad, state.heading_rad),
            "cone": cone,
            "failure": 0.0,
        }
        return terms, self._hold >= self._criterion.hold_steps, ""

    @property
    def hold_count(self) -> int:
        """Consecutive steps in the cone so far."""
        return self._hold
