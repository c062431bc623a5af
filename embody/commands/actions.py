"""Print a recipe's action table: each index with the force or torque of every actuator on each side."""

from __future__ import annotations

import argparse

from embody.commands.common import add_recipe_arguments, load_recipe


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """RECIPE and --set."""
    add_recipe_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Print the table; forces in N, torques in N·m, right leg _r and left leg _l (antiphase), each value
    followed by what it does in words, e.g. `502 (knee extension)`."""
    from embody.sim.compose import build

    table = build(load_recipe(args)).actions
    by_column = {f"{a.name}_{s}": a for a in table.actuators for s in "rl"}
    rows = table.rows()
    header = list(rows[0])
    cells = [
        [f"{row[h]:g}" if h == "action" else f"{row[h]:g} ({by_column[h].describe(row[h])})" for h in header]
        for row in rows
    ]
    widths = [max(len(h), *(len(r[i]) for r in cells)) for i, h in enumerate(header)]
    print("  ".join(f"{h:<{w}}" for h, w in zip(header, widths, strict=True)).rstrip())
    for r in cells:
        print("  ".join(f"{c:<{w}}" for c, w in zip(r, widths, strict=True)).rstrip())
    return 0
