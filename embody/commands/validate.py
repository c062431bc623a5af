"""Check recipe files: each prints `ok` or one line per problem (field path, bad value, valid choices).

Each recipe is validated and then composed into its MuJoCo model (without rendering), so an error that only the
model can reveal (an unknown mount or via site, a model MuJoCo refuses) is found here too.
"""

from __future__ import annotations

import argparse

from embody.errors import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """FILE... and --set."""
    parser.add_argument("files", nargs="+", metavar="FILE")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")


def run(args: argparse.Namespace) -> int:
    """Validate every file; exit 2 if any fails."""
    from embody.commands.common import compose
    from embody.recipe import load

    failures = []
    for path in args.files:
        try:
            recipe = load(path, args.overrides)
            compose(recipe, path)
        except UserError as exc:
            failures.append(str(exc))
            continue
        print(f"ok: {path} ({recipe.name})")
    if failures:
        raise UserError("\nerror: ".join(failures))
    return 0
