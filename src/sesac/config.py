"""Every learner setting as a frozen dataclass, with the paper's values as defaults.

Sources: Table 3 (network, optimizer, buffers, Polyak tau), Table 4 (R_s, N_s, alpha_cool and the
curriculum), Section 3.1 (the 3:1 positive:replay mix). The paper gives no discount, temperature
learning rate, initial temperature, nor any PPO setting; those defaults are common ones
(gamma 0.99, alpha lr 1e-3 and initial alpha 1.0 as in Stable-Baselines3/cleanrl, PPO as SB3).

The five methods of the paper are named presets of one :class:`AgentConfig`: :func:`preset`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, get_args

from sesac.checks import check_aircraft, check_out_dir, check_rates, finite, require
from sesac.envs.criteria import MtcmCriterion, PamCriterion

Algorithm = Literal["sac", "ppo"]
CoolDownMode = Literal["cumulative", "consecutive"]
CoolDownCounts = Literal["every-level", "final-goal"]
Mission = Literal["pam", "mtcm"]
EncoderInit = Literal["mean", "newest"]
MISSIONS: tuple[str, ...] = get_args(Mission)
"""The missions: precision approach (Table 5) and moving-target chase (Table 6)."""
Method = Literal["ppo", "sac", "sac-p", "sac-pc", "sesac", "sesac-plus", "sesac-plus2", "sesac-plus3", "sesac-plus4", "sesac-plus5", "sesac-plus6"]
METHODS: tuple[str, ...] = get_args(Method)
"""Every preset (the rows of Tables 5 and 6): the paper's five in its order, then ours
(``sesac-plus``: SeSAC with a working τ and criterion relabeling; ``sesac-plus2``: sesac-plus
with a slower critic, a windowed level-up and MTCM's streak cone reward; ``sesac-plus3``:
sesac-plus2 with a replay buffer that keeps the whole run and two gradient steps per environment
step; ``sesac-plus4``: sesac-plus3 with an averaged actor as the final policy; ``sesac-plus5``:
sesac-plus4 with mirrored batches and a ceiling on the critics' Bellman target; ``sesac-plus6``:
sesac-plus4 on PAM, and on MTCM sesac-plus5 with a success that ends nothing; docs/DESIGN.md lists
each deviation with the ablation behind it)."""
PAPER_METHODS: tuple[str, ...] = METHODS[:5]
"""The paper's five methods, with the paper's settings (Tables 3 and 4)."""
SUCCESS_SCORE = 490.0
"""R_s (Table 4): an episode with score >= R_s counts as a success for the algorithms."""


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
    in the learner's reward units (after --reward-scale). None: no ceiling (the paper, SB3); a
    variant against Q running away past any return the mission can pay (docs/DESIGN.md, "The
    runaway after the first success")."""
    target_entropy: float | None = None
    """Target entropy of the temperature tuning; None means -|A| = -4."""
    replay_capacity: int = 100_000
    """Replay buffer size in stored frames, about one per transition (Table 3)."""
    updates_per_step: int = 1
    """Gradient steps per environment step (Algorithm 1: one; more reuse each flight harder, as
    REDQ and DroQ do, at that many times the update cost)."""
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


@dataclass(frozen=True)
class CurriculumConfig:
    """The stepwise curriculum's schedule of each mission."""

    pam: PamCurriculumConfig = field(default_factory=PamCurriculumConfig)
    """The precision approach's schedule."""
    mtcm: MtcmCurriculumConfig = field(default_factory=MtcmCurriculumConfig)
    """The moving-target chase's schedule."""

    def for_mission(self, mission: str) -> PamCurriculumConfig | MtcmCurriculumConfig:
        """The schedule of ``mission``, checked: N at least 1, and the window W at least N.

        The check is made here, for one mission, because a run's window applies to both
        schedules and only its own mission's N bounds it.
        """
        if mission not in MISSIONS:
            raise ValueError(f"unknown mission {mission!r}; choose one of {', '.join(MISSIONS)}")
        schedule = getattr(self, mission)
        n, w = schedule.n_required, schedule.window
        require(n >= 1, "the curriculum's N", n, "at least 1")
        if w is not None and w < n:
            raise ValueError(
                f"the level-up window (--curriculum-window) must be at least the curriculum's N ({n}), got {w}: "
                "N successes among the last W episodes need W at least N"
            )
        return schedule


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


