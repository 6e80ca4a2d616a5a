"""A child Python process killed the way a crash kills it: SIGKILL, no clean-up of any kind."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).parents[2]


@contextmanager
def killed_child(*args: str) -> Iterator[subprocess.Popen]:
    """``python ARGS`` from the repository's root, stdin and stdout piped as text; when the
    block ends the child is SIGKILLed (whatever it was doing), waited for and its pipes closed."""
    child = subprocess.Popen(
        [sys.executable, *args],
        cwd=ROOT,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        yield child
    finally:
        child.kill()  # SIGKILL
        child.wait(timeout=10)
        child.stdout.close()
        child.stdin.close()
