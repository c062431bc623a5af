"""The discrete action table: one flat categorical over the Cartesian product of the actuators' levels.

Antiphase: a leg pair shares one choice; the right leg takes level i of an actuator's list and the left leg
takes level n-1-i, so hip +24 N·m on the right is -24 N·m on the left.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ActuatorLevels:
    """One actuator pair: its recipe name, level list (right leg), the MuJoCo actuator ids (right, left), and
    what each level does, in words (e.g. "knee extension")."""

    name: str
    levels: tuple[float, ...]
    ids: tuple[int, int]
    words: tuple[str, ...] = ()

    def describe(self, level: float) -> str:
        """The words for `level` (one of `levels`); empty when the actuator gave none."""
        if not self.words:
            return ""
        return self.words[self.levels.index(level)]


class ActionTable:
    """Maps a flat action index to the control vector of every actuator."""

    def __init__(self, actuators: list[ActuatorLevels], nu: int) -> None:
        self.actuators = actuators
        self.choices = list(itertools.product(*(range(len(a.levels)) for a in actuators)))
        self.ctrl = np.zeros((len(self.choices), nu))
        for k, choice in enumerate(self.choices):
            for act, i in zip(actuators, choice, strict=True):
                right, left = antiphase(act.levels, i)
                self.ctrl[k, act.ids[0]], self.ctrl[k, act.ids[1]] = right, left

    def __len__(self) -> int:
        return len(self.choices)

    def control(self, index: int) -> np.ndarray:
        """The control vector for action `index`; a bad index is an error naming the valid range."""
        if not isinstance(index, int | np.integer) or not 0 <= index < len(self):
            raise IndexError(f"action {index!r} out of range; valid actions are 0..{len(self) - 1}")
        return self.ctrl[index]

    def rows(self) -> list[dict[str, float | int]]:
        """One row per action: index, then `<actuator>_r` and `<actuator>_l` forces or torques."""
        out = []
        for k, choice in enumerate(self.choices):
            row: dict[str, float | int] = {"action": k}
            for act, i in zip(self.actuators, choice, strict=True):
                row[f"{act.name}_r"], row[f"{act.name}_l"] = antiphase(act.levels, i)
            out.append(row)
        return out


def antiphase(levels: tuple[float, ...], i: int) -> tuple[float, float]:
    """Right leg level i, left leg level n-1-i."""
    return levels[i], levels[len(levels) - 1 - i]
