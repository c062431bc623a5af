"""Run the physics acceptance checks on a recipe: a rigid drop and random episodes; exit 1 when a bar is missed.

What a plugin author runs on a new body or actuator. The bars are in `embody.check.acceptance`.
"""

from __future__ import annotations

import argparse

from embody.commands.common import add_recipe_arguments, load_recipe


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """RECIPE, --set, --episodes, --steps."""
    add_recipe_arguments(parser)
    parser.add_argument("--episodes", type=int, default=10, help="random episodes (seeds 0..N-1) per terrain")
    parser.add_argument("--steps", type=int, default=500, help="random actions per episode")


def run(args: argparse.Namespace) -> int:
    """Print the table; 1 when a bar is missed."""
    from embody.check.acceptance import check, table

    recipe = load_recipe(args)
    rows = check(recipe, args.episodes, args.steps)
    print(f"embody check {args.recipe}\n\n{table(rows)}")
    missed = [r.check for r in rows if r.passed is False]
    print(f"\n{len(missed)} bar(s) missed: {', '.join(missed)}" if missed else "\nevery bar met")
    return 1 if missed else 0
