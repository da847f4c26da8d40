"""Every setting as a frozen dataclass, with the paper's values as defaults, in the sections of
the part that uses it: the learner's (:class:`AgentConfig`: ``sac``, ``ppo``, ``network``,
``curriculum``) and the environment's (:class:`EnvConfig`).

Sources: Table 3 (network, optimizer, buffers, Polyak tau), Table 4 (R_s, N_s, alpha_cool and the
curriculum), Section 3.1 (the 3:1 positive:replay mix). The paper gives no discount, temperature
learning rate, initial temperature, nor any PPO setting; those defaults are common ones
(gamma 0.99, alpha lr 1e-3 and initial alpha 1.0 as in Stable-Baselines3/cleanrl, PPO as SB3).

Each section checks its own ranges in ``__post_init__``, naming the option as the command line
spells it (``--agent.sac.tau must be in (0, 1], got 2.0``). A new option's default must be what
runs made before it did: a ``config.yaml`` without the option then reads as made with it
(:mod:`sesac.run_folder`). The methods are complete values of these sections: :mod:`sesac.presets`;
the run's own settings and the checks across sections: :mod:`sesac.train_config`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

from sesac.checks import check_hold, check_rates, finite, hold_settings, require
from sesac.envs.criteria import MtcmCriterion, PamCriterion

Algorithm = Literal["sac", "ppo"]
CoolDownMode = Literal["cumulative", "consecutive"]
CoolDownCounts = Literal["every-level", "final-goal"]
Mission = Literal["pam", "mtcm"]
EncoderInit = Literal["mean", "newest"]
UpdateSchedule = Literal["episode", "step"]
Starts = Literal["nominal", "randomized", "maneuvers"]
Wind = Literal["none", "light", "moderate"]
AngleEncoding = Literal["raw", "sincos"]
DistanceEncoding = Literal["linear", "symlog"]
PamOvershoot = Literal["aa", "passed"]
AspectAngle = Literal["3d", "2d"]
ConeReward = Literal["every", "streak"]
MISSIONS: tuple[str, ...] = get_args(Mission)
"""The missions: precision approach (Table 5) and moving-target chase (Table 6)."""
SUCCESS_SCORE = 490.0
"""R_s (Table 4): an episode with score >= R_s counts as a success for the algorithms."""


def _check(option: str, value: Any, ok: bool, allowed: str) -> None:
    require(ok, option, value, allowed)


def _positive(x: float) -> bool:
    return x > 0.0 and finite(x)


@dataclass(frozen=True)
class NetworkConfig:
    """Actor and critic networks (Table 3, Eq. 4)."""

    hidden_sizes: tuple[int, ...] = (128, 64, 32, 32)
    """Hidden layer widths of every network, SELU between them."""
    encoder_channels: int = 1
    """Eq. (4) kernels over the 15 frames; each gives 18 features (the paper: one; 0: flat window)."""
    critic_layer_norm: bool = False
    """LayerNorm before each hidden SELU of the critics (not the paper: against late divergence)."""
    encoder_init: EncoderInit = "mean"
    """How the Eq. (4) kernels start: mean, the window's mean (ours; the paper does not say), or
    newest, one-hot on the newest frame (a variant: trained actors weight it most)."""
    log_std_min: float = -20.0
    """Lower clip of the SAC actor's log standard deviation."""
    log_std_max: float = 2.0
    """Upper clip of the SAC actor's log standard deviation."""

    def __post_init__(self) -> None:
        _check("--agent.network.encoder-channels", self.encoder_channels, self.encoder_channels >= 0,
               "at least 0 (0: the flat window)")
        _check("--agent.network.encoder-init", self.encoder_init, self.encoder_init == "mean" or self.encoder_channels > 0,
               "mean with --agent.network.encoder-channels 0 (the flat window has no kernel)")


