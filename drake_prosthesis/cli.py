"""The ``drake-prosthesis`` command line.

Each command group lives beside the code it drives and exposes ``register(subparsers)``;
this module only wires them together, so a group's heavy imports (Drake, torch) happen
only when that group runs.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from drake_prosthesis.errors import UserError

# The module of every command group; each defines register(subparsers).
_COMMAND_MODULES = [
    "drake_prosthesis.commands_simulate",
    "drake_prosthesis.datasets.commands",
    "drake_prosthesis.synergies.commands",
    "drake_prosthesis.grasp_db.commands",
    "drake_prosthesis.study.commands",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-prosthesis",
        description="Simulate, control and learn grasps for a myoelectric prosthetic hand.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    subparsers.required = True
    for name in _COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as err:
            if err.name == name:  # group not installed in this build
                continue
            raise
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        result = args.func(args)
    except UserError as err:
        print(f"drake-prosthesis: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("drake-prosthesis: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and closed early
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
