"""A training script in its own process, as the resume and interrupt tests need (a kill must not take pytest)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def start_script(script: Path, source: str, *args: object) -> subprocess.Popen:
    """Write ``source`` to ``script`` and start it with ``args``; stderr is kept for the failure message."""
    script.write_text(source)
    return subprocess.Popen(
        [sys.executable, str(script), *map(str, args)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
