"""The command line of ``sesac train`` and ``sesac compare``: parsing, the help page, old names.

``sesac train`` reads ``--mission`` and ``--method`` first, then lets tyro parse the run's
options with that method's values as defaults, so that ``--help-all`` shows what the run would
use. The sections ``--env.*`` and ``--agent.*`` are nested dataclasses (tyro's dotted names); a
command line without any of them is parsed without building their parser, which keeps the
start-up of ``sesac train`` as it was. ``--help`` is a short page written here.

The options of earlier versions were flat (``--tau``); :data:`FLAT_NAMES` maps each to its
section's field, for the one-line hint of :func:`check_old_names` and for reading the flat
``config.yaml`` of earlier runs (:mod:`sesac.run_folder`).
"""

from __future__ import annotations

import contextlib
import dataclasses
from typing import Any

from sesac.config import MISSIONS

FLAT_NAMES: dict[str, tuple[str, ...]] = {
    **{k: (f"env.{k}",) for k in (
        "agent_hz", "sim_hz", "aircraft", "starts", "wind", "angle_encoding", "distance_encoding", "max_time_s",
        "pam_overshoot", "mtcm_aspect_angle", "mtcm_success_ends", "mtcm_cone_reward")},
    **{k: (f"agent.{k}",) for k in ("gamma", "success_score", "reward_scale", "shaping_scale")},
    **{k: (f"agent.sac.{k}",) for k in (
        "update_schedule", "learning_starts", "positive_ratio", "actor_lr", "critic_lr", "replay_capacity",
        "batch_size", "updates_per_step", "tau", "actor_average", "positive_min_size", "alpha_max", "q_target_max",
        "mirror", "cool_down_threshold", "critic_lr_final", "alpha_cool", "cool_down_mode", "cool_down_counts",
        "positive_reset_on_level_up", "relabel")},
    **{k: (f"agent.network.{k}",) for k in ("encoder_channels", "encoder_init", "critic_layer_norm")},
    "ppo_n_steps": ("agent.ppo.n_steps",),
    "ppo_normalize_reward": ("agent.ppo.normalize_reward",),
    "curriculum_window": ("agent.curriculum.pam.window", "agent.curriculum.mtcm.window"),
}
"""Every flat setting of the earlier ``sesac train`` and ``config.yaml``, and the field(s) it is now."""


class UsageError(Exception):
    """Bad command-line input, already worded as one line for the user."""


def flag(path: str) -> str:
    """A dotted field path as the command line spells it: ``agent.sac.q_target_max`` ->
    ``--agent.sac.q-target-max``."""
    return "--" + path.replace("_", "-")


def check_old_names(argv: list[str]) -> None:
    """:class:`UsageError` for an option of the flat layout, with the name it has now."""
    for token in argv:
        if token == "--":
            return
        if not token.startswith("--") or "." in token.partition("=")[0]:
            continue
        name = token[2:].partition("=")[0].replace("-", "_")
        negated = name.startswith("no_") and name[3:] in FLAT_NAMES
        paths = FLAT_NAMES.get(name[3:] if negated else name)
        if paths:
            spelled = [p.rpartition(".") for p in paths]
            new = " or ".join(f"--{head}.{'no-' * negated}{last.replace('_', '-')}" for head, _, last in spelled)
            raise UsageError(f"{token.partition('=')[0]} is an option of the earlier flat layout; did you mean {new}?")


# ---- tyro, with one-line errors ------------------------------------------------------------------
def _name(arg) -> str:
    """How the user spells an argument: ``--seed``, or the metavar of a positional one."""
    lowered = arg.lowered
    return str(lowered.metavar) if arg.is_positional() else "/".join(lowered.name_or_flags)


