"""Colours of run groups: the paper's red (passive) and blue (torque), and a fixed palette for every other group."""

from __future__ import annotations

from collections.abc import Sequence

PAPER_COLOURS = {"passive": "tab:red", "torque": "tab:blue"}
PALETTE = (
    "tab:green",
    "tab:purple",
    "tab:orange",
    "tab:brown",
    "tab:pink",
    "tab:olive",
    "tab:cyan",
    "tab:gray",
)


def group_colours(groups: Sequence[tuple[str, str | None]]) -> dict[str, str]:
    """A colour per group name, given (name, paper model or None) in report order; stable for a given order."""
    colours, others = {}, 0
    for name, model in groups:
        if model in PAPER_COLOURS:
            colours[name] = PAPER_COLOURS[model]
        else:
            colours[name] = PALETTE[others % len(PALETTE)]
            others += 1
    return colours
