"""Nothing is lost: the real ``tm-tui FILE`` runs in a pseudo-terminal, the user edits the
program, the process is killed (SIGKILL: no clean-up of any kind), and the next start of the
app offers the unsaved work back."""

import fcntl
import os
import select
import shutil
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

from tm_tui.core.program import load_program
from tm_tui.ui.app import FIRST_FRAME_ENV, TmTuiApp
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.widgets.dialogs import RecoveryScreen

ROOT = Path(__file__).resolve().parents[3]
F4 = b"\x1bOS"


class Terminal:
    """``python -m tm_tui ARGS`` in an 80x24 pty; what it draws is read and dropped."""

    def __init__(self, args, env):
        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
        env = dict(env, TERM="xterm-256color", PYTHONPATH=str(ROOT))
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tm_tui", *args],
            stdin=slave,
            stdout=slave,
            stderr=slave,
            env=env,
            cwd=ROOT,
            start_new_session=True,
        )
        os.close(slave)
        self.fd = master
        self.seen = b""

    def read(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            r, _, _ = select.select([self.fd], [], [], left)
            if r:
                try:
                    self.seen = (self.seen + os.read(self.fd, 65536))[-200_000:]
                except OSError:
                    return

    def wait_for(self, cond, timeout: float = 20.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.read(0.05)
            if cond():
                return True
            assert self.proc.poll() is None, f"tm-tui exited: {self.seen[-2000:]!r}"
        return False

    def keys(self, *keys: bytes) -> None:
        for k in keys:
            os.write(self.fd, k)
            self.read(0.15)

    def kill(self) -> None:
        os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait(timeout=10)
        os.close(self.fd)


async def test_a_killed_session_is_offered_back_at_the_next_start(tmp_path, journal_folder):
    program = tmp_path / "pick.toml"
    shutil.copy(ROOT / "programs/waypoints/pick_and_place.toml", program)
    original = program.read_text()
    marker = tmp_path / "first-frame"
    # XDG_STATE_HOME is this test's own folder (conftest); the app marks its first frame
    env = dict(os.environ, **{FIRST_FRAME_ENV: str(marker)})
    term = Terminal([str(program)], env)
    try:
        assert term.wait_for(marker.exists)
        term.read(0.5)  # the other panes mount just after the first frame
        term.keys(F4, b"\x1b[B", b"d", b"d")  # down to waypoint 2, delete it twice
        journals = lambda: list(tmp_path.glob(".pick.toml.*.tm-journal"))  # noqa: E731
        assert term.wait_for(lambda: journals() and journals()[0].read_text().count("\n") >= 3)
        time.sleep(0.2)
    finally:
        term.kill()  # SIGKILL: the app gets no chance to save or tidy up anything
    assert program.read_text() == original  # nothing was saved

    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, RecoveryScreen)
        assert len(screen.found) == 1
        rec = screen.found[0]
        assert rec.program_path == program.resolve() and rec.edits == 2
        assert "2 unsaved edits to pick.toml" in rec.summary()
        await pilot.press("enter")  # restore
        await pilot.pause()
        s = app.session
        assert not isinstance(app.screen, RecoveryScreen)
        assert len(s.program.waypoints) == 7 and s.unsaved_changes()
        assert app.active_tab == "waypoints"
        assert app.query_one(WaypointsPane).grid.row_count == 7
        assert "restored 2 unsaved edits" in s.message.text
        s.editor.undo()  # back to the file as it is on disk
        assert s.program == load_program(program, s.profile)
        s.editor.redo()
        await pilot.press("ctrl+s")
        assert len(load_program(program, s.profile).waypoints) == 7
    # saved: nothing is left to recover
    async with TmTuiApp(connect=False).run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert not isinstance(pilot.app.screen, RecoveryScreen)
