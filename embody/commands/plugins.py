"""List every component type with the distribution and version that provides it."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """No options."""


def run(args: argparse.Namespace) -> int:
    """Print one row per component type."""
    from embody.registry import registry

    rows = [(c.kind, c.name, c.dist, c.version) for c in registry().all()]
    widths = [max(len(r[i]) for r in [("kind", "type", "distribution", "version"), *rows]) for i in range(4)]
    for row in [("kind", "type", "distribution", "version"), *rows]:
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip())
    return 0
