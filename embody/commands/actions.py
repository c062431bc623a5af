"""Print a recipe's action table: each index with the force or torque of every actuator on each side."""

from __future__ import annotations

import argparse

from embody.commands.common import add_recipe_arguments, load_recipe


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """RECIPE and --set."""
    add_recipe_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Print the table; forces in N, torques in N·m, right leg _r and left leg _l (antiphase)."""
    from embody.sim.compose import build

    rows = build(load_recipe(args)).actions.rows()
    header = list(rows[0])
    print("  ".join(f"{h:>8}" for h in header))
    for row in rows:
        print("  ".join(f"{row[h]:>8g}" for h in header))
    return 0