@dataclass(frozen=True)
class SACConfig:
    """Soft actor-critic, the positive buffer and the cool-down alpha (Algorithm 1)."""

    actor_lr: float = 1e-4
    """Adam learning rate of the actor (Table 3)."""
    critic_lr: float = 1e-3
    """Adam learning rate of the twin critics (Table 3)."""
    alpha_lr: float = 1e-3
    """Adam learning rate of log(alpha) (not in the paper; SB3/cleanrl practice)."""
    batch_size: int = 128
    """Transitions per gradient step (Table 3)."""
    tau: float = 1e-4
    """Polyak factor of the target critics, applied every gradient step (Table 3)."""
    init_alpha: float = 1.0
    """Initial entropy temperature (not in the paper; SB3's 'auto' starts at 1)."""
    alpha_max: float | None = None
    """Ceiling of the tuned temperature: log(alpha) is clipped to log(alpha_max) after each of its
    Adam steps. None: no ceiling (the paper, SB3); a variant against alpha and Q growing together
    before the cool-down fixes alpha (docs/DESIGN.md, "The runaway after the first success")."""
    q_target_max: float | None = None
    """Ceiling of the critics' soft Bellman target, r + gamma (1 - d)(min Q' - alpha log pi'),
    in the learner's reward units (after --agent.reward-scale). None: no ceiling (the paper, SB3); a
    variant against Q running away past any return the mission can pay (docs/DESIGN.md, "The
    runaway after the first success")."""
    target_entropy: float | None = None
    """Target entropy of the temperature tuning; None means -|A| = -4."""
    replay_capacity: int = 100_000
    """Replay buffer size in stored frames, about one per transition (Table 3)."""
    updates_per_step: int = 1
    """Gradient steps per environment step (Algorithm 1: one; more reuse each flight harder, as
    REDQ and DroQ do, at that many times the update cost)."""
    n_step: int = 1
    """Rewards summed in the critics' target before it bootstraps: sum_{k<m} gamma^k r_{t+k} +
    gamma^m (1 - d) V(s_{t+m}), m <= n_step stopping at the episode's end (sesac.agents.n_step).
    1: the 1-step target (the paper, SB3's default). The sums are taken when a batch is drawn, so
    relabeled rewards enter them; no off-policy correction."""
    actor_average: float | None = None
    """Weight of each episode's actor in an exponential average of the actor's parameters, taken
    at every episode's end once learning has started; the run's final policy
    (``policy.msgpack``, the last actor in ``policy_last.msgpack``). None: no average, the final
    policy is the last actor (the paper); a variant against a final policy that its last updates
    broke: 0.1 averages about the last 10 episodes. Acting and learning never use it."""
    mirror: float = 0.0
    """Probability that each member of a batch is replaced by its left–right mirror image
    (sesac.envs.symmetry: roll, heading, azimuth, sideways velocity, roll and yaw rates, the east
    offset, aileron and rudder change sign). 0: never (the paper); 0.5 trains on a flight and its
    mirror image alike, as if every chase had been flown turning both ways."""
    positive_capacity: int = 100_000
    """Positive buffer size in stored frames (Table 3)."""
    positive_ratio: float = 0.75
    """Share of each batch from the positive buffer once it holds a batch (3:1, Section 3.1)."""
    positive_min_size: int | None = None
    """Transitions the positive buffer must hold before it joins the batches. None: one batch
    (SPEC's reading of Section 3.1); more (a variant, not the paper) keeps the first success, one
    episode of some 250 steps, from supplying three quarters of every batch at once."""
    cool_down_threshold: int = 50
    """N_s: successful episodes (score >= R_s) after which alpha is fixed (Table 4)."""
    alpha_cool: float = 0.01
    """alpha_cool: the fixed temperature after the cool-down (Table 4)."""
    cool_down_mode: CoolDownMode = "cumulative"
    """Count every success (Algorithm 1) or only an unbroken run of them (the paper's text)."""
    cool_down_counts: CoolDownCounts = "every-level"
    """Which successes count towards N_s: those at every curriculum level (Algorithm 1, which so
    fixes alpha at the easiest levels), or only those under the final goal (a variant: alpha is
    tuned until the curriculum is done). ``n_successes`` in episodes.csv is this count."""
    critic_lr_final: float | None = None
    """Adam learning rate of the critics once N_s episodes have reached R_s under the final goal
    (None: critic_lr throughout, the paper; a variant: a fast critic while the curriculum moves,
    a slow one to hold the final goal)."""
    relabel: bool = False
    """Judge stored steps again under the criterion in force when a batch is drawn, and drop
    positive-buffer episodes that no longer reach R_s at each level-up (not in the paper: it
    keeps the success rewards and terminations of the criterion they were flown under)."""
    positive_reset_on_level_up: bool = False
    """Empty the positive buffer when the curriculum moves up a level (not in the paper: its
    episodes were judged by the easier criterion and carry success rewards the new one denies)."""
    update_schedule: UpdateSchedule = "episode"
    """Gradient steps: after each episode as many as its steps (Algorithm 1), or one per step."""
    learning_starts: int = 1000
    """Environment steps before the first gradient step (about five PAM episodes)."""
    prior_episodes: int = 0
    """Episodes the scripted pilot flies under the final goal before the first of the run, stored
    as the learner's own (its successes in the positive buffer, whose 3:1 share mixes them in, as
    RLPD mixes prior data; sesac.prior_data). Their steps count in the run's env steps and
    learning start. 0: none (the paper)."""

    def __post_init__(self) -> None:
        o = "--agent.sac."
        for name, ok, allowed in (
            ("positive-ratio", 0.0 <= self.positive_ratio <= 1.0, "in [0, 1]"),
            ("actor-lr", _positive(self.actor_lr), "a positive number"),
            ("critic-lr", _positive(self.critic_lr), "a positive number"),
            ("alpha-lr", _positive(self.alpha_lr), "a positive number"),
            ("critic-lr-final", self.critic_lr_final is None or _positive(self.critic_lr_final), "a positive number"),
            ("batch-size", self.batch_size >= 1, "at least 1"),
            ("replay-capacity", 1_000 <= self.replay_capacity <= 10_000_000, "in [1000, 10000000] slots"),
            ("updates-per-step", 1 <= self.updates_per_step <= 16, "in [1, 16]"),
            ("n-step", self.n_step >= 1, "at least 1 (1: the 1-step target)"),
            ("tau", 0.0 < self.tau <= 1.0, "in (0, 1]"),
            ("actor-average", self.actor_average is None or 0.0 < self.actor_average <= 1.0,
             "in (0, 1] (the newest actor's weight)"),
            ("mirror", 0.0 <= self.mirror <= 1.0, "in [0, 1] (a probability)"),
            ("positive-min-size", self.positive_min_size is None or self.positive_min_size >= 1, "at least 1 transition"),
            ("positive-min-size", self.positive_min_size is None or self.positive_min_size <= self.positive_capacity,
             f"at most the positive buffer's {self.positive_capacity} slots"),
            ("alpha-max", self.alpha_max is None or _positive(self.alpha_max), "a positive number"),
            ("q-target-max", self.q_target_max is None or finite(self.q_target_max), "a finite number"),
            ("cool-down-threshold", self.cool_down_threshold >= 1, "at least 1"),
            # alpha is kept as log(alpha): the cool-down value must be positive.
            ("alpha-cool", _positive(self.alpha_cool), "a positive number"),
            ("learning-starts", self.learning_starts >= 0, "at least 0"),
            ("prior-episodes", self.prior_episodes >= 0, "at least 0 (0: no prior flights)"),
        ):
            _check(o + name, getattr(self, name.replace("-", "_")), ok, allowed)


