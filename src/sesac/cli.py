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
    "train": ("sesac.training", "TrainArgs", "train_cli", "train an agent on a mission"),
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


def _hint(args_cls, tokens: list[str]) -> str:
    """``(did you mean --seed?)`` for an unknown option close to a known one, else ``""``."""
    import difflib

    try:
        known = _flags(args_cls)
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
    check_no_empty_paths(args_cls, argv)
    try:
        with hook:
            return tyro.cli(args_cls, args=argv, prog=prog, description=description)
    except UsageError as e:
        if str(e).startswith("unrecognized arguments:"):
            raise UsageError(f"{e}{_hint(args_cls, str(e).split(':', 1)[1].split())}") from None
        raise


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``sesac`` command; returns the process exit code.

    First the arguments are parsed and checked (the dataclass's ``__post_init__``, then its
    ``validate()`` where it has one): any mistake is one line on stderr and exit code 2, before
    any work. Then the command runs; its own errors are not taken for input errors.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    name = argv[0] if argv else ""
    try:
        if not argv or name in ("-h", "--help"):
            print(_usage())
            code = 0 if argv else 2
        elif name not in COMMANDS:
            print(f"sesac: unknown command {name!r}\n\n{_usage()}", file=sys.stderr)
            code = 2
        else:
            code = _run(name, argv[1:])
        sys.stdout.flush()  # here, where a reader gone is caught, not at exit
        return code
    except BrokenPipeError:
        return _reader_gone()
    except SystemExit:  # --help: its text may still sit in stdout's buffer, for a reader gone
        try:
            sys.stdout.flush()
        except BrokenPipeError:
            _reader_gone()
        raise
    except KeyboardInterrupt:  # Ctrl-C where the command has no handling of its own
        print(f"\nsesac {name}: interrupted", file=sys.stderr)
        return 130


def _reader_gone() -> int:
    """The reader of stdout went away (``sesac train --help | head``): stop quietly, as Unix
    tools do; what is left in the buffer goes nowhere instead of to a traceback at exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return 141


def _run(name: str, rest: list[str]) -> int:
    """Parse, check and run one command (:func:`main`)."""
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
    return int(getattr(module, func_name)(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
