"""``tm-tui emulate``'s pendant, as a user and a script reach it: single keys typed in its own
terminal (a real pseudo-terminal here), and ``--control PATH``, a Unix socket taking one command
a line. What the pendant did is checked where a serial program sees it: @READ and @QDUMP on the
arm's own pty."""

import fcntl
import os
import select
import signal
import socket
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest
import serial

from tests.emulator.test_server import ask
from tests.ui.serial_helpers import wait_for
from tm_tui.emulator.pendant import jog_deltas
from tm_tui.emulator.pendant_keys import DEFAULT_SIZE, JOG_SIZES
from tm_tui.protocol.commands import QWriteRecord

ROOT = Path(__file__).parents[2]
EMULATE = [sys.executable, "-m", "tm_tui", "emulate", "--speedup", "100"]


class Control:
    """A script's end of the control socket."""

    def __init__(self, path: Path) -> None:
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(10)
        self.sock.connect(str(path))
        self.replies = self.sock.makefile("r", encoding="utf-8")

    def __call__(self, line: str) -> str:
        self.sock.sendall(line.encode() + b"\n")
        return self.replies.readline().rstrip("\n")

    def close(self) -> None:
        self.replies.close()
        self.sock.close()


def emulate(*args: str) -> subprocess.Popen:
    """``tm-tui emulate ARGS`` with no terminal: stdin empty, stdout and stderr piped."""
    return subprocess.Popen(
        [*EMULATE, *args],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )


def read_counters(port) -> tuple[int, ...]:
    reply = ask(port, b"@READ\r", 2).split(b"\r")[1]
    return tuple(int(v) for v in reply.split(b",")[:6])


def stored(port) -> int:
    port.write(b"@QDUMP\r")
    time.sleep(0.2)  # @QDUMP's length is unknown: what came after a pause
    return port.read(port.in_waiting).count(b"\r") - 1


@pytest.fixture
def emulator(tmp_path):
    """``tm-tui emulate --control``: (process, its serial port, the control socket path)."""
    path = tmp_path / "arm.ctl"
    proc = emulate("--control", str(path), "--quiet")
    try:
        device = proc.stdout.readline().strip()
        assert device.startswith("/dev/"), proc.stderr.read()
        with serial.Serial(device, 9600, timeout=5) as port:
            yield proc, port, path
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(10)


def test_control_socket_clear_zero_jog_run_stop_act_on_the_arm(emulator):
    proc, port, path = emulator
    ctl = Control(path)
    try:
        # jog: one joint moves, as @READ shows; the reply comes when the jog is over
        assert ctl("jog 3 100").startswith("ok jogged elbow +100 half-steps")
        assert read_counters(port) == jog_deltas(3, 100)
        assert ctl("jog shoulder -40").startswith("ok jogged shoulder -40")
        assert read_counters(port) == tuple(
            a + b for a, b in zip(jog_deltas(3, 100), jog_deltas(2, -40), strict=True)
        )
        # zero: the counters become 0 where the arm stands
        assert ctl("zero").startswith("ok counters zeroed")
        assert read_counters(port) == (0,) * 6
        # clear: the memory a download left is empty
        for r in (QWriteRecord(1, 240, (0,) * 6), QWriteRecord(2, 240, (300, -300, 0, 0, 0, 0))):
            assert ask(port, r.encode()) == b"1\r"
        assert stored(port) == 2
        assert ctl("clear") == "ok program memory cleared (2 steps were stored)"
        assert stored(port) == 0
        # run: the stored program loops until stop; the host cannot move the arm meanwhile
        for r in (QWriteRecord(1, 240, (0,) * 6), QWriteRecord(2, 240, (2000, 0, 0, 0, 0, 0))):
            ask(port, r.encode())
        assert ctl("run").startswith("ok running the stored program (2 steps)")
        seen = set()
        wait_for(lambda: seen.add(read_counters(port)[0]) or len(seen) > 3, what="it moving")
        assert ask(port, b"@STEP 240,0,10,0,0,0,0\r") == b"2\r"  # refused: nothing moves
        assert ctl("stop").startswith("ok stopped")
        still = read_counters(port)
        assert ctl("status").endswith("idle") and read_counters(port) == still
        assert still[1:] == (0,) * 5
        assert ask(port, b"@STEP 240,0,10,0,0,0,0\r") == b"1\r"  # the host has it again
    finally:
        ctl.close()


def test_stop_from_the_control_socket_ends_the_hosts_move(emulator):
    proc, port, path = emulator
    ctl = Control(path)
    try:
        port.write(b"@STEP 100,30000,0,0,0,0,0\r")  # a long move (about a minute at x100)
        wait_for(lambda: read_status(ctl) != "idle", what="the move to start")
        assert ctl("stop").startswith("ok stopped")
        assert port.read_until(b"\r") == b"0\r"  # not done: stopped from the pendant
        assert 0 <= read_counters(port)[0] < 30000
    finally:
        ctl.close()


def read_status(ctl) -> str:
    return ctl("status").rsplit("; ", 1)[1]


