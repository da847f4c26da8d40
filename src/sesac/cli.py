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


PARSERS: dict[str, tuple[str, str]] = {
    "train": ("sesac.options", "parse_train"),
    "compare": ("sesac.experiments.grid", "parse_compare"),
}
"""Commands parsed by a function (argv, prog, description) -> arguments rather than by tyro on
their dataclass alone: ``train`` takes its defaults from the method; both hint at old names."""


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
    from sesac.options import UsageError, parse_with_tyro

    module = importlib.import_module(module_name)
    args_cls = getattr(module, args_name)
    try:
        if name in PARSERS:
            parser_module, parser_name = PARSERS[name]
            parse = getattr(importlib.import_module(parser_module), parser_name)
            args = parse(rest, prog=f"sesac {name}", description=help_)
        else:
            args = parse_with_tyro(args_cls, rest, prog=f"sesac {name}", description=help_)
        if hasattr(args, "validate"):
            args.validate()
    except (UsageError, ValueError) as e:
        print(f"sesac {name}: error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    return int(getattr(module, func_name)(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
