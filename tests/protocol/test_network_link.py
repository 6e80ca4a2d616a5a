"""Network serial ports: the real Link over RFC 2217 (pyserial's reference server in front of the
virtual arm's pty) and over raw TCP (the virtual arm served on a TCP port), and what a student
reads when the server is not there or speaks something else."""

from __future__ import annotations

import shutil
import socket

import pytest

from tests.rfc2217_server import Rfc2217Server
from tests.wire import SPEEDUP
from tm_tui.core.arm import default_profile
from tm_tui.core.steps import steps_from_joints
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.errors import (
    LinkDisconnectedError,
    LinkError,
    LinkTimeoutError,
    PortNotFoundError,
)
from tm_tui.protocol.link import Link
from tm_tui.protocol.operations import ArmOperations, Timing

PROFILE = default_profile()
SOMEWHERE = steps_from_joints(PROFILE, (10, 20, -30, 10, 0), 10)
ELSEWHERE = steps_from_joints(PROFILE, (-15, 10, -20, 5, 0), 0)


@pytest.fixture
def arm():
    with start_virtual_arm(PROFILE, speedup=SPEEDUP) as server:
        yield server


@pytest.fixture
def rfc2217(arm):
    with Rfc2217Server(arm.port) as server:
        yield server


def ops_on(link: Link) -> ArmOperations:
    return ArmOperations(link, PROFILE, timing=Timing(time_scale=1.0 / SPEEDUP))


def test_a_link_over_rfc2217_reads_and_moves_the_arm(arm, rfc2217):
    # pyserial's RFC 2217 client refused write_timeout: this open ended in NotImplementedError
    with Link.open(rfc2217.url) as link:
        ops = ops_on(link)
        assert ops.read_position().steps == (0,) * 6
        ops.move_steps(SOMEWHERE, speed=240)
        assert arm.arm.counters == SOMEWHERE
        assert ops.read_position().steps == SOMEWHERE


def test_reading_over_rfc2217_does_not_renegotiate_the_line_every_time(arm, rfc2217):
    # every read sets the timeout; pyserial re-sent the baud rate and framing for each, and
    # waited for the answers (100 ms or more per read): a 50-line download took seconds more
    with Link.open(rfc2217.url) as link:
        bauds_after_open = rfc2217.baud_requests
        for _ in range(20):
            link.transact(b"@READ\r", expect_lines=2, timeout=2.0)
        assert rfc2217.baud_requests == bauds_after_open


def test_a_timeout_over_rfc2217_still_holds(arm, rfc2217):
    with Link.open(rfc2217.url) as link:
        arm.drop_reply()
        with pytest.raises(LinkTimeoutError) as err:
            link.transact(b"@READ\r", expect_lines=2, timeout=0.3)
        assert err.value.timeout == 0.3
        # and the link goes on working after it
        assert link.transact(b"@READ\r", expect_lines=2, timeout=2.0)[0] == "1"


def test_the_rfc2217_server_going_away_is_a_lost_connection_not_a_timeout(arm, rfc2217):
    with Link.open(rfc2217.url) as link:
        rfc2217.close()
        with pytest.raises(LinkDisconnectedError, match="closed the connection"):
            link.transact(b"@READ\r", expect_lines=2, timeout=30.0)


def test_a_link_over_raw_tcp_reads_and_moves_the_arm():
    with (
        start_virtual_arm(PROFILE, speedup=SPEEDUP, tcp_port=0) as tcp_arm,
        Link.open(tcp_arm.port) as link,
    ):
        ops = ops_on(link)
        ops.move_steps(ELSEWHERE, speed=240)
        assert tcp_arm.arm.counters == ELSEWHERE
        assert ops.read_position().steps == ELSEWHERE


def test_an_rfc2217_url_to_a_raw_tcp_port_says_to_use_socket():
    with start_virtual_arm(PROFILE, tcp_port=0) as tcp_arm:
        url = f"rfc2217://127.0.0.1:{tcp_arm.tcp_port}?timeout=0.3"
        with pytest.raises(LinkError, match="does not speak RFC 2217") as err:
            Link.open(url)
        assert f"socket://127.0.0.1:{tcp_arm.tcp_port}" in str(err.value)


@pytest.mark.parametrize("scheme", ["rfc2217", "socket"])
def test_nothing_listening_names_the_server_to_start(scheme):
    with socket.socket() as s:  # a port that was free a moment ago
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(PortNotFoundError, match="nothing accepted a connection") as err:
        Link.open(f"{scheme}://127.0.0.1:{port}")
    assert "ser2net" in str(err.value) and "guard" in str(err.value)


@pytest.mark.parametrize("url", ["rfc2217://127.0.0.1", "socket://:4000", "rfc2217://h:99999"])
def test_a_network_url_without_host_and_port_says_how_to_write_it(url):
    with pytest.raises(LinkError, match="HOST:PORT"):
        Link.open(url)


@pytest.mark.skipif(shutil.which("ser2net") is None, reason="ser2net is not installed here")
def test_a_link_through_ser2net_in_rfc2217_mode(arm, tmp_path):  # pragma: no cover - optional
    import subprocess
    import time

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    conf = tmp_path / "ser2net.yaml"
    conf.write_text(
        "connection: &arm\n"
        f"  accepter: telnet(rfc2217),tcp,127.0.0.1,{port}\n"
        f"  connector: serialdev,{arm.port},9600n81,local\n"
    )
    proc = subprocess.Popen(["ser2net", "-n", "-d", "-c", str(conf)])
    try:
        deadline = time.monotonic() + 10
        while True:
            try:
                link = Link.open(f"rfc2217://127.0.0.1:{port}")
                break
            except PortNotFoundError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
        with link:
            ops = ops_on(link)
            ops.move_steps(SOMEWHERE, speed=240)
            assert arm.arm.counters == SOMEWHERE
    finally:
        proc.terminate()
        proc.wait(timeout=10)