@dataclass(frozen=True)
class PPOConfig:
    """Clipped PPO with GAE, the on-policy baseline (Stable-Baselines3's defaults)."""

    learning_rate: float = 3e-4
    """Adam learning rate of the actor and the value network."""
    n_steps: int = 2048
    """Collect whole episodes until the rollout holds at least this many steps, then update."""
    n_epochs: int = 10
    """Passes over each rollout."""
    minibatch_size: int = 64
    """Transitions per gradient step."""
    clip_range: float = 0.2
    """Clip of the probability ratio."""
    gae_lambda: float = 0.95
    """GAE lambda."""
    ent_coef: float = 0.0
    """Weight of the entropy bonus."""
    vf_coef: float = 0.5
    """Weight of the value loss."""
    max_grad_norm: float = 0.5
    """Global gradient-norm clip."""
    normalize_advantages: bool = True
    """Standardize the advantages of each minibatch."""
    normalize_reward: bool = False
    """Divide each reward by a running std of the discounted return, clipped to +-10 (SB3's
    ``VecNormalize(norm_reward=True)``, the RL Zoo's PPO practice; not SB3's PPO default, so not
    the paper's row: sesac.agents.return_norm)."""

    def __post_init__(self) -> None:
        _check("--agent.ppo.n-steps", self.n_steps, self.n_steps >= 1, "at least 1")
        _check("--agent.ppo.learning-rate", self.learning_rate, _positive(self.learning_rate), "a positive number")