_PRESET_FLAGS: dict[str, dict[str, object]] = {
    "ppo": dict(algorithm="ppo"),
    "sac": dict(algorithm="sac"),
    "sac-p": dict(algorithm="sac", positive_buffer=True),
    "sac-pc": dict(algorithm="sac", positive_buffer=True, cool_down_alpha=True),
    "sesac": dict(algorithm="sac", positive_buffer=True, cool_down_alpha=True, stepwise_curriculum=True),
    # Not the paper: tau 5e-3 (Table 3's 1e-4 does not learn here) and criterion relabeling
    # (results/screen-tau, results/confirm-relabel; docs/RESULTS.md "Beyond the paper").
    "sesac-plus": dict(algorithm="sac", positive_buffer=True, cool_down_alpha=True, stepwise_curriculum=True,
                       sac=dict(tau=5e-3, relabel=True)),
    # sesac-plus and three more deviations, each screened on its own (docs/DESIGN.md, "sesac-plus2"):
    # the critics' learning rate 3e-4 (results/screen-hold), a level-up on N successes among the
    # last 2N episodes (results/screen-window), and, in _PRESET_MDP, MTCM's streak cone reward
    # (results/screen-streak).
    "sesac-plus2": dict(algorithm="sac", positive_buffer=True, cool_down_alpha=True, stepwise_curriculum=True,
                        sac=dict(tau=5e-3, relabel=True, critic_lr=3e-4), windows=dict(pam=10, mtcm=20)),
    # sesac-plus2 and two more (docs/DESIGN.md, "sesac-plus3"): a replay buffer of 6e5 slots, the
    # whole run (results/screen-replay), and two gradient steps per environment step
    # (results/screen-utd).
    "sesac-plus3": dict(algorithm="sac", positive_buffer=True, cool_down_alpha=True, stepwise_curriculum=True,
                        sac=dict(tau=5e-3, relabel=True, critic_lr=3e-4, replay_capacity=600_000, updates_per_step=2),
                        windows=dict(pam=10, mtcm=20)),
    # sesac-plus3 and an exponential average of the actor over episodes (W = 0.1) as the final
    # policy (docs/DESIGN.md, "sesac-plus4"; results/screen-average). It learns bit for bit what
    # sesac-plus3 learns: only the policy a run keeps differs.
    "sesac-plus4": dict(algorithm="sac", positive_buffer=True, cool_down_alpha=True, stepwise_curriculum=True,
                        sac=dict(tau=5e-3, relabel=True, critic_lr=3e-4, replay_capacity=600_000, updates_per_step=2,
                                 actor_average=0.1),
                        windows=dict(pam=10, mtcm=20)),
    # sesac-plus4 and two more (docs/DESIGN.md, "sesac-plus5"): each batch member replaced by its
    # left-right mirror image with probability 0.5 (results/randomized: both turn directions from
    # the flights of one), and a ceiling of 1000 on the critics' Bellman target (results/screen-qmax,
    # results/screen-runaway/forks: the runaway after the first success stopped on every seed tried).
    "sesac-plus5": dict(algorithm="sac", positive_buffer=True, cool_down_alpha=True, stepwise_curriculum=True,
                        sac=dict(tau=5e-3, relabel=True, critic_lr=3e-4, replay_capacity=600_000, updates_per_step=2,
                                 actor_average=0.1, mirror=0.5, q_target_max=1000.0),
                        windows=dict(pam=10, mtcm=20)),
}
# sesac-plus4's learner; on MTCM (in _PRESET_MDP) sesac-plus5's mirror, a success that ends
# nothing, every cone step paid, a 120 s limit and a ceiling that room to hold needs
# (docs/DESIGN.md, "sesac-plus6"; results/screen-conehold).
_PRESET_FLAGS["sesac-plus6"] = _PRESET_FLAGS["sesac-plus4"]

CURRICULUM_METHODS: tuple[str, ...] = tuple(m for m in METHODS if _PRESET_FLAGS[m].get("stepwise_curriculum"))
"""The methods that fly the stepwise curriculum (SeSAC and ours)."""