def _one_line(event) -> str | None:
    """One line for a tyro parse failure, or None to leave it to tyro's own (boxed) message."""
    from tyro import _errors as te

    if isinstance(event, te.InstantiationFailure):
        # A ValueError of a dataclass's __post_init__ (argument None: our message names the
        # option) or a value tyro could not convert (then the first line of its reason).
        message = event.message.strip().splitlines()[0] if event.message.strip() else "invalid value"
        if event.argument is None:
            return message
        return f"{_name(event.argument)} expects {event.argument.lowered.metavar}: {message}"
    if isinstance(event, te.InvalidChoice):
        # An optional choice's None is its default, left out by not giving the option.
        choices = [c for c in event.choices if c != "None"]
        return f"{_name(event.argument)} must be one of {', '.join(choices)}, got {event.value!r}"
    if isinstance(event, te.BadValue):
        if event.offending_value is None:
            return f"{_name(event.argument)} expects a value ({event.argument.lowered.metavar})"
        return f"{_name(event.argument)} takes no value, got {event.offending_value!r}"
    if isinstance(event, te.UnrecognizedArgs):
        return f"unrecognized arguments: {' '.join(event.tokens)}"
    if isinstance(event, te.MissingArgs):
        return f"missing argument(s): {', '.join(_name(a.arg) for a in event.missing_arguments)}"
    return None


def _raise_usage_error(event) -> None:
    try:
        message = _one_line(event)
    except Exception:  # noqa: BLE001  (tyro's private event types changed: keep its own message)
        return
    if message is not None:
        raise UsageError(message)


def parse_with_tyro(args_cls, argv: list[str], prog: str, description: str, default: Any = None,
                    extra_flags: tuple[str, ...] = ()):
    """tyro's parse of ``argv`` into ``args_cls``, its failures raised as :class:`UsageError`.

    tyro prints a multi-line box for a bad value, including for a ValueError raised in
    ``__post_init__``; its parse-error hook (``tyro._errors.on_parse_error``, private, so used
    only where present) lets us turn each into one line instead.
    """
    import tyro

    try:
        from tyro._errors import on_parse_error
        hook = on_parse_error(_raise_usage_error)
    except ImportError:  # an older tyro: its own message, still exit code 2 and no traceback
        hook = contextlib.nullcontext()
    check_no_empty_paths(args_cls, argv)
    try:
        with hook:
            return tyro.cli(args_cls, args=argv, prog=prog, description=description, default=default)
    except UsageError as e:
        if str(e).startswith("unrecognized arguments:"):
            raise UsageError(f"{e}{_hint(args_cls, str(e).split(':', 1)[1].split(), extra_flags)}") from None
        raise


def _flags(args_cls, prefix: str = "") -> list[str]:
    """The options of a dataclass of arguments as tyro spells them (``--seed``, ``--no-relabel``)."""
    import dataclasses
    import typing

    hints = typing.get_type_hints(args_cls)
    flags = []
    for f in dataclasses.fields(args_cls):
        name = prefix + f.name.replace("_", "-")
        hint = hints.get(f.name)
        if dataclasses.is_dataclass(hint):
            flags += _flags(hint, f"{name}.")
            continue
        flags.append(f"--{name}")
        if hint is bool:
            flags.append(f"--no-{name}")
    return flags


def _hint(args_cls, tokens: list[str], extra_flags: tuple[str, ...] = ()) -> str:
    """``(did you mean --seed?)`` for an unknown option close to a known one, else ``""``."""
    import difflib

    try:
        known = _flags(args_cls) + list(extra_flags)
    except Exception:  # noqa: BLE001  (a hint is a courtesy: never a failure of its own)
        return ""
    near = []
    for token in tokens:
        if token.startswith("--"):
            near += difflib.get_close_matches(token.split("=", 1)[0], known, n=1, cutoff=0.75)
    return f" (did you mean {' or '.join(dict.fromkeys(near))}?)" if near else ""


def _path_fields(args_cls) -> tuple[set[str], bool]:
    """The options of ``args_cls`` that take a path, and whether a positional argument does."""
    import dataclasses
    import typing
    from pathlib import Path

    def holds_path(hint) -> bool:
        return hint is Path or any(holds_path(a) for a in typing.get_args(hint))

    hints = typing.get_type_hints(args_cls, include_extras=True)
    options, positional = set(), False
    for f in dataclasses.fields(args_cls):
        hint = hints.get(f.name)
        if holds_path(hint):
            if "Positional" in repr(hint):
                positional = True
            else:
                options.add(f"--{f.name.replace('_', '-')}")
    return options, positional