@dataclass(frozen=True)
class PamCurriculumConfig:
    """PAM's stepwise curriculum (Algorithm 2, Table 4): the success radius shrinks level by level."""

    initial_radius_km: float = 2.0
    """Initial goal: success radius G."""
    final_radius_km: float = PamCriterion.radius_km
    """Final goal G_final (the environment's own criterion)."""
    step_km: float = 0.1
    """Step C: the radius shrinks by this much per level."""
    n_required: int = 5
    """N: consecutive successes that complete a level."""
    window: int | None = None
    """Level-up window W: N successes among the last W episodes at a level complete it. None is
    W = N, Algorithm 2's N in a row (a larger W is a variant, not the paper)."""

    def __post_init__(self) -> None:
        _check_schedule("pam", self.n_required, self.window)


@dataclass(frozen=True)
class MtcmCurriculumConfig:
    """MTCM's stepwise curriculum (Algorithm 2, Table 4): the distance and the AA/HCA limit shrink
    level by level (together; the one with fewer steps waits at its final value)."""

    initial_distance_km: float = 3.5
    """Initial goal: distance behind the target."""
    final_distance_km: float = MtcmCriterion.distance_km
    """Final goal distance (the environment's own criterion)."""
    distance_step_km: float = 0.1
    """Distance step per level."""
    initial_angle_deg: float = 45.0
    """Initial AA/HCA limit."""
    final_angle_deg: float = MtcmCriterion.angle_deg
    """Final AA/HCA limit (the environment's own criterion)."""
    angle_step_deg: float = 3.0
    """AA/HCA step per level."""
    n_required: int = 10
    """N: consecutive successes that complete a level."""
    window: int | None = None
    """Level-up window W (as PAM's)."""
    hold_steps: int = MtcmCriterion.hold_steps
    """Steps in the cone, in a row, for success (the same at every level)."""

    def __post_init__(self) -> None:
        _check_schedule("mtcm", self.n_required, self.window)


def _check_schedule(mission: str, n: int, w: int | None) -> None:
    """N at least 1, and the level-up window W at least N."""
    option = f"--agent.curriculum.{mission}"
    _check(f"{option}.n-required", n, n >= 1, "at least 1")
    if w is not None and w < n:
        raise ValueError(
            f"{option}.window must be at least the curriculum's N ({n}), got {w}: "
            "N successes among the last W episodes need W at least N"
        )


