"""The ``sesac`` command: one subcommand per job, each parsed from a dataclass by tyro.

Subcommands are imported only when used, so ``sesac fly`` does not pay for importing JAX.
"""

from __future__ import annotations

import importlib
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


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``sesac`` command; returns the process exit code."""
    import tyro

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
    args = tyro.cli(args_cls, args=rest, prog=f"sesac {name}", description=help_)
    result = getattr(module, func_name)(args)
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
