"""The virtual arm on a real pty, seen as any serial program sees it (raw pyserial, no Link)."""

import os
import select
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import serial

from tm_tui.emulator import start_virtual_arm
from tm_tui.emulator.server import garble
from tm_tui.protocol.commands import QWriteRecord

ROOT = Path(__file__).parents[2]


@pytest.fixture
def server():
    with start_virtual_arm(speedup=400) as srv:
        yield srv


@pytest.fixture
def port(server):
    s = serial.Serial(server.port, 9600, timeout=2)
    yield s
    s.close()


def ask(port, line: bytes, lines: int = 1) -> bytes:
    port.write(line)
    out = b""
    while out.count(b"\r") < lines:
        chunk = port.read(1)
        assert chunk, f"no reply to {line!r}; got {out!r}"
        out += chunk
    return out


def test_every_reply_on_the_wire(server, port):
    assert ask(port, b"@READ\r", 2) == b"1\r0,0,0,0,0,0,0\r"
    assert ask(port, b"@STEP 240,10,-20,30,-40,50,-60\r") == b"1\r"
    assert ask(port, b"@READ\r", 2) == b"1\r10,-20,30,-40,50,-60,0\r"
    assert ask(port, b"@CLOSE\r") == b"0\r"
    assert ask(port, b"@SET\r") == b"1\r"
    assert ask(port, b"@QWRITE 1,3841,30660,54644,65365,65024,65280,65280\r") == b"1\r"
    assert ask(port, b"@QDUMP\r", 2) == b"1\r1,3841,30660,54644,65365,65024,65280,65280\r"
    assert ask(port, b"@RUN\r") == b"1\r"
    assert ask(port, b"@READ\r", 2) == b"1\r196,-393,116,-43,85,-1,0\r"
    assert ask(port, b"@RESET\r") == b"1\r"
    assert ask(port, b"@DELAY 0\r") == b"1\r"
    assert ask(port, b"@STEP 240,1.5,0,0,0,0,0\r") == b"2\r"
    assert ask(port, b"@ARM Z\r") == b"1\r"
    assert ask(port, b"ZREAD\r", 2) == b"1\r0,0,0,0,0,0,0\r"
    port.write(b"@READ\r")  # the old symbol is another arm's now: silence
    assert ask(port, b"ZARM @\r") == b"1\r"
    assert server.history[-3:] == [b"ZREAD\r", b"@READ\r", b"ZARM @\r"]


def test_a_multi_line_reply_leaves_in_one_write(server, port):
    server.arm.counters = (1234, -5678, 910, -1112, 1314, -1516)
    port.write(b"@READ\r")
    fd = port.fileno()
    select.select([fd], [], [], 2)
    # What one read returns right after the first byte is readable: the whole reply.
    assert os.read(fd, 4096) == b"1\r1234,-5678,910,-1112,1314,-1516,0\r"


def test_commands_split_across_writes_and_several_in_one(port):
    port.write(b"@ST")
    port.write(b"EP 240,5,0,0,0,0,0")
    assert ask(port, b"\r") == b"1\r"
    assert ask(port, b"@READ\r@READ\r", 4) == b"1\r5,0,0,0,0,0,0\r" * 2


def test_line_rate_paces_the_reply_one_character_at_a_time():
    with start_virtual_arm(line_rate=True, baud=9600) as srv:
        s = serial.Serial(srv.port, 9600, timeout=2)
        s.write(b"@READ\r")
        chunks = []
        got = b""
        while got.count(b"\r") < 2:
            chunk = s.read(1)
            assert chunk
            chunks.append(chunk)
            got += chunk + s.read(s.in_waiting)
        s.close()
    assert got == b"1\r0,0,0,0,0,0,0\r"
    assert len(chunks) > 3  # it trickled in, as 16 characters at 9600 baud do