@dataclass(frozen=True)
class CurriculumConfig:
    """The stepwise curriculum's schedule of each mission."""

    pam: PamCurriculumConfig = field(default_factory=PamCurriculumConfig)
    """The precision approach's schedule."""
    mtcm: MtcmCurriculumConfig = field(default_factory=MtcmCurriculumConfig)
    """The moving-target chase's schedule."""

    def for_mission(self, mission: str) -> PamCurriculumConfig | MtcmCurriculumConfig:
        """The schedule of ``mission`` (each checks its own N and window when made)."""
        if mission not in MISSIONS:
            raise ValueError(f"unknown mission {mission!r}; choose one of {', '.join(MISSIONS)}")
        return getattr(self, mission)


@dataclass(frozen=True)
class AgentConfig:
    """One configuration for all five methods; the method is which parts are on."""

    algorithm: Algorithm = "sac"
    """Learner: soft actor-critic or PPO."""
    positive_buffer: bool = False
    """Store successful episodes in a positive buffer and mix it into batches (SAC-P)."""
    cool_down_alpha: bool = False
    """Fix alpha to alpha_cool after N_s successes (SAC-PC)."""
    stepwise_curriculum: bool = False
    """Start at the initial goal and tighten it step by step (SeSAC); else the final goal."""
    gamma: float = 0.99
    """Discount (not in the paper)."""
    success_score: float = SUCCESS_SCORE
    """R_s: an episode with score >= R_s counts as a success for the algorithms (Table 4)."""
    reward_scale: float = 1.0
    """Multiplies every reward the learner trains on (not the paper: 1). The score, R_s, the
    curriculum and episodes.csv stay in the environment's units (sesac.agents.reward_scale)."""
    shaping_scale: float = 1.0
    """Further multiplies the per-step shaping terms (distance, line of sight) against the
    success, cone and failure rewards (not the paper: 1)."""
    network: NetworkConfig = field(default_factory=NetworkConfig)
    """Network sizes."""
    sac: SACConfig = field(default_factory=SACConfig)
    """SAC settings (ignored by PPO)."""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """PPO settings (ignored by SAC)."""
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    """Curriculum schedules (used when stepwise_curriculum is on)."""

    def __post_init__(self) -> None:
        _check("--agent.gamma", self.gamma, 0.0 <= self.gamma < 1.0, "in [0, 1)")
        _check("--agent.success-score", self.success_score, finite(self.success_score), "a finite number")
        _check("--agent.reward-scale", self.reward_scale, _positive(self.reward_scale), "a positive number")
        _check("--agent.shaping-scale", self.shaping_scale, self.shaping_scale >= 0.0 and finite(self.shaping_scale),
               "a number at least 0")


