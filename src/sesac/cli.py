"""The ``sesac`` command: one subcommand per job, each parsed from a dataclass by tyro.

Subcommands are imported only when used, so ``sesac fly`` does not pay for importing JAX.
"""

from __future__ import annotations

import importlib
import os
import sys

# name -> (module, dataclass of arguments, function taking that dataclass, one-line help)
COMMANDS: dict[str, tuple[str, str, str, str]] = {
    "fly": ("sesac.fly", "FlyArgs", "fly", "fly one episode with a random or scripted pilot"),
    "train": ("sesac.training", "TrainConfig", "train_cli", "train an agent on a mission"),
    "evaluate": ("sesac.evaluation", "EvaluateArgs", "evaluate_cli", "fly a trained policy"),
    "compare": ("sesac.experiments.grid", "CompareArgs", "compare_cli", "run a grid of methods x seeds"),
    "report": ("sesac.experiments.report", "ReportArgs", "report_cli", "tables and figures of a grid"),
    "bench": ("sesac.bench", "BenchArgs", "bench_cli", "measure environment or learner speed"),
}


def _usage() -> str:
    lines = ["usage: sesac COMMAND [ARGS]  (sesac COMMAND --help for its arguments)", "", "commands:"]
    lines += [f"  {name:<10} {help_}" for name, (_, _, _, help_) in COMMANDS.items()]
    return "\n".join(lines)


class UsageError(Exception):
    """Bad command-line input, already worded as one line for the user."""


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
        return f"{_name(event.argument)} must be one of {', '.join(event.choices)}, got {event.value!r}"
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


def _parse(args_cls, argv: list[str], prog: str, description: str):
    """tyro's parse of ``argv`` into ``args_cls``, its failures raised as :class:`UsageError`.

    tyro prints a multi-line box for a bad value, including for a ValueError raised in
    ``__post_init__``; its parse-error hook (``tyro._errors.on_parse_error``, private, so used
    only where present) lets us turn each into one line instead.
    """
    import contextlib

    import tyro

    try:
        from tyro._errors import on_parse_error
        hook = on_parse_error(_raise_usage_error)
    except ImportError:  # an older tyro: its own message, still exit code 2 and no traceback
        hook = contextlib.nullcontext()
    with hook:
        return tyro.cli(args_cls, args=argv, prog=prog, description=description)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``sesac`` command; returns the process exit code.

    First the arguments are parsed and checked (the dataclass's ``__post_init__``, then its
    ``validate()`` where it has one): any mistake is one line on stderr and exit code 2, before
    any work. Then the command runs; its own errors are not taken for input errors.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f"sesac: unknown command {name!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    module_name, args_name, func_name, help_ = COMMANDS[name]
    module = importlib.import_module(module_name)
    args_cls = getattr(module, args_name)
    try:
        args = _parse(args_cls, rest, prog=f"sesac {name}", description=help_)
        if hasattr(args, "validate"):
            args.validate()
    except (UsageError, ValueError) as e:
        print(f"sesac {name}: error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    try:
        result = getattr(module, func_name)(args)
    except BrokenPipeError:
        # The reader went away (``sesac fly ... | head``): stop quietly, as Unix tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
