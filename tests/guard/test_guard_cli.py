"""``tm-tui guard`` run as a lab runs it (a fresh interpreter holding the virtual arm's pty), with
``tm-tui send`` and a student's script as its clients."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.cli_helpers import ROOT, tm
from tests.guard.conftest import PROFILE, RawClient
from tm_tui.core.plan import plan_moves
from tm_tui.core.program import load_program
from tm_tui.core.steps import steps_from_joints
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.errors import PortBusyError
from tm_tui.protocol.link import Link

PICK = ROOT / "programs" / "waypoints" / "pick_and_place.toml"


@pytest.fixture
def guard_process(tmp_path):
    with start_virtual_arm(PROFILE, speedup=400) as arm:
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "tm_tui",
                "guard",
                "--port",
                arm.port,
                "--listen",
                "0",
                "--listen-raw",
                "0",
                "--link",
                str(tmp_path / "arm"),
                "--log",
                str(tmp_path / "lab.log"),
                "--quiet",
            ],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            where = [proc.stdout.readline().strip() for _ in range(3)]
            assert all(where), proc.stderr.read() if proc.poll() is not None else where
            yield arm, proc, where, tmp_path / "lab.log"
        finally:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def test_guard_prints_where_clients_connect_and_holds_the_port(guard_process):
    arm, proc, where, log = guard_process
    device, rfc2217, raw = where
    assert device.startswith("/dev/") and rfc2217.startswith("rfc2217://127.0.0.1:")
    assert raw.startswith("socket://127.0.0.1:")
    with pytest.raises(PortBusyError):  # no other program can open the arm's port
        Link.open(arm.port)


def test_send_runs_a_program_through_the_guard(guard_process):
    arm, proc, (device, rfc2217, raw), log = guard_process
    done = tm("send", PICK, "--port", rfc2217)
    assert "done: 9 moves" in done.stderr
    assert arm.arm.counters == plan_moves(PROFILE, load_program(PICK, PROFILE))[-1].target
    text = log.read_text(encoding="utf-8")
    assert text.count("\tsent\t") >= 9 and "refused" not in text


def test_send_while_another_client_holds_the_arm_says_who(guard_process):
    arm, proc, (device, rfc2217, raw), log = guard_process
    student = RawClient(raw)
    try:
        here = steps_from_joints(PROFILE, (5, 10, -20, 10, 0), 0)
        assert student.ask(f"@STEP 240,{','.join(map(str, here))}\r".encode()) == b"1\r"
        refused = tm("send", PICK, "--port", rfc2217, ok=(1,))
    finally:
        student.close()
    assert "Traceback" not in refused.stderr
    assert f"held by {student.name} since" in refused.stderr
    assert arm.arm.counters == here  # send moved nothing


def test_guard_stops_cleanly_on_sigterm(tmp_path):
    with start_virtual_arm(PROFILE) as arm:
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "tm_tui",
                "guard",
                "--port",
                arm.port,
                "--listen",
                "0",
                "--log",
                str(tmp_path / "lab.log"),
            ],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert proc.stdout.readline().startswith("rfc2217://")
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=20)
        assert proc.returncode == 0 and "guard stopped" in err and "Traceback" not in err
        Link.open(arm.port).close()  # the port is free again
    assert Path(tmp_path / "lab.log").read_text(encoding="utf-8").rstrip().endswith("stopped\t-")
