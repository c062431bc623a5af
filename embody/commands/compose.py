"""Compose a recipe into one MuJoCo model and write it as MJCF (open it with `python -m mujoco.viewer`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from embody.commands.common import add_recipe_arguments, compose, load_recipe


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """RECIPE, --set, -o."""
    add_recipe_arguments(parser)
    parser.add_argument("-o", "--output", type=Path, default=Path("model.xml"), help="MJCF file to write")


def run(args: argparse.Namespace) -> int:
    """Build, compile and write the model; print a one-line summary."""
    composed = compose(load_recipe(args), args.recipe)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(composed.spec.to_xml())
    m = composed.model
    mass = float(m.body_subtreemass[0])
    print(
        f"wrote {args.output}: {m.nbody - 1} bodies, {m.njnt} joints, {m.nu} actuators, {m.ntendon} tendons, "
        f"{mass:.3f} kg, {len(composed.actions)} actions, timestep {m.opt.timestep * 1000:g} ms"
    )
    return 0
