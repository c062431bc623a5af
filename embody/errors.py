"""Every error embody reports to its user, in one place: each is printed as one line, never a traceback."""

from __future__ import annotations


class UserError(Exception):
    """A mistake in the user's input: printed as one line, exit code 2, no traceback."""


class RecipeError(UserError):
    """A recipe that cannot be loaded: the message names the file, the field path, the value and the choices."""


class RunError(UserError):
    """A path that is not a readable run directory, or a file in one that is damaged; the message names it."""


class MountError(KeyError):
    """A component names a mount its body does not have; compose turns it into a RecipeError with the field path."""

    def __init__(self, mount: str, side: str, known: list[str]) -> None:
        super().__init__(mount)
        self.mount, self.side, self.known = mount, side, known

    def __str__(self) -> str:
        return f"body has no mount '{self.mount}' on side '{self.side}'; mounts: {', '.join(self.known)}"


class PhysicsError(RuntimeError):
    """The physics diverged (NaN or MuJoCo's instability warning) at a known step."""