@dataclass(frozen=True)
class EnvConfig:
    """The environment of a run: simulation, start distribution, weather and the MDP readings the
    paper leaves open (docs/DESIGN.md, "MDP options"; the defaults are ours). A ``pam_`` or
    ``mtcm_`` reading applies to that mission only."""

    agent_hz: int = 5
    """Agent decisions per simulated second."""
    sim_hz: int = 120
    """JSBSim steps per simulated second."""
    aircraft: str = "f16"
    """JSBSim aircraft model."""
    starts: Starts = "nominal"
    """Where episodes start: the paper's fixed start, or drawn from the randomized ranges
    (altitude 20-30 kft, 260-340 kt, +-20 deg off the target's bearing, ...; sesac.envs.start_ranges),
    or (MTCM) the randomized ones with a target that flies S-turns, straight legs or a reversal
    and changes speed (maneuvers; sesac.envs.motions)."""
    wind: Wind = "none"
    """Weather of every episode: calm, light (up to 15 kt, light turbulence) or moderate (10-30 kt)."""
    angle_encoding: AngleEncoding = "raw"
    """The observation's angles that wrap at +-pi (roll, heading, line-of-sight azimuth): raw (the
    paper's 18 features) or sincos (each as its sine and cosine: 21 features; a variant)."""
    distance_encoding: DistanceEncoding = "linear"
    """The observation's altitude and distances (z, Dx, Dy, Dz, D): linear, km / 10 (the paper's
    scale), or symlog, sign(x) ln(1 + |x| / 0.1 km), finer near the floor and the target (a variant)."""
    max_time_s: float | None = None
    """Time limit of an episode [s]; None: the mission's (PAM 120, MTCM 180)."""
    pam_overshoot: PamOvershoot = "aa"
    """PAM's failure "AA > 90 deg": aa, the velocity points away from the target (ours), or passed,
    the aircraft has flown past the target's plane, square to the approach (a reading; PAM only)."""
    mtcm_aspect_angle: AspectAngle = "3d"
    """MTCM's AA, in the observation, the cone and the overshoot: the 3D angle (ours) or the angle
    of the horizontal projections (2d; a reading; MTCM only)."""
    mtcm_success_ends: bool = True
    """MTCM's success (5 cone steps in a row) ends the episode (ours); off, the episode goes on to
    the time limit or a failure, every cone step still paying +100 (a reading; MTCM only)."""
    mtcm_cone_reward: ConeReward = "every"
    """MTCM's cone reward: every, +100 on every cone step (the paper's), or streak, a step that
    breaks a streak short of success takes its +100s back, so only a completed streak pays (a
    variant against farming the cone; MTCM only, with a success that ends the episode)."""
    mtcm_hold_s: float | None = None
    """The chase that holds (ours, not the paper; MTCM only): success is this many seconds in a
    row in the cone and 0.3-2.4 km behind the target, a collision below 0.15 km fails, and the
    curriculum steps the hold from 1 s up to it (sesac.envs.mtcm, sesac.curriculum.hold_schedule).
    None: the paper's success, five cone steps."""
    mtcm_hold_band_km: tuple[float, float] | None = None
    """With --env.mtcm-hold-s: the range band NEAR FAR [km] a hold step needs; FAR must be the
    curriculum's final distance (--agent.curriculum.mtcm.final-distance-km). None: 0.3 2.4."""
    mtcm_hold_collision_km: float | None = None
    """With --env.mtcm-hold-s: a closest approach under this range [km] is the failure collision.
    None: 0.15."""
    mtcm_hold_target_altitude_ft: float | None = None
    """With --env.mtcm-hold-s: the target's altitude [ft] in every start and suite (not the paper). None: 500."""
    mtcm_cone_min_km: float | None = None
    """MTCM's cone step pays +100 only at a range of at least this [km]; the success is unchanged (a variant). None: 0."""
    failure_reward: float | None = None
    """The learner's reward of a failure, the score still counting the paper's -100 (not the paper). None: -100."""

    def __post_init__(self) -> None:
        check_rates(self.agent_hz, self.sim_hz, "--env.")
        _check("--env.mtcm-hold-s", self.mtcm_hold_s, self.mtcm_hold_s is None or _positive(self.mtcm_hold_s),
               "a positive number of seconds")
        if self.mtcm_hold_band_km is not None:  # a list, read back from config.yaml, becomes a tuple
            object.__setattr__(self, "mtcm_hold_band_km", tuple(float(x) for x in self.mtcm_hold_band_km))
            _check("--env.mtcm-hold-band-km", self.mtcm_hold_band_km, len(self.mtcm_hold_band_km) == 2, "NEAR FAR")
        check_hold(None, self.mtcm_hold_s, self.mtcm_hold_band_km, self.mtcm_hold_collision_km, self.agent_hz,
                   "--env.mtcm-")
        _check("--env.mtcm-hold-s", self.mtcm_hold_s, self.mtcm_hold_s is None or self.mtcm_cone_reward == "every",
               "None with --env.mtcm-cone-reward streak (the hold pays its own reward)")
        _check("--env.max-time-s", self.max_time_s, self.max_time_s is None or _positive(self.max_time_s),
               "a positive number of seconds")
        _check("--env.mtcm-cone-reward", self.mtcm_cone_reward, self.mtcm_success_ends or self.mtcm_cone_reward == "every",
               "every with --env.no-mtcm-success-ends (a streak that never ends has no success to keep)")
        x = self.mtcm_hold_target_altitude_ft
        _check("--env.mtcm-hold-target-altitude-ft", x, x is None or self.mtcm_hold_s is not None, "used with --env.mtcm-hold-s")
        _check("--env.mtcm-hold-target-altitude-ft", x, x is None or finite(x), "a finite number of feet")
        d = self.mtcm_cone_min_km
        _check("--env.mtcm-cone-min-km", d, d is None or _positive(d), "a positive number of km")
        _check("--env.mtcm-cone-min-km", d, d is None or self.mtcm_hold_s is None,
               "None with --env.mtcm-hold-s (the hold mode has no cone term: its band's near edge bounds D)")
        _check("--env.mtcm-cone-min-km", d, d is None or self.mtcm_cone_reward == "every",
               "None with --env.mtcm-cone-reward streak (a broken streak takes back +100 a step, paid or not)")
        r = self.failure_reward
        _check("--env.failure-reward", r, r is None or (r < 0.0 and finite(r)),
               "a finite negative number (a failure that pays is no failure)")

    def settings(self, mission: str) -> dict[str, object]:
        """The settings of ``mission``'s environment, as ``sesac.envs.make(mission, **settings)``
        takes them (the other mission's readings left out; ``failure_reward`` is the learner's,
        not the environment's)."""
        settings: dict[str, object] = dict(agent_hz=self.agent_hz, sim_hz=self.sim_hz, aircraft=self.aircraft,
                                           starts=self.starts, wind=self.wind, angle_encoding=self.angle_encoding,
                                           distance_encoding=self.distance_encoding)
        if mission == "pam":
            settings["overshoot"] = self.pam_overshoot
        else:
            settings.update(aspect_angle=self.mtcm_aspect_angle, success_ends=self.mtcm_success_ends,
                            cone_reward=self.mtcm_cone_reward)
            settings.update(hold_settings(self.mtcm_hold_s, self.mtcm_hold_band_km, self.mtcm_hold_collision_km))
            if self.mtcm_hold_target_altitude_ft is not None:
                settings["target_altitude_ft"] = float(self.mtcm_hold_target_altitude_ft)
            if self.mtcm_cone_min_km is not None:
                settings["cone_min_km"] = float(self.mtcm_cone_min_km)
        if self.max_time_s is not None:
            settings["max_time_s"] = self.max_time_s
        return settings



