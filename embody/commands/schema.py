"""Write the JSON Schema of recipes, including the component types of the installed plugins."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """-o FILE (default: standard output)."""
    parser.add_argument("-o", "--output", type=Path, help="file to write (default: stdout)")


def run(args: argparse.Namespace) -> int:
    """Print or write the schema."""
    from embody.recipe import recipe_model

    text = json.dumps(recipe_model().model_json_schema(), indent=2)
    if args.output:
        args.output.write_text(text + "\n")
    else:
        sys.stdout.write(text + "\n")
    return 0
