"""Every error embody reports to its user, in one place: each is printed as one line, never a traceback."""

from __future__ import annotations

import difflib


class UserError(Exception):
    """A mistake in the user's input: printed as one line, exit code 2, no traceback."""


class RecipeError(UserError):
    """A recipe that cannot be loaded: the message names the file, the field path, the value and the choices."""


class RunError(UserError):
    """A path that is not a readable run directory, or a file in one that is damaged; the message names it."""


class PhysicsError(RuntimeError):
    """The physics diverged (NaN or MuJoCo's instability warning) at a known step."""


def unknown(kind: str, name: object, known: list[str]) -> str:
    """The one wording for every unknown name: "unknown actuator 'x'; known: a, b (did you mean 'a'?)"."""
    return f"unknown {kind} '{name}'; known: {', '.join(known)}{did_you_mean(str(name), known)}"


def did_you_mean(word: str, choices: list[str]) -> str:
    """' (did you mean 'x'?)' for the closest of `choices`, or ''."""
    close = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""
