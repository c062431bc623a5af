"""The `embody` command line: one subcommand per module in `embody.commands`."""

from __future__ import annotations

import argparse
import importlib
import sys

from embody.errors import UserError

COMMANDS = [
    "run",
    "eval",
    "analyze",
    "sweep",
    "rollout",
    "compose",
    "check",
    "actions",
    "validate",
    "schema",
    "plugins",
]


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments and dispatch to the subcommand."""
    parser = argparse.ArgumentParser(prog="embody", description=__doc__)
    subs = parser.add_subparsers(dest="command", required=True)
    modules = {}
    for name in COMMANDS:
        module = modules[name] = importlib.import_module(f"embody.commands.{name}")
        sub = subs.add_parser(name, help=module.__doc__.splitlines()[0], description=module.__doc__)
        module.add_arguments(sub)
    args = parser.parse_args(argv)
    try:
        return int(modules[args.command].run(args) or 0)
    except UserError as exc:
        for line in str(exc).splitlines() or [""]:
            print(line if line.startswith("error: ") else f"error: {line}", file=sys.stderr)
        return 2