_PRESET_MDP: dict[str, dict[str, object]] = {
    "sesac-plus2": dict(mtcm_cone_reward="streak"),
    "sesac-plus3": dict(mtcm_cone_reward="streak"),
    "sesac-plus4": dict(mtcm_cone_reward="streak"),
    "sesac-plus5": dict(mtcm_cone_reward="streak"),
    "sesac-plus6": dict(mtcm_cone_reward="every", mtcm_success_ends=False, max_time_s=120.0,
                        mirror=0.5, q_target_max=12_000.0),
}
"""What a method sets on MTCM (its MDP readings, and settings of its learner that only MTCM
needs) where the command leaves them at their defaults; every other method flies
:data:`MDP_DEFAULTS`. ``sesac-plus6``'s MTCM success always ends nothing (``--mtcm-success-ends``
cannot turn it back on: that is ``sesac-plus5``)."""

MDP_DEFAULTS: dict[str, object] = dict(mtcm_cone_reward="every")
"""The MDP readings a method may choose, with the value every paper preset flies (the paper's)."""


def with_windows(curriculum: CurriculumConfig, pam: int | None, mtcm: int | None) -> CurriculumConfig:
    """``curriculum`` with the level-up windows W of PAM and MTCM set (None: N in a row)."""
    return CurriculumConfig(dataclasses.replace(curriculum.pam, window=pam), dataclasses.replace(curriculum.mtcm, window=mtcm))


def preset_mdp(name: str, mission: str) -> dict[str, object]:
    """The MDP readings of method ``name`` on ``mission`` (a reading of the other mission keeps its
    default: MTCM's cone reward does nothing on PAM)."""
    chosen = _PRESET_MDP.get(name, {}) if mission == "mtcm" else {}
    return MDP_DEFAULTS | chosen


_FIELD_DEFAULTS = dict(mtcm_success_ends=True)
"""The readings of :data:`_PRESET_MDP` whose unset value is not None: a method sets them where the
command leaves them at this value."""


def preset(name: str) -> AgentConfig:
    """The configuration of a method: the paper's ppo, sac, sac-p, sac-pc, sesac, or our sesac-plus,
    sesac-plus2, sesac-plus3, sesac-plus4, sesac-plus5 and sesac-plus6 (their MDP readings, and what
    sesac-plus6 sets on MTCM only: :func:`preset_mdp`)."""
    try:
        flags = dict(_PRESET_FLAGS[name])
    except KeyError:
        raise ValueError(f"unknown method {name!r}; choose one of {', '.join(METHODS)}") from None
    sac = flags.pop("sac", {})
    windows = flags.pop("windows", None)
    cfg = AgentConfig(**flags)
    if windows:
        cfg = dataclasses.replace(cfg, curriculum=with_windows(cfg.curriculum, **windows))
    return dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, **sac)) if sac else cfg


def to_dict(cfg) -> dict:
    """A dataclass as plain YAML-safe Python values (tuples as lists, paths as strings)."""

    def clean(v):
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if isinstance(v, (str, int, float, bool)) or v is None:
            return v
        return str(v)

    return clean(dataclasses.asdict(cfg))


UpdateSchedule = Literal["episode", "step"]
Starts = Literal["nominal", "randomized"]
Wind = Literal["none", "light", "moderate"]
AngleEncoding = Literal["raw", "sincos"]
DistanceEncoding = Literal["linear", "symlog"]
PamOvershoot = Literal["aa", "passed"]
AspectAngle = Literal["3d", "2d"]
ConeReward = Literal["every", "streak"]


