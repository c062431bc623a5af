"""Write the JSON Schema of recipes for editors, with the installed plugins' component types.

Recipes that use `extends:` validate against it as partial recipes; `embody validate` is the full check.
"""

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
    from embody.recipe_schema import json_schema

    text = json.dumps(json_schema(), indent=2)
    if args.output:
        args.output.write_text(text + "\n")
    else:
        sys.stdout.write(text + "\n")
    return 0
