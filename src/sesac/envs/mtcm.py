"""The moving-target chasing mission (MTCM): get and stay behind an aircraft circling at 500 ft."""

from __future__ import annotations

import math

from sesac.envs.base import FlightEnv
from sesac.envs.config import MtcmConfig
from sesac.missions import MTCM
from sesac.envs.criteria import MtcmCriterion
from sesac.envs.rewards import (FAILURE_REWARD, MTCM_CONE_REWARD, cone_step_reward, distance_reward, failure_reason,
                                hold_distance_reward, hold_step_reward, in_chase_cone, in_hold_band, los_reward)
from sesac.envs.motions import target_of
from sesac.envs.target import CirclingTarget, ManeuveringTarget
from sesac.sim.geometry import RelativeGeometry, segment_closest_distance
from sesac.envs.starts import ChaseStart
from sesac.sim.simulation import FT_TO_M, AircraftState


class TargetChaseEnv(FlightEnv):
    """Chase a target aircraft flying a horizontal circle until the agent holds the cone behind it.

    ## Target
    A kinematic aircraft at 500 ft MSL, starting 5.0 km ahead of the agent (horizontal) on the
    agent's heading, flying a 3 km circle at 250 kt, turning left (all settings of
    :class:`sesac.envs.config.MtcmConfig`). A start's ``target_motion`` may fly it along
    S-turns, straight legs or a reversal instead, with a change of speed
    (:mod:`sesac.envs.motions`; ``starts="maneuvers"`` draws them).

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
    - ``cone``: +100 on every step with D < d, AA < a and HCA < a (the criterion's d and a);
      with ``cone_min_km`` (a variant, not the paper) only at D >= cone_min_km, the success
      still counting every cone step.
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

    ## Info (every step, both modes)
    ``range_km`` (D), ``closest_km`` (the closest approach of the episode so far, along each step:
    the segment between the relative positions at its ends), ``hold_s`` (seconds in a row that
    count: in the cone, in the hold mode in cone and band), ``paper_reward`` (the paper's reward
    of the step: distance, los, +100 in the criterion's cone D < d, AA, HCA < a, −100 for a
    ground, overshoot or divergence failure unless it is the paper's success; in the paper's
    mode with its defaults it is the reward itself) and ``paper_success`` (the paper's success,
    5 steps in that cone in a row, has come in this episode).

    ## The chase that holds (``hold_s``; not the paper)
    The paper's success, five steps in a cone with no near edge and no collision, is won just as
    well by flying through the target. With ``hold_s=T`` (seconds, a whole number of steps):

    - a *hold step* is one in the cone (AA, HCA < a) and in the range band
      ``min_distance_km <= D < distance_km`` of the criterion, and no collision; the criterion in
      force at the start is ``config.hold_criterion``: ``hold_band_km`` (0.3, 2.4) km, a = 12°,
      ``hold_steps`` = T · agent_hz (a curriculum tightens all of them: ``sesac.curriculum.hold_schedule``);
    - success: ``hold_steps`` hold steps in a row (150 at T = 30 s and 5 Hz);
    - failure ``collision``: the closest approach along the step below ``hold_collision_km``
      (0.15 km), −100, the end of the episode, never spared by a success (a ground failure at the
      same step is named "ground"); the paper's mode has no collision, as the paper has none;
    - rewards: ``distance``, max(D_{t−1}, d) − max(D_t, d) (closing pays only outside the
      band's far edge d); ``los`` as above; ``hold``, +500 / hold_steps a hold step (a whole hold
      pays 500, the paper's five cone steps, whatever T: :data:`sesac.envs.rewards.HOLD_SCORE`);
      ``failure``, −100. No ``cone`` term.
    - ``info["relabel"]``: :data:`sesac.envs.rewards.HOLD_RELABEL_FIELDS`
      (:func:`sesac.envs.rewards.hold_relabel`, :func:`sesac.agents.relabel.for_hold`).

    It needs ``cone_reward="every"`` (it has no cone term), and takes its criterion from ``hold_s``
    and ``hold_band_km`` (``criterion=`` stays the default). ``success_ends=False`` flies on after
    the hold, as in the paper's mode (``sesac.suites.FlyOn``; the relabeler follows it), every
    hold step still paying. Turn it on with
    ``sesac.envs.make("mtcm", hold_s=30.0)`` or ``gymnasium.make("sesac/TargetChase-v0", hold_s=30.0)``.

    ## Version history
    - v0: first version; the hold mode, the info entries above and ``cone_min_km`` added as
      options (the paper's mode flies bit for bit as before).
    """

    reward_terms = ("distance", "los", "cone", "failure")
    hold_reward_terms = ("distance", "los", "hold", "failure")
    """The reward terms of the hold mode."""
    mission = MTCM.name

    config_class = MtcmConfig

    def __init__(self, config: MtcmConfig | None = None, simulation=None, render_mode: str | None = None, **settings) -> None:
        self._hold = 0
        self._paper_hold = 0
        self._paper_succeeded = False
        self._paper_reward = 0.0
        self._closest_km = math.inf
        self._collided = False
        super().__init__(config, simulation, render_mode, **settings)
        self._success_ends = self.config.success_ends
        self._horizontal_aa = self.config.aspect_angle == "2d"
        self._streak_cone = self.config.cone_reward == "streak"
        self._cone_min_km = self.config.cone_min_km
        self._hold_mode = self.config.hold_s is not None
        if self._hold_mode:
            self.reward_terms = self.hold_reward_terms
            self._criterion = self.config.hold_criterion

    def set_criterion(self, criterion: MtcmCriterion) -> None:
        """Replace the success criterion; it applies from the next step on (a near edge
        ``min_distance_km`` > 0 needs the hold mode)."""
        if not self._hold_mode and getattr(criterion, "min_distance_km", 0.0) != 0.0:
            raise ValueError(f"a criterion with a range band (min_distance_km={criterion.min_distance_km!r}) "
                             "needs the hold mode (hold_s); the paper's cone has no near edge")
        super().set_criterion(criterion)

    def _make_target(self, start: ChaseStart) -> CirclingTarget | ManeuveringTarget:
        bearing_deg = self.config.initial.heading_deg
        bearing = math.radians(bearing_deg)
        d = start.target_distance_km * 1000.0
        return target_of(
            start,
            start_enu_m=(d * math.sin(bearing), d * math.cos(bearing), start.target_altitude_ft * FT_TO_M),
            heading_deg=bearing_deg + start.heading_offset_deg + start.target_course_offset_deg,
            horizon_s=self.config.max_time_s,
        )

    def _relabel_record(self, previous: RelativeGeometry, geometry: RelativeGeometry, terms: dict[str, float],
                        fails: bool, diverged: bool):
        """The step's :data:`~sesac.envs.rewards.MTCM_RELABEL_FIELDS` (a diverged step is never in the cone),
        in the hold mode its :data:`~sesac.envs.rewards.HOLD_RELABEL_FIELDS`."""
        if self._hold_mode:
            aa = math.inf if diverged else geometry.aa_rad
            collides = 0.0 if diverged else float(self._collided)
            return (previous.distance_km, geometry.distance_km, terms["los"], aa, geometry.hca_rad, float(fails), collides)
        distance = math.inf if diverged else geometry.distance_km
        return (terms["distance"], terms["los"], distance, geometry.aa_rad, geometry.hca_rad, float(fails))

    def _mission_reset(self) -> None:
        self._hold = 0
        self._paper_hold = 0
        self._paper_succeeded = False
        self._closest_km = math.inf
        self._collided = False

    def _mission_step(
        self, previous: RelativeGeometry, geometry: RelativeGeometry, previous_pos: tuple, state: AircraftState
    ) -> tuple[dict[str, float], bool, str]:
        closest_km = segment_closest_distance((previous.dx_km, previous.dy_km, previous.dz_km),
                                              (geometry.dx_km, geometry.dy_km, geometry.dz_km), (0.0, 0.0, 0.0))
        self._closest_km = min(self._closest_km, closest_km)
        in_cone = in_chase_cone(geometry.distance_km, geometry.aa_rad, geometry.hca_rad, self._criterion)
        distance = distance_reward(previous.distance_km, geometry.distance_km)
        los = los_reward(geometry.los_pitch_rad, state.pitch_rad, geometry.los_heading_rad, state.heading_rad)
        self._paper_step(in_cone, distance, los, state, geometry)
        if self._hold_mode:
            return self._hold_step(previous, geometry, state, closest_km, los)
        inside = in_cone
        broken = self._hold
        self._hold = self._hold + 1 if inside else 0
        if inside:
            cone = cone_step_reward(geometry.distance_km, self._cone_min_km)
        else:  # "streak": a broken streak gives its cone rewards back
            cone = -MTCM_CONE_REWARD * broken if self._streak_cone else 0.0
        terms = {
            "distance": distance,
            "los": los,
            "cone": cone,
            "failure": 0.0,
        }
        return terms, self._hold >= self._criterion.hold_steps, ""

    def _hold_step(self, previous: RelativeGeometry, geometry: RelativeGeometry, state: AircraftState,
                   closest_km: float, los: float) -> tuple[dict[str, float], bool, str]:
        """The hold mode's rules (the class docstring, "The chase that holds")."""
        criterion = self._criterion
        self._collided = closest_km < self.config.hold_collision_km
        inside = not self._collided and in_hold_band(geometry.distance_km, geometry.aa_rad, geometry.hca_rad, criterion)
        self._hold = self._hold + 1 if inside else 0
        failure = ""
        if self._collided:
            failure = failure_reason(state.position_enu_m[2] / 1000.0, 0.0, self.config.altitude_floor_km) or "collision"
        terms = {
            "distance": hold_distance_reward(previous.distance_km, geometry.distance_km, criterion.distance_km),
            "los": los,
            "hold": hold_step_reward(criterion) if inside else 0.0,
            "failure": FAILURE_REWARD if failure else 0.0,
        }
        return terms, self._hold >= criterion.hold_steps, failure

    def _paper_step(self, in_cone: bool, distance: float, los: float, state: AircraftState,
                    geometry: RelativeGeometry) -> None:
        """The paper's reward of the step and its success, kept beside the hold mode's (and, with
        the paper's defaults, equal to the environment's own)."""
        n = MtcmCriterion.hold_steps if self._hold_mode else self._criterion.hold_steps
        self._paper_hold = self._paper_hold + 1 if in_cone else 0
        success = self._paper_hold >= n
        self._paper_succeeded = self._paper_succeeded or success
        fails = bool(self._failure_reason(state, geometry)) and not success
        self._paper_reward = sum((distance, los, MTCM_CONE_REWARD if in_cone else 0.0, FAILURE_REWARD if fails else 0.0))

    def _step_info(self, info: dict, diverged: bool) -> None:
        info["paper_reward"] = FAILURE_REWARD if diverged else self._paper_reward
        info["paper_success"] = self._paper_succeeded

    def _info(self, state: AircraftState, geometry: RelativeGeometry) -> dict:
        info = super()._info(state, geometry)
        info["range_km"] = geometry.distance_km
        info["closest_km"] = min(self._closest_km, geometry.distance_km)
        info["hold_s"] = self._hold / self.config.agent_hz
        return info

    @property
    def hold_count(self) -> int:
        """Consecutive steps in the cone so far (in the hold mode: hold steps)."""
        return self._hold