def check_no_empty_paths(args_cls, argv: list[str]) -> None:
    """An empty path (``--out ""``) is a UsageError: it would mean the current folder, which
    nobody asks for that way (``--out .`` does, plainly)."""
    try:
        options, positional = _path_fields(args_cls)
    except Exception:  # noqa: BLE001  (then tyro's own checks only)
        return
    for i, token in enumerate(argv):
        name, eq, value = token.partition("=")
        if eq and name in options and value.strip() == "":
            raise UsageError(f"{name} must be a path, got ''")
        if token.strip() == "":
            before = argv[i - 1] if i else ""
            if before in options:
                raise UsageError(f"{before} must be a path, got ''")
            if positional and not before.startswith("--"):
                raise UsageError("the positional argument must be a path, got ''")


# ---- sesac train ---------------------------------------------------------------------------------
def _peek(argv: list[str], option: str, default: str) -> str:
    """The value of ``option`` in ``argv`` (the last one given), without parsing the rest."""
    value = default
    for i, token in enumerate(argv):
        if token == "--":
            break
        if token == option and i + 1 < len(argv):
            value = argv[i + 1]
        elif token.startswith(option + "="):
            value = token.partition("=")[2]
    return value


def _preset_run(argv: list[str]):
    """The run of the ``--mission`` and ``--method`` in ``argv``, with nothing else changed."""
    from sesac.presets import DEFAULT_METHOD, METHODS, PRESETS
    from sesac.train_config import TrainConfig

    mission = _peek(argv, "--mission", "pam")
    if mission not in MISSIONS:
        raise UsageError(f"--mission must be one of {', '.join(MISSIONS)}, got {mission!r}")
    method = _peek(argv, "--method", DEFAULT_METHOD)
    if method not in PRESETS:
        raise UsageError(f"--method must be one of {', '.join(METHODS)}, got {method!r}")
    return TrainConfig.of(mission, method)


_TRAIN_OWN = ("--restart", "--stop-when", "--help-all")
"""Options of ``sesac train`` itself, not of the run it trains."""
STOP_WHEN = ("episodes", "competent")


def _command_options(argv: list[str]) -> tuple[dict[str, Any], list[str]]:
    """``--restart`` and ``--stop-when V`` taken out of ``argv``: (their values, the rest)."""
    own: dict[str, Any] = {}
    rest: list[str] = []
    tokens = iter(enumerate(argv))
    for i, token in tokens:
        if token == "--":
            rest += argv[i:]
            break
        if token == "--restart":
            own["restart"] = True
        elif token == "--stop-when" or token.startswith("--stop-when="):
            value = token.partition("=")[2] if "=" in token else next(tokens, (None, None))[1]
            if value not in STOP_WHEN:
                raise UsageError(f"--stop-when must be one of {', '.join(STOP_WHEN)}, got {value!r}")
            own["stop_when"] = value
        else:
            rest.append(token)
    return own, rest


def parse_train(argv: list[str], prog: str, description: str):
    """``sesac train``'s command line as a checked :class:`~sesac.train_config.TrainConfig`.

    ``--help`` prints :func:`train_help` and ``--help-all`` tyro's page of every option; both
    exit with 0 (SystemExit), as tyro's help does.
    """
    from sesac.train_config import TrainConfig

    options = argv[: argv.index("--")] if "--" in argv else argv
    if "-h" in options or "--help" in options:
        print(train_help(_peek(argv, "--mission", "pam"), _peek(argv, "--method", "")))
        raise SystemExit(0)
    own, argv = _command_options(argv)
    if own:  # the command's own options, not the run's (config.yaml never records them)
        from sesac.train_config import TrainArgs

        cfg = parse_train(argv, prog, description)
        if own.get("stop_when") == "competent" and cfg.agent.algorithm != "sac":
            raise UsageError("--stop-when competent checks the final policy of a SAC-family run, not PPO's")
        return TrainArgs(**{f.name: getattr(cfg, f.name) for f in dataclasses.fields(TrainConfig)}, **own)
    check_old_names(argv)
    default = _preset_run(argv)
    if "--help-all" in options:
        parse_with_tyro(TrainConfig, ["--help"], prog, description, default=default)
    if any(t.startswith(("--env.", "--agent.")) for t in options):
        return parse_with_tyro(TrainConfig, argv, prog, description, default=default, extra_flags=_TRAIN_OWN)
    # Only the run's own options: a parser of those fields alone, the sections the method's.
    own = [f for f in dataclasses.fields(TrainConfig) if f.name not in ("env", "agent")]
    run_cls = dataclasses.make_dataclass(
        "TrainConfig", [(f.name, f.type, dataclasses.field(default=getattr(default, f.name))) for f in own],
        frozen=True, namespace={"__doc__": TrainConfig.__doc__, "__module__": TrainConfig.__module__})
    run = parse_with_tyro(run_cls, argv, prog, description, extra_flags=_TRAIN_OWN)
    try:
        return TrainConfig.of(**{f.name: getattr(run, f.name) for f in own})
    except ValueError as err:
        raise UsageError(str(err)) from None


