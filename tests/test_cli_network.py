"""``tm-tui send`` over the network serial ports a lab uses: RFC 2217 (pyserial's reference server
in front of the virtual arm) and raw TCP (the virtual arm on a TCP port), run as a user runs it."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli_helpers import tm
from tests.rfc2217_server import Rfc2217Server
from tm_tui.core.arm import default_profile
from tm_tui.core.plan import plan_moves
from tm_tui.core.program import load_program
from tm_tui.emulator import start_virtual_arm

ROOT = Path(__file__).parents[1]
PROFILE = default_profile()
PICK = ROOT / "programs" / "waypoints" / "pick_and_place.toml"


def steps_sent(server) -> list[str]:
    return [ln.decode().rstrip("\r") for ln in server.history if ln[1:].startswith(b"STEP")]


@pytest.mark.parametrize("how", ["rfc2217", "socket"])
def test_send_runs_a_program_over_a_network_port(how):
    tcp = 0 if how == "socket" else None
    with start_virtual_arm(PROFILE, speedup=400, tcp_port=tcp) as arm:
        if how == "rfc2217":
            with Rfc2217Server(arm.port) as server:
                proc = tm("send", PICK, "--port", server.url)
        else:
            proc = tm("send", PICK, "--port", arm.port)
        assert "done: 9 moves" in proc.stderr and "Traceback" not in proc.stderr
        assert steps_sent(arm) == tm("compile", PICK).stdout.splitlines()
        assert arm.arm.counters == plan_moves(PROFILE, load_program(PICK, PROFILE))[-1].target


def test_send_to_a_server_that_is_not_rfc2217_says_so_in_one_line():
    with start_virtual_arm(PROFILE, tcp_port=0) as arm:
        url = f"rfc2217://127.0.0.1:{arm.tcp_port}?timeout=0.3"
        proc = tm("send", PICK, "--port", url, ok=(1,))
    assert "Traceback" not in proc.stderr
    assert "does not speak RFC 2217" in proc.stderr and f"socket://127.0.0.1:{arm.tcp_port}" in (
        proc.stderr
    )
    assert arm.history == []  # nothing reached the arm