def test_faults_garble_and_drop(server, port):
    server.garble_reply()
    assert ask(port, b"@READ\r", 2) == garble(b"1\r0,0,0,0,0,0,0\r")
    assert all(b >= 0x80 for b in garble(b"10,-5")) and garble(b"1\r").endswith(b"\r")
    server.drop_reply(skip=1)
    assert ask(port, b"@READ\r", 2) == b"1\r0,0,0,0,0,0,0\r"
    port.write(b"@STEP 240,7,0,0,0,0,0\r")  # carried out, reply lost
    assert ask(port, b"@READ\r", 2) == b"1\r7,0,0,0,0,0,0\r"


def test_unplug_mid_move_cuts_the_port_and_stops_the_arm(server, port):
    server.disconnect_mid_move(0.5)
    port.write(b"@STEP 240,1000,0,0,0,0,0\r")
    with pytest.raises(serial.SerialException):
        while True:
            port.read(1)
    assert server.arm.counters == (500, 0, 0, 0, 0, 0)
    server._thread.join(2)
    assert not server.alive


def test_close_is_clean_even_mid_move_and_leaves_no_threads():
    before = set(threading.enumerate())
    srv = start_virtual_arm(speedup=1.0)
    s = serial.Serial(srv.port, 9600, timeout=1)
    s.write(b"@STEP 240,10000,0,0,0,0,0\r")  # a 20 s move
    while not srv.arm.moving:
        threading.Event().wait(0.002)
    srv.close()
    s.close()
    assert not srv.alive and set(threading.enumerate()) == before
    srv.close()  # twice is fine


def test_idle_server_uses_no_cpu(server, port):
    if not Path(f"/proc/self/task/{server._thread.native_id}/stat").exists():
        pytest.skip("needs Linux /proc")
    ask(port, b"@READ\r", 2)

    def ticks():
        fields = Path(f"/proc/self/task/{server._thread.native_id}/stat").read_text().split()
        return int(fields[13]) + int(fields[14])  # utime + stime of the server thread

    start = ticks()
    threading.Event().wait(0.5)  # idle: the thread is blocked in select
    assert ticks() - start <= 1


def test_symlink_is_made_and_removed(tmp_path):
    path = tmp_path / "tm0"
    with start_virtual_arm(link=path) as srv:
        assert os.readlink(path) == srv.port
        with serial.Serial(str(path), 9600, timeout=1) as s:
            assert ask(s, b"@READ\r", 2).startswith(b"1\r")
    assert not os.path.lexists(path)
    path.write_text("not a link")
    with pytest.raises(FileExistsError, match="not a symlink"):
        start_virtual_arm(link=path)


def test_memory_and_counters_are_visible_to_the_app(server, port):
    ask(port, QWriteRecord(1, 190, (5, -5, 0, 0, 0, 0)).encode())
    assert server.arm.memory == [QWriteRecord(1, 190, (5, -5, 0, 0, 0, 0))]


def test_tm_tui_emulate_prints_the_device_first_and_stops_on_ctrl_c(tmp_path):
    import signal

    link = tmp_path / "arm"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tm_tui", "emulate", "--link", str(link), "--speedup", "100"],
        stdin=subprocess.DEVNULL,  # not the terminal pytest runs in: no pendant keys from it
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    try:
        device = proc.stdout.readline().strip()
        assert device.startswith("/dev/") and os.readlink(link) == device
        with serial.Serial(device, 9600, timeout=2) as s:
            assert ask(s, b"@STEP 240, 100, 0, 0, 0, 0, 0\r") == b"1\r"
            assert ask(s, b"@READ\r", 2) == b"1\r100,0,0,0,0,0,0\r"
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert out == "" and "@STEP 240, 100" in err and "stopped" in err
    assert not os.path.lexists(link)


def test_tm_tui_emulate_bad_arguments(tmp_path):
    def run(*args):
        return subprocess.run(
            [sys.executable, "-m", "tm_tui", "emulate", *args],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=30,
        )

    assert run("--speedup", "0").returncode == 2
    assert run("--tcp", "1234", "--link", str(tmp_path / "x")).returncode == 2
    (tmp_path / "file").write_text("x")
    bad = run("--link", str(tmp_path / "file"))
    assert bad.returncode == 2 and "not a symlink" in bad.stderr
