"""How a run is interrupted: SIGINT and SIGTERM held around writes that must not be split, and a stop flag that
a signal handler sets beside raising KeyboardInterrupt, which the loop checks every env step."""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

_STOP = threading.Event()


def request_stop() -> None:
    """Stop the running loop at its next env step, as Ctrl-C does. A signal handler calls it beside raising
    KeyboardInterrupt: library code the interrupt lands in (a compile falling back and retrying, seen once on a
    SIGTERM) may swallow the exception, and then this stops the run instead."""
    _STOP.set()


@contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM (both interrupt a run) until the block ends, then raise them again."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    kinds = (signal.SIGINT, signal.SIGTERM)
    previous = {k: signal.signal(k, lambda signum, frame: caught.append(signum)) for k in kinds}
    try:
        yield
    finally:
        for kind, handler in previous.items():
            signal.signal(kind, handler)
        for signum in caught:
            signal.raise_signal(signum)  # now to the restored handler, whatever it is


def clear_stop() -> None:
    """Forget an earlier stop request (a new run starts)."""
    _STOP.clear()


def stop_requested() -> bool:
    """Whether a signal handler asked the running loop to stop."""
    return _STOP.is_set()