_COMMON = (
    ("--env.starts", "env.starts", "the paper's start, randomized, or maneuvers (MTCM)"),
    ("--env.wind", "env.wind", "none, light or moderate"),
    ("--env.max-time-s", "env.max_time_s", "episode limit [s]; None: mission's"),
    ("--env.[no-]mtcm-success-ends", "env.mtcm_success_ends", "MTCM's success ends the episode"),
    ("--agent.gamma", "agent.gamma", "discount"),
    ("--agent.sac.tau", "agent.sac.tau", "Polyak factor of the critics"),
    ("--agent.sac.critic-lr", "agent.sac.critic_lr", "critics' learning rate"),
    ("--agent.sac.replay-capacity", "agent.sac.replay_capacity", "replay buffer slots"),
    ("--agent.sac.learning-starts", "agent.sac.learning_starts", "steps before learning"),
    ("--agent.ppo.n-steps", "agent.ppo.n_steps", "PPO's rollout length"),
    ("--agent.curriculum.pam.window", "agent.curriculum.pam.window", "PAM level-up window"),
)
"""The section options on the short help page, with a one-line note each."""


def train_help(mission: str = "pam", method: str = "") -> str:
    """The short ``sesac train --help``: what a user needs first, in sections, with the values of
    the chosen method (the default's, if none or an unknown one is given). At most 80 lines of at
    most 80 columns."""
    from sesac.presets import DEFAULT_METHOD, METHODS, PRESETS
    from sesac.train_config import TrainConfig

    method = method if method in PRESETS else DEFAULT_METHOD
    mission = mission if mission in MISSIONS else "pam"
    cfg = TrainConfig.of(mission, method)
    lines = [
        "usage: sesac train [--mission M] [--method X] [--episodes N] [--seed N]",
        "                   [--out DIR] [--env.OPTION V ...] [--agent.OPTION V ...]",
        "",
        "Train an agent on a mission. The same command on a run folder with a",
        "checkpoint resumes it; a larger --episodes extends a finished run.",
        "",
        "run:",
        f"  --mission {{{','.join(MISSIONS)}}}  pam: precision approach, mtcm: chase ({cfg.mission})",
        f"  --method X            the method, one complete preset ({cfg.method}):",
    ]
    lines += [f"      {m:<12}  {PRESETS[m].summary}" for m in METHODS]
    lines += [
        f"  --episodes N          episodes to run ({cfg.episodes}, the paper's)",
        f"  --seed N              seed of networks, sampling and resets ({cfg.seed})",
        f"  --out DIR             run folder, resumed if it has a checkpoint ({cfg.out})",
        f"  --checkpoint-every N  episodes between checkpoints ({cfg.checkpoint_every})",
        f"  --trajectory-every N  episodes between saved trajectories ({cfg.trajectory_every})",
        "  --fork-from DIR       start from that run's latest checkpoint",
        "  --no-progress         no progress bar",
        "  --restart             start over: move the folder's run files aside",
        "  --stop-when {episodes,competent}  stop once competent and its policy checks",
        "",
        f"common options of the sections (values: {cfg.method} on {cfg.mission}):",
    ]
    for shown, path, note in _COMMON:
        head, _, rest = path.partition(".")
        value: Any = getattr(cfg, head)
        for name in rest.split("."):
            value = getattr(value, name)
        line = f"  {shown:<31} {note} ({value})"
        lines += [line] if len(line) <= 80 else [f"  {shown} ({value})", f"      {note}"]
    lines += [
        "",
        "sesac train --help-all lists every option (--env.*, --agent.sac.*,",
        "--agent.ppo.*, --agent.network.*, --agent.curriculum.*) with the values of",
        "the --mission and --method given before it.",
    ]
    return "\n".join(lines)