def test_a_bad_command_gets_an_error_line_and_changes_nothing(emulator):
    proc, port, path = emulator
    ctl = Control(path)
    try:
        ctl("jog 1 25")
        for line in ("jog 7 10", "jog 1", "dance", "zero please", "run"):  # run: memory empty
            assert ctl(line).startswith("error: "), line
        assert read_counters(port) == jog_deltas(1, 25)
        assert ctl("status").startswith("ok counters 25,0,0,0,0,0; memory 0 steps")
    finally:
        ctl.close()


def test_the_control_socket_is_removed_at_exit_and_a_stale_one_replaced(tmp_path):
    path = tmp_path / "arm.ctl"
    stale = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    stale.bind(str(path))  # left by an emulator that was killed: nobody listens
    stale.close()
    proc = emulate("--control", str(path))
    try:
        assert proc.stdout.readline().startswith("/dev/")
        ctl = Control(path)
        assert ctl("jog 1 10").startswith("ok jogged trunk")
        ctl.close()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert "control: jog 1 10 -> ok jogged trunk" in err  # logged like the serial commands
    assert not os.path.lexists(path)


def test_a_control_path_that_is_a_file_or_in_use_is_refused(tmp_path, emulator):
    _, _, in_use = emulator
    taken = tmp_path / "notes.txt"
    taken.write_text("keep me")
    for path, why in ((taken, "is not a socket"), (in_use, "another program listens")):
        proc = subprocess.run(
            [*EMULATE, "--control", str(path)],
            stdin=subprocess.DEVNULL,
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=30,
        )
        assert proc.returncode == 2 and why in proc.stderr and "Traceback" not in proc.stderr
        assert proc.stdout == ""  # no device was offered
    assert taken.read_text() == "keep me"


# --- keys typed in emulate's own terminal ----------------------------------------------------


def _own_terminal() -> None:
    """In the child: the pty on stdin becomes its controlling terminal (a shell does this)."""
    fcntl.ioctl(0, termios.TIOCSCTTY, 0)


def test_single_keys_in_its_terminal_drive_the_pendant_and_the_terminal_is_restored():
    master, slave = os.openpty()
    before = termios.tcgetattr(master)
    proc = subprocess.Popen(
        EMULATE,
        stdin=slave,
        stdout=slave,
        stderr=slave,
        cwd=ROOT,
        start_new_session=True,
        preexec_fn=_own_terminal,
    )
    os.close(slave)
    out = b""

    def shown(text: bytes, timeout: float = 20) -> bytes:
        nonlocal out
        end = time.monotonic() + timeout
        while text not in out and time.monotonic() < end:
            if select.select([master], [], [], 0.1)[0]:
                out += os.read(master, 4096)
        assert text in out, out.decode(errors="replace")
        return out

    try:
        shown(b"pendant keys: c clear, z zero, r run, Space stop")
        device = out.split(b"\r\n", 1)[0].decode()
        assert not termios.tcgetattr(master)[3] & termios.ECHO  # keys arrive one at a time
        with serial.Serial(device, 9600, timeout=5) as port:
            os.write(master, b"3+")  # pick the elbow, jog it + (both keys at once)
            shown(b"pendant: jogging elbow")
            size = JOG_SIZES[DEFAULT_SIZE]
            wait_for(lambda: read_counters(port) == jog_deltas(3, size), what="the elbow jog")
            os.write(master, b"z")
            shown(b"pendant: counters zeroed")
            assert read_counters(port) == (0,) * 6
            os.write(master, b"r")  # nothing stored: MODE+RUN says so
            shown(b"pendant: error: the program memory is empty")
        os.write(master, b"\x03")  # Ctrl-C
        assert proc.wait(10) == 0
        shown(b"virtual arm stopped")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
    assert termios.tcgetattr(master) == before  # no raw-mode mess left
    os.close(master)


def test_without_a_terminal_it_runs_and_says_the_keys_are_not_there(tmp_path):
    proc = emulate()
    try:
        device = proc.stdout.readline().strip()
        with serial.Serial(device, 9600, timeout=5) as port:
            assert ask(port, b"@READ\r", 2) == b"1\r0,0,0,0,0,0,0\r"
        said = _stderr_until(proc, "no pendant keys here")
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
    assert "use --control" in said
    assert proc.returncode == 0 and "Traceback" not in err


def _stderr_until(proc: subprocess.Popen, words: str, timeout: float = 10.0) -> str:
    """What the process wrote on stderr up to ``words`` (read from the pipe itself: the text
    wrapper's buffer would hide lines from select)."""
    said = b""
    fd = proc.stderr.fileno()
    deadline = time.monotonic() + timeout
    while words.encode() not in said and time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.1)
        if ready:
            chunk = os.read(fd, 4096)
            if not chunk:
                break
            said += chunk
    if words.encode() not in said:
        raise AssertionError(f"{words!r} never came on stderr: {said!r}")
    return said.decode()


def test_ctrl_c_as_soon_as_it_starts_stops_it_cleanly(tmp_path):
    """A Ctrl-C the moment the port is printed (before the key loop runs) still stops the arm
    cleanly: exit 0, no traceback, the control socket removed."""
    control = tmp_path / "pendant.sock"
    proc = emulate("--control", str(control))
    try:
        proc.stdout.readline()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert "virtual arm stopped" in err and "Traceback" not in err
    assert not control.exists()
