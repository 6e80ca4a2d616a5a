"""Running ``tm-tui`` as a user would: a fresh interpreter, from the checkout."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]


def tm(*args, ok=(0,), env=None) -> subprocess.CompletedProcess:
    """Run ``python -m tm_tui ARGS``; the exit code must be one of ``ok``."""
    proc = subprocess.run(
        [sys.executable, "-m", "tm_tui", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
        env=None if env is None else {**os.environ, **env},
    )
    assert proc.returncode in ok, f"exit {proc.returncode}\n{proc.stderr}{proc.stdout}"
    return proc
