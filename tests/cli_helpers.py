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


def error_line(proc: subprocess.CompletedProcess) -> str:
    """The one line that says what was wrong, for a run that must be refused with exit 2: no
    traceback; a bad argument's message follows the command's usage line, a bad file's or a
    failed write's stands alone."""
    assert proc.returncode == 2, f"exit {proc.returncode}\n{proc.stderr}{proc.stdout}"
    assert "Traceback" not in proc.stderr + proc.stdout, proc.stderr
    errors = [ln for ln in proc.stderr.splitlines() if ln.startswith("tm-tui")]
    assert len(errors) == 1, proc.stderr
    return errors[0]
