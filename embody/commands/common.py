"""Arguments shared by the commands that take a recipe."""

from __future__ import annotations

import argparse
from typing import Any

from pydantic import BaseModel


def add_recipe_arguments(parser: argparse.ArgumentParser) -> None:
    """RECIPE and repeated --set KEY=VALUE overrides."""
    parser.add_argument("recipe", metavar="RECIPE", help="recipe YAML file, e.g. presets/passive_walk.yaml")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a recipe field, e.g. --set rewards.forward_velocity.target=2.5 (repeatable)",
    )


def load_recipe(args: argparse.Namespace) -> BaseModel:
    """Load the recipe named by the arguments (errors are one-line RecipeErrors)."""
    from embody.recipe import load

    return load(args.recipe, args.overrides)


def compose(recipe: BaseModel, source: str) -> Any:
    """Build the recipe's model (no rendering); an error it causes is a RecipeError naming `source`."""
    from embody.errors import RecipeError
    from embody.sim.compose import build

    try:
        return build(recipe)
    except RecipeError as exc:
        raise RecipeError(f"{source}: {exc}") from None
