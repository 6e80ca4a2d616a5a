"""``tm-tui`` with no command: the app's exit code, and what it imports.

The app runs in a real pseudo-terminal, as from a shell: a crash must not end in exit code 0
(a script or a lab's launcher would take a crashed session for a normal quit).
"""

from __future__ import annotations

import fcntl
import os
import pkgutil
import select
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

ROOT = Path(__file__).parents[1]

# The app as `tm-tui` starts it, with a fault planted where every start passes: the first mount.
CRASHING_APP = (
    "import sys, tm_tui.ui.app as app; "
    "app.TmTuiApp.on_mount = lambda self: 1 / 0; "
    "from tm_tui.cli import main; sys.exit(main([]))"
)


def run_in_pty(code: str, timeout: float = 60) -> tuple[int, bytes]:
    """``python -c CODE`` in an 80x24 pty; its exit code and everything it drew."""
    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        stdin=slave,
        stdout=slave,
        stderr=slave,
        cwd=ROOT,
        env=dict(os.environ, TERM="xterm-256color", PYTHONPATH=str(ROOT)),
        start_new_session=True,
    )
    os.close(slave)
    seen = b""
    end = time.monotonic() + timeout
    try:
        while proc.poll() is None and time.monotonic() < end:
            ready, _, _ = select.select([master], [], [], 0.1)
            if ready:
                try:
                    seen += os.read(master, 65536)
                except OSError:  # the child closed the terminal
                    break
        return proc.wait(timeout=10), seen
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)


def test_the_app_exits_non_zero_after_a_crash():
    code, seen = run_in_pty(CRASHING_APP)
    assert b"ZeroDivisionError" in seen  # it really crashed, and said so
    assert code != 0


def modules_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print('\\n'.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_no_import_circle_between_the_command_line_the_commands_and_the_app():
    # cli.py imports the app to start it; the app and the commands never import cli.py back
    assert "tm_tui.cli" not in modules_after("import tm_tui.ui.app")
    assert not {m for m in modules_after("import tm_tui.ui.app") if m.startswith("tm_tui.commands")}
    for module in (m.name for m in pkgutil.iter_modules([str(ROOT / "tm_tui" / "commands")])):
        assert "tm_tui.cli" not in modules_after(f"import tm_tui.commands.{module}"), module
    leaf = modules_after("import tm_tui.exit_codes")
    assert {m for m in leaf if m.startswith("tm_tui")} == {"tm_tui", "tm_tui.exit_codes"}