@dataclass(frozen=True)
class TrainConfig:
    """``sesac train``: one run of one method on one mission, written to ``out``.

    Running the same command on an existing folder resumes it from its last checkpoint.
    """

    mission: Mission = "pam"
    """Mission: precision approach (pam) or moving-target chase (mtcm)."""
    method: Method = "sesac"
    """Method preset: the paper's ppo, sac, sac-p, sac-pc, sesac, or ours: sesac-plus (tau 5e-3,
    relabeling), sesac-plus2 (sesac-plus, critic lr 3e-4, windowed level-up, MTCM streak cone reward)
    sesac-plus3 (sesac-plus2, replay 6e5, two gradient steps per environment step), sesac-plus4
    (sesac-plus3, an averaged actor as the final policy), sesac-plus5 (sesac-plus4, mirrored
    batches, a ceiling of 1000 on the Bellman target) and sesac-plus6 (sesac-plus4; on MTCM mirrored
    batches, a success that ends nothing, every cone step paid, 120 s, a ceiling of 12000)."""
    episodes: int = 3000
    """Episodes to run (the paper: 3000)."""
    seed: int = 0
    """Seed of the networks, the sampling and every episode's reset."""
    out: Path = Path("runs/run")
    """Run folder (created; resumed when it holds a checkpoint)."""
    update_schedule: UpdateSchedule = "episode"
    """SAC gradient steps: after each episode as many as its steps (Algorithm 1), or one per step."""
    learning_starts: int = 1000
    """Environment steps before the first SAC gradient step (about five PAM episodes)."""
    checkpoint_every: int = 50
    """Write a checkpoint every this many episodes (and at the end, and on Ctrl-C)."""
    trajectory_every: int = 100
    """Save the trajectory of every this many episodes (0: never); the last is always saved."""
    progress: bool = True
    """Show a progress bar."""
    fork_from: Path | None = None
    """Start a new run from the latest checkpoint of this run folder (same mission): its learner,
    curriculum and episodes so far, trained on under this command's settings (fork.json records
    what changed). Ablations from a shared prefix; the same command resumes the fork."""
    agent_hz: int = 5
    """Agent decisions per simulated second."""
    sim_hz: int = 120
    """JSBSim steps per simulated second."""
    aircraft: str = "f16"
    """JSBSim aircraft model."""
    starts: Starts = "nominal"
    """Where episodes start: the paper's fixed start, or drawn from the randomized ranges
    (altitude 20-30 kft, 260-340 kt, +-20 deg off the target's bearing, ...; sesac.envs.start_ranges)."""
    wind: Wind = "none"
    """Weather of every episode: calm, light (up to 15 kt, light turbulence) or moderate (10-30 kt)."""
    # MDP readings the paper leaves open (docs/DESIGN.md, "MDP options"); the defaults are ours.
    angle_encoding: AngleEncoding = "raw"
    """The observation's angles that wrap at +-pi (roll, heading, line-of-sight azimuth): raw (the
    paper's 18 features) or sincos (each as its sine and cosine: 21 features; a variant)."""
    distance_encoding: DistanceEncoding = "linear"
    """The observation's altitude and distances (z, Dx, Dy, Dz, D): linear, km / 10 (the paper's
    scale), or symlog, sign(x) ln(1 + |x| / 0.1 km), finer near the floor and the target (a variant)."""
    pam_overshoot: PamOvershoot = "aa"
    """PAM's failure "AA > 90 deg": aa, the velocity points away from the target (ours), or passed,
    the aircraft has flown past the target's plane, square to the approach (a reading; PAM only)."""
    mtcm_aspect_angle: AspectAngle = "3d"
    """MTCM's AA, in the observation, the cone and the overshoot: the 3D angle (ours) or the angle
    of the horizontal projections (2d; a reading; MTCM only)."""
    mtcm_success_ends: bool = True
    """MTCM's success (5 cone steps in a row) ends the episode (ours); off, the episode goes on to
    the time limit or a failure, every cone step still paying +100 (a reading; MTCM only;
    sesac-plus6 flies it off)."""
    mtcm_cone_reward: ConeReward | None = None
    """MTCM's cone reward: every, +100 on every cone step (the paper's), or streak, a step that
    breaks a streak short of success takes its +100s back, so only a completed streak pays (a
    variant against farming the cone; MTCM only, with --mtcm-success-ends). None: the method's
    (sesac-plus2 and sesac-plus3: streak; the others: every); config.yaml records the value flown."""
    max_time_s: float | None = None
    """Time limit of an episode [s]; None: the mission's (PAM 120, MTCM 180; sesac-plus6 on MTCM: 120)."""
    # Method-specific overrides; None keeps the preset's value.
    positive_ratio: float | None = None
    """Override: share of a batch from the positive buffer."""
    gamma: float | None = None
    """Override: discount."""
    actor_lr: float | None = None
    """Override: actor learning rate (SAC)."""
    critic_lr: float | None = None
    """Override: critic learning rate (SAC)."""
    replay_capacity: int | None = None
    """Override: slots of the replay buffer (Table 3: 1e5, about the last 550 PAM episodes; a
    larger one keeps older flights; SAC family)."""
    batch_size: int | None = None
    """Override: SAC batch size."""
    updates_per_step: int | None = None
    """Override: SAC gradient steps per environment step (Algorithm 1: 1; SAC family)."""
    tau: float | None = None
    """Override: Polyak factor (SAC)."""
    actor_average: float | None = None
    """Override: keep an exponential average of the actor over episodes, this the weight of the
    newest, as the final policy (policy.msgpack; the last actor in policy_last.msgpack, for
    ``sesac evaluate --actor last``; a variant, not the paper; SAC family)."""
    positive_min_size: int | None = None
    """Override: transitions the positive buffer must hold before it joins the batches (None: one
    batch, SPEC's reading; more is a variant, not the paper; SAC-P and after)."""
    alpha_max: float | None = None
    """Override: a ceiling on the tuned temperature alpha (a variant, not the paper; SAC family)."""
    q_target_max: float | None = None
    """Override: a ceiling on the critics' Bellman target, in the learner's reward units (a
    variant, not the paper; SAC family)."""
    mirror: float | None = None
    """Override: replace each batch member by its left–right mirror image with this probability
    (0.5: half of every batch; a variant, not the paper; SAC family)."""
    success_score: float | None = None
    """Override: R_s."""
    reward_scale: float | None = None
    """Override: multiply every reward the learner trains on (a variant; the score stays the paper's)."""
    shaping_scale: float | None = None
    """Override: multiply the shaping rewards (distance, LOS) the learner trains on, against the
    success, cone and failure rewards (a variant; the score stays the paper's)."""
    cool_down_threshold: int | None = None
    """Override: N_s."""
    critic_lr_final: float | None = None
    """Override: the critics' learning rate once N_s episodes have reached R_s under the final goal
    (a variant, not the paper; SAC family)."""
    alpha_cool: float | None = None
    """Override: alpha_cool."""
    cool_down_mode: CoolDownMode | None = None
    """Override: count successes cumulatively or consecutively for the cool-down."""
    cool_down_counts: CoolDownCounts | None = None
    """Override: the successes that count towards N_s, at every level (Algorithm 1) or only under
    the final goal (a variant, not the paper; SAC family)."""
    positive_reset_on_level_up: bool | None = None
    """Override: empty the positive buffer at each curriculum level-up (a variant, not the paper)."""
    relabel: bool | None = None
    """Override: judge stored steps again under the criterion in force when sampling, and
    re-judge the positive buffer at each level-up (a variant, not the paper; SAC family)."""
    curriculum_window: int | None = None
    """Override: level up after N successes among the last W episodes at a level, W this value
    (at least N; a variant, not the paper: the default is Algorithm 2's N in a row)."""
    encoder_channels: int | None = None
    """Override: Eq. (4) kernels."""
    encoder_init: EncoderInit | None = None
    """Override: start the Eq. (4) kernels as the window's mean (ours) or one-hot on the newest
    frame (newest; a variant, not the paper)."""
    critic_layer_norm: bool | None = None
    """Override: LayerNorm before each hidden SELU of the critics (a variant, not the paper; SAC family)."""
    ppo_n_steps: int | None = None
    """Override: PPO rollout length (whole episodes until at least this many steps)."""
    ppo_normalize_reward: bool | None = None
    """Override: PPO divides rewards by a running std of the discounted return (SB3's VecNormalize;
    a variant, not the paper's SB3 defaults)."""

    @property
    def agent(self) -> AgentConfig:
        """The method's preset with this command's overrides applied."""
        base = preset(self.method)
        sac = {
            k: getattr(self, k)
            for k in (
                "positive_ratio",
                "actor_lr",
                "critic_lr",
                "batch_size",
                "replay_capacity",
                "updates_per_step",
                "tau",
                "actor_average",
                "mirror",
                "positive_min_size",
                "alpha_max",
                "q_target_max",
                "cool_down_threshold",
                "critic_lr_final",
                "alpha_cool",
                "cool_down_mode",
                "cool_down_counts",
                "positive_reset_on_level_up",
                "relabel",
            )
            if getattr(self, k) is not None
        }
        top = {k: getattr(self, k) for k in ("gamma", "success_score", "reward_scale", "shaping_scale")
               if getattr(self, k) is not None}
        net = {}
        if self.encoder_channels is not None:
            net["encoder_channels"] = self.encoder_channels
        if self.critic_layer_norm is not None:
            net["critic_layer_norm"] = self.critic_layer_norm
        if self.encoder_init is not None:
            net["encoder_init"] = self.encoder_init
        ppo = {k: v for k, v in (("n_steps", self.ppo_n_steps), ("normalize_reward", self.ppo_normalize_reward))
               if v is not None}
        curriculum = base.curriculum
        if self.curriculum_window is not None:
            curriculum = with_windows(curriculum, self.curriculum_window, self.curriculum_window)
        return dataclasses.replace(
            base,
            sac=dataclasses.replace(base.sac, **sac),
            ppo=dataclasses.replace(base.ppo, **ppo),
            network=dataclasses.replace(base.network, **net),
            curriculum=curriculum,
            **top,
        )

    def __post_init__(self) -> None:
        """Range checks of every option, each a one-line ValueError naming the option (sesac.checks)."""
        preset(self.method)  # a clear error for an unknown method
        for name, value in preset_mdp(self.method, self.mission).items():  # the method's MDP readings
            if getattr(self, name) == _FIELD_DEFAULTS.get(name):
                object.__setattr__(self, name, value)
        require(self.episodes >= 1, "--episodes", self.episodes, "at least 1")
        require(self.seed >= 0, "--seed", self.seed, "at least 0 (NumPy seeds are non-negative)")
        require(self.learning_starts >= 0, "--learning-starts", self.learning_starts, "at least 0")
        require(self.checkpoint_every >= 1, "--checkpoint-every", self.checkpoint_every, "at least 1")
        require(self.trajectory_every >= 0, "--trajectory-every", self.trajectory_every, "at least 0 (0: never)")
        check_rates(self.agent_hz, self.sim_hz)
        # The overrides: None keeps the preset's (valid) value.
        for option, value, ok, allowed in (
            ("--positive-ratio", self.positive_ratio, lambda x: 0.0 <= x <= 1.0, "in [0, 1]"),
            ("--gamma", self.gamma, lambda x: 0.0 <= x < 1.0, "in [0, 1)"),
            ("--actor-lr", self.actor_lr, lambda x: x > 0.0 and finite(x), "a positive number"),
            ("--critic-lr", self.critic_lr, lambda x: x > 0.0 and finite(x), "a positive number"),
            ("--critic-lr-final", self.critic_lr_final, lambda x: x > 0.0 and finite(x), "a positive number"),
            ("--batch-size", self.batch_size, lambda x: x >= 1, "at least 1"),
            ("--replay-capacity", self.replay_capacity, lambda x: 1_000 <= x <= 10_000_000, "in [1000, 10000000] slots"),
            ("--updates-per-step", self.updates_per_step, lambda x: 1 <= x <= 16, "in [1, 16]"),
            ("--tau", self.tau, lambda x: 0.0 < x <= 1.0, "in (0, 1]"),
            ("--actor-average", self.actor_average, lambda x: 0.0 < x <= 1.0, "in (0, 1] (the newest actor's weight)"),
            ("--mirror", self.mirror, lambda x: 0.0 <= x <= 1.0, "in [0, 1] (a probability)"),
            ("--positive-min-size", self.positive_min_size, lambda x: x >= 1, "at least 1 transition"),
            ("--alpha-max", self.alpha_max, lambda x: x > 0.0 and finite(x), "a positive number"),
            ("--q-target-max", self.q_target_max, finite, "a finite number"),
            ("--success-score", self.success_score, finite, "a finite number"),
            ("--reward-scale", self.reward_scale, lambda x: x > 0.0 and finite(x), "a positive number"),
            ("--shaping-scale", self.shaping_scale, lambda x: x >= 0.0 and finite(x), "a number at least 0"),
            ("--max-time-s", self.max_time_s, lambda x: x > 0.0 and finite(x), "a positive number of seconds"),
            ("--cool-down-threshold", self.cool_down_threshold, lambda x: x >= 1, "at least 1"),
            # alpha is kept as log(alpha): the cool-down value must be positive.
            ("--alpha-cool", self.alpha_cool, lambda x: x > 0.0 and finite(x), "a positive number"),
            ("--encoder-channels", self.encoder_channels, lambda x: x >= 0, "at least 0 (0: the flat window)"),
            ("--ppo-n-steps", self.ppo_n_steps, lambda x: x >= 1, "at least 1"),
        ):
            if value is not None:
                require(ok(value), option, value, allowed)
        for option, given, why in (("--relabel", self.relabel, "PPO keeps no buffer"),
                                   ("--replay-capacity", self.replay_capacity is not None, "PPO keeps no buffer"),
                                   ("--updates-per-step", self.updates_per_step is not None, "PPO's epochs are its own"),
                                   ("--actor-average", self.actor_average is not None, "a SAC-family variant"),
                                   ("--mirror", self.mirror is not None, "a SAC-family variant"),
                                   ("--alpha-max", self.alpha_max is not None, "PPO has no temperature"),
                                   ("--q-target-max", self.q_target_max is not None, "PPO has no Q critic"),
                                   ("--cool-down-counts", self.cool_down_counts is not None, "PPO has no temperature"),
                                   ("--critic-lr-final", self.critic_lr_final is not None, "PPO has no Q critic"),
                                   ("--critic-layer-norm", self.critic_layer_norm, "PPO has no Q critic")):
            if given:
                require(self.method != "ppo", option, self.method, f"used with a SAC-family method ({why})")
        if self.positive_min_size is not None:
            agent = self.agent
            require(agent.positive_buffer, "--positive-min-size", self.method,
                    "used with a method that keeps a positive buffer (sac-p, sac-pc, sesac and ours)")
            require(self.positive_min_size <= agent.sac.positive_capacity, "--positive-min-size",
                    self.positive_min_size, f"at most the positive buffer's {agent.sac.positive_capacity} slots")
        require(self.encoder_init is None or self.encoder_init == "mean" or self.agent.network.encoder_channels > 0,
                "--encoder-init", self.encoder_init, "mean with --encoder-channels 0 (the flat window has no kernel)")
        require(self.ppo_normalize_reward is None or self.method == "ppo", "--ppo-normalize-reward", self.method,
                "used with --method ppo (the SAC family has its own --reward-scale)")
        # A mission's reading given for the other mission would do nothing: say so.
        require(self.mission == "pam" or self.pam_overshoot == "aa", "--pam-overshoot", self.pam_overshoot,
                "aa with --mission mtcm (it reads PAM's failure)")
        require(self.mission == "mtcm" or self.mtcm_aspect_angle == "3d", "--mtcm-aspect-angle", self.mtcm_aspect_angle,
                "3d with --mission pam (PAM's AA is the velocity against the line of sight)")
        require(self.mission == "mtcm" or self.mtcm_success_ends, "--mtcm-success-ends", self.mtcm_success_ends,
                "True with --mission pam (PAM's success always ends the episode)")
        require(self.mission == "mtcm" or self.mtcm_cone_reward == "every", "--mtcm-cone-reward", self.mtcm_cone_reward,
                "every with --mission pam (PAM has no cone)")
        require(self.mtcm_success_ends or self.mtcm_cone_reward == "every", "--mtcm-cone-reward", self.mtcm_cone_reward,
                "every with --no-mtcm-success-ends (a streak that never ends has no success to keep)")
        if self.max_time_s is not None and preset(self.method).algorithm == "sac":
            # An episode of T steps takes T + 1 buffer slots; a longer one would stop the run midway.
            slots = int(round(self.max_time_s * self.agent_hz)) + 1
            sac = self.agent.sac
            room = min(sac.replay_capacity, sac.positive_capacity)
            require(slots <= room, "--max-time-s", self.max_time_s,
                    f"at most {(room - 1) / self.agent_hz:g} s at {self.agent_hz} Hz (an episode must fit the {room}-slot buffers)")
        self.agent.curriculum.for_mission(self.mission)

    @property
    def env_settings(self) -> dict[str, object]:
        """The settings of this run's environment, as ``sesac.envs.make(mission, **settings)`` takes them."""
        settings: dict[str, object] = dict(agent_hz=self.agent_hz, sim_hz=self.sim_hz, aircraft=self.aircraft,
                                           starts=self.starts, wind=self.wind, angle_encoding=self.angle_encoding,
                                           distance_encoding=self.distance_encoding)
        if self.mission == "pam":
            settings["overshoot"] = self.pam_overshoot
        else:
            settings.update(aspect_angle=self.mtcm_aspect_angle, success_ends=self.mtcm_success_ends,
                            cone_reward=self.mtcm_cone_reward)
        if self.max_time_s is not None:
            settings["max_time_s"] = self.max_time_s
        return settings

    def validate(self) -> None:
        """Checks that need the file system or the JSBSim data; ``sesac train`` runs them first."""
        check_aircraft(self.aircraft)
        check_out_dir(self.out)
        if self.fork_from is not None and not (Path(self.out) / "checkpoints" / "latest.npz").exists():
            # (A fork that has begun resumes from its own checkpoint: its source is no longer read.)
            source = Path(self.fork_from)
            require(source.is_dir(), "--fork-from", str(source), "a run folder (it is not a folder)")
            require((source / "checkpoints" / "latest.npz").is_file(), "--fork-from", str(source),
                    "a run folder with a checkpoint (checkpoints/latest.npz)")