def plain(v: Any) -> Any:
    """A value as plain YAML-safe Python (tuples as lists, paths as strings, dataclasses as dicts)."""
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        v = dataclasses.asdict(v)
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, (str, int, float, bool)) or v is None:
        return v
    return str(v)


def to_dict(cfg) -> dict:
    """A dataclass as plain YAML-safe Python values (:func:`plain`)."""
    return plain(cfg)


def changed(value, changes: dict[str, Any]):
    """``value`` (a dataclass of sections) with the fields at dotted paths changed:
    ``changed(agent, {"sac.tau": 1e-3, "gamma": 0.98})``. Each changed section is made anew, so it
    checks itself."""
    nested: dict[str, dict[str, Any]] = {}
    direct: dict[str, Any] = {}
    for path, v in changes.items():
        head, _, rest = path.partition(".")
        if rest:
            nested.setdefault(head, {})[rest] = v
        else:
            direct[head] = v
    names = {f.name for f in dataclasses.fields(value)}
    unknown = sorted((set(nested) | set(direct)) - names)
    if unknown:
        raise ValueError(f"{type(value).__name__} has no setting {unknown[0]!r}")
    for head, sub in nested.items():
        direct[head] = changed(direct.get(head, getattr(value, head)), sub)
    return dataclasses.replace(value, **direct) if direct else value
