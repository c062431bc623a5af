"""The run directory's lock: the one `embody run` process that trains a run holds it, and it names that process.

The lock is a small JSON file (host, PID, the PID's start time, when it was taken) made with a hard link, which
is atomic on local and network file systems alike, so a reader never sees it half written and two processes
never both hold it. A lock whose process is gone is stale and is taken over, but only on the host that wrote
it: a PID on another host cannot be checked from here.
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path

from embody.errors import UserError

IN_USE = "is in use"  # in every LockHeld message, so that a launcher can tell it from other errors


class LockHeld(UserError):
    """The run directory is in use by another live process; the message names it."""


def _start_ticks(pid: int) -> int | None:
    """When `pid` started, in clock ticks since boot (Linux), so a recycled PID is not taken for its holder."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return int(stat.rsplit(")", 1)[1].split()[19])


@dataclass(frozen=True)
class Holder:
    """The process that holds a lock."""

    host: str
    pid: int
    since: str
    start_ticks: int | None = None

    @classmethod
    def me(cls) -> Holder:
        """This process."""
        pid = os.getpid()
        return cls(socket.gethostname(), pid, time.strftime("%Y-%m-%dT%H:%M:%S%z"), _start_ticks(pid))

    def alive(self) -> bool | None:
        """Whether the holder still runs: True or False on its own host, None (unknown) on any other."""
        if self.host != socket.gethostname():
            return None
        try:
            os.kill(self.pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            pass  # a live process of another user
        ticks = _start_ticks(self.pid)
        return self.start_ticks is None or ticks is None or ticks == self.start_ticks

    def __str__(self) -> str:
        return f"PID {self.pid} on {self.host} (since {self.since})"


def holder(path: Path) -> Holder | None:
    """Who holds the lock at `path`, or None when there is no lock."""
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return Holder("?", -1, "?")  # unreadable: treat as held by someone unknown, never as free
    return Holder(str(data["host"]), int(data["pid"]), str(data["since"]), data.get("start_ticks"))


def _link(path: Path, me: Holder) -> bool:
    """Make the lock file pointing at `me`, atomically; False when one already exists."""
    tmp = path.with_name(f"{path.name}.{me.host}.{me.pid}.tmp")
    tmp.write_text(json.dumps(asdict(me)))
    try:
        os.link(tmp, path)
        return True
    except FileExistsError:
        return False
    finally:
        tmp.unlink(missing_ok=True)


def acquire(path: Path) -> Holder:
    """Take the lock at `path` for this process, taking over a stale one; LockHeld when a live process has it."""
    me = Holder.me()
    path.parent.mkdir(parents=True, exist_ok=True)
    # Serialise takers on this host, so that two of them cannot both see one stale lock and both remove it.
    with open(path.with_name(f"{path.name}.guard"), "a") as guard:
        fcntl.flock(guard, fcntl.LOCK_EX)
        for _ in range(3):
            if _link(path, me):
                return me
            held = holder(path)
            if held is None:
                continue  # released between our link and our read
            if held.alive() is False:
                path.unlink(missing_ok=True)  # stale: its PID is gone on this host
                continue
            where = "" if held.alive() else "; if that process is gone, delete the lock file"
            raise LockHeld(f"{path.parent} {IN_USE}: its lock {path} is held by {held}{where}")
    raise LockHeld(f"{path.parent} {IN_USE}: could not take the lock {path}")


def release(path: Path, me: Holder) -> None:
    """Remove the lock at `path` if `me` still holds it."""
    if holder(path) == me:
        path.unlink(missing_ok=True)


@contextmanager
def hold(path: Path) -> Iterator[Holder]:
    """Hold the lock at `path` for the body of the `with`."""
    me = acquire(path)
    try:
        yield me
    finally:
        release(path, me)
